#!/usr/bin/python3
"""plot_grid.py — charts from a `kdar bench --grid` CSV (docs/benchmarks.md).

    /usr/bin/python3 bench/plot_grid.py GRID.csv OUTDIR

Needs Debian's python3-matplotlib (apt-get install python3-matplotlib; the
python3 on PATH in some sandboxes cannot see Debian's packages, hence the
explicit /usr/bin/python3). Writes PNGs into OUTDIR:

  trade_<scene>.png     relMSE against wall time, every sampler (and every
                        kd-tree parameter combination) as a line over its spp:
                        the speed/accuracy trade, lower-left is better;
  spp_<scene>.png       relMSE against spp (the paper's equal-sample view);
  param_<name>.png      for each kd-tree parameter the grid varied: relMSE,
                        peak memory, subspace count and Poisson rejections
                        against its value at the largest spp (ω: Fig. 9a,
                        ρ: Fig. 9b, darts: relMSE vs K);
and prints the break-even sample cost table (µs per sample above which the
kd-tree wins at equal time against random and sobol).
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def num(text):
    return float(text) if text not in ("", "never") else float("nan")


def label(row):
    return row["sampler"] if row["params"] == "-" else f'{row["sampler"]} {row["params"]}'


def params_of(row):
    return dict(p.split("=", 1) for p in row["params"].split()) if row["params"] != "-" else {}


def plot_trade(rows, scene, outdir):
    lines = defaultdict(list)
    for r in rows:
        lines[label(r)].append((int(r["spp"]), num(r["wall_s"]), num(r["relmse"])))
    for name, xlabel, fname, x in (("trade", "wall time (s)", "trade", 1), ("spp", "samples per pixel", "spp", 0)):
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        for lab, pts in sorted(lines.items()):
            pts.sort()
            ax.loglog([p[x] for p in pts], [p[2] for p in pts], marker="o", label=lab)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("relMSE against the reference")
        ax.set_title(f"{scene}: {name}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(outdir, f"{fname}_{scene}.png"), dpi=110)
        plt.close(fig)


def plot_params(rows, outdir):
    kd = [r for r in rows if r["sampler"] == "kdtree"]
    names = sorted({k for r in kd for k in params_of(r)})
    for name in names:
        values = sorted({params_of(r).get(name) for r in kd} - {None}, key=lambda v: (num(v) if v[0].isdigit() else 0, v))
        if len(values) < 2:
            continue
        fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
        for scene in sorted({r["scene"] for r in kd}):
            top = max(int(r["spp"]) for r in kd if r["scene"] == scene)
            sel = [r for r in kd if r["scene"] == scene and int(r["spp"]) == top]
            for ax, col in zip(axes, ("relmse", "peak_bytes", "subspaces", "rejected")):
                ys = []
                for v in values:
                    match = [num(r[col]) for r in sel if params_of(r).get(name) == v]
                    ys.append(sum(match) / len(match) if match else float("nan"))
                ax.plot(range(len(values)), ys, marker="o", label=f"{scene} ({top} spp)")
        for ax, col in zip(axes, ("relMSE", "peak bytes", "subspaces", "Poisson rejections")):
            ax.set_xticks(range(len(values)))
            ax.set_xticklabels(values)
            ax.set_xlabel(name)
            ax.set_ylabel(col)
            ax.grid(True, alpha=0.3)
        axes[0].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(outdir, f"param_{name}.png"), dpi=110)
        plt.close(fig)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    os.makedirs(sys.argv[2], exist_ok=True)
    by_scene = defaultdict(list)
    for r in rows:
        by_scene[r["scene"]].append(r)
    for scene, sr in by_scene.items():
        plot_trade(sr, scene, sys.argv[2])
    plot_params(rows, sys.argv[2])
    print("break-even sample cost of the kd-tree (µs per sample; 'never': not better at equal spp)")
    print(f'{"scene":16} {"spp":>5} {"params":24} {"vs random":>10} {"vs sobol":>10}')
    for r in rows:
        if r["sampler"] == "kdtree":
            print(f'{r["scene"]:16} {r["spp"]:>5} {r["params"]:24} {r["breakeven_vs_random_us"]:>10} '
                  f'{r["breakeven_vs_sobol_us"]:>10}')


if __name__ == "__main__":
    main()
