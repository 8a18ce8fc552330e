#!/usr/bin/env python3
"""An independent OpenGL implementation of glint's shading contract.

It renders a scene written with the scene format's keys only
(shared/spec/scene-format.md; meshes as .glb / .gltf files) with real
OpenGL: moderngl on a headless EGL context (Mesa's llvmpipe on a machine
without a GPU), a float32 RGBA colour target, a 24-bit depth buffer, no
MSAA, and GLSL shaders written from the contract's text
(shared/spec/shading-contract.md). It shares no code with glint: the scene
file is read with Python's tomllib, the glTF file with the small reader
below, and the lighting is GLSL.

Commands:
  oracle.py probe
      prints the GL renderer; exits 1 when no GL context can be made.
  oracle.py render SCENE.toml -o REF.exr [--shading M] [--width W] [--height H]
      writes the linear float image (R, G, B) and the triangle each pixel
      shows (TriangleID, u32, 4294967295 for none) as an EXR that
      `glint compare` reads too.
  oracle.py compare GLINT.exr REF.exr [--tolerance 1e-3] [--max-differing 0.01]
      the contract's comparison: prints the figures, exits 1 when it fails.
  oracle.py check SCENE.toml --shading M --against GLINT.exr [...] [--json]
      renders, then compares with each glint image.
  oracle.py batch MANIFEST.json
      many checks in one process (one GL context): the manifest is a list of
      {"scene", "shading", "width", "height", "against": [paths],
      "save": optional path}; prints one JSON object per check on stdout.

Triangle ids: meshes in scene order (objects in file order; within a glTF
file, nodes depth first in the scene's order, a mesh's primitives in
order), triangles in index order, counted from 0 over the whole scene.
"""

import argparse
import base64
import json
import math
import os
import struct
import sys
import tomllib

try:
    import numpy as np
except ImportError as _e:  # reported by main() as a missing package
    np, NUMPY_MISSING = None, _e

NO_TRIANGLE = 4294967295
SHADINGS = ("flat", "gouraud", "phong")


class OracleError(Exception):
    """A bad input: the message names the file and the item."""


# --------------------------------------------------------------------------
# The scene file (the spec's keys only, strictly)

SPEC_KEYS = {
    "": {"render", "camera", "ambient", "lights", "materials", "objects"},
    "render": {"width", "height", "shading", "spp", "background", "shadows"},
    "camera": {"position", "target", "up", "fov_y", "near", "far"},
    "ambient": {"intensity"},
    "directional": {"type", "direction", "diffuse", "specular"},
    "point": {"type", "position", "diffuse", "specular"},
    "area": {"type", "center", "edge_u", "edge_v", "diffuse", "specular", "samples"},
    "material": {"ka", "kd", "ks", "shininess"},
    "object": {
        "mesh",
        "material",
        "translation",
        "rotation_axis",
        "rotation_degrees",
        "scale",
    },
}


class Table:
    """A TOML table with the path used in messages."""

    def __init__(self, path, where, table):
        self.path, self.where, self.t = path, where, table

    def err(self, key, message):
        item = f"{self.where}.{key}" if self.where else key
        return OracleError(f"{self.path}: {item}: {message}")

    def only(self, allowed):
        for k in self.t:
            if k not in allowed:
                raise self.err(k, "not a key of the scene format's spec")

    def number(self, key, default, positive=False, integer=False):
        if key not in self.t:
            return default
        v = self.t[key]
        ok = isinstance(v, int) if integer else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok or not math.isfinite(v):
            kind = "an integer" if integer else "a finite number"
            raise self.err(key, f"expected {kind}, found {v!r}")
        if positive and v <= 0:
            raise self.err(key, f"must be greater than 0, found {v!r}")
        return v

    def vec3(self, key, default):
        if key not in self.t:
            return default
        v = self.t[key]
        if (
            not isinstance(v, list)
            or len(v) != 3
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
            or not all(math.isfinite(x) for x in v)
        ):
            raise self.err(key, f"expected an array of 3 finite numbers, found {v!r}")
        return np.array(v, dtype=np.float64)

    def string(self, key, default):
        if key not in self.t:
            return default
        v = self.t[key]
        if not isinstance(v, str):
            raise self.err(key, f"expected a string, found {v!r}")
        return v

    def sub(self, key):
        v = self.t.get(key, {})
        if not isinstance(v, dict):
            raise self.err(key, "expected a table")
        return Table(self.path, f"{self.where}.{key}" if self.where else key, v)


def unit(v, what):
    n = np.linalg.norm(v)
    if n == 0.0:
        raise OracleError(f"{what}: a zero vector has no direction")
    return v / n


def rotation(axis, degrees):
    """Right-handed rotation about a unit axis (Rodrigues)."""
    x, y, z = axis
    a = math.radians(degrees)
    c, s, t = math.cos(a), math.sin(a), 1.0 - math.cos(a)
    return np.array(
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    )


def read_scene(path):
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as e:
        raise OracleError(f"{path}: cannot read: {e.strerror}")
    except tomllib.TOMLDecodeError as e:
        raise OracleError(f"{path}: not TOML: {e}")
    root = Table(path, "", doc)
    root.only(SPEC_KEYS[""])
    scene = {}

    r = root.sub("render")
    r.only(SPEC_KEYS["render"])
    scene["width"] = r.number("width", 640, positive=True, integer=True)
    scene["height"] = r.number("height", 480, positive=True, integer=True)
    scene["shading"] = r.string("shading", "phong")
    if scene["shading"] not in SHADINGS:
        raise r.err("shading", f"expected flat, gouraud or phong, found {scene['shading']!r}")
    scene["background"] = r.vec3("background", np.zeros(3))

    c = root.sub("camera")
    c.only(SPEC_KEYS["camera"])
    cam = {
        "position": c.vec3("position", np.array([0.0, 0.0, 4.0])),
        "target": c.vec3("target", np.zeros(3)),
        "up": c.vec3("up", np.array([0.0, 1.0, 0.0])),
        "fov_y": c.number("fov_y", 45.0, positive=True),
        "near": c.number("near", 0.1, positive=True),
        "far": c.number("far", 100.0, positive=True),
    }
    if cam["far"] <= cam["near"]:
        raise c.err("far", "must be greater than near")
    scene["camera"] = cam

    a = root.sub("ambient")
    a.only(SPEC_KEYS["ambient"])
    scene["ambient"] = a.vec3("intensity", np.zeros(3))

    lights = []
    raw_lights = doc.get("lights", [])
    if not isinstance(raw_lights, list):
        raise root.err("lights", "expected an array of tables")
    for i, raw in enumerate(raw_lights):
        t = Table(path, f"lights[{i}]", raw)
        kind = t.string("type", None)
        if kind not in ("directional", "point", "area"):
            raise t.err("type", f"expected directional, point or area, found {kind!r}")
        t.only(SPEC_KEYS[kind])
        diffuse = t.vec3("diffuse", np.ones(3))
        specular = t.vec3("specular", diffuse)
        light = {"type": kind, "diffuse": diffuse, "specular": specular}
        if kind == "directional":
            light["direction"] = unit(t.vec3("direction", None), f"{path}: lights[{i}].direction")
        elif kind == "point":
            light["position"] = t.vec3("position", None)
        else:
            light["center"] = t.vec3("center", None)
            light["edge_u"] = t.vec3("edge_u", None)
            light["edge_v"] = t.vec3("edge_v", None)
            light["samples"] = t.number("samples", 16, positive=True, integer=True)
        for k, v in light.items():
            if v is None:
                raise t.err(k, "missing")
        lights.append(light)
    scene["lights"] = lights

    materials = {}
    mats = root.sub("materials")
    for name in mats.t:
        t = mats.sub(name)
        t.only(SPEC_KEYS["material"])
        kd = t.vec3("kd", np.full(3, 0.8))
        materials[name] = {
            "ka": t.vec3("ka", kd),
            "kd": kd,
            "ks": t.vec3("ks", np.zeros(3)),
            "shininess": t.number("shininess", 32.0, positive=True),
        }

    objects = []
    raw_objects = doc.get("objects", [])
    if not isinstance(raw_objects, list):
        raise root.err("objects", "expected an array of tables")
    base = os.path.dirname(os.path.abspath(path))
    for i, raw in enumerate(raw_objects):
        t = Table(path, f"objects[{i}]", raw)
        t.only(SPEC_KEYS["object"])
        mesh = t.string("mesh", None)
        if mesh is None:
            raise t.err("mesh", "missing (the spec's objects are glTF meshes)")
        mat_name = t.string("material", None)
        if mat_name is not None and mat_name not in materials:
            raise t.err("material", f"no material named {mat_name!r}")
        translation = t.vec3("translation", np.zeros(3))
        axis = unit(t.vec3("rotation_axis", np.array([0.0, 1.0, 0.0])), f"{path}: objects[{i}].rotation_axis")
        degrees = t.number("rotation_degrees", 0.0)
        scale = t.vec3("scale", np.ones(3))
        m = np.eye(4)
        m[:3, :3] = rotation(axis, degrees) @ np.diag(scale)
        m[:3, 3] = translation
        objects.append(
            {
                "mesh": os.path.join(base, mesh),
                "material": materials[mat_name] if mat_name else None,
                "transform": m,
            }
        )
    scene["objects"] = objects
    return scene


# --------------------------------------------------------------------------
# A minimal glTF 2.0 reader: TRIANGLES primitives, FLOAT VEC3 positions and
# normals, u8/u16/u32 or no indices, node matrices and T·R·S.

COMPONENTS = {5121: ("<u1", 1), 5123: ("<u2", 2), 5125: ("<u4", 4), 5126: ("<f4", 4)}
DEFAULT_MATERIAL = {"ka": [0.8] * 3, "kd": [0.8] * 3, "ks": [0.0] * 3, "shininess": 32.0}  # the spec's defaults


def read_gltf(path):
    """Returns a list of (positions (n,3), normals (n,3) or None,
    triangles (m,3), node matrix (4,4), material dict or None)."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise OracleError(f"{path}: cannot read: {e.strerror}")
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
    if doc.get("extensionsRequired"):
        raise OracleError(f"{path}: extensionsRequired: {doc['extensionsRequired']} not supported by the oracle")

    buffers = []
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri")
        if uri is None:
            if bin_chunk is None:
                raise OracleError(f"{path}: buffers[{i}]: no uri and no BIN chunk")
            buffers.append(bin_chunk)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            with open(os.path.join(os.path.dirname(path), uri), "rb") as f:
                buffers.append(f.read())

    def accessor(i, want_vec3):
        a = doc["accessors"][i]
        item = f"accessors[{i}]"
        if "sparse" in a:
            raise OracleError(f"{path}: {item}: sparse accessors are not supported by the oracle")
        dtype, size = COMPONENTS.get(a["componentType"], (None, None))
        ncomp = {"SCALAR": 1, "VEC3": 3}.get(a["type"])
        if dtype is None or ncomp is None or (want_vec3 and (ncomp != 3 or dtype != "<f4")):
            raise OracleError(f"{path}: {item}: type {a['type']} / {a['componentType']} not supported")
        count = a["count"]
        if "bufferView" not in a:
            return np.zeros((count, ncomp) if ncomp > 1 else count, dtype=dtype)
        v = doc["bufferViews"][a["bufferView"]]
        buf = buffers[v["buffer"]]
        start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        stride = v.get("byteStride", size * ncomp)
        rows = np.lib.stride_tricks.as_strided(
            np.frombuffer(buf, dtype=np.uint8, count=len(buf) - start, offset=start),
            shape=(count, size * ncomp),
            strides=(stride, 1),
        )
        out = np.ascontiguousarray(rows).view(dtype).reshape(count, ncomp)
        return out if ncomp > 1 else out[:, 0]

    def material(i):
        if i is None:
            return None
        m = doc["materials"][i]
        if m.get("extensions"):
            raise OracleError(f"{path}: materials[{i}].extensions: not supported by the oracle")
        pbr = m.get("pbrMetallicRoughness", {})
        c = np.clip(np.array(pbr.get("baseColorFactor", [1, 1, 1, 1])[:3], dtype=np.float64), 0, 1)
        metal = min(max(pbr.get("metallicFactor", 1.0), 0.0), 1.0)
        rough = min(max(pbr.get("roughnessFactor", 1.0), 0.0), 1.0)
        kd = c * (1 - metal)
        alpha = rough * rough
        s = 1000.0 if alpha == 0 else min(max(2 / alpha**2 - 2, 1.0), 1000.0)
        out = {"ka": kd, "kd": kd, "ks": 0.04 * (1 - metal) + c * metal, "shininess": s}
        extras = m.get("extras", {})
        if isinstance(extras, dict):
            if "kd" in extras:
                out["kd"] = out["ka"] = np.array(extras["kd"], dtype=np.float64)
            if "ka" in extras:
                out["ka"] = np.array(extras["ka"], dtype=np.float64)
            if "ks" in extras:
                out["ks"] = np.array(extras["ks"], dtype=np.float64)
            if "shininess" in extras:
                out["shininess"] = float(extras["shininess"])
        return out

    def local(n):
        node = doc["nodes"][n]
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
        world = parent @ local(n)
        node = nodes[n]
        if "mesh" in node:
            for p, prim in enumerate(doc["meshes"][node["mesh"]]["primitives"]):
                if prim.get("mode", 4) != 4:
                    raise OracleError(f"{path}: meshes[{node['mesh']}].primitives[{p}]: only TRIANGLES is supported by the oracle")
                attrs = prim["attributes"]
                pos = accessor(attrs["POSITION"], True).astype(np.float64)
                nrm = accessor(attrs["NORMAL"], True).astype(np.float64) if "NORMAL" in attrs else None
                if "indices" in prim:
                    idx = accessor(prim["indices"], False).astype(np.int64)
                else:
                    idx = np.arange(len(pos), dtype=np.int64)
                tris = idx[: len(idx) // 3 * 3].reshape(-1, 3)
                out.append((pos, nrm, tris, world, material(prim.get("material"))))
        stack.extend((c, world) for c in reversed(node.get("children", [])))
    return out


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


# --------------------------------------------------------------------------
# Camera (gluLookAt, gluPerspective) and lights

def look_at(eye, target, up):
    f = unit(target - eye, "camera: position equals target")
    s = unit(np.cross(f, up), "camera: up is parallel to the view direction")
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y, aspect, near, far):
    f = 1.0 / math.tan(math.radians(fov_y) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2], m[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def point_lights(lights):
    """Rows of (x, y, z, w, Id rgb, pad, Is rgb, pad): w = 0 for a direction
    toward the light, 1 for a position. An area light becomes the contract's
    n×n grid, n = ceil(sqrt(samples)), at the cell centres, each Id/n², Is/n²."""
    rows = []
    for l in lights:
        if l["type"] == "directional":
            rows.append((*l["direction"], 0.0, *l["diffuse"], 0.0, *l["specular"], 0.0))
        elif l["type"] == "point":
            rows.append((*l["position"], 1.0, *l["diffuse"], 0.0, *l["specular"], 0.0))
        else:
            n = math.ceil(math.sqrt(l["samples"]))
            d, s = l["diffuse"] / (n * n), l["specular"] / (n * n)
            for i in range(n):
                for j in range(n):
                    p = l["center"] + ((i + 0.5) / n - 0.5) * l["edge_u"] + ((j + 0.5) / n - 0.5) * l["edge_v"]
                    rows.append((*p, 1.0, *d, 0.0, *s, 0.0))
    if not rows:
        rows.append((0.0,) * 12)  # an SSBO may not be empty; n_lights stays 0
        return np.array(rows, dtype=np.float32), 0
    return np.array(rows, dtype=np.float32), len(rows)


# --------------------------------------------------------------------------
# GLSL written from the contract

COMMON = """
#version 450
struct Light { vec4 where; vec4 diffuse; vec4 specular; };
layout(std430, binding = 0) readonly buffer Lights { Light lights[]; };
uniform int n_lights;
uniform vec3 eye;        // camera position, world space
uniform vec3 ia;         // ambient intensity
uniform vec3 ka;
uniform vec3 kd;
uniform vec3 ks;
uniform float shininess;

// I = Ka·Ia + Σ ( Kd·Id·max(N·L, 0) + Ks·Is·[N·L > 0]·max(R·V, 0)^s ),
// world space, N of unit length, R = reflect(-L, N) = 2(N·L)N - L.
vec3 illuminate(vec3 P, vec3 N) {
    vec3 V = normalize(eye - P);
    vec3 I = ka * ia;
    for (int i = 0; i < n_lights; ++i) {
        Light l = lights[i];
        vec3 L = l.where.w == 0.0 ? l.where.xyz : normalize(l.where.xyz - P);
        float nl = dot(N, L);
        I += kd * l.diffuse.rgb * max(nl, 0.0);
        if (nl > 0.0) {
            float rv = max(dot(reflect(-L, N), V), 0.0);
            if (rv > 0.0) {
                I += ks * l.specular.rgb * pow(rv, shininess);
            }
        }
    }
    return I;
}
"""

VS_SMOOTH = COMMON + """
uniform mat4 model;
uniform mat4 view_proj;
uniform mat3 normal_matrix;   // inverse-transpose of model's upper-left 3×3
uniform int gouraud;
in vec3 in_pos;
in vec3 in_normal;
out vec3 v_pos;
out vec3 v_normal;
out vec3 v_colour;
void main() {
    vec4 p = model * vec4(in_pos, 1.0);
    v_pos = p.xyz;
    // normalized before interpolation
    v_normal = normalize(normal_matrix * in_normal);
    v_colour = gouraud != 0 ? illuminate(v_pos, v_normal) : vec3(0.0);
    gl_Position = view_proj * p;
}
"""

FS_SMOOTH = COMMON + """
uniform int gouraud;
uniform int id_offset;
in vec3 v_pos;
in vec3 v_normal;
in vec3 v_colour;
layout(location = 0) out vec4 colour;
layout(location = 1) out float triangle;
void main() {
    // Phong: the interpolated normal renormalized, the model evaluated here
    colour = vec4(gouraud != 0 ? v_colour : illuminate(v_pos, normalize(v_normal)), 1.0);
    triangle = float(id_offset + gl_PrimitiveID);
}
"""

VS_FLAT = """
#version 450
uniform mat4 model;
in vec3 in_pos;
out vec3 v_object;
out vec3 v_world;
void main() {
    v_object = in_pos;
    v_world = (model * vec4(in_pos, 1.0)).xyz;
    gl_Position = vec4(v_world, 1.0);
}
"""

GS_FLAT = COMMON + """
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
uniform mat4 view_proj;
uniform mat3 normal_matrix;
in vec3 v_object[];
in vec3 v_world[];
flat out vec3 g_colour;
void main() {
    // the object-space (v1 - v0) × (v2 - v0) through the normal matrix,
    // normalized; one evaluation at the centroid
    vec3 n = cross(v_object[1] - v_object[0], v_object[2] - v_object[0]);
    vec3 N = normalize(normal_matrix * n);
    vec3 mid = (v_world[0] + v_world[1] + v_world[2]) / 3.0;
    vec3 c = illuminate(mid, N);
    for (int k = 0; k < 3; ++k) {
        g_colour = c;
        gl_PrimitiveID = gl_PrimitiveIDIn;
        gl_Position = view_proj * vec4(v_world[k], 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
"""

FS_FLAT = """
#version 450
uniform int id_offset;
flat in vec3 g_colour;
layout(location = 0) out vec4 colour;
layout(location = 1) out float triangle;
void main() {
    colour = vec4(g_colour, 1.0);
    triangle = float(id_offset + gl_PrimitiveID);
}
"""


class Oracle:
    def __init__(self):
        import moderngl

        self.gl = moderngl
        self.ctx = moderngl.create_standalone_context(backend="egl", require=450)
        self.programs = {}
        self.meshes = {}

    def renderer(self):
        info = self.ctx.info
        return f"{info['GL_RENDERER']} | {info['GL_VERSION']}"

    def program(self, shading):
        if shading not in self.programs:
            if shading == "flat":
                p = self.ctx.program(vertex_shader=VS_FLAT, geometry_shader=GS_FLAT, fragment_shader=FS_FLAT)
            else:
                p = self.ctx.program(vertex_shader=VS_SMOOTH, fragment_shader=FS_SMOOTH)
            self.programs[shading] = p
        return self.programs[shading]

    def load(self, path):
        if path not in self.meshes:
            self.meshes[path] = read_gltf(path)
        return self.meshes[path]

    def render(self, scene, shading=None, width=None, height=None):
        """Returns (rgb float32 (h, w, 3), ids uint32 (h, w)), row 0 at the top."""
        shading = shading or scene["shading"]
        w, h = width or scene["width"], height or scene["height"]
        cam = scene["camera"]
        view = look_at(cam["position"], cam["target"], cam["up"])
        proj = perspective(cam["fov_y"], w / h, cam["near"], cam["far"])
        view_proj = proj @ view

        ctx = self.ctx
        colour = ctx.texture((w, h), 4, dtype="f4")
        ids = ctx.texture((w, h), 1, dtype="f4")
        depth = ctx.depth_renderbuffer((w, h))
        fbo_colour = ctx.framebuffer(color_attachments=[colour], depth_attachment=depth)
        fbo_ids = ctx.framebuffer(color_attachments=[ids])
        fbo = ctx.framebuffer(color_attachments=[colour, ids], depth_attachment=depth)
        bg = scene["background"]
        fbo_colour.use()
        fbo_colour.clear(float(bg[0]), float(bg[1]), float(bg[2]), 1.0, depth=1.0)
        fbo_ids.use()
        fbo_ids.clear(-1.0, -1.0, -1.0, -1.0)
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.enable_only(self.gl.DEPTH_TEST)
        ctx.depth_func = "<"

        rows, n = point_lights(scene["lights"])
        lights = ctx.buffer(rows.tobytes())
        lights.bind_to_storage_buffer(0)

        prog = self.program(shading)

        def put(name, value):
            if name in prog:
                prog[name].value = value

        def mat(m):
            return tuple(np.asarray(m, dtype=np.float64).T.flatten())

        put("n_lights", n)
        put("eye", tuple(cam["position"]))
        put("ia", tuple(scene["ambient"]))
        put("view_proj", mat(view_proj))
        put("gouraud", 1 if shading == "gouraud" else 0)

        offset = 0
        for obj in scene["objects"]:
            for pos, nrm, tris, node, own in self.load(obj["mesh"]):
                if len(tris) == 0:
                    continue
                m = obj["material"] or own or DEFAULT_MATERIAL
                model = obj["transform"] @ node
                normal_matrix = np.linalg.inv(model[:3, :3]).T
                if nrm is None:
                    nrm = derived_normals(pos, tris)
                put("model", mat(model))
                put("normal_matrix", mat(normal_matrix))
                put("ka", tuple(m["ka"]))
                put("kd", tuple(m["kd"]))
                put("ks", tuple(m["ks"]))
                put("shininess", float(m["shininess"]))
                put("id_offset", offset)
                vbo = ctx.buffer(pos.astype("f4").tobytes())
                ibo = ctx.buffer(tris.astype("u4").tobytes())
                content = [(vbo, "3f", "in_pos")]
                nbo = None
                if shading != "flat":
                    nbo = ctx.buffer(nrm.astype("f4").tobytes())
                    content.append((nbo, "3f", "in_normal"))
                vao = ctx.vertex_array(prog, content, index_buffer=ibo, index_element_size=4)
                vao.render(self.gl.TRIANGLES)
                for o in (vao, vbo, ibo, nbo):
                    if o is not None:
                        o.release()
                offset += len(tris)
        if offset >= 1 << 24:
            raise OracleError("more than 2^24 triangles: ids do not fit the float target")
        ctx.finish()
        rgb = np.frombuffer(fbo.read(components=4, dtype="f4", attachment=0), dtype="f4").reshape(h, w, 4)[::-1, :, :3]
        tri = np.frombuffer(fbo.read(components=1, dtype="f4", attachment=1), dtype="f4").reshape(h, w)[::-1]
        tri_ids = np.where(tri < 0, NO_TRIANGLE, tri.astype(np.int64)).astype(np.uint32)
        for o in (lights, fbo, fbo_colour, fbo_ids, colour, ids, depth):
            o.release()
        return np.ascontiguousarray(rgb), np.ascontiguousarray(tri_ids)


# --------------------------------------------------------------------------
# EXR files

def read_exr(path):
    import OpenEXR

    try:
        with OpenEXR.File(path, separate_channels=True) as f:
            header = f.header()
            ch = f.channels()
            (x0, y0), (x1, y1) = (tuple(v) for v in header["dataWindow"])
            if tuple(header["dataWindow"][0]) != tuple(header["displayWindow"][0]) or tuple(
                header["dataWindow"][1]
            ) != tuple(header["displayWindow"][1]):
                raise OracleError(f"{path}: a region EXR (data window != display window) is not supported")
            for name in ("R", "G", "B"):
                if name not in ch:
                    raise OracleError(f"{path}: no channel {name}")
            rgb = np.stack([ch[c].pixels.astype(np.float32) for c in ("R", "G", "B")], axis=-1)
            tri = ch["TriangleID"].pixels.astype(np.uint32) if "TriangleID" in ch else None
    except OracleError:
        raise
    except Exception as e:  # the OpenEXR module raises plain exceptions
        raise OracleError(f"{path}: cannot read EXR: {e}")
    return rgb, tri


def write_exr(path, rgb, tri):
    import OpenEXR

    channels = {
        "R": np.ascontiguousarray(rgb[:, :, 0], dtype=np.float32),
        "G": np.ascontiguousarray(rgb[:, :, 1], dtype=np.float32),
        "B": np.ascontiguousarray(rgb[:, :, 2], dtype=np.float32),
        "TriangleID": np.ascontiguousarray(tri, dtype=np.uint32),
    }
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    tmp = path + ".tmp.exr"
    with OpenEXR.File(header, channels) as f:
        f.write(tmp)
    os.replace(tmp, path)


# --------------------------------------------------------------------------
# The contract's comparison

def edge_mask(ids):
    """A pixel is on an edge when its 3×3 neighbourhood (clipped to the
    image) shows more than one triangle (no triangle counts as one)."""
    p = np.pad(ids, 1, mode="edge")
    h, w = ids.shape
    edge = np.zeros(ids.shape, dtype=bool)
    for dy in range(3):
        for dx in range(3):
            edge |= p[dy : dy + h, dx : dx + w] != ids
    return edge


def compare(a_rgb, a_ids, b_rgb, b_ids, tolerance=1e-3, max_differing=0.01):
    """`a` is glint's image, `b` the oracle's."""
    if a_rgb.shape != b_rgb.shape:
        return {"pass": False, "why": f"sizes differ: {a_rgb.shape[1]}x{a_rgb.shape[0]} vs {b_rgb.shape[1]}x{b_rgb.shape[0]}"}
    h, w = a_ids.shape
    edge = edge_mask(a_ids) | edge_mask(b_ids)
    differ = a_ids != b_ids
    interior = ~edge & ~differ
    d = np.abs(a_rgb.astype(np.float64) - b_rgb.astype(np.float64))
    d = np.where(np.isfinite(d), d, np.inf).max(axis=2)
    di = np.where(interior, d, -1.0)
    k = int(np.argmax(di))
    y, x = divmod(k, w)
    n_interior = int(interior.sum())
    imax = float(di[y, x]) if n_interior else 0.0
    out = {
        "pixels": w * h,
        "interior": n_interior,
        "interior_shown": int((interior & (a_ids != NO_TRIANGLE)).sum()),
        "interior_max": imax,
        "interior_max_at": [x, y],
        "glint_at_max": [float(v) for v in a_rgb[y, x]],
        "oracle_at_max": [float(v) for v in b_rgb[y, x]],
        "triangle_at_max": int(a_ids[y, x]),
        "interior_over": int((interior & (d > tolerance)).sum()),
        "interior_mean": float(d[interior].mean()) if n_interior else 0.0,
        "edge": int(edge.sum()),
        "differing": int(differ.sum()),
        "differing_share": float(differ.sum()) / (w * h),
        "differing_off_edge": int((differ & ~edge).sum()),
        "shown_glint": int((a_ids != NO_TRIANGLE).sum()),
        "shown_oracle": int((b_ids != NO_TRIANGLE).sum()),
    }
    why = []
    if out["interior_over"]:
        why.append(f"{out['interior_over']} interior pixels over {tolerance:g} (max {imax:.3e} at ({x}, {y}))")
    if out["differing_share"] >= max_differing:
        why.append(f"{out['differing_share'] * 100:.2f}% of the pixels see different triangles (bound {max_differing * 100:g}%)")
    if out["differing_off_edge"]:
        why.append(f"{out['differing_off_edge']} pixels see different triangles away from any edge")
    if n_interior == 0:
        why.append("no interior pixels")
    out["pass"] = not why
    out["why"] = "; ".join(why)
    return out


def report(name, c):
    if "interior" not in c:
        return f"{name}: FAIL {c['why']}"
    x, y = c["interior_max_at"]
    s = (
        f"{name}: {'ok' if c['pass'] else 'FAIL'}\n"
        f"  interior   {c['interior']} pixels ({c['interior_shown']} on a triangle), max abs {c['interior_max']:.3e} at ({x}, {y}) "
        f"[glint {c['glint_at_max']} vs GL {c['oracle_at_max']}, triangle {c['triangle_at_max']}], "
        f"mean {c['interior_mean']:.3e}, {c['interior_over']} over\n"
        f"  triangles  differ at {c['differing']} pixels ({c['differing_share'] * 100:.3f}%), "
        f"{c['differing_off_edge']} away from edges; {c['edge']} edge pixels"
    )
    if not c["pass"]:
        s += f"\n  why: {c['why']}"
    return s


# --------------------------------------------------------------------------
# Command line

def cmd_probe(args):
    print(Oracle().renderer())
    return 0


def cmd_render(args):
    scene = read_scene(args.scene)
    rgb, tri = Oracle().render(scene, args.shading, args.width, args.height)
    write_exr(args.output, rgb, tri)
    print(f"wrote {args.output}")
    return 0


def cmd_compare(args):
    a_rgb, a_ids = read_exr(args.glint)
    b_rgb, b_ids = read_exr(args.reference)
    if a_ids is None or b_ids is None:
        raise OracleError("both EXR files need a TriangleID channel (glint: --aov triangle)")
    c = compare(a_rgb, a_ids, b_rgb, b_ids, args.tolerance, args.max_differing)
    print(json.dumps(c) if args.json else report(args.glint, c))
    return 0 if c["pass"] else 1


def check(oracle, scene_path, shading, width, height, against, save, tolerance, max_differing):
    scene = read_scene(scene_path)
    rgb, tri = oracle.render(scene, shading, width, height)
    if save:
        write_exr(save, rgb, tri)
    results = []
    for g in against:
        a_rgb, a_ids = read_exr(g)
        if a_ids is None:
            raise OracleError(f"{g}: no TriangleID channel (render with --aov triangle)")
        c = compare(a_rgb, a_ids, rgb, tri, tolerance, max_differing)
        c["glint"] = g
        c["scene"] = scene_path
        c["shading"] = shading or scene["shading"]
        results.append(c)
    return results


def cmd_check(args):
    results = check(Oracle(), args.scene, args.shading, args.width, args.height, args.against, args.save, args.tolerance, args.max_differing)
    for c in results:
        print(json.dumps(c) if args.json else report(c["glint"], c))
    return 0 if all(c["pass"] for c in results) else 1


def cmd_batch(args):
    with open(args.manifest) as f:
        jobs = json.load(f)
    oracle = Oracle()
    ok = True
    for job in jobs:
        try:
            results = check(
                oracle,
                job["scene"],
                job.get("shading"),
                job.get("width"),
                job.get("height"),
                job.get("against", []),
                job.get("save"),
                args.tolerance,
                args.max_differing,
            )
        except OracleError as e:
            results = [{"scene": job["scene"], "shading": job.get("shading"), "pass": False, "why": str(e)}]
        for c in results:
            ok &= c["pass"]
            print(json.dumps(c), flush=True)
    return 0 if ok else 1


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("probe", help="print the GL renderer")

    def limits(p):
        p.add_argument("--tolerance", type=float, default=1e-3)
        p.add_argument("--max-differing", type=float, default=0.01)

    def size(p):
        p.add_argument("--shading", choices=SHADINGS)
        p.add_argument("--width", type=int)
        p.add_argument("--height", type=int)

    p = sub.add_parser("render", help="render a scene to EXR")
    p.add_argument("scene")
    p.add_argument("-o", "--output", required=True)
    size(p)
    p = sub.add_parser("compare", help="compare glint's EXR with the oracle's")
    p.add_argument("glint")
    p.add_argument("reference")
    p.add_argument("--json", action="store_true")
    limits(p)
    p = sub.add_parser("check", help="render and compare")
    p.add_argument("scene")
    p.add_argument("--against", nargs="+", required=True)
    p.add_argument("--save")
    p.add_argument("--json", action="store_true")
    size(p)
    limits(p)
    p = sub.add_parser("batch", help="many checks from a JSON manifest")
    p.add_argument("manifest")
    limits(p)
    args = ap.parse_args(argv)
    if np is None:
        print(f"gl-oracle: {NUMPY_MISSING} (pip install -r tools/gl-oracle/requirements.txt)", file=sys.stderr)
        return 3
    try:
        return {"probe": cmd_probe, "render": cmd_render, "compare": cmd_compare, "check": cmd_check, "batch": cmd_batch}[
            args.command
        ](args)
    except OracleError as e:
        print(f"gl-oracle: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"gl-oracle: {e} (pip install -r tools/gl-oracle/requirements.txt)", file=sys.stderr)
        return 3
    except Exception as e:  # moderngl raises plain Exception when no context can be made
        if type(e).__module__.startswith("moderngl") or "context" in str(e).lower() or "egl" in str(e).lower():
            print(f"gl-oracle: no OpenGL: {e}", file=sys.stderr)
            return 3
        raise


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
