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

# Online? Clone both public datasets into the cache (each keeps its BVH files in data.zip).
if [[ -z "${EEMC_NO_DOWNLOAD:-}" ]] && command -v git >/dev/null && command -v unzip >/dev/null; then
  tmp=$(mktemp -d)
  ok=1
  for n in 1 2; do
    url="https://github.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset"
    timeout 20 git ls-remote "$url" >/dev/null 2>&1 || { ok=0; break; }
    timeout 600 git clone --depth 1 "$url" "$tmp/repo" >/dev/null 2>&1 || { ok=0; break; }
    mkdir -p "$tmp/out/dataset-$n/data"
    (cd "$tmp/out/dataset-$n/data" && unzip -q "$tmp/repo/dataset/Bandai-Namco-Research-Motiondataset-$n/data.zip" \
       && find . -mindepth 2 -type f -exec mv -t . {} + ) || { ok=0; break; }
    cp "$tmp/repo/dataset/Bandai-Namco-Research-Motiondataset-$n/LICENSE" "$tmp/out/dataset-$n/" 2>/dev/null || true
    rm -rf "$tmp/repo"
  done
  if [[ $ok -eq 1 ]] && has_bvh "$tmp/out"; then
    mkdir -p "$(dirname "$cache")" && rm -rf "$cache" && mv "$tmp/out" "$cache" && rm -rf "$tmp"
    (cd "$cache" && pwd)
    exit 0
  fi
  rm -rf "$tmp"
fi
exit 1
