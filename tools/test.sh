#!/usr/bin/env bash
# The test command (README, .ci/run): installs what it needs, builds, and runs every test:
# the unit suite under AddressSanitizer+UndefinedBehaviorSanitizer, a short fuzzing run of the
# decoder, then the full ctest suite (unit, glTF validator round trips, viewer headless, web).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
npm ci --prefix tools/gltf-validator --no-audit --no-fund --loglevel=error
npm ci --prefix tools/peers --no-audit --no-fund --loglevel=error   # gltfpack for the pipeline test

echo "== unit suite under ASan+UBSan"
cmake -S . -B build-asan -DHDMC_SANITIZE=ON -DHDMC_BUILD_VIEWER=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-asan -j2 --target hdmc_tests
build-asan/tests/hdmc_tests --no-intro=true

echo "== decoder fuzzing (60 s)"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DHDMC_FUZZ=ON -DHDMC_BUILD_VIEWER=OFF -DHDMC_BUILD_TESTS=OFF >/dev/null
cmake --build build-fuzz -j2 --target fuzz_decode
mkdir -p build-fuzz/corpus
build-fuzz/tools/fuzz/fuzz_decode build-fuzz/corpus tests/golden -max_total_time=60 -max_len=4096 2>&1 | tail -n 2

echo "== build and ctest"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2
ctest --test-dir build --output-on-failure
