// Decodes the 8-bit, non-interlaced RGB/RGBA PNGs that Chromium writes for screenshots.
import { inflateSync } from 'node:zlib';

export function decodePng( buf ) {

	const sig = [ 0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a ];
	if ( ! sig.every( ( v, i ) => buf[ i ] === v ) ) throw new Error( 'not a PNG' );
	let width = 0, height = 0, channels = 0;
	const idat = [];
	for ( let o = 8; o < buf.length; ) {

		const len = buf.readUInt32BE( o ), type = buf.toString( 'latin1', o + 4, o + 8 );
		const data = buf.subarray( o + 8, o + 8 + len );
		if ( type === 'IHDR' ) {

			width = data.readUInt32BE( 0 );
			height = data.readUInt32BE( 4 );
			const depth = data[ 8 ], colour = data[ 9 ], interlace = data[ 12 ];
			if ( depth !== 8 || interlace !== 0 || ( colour !== 2 && colour !== 6 ) ) throw new Error( `unsupported PNG (depth ${ depth }, colour ${ colour }, interlace ${ interlace })` );
			channels = colour === 6 ? 4 : 3;

		} else if ( type === 'IDAT' ) idat.push( data );
		else if ( type === 'IEND' ) break;
		o += 12 + len;

	}

	const raw = inflateSync( Buffer.concat( idat ) );
	const stride = width * channels;
	const px = new Uint8Array( height * stride );
	for ( let y = 0; y < height; y ++ ) {

		const filter = raw[ y * ( stride + 1 ) ];
		const line = raw.subarray( y * ( stride + 1 ) + 1, ( y + 1 ) * ( stride + 1 ) );
		for ( let x = 0; x < stride; x ++ ) {

			const a = x >= channels ? px[ y * stride + x - channels ] : 0;
			const b = y > 0 ? px[ ( y - 1 ) * stride + x ] : 0;
			const c = x >= channels && y > 0 ? px[ ( y - 1 ) * stride + x - channels ] : 0;
			let v = line[ x ];
			if ( filter === 1 ) v += a;
			else if ( filter === 2 ) v += b;
			else if ( filter === 3 ) v += ( a + b ) >> 1;
			else if ( filter === 4 ) {

				const p = a + b - c, pa = Math.abs( p - a ), pb = Math.abs( p - b ), pc = Math.abs( p - c );
				v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;

			}

			px[ y * stride + x ] = v & 255;

		}

	}

	return { width, height, channels, pixels: px };

}
