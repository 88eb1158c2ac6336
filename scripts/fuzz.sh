#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS] [TARGET...]: build the libFuzzer targets of the model loaders, the bundle
# manifest and the BVH parser (tests/fuzz/) with clang and ASan + UBSan, and run each (or the TARGETs
# named: forest, mlp, bvh, pack, manifest) for SECONDS (default 60) over a seed corpus made from
# tests/data/models and tests/data/bvh.
# Exits non-zero on any finding (crash, sanitizer report, timeout, out-of-memory).
# Debian 12 packages: clang libclang-rt-14-dev libeigen3-dev nlohmann-json3-dev
# Environment: CXX_FUZZ (default clang++), EEMC_BUILD_ROOT (default <repo>/build; the work dir is $EEMC_BUILD_ROOT/fuzz).
set -euo pipefail

seconds="${1:-60}"
shift $(( $# > 0 ? 1 : 0 ))
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(forest mlp bvh pack manifest)
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="${EEMC_BUILD_ROOT:-$root/build}/fuzz"
cxx="${CXX_FUZZ:-clang++}"
command -v "$cxx" >/dev/null || { echo "fuzz.sh: $cxx not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }

eigen="$(pkg-config --cflags-only-I eigen3 2>/dev/null || echo -I/usr/include/eigen3)"
mkdir -p "$work"
flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$root/include" ${eigen//-I/-isystem }
       # fuzz_manifest reads the fixture bundle's files (and the shipped expression layer) once, at start.
       -DEEMC_FUZZ_BUNDLE_DIR="\"$root/tests/data/models/bundle\"" -DEEMC_FUZZ_EXPRESSION="\"$root/models/expression.json\"")

declare -A seeds=(
  [forest]="tests/data/models/gbt/d2_t10.json tests/data/models/gbt/base_vector_d2_t10.json
            tests/data/models/gbt/pseudohuber.json tests/data/models/gbt/absolute_error.json
            tests/data/models/gbt/rf_parallel3.json tests/data/models/bundle/generator/latent_0.json
            tests/data/models/bundle/generator/direct_00.json"
  [mlp]="tests/data/models/mlp/logistic.json tests/data/models/mlp/tanh_scaled.json
         tests/data/models/bundle/generator/decoder.json"
  [bvh]="tests/data/bvh/tiny.bvh tests/data/bvh/sample_walk.bvh"
  [pack]=""
  [manifest]="tests/data/models/bundle/eemc-models.json"
)
# A second manifest seed that names the expression layer, so the fuzzer starts inside that path too.
sed '1s/^{/{"expression": "expression.json",/' "$root/tests/data/models/bundle/eemc-models.json" > "$work/seed_manifest_expression.json"
seeds[manifest]+=" $work/seed_manifest_expression.json"
# The pack target's seed: the test fixture bundle as a pack, when a built eemc CLI is at hand.
cli="${EEMC_BUILD_ROOT:-$root/build}/release/bin/eemc"
if [[ -x "$cli" ]]; then
  "$cli" pack --models "$root/tests/data/models/bundle" -o "$work/seed_fixture.pack" >/dev/null && seeds[pack]="$work/seed_fixture.pack"
fi

status=0
for target in "${targets[@]}"; do
  echo "== fuzz_$target: build"
  "$cxx" "${flags[@]}" "$root/tests/fuzz/fuzz_$target.cpp" -o "$work/fuzz_$target"
  corpus="$work/corpus_$target"
  mkdir -p "$corpus" "$work/artifacts_$target"
  for s in ${seeds[$target]}; do
    [[ "$s" == /* ]] || s="$root/$s"
    cp "$s" "$corpus/seed_$(basename "$s")"
  done
  echo "== fuzz_$target: run ${seconds}s"
  # The corpus persists between runs in $work, so later runs start where earlier ones stopped.
  if ! "$work/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=32768 \
      -print_final_stats=1 -artifact_prefix="$work/artifacts_$target/" "$corpus" 2>"$work/fuzz_$target.log"; then
    echo "fuzz.sh: fuzz_$target found a problem; log: $work/fuzz_$target.log, artifacts: $work/artifacts_$target/" >&2
    tail -40 "$work/fuzz_$target.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/fuzz_$target.log" | sed "s/^/   /"
  fi
done
exit "$status"
