#!/usr/bin/env bash
# Writes the data's walks (straight and turning) on a CMU-style rig (`eemc cmu-style`: CMU names and
# unit, the neck on the chest) into OUT_DIR, laid out like the data, so every evaluation runs on it:
#   scripts/cmu-style-data.sh /tmp/cmu-style && eemc evaluate-edits --data /tmp/cmu-style
# The converted clips are the data's (CC BY-NC 4.0): keep them out of the repository.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: scripts/cmu-style-data.sh OUT_DIR}
eemc=${EEMC_CLI:-$root/build/release/bin/eemc}
data=$("$root/scripts/find-data.sh") || { echo "cmu-style-data: no data found (set EEMC_DATA)" >&2; exit 1; }
[[ -x "$eemc" ]] || { echo "cmu-style-data: $eemc not built (cmake --build build/release --target eemc-cli)" >&2; exit 1; }
count=0
for n in 1 2; do
  mkdir -p "$out/dataset-$n/data"
  for f in "$data/dataset-$n/data/dataset-${n}_walk_"*.bvh "$data/dataset-$n/data/dataset-${n}_walk-turn-left_"*.bvh; do
    [[ -e "$f" ]] || continue
    "$eemc" cmu-style "$f" -o "$out/dataset-$n/data/$(basename "$f")" >/dev/null
    count=$((count + 1))
  done
done
echo "cmu-style-data: $count clips in $out"
