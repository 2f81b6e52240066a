#!/usr/bin/env bash
# time_budget.sh — how close `kdar render --time-budget B` ends to B, per
# sampler and budget, measured as the process's wall time (load to written
# EXR) on the CPU reference (docs/time-budget.md).
#
#   bench/time_budget.sh [SCENE] [RES] [BUDGETS] [SAMPLERS]
#   defaults: scenes/default.pbrt 320x240 "1 2 4" "kdtree random sobol stratified mitchell"
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
kdar="${KDAR:-$here/build/kdar}"
scene="${1:-$here/scenes/default.pbrt}"
res="${2:-320x240}"
budgets="${3:-1 2 4}"
samplers="${4:-kdtree random sobol stratified mitchell}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "sampler,budget_s,wall_s,wall/budget,spp_chosen"
for sampler in $samplers; do
  for b in $budgets; do
    /usr/bin/time -f "%e" -o "$tmp/t" "$kdar" render "$scene" --device cpu --res "$res" --sampler "$sampler" \
        --time-budget "$b" --stats "$tmp/s.json" -o "$tmp/x.exr" >/dev/null 2>&1
    wall=$(cat "$tmp/t")
    spp=$(sed -n 's/^ *"spp": \([0-9]*\).*/\1/p' "$tmp/s.json" | head -1)
    echo "$sampler $b $wall $spp" | awk '{printf "%s,%s,%.2f,%.2f,%s\n", $1, $2, $3, $3/$2, $4}'
  done
done
