// Writes a copy of a .glb whose POSITION morph targets all name ONE accessor (that of target
// --target N, default the middle one), to see whether a loader handles targets sharing an
// accessor, as EXT_hdmc_morph_compression files do (spec item 4). Only the JSON chunk changes;
// the other accessors stay (unused).
//   node tools/babylon/share_targets.mjs IN.glb OUT.glb [--target N]
import { readFileSync, renameSync, writeFileSync } from 'node:fs';

const [ input, output, flag, value ] = process.argv.slice( 2 );
if ( ! input || ! output || ( flag && flag !== '--target' ) ) {

	console.error( 'usage: node share_targets.mjs IN.glb OUT.glb [--target N]' );
	process.exit( 2 );

}

const b = readFileSync( input );
if ( b.readUInt32LE( 0 ) !== 0x46546c67 || b.readUInt32LE( 16 ) !== 0x4e4f534a ) {

	console.error( `share_targets.mjs: ${ input }: not a .glb with a JSON chunk first` );
	process.exit( 2 );

}

const jsonLength = b.readUInt32LE( 12 );
const json = JSON.parse( b.subarray( 20, 20 + jsonLength ).toString( 'utf8' ) );
const rest = b.subarray( 20 + jsonLength );
let shared = 0;
for ( const mesh of json.meshes || [] ) for ( const prim of mesh.primitives ) {

	if ( ! prim.targets || ! prim.targets.length ) continue;
	const n = value === undefined ? prim.targets.length >> 1 : Number( value );
	const accessor = prim.targets[ n ] && prim.targets[ n ].POSITION;
	if ( accessor === undefined ) {

		console.error( `share_targets.mjs: target ${ n } has no POSITION` );
		process.exit( 2 );

	}

	for ( const t of prim.targets ) if ( t.POSITION !== undefined ) t.POSITION = accessor;
	shared += prim.targets.length;

}

let text = Buffer.from( JSON.stringify( json ), 'utf8' );
text = Buffer.concat( [ text, Buffer.alloc( ( 4 - ( text.length % 4 ) ) % 4, 0x20 ) ] );
const header = Buffer.alloc( 20 );
header.writeUInt32LE( 0x46546c67, 0 );
header.writeUInt32LE( 2, 4 );
header.writeUInt32LE( 20 + text.length + rest.length, 8 );
header.writeUInt32LE( text.length, 12 );
header.writeUInt32LE( 0x4e4f534a, 16 );
writeFileSync( `${ output }.tmp`, Buffer.concat( [ header, text, rest ] ) );
renameSync( `${ output }.tmp`, output );
console.log( `${ output }: ${ shared } targets on one accessor each primitive` );
