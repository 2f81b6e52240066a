#!/usr/bin/env python3
"""make_detailed_mesh.py — writes scenes/geometry/blob.ply, the detailed
procedural mesh of scenes/detailed_dof.pbrt (the stand-in for the paper's
dragon, Fig. 6): an icosphere subdivided 5 times (20480 triangles, 10242
vertices) displaced by smooth lobes and thin sharp ridges, so that depth of
field has both large shapes and small sharp features to blur. Binary
little-endian PLY, about 390 KB. Standard library only; deterministic.

    python3 tools/make_detailed_mesh.py [OUT]   (default: scenes/geometry/blob.ply)
"""
import math
import os
import struct
import sys


def icosphere(levels):
    t = (1.0 + math.sqrt(5.0)) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [normalize(v) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        mid = {}
        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                va, vb = verts[a], verts[b]
                verts.append(normalize(((va[0] + vb[0]) / 2, (va[1] + vb[1]) / 2, (va[2] + vb[2]) / 2)))
                mid[key] = len(verts) - 1
            return mid[key]
        out = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            out += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = out
    return verts, faces


def normalize(v):
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


def radius(v):
    x, y, z = v
    lobes = 0.18 * math.sin(3.0 * x + 1.0) * math.sin(2.0 * y + 0.5) * math.sin(2.5 * z)
    ridges = 0.06 * abs(math.sin(17.0 * (x + 0.3 * y))) ** 8  # thin sharp crests
    return 1.0 + lobes + ridges


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "scenes", "geometry", "blob.ply")
    verts, faces = icosphere(5)
    header = ("ply\nformat binary_little_endian 1.0\n"
              "comment kdar tools/make_detailed_mesh.py: displaced icosphere, 5 subdivisions\n"
              f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
              f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    with open(out, "wb") as f:
        f.write(header.encode("ascii"))
        for v in verts:
            r = radius(v)
            f.write(struct.pack("<3f", v[0] * r, v[1] * r, v[2] * r))
        for a, b, c in faces:
            f.write(struct.pack("<B3i", 3, a, b, c))
    print(f"{out}: {len(verts)} vertices, {len(faces)} triangles")


if __name__ == "__main__":
    main()
