// EXT_hdmc_morph_compression for glTF Transform (gltf_ext/EXT_hdmc_morph_compression/README.md),
// with the libhdmc decoder and encoder compiled to WebAssembly.
//
//   import { NodeIO } from '@gltf-transform/core';
//   import { EXTHDMCMorphCompression, hdmc, ready } from 'hdmc-three/gltf-transform';
//   await ready;
//   const io = new NodeIO().registerExtensions( [ EXTHDMCMorphCompression ] );
//   const doc = await io.read( 'in.glb' );          // compressed targets come back as plain ones
//   await doc.transform( hdmc( { step: 0.001 } ) ); // mark morph primitives for compression
//   await io.write( 'out.glb', doc );               // encoded here, as `hdmc encode` would
//
// Reading decodes every compressed primitive's streams into ordinary accessors (POSITION targets,
// NORMAL / TANGENT targets named in "attributes", and with "base": true the POSITION and indices
// the stream supplies), so every glTF Transform function sees a plain document. The extension
// stays in the document, as glTF Transform's own KHR_draco_mesh_compression and
// EXT_meshopt_compression do: each such primitive gets an HDMCPrimitiveSettings holding the
// settings read from its streams (step, structure, mode, ... from the stream header; base flag,
// attribute streams from the extension object), the stream bytes and a fingerprint of what they
// decoded to. Writing then gives every marked primitive a stream: an untouched one (same base,
// indices and targets, bit for bit, and the settings as read) its original stream bytes, a
// changed one (weld, transforms, ...) a new stream coded with the settings read from the file,
// and a primitive hdmc() marked one coded with the native encoder's choices
// (gltf_ext/gltf_codec.cpp, compress_doc): one step per mesh
// (bounding-box diagonal of all its frames / 1000 unless given), the smallest of the five
// structures unless one is given, best mode, NORMAL / TANGENT streams at step 1/128, targets
// written as accessors without data (one shared accessor per attribute where they are pure
// placeholders) with min/max rounded outward to 2 digits, and the base taken from the stream
// for every indexed triangle primitive whose POSITION and indices no other primitive uses, when
// KHR_draco_mesh_compression is not used (the CLI's takes_stream_base; its other attributes are
// written as the document says: with EXT_meshopt_compression when the document uses it, which
// hdmc({ meshopt: EXTMeshoptCompression }) arranges).
// For the same plain input and options the streams are byte for byte `hdmc encode`'s.

import { Extension, ExtensionProperty, GLB_BUFFER, PropertyType } from '@gltf-transform/core';
import { HDMCDecoder } from './hdmc-decoder.mjs';
import { HDMCEncoder } from './hdmc-encoder.mjs';

const NAME = 'EXT_hdmc_morph_compression';
const DRACO = 'KHR_draco_mesh_compression';
const STREAM_ATTRIBUTES = [ 'NORMAL', 'TANGENT' ];
const MESHOPT = 'EXT_meshopt_compression';
const STRUCTURES = [ 'ipp', 'ibp', 'ltr', 'hmocc', 'base' ];
// hdmc_mode, hdmc_predictor, hdmc_k_source, hdmc_bipred as HDMCEncoder names them.
const MODES = [ 'paper', 'best' ], PREDICTORS = [ 'zero', 'first' ], K_SOURCES = [ 'indices', 'values' ],
	BIPREDS = [ 'average', 'distance' ];
const TRIANGLES = 4;
const FLOAT = 5126, BYTE = 5120, UNSIGNED_BYTE = 5121, SHORT = 5122, UNSIGNED_SHORT = 5123, UNSIGNED_INT = 5125;

// Resolves once the WASM decoder and encoder are loaded; reading and writing need it.
export const ready = Promise.all( [ HDMCDecoder.ready, HDMCEncoder.ready ] ).then( () => {} );
let loaded = false;
ready.then( () => {

	loaded = true;

}, () => {} ); // a failed load is reported to whoever awaits ready, and by requireLoaded()

function requireLoaded() {

	if ( ! loaded ) throw new Error( `[${ NAME }] the WASM codec is not loaded yet: await ready first` );

}

// ------------------------------------------------------------------------------------------------
// Values, as the native glTF layer reads and stores them (gltf_doc.cpp)

// An accessor's values as doubles: normalized integers scaled as read_component does.
function readValues( accessor ) {

	const array = accessor.getArray();
	const out = new Float64Array( array.length );
	const n = accessor.getNormalized();
	const ct = accessor.getComponentType();
	for ( let i = 0; i < array.length; i ++ ) {

		const v = array[ i ];
		out[ i ] = ! n ? v
			: ct === BYTE ? Math.max( v / 127, - 1 )
				: ct === UNSIGNED_BYTE ? v / 255
					: ct === SHORT ? Math.max( v / 32767, - 1 )
						: ct === UNSIGNED_SHORT ? v / 65535 : v;

	}

	return out;

}

// The x, y, z of each element (VEC3, or VEC4 tangents whose w is not morphed), as floats.
function xyz( values, count, components ) {

	const out = new Float32Array( count * 3 );
	for ( let i = 0; i < count; i ++ ) for ( let c = 0; c < 3; c ++ ) out[ i * 3 + c ] = values[ i * components + c ];
	return out;

}

const TYPED = { [ FLOAT ]: Float32Array, [ BYTE ]: Int8Array, [ UNSIGNED_BYTE ]: Uint8Array, [ SHORT ]: Int16Array,
	[ UNSIGNED_SHORT ]: Uint16Array, [ UNSIGNED_INT ]: Uint32Array };

// Floats in a component type (KHR_mesh_quantization: scale if normalized, round half away from
// zero, clamp), as pack_components stores them.
function storeValues( values, componentType, normalized ) {

	if ( componentType === FLOAT ) return Float32Array.from( values );
	const range = {
		[ BYTE ]: [ 127, - 128, 127 ], [ UNSIGNED_BYTE ]: [ 255, 0, 255 ], [ SHORT ]: [ 32767, - 32768, 32767 ],
		[ UNSIGNED_SHORT ]: [ 65535, 0, 65535 ], [ UNSIGNED_INT ]: [ 1, 0, 4294967295 ] }[ componentType ];
	if ( ! range ) throw new Error( `[${ NAME }] unsupported component type ${ componentType }` );
	const scale = normalized && componentType !== UNSIGNED_INT ? range[ 0 ] : 1;
	const out = new TYPED[ componentType ]( values.length );
	for ( let i = 0; i < values.length; i ++ ) {

		const x = values[ i ] * scale;
		const r = Math.sign( x ) * Math.round( Math.abs( x ) );
		out[ i ] = Math.min( range[ 2 ], Math.max( range[ 1 ], r ) );

	}

	return out;

}

// v rounded to 2 significant digits away from the values it bounds (gltf_doc.cpp round_outward).
// 10^k is taken from its decimal literal, correctly rounded as the C library's pow is.
function roundOutward( v, up ) {

	if ( v === 0 || ! Number.isFinite( v ) ) return v;
	const scale = Number( '1e' + ( 1 - Math.floor( Math.log10( Math.abs( v ) ) ) ) );
	let r = ( up ? Math.ceil( v * scale ) : Math.floor( v * scale ) ) / scale;
	if ( up ? r < v : r > v ) r = ( up ? Math.ceil( v * scale ) + 1 : Math.floor( v * scale ) - 1 ) / scale;
	return r;

}

function bounds( values, components = 3 ) {

	const min = new Array( components ).fill( Infinity ), max = new Array( components ).fill( - Infinity );
	for ( let i = 0; i < values.length; i ++ ) {

		const c = i % components;
		if ( values[ i ] < min[ c ] ) min[ c ] = values[ i ];
		if ( values[ i ] > max[ c ] ) max[ c ] = values[ i ];

	}

	return { min, max };

}

function diagonal( p ) {

	const { min, max } = bounds( p );
	let s = 0;
	for ( let a = 0; a < 3 && p.length; a ++ ) s += ( max[ a ] - min[ a ] ) * ( max[ a ] - min[ a ] );
	return Math.sqrt( s );

}

function parentsBut( property, root ) {

	return property.listParents().filter( ( p ) => p !== root );

}

// ------------------------------------------------------------------------------------------------
// What one primitive becomes

// The frames of a primitive marked for compression: frame 0 = base, frame t + 1 = base + target
// t, in float32 as read_frames computes them. Throws on what the native encoder refuses.
function primitiveFrames( prim, where ) {

	if ( prim.getMode() !== TRIANGLES ) throw new Error( `${ where }: mode ${ prim.getMode() }: only triangle lists can be compressed` );
	const position = prim.getAttribute( 'POSITION' );
	if ( ! position ) throw new Error( `${ where }: morph targets but no POSITION attribute` );
	if ( position.getType() !== 'VEC3' ) throw new Error( `${ where }.attributes.POSITION: not VEC3` );
	const V = position.getCount();
	const targets = prim.listTargets();
	const T = targets.length;
	const base = Float32Array.from( readValues( position ) );
	const indexAccessor = prim.getIndices();
	let indices;
	if ( indexAccessor ) {

		indices = Uint32Array.from( indexAccessor.getArray() );
		for ( let i = 0; i < indices.length; i ++ ) {

			if ( indices[ i ] >= V ) throw new Error( `${ where }.indices: index ${ indices[ i ] } >= vertex count ${ V }` );

		}

	} else {

		indices = new Uint32Array( V ).map( ( _, i ) => i );

	}

	if ( indices.length % 3 ) throw new Error( `${ where }: ${ indices.length } indices is not a whole number of triangles` );
	const n = V * 3;
	const frames = new Float32Array( ( T + 1 ) * n );
	frames.set( base );
	targets.forEach( ( target, t ) => {

		for ( const semantic of target.listSemantics() ) {

			if ( target.getAttribute( semantic ).getCount() !== V ) throw new Error( `${ where }.targets[${ t }].${ semantic }: not ${ V } vertices` );

		}

		const f = frames.subarray( ( t + 1 ) * n, ( t + 2 ) * n );
		f.set( base );
		const acc = target.getAttribute( 'POSITION' );
		if ( ! acc ) return;
		if ( acc.getType() !== 'VEC3' ) throw new Error( `${ where }.targets[${ t }].POSITION: not VEC3` );
		const delta = readValues( acc );
		for ( let i = 0; i < n; i ++ ) f[ i ] = f[ i ] + delta[ i ]; // float(double + double)

	} );
	return { V, T, n, base, indices, frames, position, indexAccessor, targets };

}

function hasPositionTarget( prim ) {

	return prim.listTargets().some( ( t ) => t.getAttribute( 'POSITION' ) );

}

// Whether the primitive is one the extension codes (the native encoder's morph_prims rule).
function eligible( prim ) {

	return prim.listTargets().length > 0 && prim.getMode() === TRIANGLES && prim.getAttribute( 'POSITION' ) && hasPositionTarget( prim );

}

// Encoder options of hdmc() that go to the codec.
function codecOptions( o ) {

	const { step, rms, structure, base, normals, normalStep, sparseWeights, meshopt, ...codec } = o;
	return codec;

}

// Encodes frames with the given structure, or the smallest of the five (first wins a tie).
function encodeFrames( plan, step, options, carryTriangles ) {

	const candidates = options.structure === undefined ? STRUCTURES : [ options.structure ];
	let best = null;
	for ( const structure of candidates ) {

		const r = HDMCEncoder.encode( plan.frames, plan.V, carryTriangles ? plan.indices : [],
			{ ...codecOptions( options ), step, structure, reconstruction: true } );
		if ( ! best || r.stream.length < best.stream.length ) best = { ...r, structure };

	}

	return best;

}

// Everything a primitive's compression writes: streams, reconstructions, placeholder bounds.
function encodePrimitive( plan, step, options, streamBase ) {

	const mode = options.mode === undefined ? 'best' : options.mode;
	const enc = encodeFrames( plan, step, options, mode === 'best' || streamBase );
	const { V, T, n } = plan;
	const base = streamBase ? enc.reconstruction.slice( 0, n ) : plan.base;
	const deltas = [];
	let sumSq = 0, samples = 0;
	for ( let t = 0; t < T; t ++ ) {

		const rec = enc.reconstruction.subarray( ( t + 1 ) * n, ( t + 2 ) * n );
		const d = new Float32Array( n );
		for ( let k = 0; k < n; k ++ ) d[ k ] = rec[ k ] - base[ k ];
		deltas.push( d );
		if ( ! plan.targets[ t ].getAttribute( 'POSITION' ) ) continue;
		const original = plan.frames.subarray( ( t + 1 ) * n, ( t + 2 ) * n );
		for ( let p = 0; p < V; p ++ ) {

			let e2 = 0;
			for ( let a = 0; a < 3; a ++ ) {

				const e = Math.fround( base[ p * 3 + a ] + d[ p * 3 + a ] ) - original[ p * 3 + a ];
				e2 += e * e;

			}

			sumSq += e2;
			samples ++;

		}

	}

	const result = { stream: enc.stream, structure: enc.structure, step, base, deltas, sumSq, samples, attributes: {} };
	if ( options.normals === 'keep' ) return result;
	const normalStep = options.normalStep === undefined ? 1 / 128 : options.normalStep;
	for ( const name of STREAM_ATTRIBUTES ) {

		const accs = plan.targets.map( ( t ) => t.getAttribute( name ) );
		if ( ! accs.some( Boolean ) ) continue;
		const baseAccessor = plan.position && plan.prim.getAttribute( name );
		if ( ! baseAccessor ) throw new Error( `${ plan.where }: ${ name } morph targets but no ${ name } attribute` );
		const components = baseAccessor.getElementSize();
		if ( components < 3 ) throw new Error( `${ plan.where }.attributes.${ name }: not VEC3 or VEC4` );
		const baseAttr = xyz( readValues( baseAccessor ), V, components );
		const frames = new Float32Array( ( T + 1 ) * n );
		frames.set( baseAttr );
		accs.forEach( ( acc, t ) => {

			const f = frames.subarray( ( t + 1 ) * n, ( t + 2 ) * n );
			f.set( baseAttr );
			if ( ! acc ) return;
			if ( acc.getType() !== 'VEC3' ) throw new Error( `${ plan.where }.targets[${ t }].${ name }: not VEC3` );
			const delta = readValues( acc );
			for ( let k = 0; k < n; k ++ ) f[ k ] = baseAttr[ k ] + delta[ k ];

		} );
		const r = HDMCEncoder.encode( frames, V, mode === 'best' ? plan.indices : [],
			{ ...codecOptions( options ), step: normalStep, structure: enc.structure, reconstruction: true } );
		const attrDeltas = [];
		for ( let t = 0; t < T; t ++ ) {

			const rec = r.reconstruction.subarray( ( t + 1 ) * n, ( t + 2 ) * n );
			const d = new Float32Array( n );
			for ( let k = 0; k < n; k ++ ) d[ k ] = rec[ k ] - baseAttr[ k ];
			attrDeltas.push( d );

		}

		result.attributes[ name ] = { stream: r.stream, deltas: attrDeltas };

	}

	return result;

}

// Marked primitives of a document with their plans, and one step per mesh. skip: primitives
// that keep their streams (they take no part in the default step, as the CLI's passed-through
// streams do not).
function planDocument( doc, skip = new Set() ) {

	const plans = [];
	const meshFrames = new Map();
	doc.getRoot().listMeshes().forEach( ( mesh, m ) => mesh.listPrimitives().forEach( ( prim, p ) => {

		const settings = prim.getExtension( NAME );
		if ( ! settings || ! eligible( prim ) || skip.has( prim ) ) return;
		const where = `meshes[${ m }].primitives[${ p }]`;
		const plan = { ...primitiveFrames( prim, where ), prim, mesh, where, options: settings.getOptions() };
		plans.push( plan );
		if ( ! meshFrames.has( mesh ) ) meshFrames.set( mesh, [] );
		meshFrames.get( mesh ).push( plan.frames );

	} ) );
	for ( const plan of plans ) {

		if ( plan.options.step > 0 ) {

			plan.step = plan.options.step;
			continue;

		}

		// Default step per mesh, so that primitives of one mesh meet without cracks.
		const all = meshFrames.get( plan.mesh );
		const total = all.reduce( ( s, f ) => s + f.length, 0 );
		const joined = new Float32Array( total );
		let o = 0;
		for ( const f of all ) {

			joined.set( f, o );
			o += f.length;

		}

		const d = diagonal( joined );
		plan.step = d > 0 ? d / 1000 : 1e-3;

	}

	return plans;

}

// Whether the primitive's base can come from its stream, the CLI's takes_stream_base: an indexed
// triangle primitive whose POSITION and indices no other primitive uses, no Draco coding the
// base. The stream codes frame 0 and the triangles anyway, so nothing is stored twice; other
// attributes stay accessors (EXT_meshopt_compression codes them when the document uses it).
function streamBaseFor( doc, plan ) {

	const mode = plan.options.base || 'auto';
	if ( mode === 'plain' ) return false;
	const ok = streamBasePossible( doc, plan.prim );
	if ( mode === 'stream' && ! ok ) {

		throw new Error( `${ plan.where }: base 'stream' needs indices, POSITION and indices used by no other primitive, and no ${ DRACO }` );

	}

	return ok;

}

function streamBasePossible( doc, prim ) {

	const root = doc.getRoot();
	const draco = root.listExtensionsUsed().some( ( e ) => e.extensionName === DRACO );
	const position = prim.getAttribute( 'POSITION' ), indices = prim.getIndices();
	const pure = ( acc ) => acc && parentsBut( acc, root ).every( ( p ) => p === prim );
	return ! draco && !! indices && pure( position ) && pure( indices ) && position.getCount() <= 0xffffffff;

}

// ------------------------------------------------------------------------------------------------
// What a read primitive was: its streams and a fingerprint of what they decoded to

// A 64-bit hash (two 32-bit lanes) of a typed array's values, float bits as they are.
function hashArray( h, array ) {

	const words = array instanceof Float32Array ? new Uint32Array( array.buffer, array.byteOffset, array.length ) : array;
	let a = h[ 0 ], b = h[ 1 ];
	for ( let i = 0; i < words.length; i ++ ) {

		const w = words[ i ] >>> 0;
		// Each lane folds its high bits down: a bare FNV step (xor, multiply) only flips the top
		// bit for a flipped sign bit, so two sign flips (a mirrored vertex) would cancel.
		a = Math.imul( a ^ w, 0x01000193 );
		a ^= a >>> 15;
		b = Math.imul( ( b ^ w ) + 0x9e3779b9 | 0, 0x85ebca6b );
		b ^= b >>> 13;

	}

	h[ 0 ] = a >>> 0;
	h[ 1 ] = b >>> 0;

}

function hashString( h, text ) {

	hashArray( h, Uint32Array.from( text, ( c ) => c.codePointAt( 0 ) ) );

}

// What a primitive's streams depend on: vertex and target counts, its POSITION, indices and
// NORMAL / TANGENT (the attribute streams' base), and every target attribute, values and layout.
function fingerprint( prim ) {

	const h = [ 0x811c9dc5, 0x2545f491 ];
	const add = ( label, acc ) => {

		if ( ! acc ) {

			hashString( h, label + ':none' );
			return;

		}

		const array = acc.getArray();
		hashString( h, `${ label }:${ acc.getType() }:${ acc.getComponentType() }:${ acc.getNormalized() }:${ acc.getCount() }` );
		if ( array ) hashArray( h, array );

	};

	hashString( h, `mode ${ prim.getMode() }` );
	add( 'POSITION', prim.getAttribute( 'POSITION' ) );
	add( 'indices', prim.getIndices() );
	for ( const s of STREAM_ATTRIBUTES ) add( s, prim.getAttribute( s ) );
	prim.listTargets().forEach( ( t, i ) => {

		hashString( h, `target ${ i }:${ t.listSemantics().sort().join( ',' ) }` );
		for ( const s of [ 'POSITION', ...STREAM_ATTRIBUTES ] ) if ( t.getAttribute( s ) ) add( `${ i }.${ s }`, t.getAttribute( s ) );

	} );
	return h[ 0 ].toString( 16 ).padStart( 8, '0' ) + h[ 1 ].toString( 16 ).padStart( 8, '0' );

}

// One 32-bit hash per vertex of every attribute and target value of a primitive (bits as they
// are), to recognise the same vertices in another order; null when an accessor has no data.
function vertexHashes( prim ) {

	const position = prim.getAttribute( 'POSITION' );
	const V = position.getCount();
	const accessors = [ ...prim.listSemantics().sort().map( ( s ) => prim.getAttribute( s ) ),
		...prim.listTargets().flatMap( ( t ) => t.listSemantics().sort().map( ( s ) => t.getAttribute( s ) ) ) ];
	const h = new Uint32Array( V ).fill( 0x811c9dc5 );
	for ( const acc of accessors ) {

		const array = acc.getArray();
		if ( ! array || acc.getCount() !== V ) return null;
		const words = array instanceof Float32Array ? new Uint32Array( array.buffer, array.byteOffset, array.length ) : array;
		const k = acc.getElementSize();
		for ( let v = 0; v < V; v ++ ) {

			let x = h[ v ];
			for ( let c = 0; c < k; c ++ ) {

				x = Math.imul( x ^ ( words[ v * k + c ] >>> 0 ), 0x01000193 );
				x ^= x >>> 15; // as hashArray: sign flips must not cancel

			}
			h[ v ] = x;

		}

	}

	return h;

}

// A primitive whose vertices are those of its source in another order (what weld() leaves of a
// mesh without duplicate vertices: first-use order) is given back the source's order in place,
// so that its source streams fit it; returns how to undo that (after the write), or null (nothing
// changed) when it is not such a permutation, or its accessors are used elsewhere.
function restoreSourceOrder( prim, source, root ) {

	const position = prim.getAttribute( 'POSITION' );
	const V = position.getCount();
	if ( ! source.vertexHashes || source.vertexHashes.length !== V ) return null;
	const indices = prim.getIndices();
	const accessors = new Set( [ ...prim.listAttributes(), ...prim.listTargets().flatMap( ( t ) => t.listAttributes() ) ] );
	if ( indices && accessors.has( indices ) ) return null;
	const mine = new Set( [ prim, ...prim.listTargets() ] );
	for ( const acc of [ ...accessors, ...( indices ? [ indices ] : [] ) ] ) {

		if ( ! parentsBut( acc, root ).every( ( p ) => mine.has( p ) ) ) return null;

	}

	const current = vertexHashes( prim );
	if ( ! current ) return null;
	const at = new Map(); // hash -> source vertices with it (identical vertices may repeat)
	source.vertexHashes.forEach( ( hash, u ) => {

		if ( ! at.has( hash ) ) at.set( hash, [] );
		at.get( hash ).push( u );

	} );
	const to = new Uint32Array( V ); // current vertex -> source vertex
	for ( let v = 0; v < V; v ++ ) {

		const list = at.get( current[ v ] );
		if ( ! list || ! list.length ) return null;
		to[ v ] = list.pop();

	}

	const undo = [];
	for ( const acc of accessors ) {

		const array = acc.getArray(), k = acc.getElementSize();
		const out = new array.constructor( array.length );
		for ( let v = 0; v < V; v ++ ) for ( let c = 0; c < k; c ++ ) out[ to[ v ] * k + c ] = array[ v * k + c ];
		undo.push( [ acc, array ] );
		acc.setArray( out );

	}

	if ( indices ) {

		const array = indices.getArray();
		undo.push( [ indices, array ] );
		indices.setArray( array.map( ( i ) => to[ i ] ) );

	}

	if ( fingerprint( prim ) === source.fingerprint ) return undo;
	for ( const [ acc, array ] of undo ) acc.setArray( array );
	return null;

}

// The streams a primitive was read with (not a plain object, so that glTF Transform's copy and
// clone share it instead of copying it through JSON).
class HDMCSource {

	constructor( { stream, attributes, base, delta, options, fingerprint, vertexHashes } ) {

		this.stream = stream; // Uint8Array, the POSITION stream
		this.attributes = attributes; // { NORMAL?: Uint8Array, TANGENT?: Uint8Array }
		this.base = base; // the stream supplied the base ("base": true)
		this.delta = delta; // its targets are relative to its own frame 0 ("delta": true)
		this.options = options; // the settings read, as hdmc() options
		this.fingerprint = fingerprint;
		this.vertexHashes = vertexHashes; // Uint32Array, one per vertex (restoreSourceOrder)
		Object.freeze( this );

	}

}

const sameOptions = ( a, b ) => JSON.stringify( Object.entries( a ).sort() ) === JSON.stringify( Object.entries( b ).sort() );

// The hdmc() options that reproduce a stream's coding: its header's parameters (deadzone and the
// best-mode tool switches are not in the header: the defaults), the base flag and the attribute
// streams' step.
function optionsFromStreams( info, ext, attributeInfos ) {

	const name = ( list, v ) => ( typeof v === 'number' && list[ v ] !== undefined ? list[ v ] : v );
	const o = {
		step: info.step, structure: info.structure, mode: name( MODES, info.mode ), bFrames: info.bFrames,
		ltrPeriod: info.ltrPeriod, predictor: name( PREDICTORS, info.predictor ), kSource: name( K_SOURCES, info.kSource ),
		bipred: name( BIPREDS, info.bipred ), separateRemainder: info.separateRemainderModel,
		base: ext.base === true ? 'auto' : 'plain',
		normals: attributeInfos.length ? 'compress' : 'keep',
	};
	if ( attributeInfos.length ) o.normalStep = attributeInfos[ 0 ].step;
	return o;

}

// ------------------------------------------------------------------------------------------------
// The extension

// Marks a primitive for compression and carries the hdmc() options it is to be coded with.
export class HDMCPrimitiveSettings extends ExtensionProperty {

	init() {

		this.extensionName = NAME;
		this.propertyType = 'HDMCPrimitiveSettings';
		this.parentTypes = [ PropertyType.PRIMITIVE ];

	}

	getDefaults() {

		return Object.assign( super.getDefaults(), { options: {}, source: null } );

	}

	// What the primitive was read with (streams, settings, fingerprint), or null for one hdmc()
	// marked. Writing reuses those streams while the primitive and the options are unchanged.
	getSource() {

		return this.get( 'source' );

	}

	setSource( source ) {

		return this.set( 'source', source );

	}

	getOptions() {

		return this.get( 'options' );

	}

	setOptions( options ) {

		return this.set( 'options', { ...options } );

	}

}

HDMCPrimitiveSettings.EXTENSION_NAME = NAME;

export class EXTHDMCMorphCompression extends Extension {

	extensionName = NAME;
	prewriteTypes = [ PropertyType.ACCESSOR, PropertyType.BUFFER ];

	static EXTENSION_NAME = NAME;

	// A settings property; hdmc() attaches one to each primitive it marks.
	createPrimitiveSettings() {

		return new HDMCPrimitiveSettings( this.document.getGraph() );

	}

	read( context ) {

		requireLoaded();
		const json = context.jsonDoc.json;
		const done = new Set(); // accessors filled so far: a shared one is given once, then copied
		const read = [];
		( json.meshes || [] ).forEach( ( meshDef, m ) => meshDef.primitives.forEach( ( primDef, p ) => {

			const ext = primDef.extensions && primDef.extensions[ NAME ];
			if ( ! ext ) return;
			const where = `meshes[${ m }].primitives[${ p }].extensions.${ NAME }`;
			const prim = context.meshes[ m ].listPrimitives()[ p ];
			read.push( [ prim, this._decodePrimitive( context, prim, primDef, ext, where, done ) ] );

		} ) );
		// The extension stays: each primitive is marked to be written compressed again, with its
		// own streams while it is untouched. Fingerprints are taken once every primitive is
		// decoded (a shared accessor is copied when its second user is decoded).
		for ( const [ prim, r ] of read ) {

			const source = new HDMCSource( { ...r, fingerprint: fingerprint( prim ), vertexHashes: vertexHashes( prim ) } );
			prim.setExtension( NAME, this.createPrimitiveSettings().setOptions( r.options ).setSource( source ) );

		}

		return this;

	}

	_view( context, index, where ) {

		const views = context.jsonDoc.json.bufferViews || [];
		if ( ! Number.isInteger( index ) || index < 0 || index >= views.length ) throw new Error( `${ where }: bufferView ${ index } out of range` );
		return context.bufferViews[ index ];

	}

	_decodePrimitive( context, prim, primDef, ext, where, done ) {

		const json = context.jsonDoc.json;
		const stream = this._view( context, ext.bufferView, where );
		if ( ( primDef.mode === undefined ? TRIANGLES : primDef.mode ) !== TRIANGLES ) throw new Error( `${ where }: the primitive is not a triangle list` );
		const position = prim.getAttribute( 'POSITION' );
		if ( ! position ) throw new Error( `${ where }: the primitive has no POSITION` );
		const targets = prim.listTargets();
		const T = targets.length;
		const V = json.accessors[ primDef.attributes.POSITION ].count;
		const info = HDMCDecoder.readInfo( stream );
		if ( info.vertexCount !== V || info.frameCount !== T + 1 ) {

			throw new Error( `${ where }: the stream has ${ info.frameCount } frames of ${ info.vertexCount } vertices, the primitive needs ${ T + 1 } of ${ V }` );

		}

		let base;
		if ( ext.base === true ) {

			if ( primDef.indices === undefined || ( primDef.extensions && primDef.extensions[ DRACO ] ) ) {

				throw new Error( `${ where }: "base": true needs indices and no ${ DRACO }` );

			}

			const indexDef = json.accessors[ primDef.indices ];
			if ( info.triangleCount < 1 || info.triangleCount * 3 !== indexDef.count ) {

				throw new Error( `${ where }: the stream has ${ info.triangleCount } triangles, the indices accessor ${ indexDef.count / 3 }` );

			}

			const supplied = HDMCDecoder.decodeBase( stream );
			const Index = { [ UNSIGNED_BYTE ]: Uint8Array, [ UNSIGNED_SHORT ]: Uint16Array, [ UNSIGNED_INT ]: Uint32Array }[ indexDef.componentType ];
			if ( ! Index ) throw new Error( `${ where }: indices of component type ${ indexDef.componentType }` );
			const limit = Index === Uint32Array ? Infinity : Index === Uint16Array ? 65536 : 256;
			if ( V > limit ) throw new Error( `${ where }: ${ V } vertices do not fit the indices' component type` );
			position.setArray( supplied.positions );
			prim.getIndices().setArray( Index.from( supplied.indices ) );
			base = supplied.positions;

		} else {

			base = Float32Array.from( readValues( position ) );

		}

		const fill = ( target, semantic, deltas ) => {

			const acc = target.getAttribute( semantic );
			const def = json.accessors[ context.accessors.indexOf( acc ) ];
			const values = storeValues( deltas, def ? def.componentType : FLOAT, acc.getNormalized() );
			if ( ! done.has( acc ) ) {

				acc.setArray( values );
				done.add( acc );
				return;

			}

			// Targets sharing one accessor: each gets its own (README, item 4).
			const own = this.document.createAccessor( acc.getName(), acc.getBuffer() )
				.setType( acc.getType() ).setNormalized( acc.getNormalized() ).setArray( values );
			target.setAttribute( semantic, own );

		};

		// A delta stream's targets are relative to its own frame 0, not to POSITION.
		const deltas = HDMCDecoder.decodeMorphTargets( stream, ext.delta === true ? null : base, T );
		targets.forEach( ( target, t ) => {

			if ( target.getAttribute( 'POSITION' ) ) fill( target, 'POSITION', deltas[ t ] );

		} );

		const attributes = {}, attributeInfos = [];
		for ( const [ name, view ] of Object.entries( ext.attributes || {} ) ) {

			if ( ! STREAM_ATTRIBUTES.includes( name ) ) throw new Error( `${ where }.attributes: ${ name } is not NORMAL or TANGENT` );
			const baseAccessor = prim.getAttribute( name );
			if ( ! baseAccessor ) throw new Error( `${ where }.attributes.${ name }: the primitive has no ${ name } attribute` );
			const components = baseAccessor.getElementSize();
			if ( components < 3 ) throw new Error( `${ where }.attributes.${ name }: not VEC3 or VEC4` );
			const baseAttr = xyz( readValues( baseAccessor ), V, components );
			const attrStream = this._view( context, view, `${ where }.attributes.${ name }` );
			const attrDeltas = HDMCDecoder.decodeMorphTargets( attrStream, baseAttr, T );
			targets.forEach( ( target, t ) => {

				if ( target.getAttribute( name ) ) fill( target, name, attrDeltas[ t ] );

			} );
			attributes[ name ] = attrStream.slice();
			attributeInfos.push( HDMCDecoder.readInfo( attrStream ) );

		}

		return { stream: stream.slice(), attributes, base: ext.base === true, delta: ext.delta === true, options: optionsFromStreams( info, ext, attributeInfos ) };

	}

	prewrite( context, propertyType ) {

		if ( propertyType === PropertyType.BUFFER ) {

			// EXT_meshopt_compression's accessor prewrite (after this one) has passed: the
			// placeholders it was kept from are themselves again.
			for ( const acc of context.extensionData[ NAME + ':unsparse' ] || [] ) acc.setSparse( false );
			delete context.extensionData[ NAME + ':unsparse' ];
			return this;

		}

		requireLoaded();
		const doc = this.document;
		const json = context.jsonDoc.json;
		const root = doc.getRoot();
		const encoded = new Map(); // Primitive -> { stream, base, attributes: { NAME: stream }, reused }
		const pushed = new Set();
		const push = ( prim, data ) => {

			const buffer = prim.getAttribute( 'POSITION' ).getBuffer() || root.listBuffers()[ 0 ];
			const views = context.otherBufferViews.get( buffer ) || [];
			context.otherBufferViews.set( buffer, views );
			if ( ! pushed.has( data ) ) views.push( data ); // a stream shared by cloned primitives: one view
			pushed.add( data );

		};

		const claimed = [];
		const claim = ( acc, def ) => {

			context.accessorIndexMap.set( acc, json.accessors.length );
			json.accessors.push( def );
			claimed.push( acc );

		};

		// POSITION and indices without data: the stream supplies them.
		const claimBase = ( prim, positions ) => {

			const position = prim.getAttribute( 'POSITION' ), indices = prim.getIndices();
			const posDef = context.createAccessorDef( position );
			posDef.componentType = FLOAT;
			delete posDef.normalized;
			const b = bounds( positions );
			posDef.min = b.min;
			posDef.max = b.max;
			claim( position, posDef );
			const indexDef = context.createAccessorDef( indices );
			indexDef.componentType = position.getCount() <= 65535 ? UNSIGNED_SHORT : UNSIGNED_INT;
			indexDef.count = indices.getCount();
			delete indexDef.min;
			delete indexDef.max;
			claim( indices, indexDef );

		};

		// Untouched primitives read with streams: those streams again, byte for byte.
		const reused = new Set();
		const restore = context.extensionData[ NAME + ':restore' ] = []; // [ accessor, array ] put back in write()
		root.listMeshes().forEach( ( mesh, m ) => mesh.listPrimitives().forEach( ( prim, p ) => {

			const settings = prim.getExtension( NAME );
			const source = settings && settings.getSource();
			if ( ! source || ! eligible( prim ) || ! sameOptions( settings.getOptions(), source.options ) ) return;
			if ( fingerprint( prim ) !== source.fingerprint ) {

				// Written in the source's vertex order when only the order changed (weld()).
				const undo = restoreSourceOrder( prim, source, root );
				if ( ! undo ) return;
				restore.push( ...undo );

			}

			const where = `meshes[${ m }].primitives[${ p }]`;
			const plan = { prim, where, targets: prim.listTargets(), options: settings.getOptions() };
			const streamBase = source.base && streamBasePossible( doc, prim );
			push( prim, source.stream );
			if ( streamBase ) claimBase( prim, prim.getAttribute( 'POSITION' ).getArray() );
			const values = ( semantic ) => plan.targets.map( ( t ) => t.getAttribute( semantic ) && t.getAttribute( semantic ).getArray() );
			claimed.push( ...this._placeholders( context, plan, 'POSITION', values( 'POSITION' ), true ) );
			const out = { stream: source.stream, base: streamBase, delta: source.delta, attributes: {}, reused: true };
			for ( const [ name, stream ] of Object.entries( source.attributes ) ) {

				push( prim, stream );
				out.attributes[ name ] = stream;
				claimed.push( ...this._placeholders( context, plan, name, values( name ), true ) );

			}

			encoded.set( prim, out );
			reused.add( prim );

		} ) );

		// The others: coded here, with the settings read from the file or hdmc()'s options.
		for ( const plan of planDocument( doc, reused ) ) {

			const streamBase = streamBaseFor( doc, plan );
			const r = encodePrimitive( plan, plan.step, plan.options, streamBase );
			push( plan.prim, r.stream );
			const out = { stream: r.stream, base: streamBase, attributes: {}, reused: false };
			if ( streamBase ) claimBase( plan.prim, r.base );
			claimed.push( ...this._placeholders( context, plan, 'POSITION', r.deltas ) );
			for ( const [ name, a ] of Object.entries( r.attributes ) ) {

				push( plan.prim, a.stream );
				out.attributes[ name ] = a.stream;
				claimed.push( ...this._placeholders( context, plan, name, a.deltas ) );

			}

			encoded.set( plan.prim, out );

		}

		// EXT_meshopt_compression's accessor prewrite, which runs after this one, codes every
		// accessor but sparse ones, claimed or not: the accessors written here without data are
		// flagged sparse until this extension's buffer prewrite, which runs after it.
		if ( root.listExtensionsUsed().some( ( e ) => e.extensionName === MESHOPT ) ) {

			const flagged = [ ...new Set( claimed ) ].filter( ( acc ) => ! acc.getSparse() );
			for ( const acc of flagged ) acc.setSparse( true );
			context.extensionData[ NAME + ':unsparse' ] = flagged;

		}

		context.extensionData[ NAME ] = encoded;
		return this;

	}

	// Target accessors of one attribute written without data, min/max of the decoded values of
	// every target naming them. One shared accessor when all of them are pure placeholders (used
	// by this primitive's targets under this attribute only, no name, extras or extensions) of one
	// layout, as the native encoder shares them; an accessor with other users keeps its data.
	// deltas: per target index, the decoded values (floats), or with stored = true the values as
	// the accessor holds them. Returns the accessors written without data.
	_placeholders( context, plan, semantic, deltas, stored = false ) {

		const json = context.jsonDoc.json;
		const root = this.document.getRoot();
		const targets = plan.targets;
		const mine = new Set( targets );
		const uses = new Map(); // accessor -> target indices naming it under `semantic`
		targets.forEach( ( target, t ) => {

			const acc = target.getAttribute( semantic );
			if ( ! acc ) return;
			if ( ! uses.has( acc ) ) uses.set( acc, [] );
			uses.get( acc ).push( t );

		} );
		const pure = ( acc ) => ! context.accessorIndexMap.has( acc ) &&
			parentsBut( acc, root ).every( ( p ) => mine.has( p ) ) &&
			targets.every( ( t ) => t.listSemantics().every( ( s ) => s === semantic || t.getAttribute( s ) !== acc ) );
		const entries = [];
		for ( const [ acc, ts ] of uses ) {

			if ( ! pure( acc ) ) continue; // written with its data by the core writer
			const def = context.createAccessorDef( acc );
			const float = acc.getComponentType() === FLOAT;
			def.min = [ Infinity, Infinity, Infinity ];
			def.max = [ - Infinity, - Infinity, - Infinity ];
			for ( const t of ts ) {

				const b = bounds( stored ? deltas[ t ] : storeValues( deltas[ t ], acc.getComponentType(), acc.getNormalized() ) );
				for ( let c = 0; c < 3; c ++ ) {

					def.min[ c ] = Math.min( def.min[ c ], float ? roundOutward( b.min[ c ], false ) : b.min[ c ] );
					def.max[ c ] = Math.max( def.max[ c ], float ? roundOutward( b.max[ c ], true ) : b.max[ c ] );

				}

			}

			entries.push( { acc, def } );

		}

		const plain = ( { acc } ) => ! acc.getName() && Object.keys( acc.getExtras() ).length === 0 && acc.listExtensions().length === 0;
		const first = entries.length ? entries[ 0 ].def : null;
		const shareable = entries.length >= 2 && entries.length === uses.size && entries.every( ( e ) => plain( e ) &&
			e.def.componentType === first.componentType && e.def.type === first.type &&
			e.def.count === first.count && !! e.def.normalized === !! first.normalized );
		if ( shareable ) {

			for ( const { def } of entries ) for ( let c = 0; c < 3; c ++ ) {

				first.min[ c ] = Math.min( first.min[ c ], def.min[ c ] );
				first.max[ c ] = Math.max( first.max[ c ], def.max[ c ] );

			}

			const index = json.accessors.length;
			json.accessors.push( first );
			for ( const { acc } of entries ) context.accessorIndexMap.set( acc, index );
			return entries.map( ( e ) => e.acc );

		}

		for ( const { acc, def } of entries ) {

			context.accessorIndexMap.set( acc, json.accessors.length );
			json.accessors.push( def );

		}

		return entries.map( ( e ) => e.acc );

	}

	write( context ) {

		// The vertex order restoreSourceOrder() wrote in is undone: the document is as it was.
		for ( const [ acc, array ] of ( context.extensionData[ NAME + ':restore' ] || [] ).reverse() ) acc.setArray( array );
		delete context.extensionData[ NAME + ':restore' ];
		const json = context.jsonDoc.json;
		const encoded = context.extensionData[ NAME ] || new Map();
		for ( const mesh of this.document.getRoot().listMeshes() ) {

			const meshDef = json.meshes[ context.meshIndexMap.get( mesh ) ];
			mesh.listPrimitives().forEach( ( prim, i ) => {

				const e = encoded.get( prim );
				if ( ! e ) return;
				const primDef = meshDef.primitives[ i ];
				const extDef = { bufferView: context.otherBufferViewsIndexMap.get( e.stream ) };
				if ( e.base ) extDef.base = true;
				if ( e.delta ) extDef.delta = true;
				const names = Object.keys( e.attributes );
				if ( names.length ) {

					extDef.attributes = {};
					for ( const name of names ) extDef.attributes[ name ] = context.otherBufferViewsIndexMap.get( e.attributes[ name ] );

				}

				primDef.extensions = primDef.extensions || {};
				primDef.extensions[ NAME ] = extDef;

			} );

		}

		if ( encoded.size === 0 ) {

			json.extensionsUsed = ( json.extensionsUsed || [] ).filter( ( n ) => n !== NAME );
			json.extensionsRequired = ( json.extensionsRequired || [] ).filter( ( n ) => n !== NAME );
			return this;

		}

		alignOtherViews( context );
		return this;

	}

}

// The core writer appends extension-supplied buffer views one after the other; HDMC streams
// SHOULD start at 4-byte boundaries (README, "The bufferView"), so the tail of each buffer is
// laid out again with padding between those views.
function alignOtherViews( context ) {

	const json = context.jsonDoc.json;
	for ( const [ buffer, datas ] of context.otherBufferViews ) {

		const bufferIndex = context.bufferIndexMap.get( buffer );
		const bufferDef = json.buffers[ bufferIndex ];
		const key = bufferDef.uri !== undefined ? bufferDef.uri : GLB_BUFFER;
		const old = context.jsonDoc.resources[ key ];
		if ( ! old || ! datas.length ) continue;
		const viewDefs = datas.map( ( d ) => json.bufferViews[ context.otherBufferViewsIndexMap.get( d ) ] );
		const start = viewDefs[ 0 ].byteOffset;
		let offset = start;
		const placed = viewDefs.map( ( v ) => {

			offset = ( offset + 3 ) & ~ 3;
			const at = offset;
			offset += v.byteLength;
			return at;

		} );
		if ( placed.every( ( at, i ) => at === viewDefs[ i ].byteOffset ) ) continue;
		const out = new Uint8Array( offset );
		out.set( old.subarray( 0, start ) );
		viewDefs.forEach( ( v, i ) => {

			out.set( old.subarray( v.byteOffset, v.byteOffset + v.byteLength ), placed[ i ] );
			v.byteOffset = placed[ i ];

		} );
		context.jsonDoc.resources[ key ] = out;
		bufferDef.byteLength = out.byteLength;

	}

}

// ------------------------------------------------------------------------------------------------
// The transform

// Marks every mesh primitive with POSITION morph targets (triangle lists) for compression on
// write; returns a glTF Transform transform. Options (all optional; the CLI's defaults):
//   step           quantizer step (default: per mesh, bounding-box diagonal of all frames / 1000)
//   rms            instead of step: the largest step whose RMS over the target frames is <= rms
//                  (bisection on log(step) within 0.5 %, one step for every primitive)
//   structure      'ipp' | 'ibp' | 'ltr' | 'hmocc' | 'base' (default: all five, keep the smallest)
//   mode           'best' (default) | 'paper'; and bFrames, ltrPeriod, predictor, kSource, bipred,
//                  separateRemainder, bStepCode, deadzone, traversal / contexts / parallelograms
//                  (false as the CLI's --no-*) as HDMCEncoder.encode takes them
//   base           'auto' (default: from the stream for every indexed primitive whose POSITION and
//                  indices no other primitive uses, without KHR_draco_mesh_compression: the CLI's
//                  policy), 'stream' (required), 'plain'
//   meshopt        EXTMeshoptCompression (the class from @gltf-transform/extensions): adds it to the
//                  document (required) when a stream-base primitive has other attributes, so they
//                  are coded with it as the CLI codes them (register it and 'meshopt.encoder' with
//                  the I/O); without it they are written as the rest of the document says
//   normals        'compress' (default: NORMAL / TANGENT targets as streams), 'keep', 'drop'
//   normalStep     step of those streams in unit-normal units (default 1/128)
//   sparseWeights  rewrite dense `weights` animation outputs as sparse when smaller (default true)
export function hdmc( options = {} ) {

	const o = { ...options };
	if ( o.step !== undefined && ! ( o.step > 0 ) ) throw new Error( `[${ NAME }] step must be > 0` );
	if ( o.rms !== undefined && ! ( o.rms > 0 ) ) throw new Error( `[${ NAME }] rms must be > 0` );
	if ( o.rms !== undefined && o.step !== undefined ) throw new Error( `[${ NAME }] step and rms are mutually exclusive` );
	if ( o.structure !== undefined && ! STRUCTURES.includes( o.structure ) ) throw new Error( `[${ NAME }] unknown structure '${ o.structure }'` );
	if ( o.normals !== undefined && ! [ 'compress', 'keep', 'drop' ].includes( o.normals ) ) throw new Error( `[${ NAME }] normals: compress, keep or drop` );
	if ( o.base !== undefined && ! [ 'auto', 'stream', 'plain' ].includes( o.base ) ) throw new Error( `[${ NAME }] base: auto, stream or plain` );
	const { meshopt } = o;
	delete o.meshopt;
	if ( meshopt !== undefined && meshopt !== false && ! ( meshopt && meshopt.EXTENSION_NAME === MESHOPT ) ) {

		throw new Error( `[${ NAME }] meshopt: the EXTMeshoptCompression class of @gltf-transform/extensions, or false` );

	}

	const transform = async ( doc ) => {

		await ready;
		const ext = doc.createExtension( EXTHDMCMorphCompression ).setRequired( true );
		let marked = 0;
		for ( const mesh of doc.getRoot().listMeshes() ) {

			for ( const prim of mesh.listPrimitives() ) {

				if ( ! eligible( prim ) ) continue;
				if ( o.normals === 'drop' ) {

					for ( const t of prim.listTargets() ) for ( const s of STREAM_ATTRIBUTES ) t.setAttribute( s, null );

				}

				const { rms, ...perPrimitive } = o;
				prim.setExtension( NAME, ext.createPrimitiveSettings().setOptions( perPrimitive ) );
				marked ++;

			}

		}

		if ( ! marked ) {

			ext.dispose();
			return;

		}

		// The CLI codes a stream-base primitive's other attributes with EXT_meshopt_compression.
		if ( meshopt && doc.getRoot().listMeshes().some( ( m ) => m.listPrimitives().some( ( p ) =>
			p.getExtension( NAME ) && p.listSemantics().length > 1 && ( o.base || 'auto' ) !== 'plain' && streamBasePossible( doc, p ) ) ) ) {

			doc.createExtension( meshopt ).setRequired( true );

		}

		// With every primitive's vertex data in its stream, glTF Transform's EXT_meshopt_compression
		// (kept from a read file) has nothing to code, and writes an empty fallback buffer
		// (byteLength 0, which glTF forbids): the extension goes.
		const unused = doc.getRoot().listExtensionsUsed().find( ( e ) => e.extensionName === MESHOPT );
		if ( unused && ( o.base || 'auto' ) !== 'plain' && doc.getRoot().listMeshes().every( ( m ) => m.listPrimitives().every( ( p ) =>
			p.getExtension( NAME ) && p.listSemantics().length === 1 && streamBasePossible( doc, p ) ) ) ) {

			unused.dispose();

		}

		if ( o.sparseWeights !== false ) sparsifyWeights( doc );
		if ( o.rms !== undefined ) {

			const step = searchRmsStep( doc, o.rms );
			for ( const prim of ext.listProperties() ) prim.setOptions( { ...prim.getOptions(), step } );

		}

	};

	Object.defineProperty( transform, 'name', { value: 'hdmc' } );
	return transform;

}

// A mesh cache keys one frame at a time, so its weights output is frames x targets floats of
// which one per key is non-zero; sparse over zeros (core glTF, same values) when that is smaller.
function sparsifyWeights( doc ) {

	for ( const animation of doc.getRoot().listAnimations() ) {

		for ( const channel of animation.listChannels() ) {

			if ( channel.getTargetPath() !== 'weights' ) continue;
			const out = channel.getSampler() && channel.getSampler().getOutput();
			if ( ! out || out.getSparse() || out.getComponentType() !== FLOAT || out.getNormalized() ) continue;
			const v = out.getArray();
			let nonzero = 0;
			for ( let i = 0; i < v.length; i ++ ) if ( v[ i ] !== 0 ) nonzero ++;
			const isize = v.length <= 256 ? 1 : v.length <= 65536 ? 2 : 4;
			if ( nonzero && nonzero * ( isize + 4 ) + 8 < v.length * 4 ) out.setSparse( true );

		}

	}

}

// The search of the CLI's --rms: the largest step (one for all primitives) whose RMS of what a
// player shows, over the target frames, is <= target.
function searchRmsStep( doc, target ) {

	const plans = planDocument( doc );
	let maxAbs = 0, vertices = 0;
	for ( const p of plans ) {

		for ( const v of p.frames ) maxAbs = Math.max( maxAbs, Math.abs( v ) );
		vertices += p.V;

	}

	const scale = maxAbs > 0 ? maxAbs : 1;
	const lo = scale * 2 ** - 26, hi = 8 * Math.sqrt( 3 * Math.max( vertices, 1 ) ) * scale;
	const rmsAt = ( step ) => {

		let sumSq = 0, samples = 0;
		for ( const p of plans ) {

			const r = encodePrimitive( p, step, { ...p.options, normals: 'keep' }, streamBaseFor( doc, p ) );
			sumSq += r.sumSq;
			samples += r.samples;

		}

		return samples ? Math.sqrt( sumSq / samples ) : 0;

	};

	let good = 0, bad = 0, trials = 0, step = Math.min( Math.max( 2 * target, lo ), hi );
	const trial = ( s ) => {

		trials ++;
		if ( rmsAt( s ) <= target ) good = s;
		else bad = s;
		return good === s;

	};

	const coarser = trial( step );
	while ( ! ( good > 0 && bad > 0 ) && trials < 30 ) {

		const end = coarser ? hi : lo;
		if ( step === end ) break;
		step = coarser ? Math.min( step * 8, hi ) : Math.max( step / 8, lo );
		trial( step );

	}

	if ( ! ( good > 0 ) ) throw new Error( `[${ NAME }] rms ${ target } cannot be met down to step ${ bad }` );
	while ( bad > 0 && Math.max( good, bad ) / Math.min( good, bad ) > 1.005 && trials < 30 ) trial( Math.sqrt( good * bad ) );
	return good;

}
