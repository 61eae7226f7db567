// Minimal .glb reader for the tests and the benchmark: JSON chunk, BIN chunk and the
// EXT_hdmc_morph_compression streams of every primitive.
import { readFileSync, writeFileSync } from 'node:fs';

export function readGlb( bytes ) {

	const b = bytes instanceof Uint8Array ? bytes : new Uint8Array( bytes );
	const dv = new DataView( b.buffer, b.byteOffset, b.byteLength );
	if ( dv.getUint32( 0, true ) !== 0x46546c67 ) throw new Error( 'not a .glb' );
	let json = null, bin = null;
	for ( let o = 12; o + 8 <= b.byteLength; ) {

		const length = dv.getUint32( o, true ), type = dv.getUint32( o + 4, true );
		const chunk = b.subarray( o + 8, o + 8 + length );
		if ( type === 0x4e4f534a ) json = JSON.parse( new TextDecoder().decode( chunk ) );
		else if ( type === 0x004e4942 ) bin = chunk;
		o += 8 + length;

	}

	return { json, bin };

}

// [{ mesh, primitive, targets, stream: Uint8Array }] for every compressed primitive.
export function hdmcStreams( path ) {

	const { json, bin } = readGlb( readFileSync( path ) );
	const out = [];
	( json.meshes || [] ).forEach( ( mesh, m ) => mesh.primitives.forEach( ( p, i ) => {

		const ext = p.extensions && p.extensions.EXT_hdmc_morph_compression;
		if ( ! ext ) return;
		const view = json.bufferViews[ ext.bufferView ];
		if ( view.buffer !== 0 ) throw new Error( 'stream outside the GLB buffer' );
		const start = view.byteOffset || 0;
		out.push( { mesh: m, primitive: i, targets: p.targets.length, stream: bin.subarray( start, start + view.byteLength ) } );

	} ) );
	return out;

}

// The .glb at path with one payload byte of its first HDMC stream flipped (60 % into the stream,
// so inside a packet whose CRC must catch it), written to out.
export function writeCorruptCopy( path, out ) {

	const glb = readFileSync( path );
	const [ s ] = hdmcStreams( path );
	glb[ s.stream.byteOffset - glb.byteOffset + Math.floor( s.stream.byteLength * 0.6 ) ] ^= 0x10;
	writeFileSync( out, glb );

}
