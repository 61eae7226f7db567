#!/usr/bin/env bash
# Browser test of the web decoder (web/test/browser.test.mjs) and the WASM encoder against the
# native one (web/test/encoder.test.mjs) and the glTF Transform extension
# (web/test/gltf-transform.test.mjs, and in chromium gltf-transform-browser.test.mjs) and streaming
# playback (web/test/streaming.test.mjs),
# self-contained:
#   web/test/run.sh
# installs the npm packages (npm ci), builds web/dist with web/build.sh, builds the hdmc CLI
# unless HDMC_CLI names one, then runs the Playwright test in Debian's headless chromium.
# Exits non-zero on any failure. The project's own sample is always tested; the shared glTF
# assets (../shared/data/gltf) are added when present.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
web="$(dirname "$here")"
root="$(dirname "$web")"

need_apt=()
command -v emcc >/dev/null || need_apt+=(emscripten)
[[ -x "${HDMC_CHROMIUM:-/usr/bin/chromium}" ]] || need_apt+=(chromium)
command -v npm >/dev/null || need_apt+=(npm)
if ((${#need_apt[@]})); then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    echo "web/test/run.sh: installing ${need_apt[*]} (apt-get)"
    apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${need_apt[@]}"
  else
    echo "web/test/run.sh: missing ${need_apt[*]}: apt-get install -y ${need_apt[*]}" >&2
    exit 1
  fi
fi

cd "$web"
npm ci --no-audit --no-fund --loglevel=error
# gltf-transform.test.mjs checks what it writes with the Khronos validator.
[[ -d "$root/tools/gltf-validator/node_modules/gltf-validator" ]] ||
  npm ci --prefix "$root/tools/gltf-validator" --no-audit --no-fund --loglevel=error
./build.sh

if [[ -z "${HDMC_CLI:-}" ]]; then
  cmake -S "$root" -B "$web/build/cli" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHDMC_BUILD_VIEWER=OFF \
    -DHDMC_BUILD_TESTS=OFF >/dev/null
  cmake --build "$web/build/cli" -j"$(nproc)" --target hdmc_tool >/dev/null
  export HDMC_CLI="$web/build/cli/hdmc"
fi

node --test "$here/browser.test.mjs" "$here/encoder.test.mjs" "$here/gltf-transform.test.mjs" \
  "$here/gltf-transform-browser.test.mjs" "$here/streaming.test.mjs"
