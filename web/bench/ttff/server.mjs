// Static server for the time-to-first-frame benchmark, on 127.0.0.1:
//   /node_modules/  web/node_modules (three.js, its loaders, the meshopt decoder, Draco)
//   /dist/          DIST (a copy of web/dist taken by run.sh, so a rebuild mid-run changes nothing)
//   /bench/ttff/    this folder (the page)
//   /assets/        ASSETS (the files measured)
// gzip: every response, whatever its type, gzip -9 (precompressed once, kept in memory, as
// nginx's gzip_static serves .gz files) when the request accepts it; off: the bytes as they are.
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';

const TYPES = {
	'.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript',
	'.json': 'application/json', '.wasm': 'application/wasm', '.glb': 'model/gltf-binary',
};

export function startServer( { dist, assets, gzip } ) {

	const here = resolve( fileURLToPath( new URL( '.', import.meta.url ) ) );
	const web = resolve( here, '..', '..' );
	const roots = [ [ '/node_modules/', join( web, 'node_modules' ) ], [ '/dist/', resolve( dist ) ],
		[ '/bench/ttff/', here ], [ '/assets/', resolve( assets ) ] ];
	const cache = new Map(); // file -> { body, gz }
	const server = createServer( async ( req, res ) => {

		try {

			const path = decodeURIComponent( new URL( req.url, 'http://x' ).pathname );
			const hit = roots.find( ( [ p ] ) => path.startsWith( p ) );
			if ( ! hit ) throw Object.assign( new Error( 'no root' ), { status: 404 } );
			const [ prefix, root ] = hit;
			const file = normalize( join( root, path.slice( prefix.length ) ) );
			if ( ! file.startsWith( root + sep ) ) throw Object.assign( new Error( 'outside' ), { status: 403 } );
			let entry = cache.get( file );
			if ( ! entry ) {

				if ( ! ( await stat( file ) ).isFile() ) throw Object.assign( new Error( 'not a file' ), { status: 404 } );
				const body = await readFile( file );
				entry = { body, gz: gzip ? gzipSync( body, { level: 9 } ) : null };
				cache.set( file, entry );

			}

			const zip = entry.gz && /\bgzip\b/.test( req.headers[ 'accept-encoding' ] || '' );
			const body = zip ? entry.gz : entry.body;
			const headers = { 'Content-Type': TYPES[ extname( file ) ] || 'application/octet-stream', 'Cache-Control': 'no-store',
				'Content-Length': body.length };
			if ( zip ) headers[ 'Content-Encoding' ] = 'gzip';
			res.writeHead( 200, headers );
			res.end( req.method === 'HEAD' ? undefined : body );

		} catch ( e ) {

			res.writeHead( e.status || 404, { 'Content-Type': 'text/plain' } );
			res.end( String( e.status || 404 ) );

		}

	} );
	return new Promise( ( ok, fail ) => {

		server.once( 'error', fail );
		server.listen( 0, '127.0.0.1', () => ok( { server, url: `http://127.0.0.1:${ server.address().port }/` } ) );

	} );

}
