// Plays a .glb in Babylon.js (NullEngine: no browser, no GPU) and checks what Babylon makes of a
// mesh cache against the glTF semantics of the file's own data.
//
//   node tools/babylon/check.mjs FILE.glb [--reference PLAIN.glb] [--refused] [--general] [--tolerance 1e-5] [--json]
//
// Reports the meshes, the morph target manager, the animation groups. For a file with one
// primitive with targets animated by a `weights` channel it then evaluates, at every key time and
// halfway between adjacent keys, Babylon's morph influences (the animation group sought with
// goToFrame) against the weights the glTF sampler gives at that
// time (LINEAR interpolation of the output accessor, read here, sparse or not), and Babylon's
// morphed vertex positions, both its own CPU morph (getPositionData(false, true)) and base +
// sum influence * (target.getPositions() - base), against base + sum weight * target of the
// reference (default: the file itself, a Draco base decoded here with draco3dgltf; e.g.
// `hdmc decode FILE.glb PLAIN.glb` to compare with hdmc's own decoder), within --tolerance
// (default 1e-5) times the largest base coordinate magnitude when that exceeds 1.
// At keys the sampler's weights must also be one-hot (key k: target k-1 is 1, the rest 0;
// key 0 all 0), and halfway between keys k and k + 1 blend targets k - 1 and k, as a mesh cache's
// do; --general skips these two checks (any weights animation, e.g. a cycle back to target 0)
// and accepts a file with no such primitive (reported, not checked).
// --refused: the file must be refused by Babylon (a required extension it lacks); the message is
// reported. Exit status 0 when every check holds, 1 when one fails, 2 on bad usage or input.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { NullEngine, Scene, LoadAssetContainerAsync, Logger, DracoDecoder, VertexBuffer } from '@babylonjs/core';
import '@babylonjs/loaders/glTF/index.js';

const require = createRequire( import.meta.url );

function usage( msg ) {

	console.error( `check.mjs: ${ msg }\nusage: node check.mjs FILE.glb [--reference PLAIN.glb] [--refused] [--general] [--tolerance T] [--json]` );
	process.exit( 2 );

}

const args = process.argv.slice( 2 );
const opt = { file: null, reference: null, refused: false, tolerance: 1e-5, json: false, general: false };
for ( let i = 0; i < args.length; i ++ ) {

	const a = args[ i ];
	if ( a === '--reference' ) opt.reference = args[ ++ i ];
	else if ( a === '--refused' ) opt.refused = true;
	else if ( a === '--tolerance' ) opt.tolerance = Number( args[ ++ i ] );
	else if ( a === '--json' ) opt.json = true;
	else if ( a === '--general' ) opt.general = true;
	else if ( a === '--help' ) usage( 'help' );
	else if ( a.startsWith( '--' ) ) usage( `unknown option ${ a }` );
	else if ( ! opt.file ) opt.file = a;
	else usage( `unexpected argument ${ a }` );

}

if ( ! opt.file ) usage( 'no input file' );
if ( ! ( opt.tolerance > 0 ) ) usage( '--tolerance must be > 0' );

// ---- an independent reader of the file's glTF data (the expected side)

function readGlb( path ) {

	const b = readFileSync( path );
	if ( b.length < 20 || b.readUInt32LE( 0 ) !== 0x46546c67 ) throw new Error( `${ path }: not a .glb` );
	let off = 12, json = null, bin = null;
	while ( off + 8 <= b.length ) {

		const len = b.readUInt32LE( off ), type = b.readUInt32LE( off + 4 );
		const chunk = b.subarray( off + 8, off + 8 + len );
		if ( type === 0x4e4f534a ) json = JSON.parse( chunk.toString( 'utf8' ) );
		else if ( type === 0x004e4942 ) bin = chunk;
		off += 8 + len;

	}

	if ( ! json ) throw new Error( `${ path }: no JSON chunk` );
	return { json, bin, bytes: b };

}

const COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };
const READ = {
	5120: [ 1, ( v, o ) => v.getInt8( o ), 127 ],
	5121: [ 1, ( v, o ) => v.getUint8( o ), 255 ],
	5122: [ 2, ( v, o ) => v.getInt16( o, true ), 32767 ],
	5123: [ 2, ( v, o ) => v.getUint16( o, true ), 65535 ],
	5125: [ 4, ( v, o ) => v.getUint32( o, true ), 1 ],
	5126: [ 4, ( v, o ) => v.getFloat32( o, true ), 1 ],
};

function viewOf( g, index ) {

	const bv = g.json.bufferViews[ index ];
	if ( bv.buffer !== 0 || ! g.bin ) throw new Error( `bufferView ${ index }: only the GLB binary chunk is read` );
	return { view: new DataView( g.bin.buffer, g.bin.byteOffset + ( bv.byteOffset || 0 ), bv.byteLength ), stride: bv.byteStride };

}

// A KHR_draco_mesh_compression attribute, decoded here with draco3dgltf directly (not through
// Babylon), in Draco's point order, which glTF defines as the vertex order.
let dracoModule = null;
async function readDracoAttribute( g, draco, id ) {

	dracoModule = dracoModule || await require( 'draco3dgltf' ).createDecoderModule( {} );
	const M = dracoModule;
	const bv = g.json.bufferViews[ draco.bufferView ];
	const bytes = new Int8Array( g.bin.buffer, g.bin.byteOffset + ( bv.byteOffset || 0 ), bv.byteLength );
	const decoder = new M.Decoder(), buffer = new M.DecoderBuffer(), mesh = new M.Mesh(), values = new M.DracoFloat32Array();
	try {

		buffer.Init( bytes, bytes.length );
		const status = decoder.DecodeBufferToMesh( buffer, mesh );
		if ( ! status.ok() ) throw new Error( `Draco: ${ status.error_msg() }` );
		const attr = decoder.GetAttributeByUniqueId( mesh, id );
		decoder.GetAttributeFloatForAllPoints( mesh, attr, values );
		const out = new Float64Array( values.size() );
		for ( let i = 0; i < out.length; i ++ ) out[ i ] = values.GetValue( i );
		return out;

	} finally {

		[ values, mesh, buffer, decoder ].forEach( ( o ) => M.destroy( o ) );

	}

}

// A primitive attribute's values: Draco-decoded when the primitive is Draco-coded, else the accessor.
async function readAttribute( g, prim, name ) {

	const draco = prim.extensions && prim.extensions.KHR_draco_mesh_compression;
	if ( draco && draco.attributes[ name ] !== undefined ) return readDracoAttribute( g, draco, draco.attributes[ name ] );
	return readAccessor( g, prim.attributes[ name ] );

}

// The accessor's values as float64, per glTF 2.0 (normalized integers mapped to [-1, 1] / [0, 1],
// sparse substitution over the bufferView's values or over zeros).
function readAccessor( g, index ) {

	const a = g.json.accessors[ index ];
	const n = COMPONENTS[ a.type ];
	const [ size, get, scale ] = READ[ a.componentType ];
	const conv = a.normalized ? ( x ) => Math.max( x / scale, - 1 ) : ( x ) => x;
	const out = new Float64Array( a.count * n );
	if ( a.bufferView !== undefined ) {

		const { view, stride } = viewOf( g, a.bufferView );
		const step = stride || size * n;
		for ( let i = 0; i < a.count; i ++ ) for ( let c = 0; c < n; c ++ ) out[ i * n + c ] = conv( get( view, ( a.byteOffset || 0 ) + i * step + c * size ) );

	}

	if ( a.sparse ) {

		const s = a.sparse;
		const iv = viewOf( g, s.indices.bufferView ).view, vv = viewOf( g, s.values.bufferView ).view;
		const [ isize, iget ] = READ[ s.indices.componentType ];
		for ( let j = 0; j < s.count; j ++ ) {

			const i = iget( iv, ( s.indices.byteOffset || 0 ) + j * isize );
			for ( let c = 0; c < n; c ++ ) out[ i * n + c ] = conv( get( vv, ( s.values.byteOffset || 0 ) + ( j * n + c ) * size ) );

		}

	}

	return out;

}

// glTF sampler semantics: the value at time t (LINEAR or STEP; clamped outside the keys).
function sampleAt( times, values, width, interpolation, t ) {

	const K = times.length;
	const key = ( k ) => Array.from( values.subarray( k * width, ( k + 1 ) * width ) );
	if ( t <= times[ 0 ] ) return key( 0 );
	if ( t >= times[ K - 1 ] ) return key( K - 1 );
	let k = 0;
	while ( times[ k + 1 ] <= t ) k ++;
	if ( interpolation === 'STEP' ) return key( k );
	const s = ( t - times[ k ] ) / ( times[ k + 1 ] - times[ k ] );
	const a = key( k ), b = key( k + 1 );
	return a.map( ( v, i ) => v * ( 1 - s ) + b[ i ] * s );

}

// ---- Babylon

const report = { file: opt.file, babylon: null, loaded: false, checks: [] };
let failed = false;
const check = ( name, ok, detail ) => {

	report.checks.push( { name, ok, detail } );
	if ( ! ok ) failed = true;

};

const logs = [];
Logger.OnNewCacheEntry = ( entry ) => logs.push( entry.replace( /<[^>]*>/g, '' ).trim() );
Logger.LogLevels = Logger.WarningLogLevel | Logger.ErrorLogLevel;

// Babylon's own Draco path, fed the draco3dgltf module in-process (Node has no Worker, no CDN).
const dracoDir = dirname( require.resolve( 'draco3dgltf' ) );
DracoDecoder.DefaultConfiguration = {
	wasmUrl: 'draco3dgltf', wasmBinaryUrl: 'draco3dgltf', numWorkers: 0,
	jsModule: require( 'draco3dgltf' ).createDecoderModule,
	wasmBinary: readFileSync( join( dracoDir, 'draco_decoder_gltf.wasm' ) ),
};

let file, ref;
try {

	file = readGlb( opt.file );
	ref = opt.reference ? readGlb( opt.reference ) : file;

} catch ( e ) {

	console.error( `check.mjs: ${ e.message }` );
	process.exit( 2 );

}

const engine = new NullEngine();
const scene = new Scene( engine );
report.babylon = NullEngine.Version;
let container = null;
try {

	container = await LoadAssetContainerAsync( new Uint8Array( file.bytes ), scene, { pluginExtension: '.glb' } );
	container.addAllToScene();
	report.loaded = true;

} catch ( e ) {

	report.error = String( e.message || e ).split( '\n' )[ 0 ];

}

if ( opt.refused ) {

	check( 'Babylon refuses the file', ! report.loaded, report.loaded ? 'it loaded' : report.error );

} else if ( ! report.loaded ) {

	check( 'Babylon loads the file', false, report.error );

} else {

	report.meshes = container.meshes.map( ( m ) => ( { name: m.name, vertices: m.getTotalVertices(), morphTargets: m.morphTargetManager ? m.morphTargetManager.numTargets : 0 } ) );
	report.animationGroups = container.animationGroups.map( ( g ) => ( { name: g.name, animations: g.targetedAnimations.length, from: g.from, to: g.to } ) );
	await checkMeshCache();

}

report.warnings = logs;
report.ok = ! failed;
print();
engine.dispose();
process.exit( failed ? 1 : 0 );

async function checkMeshCache() {

	const j = file.json;
	const prims = [];
	( j.meshes || [] ).forEach( ( m, mi ) => m.primitives.forEach( ( p, pi ) => p.targets && prims.push( { mi, pi, p } ) ) );
	if ( prims.length !== 1 ) {

		report.meshCache = `not checked: ${ prims.length } primitives with targets (the check handles one)`;
		if ( ! opt.general ) check( 'a mesh cache: one primitive with targets', false, `${ prims.length }` );
		return;

	}

	const { mi, p } = prims[ 0 ];
	const T = p.targets.length;
	const node = ( j.nodes || [] ).findIndex( ( n ) => n.mesh === mi );
	let anim = null, sampler = null;
	for ( const a of j.animations || [] ) for ( const c of a.channels ) if ( c.target.path === 'weights' && c.target.node === node ) {

		anim = anim || a;
		sampler = sampler || a.samplers[ c.sampler ];

	}

	if ( ! sampler ) {

		report.meshCache = 'not checked: no weights animation on the mesh';
		if ( ! opt.general ) check( 'a mesh cache: a weights animation on the mesh', false, 'none' );
		return;

	}

	const meshes = container.meshes.filter( ( m ) => m.morphTargetManager );
	check( 'one Babylon mesh with a morph target manager', meshes.length === 1, `${ meshes.length }` );
	if ( meshes.length !== 1 ) return;
	const mesh = meshes[ 0 ];
	const mtm = mesh.morphTargetManager;
	check( `morph target manager has the primitive's ${ T } targets`, mtm.numTargets === T, `${ mtm.numTargets }` );
	// Babylon names a group after its glTF animation, or `animation<index>` when it has no name.
	const groupName = anim.name || `animation${ j.animations.indexOf( anim ) }`;
	const groups = container.animationGroups.filter( ( g ) => g.name === groupName );
	check( 'one animation group for the weights animation', groups.length === 1, `${ groups.length }` );
	if ( mtm.numTargets !== T || groups.length !== 1 ) return;
	const group = groups[ 0 ];

	const times = readAccessor( file, sampler.input );
	const weights = readAccessor( file, sampler.output );
	const interpolation = sampler.interpolation || 'LINEAR';
	const K = times.length;
	check( 'weights output holds keys x targets values', weights.length === K * T, `${ weights.length } for ${ K } keys x ${ T }` );
	if ( weights.length !== K * T || interpolation === 'CUBICSPLINE' ) return;

	// Expected positions come from the reference's plain data: its POSITION and target accessors.
	const rp = ref.json.meshes[ mi ].primitives[ prims[ 0 ].pi ];
	const base = await readAttribute( ref, rp, 'POSITION' );
	const deltas = rp.targets.map( ( t ) => ( t.POSITION === undefined ? null : readAccessor( ref, t.POSITION ) ) );
	const V = base.length / 3;
	// float32 positions carry a relative error: the tolerance is absolute up to coordinates of 1.
	const extent = base.reduce( ( m, x ) => Math.max( m, Math.abs( x ) ), 1 );
	const tol = opt.tolerance * extent;
	check( 'Babylon geometry has the reference vertex count', mesh.getTotalVertices() === V, `${ mesh.getTotalVertices() } vs ${ V }` );
	if ( mesh.getTotalVertices() !== V ) return;
	const bBase = mesh.getVerticesData( VertexBuffer.PositionKind );
	const bTargets = [];
	for ( let i = 0; i < T; i ++ ) bTargets.push( mtm.getTarget( i ).getPositions() );

	const fps = group.targetedAnimations[ 0 ].animation.framePerSecond;
	const samples = [];
	for ( let k = 0; k < K; k ++ ) samples.push( { t: times[ k ], key: k } );
	for ( let k = 0; k + 1 < K; k ++ ) samples.push( { t: 0.5 * ( times[ k ] + times[ k + 1 ] ), key: k + 0.5 } );
	samples.sort( ( a, b ) => a.t - b.t );

	group.start( false );
	group.pause();
	let worstInfluence = 0, worstCpu = 0, worstManual = 0, worstAt = null;
	const notOneHot = [], notBlend = [];
	const expPos = new Float64Array( 3 * V ), manual = new Float64Array( 3 * V );
	for ( const s of samples ) {

		group.goToFrame( s.t * fps );
		const expected = sampleAt( times, weights, T, interpolation, s.t );
		if ( Number.isInteger( s.key ) ) {

			if ( ! expected.every( ( w, i ) => w === ( i === s.key - 1 ? 1 : 0 ) ) ) notOneHot.push( s.key );

		} else {

			// Halfway between keys k and k + 1: targets k - 1 and k at one half each (key 0 has none).
			const k = s.key - 0.5;
			const half = ( i ) => ( i === k - 1 || i === k ? 0.5 : 0 );
			if ( ! expected.every( ( w, i ) => Math.abs( w - half( i ) ) <= 1e-6 ) ) notBlend.push( s.key );

		}

		const got = [];
		for ( let i = 0; i < T; i ++ ) got.push( mtm.getTarget( i ).influence );
		for ( let i = 0; i < T; i ++ ) {

			const d = Math.abs( got[ i ] - expected[ i ] );
			if ( d > worstInfluence ) {

				worstInfluence = d;
				worstAt = { t: s.t, key: s.key, target: i, babylon: got[ i ], expected: expected[ i ] };

			}

		}

		// The frame the file means: reference base + sum of weight * reference target.
		expPos.set( base );
		manual.set( bBase );
		for ( let i = 0; i < T; i ++ ) {

			if ( expected[ i ] !== 0 && deltas[ i ] ) for ( let c = 0; c < 3 * V; c ++ ) expPos[ c ] += expected[ i ] * deltas[ i ][ c ];
			if ( got[ i ] !== 0 ) for ( let c = 0; c < 3 * V; c ++ ) manual[ c ] += got[ i ] * ( bTargets[ i ][ c ] - bBase[ c ] );

		}

		const cpu = mesh.getPositionData( false, true );
		for ( let c = 0; c < 3 * V; c ++ ) {

			worstCpu = Math.max( worstCpu, Math.abs( cpu[ c ] - expPos[ c ] ) );
			worstManual = Math.max( worstManual, Math.abs( manual[ c ] - expPos[ c ] ) );

		}

	}

	report.meshCache = { primitiveTargets: T, keys: K, interpolation, vertices: V, sampledTimes: samples.length, fps, weightsOutput: j.accessors[ sampler.output ].sparse ? `sparse (${ j.accessors[ sampler.output ].sparse.count } of ${ K * T })` : 'dense',
		sharedTargetAccessors: T - new Set( p.targets.map( ( t ) => t.POSITION ) ).size, worstInfluenceError: worstInfluence, worstAt, worstPositionErrorBabylonCpu: worstCpu, worstPositionErrorManual: worstManual };
	if ( ! opt.general ) check( 'the file\'s weights are one-hot at every key (key k: target k-1)', notOneHot.length === 0, notOneHot.length ? `not at keys ${ notOneHot.slice( 0, 8 ).join( ', ' ) }` : `${ samples.filter( ( s ) => Number.isInteger( s.key ) ).length } keys` );
	if ( ! opt.general ) check( 'the file\'s weights blend targets k-1 and k halfway between keys k and k+1 (0.5 each)', notBlend.length === 0, notBlend.length ? `not at ${ notBlend.slice( 0, 8 ).join( ', ' ) }` : `${ samples.filter( ( s ) => ! Number.isInteger( s.key ) ).length } midpoints` );
	check( 'Babylon influences == glTF sampler weights (keys and halfway)', worstInfluence <= 1e-6, `max |diff| ${ worstInfluence.toExponential( 2 ) } over ${ samples.length } times${ worstInfluence > 1e-6 ? ` (${ JSON.stringify( worstAt ) })` : '' }` );
	check( `Babylon getPositionData(morph) == reference frame (<= ${ tol.toPrecision( 3 ) })`, worstCpu <= tol, `max |diff| ${ worstCpu.toExponential( 2 ) }` );
	check( `base + sum influence * (getPositions() - base) == reference frame (<= ${ tol.toPrecision( 3 ) })`, worstManual <= tol, `max |diff| ${ worstManual.toExponential( 2 ) }` );

}

function print() {

	if ( opt.json ) {

		console.log( JSON.stringify( report, null, 1 ) );
		return;

	}

	console.log( `${ opt.file }: Babylon.js ${ report.babylon }, ${ report.loaded ? 'loaded' : `not loaded: ${ report.error }` }` );
	for ( const m of report.meshes || [] ) console.log( `  mesh ${ m.name }: ${ m.vertices } vertices${ m.morphTargets ? `, morph target manager with ${ m.morphTargets } targets` : '' }` );
	for ( const g of report.animationGroups || [] ) console.log( `  animation group ${ g.name }: ${ g.animations } animations, frames ${ g.from }..${ g.to }` );
	if ( typeof report.meshCache === 'string' ) console.log( `  mesh cache ${ report.meshCache }` );
	else if ( report.meshCache ) {

		const c = report.meshCache;
		console.log( `  mesh cache: ${ c.keys } ${ c.interpolation } keys, weights output ${ c.weightsOutput }, ${ c.sharedTargetAccessors ? `${ c.primitiveTargets } targets on ${ c.primitiveTargets - c.sharedTargetAccessors } accessors` : 'one accessor per target' }, ${ c.sampledTimes } times checked` );

	}

	for ( const w of report.warnings ) console.log( `  babylon log: ${ w }` );
	for ( const c of report.checks ) console.log( `  ${ c.ok ? 'ok  ' : 'FAIL' } ${ c.name }: ${ c.detail }` );

}
