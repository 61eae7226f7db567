#!/usr/bin/env bash
# The test command (README, .ci/run): installs what it needs, builds, and runs every test:
# the unit suite under AddressSanitizer+UndefinedBehaviorSanitizer, short fuzzing runs of every
# untrusted-bytes entry point, then the full ctest suite (unit, glTF validator round trips, viewer
# headless, web).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
npm ci --prefix tools/gltf-validator --no-audit --no-fund --loglevel=error
npm ci --prefix tools/peers --no-audit --no-fund --loglevel=error   # gltfpack for the pipeline test
npm ci --prefix tools/babylon --no-audit --no-fund --loglevel=error # Babylon.js for ctest babylon

echo "== unit suite under ASan+UBSan"
cmake -S . -B build-asan -DHDMC_SANITIZE=ON -DHDMC_BUILD_VIEWER=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-asan -j2 --target hdmc_tests
build-asan/tests/hdmc_tests --no-intro=true

echo "== fuzzing: every untrusted-bytes entry point, 40 s each, after the #15 reproducers"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DHDMC_FUZZ=ON -DHDMC_BUILD_VIEWER=OFF -DHDMC_BUILD_TESTS=OFF >/dev/null
cmake --build build-fuzz -j2 --target fuzz_decode fuzz_gltf_read fuzz_gltf_encode fuzz_obj hdmc_tool
tools/fuzz/make_seeds.sh build-fuzz
# A UBSan report must stop the run like an ASan one (the fuzz build does not make it fatal).
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
fuzz_flags=(-rss_limit_mb=2048 -timeout=10)
# Runs one fuzzer command with its output in a log: one summary line when clean, the report and
# a non-zero status (which stops the script) when libFuzzer finds something.
fuzz_run() { # NAME COMMAND...
    local name="$1" log="build-fuzz/$1.log"
    shift
    if "$@" >"$log" 2>&1; then
        echo "$name: $(grep -E '^Done [0-9]+ runs' "$log" || echo "$(grep -c '^Executed' "$log") inputs"), clean"
    else
        tail -n 60 "$log"
        echo "FUZZ FAILURE: $name (full log: $log)"
        return 1
    fi
}
s=build-fuzz/fuzz-seeds
f=build-fuzz/tools/fuzz
fuzz_run regress-gltf-read env HDMC_FUZZ_EVERY_PATH=1 $f/fuzz_gltf_read "${fuzz_flags[@]}" $s/regress-gltf/*
fuzz_run regress-gltf-encode $f/fuzz_gltf_encode "${fuzz_flags[@]}" $s/regress-gltf/*
fuzz_run regress-obj $f/fuzz_obj "${fuzz_flags[@]}" $s/regress-obj/*
for t in decode:decode:4096 gltf_read:gltf:65536 gltf_encode:gltf:65536 obj:obj:65536; do
    IFS=: read -r name seeds max_len <<<"$t"
    mkdir -p build-fuzz/corpus/$name
    fuzz_run fuzz-$name $f/fuzz_$name build-fuzz/corpus/$name $s/$seeds "${fuzz_flags[@]}" \
        -max_len=$max_len -max_total_time=40 -print_final_stats=1
done

echo "== build and ctest"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2
ctest --test-dir build --output-on-failure
