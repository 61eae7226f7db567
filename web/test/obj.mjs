// OBJ sequences for the encoder test and benchmark, read exactly as the hdmc CLI reads them.
import { mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

// An OBJ folder as the CLI reads it: files in natural order, v and f lines.
export function readObjSequence( dir ) {

	const files = readdirSync( dir ).filter( ( f ) => f.endsWith( '.obj' ) )
		.sort( ( a, b ) => a.localeCompare( b, 'en', { numeric: true } ) );
	const frames = [];
	let indices = null;
	for ( const f of files ) {

		const pos = [], tri = [];
		for ( const line of readFileSync( join( dir, f ), 'utf8' ).split( '\n' ) ) {

			const w = line.trim().split( /\s+/ );
			if ( w[ 0 ] === 'v' ) pos.push( + w[ 1 ], + w[ 2 ], + w[ 3 ] );
			else if ( w[ 0 ] === 'f' ) {

				if ( w.length !== 4 ) throw new Error( `${ f }: only triangles are read here` );
				tri.push( ...w.slice( 1 ).map( ( s ) => parseInt( s, 10 ) - 1 ) );

			}

		}

		frames.push( Float32Array.from( pos ) ); // parseFloat, then round to float32: strtof
		if ( indices === null ) indices = Uint32Array.from( tri );

	}

	const n = frames[ 0 ].length;
	const positions = new Float32Array( frames.length * n );
	frames.forEach( ( fr, i ) => positions.set( fr, i * n ) );
	return { positions, indices, vertexCount: n / 3, frameCount: frames.length };

}

// Writes frames (float32) as an OBJ folder; String() of a float32 value is its shortest double
// form, which strtof reads back exactly (but drops the sign of -0).
export function writeObjSequence( dir, positions, vertexCount, indices ) {

	mkdirSync( dir, { recursive: true } );
	const n = vertexCount * 3;
	for ( let f = 0; f < positions.length / n; f ++ ) {

		const lines = [];
		for ( let v = 0; v < vertexCount; v ++ ) {

			const o = f * n + v * 3;
			const text = ( x ) => ( Object.is( x, - 0 ) ? '-0' : String( x ) );
			lines.push( `v ${ text( positions[ o ] ) } ${ text( positions[ o + 1 ] ) } ${ text( positions[ o + 2 ] ) }` );

		}

		for ( let t = 0; t < indices.length; t += 3 ) lines.push( `f ${ indices[ t ] + 1 } ${ indices[ t + 1 ] + 1 } ${ indices[ t + 2 ] + 1 }` );
		writeFileSync( join( dir, `${ f + 1 }.obj` ), lines.join( '\n' ) + '\n' );

	}

}
