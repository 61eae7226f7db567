// Browser test of the WASM decoder and the three.js plugin (node --test; run by test/run.sh).
//
// Makes its inputs with the project's CLI (HDMC_CLI): the built-in sample as a raw .hdmc stream
// and as a compressed mesh-cache .glb (always), plus the shared glTF assets (../shared/data/gltf,
// when present) compressed with `hdmc encode` (Draco base, the default, and --raw-base). The references are the
// C++ decoder's outputs: `hdmc decode X.hdmc DIR` (OBJ frames, %.9g, exact for float32) and
// `hdmc decode X.glb Y.glb` (plain float targets). web/ is served on 127.0.0.1; Debian's
// chromium is driven headless with playwright-core, on software GL.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchBrowser } from './chromium.mjs';
import { startServer } from './server.mjs';
import { decodePng } from './png.mjs';
import { writeCorruptCopy } from './glb.mjs';

const web = resolve( fileURLToPath( new URL( '..', import.meta.url ) ) );
const root = resolve( web, '..' );
const cli = process.env.HDMC_CLI || join( root, 'build', 'hdmc' );
const sharedGltf = process.env.HDMC_SHARED_GLTF || resolve( root, '..', 'shared', 'data', 'gltf' );

const tmp = mkdtempSync( join( tmpdir(), 'hdmc-web-' ) );
const hdmc = ( ...args ) => execFileSync( cli, args, { cwd: tmp, stdio: [ 'ignore', 'pipe', 'pipe' ] } ).toString();

let server, url, browser, closeBrowser; // browser: a persistent BrowserContext
const pairs = []; // [name, compressed.glb, plain.glb]

before( async () => {

	assert.ok( existsSync( cli ), `hdmc CLI not found at ${ cli } (set HDMC_CLI)` );
	assert.ok( existsSync( join( web, 'dist', 'hdmc-three.mjs' ) ), 'web/dist missing: run web/build.sh' );

	// The project's own sample: always available.
	hdmc( 'sample', 'sample', '--frames', '24', '--rings', '20', '--segments', '24' );
	hdmc( 'encode', 'sample', 'sample.hdmc' );
	hdmc( 'decode', 'sample.hdmc', 'sample-decoded' );
	hdmc( 'convert', 'sample', 'sample.glb' );
	hdmc( 'decode', 'sample.glb', 'sample.plain.glb' );
	pairs.push( [ 'sample mesh cache', 'sample.glb', 'sample.plain.glb' ] );

	// The same as a .gltf (JSON, data-URI buffer).
	hdmc( 'convert', 'sample', 'sample.gltf' );
	hdmc( 'decode', 'sample.gltf', 'sample.plain.gltf' );
	pairs.push( [ 'sample mesh cache .gltf', 'sample.gltf', 'sample.plain.gltf' ] );

	// With NORMAL targets: their own HDMC stream, decoded into morphAttributes.normal.
	hdmc( 'convert', 'sample', 'sample.normals.glb', '--with-normals' );
	hdmc( 'decode', 'sample.normals.glb', 'sample.normals.plain.glb' );
	pairs.push( [ 'sample mesh cache --with-normals', 'sample.normals.glb', 'sample.normals.plain.glb' ] );

	// Shared real assets, when this checkout has them.
	if ( existsSync( sharedGltf ) ) {

		for ( const f of [ 'Horse.glb', 'flamingo.glb', 'RobotExpressive.glb' ] ) {

			if ( ! existsSync( join( sharedGltf, f ) ) ) continue;
			const stem = f.replace( /\.glb$/, '' );
			hdmc( 'encode', join( sharedGltf, f ), `${ stem }.hdmc.glb` );
			hdmc( 'decode', `${ stem }.hdmc.glb`, `${ stem }.plain.glb` );
			pairs.push( [ f, `${ stem }.hdmc.glb`, `${ stem }.plain.glb` ] );

		}

		if ( existsSync( join( sharedGltf, 'Horse.glb' ) ) ) {

			// The pipeline of web/README: gltfpack (KHR_mesh_quantization: integer base and targets), then hdmc.
			execFileSync( process.execPath, [ join( web, 'node_modules', 'gltfpack', 'cli.js' ), '-i', join( sharedGltf, 'Horse.glb' ), '-o', 'Horse.packed.glb' ], { cwd: tmp, stdio: 'ignore' } );
			hdmc( 'encode', 'Horse.packed.glb', 'Horse.packed.hdmc.glb' );
			hdmc( 'decode', 'Horse.packed.hdmc.glb', 'Horse.packed.plain.glb' );
			pairs.push( [ 'Horse.glb via gltfpack', 'Horse.packed.hdmc.glb', 'Horse.packed.plain.glb' ] );
			hdmc( 'encode', join( sharedGltf, 'Horse.glb' ), 'Horse.fallback.glb', '--fallback' );
			// Loaded without the plugin, the file shows its fallback data (a fallback keeps a Draco base).
			pairs.push( [ 'Horse.glb --fallback (plugin vs its own fallback data)', 'Horse.fallback.glb', 'Horse.fallback.glb' ] );
			hdmc( 'encode', join( sharedGltf, 'Horse.glb' ), 'Horse.nomeshopt.glb', '--no-meshopt' );
			hdmc( 'decode', 'Horse.nomeshopt.glb', 'Horse.nomeshopt.plain.glb' );
			pairs.push( [ 'Horse.glb --no-meshopt (Draco base)', 'Horse.nomeshopt.glb', 'Horse.nomeshopt.plain.glb' ] );
			hdmc( 'encode', join( sharedGltf, 'Horse.glb' ), 'Horse.raw.glb', '--raw-base' );
			hdmc( 'decode', 'Horse.raw.glb', 'Horse.raw.plain.glb' );
			pairs.push( [ 'Horse.glb --raw-base', 'Horse.raw.glb', 'Horse.raw.plain.glb' ] );
			hdmc( 'encode', join( sharedGltf, 'Horse.glb' ), 'Horse.draco.glb', '--draco-base' );
			hdmc( 'decode', 'Horse.draco.glb', 'Horse.draco.plain.glb' );
			pairs.push( [ 'Horse.glb --draco-base', 'Horse.draco.glb', 'Horse.draco.plain.glb' ] );

		}

	} else {

		console.log( `shared glTF assets not found at ${ sharedGltf }: testing on the project's sample only` );

	}

	// A corrupted copy: one payload byte of the HDMC stream flipped (its packet CRC must catch it).
	writeCorruptCopy( join( tmp, 'sample.glb' ), join( tmp, 'sample.corrupt.glb' ) );

	( { server, url } = await startServer( { assets: tmp } ) );
	( { browser, close: closeBrowser } = await launchBrowser() );

} );

after( async () => {

	if ( closeBrowser ) await closeBrowser();
	if ( server ) server.close();
	rmSync( tmp, { recursive: true, force: true } );

} );

async function testPage() {

	const page = await browser.newPage();
	const errors = [];
	page.on( 'pageerror', ( e ) => errors.push( e.message ) );
	await page.goto( url + 'test/page.html' );
	await page.waitForFunction( () => window.hdmcTestReady === true, null, { timeout: 30000 } );
	return { page, errors };

}

function readObjFrame( path ) {

	const out = [];
	for ( const line of readFileSync( path, 'utf8' ).split( '\n' ) ) {

		if ( line.startsWith( 'v ' ) ) for ( const x of line.slice( 2 ).trim().split( /\s+/ ) ) out.push( Math.fround( Number( x ) ) );

	}

	return Float32Array.from( out );

}

test( 'raw stream: the WASM decoder in chromium reproduces `hdmc decode` bit for bit', async () => {

	const { page, errors } = await testPage();
	const r = await page.evaluate( () => window.hdmcTest.decodeRaw( '/assets/sample.hdmc' ) );
	await page.close();
	assert.deepEqual( errors, [] );
	const objs = readdirSync( join( tmp, 'sample-decoded' ) ).filter( ( f ) => f.endsWith( '.obj' ) );
	assert.equal( r.info.frameCount, 24 );
	assert.equal( r.frames.length, objs.length );
	let values = 0, exact = 0, maxAbs = 0;
	for ( let f = 0; f < r.frames.length; f ++ ) {

		const b = Buffer.from( r.frames[ f ], 'base64' );
		const got = new Float32Array( b.buffer, b.byteOffset, b.byteLength / 4 );
		const want = readObjFrame( join( tmp, 'sample-decoded', `${ f + 1 }.obj` ) );
		assert.equal( got.length, want.length, `frame ${ f }` );
		for ( let i = 0; i < got.length; i ++ ) {

			values ++;
			if ( got[ i ] === want[ i ] ) exact ++;
			maxAbs = Math.max( maxAbs, Math.abs( got[ i ] - want[ i ] ) );

		}

	}

	console.log( `raw stream: ${ r.frames.length } frames x ${ r.info.vertexCount } vertices, ${ exact }/${ values } values bit-exact, max |diff| ${ maxAbs }, decode ${ r.ms.toFixed( 2 ) } ms` );
	assert.ok( maxAbs <= 1e-6, `max |diff| ${ maxAbs } > 1e-6` );
	assert.equal( exact, values, 'not bit-exact with the native decoder' );

} );

test( 'HDMCDecoder under Node (file: URL wasm loading) matches `hdmc decode` too', async () => {

	const { HDMCDecoder } = await import( '../dist/hdmc-decoder.mjs' );
	await HDMCDecoder.ready;
	const stream = readFileSync( join( tmp, 'sample.hdmc' ) );
	const r = HDMCDecoder.decodeFrames( stream );
	assert.equal( r.frames.length, 24 );
	assert.equal( r.indices.length, r.info.triangleCount * 3 );
	for ( let f = 0; f < r.frames.length; f ++ ) assert.deepEqual( r.frames[ f ], readObjFrame( join( tmp, 'sample-decoded', `${ f + 1 }.obj` ) ) );
	// Morph targets are frame i + 1 minus the base, in float32.
	const targets = HDMCDecoder.decodeMorphTargets( stream, r.frames[ 0 ], 23 );
	assert.equal( targets.length, 23 );
	assert.equal( targets[ 4 ][ 7 ], Math.fround( r.frames[ 5 ][ 7 ] - r.frames[ 0 ][ 7 ] ) );
	assert.throws( () => HDMCDecoder.decodeMorphTargets( stream, r.frames[ 0 ], 22 ), /24 frames of 482 vertices, expected 23/ );
	assert.throws( () => HDMCDecoder.readInfo( stream.subarray( 0, 30 ) ), ( e ) => e.name === 'HDMCError' && e.code < 0 );

} );

test( 'GLTFHDMCExtension: morphAttributes.position equals the targets `hdmc decode` writes', async () => {

	assert.ok( pairs.length >= 1 );
	const { page, errors } = await testPage();
	for ( const [ name, compressed, plain ] of pairs ) {

		const r = await page.evaluate( ( [ a, b ] ) => window.hdmcTest.compareGltf( a, b ), [ '/assets/' + compressed, '/assets/' + plain ] );
		console.log( `${ name }: ${ r.meshes } morph meshes, ${ r.targets } targets (${ r.types }), ${ r.exact }/${ r.values } values bit-exact, max |diff| ${ r.maxAbs }, ` +
			`${ r.hdmc.primitives } streams (${ r.hdmc.streamBytes } bytes) decoded in ${ r.hdmc.decodeMs.toFixed( 2 ) } ms; ` +
			`${ r.attributeValues || 0 } values of other base attributes identical` );
		assert.deepEqual( r.problems, [], name );
		assert.ok( r.meshes > 0 && r.meshes === r.meshesPlain, `${ name }: ${ r.meshes } vs ${ r.meshesPlain } morph meshes` );
		assert.ok( r.hdmc.primitives > 0, `${ name }: plugin decoded nothing` );
		assert.equal( r.hdmcPlain, undefined ); // the plain file never reached the plugin
		assert.ok( r.targets > 0 && r.values > 0 );
		assert.ok( r.relative, `${ name }: targets not relative` );
		assert.ok( r.influencesOk, `${ name }: morphTargetInfluences` );
		assert.deepEqual( r.animations, r.animationsPlain, `${ name }: animations differ` );
		assert.ok( r.maxAbs <= 1e-6, `${ name }: max |diff| ${ r.maxAbs } > 1e-6` );
		assert.equal( r.exact, r.values, `${ name }: not bit-exact` );
		if ( name.includes( '--with-normals' ) ) assert.ok( r.normalTargets > 0, `${ name }: no normal targets compared` );
		// The shared assets have UVs, colors or normals besides POSITION.
		if ( /^(Horse|flamingo|RobotExpressive)/.test( name ) ) assert.ok( r.attributeValues > 0, `${ name }: no other attribute compared` );

	}

	await page.close();
	assert.deepEqual( errors, [] );

} );

test( 'a corrupted stream makes the load fail (no partially decoded primitive)', async () => {

	const { page } = await testPage();
	const r = await page.evaluate( () => window.hdmcTest.tryLoad( '/assets/sample.corrupt.glb' ) );
	await page.close();
	assert.equal( r.ok, false );
	assert.match( r.error, /HDMC|checksum|CRC/i );

} );

function coverage( png, background ) {

	// Fraction of pixels (right of the info panel) that differ clearly from the background.
	const { width, height, channels, pixels } = decodePng( png );
	let n = 0, total = 0;
	for ( let y = 0; y < height; y ++ ) for ( let x = Math.floor( width * 0.4 ); x < width; x ++ ) {

		const o = ( y * width + x ) * channels;
		total ++;
		if ( Math.abs( pixels[ o ] - background[ 0 ] ) + Math.abs( pixels[ o + 1 ] - background[ 1 ] ) + Math.abs( pixels[ o + 2 ] - background[ 2 ] ) > 24 ) n ++;

	}

	return n / total;

}

// A Draco base (Horse.glb, when the shared assets are here) and a base the stream supplies (the
// sample mesh cache, always).
for ( const wanted of [ 'Horse.glb', 'sample mesh cache' ] ) test( `example page (${ wanted }): loads a compressed .glb, plays it, shows decode time and size, is not blank`, async ( t ) => {

	const file = pairs.find( ( p ) => p[ 0 ] === wanted );
	if ( ! file ) return t.skip( `${ wanted } not available` );
	const shot = wanted === 'Horse.glb' ? 'example.png' : 'example-stream-base.png';
	const page = await browser.newPage();
	const errors = [];
	page.on( 'pageerror', ( e ) => errors.push( e.message ) );
	await page.goto( url + 'example/index.html?src=/assets/' + file[ 1 ] );
	await page.waitForFunction( () => [ 'ready', 'error' ].includes( window.__hdmc.state ), null, { timeout: 60000 } );
	const state = await page.evaluate( () => window.__hdmc );
	assert.equal( state.state, 'ready', state.error );
	assert.equal( state.fileBytes, readFileSync( join( tmp, file[ 1 ] ) ).byteLength );
	assert.ok( state.primitives > 0 && state.decodeMs > 0 && state.animations > 0 );
	const text = await page.textContent( '#stats' );
	assert.match( text, /decode time\s+[\d.]+ ms/ );
	assert.match( text, /file size\s+[\d.]+ KiB/ );

	await page.waitForTimeout( 400 );
	const a = await page.screenshot();
	await page.waitForTimeout( 350 );
	const b = await page.screenshot();
	mkdirSync( join( web, 'test-results' ), { recursive: true } );
	writeFileSync( join( web, 'test-results', shot ), b );
	await page.close();
	assert.deepEqual( errors, [] );

	const background = [ 0x20, 0x24, 0x2c ];
	const ca = coverage( a, background ), cb = coverage( b, background );
	console.log( `example page (${ file[ 0 ] }): ${ ( cb * 100 ).toFixed( 1 ) }% of the view covered; screenshot in web/test-results/${ shot }` );
	assert.ok( ca > 0.005 && cb > 0.005, `screenshot blank (${ ca }, ${ cb } covered)` );
	assert.ok( ! a.equals( b ), 'two screenshots 350 ms apart are identical: the animation does not play' );

} );
