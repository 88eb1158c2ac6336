#!/usr/bin/env bash
# What the own-data retrain gives with few clips (docs/training.md, "Your own data"): N takes of each of
# six dataset-2 walk styles (one actor) are labelled in a CSV that points into the shared data (nothing
# is copied), retrained with tools/train/train_own.py's defaults, and the actor's other straight walks
# of those styles are read with `eemc classify` against their label's display name.
#   tools/train/measure_own_data.sh N WORK_DIR     ($EEMC: the CLI, default build/release/bin/eemc; $EEMC_DATA)
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: $0 N WORK_DIR" >&2; exit 2; }
n=$1 dir=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
eemc=${EEMC:-$root/build/release/bin/eemc}
data=${EEMC_DATA:-$root/../shared/data/bandai}/dataset-2/data
declare -A key=([normal]=neutral [youthful]=happy_2 [exhausted]=tired_2 [masculine]=confident_3 [active]=active [elderly]=exhausted)
declare -A display=([normal]=Neutral [youthful]=Happy [exhausted]=Tired [masculine]=Confident [active]=Active [elderly]=Exhausted)
rm -rf "$dir" && mkdir -p "$dir"
echo "file,label" >"$dir/labels.csv"
: >"$dir/others.txt"
for style in normal youthful exhausted masculine active elderly; do
  i=0
  for f in $(ls "$data" | grep "^dataset-2_walk_${style}_[0-9]*\.bvh$" | sort); do
    i=$((i + 1))
    if [[ $i -le $n ]]; then echo "$data/$f,${key[$style]}" >>"$dir/labels.csv"; else echo "$data/$f ${display[$style]}" >>"$dir/others.txt"; fi
  done
done
start=$(date +%s)
/usr/bin/python3 "$root/tools/train/train_own.py" "$dir" --out "$dir/models" --eemc "$eemc" >"$dir/train.log" 2>&1
echo "$n takes per style: trained in $(($(date +%s) - start)) s"
while read -r f want; do
  got=$("$eemc" classify --json --models "$dir/models" "$f" | /usr/bin/python3 -c "import json, sys; print(json.load(sys.stdin)['display'])")
  echo "$want $got"
done <"$dir/others.txt" >"$dir/readings.txt"
awk '{ t[$1]++; if ($1 == $2) h[$1]++; all++; if ($1 == $2) right++ }
     END { printf "other straight walks read right: %d / %d;", right, all; for (k in t) printf " %s %d/%d", k, h[k], t[k]; print "" }' "$dir/readings.txt"
