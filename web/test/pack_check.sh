#!/usr/bin/env bash
# ctest web_pack: the npm package web/ publishes works when installed.
#   web/test/pack_check.sh
# runs npm ci and build.sh (HDMC_PACK_NO_BUILD=1 skips both when dist/ is current), `npm pack`s
# web/ into a temporary folder and checks that
#  - the tarball holds dist/*.mjs, dist/hdmc.wasm, types/*.d.ts, README.md, and every file that
#    package.json's main, types and exports name, and nothing outside dist/ and types/;
#  - a fresh project that `npm install`s the tarball imports 'hdmc-three/decoder' and
#    'hdmc-three/encoder' under Node, and the wasm loads from the installed package: a raw stream
#    of the CLI's sample decodes to the sample's counts (when HDMC_CLI names the CLI), garbage is
#    an HDMCError with code -4, the encoder's stream decodes to its reconstruction bit for bit;
#  - 'hdmc-three' and 'hdmc-three/gltf-transform' import and export their API (three and
#    @gltf-transform/core linked from web/node_modules, as an app's own copies would be);
#  - TypeScript (strict, nodenext resolution) accepts a consumer of the declared API, with
#    three's own types for the GLTFLoader registration, and rejects a misuse.
# Exits non-zero, naming what failed, on any failure.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
web="$(dirname "$here")"
cd "$web"

if [[ "${HDMC_PACK_NO_BUILD:-}" != 1 ]]; then
    npm ci --no-audit --no-fund --loglevel=error
    ./build.sh >/dev/null
fi
[[ -f dist/hdmc.wasm ]] || { echo "pack_check: web/dist is not built (web/build.sh)" >&2; exit 1; }

tmp="$(mktemp -d "${TMPDIR:-/tmp}/hdmc-pack.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

# --- the tarball's file list
npm pack --json --ignore-scripts --pack-destination "$tmp" >"$tmp/pack.json" 2>"$tmp/pack.err" ||
    { cat "$tmp/pack.err"; echo "pack_check: FAIL: npm pack"; exit 1; }
node - "$tmp/pack.json" <<'EOF'
const fs = require( 'node:fs' );
const [ pack ] = JSON.parse( fs.readFileSync( process.argv[ 2 ], 'utf8' ) );
const pkg = JSON.parse( fs.readFileSync( 'package.json', 'utf8' ) );
const files = new Set( pack.files.map( ( f ) => f.path ) );
const problems = [];
const required = [ 'package.json', 'README.md', 'dist/LICENSE', 'dist/hdmc.mjs', 'dist/hdmc.wasm', 'dist/hdmc-decoder.mjs',
	'dist/hdmc-encoder.mjs', 'dist/hdmc-three.mjs', 'types/index.d.ts', 'types/decoder.d.ts', 'types/encoder.d.ts',
	'types/gltf-transform.d.ts' ];
// Every file package.json points at, so no entry point of the published package is dangling.
const targets = [];
const walk = ( v ) => typeof v === 'string' ? targets.push( v ) : Object.values( v ).forEach( walk );
walk( pkg.exports );
targets.push( pkg.main, pkg.types );
for ( const t of targets ) if ( ! t.includes( '*' ) ) required.push( t.replace( /^\.\//, '' ) );
for ( const f of new Set( required ) ) if ( ! files.has( f ) ) problems.push( `missing ${ f }` );
for ( const f of fs.readdirSync( 'dist' ) ) {

	if ( /\.(mjs|wasm)$/.test( f ) && ! files.has( `dist/${ f }` ) ) problems.push( `missing dist/${ f }` );

}

for ( const f of files ) {

	if ( ! /^(dist|types)\//.test( f ) && ! [ 'package.json', 'README.md' ].includes( f ) ) problems.push( `unexpected ${ f }` );

}

if ( problems.length ) {

	console.error( `pack_check: FAIL: ${ pack.filename }: ${ problems.join( ', ' ) }` );
	process.exit( 1 );

}

console.log( `pack_check: ${ pack.filename }: ${ pack.files.length } files, ${ pack.size } bytes packed (${ [ ...files ].sort().join( ' ' ) })` );
EOF
tarball="$tmp/$(node -e 'console.log(JSON.parse(require("fs").readFileSync(process.argv[1]))[0].filename)' "$tmp/pack.json")"

# --- a project that installs it
app="$tmp/app"
mkdir -p "$app"
cat >"$app/package.json" <<'EOF'
{ "name": "hdmc-pack-check", "version": "1.0.0", "private": true, "type": "module" }
EOF
(cd "$app" && npm install --offline --ignore-scripts --no-audit --no-fund --loglevel=error "$tarball" >/dev/null) ||
    { echo "pack_check: FAIL: npm install of the tarball"; exit 1; }
for dep in three @types/three @gltf-transform/core; do
    mkdir -p "$(dirname "$app/node_modules/$dep")"
    ln -s "$web/node_modules/$dep" "$app/node_modules/$dep"
done

stream=""
counts=""
if [[ -n "${HDMC_CLI:-}" ]]; then
    { "$HDMC_CLI" sample "$tmp/sample" --frames 7 --rings 4 --segments 5 &&
        "$HDMC_CLI" encode "$tmp/sample" "$tmp/sample.hdmc"; } >"$tmp/cli.log" 2>&1 ||
        { cat "$tmp/cli.log"; echo "pack_check: FAIL: $HDMC_CLI cannot encode its sample"; exit 1; }
    stream="$tmp/sample.hdmc"
    counts="7 $((4 * 5 + 2)) $((2 * 4 * 5))" # frames, hdmc_sample_vertex_count, _triangle_count
fi
cat >"$app/run.mjs" <<'EOF'
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { HDMCDecoder, HDMCError } from 'hdmc-three/decoder';
import { HDMCEncoder } from 'hdmc-three/encoder';

const [ stream, counts ] = process.argv.slice( 2 );
await HDMCDecoder.ready;
assert.throws( () => HDMCDecoder.readInfo( new Uint8Array( 64 ) ), ( e ) => e instanceof HDMCError && e.code === - 4 );
if ( stream ) {

	const [ frames, vertices, triangles ] = counts.split( ' ' ).map( Number );
	const decoded = HDMCDecoder.decodeFrames( readFileSync( stream ) );
	assert.equal( decoded.frames.length, frames );
	assert.equal( decoded.info.vertexCount, vertices );
	assert.equal( decoded.indices.length, triangles * 3 );
	for ( const f of decoded.frames ) assert.ok( f.length === vertices * 3 && f.every( Number.isFinite ) );
	console.log( `pack_check: installed decoder: ${ frames } frames of ${ vertices } vertices from ${ decoded.info.totalBytes } bytes` );

}

// The installed encoder's stream decodes to its reconstruction, bit for bit.
await HDMCEncoder.ready;
const sample = HDMCEncoder.sample( 6, 8, 9 );
const encoded = HDMCEncoder.encode( sample.positions, sample.vertexCount, sample.indices, { step: 0.002, reconstruction: true } );
const frames = HDMCDecoder.decodeFrames( encoded.stream ).frames;
assert.equal( frames.length, 9 );
frames.forEach( ( f, i ) => assert.deepEqual( f, encoded.reconstruction.subarray( i * f.length, ( i + 1 ) * f.length ) ) );
console.log( `pack_check: installed encoder -> decoder: 9 frames of ${ sample.vertexCount } vertices, ${ encoded.stream.length } bytes, decoded == reconstruction` );

const three = await import( 'hdmc-three' );
assert.equal( three.HDMCDecoder, HDMCDecoder, 'one decoder for both entry points' );
assert.equal( typeof three.GLTFHDMCExtension, 'function' );
assert.equal( new three.GLTFHDMCExtension( {} ).name, 'EXT_hdmc_morph_compression' );
assert.equal( typeof three.HDMCMeshCache, 'function' );
assert.equal( new three.GLTFHDMCExtension( {}, { streaming: true } ).options.streaming, true );

const gt = await import( 'hdmc-three/gltf-transform' );
assert.equal( gt.EXTHDMCMorphCompression.EXTENSION_NAME, 'EXT_hdmc_morph_compression' );
assert.equal( typeof gt.hdmc, 'function' );
await gt.ready;
console.log( 'pack_check: installed entry points: hdmc-three, hdmc-three/decoder, hdmc-three/encoder, hdmc-three/gltf-transform' );
EOF
if ! (cd "$app" && node run.mjs "$stream" "$counts") >"$tmp/node.log" 2>&1; then
    tail -n 20 "$tmp/node.log" | cut -c1-400 # the generated loader is one long line
    echo "pack_check: FAIL: the installed package under Node"
    exit 1
fi
cat "$tmp/node.log"

# --- the declarations, as a TypeScript user compiles against them
cat >"$app/check.ts" <<'EOF'
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { GLTFHDMCExtension, HDMCDecoder, HDMCError, HDMCMeshCache, type HDMCLoadStats, type HDMCStreamInfo } from 'hdmc-three';
import { HDMCDecoder as Decoder } from 'hdmc-three/decoder';
import { HDMCEncoder, type HDMCEncodeOptions } from 'hdmc-three/encoder';

export async function load( url: string, bytes: Uint8Array, base: Float32Array ): Promise<number> {

	await Promise.all( [ Decoder.ready, HDMCEncoder.ready ] );
	const options: HDMCEncodeOptions = { step: HDMCEncoder.defaultStep( base, base.length / 3 ), structure: 'ltr', traversal: false };
	const { stream } = HDMCEncoder.encode( [ base, base ], base.length / 3, [], options );
	const defaults = HDMCEncoder.defaults();
	if ( defaults.mode === 'paper' ) return stream.length;
	const info: HDMCStreamInfo = HDMCDecoder.readInfo( bytes );
	const targets: Float32Array[] = HDMCDecoder.decodeMorphTargets( bytes, base, info.frameCount - 1 );
	const { frames, indices } = Decoder.decodeFrames( bytes.buffer );
	const loader = new GLTFLoader();
	loader.register( ( parser ) => new GLTFHDMCExtension( parser, { streaming: 'auto', streamingThreshold: 1 << 20 } ) );
	const gltf = await loader.loadAsync( url );
	const stats = gltf.userData.hdmc as HDMCLoadStats;
	const caches: HDMCMeshCache[] = gltf.userData.hdmcMeshCaches;
	const shown: number = HDMCMeshCache.updateAll( gltf.scene ) + caches.length + stats.streamed;
	const d = HDMCDecoder.openStream( bytes, base );
	const target: Float32Array = d.decodeTarget( 0 );
	d.close();
	try {

		HDMCDecoder.decodeConnectivity( bytes );

	} catch ( e ) {

		if ( e instanceof HDMCError && e.code !== undefined ) return e.code;

	}

	return targets.length + frames.length + indices.length + stats.decodeMs + ( info.structure === 'ibp' ? 1 : 0 ) + shown + target.length;

}
EOF
cat >"$app/misuse.ts" <<'EOF'
import { HDMCDecoder } from 'hdmc-three/decoder';
export const n: string = HDMCDecoder.readInfo( new Uint8Array( 1 ) ).vertexCount;
EOF
cat >"$app/check-gltf-transform.ts" <<'EOF'
import { Document, NodeIO } from '@gltf-transform/core';
import { EXTHDMCMorphCompression, hdmc, ready, type HDMCTransformOptions } from 'hdmc-three/gltf-transform';

export async function pipeline( file: string ): Promise<Uint8Array> {

	await ready;
	const io = new NodeIO().registerExtensions( [ EXTHDMCMorphCompression ] );
	const doc: Document = await io.read( file );
	const options: HDMCTransformOptions = { rms: 1e-4, structure: 'ibp', base: 'auto', normals: 'compress', normalStep: 1 / 256, sparseWeights: false, bFrames: 3 };
	await doc.transform( hdmc( options ), hdmc() );
	const name: string = EXTHDMCMorphCompression.EXTENSION_NAME;
	return name ? io.writeBinary( doc ) : new Uint8Array();

}
EOF
cat >"$app/misuse-gltf-transform.ts" <<'EOF'
import { hdmc } from 'hdmc-three/gltf-transform';
export const t = hdmc( { normals: 'squash' } );
EOF
tsc="$web/node_modules/typescript/bin/tsc"
tsflags=(--noEmit --strict --target es2022 --module nodenext --moduleResolution nodenext)
(cd "$app" && node "$tsc" "${tsflags[@]}" check.ts) ||
    { echo "pack_check: FAIL: TypeScript rejects a consumer of the declared API"; exit 1; }
if (cd "$app" && node "$tsc" "${tsflags[@]}" misuse.ts >/dev/null); then
    echo "pack_check: FAIL: TypeScript accepts a number as a string (the declarations are not read)"
    exit 1
fi
# @gltf-transform/core's own declarations name Float16Array (lib esnext.float16)
gtflags=("${tsflags[@]}" --lib es2022,dom,esnext.float16)
(cd "$app" && node "$tsc" "${gtflags[@]}" check-gltf-transform.ts) ||
    { echo "pack_check: FAIL: TypeScript rejects a consumer of hdmc-three/gltf-transform"; exit 1; }
if (cd "$app" && node "$tsc" "${gtflags[@]}" misuse-gltf-transform.ts >/dev/null); then
    echo "pack_check: FAIL: TypeScript accepts an unknown hdmc() normals option (types/gltf-transform.d.ts is not read)"
    exit 1
fi
echo "pack_check: TypeScript: the declared API compiles (strict, nodenext), a misuse does not"
echo "pack_check: ok"
