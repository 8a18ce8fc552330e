"""A small GLB writer for the oracle's test cases (make_cases.py): meshes
with any of POSITION, NORMAL, TANGENT, TEXCOORD_n, COLOR_0 (float or
normalized u8 / u16), u32 indices, materials given as glTF JSON, embedded
images, samplers and textures. Written for the oracle; shares nothing with
glint's writer."""

import json
import struct

import numpy as np

FLOAT, U8, U16, U32 = 5126, 5121, 5123, 5125
TYPE_OF = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}


class Glb:
    def __init__(self):
        self.doc = {"asset": {"version": "2.0", "generator": "glint tools/gl-oracle/make_cases.py"}, "buffers": [{}]}
        self.bin = bytearray()
        self.used = set()

    def _list(self, key, item):
        self.doc.setdefault(key, []).append(item)
        return len(self.doc[key]) - 1

    def view(self, data, target=None):
        offset = len(self.bin)
        self.bin += data
        self.bin += b"\0" * (-len(self.bin) % 4)
        v = {"buffer": 0, "byteOffset": offset, "byteLength": len(data)}
        if target:
            v["target"] = target
        return self._list("bufferViews", v)

    def accessor(self, values, component=FLOAT, normalized=False, target=34962):
        a = np.asarray(values)
        if a.ndim == 1:
            a = a[:, None]
        n = a.shape[1]
        if component == FLOAT:
            raw = a.astype("<f4")
        elif component == U8:
            raw = a.astype("<u1")
        elif component == U16:
            raw = a.astype("<u2")
        else:
            raw = a.astype("<u4")
        if component in (U8, U16) and n * raw.itemsize % 4:
            # vertex attributes: each element aligned to 4 bytes (glTF rule)
            stride = (n * raw.itemsize + 3) // 4 * 4
            buf = np.zeros((len(a), stride), dtype=np.uint8)
            buf[:, : n * raw.itemsize] = raw.view(np.uint8).reshape(len(a), -1)
            view = self.view(buf.tobytes(), target)
            self.doc["bufferViews"][view]["byteStride"] = stride
        else:
            view = self.view(raw.tobytes(), target)
        acc = {"bufferView": view, "componentType": component, "count": len(a), "type": TYPE_OF[n]}
        if normalized:
            acc["normalized"] = True
        if component == FLOAT and n == 3 and target == 34962:
            acc["min"] = [float(x) for x in a.min(axis=0)]
            acc["max"] = [float(x) for x in a.max(axis=0)]
        return self._list("accessors", acc)

    def image(self, png_bytes, mime="image/png"):
        return self._list("images", {"bufferView": self.view(png_bytes), "mimeType": mime})

    def image_uri(self, uri):
        return self._list("images", {"uri": uri})

    def sampler(self, wrap_s=10497, wrap_t=10497, mag=None):
        s = {"wrapS": wrap_s, "wrapT": wrap_t}
        if mag is not None:
            s["magFilter"] = mag
        return self._list("samplers", s)

    def texture(self, image, sampler=None, webp_image=None):
        t = {"source": image}
        if sampler is not None:
            t["sampler"] = sampler
        if webp_image is not None:
            t["extensions"] = {"EXT_texture_webp": {"source": webp_image}}
            self.used.add("EXT_texture_webp")
        return self._list("textures", t)

    def material(self, m):
        for e in m.get("extensions", {}):
            self.used.add(e)
        for info in _texture_infos(m):
            for e in info.get("extensions", {}):
                self.used.add(e)
        return self._list("materials", m)

    def mesh(self, primitives, matrix=None):
        """primitives: dicts with positions, triangles and optional normals,
        tangents, uv{k: array}, colors (array, component, normalized), material."""
        prims = []
        for p in primitives:
            attrs = {"POSITION": self.accessor(p["positions"])}
            if p.get("normals") is not None:
                attrs["NORMAL"] = self.accessor(p["normals"])
            if p.get("tangents") is not None:
                attrs["TANGENT"] = self.accessor(p["tangents"])
            for k, uv in sorted(p.get("uv", {}).items()):
                attrs[f"TEXCOORD_{k}"] = self.accessor(uv)
            if p.get("colors") is not None:
                values, component, normalized = p["colors"]
                attrs["COLOR_0"] = self.accessor(values, component, normalized)
            prim = {"attributes": attrs, "indices": self.accessor(np.asarray(p["triangles"]).reshape(-1), U32, target=34963)}
            if p.get("material") is not None:
                prim["material"] = p["material"]
            prims.append(prim)
        mesh = self._list("meshes", {"primitives": prims})
        node = {"mesh": mesh}
        if matrix is not None:
            node["matrix"] = [float(x) for x in np.asarray(matrix, dtype=np.float64).T.reshape(-1)]
        n = self._list("nodes", node)
        self.doc.setdefault("scenes", [{"nodes": []}])[0]["nodes"].append(n)
        self.doc["scene"] = 0
        return n

    def write(self, path):
        self.doc["buffers"][0]["byteLength"] = len(self.bin)
        if self.used:
            self.doc["extensionsUsed"] = sorted(self.used)
        js = json.dumps(self.doc, separators=(",", ":")).encode()
        js += b" " * (-len(js) % 4)
        body = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(self.bin), b"BIN\0") + bytes(self.bin)
        with open(path, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


def _texture_infos(m):
    pbr = m.get("pbrMetallicRoughness", {})
    out = [pbr.get(k) for k in ("baseColorTexture", "metallicRoughnessTexture")]
    out += [m.get(k) for k in ("normalTexture", "occlusionTexture", "emissiveTexture")]
    for e in m.get("extensions", {}).values():
        out += [v for k, v in e.items() if k.endswith("Texture")]
    return [i for i in out if i]


# --------------------------------------------------------------------------
# Geometry

def plane(half=1.0, uv_min=(0.0, 0.0), uv_max=(1.0, 1.0), n=1, uv1=None):
    """A square in z = 0 facing +z, (n+1)² vertices; u grows along +x from
    uv_min[0], v along −y from uv_min[1] (the image's top row at the top);
    TANGENT (1, 0, 0, 1). uv1: a second set, (min, max) the same way."""
    xs = np.linspace(-half, half, n + 1)
    ys = np.linspace(half, -half, n + 1)
    P, U, U1 = [], [], []
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            P.append((x, y, 0.0))
            s, t = i / n, j / n
            U.append((uv_min[0] + s * (uv_max[0] - uv_min[0]), uv_min[1] + t * (uv_max[1] - uv_min[1])))
            if uv1:
                (a, b), (c, d) = uv1
                U1.append((a + s * (c - a), b + t * (d - b)))
    tris = []
    for j in range(n):
        for i in range(n):
            k = j * (n + 1) + i
            tris += [(k, k + n + 1, k + 1), (k + 1, k + n + 1, k + n + 2)]
    m = len(P)
    out = {
        "positions": np.array(P),
        "normals": np.tile([0.0, 0.0, 1.0], (m, 1)),
        "tangents": np.tile([1.0, 0.0, 0.0, 1.0], (m, 1)),
        "uv": {0: np.array(U)},
        "triangles": np.array(tris),
    }
    if uv1:
        out["uv"][1] = np.array(U1)
    return out


def uv_sphere(radius=1.0, segments=24, rings=12):
    """Latitude-longitude sphere: u = longitude / 2π, v = polar angle / π
    (v down from the north pole); tangents along growing u, w = 1."""
    P, N, U, T = [], [], [], []
    for j in range(rings + 1):
        th = np.pi * j / rings
        for i in range(segments + 1):
            ph = 2 * np.pi * i / segments
            n = np.array([np.sin(th) * np.sin(ph), np.cos(th), np.sin(th) * np.cos(ph)])
            P.append(radius * n)
            N.append(n)
            U.append((i / segments, j / rings))
            T.append((np.cos(ph), 0.0, -np.sin(ph), 1.0))
    tris = []
    for j in range(rings):
        for i in range(segments):
            a = j * (segments + 1) + i
            b = a + segments + 1
            if j != 0:
                tris.append((a, b, a + 1))
            if j != rings - 1:
                tris.append((a + 1, b, b + 1))
    return {"positions": np.array(P), "normals": np.array(N), "tangents": np.array(T), "uv": {0: np.array(U)}, "triangles": np.array(tris)}
