#!/bin/bash
# bench/ab/run.sh BASELINE_INCLUDE CHANGED_INCLUDE [rounds]
# Interleaved A/B of EmotionController frames between two copies of include/ (for instance one from
# `git archive HEAD include | tar -x -C /tmp/base`), plus a pose comparison on fresh controllers.
# x86-64 with GCC or Clang (reads the time-stamp counter); needs the captured walk ($EEMC_DATA, else
# ../shared/data/bandai) and models/eemc-models.json. Builds in a temporary directory with the
# Release build's flags (-O3 -DNDEBUG).
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 BASELINE_INCLUDE CHANGED_INCLUDE [rounds]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
data=${EEMC_DATA:-$root/../shared/data/bandai}
clip=$data/dataset-1/data/dataset-1_walk_normal_001.bvh
[ -f "$clip" ] || { echo "ab: $clip not found (set EEMC_DATA)" >&2; exit 1; }
a=$(cd "$1" && pwd) b=$(cd "$2" && pwd)
cxx=${CXX:-g++}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
flags=(-std=c++20 -O3 -DNDEBUG -DGLM_ENABLE_EXPERIMENTAL -DGLM_FORCE_CXX17 -I/usr/include/eigen3)
"$cxx" "${flags[@]}" -I"$a" -Deemc=eemcA -DAB_SIDE=abA -c "$here/ab_side.cpp" -o "$out/a.o" &
"$cxx" "${flags[@]}" -I"$b" -Deemc=eemcB -DAB_SIDE=abB -c "$here/ab_side.cpp" -o "$out/b.o" &
"$cxx" -std=c++20 -O2 -c "$here/ab_main.cpp" -o "$out/main.o"
wait
"$cxx" "$out/main.o" "$out/a.o" "$out/b.o" -o "$out/ab"
"$out/ab" "$root/models/eemc-models.json" "$clip" "${3:-150}"
