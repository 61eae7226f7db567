// Position error of a compressed glTF against its original, the same way for every codec:
//   node bench/ttff/rms.mjs ORIGINAL.glb DECODED.glb [--json]
// Both files are read with glTF Transform (meshopt, Draco, KHR_mesh_quantization and the hdmc
// extension registered, so each codec's own decoder produces the accessors). Per file, the node
// with morph targets is taken (exactly one is expected) and its primitives pooled; "frames" are
// the base and base + each POSITION target, in world space (gltfpack moves its de-quantization
// scale and offset into the node transforms, so local coordinates would not compare).
// Correspondence, as `hdmc eval` does it: codecs weld, split or reorder vertices, so each DECODED
// vertex is matched to an original one: among those nearest to it in the base frame (the nearest
// plus every one within its distance + 2 x the median nearest distance, at most 16), the one whose
// trajectory is closest. RMS = sqrt(mean over decoded vertices and frames of the squared
// distance). Original vertices nobody took are counted, with their largest distance to a taken
// one (welded duplicates: 0; a vertex a codec dropped would show here).
import { NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import draco3d from 'draco3dgltf';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';
import { EXTHDMCMorphCompression, ready } from '../../dist/hdmc-gltf-transform.mjs';

const NORM = { 5120: ( x ) => Math.max( x / 127, - 1 ), 5121: ( x ) => x / 255, 5122: ( x ) => Math.max( x / 32767, - 1 ), 5123: ( x ) => x / 65535 };

function floats( accessor ) {

	const a = accessor.getArray();
	if ( ! accessor.getNormalized() ) return Float64Array.from( a );
	const f = NORM[ accessor.getComponentType() ];
	return Float64Array.from( a, f );

}

function transform( m, p ) {

	const out = new Float64Array( p.length );
	for ( let i = 0; i < p.length; i += 3 ) {

		const x = p[ i ], y = p[ i + 1 ], z = p[ i + 2 ];
		out[ i ] = m[ 0 ] * x + m[ 4 ] * y + m[ 8 ] * z + m[ 12 ];
		out[ i + 1 ] = m[ 1 ] * x + m[ 5 ] * y + m[ 9 ] * z + m[ 13 ];
		out[ i + 2 ] = m[ 2 ] * x + m[ 6 ] * y + m[ 10 ] * z + m[ 14 ];

	}

	return out;

}

// { frames: Float64Array[] (world positions, pooled primitives), vertices, targets }
export function morphFrames( doc, file ) {

	const nodes = doc.getRoot().listNodes().filter( ( n ) => n.getMesh() && n.getMesh().listPrimitives().some( ( p ) => p.listTargets().length ) );
	if ( nodes.length !== 1 ) throw new Error( `${ file }: ${ nodes.length } nodes with morph targets, expected 1` );
	const node = nodes[ 0 ];
	const m = node.getWorldMatrix();
	const prims = node.getMesh().listPrimitives().filter( ( p ) => p.listTargets().length );
	const targets = prims[ 0 ].listTargets().length;
	const parts = []; // per frame, per primitive
	for ( const p of prims ) {

		if ( p.listTargets().length !== targets ) throw new Error( `${ file }: primitives with different target counts` );
		const base = floats( p.getAttribute( 'POSITION' ) );
		const frames = [ base ];
		for ( const t of p.listTargets() ) {

			const acc = t.getAttribute( 'POSITION' );
			const d = acc ? floats( acc ) : new Float64Array( base.length );
			frames.push( base.map( ( x, i ) => x + d[ i ] ) );

		}

		parts.push( frames.map( ( f ) => transform( m, f ) ) );

	}

	const frames = [];
	for ( let f = 0; f <= targets; f ++ ) {

		const n = parts.reduce( ( s, p ) => s + p[ f ].length, 0 );
		const out = new Float64Array( n );
		let o = 0;
		for ( const p of parts ) {

			out.set( p[ f ], o );
			o += p[ f ].length;

		}

		frames.push( out );

	}

	return { frames, vertices: frames[ 0 ].length / 3, targets };

}

// k nearest decoded vertices (frame 0) of point (x, y, z), by a uniform grid.
function makeGrid( p ) {

	const n = p.length / 3;
	const lo = [ Infinity, Infinity, Infinity ], hi = [ - Infinity, - Infinity, - Infinity ];
	for ( let i = 0; i < n; i ++ ) for ( let c = 0; c < 3; c ++ ) {

		lo[ c ] = Math.min( lo[ c ], p[ 3 * i + c ] );
		hi[ c ] = Math.max( hi[ c ], p[ 3 * i + c ] );

	}

	const ext = Math.max( hi[ 0 ] - lo[ 0 ], hi[ 1 ] - lo[ 1 ], hi[ 2 ] - lo[ 2 ] ) || 1;
	const res = Math.max( 1, Math.round( Math.cbrt( n / 2 ) ) );
	const cell = ext / res * 1.0001;
	const dims = [ 0, 1, 2 ].map( ( c ) => Math.max( 1, Math.ceil( ( hi[ c ] - lo[ c ] ) / cell ) + 1 ) );
	const cells = new Map();
	const key = ( a, b, c ) => ( a * dims[ 1 ] + b ) * dims[ 2 ] + c;
	const at = ( v, c ) => Math.min( dims[ c ] - 1, Math.max( 0, Math.floor( ( v - lo[ c ] ) / cell ) ) );
	for ( let i = 0; i < n; i ++ ) {

		const k = key( at( p[ 3 * i ], 0 ), at( p[ 3 * i + 1 ], 1 ), at( p[ 3 * i + 2 ], 2 ) );
		if ( ! cells.has( k ) ) cells.set( k, [] );
		cells.get( k ).push( i );

	}

	return function nearest( x, y, z, k ) {

		const c = [ at( x, 0 ), at( y, 1 ), at( z, 2 ) ];
		let best = [];
		for ( let r = 0; ; r ++ ) {

			// shell r around the cell; stop once k found and the shell cannot hold anything closer
			for ( let a = c[ 0 ] - r; a <= c[ 0 ] + r; a ++ ) for ( let b = c[ 1 ] - r; b <= c[ 1 ] + r; b ++ ) for ( let d = c[ 2 ] - r; d <= c[ 2 ] + r; d ++ ) {

				if ( Math.max( Math.abs( a - c[ 0 ] ), Math.abs( b - c[ 1 ] ), Math.abs( d - c[ 2 ] ) ) !== r ) continue;
				if ( a < 0 || b < 0 || d < 0 || a >= dims[ 0 ] || b >= dims[ 1 ] || d >= dims[ 2 ] ) continue;
				for ( const i of cells.get( key( a, b, d ) ) || [] ) {

					const dx = p[ 3 * i ] - x, dy = p[ 3 * i + 1 ] - y, dz = p[ 3 * i + 2 ] - z;
					best.push( [ dx * dx + dy * dy + dz * dz, i ] );

				}

			}

			best.sort( ( u, v ) => u[ 0 ] - v[ 0 ] );
			best = best.slice( 0, k );
			const reach = r * cell; // every point not yet seen is farther than this
			if ( best.length >= Math.min( k, n ) && best[ best.length - 1 ][ 0 ] <= reach * reach ) return best.map( ( b ) => b[ 1 ] );
			if ( r > Math.max( ...dims ) ) return best.map( ( b ) => b[ 1 ] );

		}

	};

}

export function compare( orig, dec ) {

	if ( orig.frames.length !== dec.frames.length ) throw new Error( `${ orig.frames.length } frames against ${ dec.frames.length }` );
	const F = orig.frames.length, n = dec.vertices;
	const nearest = makeGrid( orig.frames[ 0 ] );
	const o0 = orig.frames[ 0 ], d0 = dec.frames[ 0 ];
	const dist = ( j, i ) => Math.hypot( o0[ 3 * i ] - d0[ 3 * j ], o0[ 3 * i + 1 ] - d0[ 3 * j + 1 ], o0[ 3 * i + 2 ] - d0[ 3 * j + 2 ] );
	const near = [];
	for ( let j = 0; j < n; j ++ ) near.push( nearest( d0[ 3 * j ], d0[ 3 * j + 1 ], d0[ 3 * j + 2 ], 16 ) );
	const nd = near.map( ( c, j ) => dist( j, c[ 0 ] ) ).sort( ( x, y ) => x - y );
	const slack = 2 * nd[ nd.length >> 1 ];
	const used = new Uint8Array( orig.vertices );
	let sum = 0, max = 0, rematched = 0, ambiguous = 0;
	for ( let j = 0; j < n; j ++ ) {

		const limit = dist( j, near[ j ][ 0 ] ) + slack;
		const cand = near[ j ].filter( ( i ) => dist( j, i ) <= limit );
		if ( cand.length > 1 ) ambiguous ++;
		let bestErr = Infinity, bestI = - 1, bestMax = 0;
		for ( const i of cand ) {

			let e = 0, m = 0;
			for ( let f = 0; f < F && e < bestErr; f ++ ) {

				const a = orig.frames[ f ], b = dec.frames[ f ];
				const dx = a[ 3 * i ] - b[ 3 * j ], dy = a[ 3 * i + 1 ] - b[ 3 * j + 1 ], dz = a[ 3 * i + 2 ] - b[ 3 * j + 2 ];
				const d = dx * dx + dy * dy + dz * dz;
				e += d;
				m = Math.max( m, d );

			}

			if ( e < bestErr ) {

				bestErr = e;
				bestI = i;
				bestMax = m;

			}

		}

		if ( bestI !== cand[ 0 ] ) rematched ++;
		used[ bestI ] = 1;
		sum += bestErr;
		max = Math.max( max, bestMax );

	}

	// Original vertices no decoded one took: fine when a codec welded duplicates (then one at the
	// same place was taken), a dropped vertex otherwise; the farthest such gap is reported.
	const taken = Float64Array.from( [ ...used.keys() ].filter( ( i ) => used[ i ] ).flatMap( ( i ) => [ o0[ 3 * i ], o0[ 3 * i + 1 ], o0[ 3 * i + 2 ] ] ) );
	const nearestTaken = makeGrid( taken );
	let unmatched = 0, gap = 0;
	for ( let i = 0; i < orig.vertices; i ++ ) {

		if ( used[ i ] ) continue;
		unmatched ++;
		const [ k ] = nearestTaken( o0[ 3 * i ], o0[ 3 * i + 1 ], o0[ 3 * i + 2 ], 1 );
		gap = Math.max( gap, Math.hypot( o0[ 3 * i ] - taken[ 3 * k ], o0[ 3 * i + 1 ] - taken[ 3 * k + 1 ], o0[ 3 * i + 2 ] - taken[ 3 * k + 2 ] ) );

	}

	const lo = [ Infinity, Infinity, Infinity ], hi = [ - Infinity, - Infinity, - Infinity ];
	for ( const fr of orig.frames ) for ( let i = 0; i < fr.length; i ++ ) {

		lo[ i % 3 ] = Math.min( lo[ i % 3 ], fr[ i ] );
		hi[ i % 3 ] = Math.max( hi[ i % 3 ], fr[ i ] );

	}

	const diag = Math.hypot( hi[ 0 ] - lo[ 0 ], hi[ 1 ] - lo[ 1 ], hi[ 2 ] - lo[ 2 ] );
	const rms = Math.sqrt( sum / ( n * F ) );
	return { rms, max: Math.sqrt( max ), psnr: 20 * Math.log10( diag / rms ), bbox_diagonal: diag, frames: F,
		original_vertices: orig.vertices, decoded_vertices: n, ambiguous, rematched, unmatched_original: unmatched, unmatched_gap: gap };

}

export async function openIO() {

	await ready;
	await MeshoptDecoder.ready;
	return new NodeIO().registerExtensions( [ ...ALL_EXTENSIONS, EXTHDMCMorphCompression ] ).registerDependencies( {
		'draco3d.decoder': await draco3d.createDecoderModule(),
		'meshopt.decoder': MeshoptDecoder,
	} );

}

if ( import.meta.url === `file://${ process.argv[ 1 ] }` ) {

	const [ a, b ] = process.argv.slice( 2 ).filter( ( x ) => ! x.startsWith( '--' ) );
	if ( ! a || ! b ) {

		console.error( 'usage: node rms.mjs ORIGINAL.glb DECODED.glb [--json]' );
		process.exit( 2 );

	}

	const io = await openIO();
	const r = compare( morphFrames( await io.read( a ), a ), morphFrames( await io.read( b ), b ) );
	console.log( process.argv.includes( '--json' ) ? JSON.stringify( r ) : `rms ${ r.rms.toPrecision( 5 ) }  max ${ r.max.toPrecision( 5 ) }  psnr ${ r.psnr.toFixed( 2 ) } dB  (${ r.frames } frames, ${ r.original_vertices } -> ${ r.decoded_vertices } vertices, ${ r.ambiguous } with several candidates, ${ r.rematched } matched off the nearest, ${ r.unmatched_original } original ones unmatched, within ${ r.unmatched_gap.toPrecision( 3 ) } of a matched one)` );

}
