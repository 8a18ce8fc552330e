"""A small glTF 2.0 reader, written for the oracle: TRIANGLES primitives,
their attributes (POSITION, NORMAL, TANGENT, TEXCOORD_n, COLOR_0), node
matrices and T·R·S, and the materials of textures.md (textures, samplers,
KHR_texture_transform, KHR_materials_emissive_strength, _ior, _specular,
EXT_texture_webp). Everything else that changes pixels is refused by name."""

import base64
import json
import math
import os
import struct

import numpy as np

from . import OracleError

COMPONENTS = {
    5120: ("<i1", 1, 127.0),
    5121: ("<u1", 1, 255.0),
    5122: ("<i2", 2, 32767.0),
    5123: ("<u2", 2, 65535.0),
    5125: ("<u4", 4, None),
    5126: ("<f4", 4, None),
}
TYPES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
MATERIAL_EXTENSIONS = {"KHR_materials_emissive_strength", "KHR_materials_ior", "KHR_materials_specular"}
SUPPORTED_REQUIRED = MATERIAL_EXTENSIONS | {"KHR_texture_transform", "EXT_texture_webp"}
MAX_TEXCOORD_SETS = 4


def read_file_bytes(path, what):
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise OracleError(f"{what}: cannot read {path}: {e.strerror}")


class Gltf:
    def __init__(self, path):
        self.path = path
        data = read_file_bytes(path, path)
        bin_chunk = None
        if data[:4] == b"glTF":
            if len(data) < 20:
                raise OracleError(f"{path}: GLB header: file too short")
            _, version, _ = struct.unpack_from("<4sII", data, 0)
            if version != 2:
                raise OracleError(f"{path}: GLB header: version {version}, expected 2")
            at, chunks = 12, []
            while at + 8 <= len(data):
                length, kind = struct.unpack_from("<I4s", data, at)
                chunks.append((kind, data[at + 8 : at + 8 + length]))
                at += 8 + length
            if not chunks or chunks[0][0] != b"JSON":
                raise OracleError(f"{path}: GLB: the first chunk is not JSON")
            doc = json.loads(chunks[0][1])
            bins = [c for k, c in chunks[1:] if k == b"BIN\0"]
            bin_chunk = bins[0] if bins else None
        else:
            try:
                doc = json.loads(data)
            except ValueError as e:
                raise OracleError(f"{path}: not a GLB file nor glTF JSON: {e}")
        self.doc = doc
        for ext in doc.get("extensionsRequired", []):
            if ext not in SUPPORTED_REQUIRED:
                raise OracleError(f"{path}: extensionsRequired: {ext} is not supported by the oracle")
        self.buffers = []
        for i, b in enumerate(doc.get("buffers", [])):
            uri = b.get("uri")
            if uri is None:
                if bin_chunk is None:
                    raise OracleError(f"{path}: buffers[{i}]: no uri and no BIN chunk")
                self.buffers.append(bin_chunk)
            else:
                self.buffers.append(self.uri_bytes(uri, f"{path}: buffers[{i}]"))

    def uri_bytes(self, uri, what):
        if uri.startswith("data:"):
            return base64.b64decode(uri.split(",", 1)[1])
        from urllib.parse import unquote

        return read_file_bytes(os.path.join(os.path.dirname(self.path), unquote(uri)), what)

    def view_bytes(self, i, what):
        v = self.doc["bufferViews"][i]
        buf = self.buffers[v["buffer"]]
        start, length = v.get("byteOffset", 0), v["byteLength"]
        if start + length > len(buf):
            raise OracleError(f"{self.path}: {what}: bufferViews[{i}] runs past its buffer")
        return buf[start : start + length]

    def accessor(self, i, allowed_types, allowed_components, what):
        """Values as float64 (normalized integers scaled as glTF says) or,
        for indices, int64."""
        doc = self.doc
        if not isinstance(i, int) or not 0 <= i < len(doc.get("accessors", [])):
            raise OracleError(f"{self.path}: {what}: accessor {i!r} does not exist")
        a = doc["accessors"][i]
        item = f"accessors[{i}] ({what})"
        if "sparse" in a:
            raise OracleError(f"{self.path}: {item}: sparse accessors are not supported by the oracle")
        ncomp = TYPES.get(a.get("type"))
        ct = a.get("componentType")
        if ncomp not in allowed_types or ct not in allowed_components:
            raise OracleError(f"{self.path}: {item}: type {a.get('type')} / componentType {ct} not supported for this attribute")
        dtype, size, scale = COMPONENTS[ct]
        count = a["count"]
        if "bufferView" not in a:
            out = np.zeros((count, ncomp))
        else:
            v = doc["bufferViews"][a["bufferView"]]
            buf = self.buffers[v["buffer"]]
            start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
            stride = v.get("byteStride", size * ncomp)
            end = start + (stride * (count - 1) + size * ncomp if count else 0)
            if end > len(buf) or end > v.get("byteOffset", 0) + v["byteLength"]:
                raise OracleError(f"{self.path}: {item}: runs past its buffer view")
            rows = np.lib.stride_tricks.as_strided(
                np.frombuffer(buf, dtype=np.uint8, count=len(buf) - start, offset=start),
                shape=(count, size * ncomp),
                strides=(stride, 1),
            )
            raw = np.ascontiguousarray(rows).view(dtype).reshape(count, ncomp)
            if what == "indices":
                return raw[:, 0].astype(np.int64)
            out = raw.astype(np.float64)
            if a.get("normalized") and scale is not None:
                out = out / scale
                if dtype[1] == "i":
                    out = np.maximum(out, -1.0)
            elif scale is not None and what != "indices":
                raise OracleError(f"{self.path}: {item}: integer components must be normalized here")
        if not np.all(np.isfinite(out)):
            raise OracleError(f"{self.path}: {item}: non-finite values")
        return out

    # -- materials ---------------------------------------------------------

    def image_ref(self, index, what):
        doc = self.doc
        textures = doc.get("textures", [])
        if not isinstance(index, int) or not 0 <= index < len(textures):
            raise OracleError(f"{self.path}: {what}.index: texture {index!r} does not exist")
        t = textures[index]
        exts = t.get("extensions", {})
        if "KHR_texture_basisu" in exts:
            raise OracleError(f"{self.path}: textures[{index}]: KHR_texture_basisu (KTX2/Basis) is not supported by the oracle")
        source = exts.get("EXT_texture_webp", {}).get("source", t.get("source"))
        images = doc.get("images", [])
        if not isinstance(source, int) or not 0 <= source < len(images):
            raise OracleError(f"{self.path}: textures[{index}].source: image {source!r} does not exist")
        img = images[source]
        item = f"{self.path}: images[{source}]"

        def load():
            if "bufferView" in img:
                return self.view_bytes(img["bufferView"], f"images[{source}]")
            if "uri" in img:
                return self.uri_bytes(img["uri"], item)
            raise OracleError(f"{item}: neither bufferView nor uri")

        sampler = {}
        if "sampler" in t:
            samplers = doc.get("samplers", [])
            if not 0 <= t["sampler"] < len(samplers):
                raise OracleError(f"{self.path}: textures[{index}].sampler: {t['sampler']} does not exist")
            sampler = samplers[t["sampler"]]
        wrap = (sampler.get("wrapS", 10497), sampler.get("wrapT", 10497))
        for w in wrap:
            if w not in (10497, 33071, 33648):
                raise OracleError(f"{self.path}: samplers: wrap mode {w} is not REPEAT, CLAMP_TO_EDGE or MIRRORED_REPEAT")
        return {"image": ("gltf", self.path, source), "load": load, "what": item, "wrap": wrap, "nearest": sampler.get("magFilter") == 9728}

    def texture(self, info, srgb, what):
        if info is None:
            return None
        ref = self.image_ref(info.get("index"), what)
        ref["srgb"] = srgb
        ref["set"] = info.get("texCoord", 0)
        ref["transform"] = None
        exts = info.get("extensions", {})
        for e in exts:
            if e != "KHR_texture_transform":
                raise OracleError(f"{self.path}: {what}.extensions.{e}: not supported by the oracle")
        tt = exts.get("KHR_texture_transform")
        if tt is not None:
            sx, sy = tt.get("scale", [1.0, 1.0])
            ox, oy = tt.get("offset", [0.0, 0.0])
            r = tt.get("rotation", 0.0)
            # textures.md, written out: u' = sx·cos(r)·u + sy·sin(r)·v + ox,
            # v' = −sx·sin(r)·u + sy·cos(r)·v + oy
            ref["transform"] = (
                (sx * math.cos(r), sy * math.sin(r), ox),
                (-sx * math.sin(r), sy * math.cos(r), oy),
            )
            ref["set"] = tt.get("texCoord", ref["set"])
        if not isinstance(ref["set"], int) or not 0 <= ref["set"] < MAX_TEXCOORD_SETS:
            raise OracleError(f"{self.path}: {what}.texCoord: set {ref['set']!r} is not supported (0..{MAX_TEXCOORD_SETS - 1})")
        return ref

    def material(self, i):
        if i is None:
            return None
        m = self.doc["materials"][i]
        item = f"materials[{i}]"
        exts = m.get("extensions", {})
        for e in exts:
            if e not in MATERIAL_EXTENSIONS:
                raise OracleError(f"{self.path}: {item}.extensions.{e}: not supported by the oracle")
        pbr = m.get("pbrMetallicRoughness", {})
        tex = {
            "base": self.texture(pbr.get("baseColorTexture"), True, f"{item}.pbrMetallicRoughness.baseColorTexture"),
            "mr": self.texture(pbr.get("metallicRoughnessTexture"), False, f"{item}.pbrMetallicRoughness.metallicRoughnessTexture"),
            "normal": self.texture(m.get("normalTexture"), False, f"{item}.normalTexture"),
            "occlusion": self.texture(m.get("occlusionTexture"), False, f"{item}.occlusionTexture"),
            "emissive": self.texture(m.get("emissiveTexture"), True, f"{item}.emissiveTexture"),
        }
        out = {
            "kind": "gltf",
            "name": f"{self.path}: {item}",
            "base_color": np.array(pbr.get("baseColorFactor", [1.0, 1.0, 1.0, 1.0]), dtype=np.float64),
            "metallic": float(pbr.get("metallicFactor", 1.0)),
            "roughness": float(pbr.get("roughnessFactor", 1.0)),
            "occlusion_strength": float((m.get("occlusionTexture") or {}).get("strength", 1.0)),
            "normal_scale": float((m.get("normalTexture") or {}).get("scale", 1.0)),
            "emissive": np.array(m.get("emissiveFactor", [0.0, 0.0, 0.0]), dtype=np.float64),
            "emissive_strength": float(exts.get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)),
            "f0": 0.04,
            "specular": None,
            "double_sided": bool(m.get("doubleSided", False)),
        }
        if "KHR_materials_ior" in exts:
            ior = float(exts["KHR_materials_ior"].get("ior", 1.5))
            out["f0"] = ((ior - 1.0) / (ior + 1.0)) ** 2
        if "KHR_materials_specular" in exts:
            s = exts["KHR_materials_specular"]
            out["specular"] = {
                "factor": float(s.get("specularFactor", 1.0)),
                "color_factor": np.array(s.get("specularColorFactor", [1.0, 1.0, 1.0]), dtype=np.float64),
            }
            tex["specular"] = self.texture(s.get("specularTexture"), False, f"{item}.extensions.KHR_materials_specular.specularTexture")
            tex["specular_color"] = self.texture(
                s.get("specularColorTexture"), True, f"{item}.extensions.KHR_materials_specular.specularColorTexture"
            )
        out["textures"] = {k: v for k, v in tex.items() if v}
        mode = m.get("alphaMode", "OPAQUE")
        if mode not in ("OPAQUE", "MASK", "BLEND"):
            raise OracleError(f"{self.path}: {item}.alphaMode: {mode!r}")
        out["alpha_mode"] = mode
        out["alpha_cutoff"] = float(m.get("alphaCutoff", 0.5)) if mode == "MASK" else (0.5 if mode == "BLEND" else None)
        extras = m.get("extras", {})
        out["extras"] = {}
        if isinstance(extras, dict):
            for k in ("ka", "kd", "ks"):
                if k in extras:
                    v = extras[k]
                    if not (isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) for x in v)):
                        raise OracleError(f"{self.path}: {item}.extras.{k}: expected 3 numbers")
                    out["extras"][k] = np.array(v, dtype=np.float64)
            if "shininess" in extras:
                out["extras"]["shininess"] = float(extras["shininess"])
        return out

    # -- the scene -----------------------------------------------------------

    def local(self, n):
        node = self.doc["nodes"][n]
        if "matrix" in node:
            return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T
        t = np.eye(4)
        t[:3, 3] = node.get("translation", [0, 0, 0])
        x, y, z, w = node.get("rotation", [0, 0, 0, 1])
        r = np.eye(4)
        r[:3, :3] = [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
        s = np.diag(list(node.get("scale", [1, 1, 1])) + [1.0])
        return t @ r @ s

    def primitive(self, mesh_index, p, prim, world):
        item = f"meshes[{mesh_index}].primitives[{p}]"
        if prim.get("mode", 4) != 4:
            raise OracleError(f"{self.path}: {item}: only TRIANGLES is supported by the oracle")
        if prim.get("extensions"):
            raise OracleError(f"{self.path}: {item}.extensions.{next(iter(prim['extensions']))}: not supported by the oracle")
        attrs = prim["attributes"]
        if "POSITION" not in attrs:
            raise OracleError(f"{self.path}: {item}: no POSITION")
        pos = self.accessor(attrs["POSITION"], {3}, {5126}, f"{item}.POSITION")
        n = len(pos)

        def attr(name, types, comps):
            if name not in attrs:
                return None
            v = self.accessor(attrs[name], types, comps, f"{item}.{name}")
            if len(v) != n:
                raise OracleError(f"{self.path}: {item}.{name}: {len(v)} values for {n} positions")
            return v

        nrm = attr("NORMAL", {3}, {5126})
        tangent = attr("TANGENT", {4}, {5126})
        uvs = {}
        for k in range(MAX_TEXCOORD_SETS):
            uv = attr(f"TEXCOORD_{k}", {2}, {5126, 5121, 5123})
            if uv is not None:
                uvs[k] = uv
        color = attr("COLOR_0", {3, 4}, {5126, 5121, 5123})
        if color is not None and color.shape[1] == 3:
            color = np.concatenate([color, np.ones((n, 1))], axis=1)
        if "indices" in prim:
            idx = self.accessor(prim["indices"], {1}, {5121, 5123, 5125}, "indices")
            if len(idx) and (idx.min() < 0 or idx.max() >= n):
                raise OracleError(f"{self.path}: {item}.indices: an index is out of range ({n} vertices)")
        else:
            idx = np.arange(n, dtype=np.int64)
        tris = idx[: len(idx) // 3 * 3].reshape(-1, 3)
        mat = self.material(prim.get("material"))
        if mat:
            for key, ref in mat["textures"].items():
                if ref["set"] not in uvs:
                    raise OracleError(f"{self.path}: {item}: the material's {key} texture reads TEXCOORD_{ref['set']}, which the primitive has not")
        return {
            "where": f"{self.path}: {item}",
            "positions": pos,
            "normals": nrm,
            "tangents": tangent,
            "uvs": uvs,
            "colors": color,
            "triangles": tris,
            "node": world,
            "material": mat,
        }

    def primitives(self):
        doc = self.doc
        nodes = doc.get("nodes", [])
        scenes = doc.get("scenes", [])
        if scenes:
            roots = scenes[doc.get("scene", 0)].get("nodes", [])
        else:
            children = {c for n in nodes for c in n.get("children", [])}
            roots = [i for i in range(len(nodes)) if i not in children]
        out = []
        stack = [(n, np.eye(4)) for n in reversed(roots)]
        while stack:
            n, parent = stack.pop()
            world = parent @ self.local(n)
            node = nodes[n]
            if "mesh" in node:
                for p, prim in enumerate(doc["meshes"][node["mesh"]]["primitives"]):
                    out.append(self.primitive(node["mesh"], p, prim, world))
            stack.extend((c, world) for c in reversed(node.get("children", [])))
        return out


def read_gltf(path):
    return Gltf(path).primitives()


def derived_normals(pos, tris):
    """The contract's missing normals: the sum of the unnormalized face cross
    products around each vertex index, normalized."""
    p0, p1, p2 = pos[tris[:, 0]], pos[tris[:, 1]], pos[tris[:, 2]]
    face = np.cross(p1 - p0, p2 - p0)
    acc = np.zeros_like(pos)
    for k in range(3):
        np.add.at(acc, tris[:, k], face)
    n = np.linalg.norm(acc, axis=1, keepdims=True)
    return np.where(n > 0, acc / np.where(n > 0, n, 1), 0.0)
