#!/usr/bin/env bash
# Regenerates the pictures in docs/images/ from a built tree:
#   scripts/doc-images.sh [BUILD_DIR]      (default: build/release)
# before-after*.png: a neutral walk and its six edits (eemc edit), as contact sheets (eemc render);
# viewer.png: the viewer after 5 s of the Sad edit (eemc-viewer --screenshot, under xvfb-run);
# edits/*.png (with the shared data only): each emotion's edits beside the actor's take.
# Uses the first shared neutral walk (scripts/find-data.sh), else the bundled procedural walk.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build/release}" && pwd)
eemc="$build/bin/eemc"
out="$root/docs/images"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"

if data=$(EEMC_NO_DOWNLOAD=1 "$root/scripts/find-data.sh") && [[ -f "$data/dataset-1/data/dataset-1_walk_normal_001.bvh" ]]; then
  in="$data/dataset-1/data/dataset-1_walk_normal_001.bvh"
  name="dataset-1_walk_normal_001"
else
  in="$tmp/sample-walk.bvh"
  "$eemc" sample-walk -o "$in" >/dev/null
  name="bundled procedural walk"
fi
emotions=(Sad Confident Tired Afraid Angry Happy)
clips=("$in")
for e in "${emotions[@]}"; do
  "$eemc" edit "$in" --emotion "$e" -o "$tmp/$e.bvh" >/dev/null
  clips+=("$tmp/$e.bvh")
done
labels="Neutral walk,$(IFS=,; echo "${emotions[*]}")"
for view in side front; do
  suffix=$([[ $view == side ]] && echo "" || echo "-front")
  "$eemc" render "${clips[@]}" -o "$out/before-after$suffix.png" --frames 6 --cell 120x210 --ghost --view "$view" \
    --labels "$labels" --title "$name: baseline and its six edits ($view view)"
done
# edits/EMOTION-{side,front}.png: per emotion, the neutral input, the rules-only edit, the default edit
# (expression layer), the same with its suggested tempo applied, and the same dataset's actor take.
if [[ $name == dataset-1_walk_normal_001 ]]; then
  mkdir -p "$out/edits"
  declare -A actor=([Sad]=sad [Confident]=giant [Tired]=tired [Afraid]=not-confident [Angry]=angry [Happy]=happy)
  for e in "${emotions[@]}"; do
    "$eemc" edit "$in" --emotion "$e" --expression off -o "$tmp/$e-rules.bvh" >/dev/null
    "$eemc" edit "$in" --emotion "$e" --tempo on -o "$tmp/$e-tempo.bvh" >/dev/null
    take="$data/dataset-1/data/dataset-1_walk_${actor[$e]}_001.bvh"
    lower=$(echo "$e" | tr '[:upper:]' '[:lower:]')
    for view in side front; do
      "$eemc" render "$in" "$tmp/$e-rules.bvh" "$tmp/$e.bvh" "$tmp/$e-tempo.bvh" "$take" -o "$out/edits/$lower-$view.png" \
        --frames 4 --cell 130x230 --view "$view" --labels "input,rules,layer,+ tempo,actor" >/dev/null
    done
  done
fi
# physics-EMOTION.png (when built with Bullet): the kinematic edit beside the simulated body tracking it,
# and the simulated unedited walk, 6 s each.
if "$eemc" physics "$in" --seconds 1 -o "$tmp/probe.bvh" >/dev/null 2>&1; then
  "$eemc" physics "$in" --seconds 6 -o "$tmp/sim.bvh" >/dev/null
  for e in Sad Happy; do
    lower=$(echo "$e" | tr '[:upper:]' '[:lower:]')
    "$eemc" physics "$in" --emotion "$e" --seconds 6 -o "$tmp/$e-sim.bvh" >/dev/null
    "$eemc" render "$tmp/$e.bvh" "$tmp/$e-sim.bvh" "$tmp/sim.bvh" -o "$out/physics-$lower.png" --frames 8 --cell 110x210 --view side \
      --labels "kinematic $e,simulated $e,simulated unedited" --title "$name: $e, kinematic edit and simulated body (side view)" >/dev/null
  done
fi
if [[ -x "$build/bin/eemc-viewer" ]] && command -v xvfb-run >/dev/null; then
  xvfb-run -a -s "-screen 0 1280x720x24" "$build/bin/eemc-viewer" "$in" --screenshot "$out/viewer.png" --frames 150 --emotion sad
fi
ls -l "$out"
