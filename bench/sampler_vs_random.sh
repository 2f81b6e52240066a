#!/usr/bin/env bash
# sampler_vs_random.sh — the speed/accuracy trade of the kd-tree sampler against
# the random sampler at equal spp, on one scene, measured side by side in one run.
#
#   bench/sampler_vs_random.sh [SCENE] [WxH] [SPP] [REF_SPP]
#
# Renders a REF_SPP random reference (default 1024), then kdtree and random at
# SPP, and prints one CSV row per sampler: time per stage, peak memory, bytes
# per sample, MSE and relMSE against the reference. Outputs go to a temp dir.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
kdar="${KDAR:-$here/build/kdar}"
scene="${1:-$here/scenes/default.pbrt}"
res="${2:-320x240}"
spp="${3:-16}"
ref_spp="${4:-1024}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

"$kdar" render "$scene" --sampler random --res "$res" --spp "$ref_spp" -o "$out/ref.exr" --stats "$out/ref.json" >/dev/null
echo "sampler,res,spp,seconds_total,stages,peak_rss_bytes,sampler_bytes_per_sample,mse,relmse"
for sampler in kdtree random; do
  "$kdar" render "$scene" --sampler "$sampler" --res "$res" --spp "$spp" -o "$out/$sampler.exr" \
      --stats "$out/$sampler.json" >/dev/null 2>"$out/$sampler.log"
  "$kdar" compare "$out/$sampler.exr" "$out/ref.exr" > "$out/$sampler.cmp"
  python3 - "$out/$sampler.json" "$out/$sampler.cmp" "$sampler" "$res" "$spp" <<'PY'
import json, sys
stats = json.load(open(sys.argv[1]))
cmp = dict(line.split(":", 1) for line in open(sys.argv[2]) if ":" in line)
stages = " ".join(f"{k}={v:.3f}" for k, v in stats["seconds"].items())
nt = stats["figures"].get("NT", 1.0)
print(f'{sys.argv[3]},{sys.argv[4]},{sys.argv[5]},{stats["seconds_total"]:.3f},{stages},'
      f'{stats["peak_rss_bytes"]},{stats["sampler_peak_bytes"] / nt:.1f},'
      f'{cmp["MSE"].strip()},{cmp["relMSE"].strip()}')
PY
done
echo "reference: random ${ref_spp} spp, $(python3 -c "import json;print(json.load(open('$out/ref.json'))['seconds_total'])") s"
