// HDMCEncoder: the libhdmc encoder compiled to WebAssembly (web/build.sh), for Node, browsers and
// workers. Same sources and the same determinism flags as the native build, so a stream is byte
// for byte what `hdmc encode` writes for the same frames and options (web/test/encoder.test.mjs).
//
//   import { HDMCEncoder } from './hdmc-encoder.mjs';
//   await HDMCEncoder.ready;
//   const { stream } = HDMCEncoder.encode( frames, vertexCount, indices, { step: 0.001 } );
//
// The wasm file is loaded from next to this module (new URL('hdmc.wasm', import.meta.url)).
// Bad arguments throw an HDMCError whose code is the library's negative hdmc_result.

import createHDMCModule from './hdmc.mjs';

const STRUCTURES = [ 'ipp', 'ibp', 'ltr', 'hmocc', 'base' ]; // hdmc_structure
const MODES = [ 'paper', 'best' ]; // hdmc_mode
const PREDICTORS = [ 'zero', 'first' ]; // hdmc_predictor
const K_SOURCES = [ 'indices', 'values' ]; // hdmc_k_source
const BIPREDS = [ 'average', 'distance' ]; // hdmc_bipred
const TOOLS = { traversal: 1, contexts: 2, parallelograms: 4 }; // hdmc_best_tool
// The order of hdmc_web.c's OPT_* fields.
const FIELDS = [ 'step', 'structure', 'mode', 'bFrames', 'ltrPeriod', 'predictor', 'kSource', 'bipred',
	'separateRemainder', 'bestTools', 'bStepCode', 'deadzone', 'paperVersion' ];
const ENUMS = { structure: STRUCTURES, mode: MODES, predictor: PREDICTORS, kSource: K_SOURCES, bipred: BIPREDS };

export class HDMCError extends Error {

	constructor( message, code ) {

		super( message );
		this.name = 'HDMCError';
		this.code = code;

	}

}

let wasm = null;

async function instantiate( url ) {

	// Emscripten 3.1.6's loader fetch()es the wasm, which Node cannot do for file: URLs: the
	// bytes are read here and handed over through instantiateWasm.
	let source;
	if ( url.protocol === 'file:' ) {

		const { readFile } = await import( /* webpackIgnore: true */ 'node:fs/promises' );
		source = await readFile( url );

	} else {

		const response = await fetch( url );
		if ( ! response.ok ) throw new Error( `HDMCEncoder: cannot load ${ url } (HTTP ${ response.status })` );
		source = await response.arrayBuffer();

	}

	return createHDMCModule( {
		instantiateWasm( imports, receive ) {

			WebAssembly.instantiate( source, imports ).then( ( r ) => receive( r.instance, r.module ) );
			return {};

		},
		print: () => {},
		printErr: ( text ) => console.warn( 'HDMCEncoder:', text ),
	} );

}

function requireReady() {

	if ( ! wasm ) throw new Error( 'HDMCEncoder: not ready; await HDMCEncoder.ready first' );

}

function check( result ) {

	if ( result < 0 ) throw new HDMCError( 'HDMC: ' + wasm.UTF8ToString( wasm._hdmc_result_message( result ) ), result );
	return result;

}

function malloc( bytes ) {

	const ptr = wasm._malloc( Math.max( bytes, 1 ) );
	if ( ! ptr ) throw new HDMCError( 'HDMC: out of memory', - 3 );
	return ptr;

}

function invalid( message ) {

	return new HDMCError( 'HDMC: ' + message, - 1 );

}

// The library's defaults (hdmc_encode_options_default), read from the wasm, as names.
function libraryDefaults() {

	const ptr = malloc( FIELDS.length * 8 );
	try {

		wasm._hdmc_web_encode_defaults( ptr );
		const v = new Float64Array( wasm.HEAPU8.buffer, ptr, FIELDS.length );
		const out = {};
		FIELDS.forEach( ( name, i ) => {

			out[ name ] = ENUMS[ name ] ? ENUMS[ name ][ v[ i ] ] : v[ i ];

		} );
		out.separateRemainder = out.separateRemainder !== 0;
		return out;

	} finally {

		wasm._free( ptr );

	}

}

// Options (names as the CLI's: structure 'ibp', mode 'best', ...) -> hdmc_web.c's doubles.
function optionValues( options, defaults ) {

	const o = { ...defaults };
	for ( const [ key, value ] of Object.entries( options ) ) {

		if ( value === undefined ) continue;
		if ( key in TOOLS ) continue;
		if ( ! FIELDS.includes( key ) ) throw invalid( `unknown encoder option '${ key }'` );
		o[ key ] = value;

	}

	// Tool switches as the CLI's --no-traversal, --no-contexts, --no-parallelograms.
	for ( const [ name, bit ] of Object.entries( TOOLS ) ) {

		if ( options[ name ] === false ) o.bestTools &= ~ bit;
		else if ( options[ name ] === true ) o.bestTools |= bit;

	}

	return FIELDS.map( ( name ) => {

		let v = o[ name ];
		if ( ENUMS[ name ] && typeof v === 'string' ) {

			const i = ENUMS[ name ].indexOf( v.toLowerCase() );
			if ( i < 0 ) throw invalid( `unknown ${ name } '${ v }' (${ ENUMS[ name ].join( ', ' ) })` );
			v = i;

		}

		if ( typeof v === 'boolean' ) v = v ? 1 : 0;
		if ( typeof v !== 'number' || Number.isNaN( v ) ) throw invalid( `encoder option ${ name } must be a number` );
		return v;

	} );

}

// Frames as one Float32Array (frame-major), from a Float32Array / array of numbers or from an
// array of per-frame arrays.
function flatFrames( frames, vertexCount ) {

	const n = vertexCount * 3;
	if ( Array.isArray( frames ) && frames.length && typeof frames[ 0 ] !== 'number' ) {

		const out = new Float32Array( frames.length * n );
		frames.forEach( ( f, i ) => {

			if ( f.length !== n ) throw invalid( `frame ${ i } has ${ f.length } values, expected ${ n }` );
			out.set( f, i * n );

		} );
		return out;

	}

	return frames instanceof Float32Array ? frames : Float32Array.from( frames );

}

// Diagonal of the bounding box of every frame: the CLI's default step is this / 1000.
function diagonal( p ) {

	const lo = [ Infinity, Infinity, Infinity ], hi = [ - Infinity, - Infinity, - Infinity ];
	for ( let i = 0; i < p.length; i ++ ) {

		const a = i % 3;
		if ( p[ i ] < lo[ a ] ) lo[ a ] = p[ i ];
		if ( p[ i ] > hi[ a ] ) hi[ a ] = p[ i ];

	}

	let s = 0;
	for ( let a = 0; a < 3 && p.length; a ++ ) s += ( hi[ a ] - lo[ a ] ) * ( hi[ a ] - lo[ a ] );
	return Math.sqrt( s );

}

export const HDMCEncoder = {

	// Resolves once the wasm module is compiled; every other member needs it.
	ready: null,

	// The library's default options (hdmc_encode_options_default), e.g. { structure: 'ibp',
	// mode: 'best', bFrames: 1, ltrPeriod: 8, deadzone: 0.3, bestTools: 7, ... }. step here is the
	// library's placeholder; encode() without a step uses the CLI's default instead.
	defaults() {

		requireReady();
		return libraryDefaults();

	},

	// The CLI's default step for these frames: bounding-box diagonal of all frames / 1000
	// (1e-3 for a single point), computed in double precision as `hdmc encode` does.
	defaultStep( frames, vertexCount ) {

		const d = diagonal( flatFrames( frames, vertexCount ) );
		return d > 0 ? d / 1000 : 1e-3;

	},

	// Encodes a dynamic mesh into one HDMC stream (hdmc_encode).
	// frames: frameCount * vertexCount * 3 floats, frame-major (Float32Array or array), or an
	//   array of frames of vertexCount * 3 values each
	// vertexCount: V >= 1
	// indices: triangle list (3T vertex indices, Uint32Array or array; empty for none)
	// options: step (default: defaultStep), structure ('ipp' | 'ibp' | 'ltr' | 'hmocc' | 'base'),
	//   mode ('best' | 'paper'), bFrames, ltrPeriod, predictor ('zero' | 'first'), kSource
	//   ('values' | 'indices'), bipred ('average' | 'distance'), separateRemainder, bStepCode,
	//   deadzone, paperVersion, bestTools (bits) or traversal / contexts / parallelograms
	//   (false switches the tool off, as --no-traversal ...), reconstruction (true: also return
	//   what a decoder will output)
	// Returns { stream: Uint8Array, step, reconstruction?: Float32Array }.
	encode( frames, vertexCount, indices = [], options = {} ) {

		requireReady();
		const { reconstruction: wantReconstruction, ...codec } = options;
		if ( ! Number.isInteger( vertexCount ) || vertexCount < 1 ) throw invalid( 'vertexCount must be an integer >= 1' );
		const positions = flatFrames( frames, vertexCount );
		if ( positions.length === 0 || positions.length % ( vertexCount * 3 ) !== 0 ) {

			throw invalid( `${ positions.length } position values are not whole frames of ${ vertexCount } vertices` );

		}

		const frameCount = positions.length / ( vertexCount * 3 );
		const tri = indices instanceof Uint32Array ? indices : Uint32Array.from( indices );
		if ( tri.length % 3 !== 0 ) throw invalid( 'indices must be a whole number of triangles' );
		if ( codec.step === undefined ) codec.step = this.defaultStep( positions, vertexCount );
		const values = optionValues( codec, libraryDefaults() );

		const triangleCount = tri.length / 3;
		const bound = wasm._hdmc_encode_bound( vertexCount, frameCount, triangleCount );
		const ptrs = [];
		const alloc = ( bytes ) => {

			const p = malloc( bytes );
			ptrs.push( p );
			return p;

		};

		try {

			const posPtr = alloc( positions.byteLength );
			wasm.HEAPF32.set( positions, posPtr >> 2 );
			const idxPtr = triangleCount ? alloc( tri.byteLength ) : 0;
			if ( idxPtr ) wasm.HEAPU32.set( tri, idxPtr >> 2 );
			const optPtr = alloc( values.length * 8 );
			wasm.HEAPF64.set( values, optPtr >> 3 );
			const outPtr = alloc( bound );
			const writtenPtr = alloc( 4 );
			const recPtr = wantReconstruction ? alloc( positions.byteLength ) : 0;
			check( wasm._hdmc_web_encode( outPtr, bound, writtenPtr, posPtr, vertexCount, frameCount,
				idxPtr, triangleCount, optPtr, recPtr ) );
			const written = wasm.HEAPU32[ writtenPtr >> 2 ];
			const result = { stream: wasm.HEAPU8.slice( outPtr, outPtr + written ), step: values[ 0 ] };
			if ( recPtr ) result.reconstruction = wasm.HEAPF32.slice( recPtr >> 2, ( recPtr >> 2 ) + positions.length );
			return result;

		} finally {

			for ( const p of ptrs ) wasm._free( p );

		}

	},

	// The library's built-in sample (hdmc_generate_sample, as `hdmc sample` writes it):
	// { positions: Float32Array (frames * V * 3), indices: Uint32Array, vertexCount }.
	// Computed with the wasm's libm, so positions may differ in the last bit from the native
	// ones (sin/cos are not correctly rounded); the codec itself is exact.
	sample( rings = 48, segments = 64, frames = 120 ) {

		requireReady();
		if ( ! ( rings >= 2 && segments >= 3 && frames >= 1 ) ) throw invalid( 'sample: rings >= 2, segments >= 3, frames >= 1' );
		const vertexCount = wasm._hdmc_sample_vertex_count( rings, segments );
		const triangleCount = wasm._hdmc_sample_triangle_count( rings, segments );
		const pos = malloc( vertexCount * 12 * frames );
		let idx = 0;
		try {

			idx = malloc( triangleCount * 12 );
			wasm._hdmc_generate_sample( pos, idx, rings, segments, frames );
			return {
				positions: wasm.HEAPF32.slice( pos >> 2, ( pos >> 2 ) + vertexCount * 3 * frames ),
				indices: wasm.HEAPU32.slice( idx >> 2, ( idx >> 2 ) + triangleCount * 3 ),
				vertexCount,
			};

		} finally {

			wasm._free( pos );
			if ( idx ) wasm._free( idx );

		}

	},

};

HDMCEncoder.ready = instantiate( new URL( 'hdmc.wasm', import.meta.url ) ).then( ( module ) => {

	wasm = module;

} );
