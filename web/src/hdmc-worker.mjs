// The Web Worker HDMCMeshCache (hdmc-mesh-cache.mjs) decodes in: a module worker
// (new Worker(new URL('./hdmc-worker.mjs', import.meta.url), { type: 'module' })) holding one open
// HDMCStreamDecoder per stream, so the main thread never runs a decode and never waits for one.
// No three.js here.
//
// Messages in (one worker serves any number of caches, told apart by `id`):
//   { op: 'open', id, position: ArrayBuffer, base: Float32Array, normal?: ArrayBuffer, baseNormal?: Float32Array,
//     decoders?: number (decoders per stream, default 1: see DecoderPool) }
//       -> { op: 'opened', id, info, normalInfo, wasmBytes, heapBytes } or { op: 'error', id, message, code }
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
// Importing this module outside a worker installs nothing; handleMessage (and idleStep) are then
// the same service, called directly (HDMCMeshCache's worker: false, which parks nothing).

import { HDMCDecoder } from './hdmc-decoder.mjs';

const sessions = new Map(); // id -> { position: DecoderPool, normal: DecoderPool | null }
const now = () => ( typeof performance !== 'undefined' ? performance.now() : Date.now() );

// Several decoders of one stream. The most recently used one follows the playback (the next
// frame is one frame's decode); in idle time the others are walked, one reference frame per
// step, to frames spaced F / count apart ("parked"), so that a seek to frame f is decoded by the
// decoder with the nearest position below f, through the chain from there, instead of from the
// stream's I frame: up to F / count frames of chain instead of up to F. Memory: count decoders
// (each O(V): the library's references, a frame, the base and a copy of the stream).
class DecoderPool {

	constructor( bytes, base, count ) {

		this.decoders = [];
		try {

			for ( let i = 0; i < Math.max( 1, count ); i ++ ) this.decoders.push( { d: HDMCDecoder.openStream( bytes, base ), pos: - 1, used: 0 } );

		} catch ( e ) {

			this.close();
			throw e;

		}

		this.info = this.decoders[ 0 ].d.info;
		this.tick = 0;
		this.references = null; // per frame: whether later frames may reference it (not a B frame)

	}

	get wasmBytes() {

		return this.decoders.reduce( ( sum, e ) => sum + e.d.wasmBytes, 0 );

	}

	// Frames of decoding to reach frame f from a decoder last at p (the chain back to p, or
	// from the I frame when f is behind p).
	static cost( p, f ) {

		return p === f ? 0 : p >= 0 && f > p ? f - p : f + 1;

	}

	decodeTarget( target, out ) {

		const f = target + 1;
		let best = null, bestCost = Infinity;
		for ( const e of this.decoders ) {

			const c = DecoderPool.cost( e.pos, f );
			if ( c < bestCost || ( c === bestCost && e.used > best.used ) ) {

				best = e;
				bestCost = c;

			}

		}

		best.d.decodeTarget( target, out );
		best.pos = f;
		best.used = ++ this.tick;
		return out;

	}

	// One step of parking (at most one frame decoded); false when every decoder is where it
	// should be. Parks: frames j * F / count for j = 1 .. count - 1; a decoder covers a park
	// when it is at the park or at the last reference frame before it (B frames are never
	// references, so a chain from there is as short). The playing decoder is left alone.
	idleStep() {

		const n = this.decoders.length, F = this.info.frameCount;
		if ( n < 2 || F < 2 * n ) return false;
		if ( ! this.nextReference ) {

			// nextReference[f]: the first reference frame after f (F when none).
			const d = this.decoders[ 0 ].d;
			this.nextReference = new Uint32Array( F + 1 );
			this.nextReference[ F ] = F;
			let next = F;
			for ( let f = F - 1; f >= 0; f -- ) {

				this.nextReference[ f ] = next;
				if ( d.frameInfo( f ).type !== 'B' ) next = f;

			}

			this.firstReference = next;

		}

		const after = ( p ) => ( p < 0 ? this.firstReference : this.nextReference[ p ] );
		const covers = ( e, park ) => e.pos >= 0 && e.pos <= park && after( e.pos ) > park;
		let playing = this.decoders[ 0 ];
		for ( const e of this.decoders ) if ( e.used > playing.used ) playing = e;
		const free = new Set( this.decoders.filter( ( e ) => e !== playing ) );
		const open = [];
		for ( let j = 1; j < n; j ++ ) {

			const park = Math.floor( j * F / n );
			const e = [ ...free ].find( ( x ) => covers( x, park ) );
			if ( e ) free.delete( e );
			else open.push( park );

		}

		if ( open.length === 0 || free.size === 0 ) return false;
		const park = open[ 0 ];
		// The free decoder with the least walk to it: the nearest below, else one that restarts.
		let best = null, bestWalk = Infinity;
		for ( const e of free ) {

			const walk = e.pos >= 0 && e.pos <= park ? park - e.pos : park + 1;
			if ( walk < bestWalk ) {

				best = e;
				bestWalk = walk;

			}

		}

		const next = best.pos > park ? this.firstReference : after( best.pos );
		best.d.decodeFrame( next, this._scratch || ( this._scratch = new Float32Array( this.info.vertexCount * 3 ) ) );
		best.pos = next;
		return true;

	}

	warmUp() {

		const e = this.decoders[ 0 ];
		e.d.decodeFrame( 0, this._scratch || ( this._scratch = new Float32Array( this.info.vertexCount * 3 ) ) );
		e.pos = 0;

	}

	close() {

		for ( const e of this.decoders ) e.d.close();
		this.decoders = [];

	}

}

function errorReply( m, e, extra ) {

	return [ { op: 'error', id: m.id, seq: m.seq, target: m.target, message: String( e && e.message || e ), code: e && e.code, ...extra }, [] ];

}

function open( m ) {

	const count = m.decoders || 1;
	const position = new DecoderPool( new Uint8Array( m.position ), m.base, count );
	let normal = null;
	try {

		if ( m.normal ) normal = new DecoderPool( new Uint8Array( m.normal ), m.baseNormal, count );
		if ( normal && ( normal.info.vertexCount !== position.info.vertexCount || normal.info.frameCount !== position.info.frameCount ) ) {

			throw new Error( `HDMC: the NORMAL stream has ${ normal.info.frameCount } frames of ${ normal.info.vertexCount } vertices, ` +
				`the POSITION stream ${ position.info.frameCount } of ${ position.info.vertexCount }` );

		}

		// The first decode builds the connectivity and the mesh predictor (O(T log T)): done
		// here, while the load waits anyway, so that neither the first frame shown nor an error
		// in the stream's first packet comes later.
		position.warmUp();
		if ( normal ) normal.warmUp();

	} catch ( e ) {

		position.close();
		if ( normal ) normal.close();
		throw e;

	}

	closeSession( m.id );
	sessions.set( m.id, { position, normal } );
	return { op: 'opened', id: m.id, info: position.info, normalInfo: normal ? normal.info : null,
		wasmBytes: position.wasmBytes + ( normal ? normal.wasmBytes : 0 ), heapBytes: HDMCDecoder.memoryBytes() };

}

function closeSession( id ) {

	const s = sessions.get( id );
	if ( ! s ) return;
	s.position.close();
	if ( s.normal ) s.normal.close();
	sessions.delete( id );

}

// One parking step over every open stream (see DecoderPool); false when there is nothing to do.
export function idleStep() {

	let worked = false;
	for ( const s of sessions.values() ) {

		if ( s.position.idleStep() ) worked = true;
		if ( s.normal && s.normal.idleStep() ) worked = true;

	}

	return worked;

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

		closeSession( m.id );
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
	// which makes the next frame cheap, depends on that order). Parking steps run only while no
	// message waits, one frame decode at a time, so a request waits for at most one of them.
	let queue = Promise.resolve(), waiting = 0, idleQueued = false;
	const idle = () => {

		idleQueued = false;
		if ( waiting === 0 && idleStep() ) schedule();

	};

	const schedule = () => {

		if ( ! idleQueued ) {

			idleQueued = true;
			setTimeout( idle, 0 );

		}

	};

	globalThis.onmessage = ( event ) => {

		waiting ++;
		queue = queue.then( () => handleMessage( event.data ) ).then( ( r ) => {

			waiting --;
			if ( r ) globalThis.postMessage( r[ 0 ], r[ 1 ] );
			schedule();

		} );

	};

}
