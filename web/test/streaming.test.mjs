// Browser test of streaming playback (HDMCMeshCache through GLTFHDMCExtension's streaming option,
// web/example/streaming.html) in headless chromium (node --test; run by test/run.sh).
//
// Inputs made with the project's CLI (HDMC_CLI): a 320-frame sample mesh cache (`hdmc sample`,
// `hdmc convert`: always), the same with NORMAL streams (--with-normals --raw-base), and the
// shared 400-frame sequence chickenCrossing (../shared/data/sequences, when present). The
// reference is the plain file `hdmc decode X.glb Y.glb` writes: its base and float targets,
// read here from the .glb bytes without three.js.
//
// What is checked: the page sets the animation time, the mixer computes the file's weights, the
// cache shows them; for every shown frame the test recomputes, from the influences the page
// reports and hdmc decode's targets, base + sum of w * T in binary64 rounded to float32 (the
// definition in hdmc-mesh-cache.mjs) and requires the shown position (and normal) buffer to be
// BIT-EXACT equal to it; at a key that is fl32(base + T_key), the value three.js's expand-all
// path shows for the same key. The influences themselves are checked against the sampler:
// key k of the file shows frame k, linear between keys. Every key of each file is played in
// order, then a seeded random order of seeks (also with parked seek decoders), then a real-time
// playback; an off-by-one player (every request asks the worker for the next target) must fail
// the same comparison.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchBrowser } from './chromium.mjs';
import { startServer } from './server.mjs';
import { decodePng } from './png.mjs';
import { readGlb, hdmcStreams, writeCorruptCopy } from './glb.mjs';

const web = resolve( fileURLToPath( new URL( '..', import.meta.url ) ) );
const root = resolve( web, '..' );
const cli = process.env.HDMC_CLI || join( root, 'build', 'hdmc' );
const sharedData = process.env.HDMC_SHARED_DATA || resolve( root, '..', 'shared', 'data' );

const tmp = mkdtempSync( join( tmpdir(), 'hdmc-streaming-' ) );
const hdmc = ( ...args ) => execFileSync( cli, args, { cwd: tmp, stdio: [ 'ignore', 'pipe', 'pipe' ] } ).toString();

let server, url, browser, closeBrowser;
const files = []; // { name, glb, plain, frames }

// Float accessor data (non-sparse) of a .glb, as float32 values.
function floats( json, bin, index ) {

	const a = json.accessors[ index ];
	assert.equal( a.componentType, 5126, `accessor ${ index } is not float` );
	assert.equal( a.sparse, undefined, `accessor ${ index } is sparse` );
	const n = { SCALAR: 1, VEC3: 3 }[ a.type ];
	const v = json.bufferViews[ a.bufferView ];
	const stride = v.byteStride || n * 4;
	const dv = new DataView( bin.buffer, bin.byteOffset + ( v.byteOffset || 0 ) + ( a.byteOffset || 0 ) );
	const out = new Float32Array( a.count * n );
	for ( let i = 0; i < a.count; i ++ ) for ( let c = 0; c < n; c ++ ) out[ i * n + c ] = dv.getFloat32( i * stride + c * 4, true );
	return out;

}

// What `hdmc decode` wrote: base, targets (POSITION and NORMAL) and key times.
function reference( plainGlb ) {

	const { json, bin } = readGlb( readFileSync( join( tmp, plainGlb ) ) );
	const p = json.meshes[ 0 ].primitives[ 0 ];
	assert.equal( p.extensions, undefined, `${ plainGlb }: expected a plain primitive (no Draco, no HDMC)` );
	const ref = {
		base: floats( json, bin, p.attributes.POSITION ),
		targets: p.targets.map( ( t ) => floats( json, bin, t.POSITION ) ),
		baseNormal: p.attributes.NORMAL !== undefined ? floats( json, bin, p.attributes.NORMAL ) : null,
		normalTargets: p.targets[ 0 ].NORMAL !== undefined ? p.targets.map( ( t ) => floats( json, bin, t.NORMAL ) ) : null,
		times: floats( json, bin, json.animations[ 0 ].samplers[ 0 ].input ),
	};
	return ref;

}

// base + sum of w * T in ascending target order, binary64, stored as float32.
function blend( base, targets, influences ) {

	const out = new Float32Array( base.length );
	const sorted = [ ...influences ].sort( ( a, b ) => a[ 0 ] - b[ 0 ] );
	for ( let i = 0; i < base.length; i ++ ) {

		let s = base[ i ];
		for ( const [ t, w ] of sorted ) s += w * targets[ t ][ i ];
		out[ i ] = s;

	}

	return out;

}

// The influences the file's sampler gives at time t (one-hot keys, LINEAR): key k shows frame k,
// i.e. target k - 1 (none for k = 0).
function expectedInfluences( times, t ) {

	let k = 0;
	while ( k + 1 < times.length && times[ k + 1 ] <= t ) k ++;
	if ( k + 1 >= times.length ) return k > 0 ? [ [ k - 1, 1 ] ] : [];
	const a = ( t - times[ k ] ) / ( times[ k + 1 ] - times[ k ] );
	const out = [];
	if ( k > 0 && a !== 1 ) out.push( [ k - 1, 1 - a ] );
	if ( a !== 0 ) out.push( [ k, a ] );
	return out;

}

const fromBase64 = ( s ) => {

	const b = Buffer.from( s, 'base64' );
	return new Float32Array( b.buffer, b.byteOffset, b.byteLength / 4 );

};

// Compares shown frames with the reference; returns counts and the first few differences.
function compare( ref, records ) {

	const r = { frames: 0, values: 0, exact: 0, maxAbs: 0, keys: new Set(), influenceProblems: [], bad: [] };
	for ( const rec of records ) {

		const want = expectedInfluences( ref.times, rec.time );
		const got = rec.influences;
		if ( want.length !== got.length || want.some( ( [ t, w ], i ) => got[ i ][ 0 ] !== t || Math.abs( got[ i ][ 1 ] - w ) > 1e-9 ) ) {

			r.influenceProblems.push( `t=${ rec.time }: influences ${ JSON.stringify( got ) }, sampler ${ JSON.stringify( want ) }` );

		}

		for ( const [ t ] of got ) r.keys.add( t );
		const checks = [ [ 'position', rec.positions, ref.base, ref.targets ] ];
		if ( ref.normalTargets ) checks.push( [ 'normal', rec.normals, ref.baseNormal, ref.normalTargets ] );
		let frameOk = true;
		for ( const [ kind, data, base, targets ] of checks ) {

			assert.ok( data, `t=${ rec.time }: no ${ kind } buffer` );
			const shown = fromBase64( data ), expected = blend( base, targets, got );
			assert.equal( shown.length, expected.length );
			for ( let i = 0; i < shown.length; i ++ ) {

				r.values ++;
				if ( Object.is( shown[ i ], expected[ i ] ) ) r.exact ++;
				else frameOk = false;
				const d = Math.abs( shown[ i ] - expected[ i ] );
				if ( ! ( d <= r.maxAbs ) ) r.maxAbs = Number.isNaN( d ) ? Infinity : d;

			}

			if ( ! frameOk && r.bad.length < 3 ) r.bad.push( `t=${ rec.time } ${ kind } (${ JSON.stringify( got ) })` );

		}

		r.frames ++;
		if ( ! frameOk ) r.badFrames = ( r.badFrames || 0 ) + 1;

	}

	r.keys = r.keys.size;
	return r;

}

before( async () => {

	assert.ok( existsSync( cli ), `hdmc CLI not found at ${ cli } (set HDMC_CLI)` );
	assert.ok( existsSync( join( web, 'dist', 'hdmc-mesh-cache.mjs' ) ), 'web/dist missing or old: run web/build.sh' );

	hdmc( 'sample', 'sample', '--frames', '320', '--rings', '20', '--segments', '24' );
	hdmc( 'convert', 'sample', 'sample.glb' ); // best mode, the CLI default; base from the stream
	hdmc( 'decode', 'sample.glb', 'sample.plain.glb' );
	files.push( { name: 'sample 320 frames', glb: 'sample.glb', plain: 'sample.plain.glb', frames: 320 } );
	hdmc( 'convert', 'sample', 'sample.normals.glb', '--with-normals', '--raw-base' );
	hdmc( 'decode', 'sample.normals.glb', 'sample.normals.plain.glb' );
	files.push( { name: 'sample 320 frames --with-normals', glb: 'sample.normals.glb', plain: 'sample.normals.plain.glb', frames: 320 } );

	const chicken = join( sharedData, 'sequences', 'chickenCrossing.tar.xz' );
	if ( existsSync( chicken ) ) {

		execFileSync( 'tar', [ '-xJf', chicken, '-C', tmp ] );
		hdmc( 'convert', 'chickenCrossing', 'chickenCrossing.glb' );
		hdmc( 'decode', 'chickenCrossing.glb', 'chickenCrossing.plain.glb' );
		files.push( { name: 'chickenCrossing', glb: 'chickenCrossing.glb', plain: 'chickenCrossing.plain.glb', frames: 400 } );

	} else {

		console.log( `${ chicken } not found: streaming tested on the project's sample only` );

	}

	// One payload byte of the stream flipped: the worker's open must refuse it.
	writeCorruptCopy( join( tmp, 'sample.glb' ), join( tmp, 'sample.corrupt.glb' ) );

	( { server, url } = await startServer( { assets: tmp } ) );
	( { browser, close: closeBrowser } = await launchBrowser() );

} );

after( async () => {

	if ( closeBrowser ) await closeBrowser();
	if ( server ) server.close();
	rmSync( tmp, { recursive: true, force: true } );

} );

async function open( query ) {

	const page = await browser.newPage();
	const errors = [];
	page.on( 'pageerror', ( e ) => errors.push( e.message ) );
	await page.goto( url + 'example/streaming.html?' + query );
	await page.waitForFunction( () => [ 'ready', 'error' ].includes( window.__hdmc.state ), null, { timeout: 60000 } );
	return { page, errors, state: await page.evaluate( () => window.__hdmc ) };

}

async function showTimes( page, times ) {

	const out = [];
	for ( let i = 0; i < times.length; i += 100 ) {

		out.push( ...await page.evaluate( ( t ) => window.hdmcStreaming.showTimes( t ), times.slice( i, i + 100 ) ) );

	}

	return out;

}

// A seeded permutation (xorshift), so a failure replays.
function shuffled( list, seed ) {

	const a = list.slice();
	let x = seed >>> 0 || 1;
	for ( let i = a.length - 1; i > 0; i -- ) {

		x ^= x << 13; x >>>= 0; x ^= x >>> 17; x ^= x << 5; x >>>= 0;
		const j = x % ( i + 1 );
		[ a[ i ], a[ j ] ] = [ a[ j ], a[ i ] ];

	}

	return a;

}

for ( const file of [ 'sample 320 frames', 'sample 320 frames --with-normals', 'chickenCrossing' ] ) {

	test( `streaming ${ file }: every key and a point between keys in order, then random seeks, bit-exact against hdmc decode`, async ( t ) => {

		const f = files.find( ( x ) => x.name === file );
		if ( ! f ) return t.skip( 'shared data not present' );
		const ref = reference( f.plain );
		assert.equal( ref.times.length, f.frames );
		const { page, errors, state } = await open( `src=/assets/${ f.glb }&streaming=true` );
		assert.equal( state.state, 'ready', state.error );
		assert.equal( state.streamed, 1 );
		assert.equal( state.targets, 0, 'streaming must not expand targets' );

		// In order: each key, and 0.37 of the way to the next one.
		const times = [];
		for ( let k = 0; k < ref.times.length; k ++ ) {

			times.push( ref.times[ k ] );
			if ( k + 1 < ref.times.length ) times.push( ref.times[ k ] + 0.37 * ( ref.times[ k + 1 ] - ref.times[ k ] ) );

		}

		const t0 = Date.now();
		const inOrder = compare( ref, await showTimes( page, times ) );
		const seeks = compare( ref, await showTimes( page, shuffled( times, 12345 ).slice( 0, 80 ) ) );
		const stats = ( await page.evaluate( () => window.hdmcStreaming.stats() ) )[ 0 ];
		await page.close();
		console.log( `${ file }: ${ inOrder.frames } frames in order (${ inOrder.keys } targets shown), ${ inOrder.exact }/${ inOrder.values } values bit-exact; ` +
			`${ seeks.frames } random seeks, ${ seeks.exact }/${ seeks.values } bit-exact; worker: ${ stats.decoded } decodes, mean ` +
			`${ ( stats.decodeMs / stats.decoded ).toFixed( 3 ) } ms, max ${ stats.maxDecodeMs.toFixed( 2 ) } ms, ${ stats.seeks } out of order (${ Date.now() - t0 } ms)` );
		assert.deepEqual( errors, [] );
		for ( const r of [ inOrder, seeks ] ) {

			assert.deepEqual( r.influenceProblems.slice( 0, 3 ), [] );
			assert.deepEqual( r.bad, [] );
			assert.equal( r.exact, r.values );

		}

		assert.ok( inOrder.frames >= 2 * f.frames - 1 && inOrder.keys === f.frames - 1, `${ inOrder.keys } targets shown` );
		assert.ok( f.frames >= 300 );

	} );

}

test( 'HDMCDecoder.openStream under Node: any target in any order equals decodeMorphTargets; bad calls throw', async () => {

	const { HDMCDecoder } = await import( '../dist/hdmc-decoder.mjs' );
	await HDMCDecoder.ready;
	const ref = reference( files[ 0 ].plain );
	const [ s ] = hdmcStreams( join( tmp, files[ 0 ].glb ) );
	const all = HDMCDecoder.decodeMorphTargets( s.stream, ref.base, s.targets );
	const d = HDMCDecoder.openStream( s.stream, ref.base );
	const out = new Float32Array( ref.base.length );
	let checked = 0;
	for ( const t of shuffled( [ ...all.keys() ], 99 ).slice( 0, 60 ) ) {

		assert.deepEqual( d.decodeTarget( t, out ), all[ t ], `target ${ t }` );
		assert.deepEqual( d.decodeTarget( t ), ref.targets[ t ], `target ${ t } against hdmc decode` );
		checked ++;

	}

	assert.equal( d.frameInfo( 0 ).type, 'I' );
	assert.throws( () => d.decodeTarget( s.targets ), ( e ) => e.name === 'HDMCError' && e.code === - 11 );
	assert.throws( () => d.decodeFrame( 0, new Float32Array( 3 ) ), /output holds 3 floats/ );
	d.close();
	d.close();
	assert.throws( () => d.decodeFrame( 0 ), /closed/ );
	assert.ok( checked === 60 );

} );

test( 'seekDecoders 3: random seeks served by parked decoders stay bit-exact', async () => {

	const f = files[ 0 ];
	const ref = reference( f.plain );
	const { page, errors, state } = await open( `src=/assets/${ f.glb }&streaming=true&seekDecoders=3` );
	assert.equal( state.state, 'ready', state.error );
	// Idle time for the worker to park two decoders (at frames 106 and 213 of 320).
	await page.evaluate( () => new Promise( ( r ) => setTimeout( r, 1500 ) ) );
	const times = shuffled( ref.times.slice( 1 ), 777 ).slice( 0, 60 );
	const r = compare( ref, await showTimes( page, times ) );
	const stats = ( await page.evaluate( () => window.hdmcStreaming.stats() ) )[ 0 ];
	await page.close();
	console.log( `seekDecoders 3: ${ r.frames } random seeks, ${ r.exact }/${ r.values } values bit-exact; worker: ${ stats.decoded } decodes, mean ` +
		`${ ( stats.decodeMs / stats.decoded ).toFixed( 3 ) } ms, max ${ stats.maxDecodeMs.toFixed( 2 ) } ms` );
	assert.deepEqual( errors, [] );
	assert.deepEqual( r.influenceProblems.slice( 0, 3 ), [] );
	assert.deepEqual( r.bad, [] );
	assert.equal( r.exact, r.values );

} );

test( 'negative control: an off-by-one player (each request asks for the next target) fails the comparison', async () => {

	const f = files[ 0 ];
	const ref = reference( f.plain );
	// No animation loop (loop=0): nothing is decoded before the offset is in place, so every
	// target the page shows comes through it.
	const { page, state } = await open( `src=/assets/${ f.glb }&streaming=true&loop=0` );
	assert.equal( state.state, 'ready', state.error );
	await page.evaluate( () => window.hdmcStreaming.injectTargetOffset( 1 ) );
	const times = [ 150, 151, 200, 250, 251 ].map( ( k ) => ref.times[ k ] );
	times.push( ref.times[ 120 ] + 0.5 * ( ref.times[ 121 ] - ref.times[ 120 ] ) );
	const r = compare( ref, await showTimes( page, times ) );
	await page.close();
	console.log( `off-by-one player: ${ r.badFrames || 0 }/${ r.frames } frames differ, ${ r.exact }/${ r.values } values equal, max |diff| ${ r.maxAbs }` );
	assert.deepEqual( r.influenceProblems, [] ); // the mixer is right; the frames are not
	assert.equal( r.badFrames, r.frames, 'every shown frame must differ from the reference' );

} );

test( 'real-time playback: 320 animation frames in requestAnimationFrame, sampled frames bit-exact', async () => {

	const f = files.find( ( x ) => x.name === 'chickenCrossing' ) || files[ 0 ];
	const ref = reference( f.plain );
	const { page, errors, state } = await open( `src=/assets/${ f.glb }&streaming=true` );
	assert.equal( state.state, 'ready', state.error );
	// 2x the clip's speed: about one key per displayed frame at 60 Hz, a new decode every frame.
	const r = await page.evaluate( () => window.hdmcStreaming.playRealtime( { frames: 320, timeScale: 2, sampleEvery: 4 } ) );
	const c = compare( ref, r.samples );
	await page.close();
	console.log( `real time (${ f.name }, 2x speed): ${ r.frames } animation frames, ${ r.current } showed the mixer's current influences, ` +
		`${ r.stale } the previous frame (decode pending); ${ r.keys } targets used; ${ c.frames } sampled frames, ${ c.exact }/${ c.values } values bit-exact` );
	assert.deepEqual( errors, [] );
	assert.equal( r.frames, 320 );
	assert.ok( c.frames > 10 );
	assert.deepEqual( c.bad, [] );
	assert.equal( c.exact, c.values );

} );

test( "streaming option: 'auto' expands below the threshold, streams above it; a corrupt stream rejects the load", async () => {

	let o = await open( 'src=/assets/sample.glb&streaming=auto' );
	assert.equal( o.state.state, 'ready', o.state.error );
	assert.equal( o.state.streamed, 0 );
	assert.equal( o.state.targets, 319 );
	await o.page.close();
	// 319 targets x 482 vertices x 12 bytes = 1 845 096 bytes expanded.
	o = await open( 'src=/assets/sample.glb&streaming=auto&threshold=1845095' );
	assert.equal( o.state.streamed, 1 );
	assert.equal( o.state.targets, 0 );
	await o.page.close();
	o = await open( 'src=/assets/sample.glb&streaming=auto&threshold=1845096' );
	assert.equal( o.state.streamed, 0 );
	await o.page.close();
	o = await open( 'src=/assets/sample.glb&streaming=false' );
	assert.equal( o.state.streamed, 0 );
	await o.page.close();
	o = await open( 'src=/assets/sample.corrupt.glb&streaming=true' );
	await o.page.close();
	assert.equal( o.state.state, 'error' );
	assert.match( o.state.error, /HDMC|checksum|CRC/i );

} );

test( 'example page: streams, animates, is not blank', async () => {

	const { page, errors, state } = await open( 'src=/assets/sample.normals.glb' );
	assert.equal( state.state, 'ready', state.error );
	assert.equal( state.streamed, 1 );
	await page.waitForTimeout( 400 );
	const a = await page.screenshot();
	await page.waitForTimeout( 350 );
	const b = await page.screenshot();
	const text = await page.textContent( '#stats' );
	await page.close();
	mkdirSync( join( web, 'test-results' ), { recursive: true } );
	writeFileSync( join( web, 'test-results', 'streaming.png' ), b );
	assert.deepEqual( errors, [] );
	assert.match( text, /mode\s+streaming/ );
	assert.match( text, /decoded\s+\d+ targets/ );
	const { width, height, channels, pixels } = decodePng( b );
	// Right of the info panel: pixels clearly off the background.
	let covered = 0, total = 0;
	for ( let y = 0; y < height; y ++ ) for ( let x = Math.floor( width * 0.45 ); x < width; x ++ ) {

		const o = ( y * width + x ) * channels;
		total ++;
		if ( Math.abs( pixels[ o ] - 0x20 ) + Math.abs( pixels[ o + 1 ] - 0x24 ) + Math.abs( pixels[ o + 2 ] - 0x2c ) > 24 ) covered ++;

	}

	console.log( `example page: ${ ( 100 * covered / total ).toFixed( 1 ) }% of the view covered; screenshot in web/test-results/streaming.png` );
	assert.ok( covered / total > 0.005, 'blank' );
	assert.ok( ! a.equals( b ), 'two screenshots 350 ms apart are identical: not animating' );

} );
