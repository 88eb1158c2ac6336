#!/usr/bin/env bash
# The whole test suite: installs what it needs, then
#   1. Release build, every CTest test (unit, shared-data, CLI, examples, package consumer);
#   2. ASan + UBSan build, the same tests;
#   3. TSan build, the [threads] tests;
#   4. libFuzzer targets for the model loaders (JSON and pack) and the BVH parser, 30 s each.
# Set EEMC_TEST_QUICK=1 to run only step 1.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/install-deps.sh test
jobs=$(nproc)
builds="${EEMC_BUILD_ROOT:-$root/build}"

started=$(date +%s)
step() { printf '\n==== %s (at %d s)\n' "$*" $(( $(date +%s) - started )); }

step "Release build and tests"
cmake -S . -B "$builds/release" -DCMAKE_BUILD_TYPE=Release -DEEMC_BUILD_TESTS=ON -DEEMC_BUILD_BENCH=ON \
  -DEEMC_BUILD_EXAMPLES=ON -DEEMC_BUILD_TOOLS=ON >/dev/null
cmake --build "$builds/release" -j"$jobs"
ctest --test-dir "$builds/release" -j"$jobs" --output-on-failure --timeout 1200

[[ -n "${EEMC_TEST_QUICK:-}" ]] && exit 0

# Sanitizer builds at -O1 -g1 (line tables only): half the compile time of -O2 -g per file (66 -> 33 s
# for test_emotion_controller.cpp), and reports still name file and line. The ASan build compiles the
# test files eight to a unit (EEMC_UNITY_TESTS): the library code they share is instrumented once per
# eight files instead of once per file (about half the pass's compile time).
sanitizerBuild=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1")

step "AddressSanitizer + UndefinedBehaviorSanitizer"
cmake -S . -B "$builds/asan" "${sanitizerBuild[@]}" \
  -DEEMC_SANITIZE=address,undefined -DEEMC_BUILD_TESTS=ON -DEEMC_UNITY_TESTS=ON \
  -DEEMC_BUILD_TOOLS=ON -DEEMC_BUILD_EXAMPLES=ON -DEEMC_BUILD_VIEWER=OFF -DEEMC_BUILD_BENCH=OFF >/dev/null
cmake --build "$builds/asan" -j"$jobs" --target eemc-tests eemc-cli eemc-example-restyle eemc-example-engine-loop eemc-example-physics
ASAN_OPTIONS=detect_leaks=1 ctest --test-dir "$builds/asan" -j"$jobs" --output-on-failure --timeout 2400 \
  -E '^(package_consumer|header_alone_compiles|physics_header_alone_compiles|portable_build_.*|readings_across_toolchains|controller_headers_are_light|strict_warnings_.*)$'

step "ThreadSanitizer: [threads] tests"
cmake -S . -B "$builds/tsan" "${sanitizerBuild[@]}" -DEEMC_SANITIZE=thread \
  -DEEMC_BUILD_TESTS=ON -DEEMC_BUILD_BENCH=OFF \
  -DEEMC_BUILD_EXAMPLES=OFF >/dev/null
cmake --build "$builds/tsan" -j"$jobs" --target eemc-tests-threads
TSAN_OPTIONS=halt_on_error=1 "$builds/tsan/bin/eemc-tests-threads" "[threads]" --warn NoTests

if [[ -x scripts/fuzz.sh ]]; then
  step "Fuzzing the model loaders and the BVH parser"
  scripts/fuzz.sh 30
fi
