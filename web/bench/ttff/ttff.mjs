// Time to first frame in headless chromium, per file and network throttle:
//   node bench/ttff/ttff.mjs --manifest WORK/manifest.json --dist DIR [--reps 3] [--mbits 5,50]
//        [--latency 20] [--gzip on|off] [--out results.json]
// The manifest (prepare.mjs) lists the files (in its folder) with asset, codec, bytes and RMS.
// Every load is a fresh browser context (empty HTTP cache, cache disabled over CDP), throttled
// with Network.emulateNetworkConditions (download = upload = MBITS Mbit/s, LATENCY ms added to
// every request), served by server.mjs (gzip or not). Order: repetition, throttle, file, so the
// codecs of one asset run back to back and drift in the machine's load hits both. Prints a
// markdown table of medians and writes every sample to --out.
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { startServer } from './server.mjs';

const arg = ( name, def ) => {

	const i = process.argv.indexOf( name );
	return i > 0 ? process.argv[ i + 1 ] : def;

};

// --from RESULTS.json: print the tables of an earlier run again, without measuring.
const from = arg( '--from' ) && JSON.parse( readFileSync( arg( '--from' ), 'utf8' ) );
const manifestPath = from ? null : resolve( arg( '--manifest' ) );
const manifest = from ? { files: from.manifest } : JSON.parse( readFileSync( manifestPath, 'utf8' ) );
const reps = from ? from.reps : Number( arg( '--reps', 3 ) );
const mbits = from ? from.mbits : arg( '--mbits', '5,50' ).split( ',' ).map( Number );
const latency = from ? from.latency : Number( arg( '--latency', 20 ) );
const gzip = from ? from.gzip : arg( '--gzip', 'on' ) === 'on';
const out = arg( '--out' );
const only = arg( '--only' ); // substring of the asset name, for trying one out

const rows = manifest.files.filter( ( f ) => ( ! only || f.asset.includes( only ) ) && ( ! from || from.samples.some( ( x ) => x.name === f.file ) ) );
let server, url, browser;
if ( ! from ) {

	( { server, url } = await startServer( { dist: arg( '--dist' ), assets: dirname( manifestPath ), gzip } ) );
	const { chromium } = await import( 'playwright-core' );
	browser = await chromium.launch( {
		executablePath: process.env.HDMC_CHROMIUM || '/usr/bin/chromium',
		headless: true,
		args: [ '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
			'--disable-sync', '--no-first-run', '--use-angle=swiftshader', '--enable-unsafe-swiftshader' ],
	} );

}

async function once( row, mbit ) {

	const context = await browser.newContext( { viewport: { width: 640, height: 480 } } );
	try {

		const page = await context.newPage();
		const errors = [];
		page.on( 'pageerror', ( e ) => errors.push( e.message ) );
		const cdp = await context.newCDPSession( page );
		await cdp.send( 'Network.enable' );
		await cdp.send( 'Network.setCacheDisabled', { cacheDisabled: true } );
		const bytesPerSecond = mbit * 1e6 / 8;
		await cdp.send( 'Network.emulateNetworkConditions', { offline: false, latency, downloadThroughput: bytesPerSecond, uploadThroughput: bytesPerSecond } );
		await page.goto( `${ url }bench/ttff/index.html?codec=${ row.codec }&src=/assets/${ encodeURIComponent( row.file ) }${ row.draco ? '&draco=1' : '' }${ row.meshopt && row.codec === 'hdmc' ? '&meshopt=1' : '' }` );
		await page.waitForFunction( () => window.__ttff && window.__ttff.state !== 'loading', null, { timeout: 300000, polling: 100 } );
		const r = await page.evaluate( () => window.__ttff );
		if ( r.state !== 'done' ) throw new Error( `${ row.file } (${ row.codec }): ${ r.message }` );
		if ( errors.length ) throw new Error( `${ row.file }: page errors: ${ errors.join( '; ' ) }` );
		if ( ! ( r.drawnPixels > 100 ) ) throw new Error( `${ row.file }: the frame shows ${ r.drawnPixels } pixels of the model` );
		if ( r.morphTargets !== row.targets ) throw new Error( `${ row.file }: ${ r.morphTargets } morph targets loaded, ${ row.targets } in the file` );
		return r;

	} finally {

		await context.close();

	}

}

const samples = from ? from.samples : [];
const median = ( xs ) => {

	const s = [ ...xs ].sort( ( a, b ) => a - b );
	return s.length % 2 ? s[ ( s.length - 1 ) / 2 ] : ( s[ s.length / 2 - 1 ] + s[ s.length / 2 ] ) / 2;

};

if ( ! from ) try {

	// One unthrottled, uncounted load first: the server's gzip cache and the OS's file cache warm.
	for ( const row of rows ) await once( row, 1000 );
	for ( let rep = 0; rep < reps; rep ++ ) {

		for ( const mbit of mbits ) {

			for ( const row of rows ) {

				const r = await once( row, mbit );
				samples.push( { ...r, name: row.file, mbit, rep } );
				process.stderr.write( `ttff: rep ${ rep + 1 }/${ reps } ${ mbit } Mbit/s ${ row.file }: ${ r.t.frame.toFixed( 0 ) } ms (file from ${ r.file.start.toFixed( 0 ) } ms, ${ r.file.encodedBodySize } bytes)\n` );

			}

		}

	}

} finally {

	await browser.close();
	server.close();

}

if ( out && ! from ) writeFileSync( out, JSON.stringify( { manifest: manifest.files, reps, mbits, latency, gzip, samples }, null, 1 ) );

const fmt = ( x, d = 0 ) => x.toFixed( d ).replace( /\B(?=(\d{3})+(?!\d))/g, '\u202f' );
const lines = [];
lines.push( `gzip ${ gzip ? 'on (-9, every response)' : 'off' }; latency ${ latency } ms; median of ${ reps }; TTFF = navigation start -> first frame, ms; (file) = fetch start of the .glb -> first frame; decode / parse: first parse (warm: the same file parsed again afterwards)` );
lines.push( '' );
lines.push( `| asset | frames × vertices | codec | file bytes | transfer bytes | RMS | ${ mbits.map( ( m ) => `${ m } Mbit/s TTFF (file)` ).join( ' | ' ) } | decode ms (warm) | parse ms (warm) |` );
lines.push( `|---|---|---|---:|---:|---:|${ mbits.map( () => '---:' ).join( '|' ) }|---:|---:|` );
for ( const row of rows ) {

	const s = samples.filter( ( x ) => x.name === row.file );
	const cells = mbits.map( ( m ) => {

		const ss = s.filter( ( x ) => x.mbit === m );
		return `${ fmt( median( ss.map( ( x ) => x.t.frame ) ) ) } (${ fmt( median( ss.map( ( x ) => x.t.frame - x.file.start ) ) ) })`;

	} );
	const transfer = median( s.map( ( x ) => x.file.encodedBodySize ) );
	lines.push( `| ${ row.asset } | ${ row.shape } | ${ row.label } | ${ fmt( row.bytes ) } | ${ fmt( transfer ) } | ${ row.rms.toPrecision( 4 ) } | ${ cells.join( ' | ' ) } | ${ fmt( median( s.map( ( x ) => x.decodeMs ) ), 1 ) } (${ fmt( median( s.map( ( x ) => x.warmDecodeMs ) ), 1 ) }) | ${ fmt( median( s.map( ( x ) => x.parseMs ) ), 0 ) } (${ fmt( median( s.map( ( x ) => x.warmParseMs ) ), 0 ) }) |` );

}

// Where the time goes (medians, ms from navigation start unless said): the page's own modules
// (three.js, GLTFLoader) loaded and run; the file's transfer (fetch start -> last byte); the
// decoder ready (its modules, WASM, and Draco's for hdmc); GLTFLoader's parse; render() called
// -> next animation frame.
lines.push( '' );
lines.push( `| asset | codec | Mbit/s | page script starts | file transfer ms | decoder ready | parse ms | render -> frame ms | other requests: transfer bytes (count) |` );
lines.push( '|---|---|---:|---:|---:|---:|---:|---:|---:|' );
for ( const row of rows ) for ( const m of mbits ) {

	const s = samples.filter( ( x ) => x.name === row.file && x.mbit === m );
	const med = ( f ) => fmt( median( s.map( f ) ) );
	lines.push( `| ${ row.asset } | ${ row.codec } | ${ m } | ${ med( ( x ) => x.t.script ) } | ${ med( ( x ) => x.file.responseEnd - x.file.start ) } | ${ med( ( x ) => x.t.decoderReady ) } | ${ med( ( x ) => x.parseMs ) } | ${ med( ( x ) => x.t.frame - x.t.rendered ) } | ${ med( ( x ) => x.other.encodedBodySize ) } (${ med( ( x ) => x.other.count ) }) |` );

}

// Every load's TTFF, so the spread behind each median is in view.
lines.push( '' );
lines.push( `| asset | codec | ${ mbits.map( ( m ) => `${ m } Mbit/s: every TTFF, sorted (ms)` ).join( ' | ' ) } |` );
lines.push( `|---|---|${ mbits.map( () => '---' ).join( '|' ) }|` );
for ( const row of rows ) {

	const cells = mbits.map( ( m ) => samples.filter( ( x ) => x.name === row.file && x.mbit === m ).map( ( x ) => x.t.frame ).sort( ( a, b ) => a - b ).map( ( x ) => fmt( x ) ).join( ', ' ) );
	lines.push( `| ${ row.asset } | ${ row.codec } | ${ cells.join( ' | ' ) } |` );

}

console.log( lines.join( '\n' ) );
