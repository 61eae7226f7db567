// HDMCDecoder: the libhdmc decoder compiled to WebAssembly (web/build.sh), for browsers,
// workers and Node. No three.js dependency; hdmc-three.mjs adds the GLTFLoader plugin.
//
//   import { HDMCDecoder } from './hdmc-decoder.mjs';
//   await HDMCDecoder.ready;
//   const targets = HDMCDecoder.decodeMorphTargets(stream, basePositions); // Float32Array[]
//
// The wasm file is loaded from next to this module (new URL('hdmc.wasm', import.meta.url)).
// Every decode entry point validates the stream (magic, version, CRCs, references, counts) and
// throws an HDMCError on bad data; nothing is returned for a partially decoded stream.

import createHDMCModule from './hdmc.mjs';

const INFO_FIELDS = 16;
const STRUCTURES = [ 'ipp', 'ibp', 'ltr', 'hmocc', 'base' ]; // hdmc_structure

export class HDMCError extends Error {
	constructor( message, code ) {

		super( message );
		this.name = 'HDMCError';
		this.code = code; // the negative hdmc_result, or undefined for a count mismatch
	}
}

let wasm = null; // the Emscripten module once ready

async function wasmBytesOrResponse( url ) {

	// Emscripten 3.1.6's own loader uses fetch() even under Node, where fetch() cannot read
	// file: URLs, so the bytes are read here and handed over through instantiateWasm.
	if ( url.protocol === 'file:' ) {

		const { readFile } = await import( /* webpackIgnore: true */ 'node:fs/promises' );
		return readFile( url );

	}

	return fetch( url );

}

async function instantiate( wasmUrl ) {

	const source = await wasmBytesOrResponse( wasmUrl );
	return createHDMCModule( {
		instantiateWasm( imports, receive ) {

			const done = ( result ) => receive( result.instance, result.module );
			if ( typeof Response !== 'undefined' && source instanceof Response ) {

				const response = source;
				const streaming = typeof WebAssembly.instantiateStreaming === 'function' &&
					( response.headers.get( 'Content-Type' ) || '' ).startsWith( 'application/wasm' );
				if ( ! response.ok ) throw new Error( `HDMCDecoder: cannot load ${ wasmUrl } (HTTP ${ response.status })` );
				( streaming
					? WebAssembly.instantiateStreaming( response, imports )
					: response.arrayBuffer().then( ( bytes ) => WebAssembly.instantiate( bytes, imports ) ) ).then( done );

			} else {

				WebAssembly.instantiate( source, imports ).then( done );

			}

			return {}; // exports arrive asynchronously

		},
		print: () => {},
		printErr: ( text ) => console.warn( 'HDMCDecoder:', text ),
	} );

}

function check( result ) {

	if ( result < 0 ) throw new HDMCError( 'HDMC: ' + wasm.UTF8ToString( wasm._hdmc_result_message( result ) ), result );
	return result;

}

// Copies bytes into the wasm heap; returns the pointer (free with wasm._free).
function copyIn( bytes ) {

	const view = bytes instanceof Uint8Array ? bytes
		: ArrayBuffer.isView( bytes ) ? new Uint8Array( bytes.buffer, bytes.byteOffset, bytes.byteLength )
			: new Uint8Array( bytes );
	const ptr = wasm._malloc( Math.max( view.byteLength, 1 ) );
	if ( ! ptr ) throw new HDMCError( 'HDMC: out of memory', - 3 );
	wasm.HEAPU8.set( view, ptr );
	return { ptr, size: view.byteLength };

}

function infoFrom( ptr ) {

	const f = new Float64Array( wasm.HEAPU8.buffer, ptr, INFO_FIELDS );
	return {
		version: f[ 0 ], mode: f[ 1 ], structure: STRUCTURES[ f[ 2 ] ] || f[ 2 ],
		vertexCount: f[ 3 ], frameCount: f[ 4 ], triangleCount: f[ 5 ], step: f[ 6 ],
		bFrames: f[ 7 ], ltrPeriod: f[ 8 ], predictor: f[ 9 ], kSource: f[ 10 ], bipred: f[ 11 ],
		separateRemainderModel: f[ 12 ] !== 0, headerBytes: f[ 13 ], connectivityBytes: f[ 14 ],
		totalBytes: f[ 15 ],
	};

}

function requireReady() {

	if ( ! wasm ) throw new Error( 'HDMCDecoder: not ready; await HDMCDecoder.ready first' );

}

// Runs fn(decoder, info, scratch) over an open streaming decoder; frees everything after.
function withDecoder( stream, fn ) {

	requireReady();
	const input = copyIn( stream );
	let decoder = 0, scratch = 0;
	try {

		scratch = wasm._malloc( INFO_FIELDS * 8 + 4 );
		const resultPtr = scratch + INFO_FIELDS * 8;
		decoder = wasm._hdmc_web_decoder_create( resultPtr, input.ptr, input.size );
		if ( ! decoder ) check( wasm.HEAP32[ resultPtr >> 2 ] );
		wasm._hdmc_web_decoder_info( scratch, decoder );
		return fn( decoder, infoFrom( scratch ) );

	} finally {

		if ( decoder ) wasm._hdmc_decoder_destroy( decoder );
		if ( scratch ) wasm._free( scratch );
		wasm._free( input.ptr );

	}

}

// Decodes frames first..last-1 of an open decoder; base (optional) is subtracted in float32.
function decodeRange( decoder, info, first, last, base ) {

	const n = info.vertexCount * 3;
	const out = [];
	const framePtr = wasm._malloc( n * 4 );
	let basePtr = 0;
	try {

		if ( ! framePtr ) throw new HDMCError( 'HDMC: out of memory', - 3 );
		if ( base ) {

			basePtr = wasm._malloc( n * 4 );
			if ( ! basePtr ) throw new HDMCError( 'HDMC: out of memory', - 3 );
			wasm.HEAPF32.set( base, basePtr >> 2 );

		}

		for ( let frame = first; frame < last; frame ++ ) {

			check( wasm._hdmc_web_decode_frame( framePtr, n, decoder, frame, basePtr ) );
			out.push( wasm.HEAPF32.slice( framePtr >> 2, ( framePtr >> 2 ) + n ) );

		}

	} finally {

		if ( basePtr ) wasm._free( basePtr );
		if ( framePtr ) wasm._free( framePtr );

	}

	return out;

}

const FRAME_TYPES = [ 'I', 'P', 'B', 'LTR', 'STR' ]; // hdmc_frame_type
const FRAME_FIELDS = 6; // hdmc_web_frame_info

// One stream kept open for random access (HDMCDecoder.openStream): the stream, the decoder, a
// frame buffer and the optional base live in the wasm heap until close(), so a frame costs only
// its decode. The library's decoder holds the references later frames still need: the next
// frame is one frame's work, any other frame is reached through its reference chain (back to
// the nearest I or LTR frame it still holds, else the stream's start).
class HDMCStreamDecoder {

	constructor( stream, base ) {

		requireReady();
		const input = copyIn( stream );
		this._input = input.ptr;
		this._decoder = 0;
		this._frame = 0;
		this._base = 0;
		this._scratch = 0;
		try {

			this._scratch = wasm._malloc( INFO_FIELDS * 8 + 4 );
			if ( ! this._scratch ) throw new HDMCError( 'HDMC: out of memory', - 3 );
			const resultPtr = this._scratch + INFO_FIELDS * 8;
			this._decoder = wasm._hdmc_web_decoder_create( resultPtr, input.ptr, input.size );
			if ( ! this._decoder ) check( wasm.HEAP32[ resultPtr >> 2 ] );
			wasm._hdmc_web_decoder_info( this._scratch, this._decoder );
			this.info = infoFrom( this._scratch );
			this.streamBytes = input.size;
			const n = this.info.vertexCount * 3;
			this._frame = wasm._malloc( n * 4 );
			if ( ! this._frame ) throw new HDMCError( 'HDMC: out of memory', - 3 );
			if ( base ) {

				if ( base.length !== n ) throw new HDMCError( `HDMC: the stream has ${ this.info.vertexCount } vertices, the base ${ base.length / 3 }` );
				this._base = wasm._malloc( n * 4 );
				if ( ! this._base ) throw new HDMCError( 'HDMC: out of memory', - 3 );
				wasm.HEAPF32.set( base instanceof Float32Array ? base : Float32Array.from( base ), this._base >> 2 );

			}

			// What the library may allocate for this stream (hdmc_decoder_memory), plus our copies.
			this.wasmBytes = wasm._hdmc_web_decoder_memory( this._decoder ) + input.size + n * 4 * ( base ? 2 : 1 );

		} catch ( e ) {

			this.close();
			throw e;

		}

	}

	_decode( frame, out, base ) {

		if ( ! this._decoder ) throw new Error( 'HDMCStreamDecoder: closed' );
		const n = this.info.vertexCount * 3;
		if ( ! Number.isInteger( frame ) || frame < 0 || frame >= this.info.frameCount ) {

			throw new HDMCError( `HDMC: frame ${ frame } outside 0..${ this.info.frameCount - 1 }`, - 11 );

		}

		if ( out && out.length !== n ) throw new HDMCError( `HDMC: output holds ${ out.length } floats, the frame ${ n }` );
		check( wasm._hdmc_web_decode_frame( this._frame, n, this._decoder, frame, base ) );
		// HEAPF32 is re-read: a decode may have grown the memory and replaced the buffer.
		const view = wasm.HEAPF32.subarray( this._frame >> 2, ( this._frame >> 2 ) + n );
		if ( ! out ) return view.slice();
		out.set( view );
		return out;

	}

	// Absolute positions of frame `frame` (as `hdmc decode` writes it), into out (vertexCount * 3
	// floats, optional: a new Float32Array otherwise).
	decodeFrame( frame, out ) {

		return this._decode( frame, out, 0 );

	}

	// glTF morph target t = frame t + 1 - base, subtracted in float32 exactly as
	// decodeMorphTargets does; needs the base given to openStream.
	decodeTarget( target, out ) {

		if ( ! this._base ) throw new Error( 'HDMCStreamDecoder: decodeTarget needs a base (openStream(stream, base))' );
		return this._decode( target + 1, out, this._base );

	}

	// { type: 'I' | 'P' | 'B' | 'LTR' | 'STR', codingOrder, references: number[], payloadBytes }.
	frameInfo( frame ) {

		if ( ! this._decoder ) throw new Error( 'HDMCStreamDecoder: closed' );
		check( wasm._hdmc_web_frame_info( this._scratch, this._decoder, frame ) );
		const f = new Float64Array( wasm.HEAPU8.buffer, this._scratch, FRAME_FIELDS );
		return {
			type: FRAME_TYPES[ f[ 0 ] ] || f[ 0 ], codingOrder: f[ 1 ],
			references: [ f[ 3 ], f[ 4 ] ].slice( 0, f[ 2 ] ), payloadBytes: f[ 5 ],
		};

	}

	// Frees the decoder and its wasm memory; further calls throw. Safe to call twice.
	close() {

		if ( ! wasm ) return;
		if ( this._decoder ) wasm._hdmc_decoder_destroy( this._decoder );
		for ( const p of [ this._frame, this._base, this._scratch, this._input ] ) if ( p ) wasm._free( p );
		this._decoder = this._frame = this._base = this._scratch = this._input = 0;

	}

}

export const HDMCDecoder = {

	// Resolves once the wasm module is compiled; every other member needs it.
	ready: null,

	supported: typeof WebAssembly === 'object',

	// Reads and checks the stream header and packet framing without decoding frames.
	readInfo( stream ) {

		requireReady();
		const input = copyIn( stream );
		const out = wasm._malloc( INFO_FIELDS * 8 );
		try {

			check( wasm._hdmc_web_read_info( out, input.ptr, input.size ) );
			return infoFrom( out );

		} finally {

			wasm._free( out );
			wasm._free( input.ptr );

		}

	},

	// Decodes one EXT_hdmc_morph_compression stream into glTF morph targets: returns
	// frameCount - 1 Float32Arrays of vertexCount * 3, target i = decoded frame i + 1 - base
	// (float32), i.e. three.js relative morph targets.
	// base: the primitive's POSITION (Float32Array or array, vertexCount * 3 values), or null for
	// a delta stream ("delta": true), whose targets are relative to its own decoded frame 0.
	// targetCount (optional): the primitive's target count; a stream coding another number of
	// frames, or another vertex count than base, is rejected.
	decodeMorphTargets( stream, base, targetCount ) {

		return withDecoder( stream, ( decoder, info ) => {

			if ( base === null ) base = decodeRange( decoder, info, 0, 1, null )[ 0 ];
			const vertexCount = base.length / 3;
			if ( info.vertexCount !== vertexCount || ( targetCount !== undefined && info.frameCount !== targetCount + 1 ) ) {

				throw new HDMCError( `HDMC: the stream has ${ info.frameCount } frames of ${ info.vertexCount } vertices, ` +
					`expected ${ targetCount === undefined ? 'any number' : targetCount + 1 } of ${ vertexCount }` );

			}

			const base32 = base instanceof Float32Array ? base : Float32Array.from( base );
			return decodeRange( decoder, info, 1, info.frameCount, base32 );

		} );

	},

	// The base a stream supplies (EXT_hdmc_morph_compression "base": true): { positions: frame 0
	// as a Float32Array of vertexCount * 3, indices: Uint32Array, the stream's triangles }.
	decodeBase( stream ) {

		return { positions: this.decodeFirstFrame( stream ), indices: this.decodeConnectivity( stream ) };

	},

	// Frame 0 as a Float32Array of vertexCount * 3: a delta stream's targets are relative to it.
	decodeFirstFrame( stream ) {

		return withDecoder( stream, ( decoder, info ) => decodeRange( decoder, info, 0, 1, null )[ 0 ] );

	},

	// Decodes a whole stream: { info, frames: Float32Array[frameCount] (absolute positions),
	// indices: Uint32Array (the stream's own connectivity, empty in glTF files) }.
	decodeFrames( stream ) {

		const result = withDecoder( stream, ( decoder, info ) => ( { info, frames: decodeRange( decoder, info, 0, info.frameCount, null ) } ) );
		result.indices = this.decodeConnectivity( stream, result.info.triangleCount );
		return result;

	},

	// Bytes of the wasm memory (every stream, decoder and buffer this module holds; it only grows).
	memoryBytes() {

		requireReady();
		return wasm.HEAPU8.byteLength;

	},

	// Opens a stream for random access, one frame per call, until close(): an HDMCStreamDecoder
	// { info, streamBytes, wasmBytes, decodeFrame(f, out?), decodeTarget(t, out?), frameInfo(f),
	// close() }. base (optional, vertexCount * 3 values): the glTF base decodeTarget subtracts.
	// Memory: the stream, a frame and the base in the wasm heap, plus the library decoder's
	// O(V) references; nothing grows with the frame count.
	openStream( stream, base ) {

		return new HDMCStreamDecoder( stream, base );

	},

	decodeConnectivity( stream, triangleCount ) {

		requireReady();
		if ( triangleCount === undefined ) triangleCount = this.readInfo( stream ).triangleCount;
		if ( triangleCount === 0 ) return new Uint32Array( 0 );
		const input = copyIn( stream );
		const out = wasm._malloc( triangleCount * 12 );
		try {

			if ( ! out ) throw new HDMCError( 'HDMC: out of memory', - 3 );
			check( wasm._hdmc_decode_connectivity( out, triangleCount * 3, input.ptr, input.size ) );
			return wasm.HEAPU32.slice( out >> 2, ( out >> 2 ) + triangleCount * 3 );

		} finally {

			wasm._free( out );
			wasm._free( input.ptr );

		}

	},

};

HDMCDecoder.ready = instantiate( new URL( 'hdmc.wasm', import.meta.url ) ).then( ( module ) => {

	wasm = module;

} );
