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
		.registerExtensions( [ ext.EXTHDMCMorphCompression, extensions.KHRDracoMeshCompression, extensions.EXTMeshoptCompression, extensions.KHRMeshQuantization ] )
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
		// The extension stays in the document (written compressed again, below).
		assert.ok( a.getRoot().listExtensionsUsed().some( ( e ) => e.extensionName === 'EXT_hdmc_morph_compression' ), `${ name }: extension dropped` );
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
	hdmc( 'encode', input, native, '--coarse-base', ...flags ); // hdmc() takes the stream's base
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
		// NORMAL targets as a stream, a plain base (the default takes it from the stream and codes
		// NORMAL with EXT_meshopt_compression: the last test).
		[ 'plain.normals.glb', { step: 0.003, base: 'plain' }, [ '--step', '0.003', '--raw-base' ], 'normals' ],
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
		const r = await compareWithNative( input, { step: 0.002, base: 'plain' }, [ '--step', '0.002', '--raw-base' ], f );
		console.log( `# ${ f }: hdmc() ${ r.sizeA } bytes, hdmc encode --raw-base ${ r.sizeB } bytes` );
		validate( r.ours, input );
		hdmc( 'decode', r.ours, at( `${ f }.gt.decoded.glb` ) );

	}

} );

test( 'read -> write round trips: plain once the extension is disposed, compressed again with hdmc()', async () => {

	for ( const [ name, file, , baseline ] of written ) {

		const doc = await io.read( at( file ) );
		const plainOut = at( `rt-plain-${ written.indexOf( written.find( ( w ) => w[ 1 ] === file ) ) }.glb` );
		doc.getRoot().listExtensionsUsed().find( ( e ) => e.extensionName === 'EXT_hdmc_morph_compression' ).dispose();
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
	hdmc( 'encode', 'plain.glb', 'cli-native.glb', '--step', '0.003', '--coarse-base' );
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

// ------------------------------------------------------------------------------------------------
// A document read with the extension is written compressed again (as glTF Transform's own Draco
// and meshopt extensions do): untouched primitives keep their stream bytes, changed ones are coded
// again with the settings read from the stream.

const NAME = 'EXT_hdmc_morph_compression';
const usesDraco = ( file ) => ( readGlbOrGltf( file ).extensionsUsed || [] ).includes( 'KHR_draco_mesh_compression' );
// glTF Transform codes these again by its own rules (and its CLI decodes meshopt for good).
const usesOtherCodec = ( file ) => usesDraco( file ) || ( readGlbOrGltf( file ).extensionsUsed || [] ).includes( 'EXT_meshopt_compression' );
function readGlbOrGltf( file ) {

	return file.endsWith( '.gltf' ) ? JSON.parse( readFileSync( file, 'utf8' ) ) : readGlb( readFileSync( file ) ).json;

}

// Every stream of a file (POSITION and attribute streams), primitive by primitive, as Buffers.
function allStreams( file ) {

	const json = readGlbOrGltf( file );
	const uri = file.endsWith( '.gltf' ) && json.buffers[ 0 ].uri;
	const bin = ! uri ? readGlb( readFileSync( file ) ).bin
		: uri.startsWith( 'data:' ) ? Buffer.from( uri.slice( uri.indexOf( ',' ) + 1 ), 'base64' ) : readFileSync( resolve( file, '..', uri ) );
	const view = ( v ) => Buffer.from( bin.subarray( json.bufferViews[ v ].byteOffset || 0, ( json.bufferViews[ v ].byteOffset || 0 ) + json.bufferViews[ v ].byteLength ) );
	const out = [];
	for ( const m of json.meshes || [] ) for ( const p of m.primitives ) {

		const e = p.extensions && p.extensions[ NAME ];
		if ( ! e ) continue;
		out.push( { base: !! e.base, position: view( e.bufferView ),
			attributes: Object.fromEntries( Object.entries( e.attributes || {} ).map( ( [ k, v ] ) => [ k, view( v ) ] ) ) } );

	}

	return out;

}

function assertSameStreams( a, b, name ) {

	const sa = allStreams( a ), sb = allStreams( b );
	assert.equal( sa.length, sb.length, `${ name }: compressed primitives` );
	sa.forEach( ( s, i ) => {

		assert.ok( s.position.equals( sb[ i ].position ), `${ name }: primitive ${ i }: POSITION stream differs` );
		assert.deepEqual( Object.keys( s.attributes ), Object.keys( sb[ i ].attributes ), `${ name }: primitive ${ i }: attribute streams` );
		for ( const k of Object.keys( s.attributes ) ) assert.ok( s.attributes[ k ].equals( sb[ i ].attributes[ k ] ), `${ name }: primitive ${ i }: ${ k } stream differs` );
		assert.equal( s.base, sb[ i ].base, `${ name }: primitive ${ i }: base flag` );

	} );

}

// What a player shows of every target of every primitive: fl32(base + target), per label.
function shownFrames( doc ) {

	const out = new Map();
	doc.getRoot().listMeshes().forEach( ( mesh, m ) => mesh.listPrimitives().forEach( ( prim, p ) => {

		const base = prim.getAttribute( 'POSITION' ).getArray();
		prim.listTargets().forEach( ( t, i ) => {

			const d = t.getAttribute( 'POSITION' );
			if ( d ) out.set( `meshes[${ m }].primitives[${ p }].targets[${ i }]`, Float32Array.from( base, ( b, k ) => b + d.getArray()[ k ] ) );

		} );

	} ) );
	return out;

}

// Largest difference between the frames two documents show, and the largest coordinate.
function frameDifference( docA, docB, name ) {

	const a = shownFrames( docA ), b = shownFrames( docB );
	assert.deepEqual( [ ...a.keys() ], [ ...b.keys() ], `${ name }: targets` );
	let worst = 0, scale = 0;
	for ( const [ k, fa ] of a ) {

		const fb = b.get( k );
		assert.equal( fa.length, fb.length, `${ name }: ${ k } vertices` );
		for ( let i = 0; i < fa.length; i ++ ) {

			worst = Math.max( worst, Math.abs( fa[ i ] - fb[ i ] ) );
			scale = Math.max( scale, Math.abs( fb[ i ] ) );

		}

	}

	return { worst, scale };

}

// The files to round-trip: everything hdmc wrote above, and pcow (the tracker's file) when the
// shared sequences are present.
function roundTripInputs() {

	const inputs = written.map( ( [ name, file, plain, baseline ] ) => ( { name, file, plain, baseline } ) );
	const pcow = join( sharedGltf, '..', 'sequences', 'pcow.tar.xz' );
	if ( existsSync( pcow ) ) {

		if ( ! existsSync( at( 'pcow.glb' ) ) ) {

			execFileSync( 'tar', [ '-xJf', pcow, '-C', tmp ] );
			hdmc( 'convert', 'pcow', 'pcow.glb' );
			hdmc( 'decode', 'pcow.glb', 'pcow.plain.glb' );

		}

		inputs.push( { name: 'pcow mesh cache', file: 'pcow.glb', plain: 'pcow.plain.glb', baseline: null } );

	}

	return inputs;

}

// Checks one written file against its input: still hdmc (used, and required when the input
// requires it), decodes with `hdmc decode`, and shows the input's frames: bit for bit (every
// accessor, through the native decoder) when the base is not Draco- or meshopt-coded, else the
// frames to a float rounding (glTF Transform codes a Draco base again at its own quantisation,
// meshopt's index codec may rotate triangles; the stream's targets are relative to whichever base
// the file has). Returns the size ratio.
async function checkKeptHdmc( input, out, label ) {

	const json = readGlbOrGltf( at( out ) ), inJson = readGlbOrGltf( at( input.file ) );
	assert.ok( ( json.extensionsUsed || [] ).includes( NAME ), `${ label }: ${ NAME } dropped` );
	assert.equal( ( json.extensionsRequired || [] ).includes( NAME ), ( inJson.extensionsRequired || [] ).includes( NAME ), `${ label }: required` );
	const decoded = at( out.replace( /\.(glb|gltf)$/, '.decoded.glb' ) );
	hdmc( 'decode', out, decoded );
	const back = await io.read( decoded ), ref = await io.read( at( input.plain ) );
	if ( ! usesOtherCodec( at( input.file ) ) ) assertSameArrays( back, ref, label );
	else {

		const { worst, scale } = frameDifference( back, ref, label );
		assert.ok( worst <= scale * 2 ** - 22, `${ label }: shown frames differ by ${ worst }` );

	}

	return statSync( at( out ) ).size / statSync( at( input.file ) ).size;

}

test( 'io.read -> io.write of an hdmc file, no hdmc(): still hdmc, the same streams byte for byte, within 1 % (no Draco or meshopt base), the same targets', async () => {

	for ( const input of roundTripInputs() ) {

		const doc = await io.read( at( input.file ) );
		assert.ok( doc.getRoot().listExtensionsUsed().some( ( e ) => e.extensionName === NAME ), `${ input.name }: extension not kept in the document` );
		const out = `keep-${ input.file.replace( /\.gltf$/, '.glb' ) }`;
		await io.write( at( out ), doc );
		assertSameStreams( at( out ), at( input.file ), input.name );
		const ratio = await checkKeptHdmc( input, out, input.name );
		console.log( `# read -> write ${ input.name }: ${ statSync( at( input.file ) ).size } -> ${ statSync( at( out ) ).size } bytes (${ ( ( ratio - 1 ) * 100 ).toFixed( 2 ) } %)` );
		if ( ! usesOtherCodec( at( input.file ) ) && ! input.file.endsWith( '.gltf' ) ) assert.ok( ratio <= 1.01, `${ input.name }: ${ ratio }` ); // smaller is fine (glTF Transform lays the rest out again)
		validate( at( out ), input.baseline );

	}

} );

test( 'gltf-transform copy / prune / weld with the config keep an hdmc file hdmc, within 1 % (no Draco or meshopt base), the same streams and targets', async () => {

	const inputs = roundTripInputs().filter( ( i ) => [ 'sample.glb', 'encoded.glb', 'sample.normals.raw.glb', 'sample.paper.glb', 'pcow.glb', 'Horse.glb', 'RobotExpressive.raw.glb' ].includes( i.file ) );
	const jobs = [];
	for ( const input of inputs ) for ( const command of [ 'copy', 'prune', 'weld' ] ) jobs.push( { input, command, out: `gt-${ command }-${ input.file }` } );
	const queue = jobs.slice();
	const worker = async () => {

		for ( let job; ( job = queue.shift() ); ) job.result = await gtAsync( [ job.command, job.input.file, job.out ] );

	};

	await Promise.all( [ worker(), worker() ] );
	for ( const { input, command, out, result } of jobs ) {

		const label = `${ command } ${ input.name }`;
		assert.equal( result.status, 0, `${ label }: ${ result.stderr }` );
		const ratio = await checkKeptHdmc( input, out, label );
		console.log( `# gltf-transform ${ label }: ${ statSync( at( input.file ) ).size } -> ${ statSync( at( out ) ).size } bytes (${ ( ( ratio - 1 ) * 100 ).toFixed( 2 ) } %)` );
		if ( ! usesOtherCodec( at( input.file ) ) ) assert.ok( ratio <= 1.01, `${ label }: ${ ratio }` );
		// Nothing these commands do changes a primitive here (weld only reorders, and is undone
		// for the write): every stream is the input's.
		if ( ! usesDraco( at( input.file ) ) ) assertSameStreams( at( out ), at( input.file ), label );

	}

	validate( jobs.filter( ( j ) => ! j.input.baseline ).map( ( j ) => at( j.out ) ) );

} );

test( 'a changed primitive of a read document is coded again with the settings read from its stream: `hdmc encode --step S --structure X` of the same change', async () => {

	for ( const [ file, flags ] of [ [ 'sample.glb', [] ], [ 'sample.paper.glb', [ '--mode', 'paper' ] ], [ 'sample.normals.raw.glb', [ '--raw-base' ] ] ] ) {

		const info = JSON.parse( hdmc( 'info', file, '--json' ) ).primitives[ 0 ];
		const doc = await io.read( at( file ) );
		// Scaled by 2 (base and targets): every stream must change.
		for ( const mesh of doc.getRoot().listMeshes() ) functions.transformMesh( mesh, [ 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1 ] );
		const out = `changed-${ file }`;
		await io.write( at( out ), doc );
		const after = JSON.parse( hdmc( 'info', out, '--json' ) ).primitives[ 0 ];
		assert.equal( after.step, info.step, `${ file }: step` );
		assert.equal( after.structure, info.structure, `${ file }: structure` );
		assert.ok( ! allStreams( at( out ) )[ 0 ].position.equals( allStreams( at( file ) )[ 0 ].position ), `${ file }: stream not coded again` );
		// The same change written plain, then coded by the CLI with the read settings.
		const plain = `changed-plain-${ file }`;
		const copy = await io.read( at( file ) );
		for ( const mesh of copy.getRoot().listMeshes() ) functions.transformMesh( mesh, [ 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1 ] );
		copy.getRoot().listExtensionsUsed().find( ( e ) => e.extensionName === NAME ).dispose();
		await io.write( at( plain ), copy );
		const native = `changed-native-${ file }`;
		hdmc( 'encode', plain, native, '--step', String( info.step ), '--structure', info.structure, '--coarse-base', ...flags );
		assertSameStreams( at( out ), at( native ), `${ file } changed` );
		validate( at( out ) );
		// And it shows the changed frames to within the step.
		const { worst } = frameDifference( await io.read( at( out ) ), copy, file );
		assert.ok( worst <= info.step * 2, `${ file }: changed frames off by ${ worst } (step ${ info.step })` );

	}

} );

test( 'hdmc() takes the base from the stream for primitives with other attributes too, as `hdmc encode` does', async () => {

	const doc = await io.read( at( 'plain.normals.glb' ) );
	await doc.transform( ext.hdmc( { step: 0.003, meshopt: ( await import( '@gltf-transform/extensions' ) ).EXTMeshoptCompression } ) );
	await io.write( at( 'policy.glb' ), doc );
	hdmc( 'encode', 'plain.normals.glb', 'policy.native.glb', '--step', '0.003', '--coarse-base' );
	const ours = allStreams( at( 'policy.glb' ) ), native = allStreams( at( 'policy.native.glb' ) );
	assert.ok( native[ 0 ].base, 'the CLI takes the base from the stream' );
	assertSameStreams( at( 'policy.glb' ), at( 'policy.native.glb' ), 'POSITION + NORMAL primitive' );
	const json = readGlb( readFileSync( at( 'policy.glb' ) ) ).json;
	assert.ok( json.extensionsRequired.includes( 'EXT_meshopt_compression' ), 'NORMAL not coded with EXT_meshopt_compression' );
	console.log( `# hdmc() POSITION + NORMAL: ${ statSync( at( 'policy.glb' ) ).size } bytes, hdmc encode ${ statSync( at( 'policy.native.glb' ) ).size }` );
	validate( at( 'policy.glb' ) );
	assertSameArrays( await io.read( at( 'policy.glb' ) ), await io.read( ( hdmc( 'decode', 'policy.glb', 'policy.decoded.glb' ), at( 'policy.decoded.glb' ) ) ), 'policy' );

} );
