#!/usr/bin/env bash
# ctest install_consumer: installs a build into a throw-away prefix and uses it as an outside
# project would.
#   tests/install/run_test.sh BUILD_DIR [CXX] [CC]
# 1. cmake --install BUILD_DIR --prefix TMP; the prefix holds bin/hdmc (and bin/hdmc-view when
#    the build has it, both runnable from there), libhdmc.a made of lib/ objects only, hdmc.h
#    as the only header, and package files naming no source or build path and no glTF, Draco
#    or GL dependency;
# 2. tests/install/consumer (find_package(hdmc) + hdmc::hdmc) configured with
#    -DCMAKE_PREFIX_PATH=TMP, built with CXX, run: it round-trips the built-in sample;
# 3. the same main.cpp built with `CXX main.cpp $(pkg-config --cflags --libs hdmc)`, run;
#    c_link.c built with CC and `pkg-config --static` (hdmc.h from C).
# Exits non-zero, naming the failed check, on any failure.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[[ $# -ge 1 && -d "$1" ]] || { echo "usage: run_test.sh BUILD_DIR [CXX] [CC]" >&2; exit 2; }
build="$(cd "$1" && pwd)"
cxx="${2:-c++}"
cc="${3:-cc}"

tmp="$(mktemp -d "${TMPDIR:-/tmp}/hdmc-install.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"
log="$tmp/log"
fails=0
fail() { echo "install_consumer: FAIL: $*"; fails=$((fails + 1)); }
# Runs a command with its output in the log; on failure shows the log's tail and stops.
run() { # WHAT COMMAND...
    local what="$1"
    shift
    if ! "$@" >"$log" 2>&1; then
        tail -n 30 "$log"
        echo "install_consumer: FAIL: $what"
        exit 1
    fi
}

run "cmake --install" cmake --install "$build" --prefix "$prefix"

# --- what the prefix holds
[[ -x "$prefix/bin/hdmc" ]] || fail "bin/hdmc not installed"
if [[ -x "$prefix/bin/hdmc" ]]; then
    "$prefix/bin/hdmc" --help >/dev/null 2>&1 || fail "installed hdmc --help"
    if ! { "$prefix/bin/hdmc" sample "$tmp/sample" --frames 3 --rings 2 --segments 3 &&
        "$prefix/bin/hdmc" encode "$tmp/sample" "$tmp/sample.hdmc"; } >/dev/null 2>&1 ||
        [[ ! -s "$tmp/sample.hdmc" ]]; then
        fail "installed hdmc cannot encode its sample"
    fi
fi
if [[ -x "$build/hdmc-view" ]]; then
    [[ -x "$prefix/bin/hdmc-view" ]] || fail "bin/hdmc-view not installed (the build has it)"
    [[ -x "$prefix/bin/hdmc-view" ]] && { "$prefix/bin/hdmc-view" --help >/dev/null 2>&1 ||
        fail "installed hdmc-view --help"; }
fi

headers="$(cd "$prefix" && find . -name '*.h' | sort | tr '\n' ' ')"
[[ "$headers" == "./include/hdmc.h " ]] ||
    fail "installed headers are '$headers', want ./include/hdmc.h alone"
cmp -s "$prefix/include/hdmc.h" "$root/lib/hdmc.h" 2>/dev/null ||
    fail "include/hdmc.h is not lib/hdmc.h"

archive="$(find "$prefix" -name libhdmc.a | head -n 1)"
if [[ -z "$archive" ]]; then
    fail "libhdmc.a not installed"
else
    for member in $(ar t "$archive"); do
        [[ -f "$root/lib/${member%.o}" ]] || fail "libhdmc.a holds $member, not built from lib/"
    done
fi

config="$(find "$prefix" -name hdmcConfig.cmake | head -n 1)"
pc="$(find "$prefix" -name hdmc.pc | head -n 1)"
[[ -n "$config" ]] || fail "hdmcConfig.cmake not installed"
[[ -n "$(find "$prefix" -name hdmcConfigVersion.cmake)" ]] ||
    fail "hdmcConfigVersion.cmake not installed"
[[ -n "$pc" ]] || fail "hdmc.pc not installed"
package_files=()
[[ -n "$config" ]] && package_files+=("$(dirname "$config")"/*.cmake)
[[ -n "$pc" ]] && package_files+=("$pc")
if ((${#package_files[@]})); then
    # Relocatable and self-contained: no path of this checkout or build, nothing graphical.
    if grep -l -F -e "$root" -e "$build" "${package_files[@]}"; then
        fail "package files above name the source or build tree"
    fi
    graphical='draco|gltf|glfw|epoxy|imgui|glm|opengl|libgl|nlohmann|stb'
    if grep -n -i -E "$graphical" "${package_files[@]}"; then
        fail "package files above name a glTF, Draco or GL dependency"
    fi
fi
((fails == 0)) || exit 1

# --- CMake consumer
consumer_build="$tmp/consumer-cmake"
run "configure the consumer with -DCMAKE_PREFIX_PATH" \
    cmake -S "$here/consumer" -B "$consumer_build" -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
if ! grep -q "hdmc .* from $(dirname "$config")" "$log"; then
    cat "$log"
    fail "find_package(hdmc) did not take the installed package"
    exit 1
fi
run "build the CMake consumer" cmake --build "$consumer_build"
run "run the CMake consumer" "$consumer_build/consumer"
echo "cmake:      $(tail -n 1 "$log")"

# --- pkg-config consumers
PKG_CONFIG_PATH="$(dirname "$pc")"
export PKG_CONFIG_PATH
pc_prefix="$(pkg-config --variable=prefix hdmc)"
[[ "$pc_prefix" == "$prefix" ]] || fail "hdmc.pc prefix is $pc_prefix, want $prefix"
# shellcheck disable=SC2046 # pkg-config output is a list of flags
run "build main.cpp with pkg-config" \
    "$cxx" -O2 "$here/consumer/main.cpp" -o "$tmp/consumer-pc" $(pkg-config --cflags --libs hdmc)
run "run the pkg-config consumer" "$tmp/consumer-pc"
echo "pkg-config: $(tail -n 1 "$log")"
# shellcheck disable=SC2046
run "build c_link.c with pkg-config --static" \
    "$cc" -O2 "$here/consumer/c_link.c" -o "$tmp/c-link" $(pkg-config --static --cflags --libs hdmc)
run "run the C consumer" "$tmp/c-link"
echo "C:          $(tail -n 1 "$log")"

((fails == 0)) || exit 1
echo "install_consumer: ok"
