#!/usr/bin/env python3
"""Writes parts.glb: a small glTF model with several meshes, primitives and
nodes, for the compressed-geometry tests (its Draco, meshopt and quantized
versions are made from it by make.sh).

- meshes[0] "body" has two primitives: a box (24 vertices, NORMAL and
  TEXCOORD_0, UNSIGNED_SHORT indices, material 0) and a UV sphere resting on it (NORMAL,
  TEXCOORD_0, TANGENT, COLOR_0, UNSIGNED_INT indices, material 1);
- meshes[1] "ring" is a torus (NORMAL, UNSIGNED_SHORT indices, no material),
  instanced by two nodes;
- the nodes nest: a root with translation and rotation, a child with a
  non-uniform scale, a grandchild with a matrix.
Deterministic: the same bytes on every run. Standard library only.
"""
import json
import math
import struct
import sys


def box():
    pos, nrm, uv, idx = [], [], [], []
    faces = [((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 1, 0)), ((0, 1, 0), (0, 0, 1)),
             ((0, -1, 0), (0, 0, 1)), ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (1, 0, 0))]
    for n, u in faces:
        v = (n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0])
        base = len(pos)
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(tuple(0.5 * (n[k] + a * u[k] + b * v[k]) for k in range(3)))
            nrm.append(n)
            uv.append(((a + 1) / 2, (b + 1) / 2))
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, uv, idx


def sphere(seg=16, rings=10, r=0.45, lift=0.95):
    pos, nrm, uv, tan, col, idx = [], [], [], [], [], []
    for j in range(rings + 1):
        th = math.pi * j / rings
        for i in range(seg + 1):
            ph = 2 * math.pi * i / seg
            n = (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
            pos.append((r * n[0], lift + r * n[1], r * n[2]))
            nrm.append(n)
            uv.append((i / seg, j / rings))
            tan.append((-math.sin(ph), 0.0, -math.cos(ph), 1.0))
            col.append((0.5 + 0.5 * n[0], 0.5 + 0.5 * n[1], 0.5 + 0.5 * n[2], 1.0))
    for j in range(rings):
        for i in range(seg):
            a = j * (seg + 1) + i
            b = a + seg + 1
            # No zero-area triangles at the poles (encoders drop them).
            if j > 0:
                idx += [a, b, a + 1]
            if j < rings - 1:
                idx += [a + 1, b, b + 1]
    return pos, nrm, uv, tan, col, idx


def torus(seg=24, sides=8, R=0.7, r=0.2):
    pos, nrm, idx = [], [], []
    for i in range(seg):
        u = 2 * math.pi * i / seg
        for j in range(sides):
            v = 2 * math.pi * j / sides
            n = (math.cos(v) * math.cos(u), math.sin(v), -math.cos(v) * math.sin(u))
            c = (R * math.cos(u), 0.0, -R * math.sin(u))
            pos.append(tuple(c[k] + r * n[k] for k in range(3)))
            nrm.append(n)
    for i in range(seg):
        for j in range(sides):
            a = i * sides + j
            b = ((i + 1) % seg) * sides + j
            c = ((i + 1) % seg) * sides + (j + 1) % sides
            d = i * sides + (j + 1) % sides
            idx += [a, b, c, a, c, d]
    return pos, nrm, idx


class Writer:
    def __init__(self):
        self.bin = bytearray()
        self.views, self.accessors = [], []

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.views.append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data), "target": target})
        self.bin += data
        return len(self.views) - 1

    def floats(self, rows, kind, bounds=False):
        data = b"".join(struct.pack("<%df" % len(r), *r) for r in rows)
        a = {"bufferView": self._view(data, 34962), "componentType": 5126, "count": len(rows), "type": kind}
        if bounds:
            a["min"] = [min(r[k] for r in rows) for k in range(len(rows[0]))]
            a["max"] = [max(r[k] for r in rows) for k in range(len(rows[0]))]
        self.accessors.append(a)
        return len(self.accessors) - 1

    def indices(self, idx, fmt, component):
        data = struct.pack("<%d%s" % (len(idx), fmt), *idx)
        self.accessors.append({"bufferView": self._view(data, 34963), "componentType": component,
                               "count": len(idx), "type": "SCALAR"})
        return len(self.accessors) - 1


def main(out):
    w = Writer()
    bp, bn, bu, bi = box()
    sp, sn, su, st, sc, si = sphere()
    tp, tn, ti = torus()
    box_prim = {"attributes": {"POSITION": w.floats(bp, "VEC3", True), "NORMAL": w.floats(bn, "VEC3"),
                               "TEXCOORD_0": w.floats(bu, "VEC2")},
                "indices": w.indices(bi, "H", 5123), "material": 0}
    sphere_prim = {"attributes": {"POSITION": w.floats(sp, "VEC3", True), "NORMAL": w.floats(sn, "VEC3"),
                                  "TEXCOORD_0": w.floats(su, "VEC2"), "TANGENT": w.floats(st, "VEC4"),
                                  "COLOR_0": w.floats(sc, "VEC4")},
                   "indices": w.indices(si, "I", 5125), "material": 1}
    ring_prim = {"attributes": {"POSITION": w.floats(tp, "VEC3", True), "NORMAL": w.floats(tn, "VEC3")},
                 "indices": w.indices(ti, "H", 5123)}
    q = math.sin(math.radians(15)), math.cos(math.radians(15))
    doc = {
        "asset": {"version": "2.0", "generator": "glint tests/data/compressed/make_parts.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 3]}],
        "nodes": [
            {"name": "root", "translation": [0.2, -0.1, 0.0], "rotation": [0.0, q[0], 0.0, q[1]], "children": [1]},
            {"name": "body", "mesh": 0, "scale": [1.0, 1.5, 0.8], "children": [2]},
            {"name": "ring-a", "mesh": 1,
             "matrix": [1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0.9, 0, 1]},
            {"name": "ring-b", "mesh": 1, "translation": [1.4, 0.0, 0.3], "scale": [0.8, 0.8, 0.8]},
        ],
        "meshes": [{"name": "body", "primitives": [box_prim, sphere_prim]},
                   {"name": "ring", "primitives": [ring_prim]}],
        "materials": [
            {"name": "blue", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.9, 1.0],
                                                       "metallicFactor": 0.0, "roughnessFactor": 0.5}},
            {"name": "orange", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.5, 0.1, 1.0],
                                                         "metallicFactor": 0.0, "roughnessFactor": 0.3}},
        ],
        "accessors": w.accessors,
        "bufferViews": w.views,
        "buffers": [{"byteLength": len(w.bin)}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    while len(w.bin) % 4:
        w.bin.append(0)
    total = 12 + 8 + len(js) + 8 + len(w.bin)
    with open(out, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(w.bin), b"BIN\0") + bytes(w.bin))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "parts.glb")
