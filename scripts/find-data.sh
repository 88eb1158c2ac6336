#!/usr/bin/env bash
# Prints the directory of the Bandai-Namco locomotion data, searching in order:
# $EEMC_DATA, ../shared/data/bandai, the user cache (filled by a clone when online).
# Prints nothing (exit 1) when none is available; callers then use the bundled sample walk.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cache="${XDG_CACHE_HOME:-$HOME/.cache}/eemc/bandai"

has_bvh() { [[ -d "$1" ]] && [[ -n $(find "$1" -name '*.bvh' -print -quit 2>/dev/null) ]]; }

for dir in "${EEMC_DATA:-}" "$root/../shared/data/bandai" "$cache"; do
  if [[ -n "$dir" ]] && has_bvh "$dir"; then (cd "$dir" && pwd); exit 0; fi
done

# Online? Clone the public dataset repository once and keep its locomotion clips (walk, run, dash).
url="https://github.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset"
if [[ -z "${EEMC_NO_DOWNLOAD:-}" ]] && command -v git >/dev/null && timeout 20 git ls-remote "$url" >/dev/null 2>&1; then
  tmp=$(mktemp -d)
  echo "eemc: cloning the Bandai-Namco dataset into $cache (CC BY-NC 4.0)" >&2
  if timeout 1800 git clone --depth 1 "$url" "$tmp/repo" >/dev/null 2>&1; then
    for n in 1 2; do
      src="$tmp/repo/dataset/Bandai-Namco-Research-Motiondataset-$n"
      mkdir -p "$tmp/out/dataset-$n/data"
      cp "$src"/LICENSE "$src"/README.md "$tmp/out/dataset-$n/" 2>/dev/null || true
      cp -r "$src/cfg" "$tmp/out/dataset-$n/" 2>/dev/null || true
      find "$src/data" -name "dataset-${n}_walk_*" -o -name "dataset-${n}_run_*" -o -name "dataset-${n}_dash_*" 2>/dev/null \
        | xargs -r cp -t "$tmp/out/dataset-$n/data"
    done
    if has_bvh "$tmp/out"; then
      mkdir -p "$(dirname "$cache")" && rm -rf "$cache" && mv "$tmp/out" "$cache"
      rm -rf "$tmp"
      (cd "$cache" && pwd)
      exit 0
    fi
  fi
  rm -rf "$tmp"
fi
exit 1
