// WASM vs native encode time of the same frames and options, in one run on one machine:
//   node web/bench/encoder.mjs HDMC_CLI [OBJ_DIR ...]
// Without folders it uses the built-in sample (`hdmc sample`, default size). For each input and
// configuration it encodes REPEAT times with each encoder and keeps the fastest: native time is
// the CLI's own encode_seconds (the hdmc_encode call alone, no OBJ reading), WASM time is the
// HDMCEncoder.encode call (copies into and out of the wasm heap included). Checks that both
// streams are equal before reporting. Prints one Markdown table row per case.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join, resolve } from 'node:path';
import { HDMCEncoder } from '../dist/hdmc-encoder.mjs';
import { readObjSequence } from '../test/obj.mjs';

const REPEAT = 3;
const [ cli, ...dirs ] = process.argv.slice( 2 );
if ( ! cli ) {

	console.error( 'usage: node web/bench/encoder.mjs HDMC_CLI [OBJ_DIR ...]' );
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

const CONFIGS = [
	[ 'best ibp', [], {} ],
	[ 'best ipp', [ '--structure', 'ipp' ], { structure: 'ipp' } ],
	[ 'paper ibp', [ '--mode', 'paper' ], { mode: 'paper' } ],
];

console.log( '| input | V x F | configuration | native ms | WASM ms | WASM / native |' );
console.log( '|---|---|---|---|---|---|' );
for ( const [ name, dir ] of inputs ) {

	const seq = readObjSequence( dir );
	for ( const [ label, flags, options ] of CONFIGS ) {

		let native = Infinity, wasm = Infinity, nativeBytes = null, wasmBytes = null;
		for ( let i = 0; i < REPEAT; i ++ ) {

			const out = join( tmp, 'out.hdmc' );
			const report = JSON.parse( run( 'encode', dir, out, '--json', ...flags ) );
			native = Math.min( native, report.encode_seconds * 1000 );
			nativeBytes = readFileSync( out );
			const t0 = performance.now();
			const r = HDMCEncoder.encode( seq.positions, seq.vertexCount, seq.indices, options );
			wasm = Math.min( wasm, performance.now() - t0 );
			wasmBytes = r.stream;

		}

		if ( ! Buffer.from( wasmBytes ).equals( nativeBytes ) ) throw new Error( `${ name } ${ label }: streams differ` );
		console.log( `| ${ name } | ${ seq.vertexCount } x ${ seq.frameCount } | ${ label } | ${ native.toFixed( 1 ) } | ${ wasm.toFixed( 1 ) } | ${ ( wasm / native ).toFixed( 2 ) } |` );

	}

}

rmSync( tmp, { recursive: true, force: true } );
