#!/usr/bin/env bash
# scenes_vs_reference.sh — the samplers on the bundled scenes against a
# high-spp Sobol reference, at equal spp and at equal time, over several
# seeds, measured side by side in one run (docs/benchmarks.md).
#
#   SAMPLERS="kdtree random sobol stratified" \
#   bench/scenes_vs_reference.sh [RES] [SPP_LIST] [SEEDS] [REF_SPP] [SCENES...]
#   defaults: 160x120  "4 16 64"  4  4096  default pinhole_static motion_balls pool_dof soft_shadows
#
# References come from `kdar reference` (sobol, seed 999999, independent of
# every measured render), cached in build/bench-cache (never committed). Prints one row per scene × spp
# × sampler: mean relMSE over the seeds, mean wall time, and two ratios against
# random: relMSE at equal spp, and relMSE at equal time (random's error at this
# sampler's time = relMSE · t_random / t_sampler, the 1/N law of an unbiased
# estimator). Below 1 the sampler beats random.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
kdar="${KDAR:-$here/build/kdar}"
samplers="${SAMPLERS:-kdtree random sobol stratified}"
res="${1:-160x120}"
spps="${2:-4 16 64}"
seeds="${3:-4}"
ref_spp="${4:-4096}"
shift $(( $# < 4 ? $# : 4 ))
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(default pinhole_static motion_balls pool_dof soft_shadows)
cache="$here/build/bench-cache"
mkdir -p "$cache"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

secs() { /usr/bin/time -f "%e" -o "$tmp/t" "$@" >/dev/null 2>&1; cat "$tmp/t"; }
relmse() { "$kdar" compare "$1" "$2" | awk '/^relMSE/ {print $2}' | sed 's/e/*10^/g'; }

echo "scene,res,spp,sampler,seeds,relmse,seconds,relmse/random_equal_spp,relmse/random_equal_time"
for scene in "${scenes[@]}"; do
  ref=$("$kdar" reference "$here/scenes/$scene.pbrt" --res "$res" --spp "$ref_spp" --cache "$cache" 2>/dev/null)
  for spp in $spps; do
    : > "$tmp/rows"
    for sampler in $samplers random; do
      grep -q "^$sampler " "$tmp/rows" && continue  # random is measured once, as the yardstick
      e=0; t=0
      for seed in $(seq 1 "$seeds"); do
        s=$(secs "$kdar" render "$here/scenes/$scene.pbrt" --device cpu --sampler "$sampler" --res "$res" --spp "$spp" \
              --seed "$seed" -o "$tmp/x.exr")
        t=$(echo "$t + $s" | bc -l); e=$(echo "$e + $(relmse "$tmp/x.exr" "$ref")" | bc -l)
      done
      echo "$sampler $(echo "$e / $seeds" | bc -l) $(echo "$t / $seeds" | bc -l)" >> "$tmp/rows"
    done
    read -r _ re rt < <(grep '^random ' "$tmp/rows")
    for sampler in $samplers; do
      read -r _ se st < <(grep "^$sampler " "$tmp/rows")
      echo "$scene $res $spp $sampler $seeds $se $st $re $rt" | awk '{
        printf "%s,%s,%d,%s,%d,%.3e,%.2f,%.2f,%.2f\n", $1, $2, $3, $4, $5, $6, $7, $6/$8, $6/($8*$9/$7) }'
    done
  done
done
