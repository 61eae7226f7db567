// Tiny static file server for the browser test and for trying the example page by hand:
//   node test/server.mjs [--port N] [--assets DIR]
// serves web/ at / and DIR (test-generated .glb/.hdmc files) at /assets/, on 127.0.0.1 only.
// Prints "listening http://127.0.0.1:PORT/" once ready (port 0 picks a free one).
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
	'.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript',
	'.json': 'application/json', '.wasm': 'application/wasm', '.glb': 'model/gltf-binary',
	'.gltf': 'model/gltf+json', '.bin': 'application/octet-stream', '.hdmc': 'application/octet-stream',
	'.png': 'image/png', '.css': 'text/css', '.obj': 'text/plain',
};

export function startServer( { port = 0, assets = null } = {} ) {

	const webRoot = resolve( fileURLToPath( new URL( '..', import.meta.url ) ) );
	const roots = [ [ '/assets/', assets && resolve( assets ) ], [ '/', webRoot ] ].filter( ( r ) => r[ 1 ] );
	const server = createServer( async ( req, res ) => {

		try {

			const path = decodeURIComponent( new URL( req.url, 'http://x' ).pathname );
			const [ prefix, root ] = roots.find( ( [ p ] ) => path.startsWith( p ) );
			let file = normalize( join( root, path.slice( prefix.length ) ) );
			if ( file !== root && ! file.startsWith( root + sep ) ) throw Object.assign( new Error( 'outside' ), { status: 403 } );
			if ( ( await stat( file ) ).isDirectory() ) file = join( file, 'index.html' );
			const body = await readFile( file );
			res.writeHead( 200, { 'Content-Type': TYPES[ extname( file ) ] || 'application/octet-stream', 'Cache-Control': 'no-store' } );
			res.end( req.method === 'HEAD' ? undefined : body );

		} catch ( e ) {

			res.writeHead( e.status || 404, { 'Content-Type': 'text/plain' } );
			res.end( String( e.status || 404 ) );

		}

	} );
	return new Promise( ( ok, fail ) => {

		server.once( 'error', fail );
		server.listen( port, '127.0.0.1', () => ok( { server, url: `http://127.0.0.1:${ server.address().port }/` } ) );

	} );

}

if ( process.argv[ 1 ] && resolve( process.argv[ 1 ] ) === fileURLToPath( import.meta.url ) ) {

	const arg = ( name ) => {

		const i = process.argv.indexOf( name );
		return i > 0 ? process.argv[ i + 1 ] : undefined;

	};

	const { url } = await startServer( { port: Number( arg( '--port' ) || 8080 ), assets: arg( '--assets' ) } );
	console.log( 'listening ' + url );

}
