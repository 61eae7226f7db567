// three.js plays what the glTF Transform extension writes (node --test; run by test/run.sh).
//
// Files written by glTF Transform with hdmc() — the plain sample mesh cache compressed (stream
// base), and the pipeline weld -> prune -> hdmc -> draco on the sample with NORMAL targets — are
// loaded in headless chromium with three.js's GLTFLoader and the project's plugin
// (test/page.html's compareGltf): every base position, index and morph target must equal,
// bit for bit, the plain file `hdmc decode` writes from the same file; and the example page must
// play each (not blank, animating).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchBrowser } from './chromium.mjs';
import { startServer } from './server.mjs';
import { decodePng } from './png.mjs';

const web = resolve( fileURLToPath( new URL( '..', import.meta.url ) ) );
const root = resolve( web, '..' );
const cli = process.env.HDMC_CLI || join( root, 'build', 'hdmc' );
const tmp = mkdtempSync( join( tmpdir(), 'hdmc-gt-browser-' ) );
const hdmc = ( ...args ) => execFileSync( cli, args, { cwd: tmp, stdio: [ 'ignore', 'pipe', 'pipe' ] } ).toString();

let server, url, browser, closeBrowser;
const files = []; // [name, written by glTF Transform, plain reference]

before( async () => {

	assert.ok( existsSync( cli ), `hdmc CLI not found at ${ cli } (set HDMC_CLI)` );
	const core = await import( '@gltf-transform/core' );
	const functions = await import( '@gltf-transform/functions' );
	const { KHRDracoMeshCompression, EXTMeshoptCompression, KHRMeshQuantization } = await import( '@gltf-transform/extensions' );
	const draco3d = ( await import( 'draco3dgltf' ) ).default;
	const { MeshoptDecoder, MeshoptEncoder } = await import( 'meshoptimizer' );
	await Promise.all( [ MeshoptDecoder.ready, MeshoptEncoder.ready ] );
	const ext = await import( join( web, 'dist', 'hdmc-gltf-transform.mjs' ) );
	await ext.ready;
	const io = new core.NodeIO()
		.registerExtensions( [ ext.EXTHDMCMorphCompression, KHRDracoMeshCompression, EXTMeshoptCompression, KHRMeshQuantization ] )
		.registerDependencies( {
			'draco3d.decoder': await draco3d.createDecoderModule(),
			'draco3d.encoder': await draco3d.createEncoderModule(),
			'meshopt.decoder': MeshoptDecoder,
			'meshopt.encoder': MeshoptEncoder,
		} );
	hdmc( 'sample', 'sample', '--frames', '48', '--rings', '20', '--segments', '24' );
	hdmc( 'convert', 'sample', 'plain.glb', '--no-compress' );
	hdmc( 'convert', 'sample', 'plain.normals.glb', '--no-compress', '--with-normals' );

	const cache = await io.read( join( tmp, 'plain.glb' ) );
	await cache.transform( ext.hdmc() );
	await io.write( join( tmp, 'gt.glb' ), cache );
	files.push( [ 'hdmc() mesh cache (stream base)', 'gt.glb', 'gt.plain.glb' ] );

	const pipeline = await io.read( join( tmp, 'plain.normals.glb' ) );
	await pipeline.transform( functions.weld(), functions.prune(), ext.hdmc(), functions.draco() );
	await io.write( join( tmp, 'gt.pipeline.glb' ), pipeline );
	files.push( [ 'weld -> prune -> hdmc -> draco (NORMAL stream, Draco base)', 'gt.pipeline.glb', 'gt.pipeline.plain.glb' ] );

	for ( const [ , file, plain ] of files ) hdmc( 'decode', file, plain );

	( { server, url } = await startServer( { assets: tmp } ) );
	( { browser, close: closeBrowser } = await launchBrowser() );

} );

after( async () => {

	if ( closeBrowser ) await closeBrowser();
	if ( server ) server.close();
	rmSync( tmp, { recursive: true, force: true } );

} );

test( 'three.js + GLTFHDMCExtension load what glTF Transform wrote: targets bit-exact against `hdmc decode`', async () => {

	const page = await browser.newPage();
	const errors = [];
	page.on( 'pageerror', ( e ) => errors.push( e.message ) );
	await page.goto( url + 'test/page.html' );
	await page.waitForFunction( () => window.hdmcTestReady === true, null, { timeout: 30000 } );
	for ( const [ name, file, plain ] of files ) {

		const r = await page.evaluate( ( [ a, b ] ) => window.hdmcTest.compareGltf( a, b ), [ '/assets/' + file, '/assets/' + plain ] );
		console.log( `# ${ name }: ${ r.targets } targets (${ r.normalTargets } normal), ${ r.exact }/${ r.values } values bit-exact` );
		assert.deepEqual( r.problems, [], name );
		assert.ok( r.hdmc && r.hdmc.primitives > 0, `${ name }: the plugin decoded nothing` );
		assert.ok( r.targets > 0 && r.exact === r.values, `${ name }: ${ r.exact } of ${ r.values } exact` );
		assert.deepEqual( r.animations, r.animationsPlain, name );
		if ( name.includes( 'NORMAL' ) ) assert.ok( r.normalTargets > 0, `${ name }: no normal targets` );

	}

	await page.close();
	assert.deepEqual( errors, [] );

} );

function coverage( png, background ) {

	const { width, height, channels, pixels } = decodePng( png );
	let n = 0, total = 0;
	for ( let y = 0; y < height; y ++ ) for ( let x = Math.floor( width * 0.4 ); x < width; x ++ ) {

		const o = ( y * width + x ) * channels;
		total ++;
		if ( Math.abs( pixels[ o ] - background[ 0 ] ) + Math.abs( pixels[ o + 1 ] - background[ 1 ] ) + Math.abs( pixels[ o + 2 ] - background[ 2 ] ) > 24 ) n ++;

	}

	return n / total;

}

test( 'the example page plays what glTF Transform wrote (not blank, animating)', async () => {

	for ( const [ name, file ] of files ) {

		const page = await browser.newPage();
		const errors = [];
		page.on( 'pageerror', ( e ) => errors.push( e.message ) );
		await page.goto( url + 'example/index.html?src=/assets/' + file );
		await page.waitForFunction( () => [ 'ready', 'error' ].includes( window.__hdmc.state ), null, { timeout: 60000 } );
		const state = await page.evaluate( () => window.__hdmc );
		assert.equal( state.state, 'ready', `${ name }: ${ state.error }` );
		assert.ok( state.primitives > 0 && state.animations > 0, name );
		await page.waitForTimeout( 400 );
		const a = await page.screenshot();
		await page.waitForTimeout( 350 );
		const b = await page.screenshot();
		await page.close();
		assert.deepEqual( errors, [], name );
		const background = [ 0x20, 0x24, 0x2c ];
		const ca = coverage( a, background ), cb = coverage( b, background );
		console.log( `# ${ name }: ${ ( cb * 100 ).toFixed( 1 ) }% of the view covered` );
		assert.ok( ca > 0.005 && cb > 0.005, `${ name }: blank (${ ca }, ${ cb })` );
		assert.ok( ! a.equals( b ), `${ name }: two screenshots 350 ms apart are identical` );

	}

} );
