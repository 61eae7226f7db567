// Streaming playback benchmark (docs/results/web-streaming.md): per-frame decode time in headless
// chromium and peak JS heap, HDMCMeshCache (streaming) against the expand-all plugin.
//   node web/bench/streaming.mjs FILE.glb [FILE.glb ...] [--seeks N] [--seek-decoders K] [--native NATIVE_DECODE] [--json OUT.json]
// FILE.glb: mesh caches written by `hdmc convert` (best mode, the CLI default). web/dist must be
// built (web/build.sh). Per file, each part in a fresh page of one headless chromium:
//   decoder      HDMCDecoder.openStream on the page's thread, no three.js: every target in order
//                (a warm-up pass, then three timed passes, each on a new decoder: the fastest
//                total / targets, and the slowest single target), then N seeded random targets
//                on one decoder (each a seek through its reference chain). With --native, the
//                same stream through web/bench/native_decode (fastest of 5 whole decodes / F).
//   worker       example/streaming.html?streaming=true: the mixer set to every key in order, then
//                to N seeded random keys; the worker's own time per decode (performance.now() in
//                the worker: 0.1 ms resolution without cross-origin isolation) and the main
//                thread's wait from update() to the frame shown (message round trips included);
//                3 s of idle time before the seeks, for the worker to park its decoders.
//   memory       streaming=true and streaming=false pages, each loading the file and showing every
//                key in order; CDP Runtime.getHeapUsage polled every 20 ms: the peak of usedSize
//                (V8 heap) and of usedSize + backingStorageSize (ArrayBuffers: typed arrays, the
//                main thread's wasm memory). The worker is another isolate: its wasm memory
//                (HDMCDecoder.memoryBytes() there) is reported beside it.
import { chromium } from 'playwright-core';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, dirname, join, resolve } from 'node:path';
import { startServer } from '../test/server.mjs';

const args = process.argv.slice( 2 );
const opt = ( name, fallback ) => {

	const i = args.indexOf( name );
	if ( i < 0 ) return fallback;
	const v = args[ i + 1 ];
	args.splice( i, 2 );
	return v;

};

const seeks = Number( opt( '--seeks', '100' ) );
const seekDecoders = opt( '--seek-decoders', null ); // HDMCMeshCache's seekDecoders (default: its own)
const native = opt( '--native', null ); // web/bench/native_decode.c built: native ms per frame of the same stream, same run
const jsonOut = opt( '--json', null );
const files = args.map( ( f ) => resolve( f ) );
if ( files.length === 0 ) {

	console.error( 'usage: node web/bench/streaming.mjs FILE.glb [...] [--seeks N] [--json OUT.json]' );
	process.exit( 2 );

}

if ( new Set( files.map( dirname ) ).size !== 1 ) {

	console.error( 'streaming.mjs: the files must be in one directory (served as /assets/)' );
	process.exit( 2 );

}

function randomKeys( count, n, seed ) {

	const out = [];
	let x = seed >>> 0;
	for ( let i = 0; i < count; i ++ ) {

		x ^= x << 13; x >>>= 0; x ^= x >>> 17; x ^= x << 5; x >>>= 0;
		out.push( x % n );

	}

	return out;

}

const summary = ( list ) => {

	const a = list.slice().sort( ( x, y ) => x - y );
	if ( a.length === 0 ) return null;
	const q = ( p ) => a[ Math.min( a.length - 1, Math.floor( p * a.length ) ) ];
	return { n: a.length, mean: a.reduce( ( s, x ) => s + x, 0 ) / a.length, median: q( 0.5 ), p95: q( 0.95 ), max: a[ a.length - 1 ] };

};

const { server, url } = await startServer( { assets: dirname( files[ 0 ] ) } );
const browser = await chromium.launch( {
	executablePath: process.env.HDMC_CHROMIUM || '/usr/bin/chromium', headless: true,
	args: [ '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-background-networking' ],
} );

// Runs in the page: the decoder alone.
async function decoderBench( { src, keys, native } ) {

	const { HDMCDecoder } = await import( '/dist/hdmc-decoder.mjs' );
	await HDMCDecoder.ready;
	const b = new Uint8Array( await ( await fetch( src ) ).arrayBuffer() );
	const dv = new DataView( b.buffer );
	let json, bin;
	for ( let o = 12; o + 8 <= b.byteLength; ) {

		const len = dv.getUint32( o, true ), type = dv.getUint32( o + 4, true );
		if ( type === 0x4e4f534a ) json = JSON.parse( new TextDecoder().decode( b.subarray( o + 8, o + 8 + len ) ) );
		else if ( type === 0x004e4942 ) bin = b.subarray( o + 8, o + 8 + len );
		o += 8 + len;

	}

	const ext = json.meshes[ 0 ].primitives[ 0 ].extensions.EXT_hdmc_morph_compression;
	const v = json.bufferViews[ ext.bufferView ];
	const stream = bin.subarray( v.byteOffset || 0, ( v.byteOffset || 0 ) + v.byteLength );
	const info = HDMCDecoder.readInfo( stream );
	const base = new Float32Array( info.vertexCount * 3 );
	const out = new Float32Array( info.vertexCount * 3 );
	const T = info.frameCount - 1;
	const pass = () => {

		const d = HDMCDecoder.openStream( stream, base );
		const each = [];
		const start = performance.now();
		for ( let t = 0; t < T; t ++ ) {

			const s = performance.now();
			d.decodeTarget( t, out );
			each.push( performance.now() - s );

		}

		const total = performance.now() - start;
		d.close();
		return { total, max: Math.max( ...each ) };

	};

	pass(); // warm-up: the wasm tiers up
	const passes = [ pass(), pass(), pass() ];
	const seq = { total: Math.min( ...passes.map( ( p ) => p.total ) ), max: Math.max( ...passes.map( ( p ) => p.max ) ) };
	const d = HDMCDecoder.openStream( stream, base );
	const seekMs = [];
	for ( const t of keys ) {

		const s = performance.now();
		d.decodeTarget( t, out );
		seekMs.push( performance.now() - s );

	}

	d.close();
	return { info, targets: T, sequentialMeanMs: seq.total / T, sequentialMaxMs: seq.max, seekMs, stream: native ? Array.from( stream ) : null };

}

async function page( query ) {

	const p = await browser.newPage( { viewport: { width: 800, height: 600 } } );
	const errors = [];
	p.on( 'pageerror', ( e ) => errors.push( e.message ) );
	const cdp = await p.context().newCDPSession( p );
	const peak = { used: 0, withBuffers: 0 };
	let polling = true;
	const poll = ( async () => {

		while ( polling ) {

			try {

				const h = await cdp.send( 'Runtime.getHeapUsage' );
				peak.used = Math.max( peak.used, h.usedSize );
				peak.withBuffers = Math.max( peak.withBuffers, h.usedSize + ( h.backingStorageSize || 0 ) );

			} catch ( e ) { /* page navigating */ }

			await new Promise( ( r ) => setTimeout( r, 20 ) );

		}

	} )();
	await p.goto( url + 'example/streaming.html?' + query );
	await p.waitForFunction( () => [ 'ready', 'error' ].includes( window.__hdmc.state ), null, { timeout: 120000 } );
	const state = await p.evaluate( () => window.__hdmc );
	if ( state.state !== 'ready' ) throw new Error( `${ query }: ${ state.error }` );
	return { p, state, peak, errors, stop: async () => {

		polling = false;
		await poll;
		await p.close();

	} };

}

const results = [];
for ( const file of files ) {

	const name = basename( file );
	const src = '/assets/' + name;
	const r = { file: name, bytes: readFileSync( file ).byteLength };

	// 1. The decoder alone, on the page's thread.
	{

		const p = await browser.newPage();
		await p.goto( url + 'example/streaming.html' ); // same origin, nothing loaded
		const probe = await p.evaluate( decoderBench, { src, keys: [], native: false } );
		const keys = randomKeys( seeks, probe.targets, 7 );
		const d = await p.evaluate( decoderBench, { src, keys, native: Boolean( native ) } );
		await p.close();
		if ( native ) {

			const dir = mkdtempSync( join( tmpdir(), 'hdmc-streaming-bench-' ) );
			writeFileSync( join( dir, 's.hdmc' ), Uint8Array.from( d.stream ) );
			const n = JSON.parse( execFileSync( native, [ join( dir, 's.hdmc' ), '5' ] ).toString() );
			rmSync( dir, { recursive: true, force: true } );
			r.nativeMsPerFrame = n.min_ms / n.frames;

		}

		r.vertices = d.info.vertexCount;
		r.frames = d.info.frameCount;
		r.structure = d.info.structure;
		r.decoder = { sequentialMeanMs: d.sequentialMeanMs, sequentialMaxMs: d.sequentialMaxMs, seeks: summary( d.seekMs ) };

	}

	// 2. HDMCMeshCache with its worker, and the peak heap of streaming.
	{

		const { p, state, peak, stop } = await page( `src=${ src }&streaming=true&loop=0${ seekDecoders ? '&seekDecoders=' + seekDecoders : '' }` );
		const F = r.frames, keyTimes = await p.evaluate( () => window.hdmcStreaming.keyTimes() );
		const inOrder = await p.evaluate( ( t ) => window.hdmcStreaming.showTimes( t, false, false ), keyTimes );
		const seqLog = await p.evaluate( () => window.hdmcStreaming.takeDecodeLog() );
		const stats = ( await p.evaluate( () => window.hdmcStreaming.stats() ) )[ 0 ];
		// Idle time for the worker to park its other decoders (HDMCMeshCache seekDecoders).
		await new Promise( ( res ) => setTimeout( res, 3000 ) );
		const seekTimes = randomKeys( seeks, F - 1, 11 ).map( ( k ) => keyTimes[ k + 1 ] );
		const random = await p.evaluate( ( t ) => window.hdmcStreaming.showTimes( t, false, false ), seekTimes );
		const seekLog = await p.evaluate( () => window.hdmcStreaming.takeDecodeLog() );
		const stats2 = ( await p.evaluate( () => window.hdmcStreaming.stats() ) )[ 0 ];
		// One render, as expand-all gets.
		await p.evaluate( ( t ) => window.hdmcStreaming.showTimes( t, false, true ), keyTimes.slice( 0, 2 ) );
		await new Promise( ( res ) => setTimeout( res, 100 ) );
		await stop();
		r.worker = {
			sequentialDecodeMs: summary( seqLog.slice( 1 ).map( ( e ) => e.ms ) ), // the first is the stream's first decode
			firstDecodeMs: seqLog.length ? seqLog[ 0 ].ms : null,
			sequentialWaitMs: summary( inOrder.slice( 1 ).map( ( x ) => x.waitMs ) ),
			seekDecodeMs: summary( seekLog.filter( ( e ) => e.seek ).map( ( e ) => e.ms ) ),
			seekWaitMs: summary( random.map( ( x ) => x.waitMs ) ),
		};
		r.streaming = { peakHeapBytes: peak.used, peakHeapWithBuffersBytes: peak.withBuffers, workerWasmBytes: stats2.workerHeapBytes,
			mainWasmBytes: stats2.mainWasmBytes, cacheBufferBytes: stats.bufferBytes, decoderBoundBytes: stats.wasmBytes, loadMs: state.loadMs };

	}

	// 3. Expand-all on the same file.
	{

		const { p, state, peak, stop } = await page( `src=${ src }&streaming=false&loop=0` );
		const keyTimes = await p.evaluate( () => window.hdmcStreaming.keyTimes() );
		await p.evaluate( ( t ) => window.hdmcStreaming.showTimes( t, false, false ), keyTimes );
		// One render: three.js builds the morph texture (all targets, RGBA float) on the first.
		await p.evaluate( ( t ) => window.hdmcStreaming.showTimes( t, false, true ), keyTimes.slice( 0, 2 ) );
		await new Promise( ( res ) => setTimeout( res, 100 ) );
		const mainWasmBytes = await p.evaluate( () => window.hdmcStreaming.mainWasmBytes() );
		await stop();
		r.expandAll = { peakHeapBytes: peak.used, peakHeapWithBuffersBytes: peak.withBuffers, loadMs: state.loadMs, decodeMs: state.decodeMs, mainWasmBytes };

	}

	results.push( r );
	const f = ( x, d = 3 ) => ( x === null || x === undefined ? '-' : x.toFixed( d ) );
	const mb = ( x ) => ( x / 1048576 ).toFixed( 1 );
	console.log( `${ name }: ${ r.vertices } vertices x ${ r.frames } frames (${ r.structure }), ${ r.bytes } bytes` );
	console.log( `  decoder (page thread): in order ${ f( r.decoder.sequentialMeanMs ) } ms/target (slowest ${ f( r.decoder.sequentialMaxMs, 2 ) })` +
		( native ? ` [native ${ f( r.nativeMsPerFrame ) } ms/frame: wasm/native ${ f( r.decoder.sequentialMeanMs / r.nativeMsPerFrame, 2 ) }]` : '' ) + ', ' +
		`random seeks mean ${ f( r.decoder.seeks.mean, 2 ) } median ${ f( r.decoder.seeks.median, 2 ) } max ${ f( r.decoder.seeks.max, 2 ) } ms` );
	console.log( `  worker: in order decode mean ${ f( r.worker.sequentialDecodeMs?.mean ) } p95 ${ f( r.worker.sequentialDecodeMs?.p95, 2 ) } max ${ f( r.worker.sequentialDecodeMs?.max, 2 ) } ms ` +
		`(first ${ f( r.worker.firstDecodeMs, 2 ) }), wait mean ${ f( r.worker.sequentialWaitMs?.mean, 2 ) } ms; seeks decode mean ${ f( r.worker.seekDecodeMs?.mean, 2 ) } ` +
		`max ${ f( r.worker.seekDecodeMs?.max, 2 ) } ms, wait mean ${ f( r.worker.seekWaitMs?.mean, 2 ) } max ${ f( r.worker.seekWaitMs?.max, 2 ) } ms` );
	console.log( `  peak heap: streaming ${ mb( r.streaming.peakHeapBytes ) } MiB V8, ${ mb( r.streaming.peakHeapWithBuffersBytes ) } MiB with ArrayBuffers ` +
		`(wasm: main ${ mb( r.streaming.mainWasmBytes ) } MiB, worker ${ mb( r.streaming.workerWasmBytes ) } MiB); expand-all ${ mb( r.expandAll.peakHeapBytes ) } MiB V8, ` +
		`${ mb( r.expandAll.peakHeapWithBuffersBytes ) } MiB with ArrayBuffers (wasm: main ${ mb( r.expandAll.mainWasmBytes ) } MiB)` );

}

await browser.close();
server.close();
if ( jsonOut ) writeFileSync( jsonOut, JSON.stringify( results, null, 1 ) );
