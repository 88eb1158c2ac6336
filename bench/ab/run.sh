#!/bin/bash
# bench/ab/run.sh BASELINE_INCLUDE CHANGED_INCLUDE [rounds]
# Interleaved A/B of EmotionController frames between two copies of include/ (for instance one from
# `git archive HEAD include | tar -x -C /tmp/base`), plus a pose comparison on fresh controllers.
# x86-64 with GCC or Clang (reads the time-stamp counter); needs the captured walk ($EEMC_DATA, else
# ../shared/data/bandai) and models/eemc-models.json. Builds in a temporary directory with the
# Release build's flags (-O3 -DNDEBUG).
# The sides may also differ in compiler or flags (pass the same include/ twice to compare only those):
#   AB_CXX_A, AB_CXX_B      compilers for side A and B (default: $CXX, else g++)
#   AB_FLAGS_A, AB_FLAGS_B  extra flags, e.g. AB_FLAGS_B=-march=x86-64-v3
# Each side is a shared object with hidden symbols, so the two never share inline code.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 BASELINE_INCLUDE CHANGED_INCLUDE [rounds]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
data=${EEMC_DATA:-$root/../shared/data/bandai}
clip=$data/dataset-1/data/dataset-1_walk_normal_001.bvh
[ -f "$clip" ] || { echo "ab: $clip not found (set EEMC_DATA)" >&2; exit 1; }
a=$(cd "$1" && pwd) b=$(cd "$2" && pwd)
cxx=${CXX:-g++}
cxxA=${AB_CXX_A:-$cxx} cxxB=${AB_CXX_B:-$cxx}
read -r -a extraA <<<"${AB_FLAGS_A:-}"
read -r -a extraB <<<"${AB_FLAGS_B:-}"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
flags=(-std=c++20 -O3 -DNDEBUG -I/usr/include/eigen3
       -fPIC -shared -fvisibility=hidden -fvisibility-inlines-hidden -Wl,-Bsymbolic)
"$cxxA" "${flags[@]}" "${extraA[@]}" -I"$a" -Deemc=eemcA -DAB_SIDE=abA "$here/ab_side.cpp" -o "$out/libabA.so" & pa=$!
"$cxxB" "${flags[@]}" "${extraB[@]}" -I"$b" -Deemc=eemcB -DAB_SIDE=abB "$here/ab_side.cpp" -o "$out/libabB.so" & pb=$!
"$cxx" -std=c++20 -O2 -c "$here/ab_main.cpp" -o "$out/main.o"
wait "$pa" && wait "$pb"
"$cxx" "$out/main.o" -L"$out" -labA -labB -Wl,-rpath,"$out" -o "$out/ab"
echo "side A: $cxxA ${extraA[*]:-} -I$a"
echo "side B: $cxxB ${extraB[*]:-} -I$b"
"$out/ab" "$root/models/eemc-models.json" "$clip" "${3:-150}"
