// The WASM encoder against the native one (node --test; run by test/run.sh).
//
// The same frames go to both: OBJ sequences that the native CLI reads (`hdmc encode DIR
// OUT.hdmc ...`) and that this test parses exactly as the CLI does (strtof of each coordinate ==
// float32 rounding of the nearest double, for the %.9g / shortest-double text written here), then
// hands to HDMCEncoder.encode with the same options. The streams must be equal byte for byte,
// for every structure, both modes and the non-default tools. The inputs are the built-in sample
// (`hdmc sample`) and synthetic frames made here (no real data needed).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { readObjSequence, writeObjSequence } from './obj.mjs';

const web = resolve( fileURLToPath( new URL( '..', import.meta.url ) ) );
const root = resolve( web, '..' );
const cli = process.env.HDMC_CLI || join( root, 'build', 'hdmc' );
const tmp = mkdtempSync( join( tmpdir(), 'hdmc-encoder-' ) );
const hdmc = ( ...args ) => execFileSync( cli, args, { cwd: tmp, stdio: [ 'ignore', 'pipe', 'pipe' ] } ).toString();

let HDMCEncoder, HDMCDecoder;

// A real-data-free dynamic mesh: a w x h grid sheet that rolls up and ripples, with an uneven
// vertex spacing, so the predictors see curvature, large motion and small noise-like detail.
function syntheticSheet( w, h, frames ) {

	const V = w * h, n = V * 3;
	const positions = new Float32Array( frames * n );
	for ( let f = 0; f < frames; f ++ ) {

		const t = f / frames;
		for ( let j = 0; j < h; j ++ ) for ( let i = 0; i < w; i ++ ) {

			const u = i / ( w - 1 ) + 0.01 * Math.sin( 7 * j ), v = j / ( h - 1 );
			const roll = 2.5 * t * u;
			const o = f * n + ( j * w + i ) * 3;
			positions[ o ] = ( Math.sin( roll ) / Math.max( 2.5 * t, 1e-3 ) ) * 10;
			positions[ o + 1 ] = ( v + 0.05 * Math.sin( 9 * u + 6.3 * t ) ) * 10;
			positions[ o + 2 ] = ( ( 1 - Math.cos( roll ) ) / Math.max( 2.5 * t, 1e-3 ) + 0.002 * Math.cos( 31 * i * j ) ) * 10;

		}

	}

	const indices = [];
	for ( let j = 0; j + 1 < h; j ++ ) for ( let i = 0; i + 1 < w; i ++ ) {

		const a = j * w + i;
		indices.push( a, a + 1, a + w, a + 1, a + w + 1, a + w );

	}

	return { positions, indices: Uint32Array.from( indices ), vertexCount: V };

}

// CLI flags -> HDMCEncoder options, for the cases below.
function optionsOf( flags ) {

	const o = {};
	for ( let i = 0; i < flags.length; i ++ ) {

		const f = flags[ i ].slice( 2 );
		const value = () => flags[ ++ i ];
		if ( f === 'step' ) o.step = Number( value() );
		else if ( f === 'structure' ) o.structure = value();
		else if ( f === 'mode' ) o.mode = value();
		else if ( f === 'b' ) o.bFrames = Number( value() );
		else if ( f === 'ltr-period' ) o.ltrPeriod = Number( value() );
		else if ( f === 'predictor' ) o.predictor = value();
		else if ( f === 'k-source' ) o.kSource = value();
		else if ( f === 'bipred' ) o.bipred = value();
		else if ( f === 'separate-remainder' ) o.separateRemainder = true;
		else if ( f === 'b-step-code' ) o.bStepCode = Number( value() );
		else if ( f === 'deadzone' ) o.deadzone = Number( value() );
		else if ( f === 'no-traversal' ) o.traversal = false;
		else if ( f === 'no-contexts' ) o.contexts = false;
		else if ( f === 'no-parallelograms' ) o.parallelograms = false;
		else throw new Error( 'unknown flag ' + flags[ i ] );

	}

	return o;

}

const CASES = [
	[], // the CLI's defaults: ibp, best, step = diagonal / 1000
	...[ 'ipp', 'ibp', 'ltr', 'hmocc', 'base' ].flatMap( ( s ) => [
		[ '--structure', s ], [ '--structure', s, '--mode', 'paper' ] ] ),
	[ '--structure', 'ibp', '--b', '3', '--bipred', 'distance', '--step', '0.004' ],
	[ '--structure', 'ltr', '--ltr-period', '3', '--predictor', 'first' ],
	[ '--structure', 'ipp', '--mode', 'paper', '--k-source', 'indices', '--separate-remainder', '--predictor', 'first' ],
	[ '--structure', 'ibp', '--no-traversal', '--no-contexts', '--deadzone', '0' ],
	[ '--structure', 'ipp', '--no-parallelograms', '--b-step-code', '9', '--deadzone', '0.5' ],
	[ '--structure', 'hmocc', '--no-contexts', '--separate-remainder' ],
];

const inputs = {};

before( async () => {

	assert.ok( existsSync( cli ), `hdmc CLI not found at ${ cli } (set HDMC_CLI)` );
	assert.ok( existsSync( join( web, 'dist', 'hdmc-encoder.mjs' ) ), 'web/dist missing: run web/build.sh' );
	( { HDMCEncoder } = await import( join( web, 'dist', 'hdmc-encoder.mjs' ) ) );
	( { HDMCDecoder } = await import( join( web, 'dist', 'hdmc-decoder.mjs' ) ) );
	await Promise.all( [ HDMCEncoder.ready, HDMCDecoder.ready ] );

	hdmc( 'sample', 'sample', '--frames', '30', '--rings', '16', '--segments', '20' );
	inputs.sample = { dir: 'sample', ...readObjSequence( join( tmp, 'sample' ) ) };
	const sheet = syntheticSheet( 23, 17, 26 );
	writeObjSequence( join( tmp, 'sheet' ), sheet.positions, sheet.vertexCount, sheet.indices );
	inputs.sheet = { dir: 'sheet', ...readObjSequence( join( tmp, 'sheet' ) ) };
	// What the test wrote is what it parses back (the OBJ text is exact).
	assert.deepEqual( inputs.sheet.positions, sheet.positions );

} );

after( () => rmSync( tmp, { recursive: true, force: true } ) );

function nativeStream( input, flags, name ) {

	const out = join( tmp, name + '.hdmc' );
	const report = JSON.parse( hdmc( 'encode', input.dir, out, '--json', ...flags ) );
	return { bytes: new Uint8Array( readFileSync( out ) ), report };

}

for ( const name of [ 'sample', 'sheet' ] ) {

	test( `WASM streams == native streams, byte for byte: ${ name }`, () => {

		const input = inputs[ name ];
		let k = 0;
		for ( const flags of CASES ) {

			const native = nativeStream( input, flags, `${ name }-${ k ++ }` );
			const wasm = HDMCEncoder.encode( input.positions, input.vertexCount, input.indices, { ...optionsOf( flags ), reconstruction: true } );
			const label = `${ name } ${ flags.join( ' ' ) || '(defaults)' }`;
			assert.equal( wasm.step, native.report.step, `${ label }: step` );
			assert.equal( wasm.stream.length, native.bytes.length, `${ label }: stream length` );
			assert.ok( Buffer.from( wasm.stream ).equals( Buffer.from( native.bytes ) ), `${ label }: stream bytes differ` );
			// The encoder's reconstruction is what the (WASM) decoder outputs.
			const decoded = HDMCDecoder.decodeFrames( wasm.stream ).frames;
			const n = input.vertexCount * 3;
			decoded.forEach( ( f, i ) => assert.ok( Buffer.from( f.buffer ).equals( Buffer.from( wasm.reconstruction.buffer, i * n * 4, n * 4 ) ), `${ label }: frame ${ i } reconstruction` ) );

		}

	} );

}

test( 'the comparison can fail: one changed option or one changed float changes the stream', () => {

	const input = inputs.sheet;
	const native = nativeStream( input, [ '--structure', 'ibp' ], 'control' ).bytes;
	const other = HDMCEncoder.encode( input.positions, input.vertexCount, input.indices, { structure: 'ibp', deadzone: 0.29 } ).stream;
	assert.ok( ! Buffer.from( other ).equals( Buffer.from( native ) ) );
	const nudged = input.positions.slice();
	nudged[ 100 ] += 0.05;
	const moved = HDMCEncoder.encode( nudged, input.vertexCount, input.indices, { structure: 'ibp', step: HDMCEncoder.defaultStep( input.positions, input.vertexCount ) } ).stream;
	assert.ok( ! Buffer.from( moved ).equals( Buffer.from( native ) ) );

} );

test( 'bad arguments throw HDMCError with the library code, nothing is returned', () => {

	const input = inputs.sheet;
	const enc = ( o, idx = input.indices, V = input.vertexCount, pos = input.positions ) => () => HDMCEncoder.encode( pos, V, idx, o );
	assert.throws( enc( { step: - 1 } ), { name: 'HDMCError', code: - 1 } );
	assert.throws( enc( { structure: 'xyz' } ), { name: 'HDMCError', code: - 1 } );
	assert.throws( enc( { bFrames: 1.5 } ), { name: 'HDMCError', code: - 1 } );
	assert.throws( enc( { bStepCode: 64 } ), { name: 'HDMCError', code: - 1 } );
	assert.throws( enc( { unknownOption: 1 } ), { name: 'HDMCError', code: - 1 } );
	assert.throws( enc( {}, Uint32Array.of( 0, 1, input.vertexCount ) ), { name: 'HDMCError', code: - 1 } ); // index out of range
	assert.throws( enc( { mode: 'best' }, [] ), { name: 'HDMCError', code: - 1 } ); // best mode needs triangles
	const nan = input.positions.slice();
	nan[ 5 ] = NaN;
	assert.throws( enc( {}, input.indices, input.vertexCount, nan ), { name: 'HDMCError', code: - 1 } );
	assert.throws( enc( {}, input.indices, input.vertexCount + 1 ), { name: 'HDMCError', code: - 1 } ); // not whole frames
	// Paper mode needs no triangles.
	const paper = HDMCEncoder.encode( input.positions, input.vertexCount, [], { mode: 'paper', step: 0.01 } );
	assert.equal( HDMCDecoder.readInfo( paper.stream ).triangleCount, 0 );

} );

test( 'the built-in sample in WASM is the native sample (up to libm rounding)', () => {

	const native = inputs.sample;
	const s = HDMCEncoder.sample( 16, 20, 30 );
	assert.equal( s.vertexCount, native.vertexCount );
	assert.deepEqual( s.indices, native.indices );
	let worst = 0;
	for ( let i = 0; i < s.positions.length; i ++ ) worst = Math.max( worst, Math.abs( s.positions[ i ] - native.positions[ i ] ) );
	assert.ok( worst <= 1e-6, `largest difference ${ worst }` );

} );
