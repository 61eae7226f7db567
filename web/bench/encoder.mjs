// WASM vs native encode time of the same frames and options, in one run on one machine:
//   cc -O2 -DNDEBUG -ffp-contract=off -Ilib web/bench/native_encode.c BUILD/libhdmc.a -lstdc++ -lm \
//     -o /tmp/native_encode
//   [HDMC_BENCH_REPEAT=5] node web/bench/encoder.mjs HDMC_CLI /tmp/native_encode [OBJ_DIR ...]
// Without folders it uses the built-in sample (`hdmc sample`, default size). Frames are read as
// the CLI reads them (test/obj.mjs) and handed to both encoders as the same float32 values. For
// each input and configuration, native_encode runs hdmc_encode REPEAT times in its process and
// HDMCEncoder.encode runs REPEAT times in this one (copies into and out of the wasm heap
// included); both report the fastest and the median. The streams must be equal, byte for byte.
// Prints one Markdown table row per case.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join, resolve } from 'node:path';
import { HDMCEncoder } from '../dist/hdmc-encoder.mjs';
import { readObjSequence } from '../test/obj.mjs';

const REPEAT = Number( process.env.HDMC_BENCH_REPEAT || 5 );
const [ cli, nativeEncode, ...dirs ] = process.argv.slice( 2 );
if ( ! nativeEncode ) {

	console.error( 'usage: node web/bench/encoder.mjs HDMC_CLI NATIVE_ENCODE [OBJ_DIR ...]' );
	process.exit( 2 );

}

await HDMCEncoder.ready;
const tmp = mkdtempSync( join( tmpdir(), 'hdmc-encbench-' ) );
const run = ( ...args ) => execFileSync( resolve( cli ), args, { cwd: tmp, stdio: [ 'ignore', 'pipe', 'pipe' ], maxBuffer: 1 << 26 } ).toString();
const inputs = [];
if ( dirs.length === 0 ) {

	run( 'sample', 'sample' );
	inputs.push( [ 'built-in sample', join( tmp, 'sample' ) ] );

} else {

	for ( const d of dirs ) inputs.push( [ basename( resolve( d ) ), resolve( d ) ] );

}

const CONFIGS = [ // label, structure, mode (hdmc_structure, hdmc_mode numbers for native_encode)
	[ 'best ibp', 'ibp', 'best', 1, 1 ],
	[ 'best ipp', 'ipp', 'best', 0, 1 ],
	[ 'paper ibp', 'ibp', 'paper', 1, 0 ],
];

console.log( '| input | V × F | configuration | native min / median ms | WASM min / median ms | WASM / native (min) |' );
console.log( '|---|---|---|---:|---:|---:|' );
const median = ( v ) => v.slice().sort( ( a, b ) => a - b )[ v.length >> 1 ];
for ( const [ name, dir ] of inputs ) {

	const seq = readObjSequence( dir );
	const raw = new Uint8Array( 12 + seq.positions.byteLength + seq.indices.byteLength );
	new Uint32Array( raw.buffer, 0, 3 ).set( [ seq.vertexCount, seq.frameCount, seq.indices.length / 3 ] );
	raw.set( new Uint8Array( seq.positions.buffer ), 12 );
	raw.set( new Uint8Array( seq.indices.buffer ), 12 + seq.positions.byteLength );
	writeFileSync( join( tmp, 'in.raw' ), raw );
	const step = HDMCEncoder.defaultStep( seq.positions, seq.vertexCount );
	for ( const [ label, structure, mode, s, m ] of CONFIGS ) {

		const out = join( tmp, 'out.hdmc' );
		const [ nMin, nMedian ] = execFileSync( resolve( nativeEncode ), [ join( tmp, 'in.raw' ), out, String( step ), String( s ), String( m ), String( REPEAT ) ] )
			.toString().trim().split( ' ' ).map( Number );
		const wasm = [];
		let stream = null;
		for ( let i = 0; i < REPEAT; i ++ ) {

			const t0 = performance.now();
			stream = HDMCEncoder.encode( seq.positions, seq.vertexCount, seq.indices, { step, structure, mode } ).stream;
			wasm.push( performance.now() - t0 );

		}

		if ( ! Buffer.from( stream ).equals( readFileSync( out ) ) ) throw new Error( `${ name } ${ label }: streams differ` );
		// And the CLI, reading the OBJ files itself, writes the same stream.
		run( 'encode', dir, join( tmp, 'cli.hdmc' ), '--structure', structure, '--mode', mode );
		if ( ! Buffer.from( stream ).equals( readFileSync( join( tmp, 'cli.hdmc' ) ) ) ) throw new Error( `${ name } ${ label }: the CLI's stream differs` );
		const w = Math.min( ...wasm );
		console.log( `| ${ name } | ${ seq.vertexCount } × ${ seq.frameCount } | ${ label } | ${ nMin.toFixed( 1 ) } / ${ nMedian.toFixed( 1 ) } | ${ w.toFixed( 1 ) } / ${ median( wasm ).toFixed( 1 ) } | ${ ( w / nMin ).toFixed( 2 ) }× |` );

	}

}

rmSync( tmp, { recursive: true, force: true } );
