#!/usr/bin/env python3
"""make_exr_seeds.py — writes the tiny EXR seeds of the EXR fuzz target (not
committed: fuzz/ci.sh generates them into its temporary corpus).

Each file is a few hundred bytes, built here byte by byte from the OpenEXR
file layout (magic, version, header attributes, offset table, scan-line
chunks) so that the seeds need no image library and can be regenerated:
    python3 fuzz/make_exr_seeds.py DIR
"""
import struct
import sys
import zlib
from pathlib import Path

NONE, ZIPS, ZIP = 0, 2, 3          # compression codes
HALF, FLOAT = 1, 2                  # pixel types
LINES = {NONE: 1, ZIPS: 1, ZIP: 16}  # scan lines per chunk


def attr(name, type_, value):
    return name.encode() + b"\0" + type_.encode() + b"\0" + struct.pack("<i", len(value)) + value


def half_bits(x):
    return struct.unpack("<H", struct.pack("<e", x))[0]


def zip_block(raw):
    # OpenEXR's ZIP: interleave even and odd bytes, delta-predict, deflate.
    t = raw[0::2] + raw[1::2]
    d = bytearray(t)
    for i in range(len(t) - 1, 0, -1):
        d[i] = (t[i] - t[i - 1] + 128 + 256) & 0xFF
    packed = zlib.compress(bytes(d))
    return packed if len(packed) < len(raw) else raw


def exr(width, height, channels, compression, extra=b""):
    """channels: {name: (pixel type, function(x, y) -> float)}"""
    names = sorted(channels)
    chlist = b"".join(n.encode() + b"\0" + struct.pack("<iB3xii", channels[n][0], 0, 1, 1) for n in names) + b"\0"
    box = struct.pack("<4i", 0, 0, width - 1, height - 1)
    header = (attr("channels", "chlist", chlist) + attr("compression", "compression", bytes([compression])) +
              attr("dataWindow", "box2i", box) + attr("displayWindow", "box2i", box) +
              attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1)) +
              attr("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0)) +
              attr("screenWindowWidth", "float", struct.pack("<f", 1)) + extra + b"\0")
    chunks = []
    step = LINES[compression]
    for y0 in range(0, height, step):
        raw = b""
        for y in range(y0, min(y0 + step, height)):
            for n in names:
                kind, f = channels[n]
                for x in range(width):
                    raw += struct.pack("<H", half_bits(f(x, y))) if kind == HALF else struct.pack("<f", f(x, y))
        data = raw if compression == NONE else zip_block(raw)
        chunks.append(struct.pack("<ii", y0, len(data)) + data)
    start = 8 + len(header) + 8 * len(chunks)
    offsets, pos = [], start
    for c in chunks:
        offsets.append(pos)
        pos += len(c)
    return (b"\x76\x2f\x31\x01" + struct.pack("<i", 2) + header + b"".join(struct.pack("<Q", o) for o in offsets) +
            b"".join(chunks))


def rgb(kind):
    return {"R": (kind, lambda x, y: 0.25 * x), "G": (kind, lambda x, y: 0.5 * y), "B": (kind, lambda x, y: 1.0)}


def main(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    depth = dict(rgb(FLOAT), Z=(FLOAT, lambda x, y: 3.0 + x))
    note = attr("kdar.scene", "string", b"seed.pbrt")
    files = {
        "float_none_2x2.exr": exr(2, 2, rgb(FLOAT), NONE),
        "half_zips_3x2.exr": exr(3, 2, rgb(HALF), ZIPS),
        "aov_zip_4x3.exr": exr(4, 3, depth, ZIP, note),
    }
    for name, data in files.items():
        (out / name).write_bytes(data)
        print(f"{out / name}: {len(data)} bytes")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: make_exr_seeds.py DIR")
    main(sys.argv[1])
