// Decode speed of the same streams: native libhdmc (bench/native_decode) vs the WASM build in
// Debian's headless chromium (and in Node). Usage (bench/run.sh does all of it):
//   node bench/bench.mjs NATIVE_DECODE REPEAT FILE.glb...
// Each file's EXT_hdmc_morph_compression streams are decoded REPEAT times in each runtime; the
// fastest and the median total per file are printed as a Markdown table (ms).
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, dirname, join, resolve } from 'node:path';
import { chromium } from 'playwright-core';
import { startServer } from '../test/server.mjs';
import { hdmcStreams } from '../test/glb.mjs';
import { HDMCDecoder } from '../dist/hdmc-decoder.mjs';

const [ native, repeatArg, ...files ] = process.argv.slice( 2 );
const repeat = Number( repeatArg ) || 20;
if ( ! native || files.length === 0 ) {

	console.error( 'usage: node bench/bench.mjs NATIVE_DECODE REPEAT FILE.glb...' );
	process.exit( 2 );

}

const tmp = mkdtempSync( join( tmpdir(), 'hdmc-bench-' ) );
const profile = mkdtempSync( join( tmpdir(), 'hdmc-bench-chromium-' ) );
const dirs = [ ...new Set( files.map( ( f ) => dirname( resolve( f ) ) ) ) ];
if ( dirs.length !== 1 ) throw new Error( 'put the files in one folder' );
const { server, url } = await startServer( { assets: dirs[ 0 ] } );
const browser = await chromium.launchPersistentContext( profile, {
	executablePath: process.env.HDMC_CHROMIUM || '/usr/bin/chromium', headless: true,
	args: [ '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
		'--disable-component-update', '--disable-sync', '--no-first-run' ],
} );
const page = await browser.newPage();
await page.goto( url + 'test/page.html' );
await page.waitForFunction( () => window.hdmcTestReady === true );
await HDMCDecoder.ready;

const median = ( a ) => a.slice().sort( ( x, y ) => x - y )[ a.length >> 1 ];
const rows = [];
for ( const file of files ) {

	const streams = hdmcStreams( file );
	let nMin = 0, nMed = 0, frames = 0, vertices = 0, bytes = 0;
	streams.forEach( ( s, i ) => {

		const p = join( tmp, `${ i }.hdmc` );
		writeFileSync( p, s.stream );
		const r = JSON.parse( execFileSync( native, [ p, String( repeat ) ] ).toString() );
		nMin += r.min_ms;
		nMed += r.median_ms;
		frames += r.frames;
		vertices = Math.max( vertices, r.vertices );
		bytes += s.stream.byteLength;

	} );
	const b = await page.evaluate( ( [ u, n ] ) => window.hdmcTest.bench( u, n ), [ '/assets/' + basename( file ), repeat ] );
	const nodeTimes = [];
	for ( let k = 0; k < repeat; k ++ ) {

		const t0 = performance.now();
		for ( const s of streams ) HDMCDecoder.decodeMorphTargets( s.stream, new Float32Array( HDMCDecoder.readInfo( s.stream ).vertexCount * 3 ), s.targets );
		nodeTimes.push( performance.now() - t0 );

	}

	rows.push( [ basename( file ), streams.length, frames, vertices, bytes, statSync( file ).size,
		nMin, nMed, b.minMs, b.medianMs, Math.min( ...nodeTimes ), median( nodeTimes ) ] );

}

await browser.close();
server.close();
rmSync( tmp, { recursive: true, force: true } );
rmSync( profile, { recursive: true, force: true } );

const f = ( x ) => x.toFixed( 2 );
console.log( `| file | streams | frames | max vertices | stream bytes | native min / median ms | chromium wasm min / median ms | wasm / native (min) | node wasm min / median ms |` );
console.log( `|---|---|---|---|---|---|---|---|---|` );
for ( const r of rows ) {

	console.log( `| ${ r[ 0 ] } | ${ r[ 1 ] } | ${ r[ 2 ] } | ${ r[ 3 ] } | ${ r[ 4 ] } | ${ f( r[ 6 ] ) } / ${ f( r[ 7 ] ) } | ${ f( r[ 8 ] ) } / ${ f( r[ 9 ] ) } | ${ ( r[ 8 ] / r[ 6 ] ).toFixed( 2 ) }x | ${ f( r[ 10 ] ) } / ${ f( r[ 11 ] ) } |` );

}
