// The Web Worker HDMCMeshCache (hdmc-mesh-cache.mjs) decodes in: a module worker
// (new Worker(new URL('./hdmc-worker.mjs', import.meta.url), { type: 'module' })) holding one open
// HDMCStreamDecoder per stream, so the main thread never runs a decode and never waits for one.
// No three.js here.
//
// Messages in (one worker serves any number of caches, told apart by `id`):
//   { op: 'open', id, position: ArrayBuffer, base: Float32Array, normal?: ArrayBuffer, baseNormal?: Float32Array }
//       -> { op: 'opened', id, info, normalInfo, wasmBytes } or { op: 'error', id, message, code }
//   { op: 'decode', id, seq, target, position: ArrayBuffer, normal: ArrayBuffer | null }
//       -> { op: 'frame', id, seq, target, position, normal, ms, heapBytes } with both buffers transferred
//          back (the caller's slot buffers: nothing is allocated per frame on either side), or
//          { op: 'error', id, seq, target, message, code, position, normal }
//   { op: 'close', id }
// `target` is a glTF morph target: the decoded frame target + 1 minus the base, in float32 (what
// the expand-all plugin puts in morphAttributes). `ms` is the worker's own time for the decode
// of both streams, so it does not include the message round trip; heapBytes the size of the
// worker's wasm memory (the streams, the decoders' references, the frame buffers).
//
// Importing this module outside a worker installs nothing; handleMessage is then the same
// service, called directly (HDMCMeshCache's worker: false).

import { HDMCDecoder } from './hdmc-decoder.mjs';

const sessions = new Map(); // id -> { position: HDMCStreamDecoder, normal: HDMCStreamDecoder | null }
const now = () => ( typeof performance !== 'undefined' ? performance.now() : Date.now() );

function errorReply( m, e, extra ) {

	return [ { op: 'error', id: m.id, seq: m.seq, target: m.target, message: String( e && e.message || e ), code: e && e.code, ...extra }, [] ];

}

function open( m ) {

	const position = HDMCDecoder.openStream( new Uint8Array( m.position ), m.base );
	let normal = null;
	try {

		if ( m.normal ) normal = HDMCDecoder.openStream( new Uint8Array( m.normal ), m.baseNormal );
		if ( normal && ( normal.info.vertexCount !== position.info.vertexCount || normal.info.frameCount !== position.info.frameCount ) ) {

			throw new Error( `HDMC: the NORMAL stream has ${ normal.info.frameCount } frames of ${ normal.info.vertexCount } vertices, ` +
				`the POSITION stream ${ position.info.frameCount } of ${ position.info.vertexCount }` );

		}

	} catch ( e ) {

		position.close();
		if ( normal ) normal.close();
		throw e;

	}

	sessions.get( m.id )?.position.close();
	sessions.set( m.id, { position, normal } );
	return { op: 'opened', id: m.id, info: position.info, normalInfo: normal ? normal.info : null,
		wasmBytes: position.wasmBytes + ( normal ? normal.wasmBytes : 0 ) };

}

// Serves one message; returns [ reply, transfer ] or null (close).
export async function handleMessage( m ) {

	try {

		await HDMCDecoder.ready;

	} catch ( e ) {

		return errorReply( m, e, m.op === 'decode' ? { position: m.position, normal: m.normal } : {} );

	}

	if ( m.op === 'open' ) {

		try {

			return [ open( m ), [] ];

		} catch ( e ) {

			return errorReply( m, e );

		}

	}

	if ( m.op === 'close' ) {

		const s = sessions.get( m.id );
		if ( s ) {

			s.position.close();
			if ( s.normal ) s.normal.close();
			sessions.delete( m.id );

		}

		return null;

	}

	if ( m.op === 'decode' ) {

		const buffers = [ m.position, m.normal ].filter( Boolean );
		try {

			const s = sessions.get( m.id );
			if ( ! s ) throw new Error( `HDMCMeshCache worker: stream ${ m.id } is not open` );
			const start = now();
			s.position.decodeTarget( m.target, new Float32Array( m.position ) );
			if ( s.normal && m.normal ) s.normal.decodeTarget( m.target, new Float32Array( m.normal ) );
			const ms = now() - start;
			return [ { op: 'frame', id: m.id, seq: m.seq, target: m.target, position: m.position, normal: m.normal, ms,
				heapBytes: HDMCDecoder.memoryBytes() }, buffers ];

		} catch ( e ) {

			const [ reply ] = errorReply( m, e, { position: m.position, normal: m.normal } );
			return [ reply, buffers ];

		}

	}

	return errorReply( m, new Error( `HDMCMeshCache worker: unknown op ${ m.op }` ) );

}

const inWorker = typeof WorkerGlobalScope !== 'undefined' && globalThis instanceof WorkerGlobalScope; // eslint-disable-line no-undef
if ( inWorker ) {

	// Messages are served strictly in order: each waits for the one before (the decoder's state,
	// which makes the next frame cheap, depends on that order).
	let queue = Promise.resolve();
	globalThis.onmessage = ( event ) => {

		queue = queue.then( () => handleMessage( event.data ) ).then( ( r ) => {

			if ( r ) globalThis.postMessage( r[ 0 ], r[ 1 ] );

		} );

	};

}
