// Makes the files the time-to-first-frame benchmark loads, at equal position error:
//   node bench/ttff/prepare.mjs --hdmc PATH/hdmc --work DIR [--seq NAME=FRAMES_DIR ...] [--glb NAME=FILE.glb ...]
// Per asset: the reference (a mesh cache: `hdmc convert FRAMES ref.glb --no-compress`, base =
// frame 0, one float target per later frame; a glTF asset: the file itself, read in place),
// gltfpack's file (`gltfpack -i REF -o NAME.gltfpack.glb -cc`, npm gltfpack, its defaults
// otherwise) and hdmc's (`hdmc convert FRAMES NAME.hdmc.glb --step S` / `hdmc encode FILE
// NAME.hdmc.glb --step S`) with S searched so that hdmc's RMS (rms.mjs, the same measure for both)
// is within 3 % of gltfpack's. Writes DIR/manifest.json; prints one line per file.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, statSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import { readFileSync } from 'node:fs';
import { compare, morphFrames, openIO } from './rms.mjs';

const web = resolve( fileURLToPath( new URL( '../..', import.meta.url ) ) );
const args = process.argv.slice( 2 );
const all = ( name ) => args.flatMap( ( a, i ) => ( a === name ? [ args[ i + 1 ] ] : [] ) );
const one = ( name ) => all( name )[ 0 ];
const hdmc = resolve( one( '--hdmc' ) );
const work = resolve( one( '--work' ) );
mkdirSync( work, { recursive: true } );
const run = ( cmd, a ) => execFileSync( cmd, a, { cwd: work, stdio: [ 'ignore', 'pipe', 'pipe' ], maxBuffer: 1 << 26 } ).toString();
const gltfpack = join( web, 'node_modules', 'gltfpack', 'cli.js' );
const io = await openIO();
const frames = async ( file ) => morphFrames( await io.read( file ), file );
const gzBytes = ( file ) => gzipSync( readFileSync( file ), { level: 9 } ).length;
const countTargets = async ( file ) => ( await io.read( file ) ).getRoot().listMeshes().reduce( ( s, m ) => s + m.listPrimitives().reduce( ( t, p ) => t + p.listTargets().length, 0 ), 0 );

// extensionsUsed of a .glb (the page loads Draco's decoder only for files that need it).
function glbExtensions( file ) {

	const b = readFileSync( file );
	return JSON.parse( b.subarray( 20, 20 + b.readUInt32LE( 12 ) ).toString() ).extensionsUsed || [];

}

const assets = [
	...all( '--seq' ).map( ( s ) => ( { kind: 'seq', name: s.split( '=' )[ 0 ], src: resolve( s.slice( s.indexOf( '=' ) + 1 ) ) } ) ),
	...all( '--glb' ).map( ( s ) => ( { kind: 'glb', name: s.split( '=' )[ 0 ], src: resolve( s.slice( s.indexOf( '=' ) + 1 ) ) } ) ),
];
const files = [];
for ( const a of assets ) {

	const ref = a.kind === 'seq' ? join( work, `${ a.name }.ref.glb` ) : a.src;
	if ( a.kind === 'seq' ) run( hdmc, [ 'convert', a.src, ref, '--no-compress' ] );
	const refFrames = await frames( ref );
	const targets = await countTargets( ref );
	const shape = `${ refFrames.frames.length } × ${ refFrames.vertices }`;

	const gp = `${ a.name }.gltfpack.glb`;
	run( process.execPath, [ gltfpack, '-i', ref, '-o', join( work, gp ), '-cc' ] );
	const gpm = compare( refFrames, await frames( join( work, gp ) ) );
	const target = gpm.rms;

	// hdmc at step S: RMS is close to proportional to S; a secant step on log(RMS) / log(S) after
	// the first two points, at most 10 encodes.
	const hd = `${ a.name }.hdmc.glb`;
	const encode = async ( step ) => {

		const cmd = a.kind === 'seq' ? [ 'convert', a.src, hd ] : [ 'encode', a.src, hd ];
		const out = JSON.parse( run( hdmc, [ ...cmd, ...( step ? [ '--step', String( step ) ] : [] ), '--json' ] ) );
		const m = compare( refFrames, await frames( join( work, hd ) ) );
		return { step: step || out.primitives[ 0 ].step, m };

	};

	const tried = [ await encode( null ) ];
	tried.push( await encode( tried[ 0 ].step * target / tried[ 0 ].m.rms ) );
	while ( tried.length < 10 ) {

		const [ p, q ] = tried.slice( - 2 );
		const best = tried.reduce( ( x, y ) => ( Math.abs( Math.log( y.m.rms / target ) ) < Math.abs( Math.log( x.m.rms / target ) ) ? y : x ) );
		if ( Math.abs( best.m.rms / target - 1 ) <= 0.03 ) break;
		const slope = Math.log( q.m.rms / p.m.rms ) / Math.log( q.step / p.step );
		const k = Number.isFinite( slope ) && slope > 0.2 ? slope : 1;
		tried.push( await encode( q.step * Math.pow( target / q.m.rms, 1 / k ) ) );

	}

	const best = tried.reduce( ( x, y ) => ( Math.abs( Math.log( y.m.rms / target ) ) < Math.abs( Math.log( x.m.rms / target ) ) ? y : x ) );
	if ( best !== tried[ tried.length - 1 ] ) await encode( best.step ); // leave the chosen one on disk
	// Cross-check of the hdmc side with the project's own measure.
	const evalRef = a.kind === 'seq' ? ref : a.src;
	const ev = JSON.parse( run( hdmc, [ 'eval', evalRef, join( work, hd ), '--json' ] ) );
	// and of the gltfpack side with tools/peers/measure.mjs (one mesh, OBJ frames) where it applies.
	const peers = join( web, '..', 'tools', 'peers', 'measure.mjs' );
	if ( a.kind === 'seq' && existsSync( join( peers, '..', 'node_modules', 'meshoptimizer' ) ) ) {

		gpm.peers_measure_rms = JSON.parse( run( process.execPath, [ peers, a.src, '--glb', join( work, gp ) ] ) ).rms;

	}


	for ( const [ file, label, m, extra ] of [ [ gp, 'gltfpack -cc', gpm, {} ], [ hd, `hdmc --step ${ best.step.toPrecision( 3 ) }`, best.m, { step: best.step, hdmc_eval_rms: ev.rms, steps_tried: tried.map( ( t ) => [ t.step, t.m.rms ] ) } ] ] ) {

		const used = glbExtensions( join( work, file ) );
		const row = { asset: a.name, shape, codec: file.includes( '.gltfpack.' ) ? 'gltfpack' : 'hdmc', label, file,
			extensions: used, draco: used.includes( 'KHR_draco_mesh_compression' ), meshopt: used.includes( 'EXT_meshopt_compression' ),
			bytes: statSync( join( work, file ) ).size, gz_bytes: gzBytes( join( work, file ) ), targets: await countTargets( join( work, file ) ),
			reference_targets: targets, rms: m.rms, psnr: m.psnr, match: m, ...extra };
		files.push( row );
		console.log( `prepare: ${ a.name } ${ label }: ${ row.bytes } bytes (gzip -9 ${ row.gz_bytes }), RMS ${ m.rms.toPrecision( 4 ) }${ extra.hdmc_eval_rms ? ` (hdmc eval ${ ev.rms.toPrecision( 4 ) })` : '' }${ m.peers_measure_rms ? ` (tools/peers/measure.mjs ${ m.peers_measure_rms.toPrecision( 4 ) })` : '' }` );

	}

}

writeFileSync( join( work, 'manifest.json' ), JSON.stringify( { files }, null, 1 ) );
