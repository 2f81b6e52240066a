#!/usr/bin/env bash
# scenes_vs_reference.sh — the kd-tree and random samplers on the bundled scenes
# against a high-spp random reference, at equal spp and at equal time, over
# several seeds, measured side by side in one run (docs/benchmarks.md).
#
#   bench/scenes_vs_reference.sh [RES] [SPP_LIST] [SEEDS] [REF_SPP] [SCENES...]
#   defaults: 160x120  "4 16 64"  4  4096  default pinhole_static motion_balls pool_dof soft_shadows
#
# References are cached in build/bench-cache (never committed). Prints one row per
# scene × spp: mean relMSE of each sampler over the seeds, their ratio, mean wall
# times, and the equal-time ratio: kd-tree relMSE over random's relMSE scaled to
# the kd-tree's time (random's error at equal time = relMSE · t_random / t_kdtree,
# the 1/N law of an unbiased estimator).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
kdar="${KDAR:-$here/build/kdar}"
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
relmse() { "$kdar" compare "$1" "$2" | awk '/^relMSE/ {print $2}'; }

echo "scene,res,spp,seeds,kd_relmse,random_relmse,kd/random_equal_spp,kd_s,random_s,kd/random_equal_time"
for scene in "${scenes[@]}"; do
  ref="$cache/$scene-$res-$ref_spp.exr"
  if [ ! -f "$ref" ]; then
    "$kdar" render "$here/scenes/$scene.pbrt" --device cpu --sampler random --res "$res" --spp "$ref_spp" \
        --seed 999999 -o "$ref" >/dev/null 2>&1
  fi
  for spp in $spps; do
    kd_e=0; r_e=0; kd_t=0; r_t=0
    for seed in $(seq 1 "$seeds"); do
      t=$(secs "$kdar" render "$here/scenes/$scene.pbrt" --device cpu --sampler kdtree --res "$res" --spp "$spp" --seed "$seed" -o "$tmp/k.exr")
      kd_t=$(echo "$kd_t + $t" | bc -l); kd_e=$(echo "$kd_e + $(relmse "$tmp/k.exr" "$ref")" | sed 's/e/*10^/g' | bc -l)
      t=$(secs "$kdar" render "$here/scenes/$scene.pbrt" --device cpu --sampler random --res "$res" --spp "$spp" --seed "$seed" -o "$tmp/r.exr")
      r_t=$(echo "$r_t + $t" | bc -l); r_e=$(echo "$r_e + $(relmse "$tmp/r.exr" "$ref")" | sed 's/e/*10^/g' | bc -l)
    done
    echo "$scene $res $spp $seeds $kd_e $r_e $kd_t $r_t" | awk '{
      n=$4; ke=$5/n; re=$6/n; kt=$7/n; rt=$8/n;
      printf "%s,%s,%d,%d,%.3e,%.3e,%.2f,%.2f,%.2f,%.2f\n", $1, $2, $3, n, ke, re, ke/re, kt, rt, ke/(re*rt/kt) }'
  done
done
