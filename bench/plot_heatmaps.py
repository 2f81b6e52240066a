#!/usr/bin/python3
"""plot_heatmaps.py — the paper's Fig. 7a from a kdar render: the image, where
the samples went and where the error was, side by side (docs/benchmarks.md).

    kdar render SCENE --sampler kdtree -o render.exr
    /usr/bin/python3 bench/plot_heatmaps.py render.exr heatmaps.png [REFERENCE.exr]

Reads the EXR's RGB and its AOVs (docs/output.md): `spp` (samples per pixel:
the sample density) and `error` (the kd-tree's log2 leaf error over the pixel,
weighted by cover). With a reference (`kdar reference SCENE` prints its path)
a fourth panel shows the actual squared error against it, relative as in
`kdar compare` (ref² + 0.01 in the denominator), so one sees whether the
density followed the error. Needs Debian's python3-openimageio and
python3-matplotlib (apt-get install python3-openimageio python3-matplotlib;
the explicit /usr/bin/python3 because a python3 on PATH may not see them).
"""
import sys

import numpy as np
import OpenImageIO as oiio

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_exr(path):
    """The image as an H × W × C float array and its channel names."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        sys.exit(f"plot_heatmaps.py: cannot read {path}: {oiio.geterror()}")
    spec = inp.spec()
    pixels = inp.read_image(oiio.FLOAT)
    inp.close()
    if pixels is None:
        sys.exit(f"plot_heatmaps.py: cannot read the pixels of {path}")
    return np.asarray(pixels).reshape(spec.height, spec.width, spec.nchannels), list(spec.channelnames)


def channel(pixels, names, name, path):
    if name not in names:
        sys.exit(f"plot_heatmaps.py: {path} has no '{name}' channel (channels: {', '.join(names)}); "
                 "render it with the kd-tree sampler")
    return pixels[:, :, names.index(name)]


def rgb(pixels, names):
    return np.stack([pixels[:, :, names.index(c)] for c in ("R", "G", "B")], axis=2)


def main(argv):
    if len(argv) not in (3, 4):
        sys.exit(__doc__)
    path, out = argv[1], argv[2]
    pixels, names = read_exr(path)
    image = rgb(pixels, names)
    spp = channel(pixels, names, "spp", path)
    err = channel(pixels, names, "error", path)
    panels = [("image (clamped to 1, gamma 2.2)", np.clip(image, 0.0, 1.0) ** (1 / 2.2), None),
              (f"samples per pixel (mean {spp.mean():.1f})", spp, "viridis"),
              ("kd-tree log2 leaf error", err, "magma")]
    if len(argv) == 4:
        ref_pixels, ref_names = read_exr(argv[3])
        ref = rgb(ref_pixels, ref_names)
        if ref.shape != image.shape:
            sys.exit(f"plot_heatmaps.py: {argv[3]} is {ref.shape[1]}x{ref.shape[0]}, "
                     f"{path} is {image.shape[1]}x{image.shape[0]}")
        rel = ((image - ref) ** 2 / (ref ** 2 + 0.01)).mean(axis=2)
        panels.append((f"relative squared error (relMSE {rel.mean():.2e})", np.log10(rel + 1e-8), "inferno"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6))
    for ax, (title, data, cmap) in zip(axes, panels):
        shown = ax.imshow(data, cmap=cmap, interpolation="nearest")
        ax.set_title(title, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        if cmap is not None:
            fig.colorbar(shown, ax=ax, fraction=0.046, pad=0.02)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main(sys.argv)
