#!/usr/bin/env bash
# Builds the WASM decoder and encoder (browsers, workers, Node) into web/dist/ from the same
# C++ sources as the native library:
#   dist/hdmc.mjs          Emscripten's loader (ES module factory, no filesystem)
#   dist/hdmc.wasm         every lib/*.cpp + web/src/hdmc_web.c
#   dist/hdmc-decoder.mjs  HDMCDecoder (no three.js dependency)
#   dist/hdmc-three.mjs    HDMCDecoder + GLTFHDMCExtension + HDMCMeshCache (imports 'three')
#   dist/hdmc-worker.mjs   the module Web Worker HDMCMeshCache decodes in (HDMCDecoder, no three.js)
#   dist/hdmc-encoder.mjs  HDMCEncoder: hdmc_encode, byte for byte the native encoder's streams
#   dist/*.mjs             every other module of src/ (the glTF Transform extension ...)
# Needs Debian's emscripten (apt-get install emscripten). No arguments.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
dist="$here/dist"

command -v emcc >/dev/null || { echo "build.sh: emcc not found (apt-get install -y emscripten)" >&2; exit 1; }
# Debian's emscripten runs its JS optimizer with Debian's node-acorn.
export NODE_PATH="${NODE_PATH:+$NODE_PATH:}/usr/share/nodejs"

mkdir -p "$dist" "$here/build"
# The npm package ships the project's licence (package.json says MIT).
cp "$root/LICENSE" "$dist/LICENSE"
objs=()
# Same determinism flag as the native build (CMakeLists.txt): no fused multiply-adds.
cflags=(-O3 -ffp-contract=off -I"$root/lib" -DNDEBUG)
for src in "$root"/lib/*.cpp; do
  obj="$here/build/$(basename "${src%.cpp}").o"
  if [[ ! -f "$obj" || "$src" -nt "$obj" || "$root/lib/hdmc.h" -nt "$obj" || "$0" -nt "$obj" ]] ||
     find "$root/lib" -name '*.h' -newer "$obj" | grep -q .; then
    em++ -std=c++17 "${cflags[@]}" -c "$src" -o "$obj"
  fi
  objs+=("$obj")
done
emcc "${cflags[@]}" -c "$here/src/hdmc_web.c" -o "$here/build/hdmc_web.o"
objs+=("$here/build/hdmc_web.o")

exports='_malloc,_free,_hdmc_result_message,_hdmc_decoder_destroy,_hdmc_decode_connectivity,_hdmc_web_read_info,_hdmc_web_decoder_info,_hdmc_web_decoder_create,_hdmc_web_decode_frame,_hdmc_web_frame_info,_hdmc_web_decoder_memory'
# The encoder (hdmc-encoder.mjs) and the built-in sample.
exports+=',_hdmc_web_encode,_hdmc_web_encode_defaults,_hdmc_encode_bound,_hdmc_sample_vertex_count,_hdmc_sample_triangle_count,_hdmc_generate_sample'
# One module for browsers, workers and Node. Emscripten 3.1.6's Node support assumes CommonJS:
# node-pre.js gives its ES module the __dirname it reads at start-up (the wasm bytes themselves
# are handed over by the JS wrappers, so its require('fs') paths never run), and the two
# NODEJS_CATCH flags keep it from installing process-wide exception handlers in the host app.
em++ -O3 -ffp-contract=off "${objs[@]}" -o "$dist/hdmc.mjs" \
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createHDMCModule --pre-js "$here/src/node-pre.js" \
  -sNODEJS_CATCH_EXIT=0 -sNODEJS_CATCH_REJECTION=0 \
  -sENVIRONMENT=web,worker,node -sFILESYSTEM=0 -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=16777216 -sTOTAL_STACK=1048576 \
  -sDISABLE_EXCEPTION_CATCHING=1 -sMALLOC=emmalloc \
  -sEXPORTED_FUNCTIONS="$exports" -sEXPORTED_RUNTIME_METHODS=UTF8ToString

cp "$here"/src/*.mjs "$dist/"
echo "built $(cd "$dist" && ls -1 | tr '\n' ' ')"
