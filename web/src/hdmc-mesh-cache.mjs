// HDMCMeshCache: streaming playback of an EXT_hdmc_morph_compression mesh cache in three.js.
//
//   const cache = new HDMCMeshCache( mesh, { stream, normalStream } ); // or GLTFHDMCExtension's streaming option
//   await cache.ready;
//   // each frame, after mixer.update( dt ) and before renderer.render():
//   cache.update();                       // or HDMCMeshCache.updateAll( scene )
//
// Instead of expanding every frame into morph targets (frames x vertices x 12 bytes), the mesh
// keeps ONE position buffer (and one normal buffer when there is a NORMAL stream) and the
// compressed stream. A Web Worker (hdmc-worker.mjs) holds one open libhdmc decoder per stream
// and decodes, on request, the morph targets the animation needs; the main thread never decodes
// and never waits: until a requested target arrives it keeps showing the last complete frame.
// Memory is O(V): the base, the shown buffer and `slots` decoded targets per attribute, plus the
// stream and the decoder's reference frames (hdmc_decoder_memory) in the worker.
//
// What is shown: the mesh keeps mesh.morphTargetInfluences (one per glTF target, as three.js
// would give it), so an AnimationMixer playing the file's `weights` channel, or any code setting
// influences, drives it unchanged. update() blends the targets whose influence is not 0:
//
//     position = base + w_a * T_a + w_b * T_b (+ ... in ascending target order)
//
// evaluated in binary64 and stored in float32, where T_t is the glTF morph target t (decoded
// frame t + 1 minus the base, in float32: bit for bit the target the expand-all plugin and
// `hdmc decode` write). It is the sum three.js's morph shader forms for the same influences,
// except that the shader adds in float32 on the GPU: the two agree to float rounding. A mesh
// cache's weights channel is one-hot per key with LINEAR interpolation, so at a key exactly one
// target has weight 1 (the key's frame: position = fl32(base + T)) and between keys k and k+1
// two have weights 1 - a and a: linear interpolation between the two frames, as the glTF file
// defines it. STEP and CUBICSPLINE samplers, or blend shapes (several weights at once), go
// through the same sum with more targets per update (each costs a decode; only LINEAR mesh
// caches are tested).
//
// Random access: the worker's decoder holds the references later frames need, so the next frame
// of a playback costs one frame's decode; any other frame (a seek, a loop back to the start) is
// decoded through its reference chain: as many frame decodes as the chain is long, in the
// worker. The chain starts at the stream's I frame (or the nearest LTR frame still held), or,
// with seekDecoders > 1, at the nearest of the worker's other decoders, which it parks in idle
// time at frames F / seekDecoders apart. Requests are at most four in flight, each into a slot
// buffer of its own (the shown buffer is never written by the worker: double buffering), so a
// seek storm never queues up much stale work.
//
// Why the mesh keeps influences rather than a frame index: the mixer's LINEAR interpolation of
// the one-hot weights already is the frame blend, for any time, loop mode or time scale, so
// following the influences shows exactly the animation the file defines, with no second copy
// of the clip's timing here.

import { BufferAttribute, DynamicDrawUsage } from 'three';
import { handleMessage } from './hdmc-worker.mjs';

const caches = new WeakMap(); // mesh -> HDMCMeshCache
const MAX_IN_FLIGHT = 4;

// The decoding service: a module worker shared by every cache of the page, or the same code on
// this thread (worker: false, or no Worker in this engine), behind the same messages.
let sharedWorker = null, sharedRefs = 0;
const routes = new Map(); // cache id -> cache
let nextId = 1;
const listening = new WeakSet(); // Workers the caller passed in that already route to us

function dispatch( data ) {

	const cache = routes.get( data.id );
	if ( cache ) cache._onMessage( data );

}

function acquireWorker() {

	if ( ! sharedWorker ) {

		sharedWorker = new Worker( new URL( './hdmc-worker.mjs', import.meta.url ), { type: 'module', name: 'hdmc-mesh-cache' } );
		sharedWorker.onmessage = ( event ) => dispatch( event.data );
		sharedWorker.onerror = ( event ) => {

			for ( const cache of routes.values() ) if ( cache._port === sharedWorker ) cache._fail( new Error( `HDMCMeshCache: worker failed: ${ event.message || 'cannot load hdmc-worker.mjs' }` ) );

		};

	}

	sharedRefs ++;
	return sharedWorker;

}

function releaseWorker() {

	if ( -- sharedRefs === 0 && sharedWorker ) {

		sharedWorker.terminate();
		sharedWorker = null;

	}

}

// The worker's messages served on this thread, still asynchronously and in order.
class InlinePort {

	constructor() {

		this._queue = Promise.resolve();

	}

	postMessage( message ) {

		this._queue = this._queue.then( () => handleMessage( message ) ).then( ( r ) => {

			if ( r ) setTimeout( () => dispatch( r[ 0 ] ), 0 );

		} );

	}

}

function vectors( attribute ) {

	const out = new Float32Array( attribute.count * 3 );
	for ( let i = 0; i < attribute.count; i ++ ) {

		out[ 3 * i ] = attribute.getX( i );
		out[ 3 * i + 1 ] = attribute.getY( i );
		out[ 3 * i + 2 ] = attribute.getZ( i );

	}

	return out;

}

// The blend of the header comment into out: base + sum of w * T over the active targets.
function blend( out, base, active ) {

	const n = out.length;
	if ( active.length === 0 ) {

		out.set( base );

	} else if ( active.length === 1 ) {

		const w = active[ 0 ].w, a = active[ 0 ].data;
		for ( let i = 0; i < n; i ++ ) out[ i ] = base[ i ] + w * a[ i ];

	} else if ( active.length === 2 ) {

		const wa = active[ 0 ].w, a = active[ 0 ].data, wb = active[ 1 ].w, b = active[ 1 ].data;
		for ( let i = 0; i < n; i ++ ) out[ i ] = base[ i ] + wa * a[ i ] + wb * b[ i ];

	} else {

		for ( let i = 0; i < n; i ++ ) {

			let s = base[ i ];
			for ( let j = 0; j < active.length; j ++ ) s += active[ j ].w * active[ j ].data[ i ];
			out[ i ] = s;

		}

	}

}

export class HDMCMeshCache {

	// The cache playing a mesh, or undefined.
	static of( mesh ) {

		return caches.get( mesh );

	}

	// update() for every cache under root (e.g. gltf.scene); returns how many show their influences.
	static updateAll( root ) {

		let current = 0;
		root.traverse( ( o ) => {

			const c = caches.get( o );
			if ( c && c.update() ) current ++;

		} );
		return current;

	}

	// mesh: a Mesh whose geometry has POSITION (and NORMAL for normalStream); its position (and
	//   normal) attribute is replaced by a float32 buffer the cache writes, and it gets
	//   morphTargetInfluences (options.influences, else zeros) of one entry per target.
	// options.stream: the POSITION stream (bytes); options.normalStream: the NORMAL stream (optional)
	// options.base, options.baseNormal: the glTF base the targets are relative to (vertexCount * 3
	//   floats); default: the geometry's attributes as they are.
	// options.reference: what the POSITION stream's targets are decoded against when not the base
	//   (a delta stream's frame 0); the shown positions are still base + targets.
	// options.worker: true (default: the shared module worker), false (decode on this thread,
	//   asynchronously), or a Worker running hdmc-worker.mjs
	// options.slots: decoded targets kept per attribute (default 8: the two a blend of neighbouring
	//   keys needs, the rest prefetched or in flight)
	// options.prefetch: targets decoded ahead in the playback direction at least (default 1; more
	//   when the playback advances more than a key per update, as the free slots allow)
	// options.onDecode: called with { target, ms, seek } for every target the worker decoded
	// options.seekDecoders: decoders per stream in the worker (default 1; always 1 with worker:
	//   false): with more, in idle time all but the playing one are parked at frames
	//   F / seekDecoders apart, so a seek decodes a reference chain of at most about
	//   F / seekDecoders frames (see hdmc-worker.mjs); each costs the library decoder's O(V)
	//   memory and a copy of the stream, and parking competes with playback for the worker
	constructor( mesh, options = {} ) {

		if ( ! mesh || ! mesh.isMesh || ! mesh.geometry.attributes.position ) throw new Error( 'HDMCMeshCache: needs a Mesh with a position attribute' );
		if ( ! options.stream ) throw new Error( 'HDMCMeshCache: options.stream (the POSITION stream) missing' );
		const geometry = mesh.geometry;
		if ( options.normalStream && ! geometry.attributes.normal ) throw new Error( 'HDMCMeshCache: a NORMAL stream but no normal attribute' );
		this.mesh = mesh;
		this.id = nextId ++;
		this.slotCount = Math.max( 3, options.slots || 8 );
		this.prefetch = options.prefetch === undefined ? 1 : Math.max( 0, options.prefetch | 0 );
		this.onDecode = options.onDecode || null;
		this.seekDecoders = Math.max( 1, options.seekDecoders === undefined ? 1 : options.seekDecoders | 0 );
		this.info = null;
		this.error = null;
		this.stats = { updates: 0, current: 0, stale: 0, decoded: 0, decodeMs: 0, maxDecodeMs: 0, seeks: 0, wasmBytes: 0, bufferBytes: 0, workerHeapBytes: 0 };

		this._base = options.base ? Float32Array.from( options.base ) : vectors( geometry.attributes.position );
		const position = new BufferAttribute( Float32Array.from( this._base ), 3 ).setUsage( DynamicDrawUsage );
		position.name = geometry.attributes.position.name;
		geometry.setAttribute( 'position', position );
		this._position = position;
		this._baseNormal = null;
		this._normal = null;
		if ( options.normalStream ) {

			this._baseNormal = options.baseNormal ? Float32Array.from( options.baseNormal ) : vectors( geometry.attributes.normal );
			const normal = new BufferAttribute( Float32Array.from( this._baseNormal ), 3 ).setUsage( DynamicDrawUsage );
			normal.name = geometry.attributes.normal.name;
			geometry.setAttribute( 'normal', normal );
			this._normal = normal;

		}

		const n = this._base.length;
		this._slots = [];
		for ( let s = 0; s < this.slotCount; s ++ ) {

			this._slots.push( { target: - 1, state: 'free', used: 0, position: new Float32Array( n ), normal: this._normal ? new Float32Array( n ) : null } );

		}

		this.stats.bufferBytes = ( n * 4 ) * ( 2 + this.slotCount ) * ( this._normal ? 2 : 1 );
		this._tick = 0;
		this._seq = 0;
		this._inFlight = 0;
		this._lastDecoded = - 1; // the target the worker's decoder last decoded (its position in the stream)
		this._wanted = null; // { key, active: [{ t, w }] } of the last update()
		this._shownKey = null;
		this._direction = 1;
		this._stride = 0;
		this._lastMax = - 1;
		this._waiters = [];

		if ( options.worker === false || ( options.worker === undefined || options.worker === true ) && typeof Worker === 'undefined' ) {

			this._port = new InlinePort();
			this._ownsWorker = false;
			this.seekDecoders = 1; // parking would decode on this thread

		} else if ( options.worker && options.worker !== true ) {

			this._port = options.worker;
			this._ownsWorker = false;
			if ( ! listening.has( this._port ) ) {

				listening.add( this._port );
				this._port.addEventListener( 'message', ( event ) => dispatch( event.data ) );

			}

		} else {

			this._port = acquireWorker();
			this._ownsWorker = true;

		}

		routes.set( this.id, this );
		caches.set( mesh, this );

		const influences = options.influences;
		this.ready = new Promise( ( resolve, reject ) => {

			this._opened = { resolve, reject };

		} ).then( ( reply ) => {

			if ( this._base.length !== reply.info.vertexCount * 3 ) {

				const e = new Error( `HDMCMeshCache: the stream has ${ reply.info.vertexCount } vertices, the mesh ${ this._base.length / 3 }` );
				this._fail( e );
				throw e;

			}

			this.info = reply.info;
			this.stats.wasmBytes = reply.wasmBytes;
			this.stats.workerHeapBytes = Math.max( this.stats.workerHeapBytes, reply.heapBytes || 0 );
			this.targetCount = this.info.frameCount - 1;
			if ( ! mesh.morphTargetInfluences || mesh.morphTargetInfluences.length !== this.targetCount ) {

				mesh.morphTargetInfluences = new Array( this.targetCount ).fill( 0 );
				if ( influences ) for ( let t = 0; t < this.targetCount && t < influences.length; t ++ ) mesh.morphTargetInfluences[ t ] = influences[ t ];

			}

			if ( ! mesh.morphTargetDictionary ) mesh.morphTargetDictionary = {};
			return this;

		} );

		const streamCopy = ( bytes ) => {

			const view = bytes instanceof Uint8Array ? bytes : ArrayBuffer.isView( bytes ) ? new Uint8Array( bytes.buffer, bytes.byteOffset, bytes.byteLength ) : new Uint8Array( bytes );
			return view.slice().buffer;

		};

		const message = { op: 'open', id: this.id, position: streamCopy( options.stream ), base: options.reference ? Float32Array.from( options.reference ) : this._base, decoders: this.seekDecoders };
		if ( options.normalStream ) Object.assign( message, { normal: streamCopy( options.normalStream ), baseNormal: this._baseNormal } );
		this._port.postMessage( message, [ message.position, ...( message.normal ? [ message.normal ] : [] ) ] );

	}

	// Reads the mesh's morphTargetInfluences and shows them if their targets are decoded;
	// otherwise requests them (and the next ones in the playback direction) and keeps showing
	// the last complete frame. Returns true when the geometry shows the current influences.
	update() {

		if ( ! this.info || this.error ) return false;
		this.stats.updates ++;
		const influences = this.mesh.morphTargetInfluences;
		const active = [];
		let key = '';
		for ( let t = 0; t < this.targetCount; t ++ ) {

			const w = influences[ t ];
			if ( w !== 0 && w !== undefined ) {

				active.push( { t, w } );
				key += t + ':' + w + ',';

			}

		}

		if ( active.length > this.slotCount - 1 ) this._grow( active.length + 1 + this.prefetch );
		if ( active.length ) {

			// Playback direction and speed (keys per update, smoothed), for the prefetch.
			const max = active[ active.length - 1 ].t;
			if ( this._lastMax >= 0 ) {

				// A jump further than the slots hold is a seek: neither a speed nor a direction
				// (prefetching backwards after a seek back would cost a reference chain per target).
				const jump = Math.abs( max - this._lastMax );
				if ( jump > this.slotCount ) {

					this._stride = 1;
					this._direction = 1;

				} else {

					if ( jump ) this._direction = max > this._lastMax ? 1 : - 1;
					this._stride = 0.7 * this._stride + 0.3 * jump;

				}

			}

			this._lastMax = max;

		}

		this._wanted = { key, active };
		const shown = this._show();
		if ( shown ) this.stats.current ++;
		else this.stats.stale ++;
		this._pump();
		return shown;

	}

	// Resolves once the geometry shows the influences of the last update() (for tests and for
	// code that must not render a stale frame, e.g. before a screenshot).
	current() {

		if ( this.error ) return Promise.reject( this.error );
		if ( this._wanted && this._shownKey === this._wanted.key ) return Promise.resolve( this );
		return new Promise( ( resolve, reject ) => this._waiters.push( { resolve, reject } ) );

	}

	// Stops the decoding; the geometry keeps the last frame shown.
	dispose() {

		if ( this._disposed ) return;
		this._disposed = true;
		this._port.postMessage( { op: 'close', id: this.id } );
		routes.delete( this.id );
		caches.delete( this.mesh );
		if ( this._ownsWorker ) releaseWorker();
		for ( const w of this._waiters ) w.reject( new Error( 'HDMCMeshCache: disposed' ) );
		this._waiters = [];

	}

	_grow( count ) {

		const n = this._base.length;
		while ( this._slots.length < count ) this._slots.push( { target: - 1, state: 'free', used: 0, position: new Float32Array( n ), normal: this._normal ? new Float32Array( n ) : null } );
		this.slotCount = this._slots.length;

	}

	_slotOf( t ) {

		return this._slots.find( ( s ) => s.target === t && s.state !== 'free' );

	}

	// Blends the wanted influences if all their targets are here; true when shown.
	_show() {

		const wanted = this._wanted;
		if ( ! wanted ) return false;
		if ( this._shownKey === wanted.key ) return true;
		const parts = [], normals = [];
		for ( const { t, w } of wanted.active ) {

			const slot = this._slotOf( t );
			if ( ! slot || slot.state !== 'ready' ) return false;
			slot.used = ++ this._tick;
			parts.push( { w, data: slot.position } );
			if ( this._normal ) normals.push( { w, data: slot.normal } );

		}

		blend( this._position.array, this._base, parts );
		this._position.needsUpdate = true;
		if ( this._normal ) {

			blend( this._normal.array, this._baseNormal, normals );
			this._normal.needsUpdate = true;

		}

		this._shownKey = wanted.key;
		const waiters = this._waiters;
		this._waiters = [];
		for ( const w of waiters ) w.resolve( this );
		return true;

	}

	// Sends the decode requests the wanted influences (then the prefetch) need, at most
	// MAX_IN_FLIGHT at a time.
	_pump() {

		if ( ! this._wanted || this.error || this._disposed ) return;
		const need = this._wanted.active.map( ( a ) => a.t );
		if ( need.length ) {

			// The targets the next updates will want: the next `prefetch` ones, then the wanted ones
			// moved on by 1, 2, 3 times the current speed (keys per update, both roundings), as
			// the free slots allow (one stays free for a seek), requested in playback order: that
			// keeps the worker's decoder on its cheap path (the next frame from the references it
			// holds; going back means a new reference chain).
			const active = need.slice(), room = this.slotCount - active.length - 1;
			const speed = Math.max( 1, this._stride ), d = this._direction;
			const edge = d > 0 ? active[ active.length - 1 ] : active[ 0 ];
			const ahead = new Set();
			const add = ( t ) => t >= 0 && t < this.targetCount && ! active.includes( t ) && ahead.size < room && ahead.add( t );
			for ( let k = 1; k <= this.prefetch; k ++ ) add( edge + d * k );
			for ( let j = 1; j <= 3; j ++ ) for ( const step of [ Math.floor( j * speed ), Math.ceil( j * speed ) ] ) for ( const a of active ) add( a + d * step );
			need.push( ...[ ...ahead ].sort( ( x, y ) => d * ( x - y ) ) );

		}

		const keep = new Set( need );
		for ( const t of need ) {

			if ( this._inFlight >= MAX_IN_FLIGHT ) return;
			if ( this._slotOf( t ) ) continue;
			// The least recently used slot that holds nothing wanted and is not in flight.
			let victim = null;
			for ( const s of this._slots ) {

				if ( s.state === 'pending' || ( s.state === 'ready' && keep.has( s.target ) ) ) continue;
				const rank = s.state === 'free' ? - 1 : s.used;
				if ( ! victim || rank < victim.rank ) victim = { slot: s, rank };

			}

			if ( ! victim ) return;
			this._request( victim.slot, t );

		}

	}

	_request( slot, t ) {

		slot.target = t;
		slot.state = 'pending';
		slot.seq = ++ this._seq;
		slot.seek = t !== this._lastDecoded + 1;
		this._lastDecoded = t;
		this._inFlight ++;
		const message = { op: 'decode', id: this.id, seq: slot.seq, target: t, position: slot.position.buffer, normal: slot.normal ? slot.normal.buffer : null };
		this._port.postMessage( message, [ message.position, ...( message.normal ? [ message.normal ] : [] ) ] );

	}

	_fail( error ) {

		if ( this.error ) return;
		this.error = error;
		if ( this._opened ) this._opened.reject( error );
		for ( const w of this._waiters ) w.reject( error );
		this._waiters = [];

	}

	_onMessage( m ) {

		if ( m.op === 'opened' ) {

			this._opened.resolve( m );
			return;

		}

		const slot = m.seq !== undefined ? this._slots.find( ( s ) => s.seq === m.seq && s.state === 'pending' ) : null;
		if ( slot ) {

			this._inFlight --;
			// The buffers come back whatever happened.
			if ( m.position ) slot.position = new Float32Array( m.position );
			if ( m.normal ) slot.normal = new Float32Array( m.normal );

		}

		if ( m.op === 'error' ) {

			if ( slot ) slot.state = 'free', slot.target = - 1;
			const e = new Error( `HDMCMeshCache: ${ m.message }` );
			e.code = m.code;
			this._fail( e );
			return;

		}

		if ( m.op === 'frame' && slot ) {

			slot.state = 'ready';
			slot.used = ++ this._tick;
			const s = this.stats;
			s.decoded ++;
			s.decodeMs += m.ms;
			if ( m.ms > s.maxDecodeMs ) s.maxDecodeMs = m.ms;
			if ( slot.seek ) s.seeks ++;
			if ( m.heapBytes > s.workerHeapBytes ) s.workerHeapBytes = m.heapBytes;
			if ( this.onDecode ) this.onDecode( { target: m.target, ms: m.ms, seek: slot.seek } );
			this._show();
			this._pump();

		}

	}

}

