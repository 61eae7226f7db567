// EXT_hdmc_morph_compression for glTF Transform (web/dist/hdmc-gltf-transform.mjs) against the
// native CLI (HDMC_CLI); node --test, run by test/run.sh.
//
// Inputs are made with the CLI from the built-in sample (always) and from the shared glTF assets
// (../shared/data/gltf, when present). The references are `hdmc decode X.glb Y.glb` (plain
// targets) and `hdmc encode IN.glb OUT.glb` (streams). Checks:
//   - io.read of every file hdmc writes gives accessors equal, bit for bit, to the plain file's;
//   - doc.transform(hdmc({ step })) + io.write on a plain mesh cache gives the same streams, byte
//     for byte, as `hdmc encode IN OUT --step S` and a file within 1 % of its size (also with
//     NORMAL streams, a given structure, paper mode, and the default step);
//   - what io.write writes passes `hdmc decode` and the Khronos validator, and reads back;
//   - the glTF Transform CLI runs inspect / copy / prune / weld (and dedup) on every such file with
//     the shipped config (and fails without it), and its `hdmc` command compresses;
//   - a pipeline weld -> prune -> hdmc -> draco on the sample, the shared assets and the
//     horse-gallop mesh cache validates and decodes.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, readdirSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { hdmcStreams, readGlb } from './glb.mjs';

const web = resolve( fileURLToPath( new URL( '..', import.meta.url ) ) );
const root = resolve( web, '..' );
const cli = process.env.HDMC_CLI || join( root, 'build', 'hdmc' );
const sharedGltf = process.env.HDMC_SHARED_GLTF || resolve( root, '..', 'shared', 'data', 'gltf' );
const validator = join( root, 'tools', 'gltf-validator', 'validate.js' );
const gtCli = join( web, 'node_modules', '@gltf-transform', 'cli', 'bin', 'cli.js' );
const config = join( web, 'dist', 'hdmc-gltf-transform.config.mjs' );
const tmp = mkdtempSync( join( tmpdir(), 'hdmc-gltf-transform-' ) );
const at = ( f ) => resolve( tmp, f );
const hdmc = ( ...args ) => execFileSync( cli, args, { cwd: tmp, stdio: [ 'ignore', 'pipe', 'pipe' ] } ).toString();

let io, core, ext, draco3d, functions;
const written = []; // files hdmc wrote: [name, compressed, plain reference, input (validator baseline)]

// baseline: the input the file was made from; errors it already has are not counted.
// file: one path or several.
function validate( file, baseline ) {

	const files = Array.isArray( file ) ? file : [ file ];
	const r = spawnSync( process.execPath, [ validator, ...( baseline ? [ '--baseline', baseline ] : [] ), ...files ], { encoding: 'utf8', maxBuffer: 1 << 26 } );
	assert.equal( r.status, 0, `validator: ${ ( r.stdout + r.stderr ).slice( 0, 2000 ) }` );
	for ( const f of files ) assert.match( r.stdout, new RegExp( `${ f.replace( /[.*+?^${}()|[\]\\]/g, '\\$&' ) }: 0 errors` ) );

}

const same = ( a, b ) => a.constructor === b.constructor &&
	Buffer.from( a.buffer, a.byteOffset, a.byteLength ).equals( Buffer.from( b.buffer, b.byteOffset, b.byteLength ) );

// Every accessor a primitive uses (attributes, indices, targets), with a label.
function primitiveArrays( doc ) {

	const out = [];
	doc.getRoot().listMeshes().forEach( ( mesh, m ) => mesh.listPrimitives().forEach( ( prim, p ) => {

		const w = `meshes[${ m }].primitives[${ p }]`;
		for ( const s of prim.listSemantics() ) out.push( [ `${ w }.${ s }`, prim.getAttribute( s ) ] );
		if ( prim.getIndices() ) out.push( [ `${ w }.indices`, prim.getIndices() ] );
		prim.listTargets().forEach( ( t, i ) => {

			for ( const s of t.listSemantics() ) out.push( [ `${ w }.targets[${ i }].${ s }`, t.getAttribute( s ) ] );

		} );

	} ) );
	return out;

}

// Asserts that two documents' primitives hold the same accessors, bit for bit, label by label.
function assertSameArrays( docA, docB, name ) {

	const a = new Map( primitiveArrays( docA ) ), b = new Map( primitiveArrays( docB ) );
	assert.deepEqual( [ ...a.keys() ].sort(), [ ...b.keys() ].sort(), `${ name }: accessors` );
	let targets = 0;
	for ( const [ label, acc ] of a ) {

		const ref = b.get( label );
		assert.ok( acc.getArray(), `${ name }: ${ label } has no data` );
		assert.ok( same( acc.getArray(), ref.getArray() ), `${ name }: ${ label } differs` );
		assert.equal( acc.getNormalized(), ref.getNormalized(), `${ name }: ${ label } normalized` );
		if ( label.includes( '.targets[' ) ) targets ++;

	}

	assert.ok( targets > 0, `${ name }: no targets compared` );

}

before( async () => {

	assert.ok( existsSync( cli ), `hdmc CLI not found at ${ cli } (set HDMC_CLI)` );
	assert.ok( existsSync( join( web, 'dist', 'hdmc-gltf-transform.mjs' ) ), 'web/dist missing: run web/build.sh' );
	core = await import( '@gltf-transform/core' );
	functions = await import( '@gltf-transform/functions' );
	const extensions = await import( '@gltf-transform/extensions' );
	draco3d = ( await import( 'draco3dgltf' ) ).default;
	const { MeshoptDecoder, MeshoptEncoder } = await import( 'meshoptimizer' );
	await Promise.all( [ MeshoptDecoder.ready, MeshoptEncoder.ready ] );
	ext = await import( join( web, 'dist', 'hdmc-gltf-transform.mjs' ) );
	await ext.ready;
	// The CLI codes the other attributes of a stream-base primitive with EXT_meshopt_compression.
	io = new core.NodeIO()
		.registerExtensions( [ ext.EXTHDMCMorphCompression, extensions.KHRDracoMeshCompression, extensions.EXTMeshoptCompression ] )
		.registerDependencies( {
			'draco3d.decoder': await draco3d.createDecoderModule(),
			'draco3d.encoder': await draco3d.createEncoderModule(),
			'meshopt.decoder': MeshoptDecoder,
			'meshopt.encoder': MeshoptEncoder,
		} );

	hdmc( 'sample', 'sample', '--frames', '36', '--rings', '14', '--segments', '18' );
	hdmc( 'convert', 'sample', 'plain.glb', '--no-compress' );
	hdmc( 'convert', 'sample', 'plain.normals.glb', '--no-compress', '--with-normals' );
	const make = ( name, args, baseline ) => {

		hdmc( ...args );
		const out = args[ 2 ];
		const plain = out.replace( /\.(glb|gltf)$/, '.plain.$1' );
		hdmc( 'decode', out, plain );
		written.push( [ name, out, plain, baseline ] );

	};

	make( 'sample mesh cache (stream base)', [ 'convert', 'sample', 'sample.glb' ] );
	make( 'sample mesh cache .gltf', [ 'convert', 'sample', 'sample.gltf' ] );
	make( 'sample --with-normals (Draco base, NORMAL stream)', [ 'convert', 'sample', 'sample.normals.glb', '--with-normals' ] );
	make( 'sample --with-normals --raw-base', [ 'convert', 'sample', 'sample.normals.raw.glb', '--with-normals', '--raw-base' ] );
	make( 'sample --mode paper', [ 'convert', 'sample', 'sample.paper.glb', '--mode', 'paper' ] );
	make( 'sample --fallback', [ 'convert', 'sample', 'sample.fallback.glb', '--fallback' ] );
	make( 'hdmc encode of the plain mesh cache', [ 'encode', 'plain.glb', 'encoded.glb' ] );
	if ( existsSync( sharedGltf ) ) {

		for ( const f of [ 'Horse', 'flamingo', 'RobotExpressive' ] ) {

			const input = join( sharedGltf, `${ f }.glb` );
			make( `${ f }.glb (Draco base)`, [ 'encode', input, `${ f }.glb` ], input );
			make( `${ f }.glb --raw-base`, [ 'encode', input, `${ f }.raw.glb`, '--raw-base' ], input );

		}

	} else {

		console.log( `# ${ sharedGltf } absent: the shared assets are skipped` );

	}

} );

after( () => rmSync( tmp, { recursive: true, force: true } ) );

test( 'io.read decodes every hdmc file into the accessors `hdmc decode` writes, bit for bit', async () => {

	for ( const [ name, file, plain ] of written ) {

		const a = await io.read( at( file ) ), b = await io.read( at( plain ) );
		assert.ok( ! a.getRoot().listExtensionsUsed().some( ( e ) => e.extensionName === 'EXT_hdmc_morph_compression' ), `${ name }: extension kept` );
		assertSameArrays( a, b, name );
		// Each target has its own accessor, as in the plain file.
		assert.equal( a.getRoot().listAccessors().length, b.getRoot().listAccessors().length, `${ name }: accessor count` );

	}

} );

test( 'the read fails on a damaged stream, naming the extension', async () => {

	const bytes = new Uint8Array( readFileSync( at( 'sample.glb' ) ) );
	const { json } = readGlb( bytes );
	const view = json.bufferViews[ json.meshes[ 0 ].primitives[ 0 ].extensions.EXT_hdmc_morph_compression.bufferView ];
	// The GLB's BIN chunk starts after the 12-byte header, the JSON chunk and the 8-byte BIN header.
	const jsonLength = new DataView( bytes.buffer ).getUint32( 12, true );
	const binStart = 12 + 8 + jsonLength + 8;
	bytes[ binStart + ( view.byteOffset || 0 ) + view.byteLength - 10 ] ^= 0x55;
	await assert.rejects( io.readBinary( bytes ), /HDMC|checksum|CRC/i );

} );

// Streams and size of hdmc() + io.write against `hdmc encode IN OUT ...flags`.
async function compareWithNative( input, options, flags, label ) {

	const doc = await io.read( at( input ) );
	await doc.transform( ext.hdmc( options ) );
	const ours = at( `${ label }.gt.glb` ), native = at( `${ label }.native.glb` );
	await io.write( ours, doc );
	hdmc( 'encode', input, native, ...flags );
	const a = readGlb( readFileSync( ours ) ).json, b = readGlb( readFileSync( native ) ).json;
	assert.ok( a.extensionsRequired.includes( 'EXT_hdmc_morph_compression' ), `${ label }: extension not required` );
	const sa = hdmcStreams( ours ), sb = hdmcStreams( native );
	assert.equal( sa.length, sb.length, `${ label }: compressed primitives` );
	sa.forEach( ( s, i ) => assert.ok( Buffer.from( s.stream ).equals( Buffer.from( sb[ i ].stream ) ), `${ label }: POSITION stream of primitive ${ i } differs` ) );
	// Attribute streams (NORMAL, TANGENT) and the base flag, primitive by primitive.
	const extOf = ( j ) => j.meshes.flatMap( ( m ) => m.primitives.map( ( p ) => p.extensions && p.extensions.EXT_hdmc_morph_compression ) ).filter( Boolean );
	const ea = extOf( a ), eb = extOf( b );
	const bin = ( file ) => readGlb( readFileSync( file ) ).bin;
	const viewBytes = ( j, file, v ) => bin( file ).subarray( j.bufferViews[ v ].byteOffset || 0, ( j.bufferViews[ v ].byteOffset || 0 ) + j.bufferViews[ v ].byteLength );
	ea.forEach( ( e, i ) => {

		assert.equal( !! e.base, !! eb[ i ].base, `${ label }: base flag` );
		assert.deepEqual( Object.keys( e.attributes || {} ), Object.keys( eb[ i ].attributes || {} ), `${ label }: attribute streams` );
		for ( const name of Object.keys( e.attributes || {} ) ) {

			assert.ok( Buffer.from( viewBytes( a, ours, e.attributes[ name ] ) ).equals( Buffer.from( viewBytes( b, native, eb[ i ].attributes[ name ] ) ) ), `${ label }: ${ name } stream differs` );

		}

		assert.equal( ( a.bufferViews[ e.bufferView ].byteOffset || 0 ) % 4, 0, `${ label }: stream not 4-byte aligned` );

	} );
	const sizeA = statSync( ours ).size, sizeB = statSync( native ).size;
	return { ours, native, sizeA, sizeB, ratio: sizeA / sizeB };

}

test( 'doc.transform(hdmc({ step })) writes the streams of `hdmc encode --step`, byte for byte, within 1 % of its size', async () => {

	const cases = [
		[ 'plain.glb', { step: 0.003 }, [ '--step', '0.003' ], 'step' ],
		[ 'plain.glb', {}, [], 'default-step' ],
		[ 'plain.glb', { step: 0.002, structure: 'ltr' }, [ '--step', '0.002', '--structure', 'ltr' ], 'ltr' ],
		[ 'plain.glb', { step: 0.004, mode: 'paper' }, [ '--step', '0.004', '--mode', 'paper' ], 'paper' ],
		// NORMAL targets as a stream; the native encoder's default would Draco-code such a base.
		[ 'plain.normals.glb', { step: 0.003 }, [ '--step', '0.003', '--raw-base' ], 'normals' ],
	];
	for ( const [ input, options, flags, label ] of cases ) {

		const r = await compareWithNative( input, options, flags, label );
		console.log( `# ${ label }: hdmc() ${ r.sizeA } bytes, hdmc encode ${ r.sizeB } bytes (${ ( ( r.ratio - 1 ) * 100 ).toFixed( 2 )} %)` );
		assert.ok( Math.abs( r.ratio - 1 ) <= 0.01, `${ label }: ${ r.sizeA } vs ${ r.sizeB } bytes` );
		validate( r.ours );
		// The native decoder takes it and gives the targets glTF Transform reads back.
		const decoded = at( `${ label }.gt.decoded.glb` );
		hdmc( 'decode', r.ours, decoded );
		assertSameArrays( await io.read( r.ours ), await io.read( decoded ), label );

	}

} );

test( 'hdmc() on the shared assets: the streams of `hdmc encode --raw-base`, files that decode and validate', { skip: ! existsSync( sharedGltf ) && 'no shared assets' }, async () => {

	for ( const f of [ 'Horse', 'flamingo', 'RobotExpressive' ] ) {

		const input = join( sharedGltf, `${ f }.glb` );
		const r = await compareWithNative( input, { step: 0.002 }, [ '--step', '0.002', '--raw-base' ], f );
		console.log( `# ${ f }: hdmc() ${ r.sizeA } bytes, hdmc encode --raw-base ${ r.sizeB } bytes` );
		validate( r.ours, input );
		hdmc( 'decode', r.ours, at( `${ f }.gt.decoded.glb` ) );

	}

} );

test( 'read -> write round trips: plain without hdmc(), compressed again with it', async () => {

	for ( const [ name, file, , baseline ] of written ) {

		const doc = await io.read( at( file ) );
		const plainOut = at( `rt-plain-${ written.indexOf( written.find( ( w ) => w[ 1 ] === file ) ) }.glb` );
		await io.write( plainOut, doc );
		assert.ok( ! ( readGlb( readFileSync( plainOut ) ).json.extensionsUsed || [] ).includes( 'EXT_hdmc_morph_compression' ), name );
		validate( plainOut, baseline );
		await doc.transform( ext.hdmc() );
		const again = plainOut.replace( 'rt-plain', 'rt-hdmc' );
		await io.write( again, doc );
		assert.ok( readGlb( readFileSync( again ) ).json.extensionsRequired.includes( 'EXT_hdmc_morph_compression' ), name );
		validate( again, baseline );
		hdmc( 'decode', again, again.replace( '.glb', '.decoded.glb' ) );
		// What glTF Transform reads back from its own file is what the native decoder writes.
		assertSameArrays( await io.read( again ), await io.read( again.replace( '.glb', '.decoded.glb' ) ), name );

	}

} );

test( 'hdmc() options: rms meets its target, normals drop / keep, base plain, bad options throw', async () => {

	const doc = await io.read( at( 'plain.normals.glb' ) );
	const original = primitiveArrays( doc ).find( ( [ l ] ) => l.endsWith( 'targets[20].POSITION' ) )[ 1 ].getArray().slice();
	const base = doc.getRoot().listMeshes()[ 0 ].listPrimitives()[ 0 ].getAttribute( 'POSITION' ).getArray().slice();
	await doc.transform( ext.hdmc( { rms: 0.002, normals: 'drop' } ) );
	await io.write( at( 'rms.glb' ), doc );
	validate( at( 'rms.glb' ) );
	const back = await io.read( at( 'rms.glb' ) );
	const prim = back.getRoot().listMeshes()[ 0 ].listPrimitives()[ 0 ];
	assert.ok( prim.listTargets().every( ( t ) => ! t.getAttribute( 'NORMAL' ) ), 'NORMAL targets dropped' );
	const report = JSON.parse( hdmc( 'info', at( 'rms.glb' ), '--json' ) );
	const step = report.primitives[ 0 ].step;
	assert.ok( step > 0.002 && step < 0.02, `rms step ${ step }` );
	// The error of one target frame stays within the best-mode bound of its step.
	const shown = prim.listTargets()[ 20 ].getAttribute( 'POSITION' ).getArray();
	const baseBack = prim.getAttribute( 'POSITION' ).getArray();
	let worst = 0;
	for ( let i = 0; i < shown.length; i ++ ) worst = Math.max( worst, Math.abs( ( baseBack[ i ] + shown[ i ] ) - ( base[ i ] + original[ i ] ) ) );
	assert.ok( worst <= 0.8 * step * Math.SQRT2 + 1e-6, `worst ${ worst } at step ${ step }` );

	const keep = await io.read( at( 'plain.normals.glb' ) );
	await keep.transform( ext.hdmc( { normals: 'keep', base: 'plain' } ) );
	await io.write( at( 'keep.glb' ), keep );
	const kj = readGlb( readFileSync( at( 'keep.glb' ) ) ).json.meshes[ 0 ].primitives[ 0 ];
	assert.equal( kj.extensions.EXT_hdmc_morph_compression.attributes, undefined );
	assert.equal( kj.extensions.EXT_hdmc_morph_compression.base, undefined );
	validate( at( 'keep.glb' ) );
	hdmc( 'decode', at( 'keep.glb' ), at( 'keep.decoded.glb' ) );

	// Targets sharing one accessor (as dedup leaves identical ones) stay placeholders: the values
	// follow the target index.
	const shared = await io.read( at( 'plain.glb' ) );
	const sp = shared.getRoot().listMeshes()[ 0 ].listPrimitives()[ 0 ];
	const [ t0, t1, t2 ] = sp.listTargets();
	t2.setAttribute( 'POSITION', t1.getAttribute( 'POSITION' ).clone() );
	t0.setAttribute( 'POSITION', t1.getAttribute( 'POSITION' ) );
	await shared.transform( functions.prune(), ext.hdmc( { step: 0.003 } ) );
	await io.write( at( 'shared.glb' ), shared );
	const sj = readGlb( readFileSync( at( 'shared.glb' ) ) ).json;
	const sharedTargets = new Set( sj.meshes[ 0 ].primitives[ 0 ].targets.map( ( t ) => t.POSITION ) );
	assert.equal( sharedTargets.size, 1, 'one placeholder for every target' );
	assert.equal( sj.accessors[ [ ...sharedTargets ][ 0 ] ].bufferView, undefined );
	validate( at( 'shared.glb' ) );
	hdmc( 'decode', at( 'shared.glb' ), at( 'shared.decoded.glb' ) );
	const sb = await io.read( at( 'shared.glb' ) );
	assertSameArrays( sb, await io.read( at( 'shared.decoded.glb' ) ), 'shared target accessor' );

	assert.throws( () => ext.hdmc( { step: - 1 } ) );
	assert.throws( () => ext.hdmc( { structure: 'xyz' } ) );
	assert.throws( () => ext.hdmc( { step: 1, rms: 1 } ) );
	const bad = await io.read( at( 'plain.glb' ) );
	await bad.transform( ext.hdmc( { deadzone: 0.9 } ) );
	await assert.rejects( io.writeBinary( bad ), { name: 'HDMCError' } );

} );

function gt( args, withConfig = true ) {

	return spawnSync( process.execPath, [ gtCli, ...args, ...( withConfig ? [ '--config', config ] : [] ) ], { cwd: tmp, encoding: 'utf8' } );

}

// The same, asynchronously: { status, stderr }.
function gtAsync( args ) {

	return new Promise( ( done ) => {

		const child = spawn( process.execPath, [ gtCli, ...args, '--config', config ], { cwd: tmp, stdio: [ 'ignore', 'ignore', 'pipe' ] } );
		let stderr = '';
		child.stderr.on( 'data', ( d ) => ( stderr += d ) );
		child.on( 'close', ( status ) => done( { status, stderr } ) );

	} );

}

test( 'gltf-transform inspect / copy / prune / weld work on every file hdmc writes (with the config)', async () => {

	const without = gt( [ 'inspect', 'sample.glb' ], false );
	assert.notEqual( without.status, 0, 'inspect without the extension should fail' );
	assert.match( without.stderr + without.stdout, /EXT_hdmc_morph_compression/ );
	// Two CLI processes at a time (each starts in about a second); outputs validated per input.
	const jobs = [];
	for ( const [ name, file, , baseline ] of written ) {

		jobs.push( { name, args: [ 'inspect', file ] } );
		for ( const command of [ 'copy', 'prune', 'weld', ...( file === 'sample.glb' || file === 'Horse.glb' ? [ 'dedup' ] : [] ) ] ) {

			const out = `cli-${ command }-${ file.replace( /\.gltf$/, '.glb' ) }`;
			jobs.push( { name, args: [ command, file, out ], out, baseline } );

		}

	}

	const queue = jobs.slice();
	const worker = async () => {

		for ( let job; ( job = queue.shift() ); ) job.result = await gtAsync( job.args );

	};

	await Promise.all( [ worker(), worker() ] );
	for ( const job of jobs ) assert.equal( job.result.status, 0, `${ job.name }: ${ job.args[ 0 ] }: ${ job.result.stderr }` );
	const groups = new Map();
	for ( const job of jobs ) {

		if ( ! job.out ) continue;
		if ( ! groups.has( job.baseline ) ) groups.set( job.baseline, [] );
		groups.get( job.baseline ).push( at( job.out ) );

	}

	for ( const [ baseline, files ] of groups ) validate( files, baseline );

	// The config's own command compresses without the native CLI.
	const c = gt( [ 'hdmc', 'plain.glb', 'cli-hdmc.glb', '--step', '0.003' ] );
	assert.equal( c.status, 0, c.stderr );
	validate( at( 'cli-hdmc.glb' ) );
	hdmc( 'encode', 'plain.glb', 'cli-native.glb', '--step', '0.003' );
	assert.ok( Buffer.from( hdmcStreams( at( 'cli-hdmc.glb' ) )[ 0 ].stream ).equals( Buffer.from( hdmcStreams( at( 'cli-native.glb' ) )[ 0 ].stream ) ) );

} );

test( 'pipeline weld -> prune -> hdmc -> draco on the sample, the shared assets and a shared mesh cache: validator 0 errors, hdmc decode takes it', async () => {

	const inputs = [ [ 'sample mesh cache --with-normals', at( 'plain.normals.glb' ), null ] ];
	if ( existsSync( sharedGltf ) ) {

		for ( const f of [ 'Horse', 'flamingo', 'RobotExpressive' ] ) inputs.push( [ f, join( sharedGltf, `${ f }.glb` ), join( sharedGltf, `${ f }.glb` ) ] );

	}

	const sequence = join( sharedGltf, '..', 'sequences', 'horse-gallop.tar.xz' );
	if ( existsSync( sequence ) ) {

		execFileSync( 'tar', [ '-xJf', sequence, '-C', tmp ] );
		const dir = readdirSync( tmp ).find( ( d ) => d.startsWith( 'horse-gallop' ) && statSync( at( d ) ).isDirectory() );
		hdmc( 'convert', dir, 'horse-gallop.plain.glb', '--no-compress' );
		inputs.push( [ 'horse-gallop mesh cache', at( 'horse-gallop.plain.glb' ), null ] );

	}

	for ( const [ name, input, baseline ] of inputs ) {

		const doc = await io.read( input );
		await doc.transform( functions.weld(), functions.prune(), ext.hdmc(), functions.draco() );
		const out = at( `pipeline-${ name.split( ' ' )[ 0 ] }.glb` );
		await io.write( out, doc );
		const json = readGlb( readFileSync( out ) ).json;
		assert.ok( json.extensionsRequired.includes( 'EXT_hdmc_morph_compression' ) && json.extensionsRequired.includes( 'KHR_draco_mesh_compression' ), name );
		for ( const m of json.meshes ) for ( const p of m.primitives ) {

			const e = p.extensions && p.extensions.EXT_hdmc_morph_compression;
			if ( ! e ) continue;
			assert.ok( p.extensions.KHR_draco_mesh_compression, `${ name }: a compressed primitive without a Draco base` );
			assert.equal( e.base, undefined, `${ name }: a stream base next to a Draco base` );

		}

		if ( name.includes( 'with-normals' ) ) assert.ok( json.meshes[ 0 ].primitives[ 0 ].extensions.EXT_hdmc_morph_compression.attributes.NORMAL !== undefined );
		validate( out, baseline );
		const decoded = out.replace( '.glb', '.decoded.glb' );
		hdmc( 'decode', out, decoded );
		assertSameArrays( await io.read( out ), await io.read( decoded ), `pipeline ${ name }` );
		const native = out.replace( '.glb', '.native.glb' );
		hdmc( 'encode', input, native );
		console.log( `# pipeline ${ name }: ${ statSync( input ).size } -> ${ statSync( out ).size } bytes (hdmc encode: ${ statSync( native ).size })` );

	}

} );
