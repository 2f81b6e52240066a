#!/usr/bin/env bash
# The paper's experiments at the paper's resolutions and spp, every sampler
# side by side in one `kdar bench --grid` per figure (docs/RESULTS.md, "At the
# paper's resolutions"):
#   Fig. 6  detailed_dof  300x300    4 spp  (the dragon: kd-tree vs MDAS time and memory)
#   Fig. 8a motion_balls  400x400    8 spp
#   Fig. 8b pool_dof      1024x1024  4 spp  (the billiards)
#   Fig. 8c street        1024x1024 16 spp
# References: Sobol, 4096 spp (1024 at 1024x1024, where 4096 would take 20
# minutes a scene here; its noise adds under 1 % to the relMSE of a 4-16 spp
# render). Writes one CSV per figure into OUT (default paper-grid/).
# Usage: bench/paper_grid.sh [OUT]   (SEEDS=3, KDAR=./build/kdar)
set -euo pipefail
kdar=${KDAR:-./build/kdar}
out=${1:-paper-grid}
seeds=${SEEDS:-3}
mkdir -p "$out"
figure() {  # name scene resolution spp reference-spp
  echo "paper_grid.sh: $1: $2 at $3, $4 spp" >&2
  "$kdar" bench --grid --scenes "$2" --res "$3" --spp-list "$4" --seeds "$seeds" --ref-spp "$5" \
    --param omega=0 --csv "$out/$1.csv"
}
figure fig6 detailed_dof 300x300 4 4096
figure fig8a motion_balls 400x400 8 4096
figure fig8b pool_dof 1024x1024 4 1024
figure fig8c street 1024x1024 16 1024
