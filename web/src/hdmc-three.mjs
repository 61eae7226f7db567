// three.js support for EXT_hdmc_morph_compression (gltf_ext/EXT_hdmc_morph_compression).
//
//   import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
//   import { HDMCDecoder, GLTFHDMCExtension } from 'hdmc-three/dist/hdmc-three.mjs';
//   await HDMCDecoder.ready;
//   const loader = new GLTFLoader();
//   loader.register( ( parser ) => new GLTFHDMCExtension( parser ) );  // options: see Streaming below
//   const gltf = await loader.loadAsync( 'model.glb' );
//   // gltf.userData.hdmc = { primitives, targets, streamBytes, decodeMs, streamed }
//
// After loading, each compressed primitive's geometry.morphAttributes.position holds the decoded
// targets as three.js relative targets (morphTargetsRelative, as GLTFLoader sets for every
// glTF file), so animations, weights and skins play exactly as with plain targets. Float
// targets are Float32Arrays; quantised ones (KHR_mesh_quantization, e.g. after gltfpack) keep
// their accessor's integer type, rounded as `hdmc decode` writes them.
//
// How it hooks GLTFLoader: a loadMesh hook for meshes that have a compressed primitive. It lets
// GLTFLoader build the mesh as usual (base attributes, Draco, materials, skins; the target
// accessors, which have no bufferView, come out as zeros), fetches the stream bufferViews
// through the parser (so EXT_meshopt_compression or other bufferView plugins still apply), and
// replaces the POSITION targets with the decoded ones before the mesh is handed to any node.
// Targets without a POSITION accessor are left as GLTFLoader made them. A bad stream rejects
// the whole load: a partially decoded primitive is never rendered.
//
// Streaming (HDMCMeshCache, hdmc-mesh-cache.mjs): new GLTFHDMCExtension( parser, { streaming,
// streamingThreshold, worker } ). streaming 'auto' (the default) plays a primitive with an
// HDMCMeshCache instead of expanding it when its expanded targets (targets x vertices x 12
// bytes, twice with a NORMAL stream) exceed streamingThreshold (default 64 MiB); true streams
// every primitive that can be, false never. A primitive can be streamed when every target has a
// float POSITION accessor and, if any target has NORMAL, there is a NORMAL stream for them
// (otherwise it is expanded whatever the option). beforeRoot takes the `targets` of the streamed
// primitives out of the JSON for the duration of the load, so GLTFLoader never allocates their
// placeholder accessors (zeros as large as the expanded targets) and builds no morph
// attributes; afterRoot puts them back. The mesh gets morphTargetInfluences (one per target,
// the mesh's default weights) so the file's weights animation binds to it as usual, and its
// bounds are widened from the target accessors' min/max as GLTFLoader does. The load waits for
// the worker to open (and check) the streams, so a bad stream still rejects the load. The
// caches are in gltf.userData.hdmcMeshCaches; call HDMCMeshCache.updateAll( gltf.scene ) after
// every mixer.update().

import { BufferAttribute } from 'three';
import { HDMCDecoder, HDMCError } from './hdmc-decoder.mjs';
import { HDMCMeshCache } from './hdmc-mesh-cache.mjs';

export { HDMCDecoder, HDMCError, HDMCMeshCache };

const EXTENSION_NAME = 'EXT_hdmc_morph_compression';
const now = () => ( typeof performance !== 'undefined' ? performance.now() : Date.now() );

// A base attribute (POSITION, NORMAL) as float32 xyz, the way a loader reads it: dequantised when the
// attribute is normalized (KHR_mesh_quantization), de-interleaved when interleaved.
function baseVectors( attribute ) {

	if ( ! attribute.isInterleavedBufferAttribute && ! attribute.normalized && attribute.array instanceof Float32Array &&
		attribute.itemSize === 3 && attribute.array.length === attribute.count * 3 ) return attribute.array;
	const out = new Float32Array( attribute.count * 3 );
	for ( let i = 0; i < attribute.count; i ++ ) {

		out[ 3 * i ] = attribute.getX( i );
		out[ 3 * i + 1 ] = attribute.getY( i );
		out[ 3 * i + 2 ] = attribute.getZ( i );

	}

	return out;

}

// KHR_mesh_quantization target accessors: the decoded float deltas are stored in the accessor's
// componentType as gltf_ext does for plain files (round half away from zero after scaling,
// clamp), so three.js sees exactly the values the same file with plain targets would hold.
const INTEGER_TYPES = {
	5120: [ Int8Array, 127, - 128, 127 ], 5121: [ Uint8Array, 255, 0, 255 ],
	5122: [ Int16Array, 32767, - 32768, 32767 ], 5123: [ Uint16Array, 65535, 0, 65535 ],
	5125: [ Uint32Array, 1, 0, 4294967295 ],
};

function targetAttribute( values, accessorDef ) {

	const type = INTEGER_TYPES[ accessorDef.componentType ];
	if ( ! type ) return new BufferAttribute( values, 3 ); // FLOAT
	const [ TypedArray, normScale, lo, hi ] = type;
	const normalized = accessorDef.normalized === true;
	const scale = normalized ? normScale : 1;
	const out = new TypedArray( values.length );
	for ( let i = 0; i < values.length; i ++ ) {

		const x = values[ i ] * scale;
		const r = x < 0 ? - Math.round( - x ) : Math.round( x );
		out[ i ] = r < lo ? lo : r > hi ? hi : r;

	}

	return new BufferAttribute( out, 3, normalized );

}

export class GLTFHDMCExtension {

	constructor( parser, options = {} ) {

		this.parser = parser;
		this.name = EXTENSION_NAME;
		this.options = {
			streaming: options.streaming === undefined ? 'auto' : options.streaming,
			streamingThreshold: options.streamingThreshold === undefined ? 64 * 1024 * 1024 : options.streamingThreshold,
			worker: options.worker === undefined ? true : options.worker,
			meshCache: options.meshCache || {},
		};
		if ( ! [ 'auto', true, false ].includes( this.options.streaming ) ) throw new Error( `THREE.GLTFHDMCExtension: streaming must be 'auto', true or false` );
		this.stats = { primitives: 0, targets: 0, streamBytes: 0, decodeMs: 0, streamed: 0 };
		this.meshCaches = [];
		this._decoded = new WeakSet(); // geometries already given their targets (GLTFLoader shares them)
		this._streamed = new Map(); // primitiveDef -> its targets, taken out of the JSON while loading
		this._streamedGeometries = new WeakSet();

	}

	// Whether a primitive can be played by an HDMCMeshCache, and its expanded size in bytes.
	_streamable( p ) {

		const ext = p.extensions && p.extensions[ EXTENSION_NAME ];
		const accessors = this.parser.json.accessors || [];
		if ( ! ext || ! Number.isInteger( ext.bufferView ) || ! Array.isArray( p.targets ) || p.targets.length === 0 ) return null;
		if ( p.mode !== undefined && p.mode !== 4 ) return null;
		const normalStream = ext.attributes && Number.isInteger( ext.attributes.NORMAL );
		let bytes = 0;
		for ( const target of p.targets ) {

			for ( const name of Object.keys( target ) ) {

				const a = accessors[ target[ name ] ];
				if ( name === 'TANGENT' ) continue; // three.js has no tangent morphs: never read
				if ( name !== 'POSITION' && ! ( name === 'NORMAL' && normalStream ) ) return null;
				if ( ! a || a.componentType !== 5126 || a.type !== 'VEC3' ) return null;
				bytes += a.count * 12;

			}

			if ( target.POSITION === undefined || ( normalStream && target.NORMAL === undefined ) ) return null;

		}

		return { bytes };

	}

	beforeRoot() {

		const { streaming, streamingThreshold } = this.options;
		if ( streaming === false ) return null;
		for ( const meshDef of this.parser.json.meshes || [] ) for ( const p of meshDef.primitives ) {

			const s = this._streamable( p );
			if ( ! s || ( streaming === 'auto' && ! ( s.bytes > streamingThreshold ) ) ) continue;
			this._streamed.set( p, p.targets );
			delete p.targets;

		}

		return null;

	}

	loadMesh( meshIndex ) {

		const parser = this.parser;
		const meshDef = parser.json.meshes[ meshIndex ];
		const compressed = meshDef.primitives.map( ( p ) => ( p.extensions && p.extensions[ EXTENSION_NAME ] ) || null );
		if ( ! compressed.some( Boolean ) ) return null; // not ours: GLTFLoader or another plugin loads it

		const streams = compressed.map( ( ext, i ) => {

			if ( ! ext ) return null;
			if ( ! Number.isInteger( ext.bufferView ) ) {

				return Promise.reject( new Error( `THREE.GLTFHDMCExtension: meshes[${ meshIndex }].primitives[${ i }]: bufferView missing` ) );

			}

			// NORMAL streams (ext.attributes) decode into morphAttributes.normal; three.js has no
			// tangent morphs, so TANGENT streams are not fetched.
			const views = [ ext.bufferView ];
			if ( ext.attributes && Number.isInteger( ext.attributes.NORMAL ) ) views.push( ext.attributes.NORMAL );
			return Promise.all( views.map( ( v ) => parser.getDependency( 'bufferView', v ) ) );

		} );

		return Promise.all( [ HDMCDecoder.ready, parser.loadMesh( meshIndex ), Promise.all( streams ) ] )
			.then( ( [ , object, buffers ] ) => {

				const meshes = object.isGroup ? object.children : [ object ];
				const opening = [];
				for ( const mesh of meshes ) {

					const association = parser.associations.get( mesh );
					if ( ! association || association.meshes !== meshIndex || association.primitives === undefined ) continue;
					const p = association.primitives;
					const where = `meshes[${ meshIndex }].primitives[${ p }]`;
					if ( ! compressed[ p ] ) continue;
					if ( this._streamed.has( meshDef.primitives[ p ] ) ) opening.push( this._streamPrimitive( mesh, meshDef, meshDef.primitives[ p ], buffers[ p ], where ) );
					else this._decodePrimitive( mesh.geometry, meshDef.primitives[ p ], buffers[ p ], where );

				}

				return Promise.all( opening ).then( () => object );

			} );

	}

	afterRoot( result ) {

		for ( const [ p, targets ] of this._streamed ) p.targets = targets;
		result.userData.hdmc = { ...this.stats };
		result.userData.hdmcMeshCaches = this.meshCaches.slice();

	}

	// Plays a primitive with an HDMCMeshCache (its targets were kept out of GLTFLoader's hands).
	async _streamPrimitive( mesh, meshDef, primitiveDef, buffer, where ) {

		const targets = this._streamed.get( primitiveDef );
		if ( this._streamedGeometries.has( mesh.geometry ) ) mesh.geometry = mesh.geometry.clone(); // one shown buffer per mesh
		const geometry = mesh.geometry;
		this._streamedGeometries.add( geometry );
		if ( ! geometry.attributes.position ) throw new Error( `THREE.GLTFHDMCExtension: ${ where }: needs POSITION and targets` );
		const [ positionBuffer, normalBuffer ] = buffer;
		const stream = new Uint8Array( positionBuffer );
		const start = now();
		if ( primitiveDef.extensions[ EXTENSION_NAME ].base === true ) this._decodeBase( geometry, stream, where );
		try {

			const info = HDMCDecoder.readInfo( stream );
			if ( info.vertexCount !== geometry.attributes.position.count || info.frameCount !== targets.length + 1 ) {

				throw new HDMCError( `HDMC: the stream has ${ info.frameCount } frames of ${ info.vertexCount } vertices, ` +
					`expected ${ targets.length + 1 } of ${ geometry.attributes.position.count }` );

			}

		} catch ( e ) {

			throw new Error( `THREE.GLTFHDMCExtension: ${ where }: ${ e.message }` );

		}

		this.stats.decodeMs += now() - start;

		// What GLTFLoader's updateMorphTargets would have given the mesh.
		mesh.morphTargetInfluences = targets.map( ( _, t ) => ( meshDef.weights && meshDef.weights[ t ] ) || 0 );
		mesh.morphTargetDictionary = {};
		const names = meshDef.extras && meshDef.extras.targetNames;
		if ( Array.isArray( names ) && names.length === targets.length ) names.forEach( ( name, t ) => ( mesh.morphTargetDictionary[ name ] = t ) );

		// GLTFLoader's computeBounds for the targets it did not see: the base box widened by the
		// largest displacement of any one target.
		if ( geometry.boundingBox ) {

			const d = { x: 0, y: 0, z: 0 };
			for ( const target of targets ) {

				const a = this.parser.json.accessors[ target.POSITION ];
				if ( ! a.min || ! a.max ) continue;
				d.x = Math.max( d.x, Math.abs( a.min[ 0 ] ), Math.abs( a.max[ 0 ] ) );
				d.y = Math.max( d.y, Math.abs( a.min[ 1 ] ), Math.abs( a.max[ 1 ] ) );
				d.z = Math.max( d.z, Math.abs( a.min[ 2 ] ), Math.abs( a.max[ 2 ] ) );

			}

			const box = geometry.boundingBox;
			box.min.set( box.min.x - d.x, box.min.y - d.y, box.min.z - d.z );
			box.max.set( box.max.x + d.x, box.max.y + d.y, box.max.z + d.z );
			if ( geometry.boundingSphere ) {

				box.getCenter( geometry.boundingSphere.center );
				geometry.boundingSphere.radius = box.min.distanceTo( box.max ) / 2;

			}

		}

		const cache = new HDMCMeshCache( mesh, {
			...this.options.meshCache,
			stream, normalStream: normalBuffer ? new Uint8Array( normalBuffer ) : undefined,
			base: baseVectors( geometry.attributes.position ),
			// what the targets are relative to: the base, or a delta stream's frame 0
			reference: primitiveDef.extensions[ EXTENSION_NAME ].delta === true ? HDMCDecoder.decodeFirstFrame( stream ) : undefined,
			baseNormal: normalBuffer && geometry.attributes.normal ? baseVectors( geometry.attributes.normal ) : undefined,
			worker: this.options.worker,
		} );
		try {

			await cache.ready;

		} catch ( e ) {

			cache.dispose();
			throw new Error( `THREE.GLTFHDMCExtension: ${ where }: ${ e.message }` );

		}

		this.meshCaches.push( cache );
		this.stats.primitives += 1;
		this.stats.streamed += 1;
		this.stats.streamBytes += stream.byteLength + ( normalBuffer ? normalBuffer.byteLength : 0 );

	}

	// "base": true: GLTFLoader made POSITION and the index from accessors without a bufferView
	// (zeros of the right counts); the stream's frame 0 and triangles fill them.
	_decodeBase( geometry, stream, where ) {

		const position = geometry.attributes.position, index = geometry.index;
		let base;
		try {

			// The header's counts first: nothing is sized on a claim the accessors do not make.
			const info = HDMCDecoder.readInfo( stream );
			if ( ! index || info.vertexCount !== position.count || info.triangleCount * 3 !== index.count ) {

				throw new Error( `the stream's ${ info.vertexCount } vertices and ${ info.triangleCount } triangles do not match the POSITION and indices accessors` );

			}

			base = HDMCDecoder.decodeBase( stream );

		} catch ( e ) {

			throw new Error( `THREE.GLTFHDMCExtension: ${ where }: ${ e.message }` );

		}

		if ( ! index || position.isInterleavedBufferAttribute || ! ( position.array instanceof Float32Array ) ||
			position.array.length !== base.positions.length || index.array.length !== base.indices.length ) {

			throw new Error( `THREE.GLTFHDMCExtension: ${ where }: the stream's base does not match the POSITION and indices accessors` );

		}

		position.array.set( base.positions );
		position.needsUpdate = true;
		index.array.set( base.indices );
		index.needsUpdate = true;

	}

	_decodeNormals( geometry, targets, stream, where ) {

		const normal = geometry.attributes.normal;
		if ( ! normal ) throw new Error( `THREE.GLTFHDMCExtension: ${ where }: a NORMAL stream but no NORMAL attribute` );
		const start = now();
		let decoded;
		try {

			decoded = HDMCDecoder.decodeMorphTargets( stream, baseVectors( normal ), targets.length );

		} catch ( e ) {

			throw new Error( `THREE.GLTFHDMCExtension: ${ where }: NORMAL: ${ e.message }` );

		}

		this.stats.decodeMs += now() - start;
		this.stats.streamBytes += stream.byteLength;
		const morph = geometry.morphAttributes.normal || [];
		for ( let t = 0; t < targets.length; t ++ ) {

			if ( targets[ t ].NORMAL === undefined ) continue;
			const attribute = targetAttribute( decoded[ t ], this.parser.json.accessors[ targets[ t ].NORMAL ] || {} );
			if ( morph[ t ] ) attribute.name = morph[ t ].name;
			morph[ t ] = attribute;

		}

		geometry.morphAttributes.normal = morph;

	}

	_decodePrimitive( geometry, primitiveDef, buffer, where ) {

		if ( this._decoded.has( geometry ) ) return;
		const targets = primitiveDef.targets || [];
		if ( primitiveDef.mode !== undefined && primitiveDef.mode !== 4 ) throw new Error( `THREE.GLTFHDMCExtension: ${ where }: mode must be TRIANGLES` );
		const position = geometry.attributes.position;
		if ( ! position || targets.length === 0 ) throw new Error( `THREE.GLTFHDMCExtension: ${ where }: needs POSITION and targets` );

		const [ positionBuffer, normalBuffer ] = buffer;
		const stream = new Uint8Array( positionBuffer );
		const start = now();
		if ( primitiveDef.extensions[ EXTENSION_NAME ].base === true ) this._decodeBase( geometry, stream, where );
		let decoded;
		try {

			// A delta stream's targets are relative to its own frame 0.
			const delta = primitiveDef.extensions[ EXTENSION_NAME ].delta === true;
			decoded = HDMCDecoder.decodeMorphTargets( stream, delta ? null : baseVectors( position ), targets.length );

		} catch ( e ) {

			throw new Error( `THREE.GLTFHDMCExtension: ${ where }: ${ e.message }` );

		}

		this.stats.decodeMs += now() - start;
		this.stats.primitives += 1;
		this.stats.streamBytes += stream.byteLength;

		const morph = geometry.morphAttributes.position || [];
		for ( let t = 0; t < targets.length; t ++ ) {

			if ( targets[ t ].POSITION === undefined ) continue; // coded as the base; GLTFLoader's own entry stays
			const attribute = targetAttribute( decoded[ t ], this.parser.json.accessors[ targets[ t ].POSITION ] || {} );
			if ( morph[ t ] ) attribute.name = morph[ t ].name;
			morph[ t ] = attribute;
			this.stats.targets += 1;

		}

		geometry.morphAttributes.position = morph;
		if ( normalBuffer ) this._decodeNormals( geometry, targets, new Uint8Array( normalBuffer ), where );
		geometry.morphTargetsRelative = true;
		this._decoded.add( geometry );

	}

}
