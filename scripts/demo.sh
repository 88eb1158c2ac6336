#!/usr/bin/env bash
# The main demo on bundled defaults: installs what it needs, builds, classifies a neutral walk and
# restyles it toward the six test emotions (Sad, Confident, Tired, Afraid, Angry, Happy), writing BVH files
# at the input's timing and at each emotion's suggested tempo.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/install-deps.sh
build="${EEMC_BUILD_DIR:-$root/build/demo}"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DEEMC_BUILD_TESTS=OFF -DEEMC_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target eemc-cli
eemc="$build/bin/eemc"
out="${EEMC_DEMO_OUT:-$root/out/demo}"
mkdir -p "$out"

if data=$(scripts/find-data.sh); then
  clip="$data/dataset-1/data/dataset-1_walk_normal_001.bvh"
  [[ -f "$clip" ]] || clip=$(find "$data" -name '*walk_normal*.bvh' | sort | head -n 1)
  echo "== motion data: $data"
else
  clip="$out/sample_walk.bvh"
  echo "== no Bandai-Namco data found; using the bundled procedural neutral walk"
  "$eemc" sample-walk -o "$clip"
fi
echo "== eemc info $clip"
"$eemc" info "$clip" | grep -E '^(file|joints|frames|frame time|units|roles|body scale)'
echo
echo "== what the neutral walk conveys (eemc classify)"
"$eemc" classify "$clip" | tail -n 3
for emotion in Sad Confident Tired Afraid Angry Happy; do
  echo
  echo "== restyle toward $emotion (eemc edit), and with its suggested tempo (--tempo on)"
  "$eemc" edit "$clip" --emotion "$emotion" -o "$out/walk_${emotion,,}.bvh"
  "$eemc" edit "$clip" --emotion "$emotion" --tempo on -o "$out/walk_${emotion,,}_tempo.bvh" | grep -E '^(tempo|after)'
done
echo
echo "== contact sheet: the input and its six edits, side view (eemc render)"
"$eemc" render "$clip" "$out"/walk_sad.bvh "$out"/walk_confident.bvh "$out"/walk_tired.bvh "$out"/walk_afraid.bvh \
  "$out"/walk_angry.bvh "$out"/walk_happy.bvh --labels input,Sad,Confident,Tired,Afraid,Angry,Happy -o "$out/contact_sheet.png"
echo
echo "== wrote the six restyled clips to $out (walk_<emotion>.bvh at the input's timing, walk_<emotion>_tempo.bvh"
echo "   at the emotion's own: Sad and Tired read as themselves only with it) and their contact sheet to"
echo "   $out/contact_sheet.png"
