"""The scene file: the scene format's spec keys (shared/spec/scene-format.md
with its added keys), the textured TOML materials of textures.md and the
[shader] table of shaders.md, read strictly with tomllib."""

import math
import os
import tomllib

import numpy as np

from . import SHADINGS, OracleError

SPEC_KEYS = {
    "": {"render", "camera", "ambient", "lights", "materials", "objects", "shader"},
    "render": {"width", "height", "shading", "spp", "background", "shadows", "texture_filter"},
    "camera": {"position", "target", "up", "fov_y", "near", "far", "projection", "ortho_height"},
    "ambient": {"intensity"},
    "directional": {"type", "direction", "diffuse", "specular"},
    "point": {"type", "position", "diffuse", "specular"},
    "spot": {"type", "position", "target", "inner_cone_deg", "outer_cone_deg", "diffuse", "specular"},
    "area": {"type", "center", "edge_u", "edge_v", "diffuse", "specular", "samples"},
    "material": {
        "ka",
        "kd",
        "ks",
        "shininess",
        "kd_texture",
        "ks_texture",
        "normal_texture",
        "emissive",
        "emissive_texture",
        "alpha_cutoff",
    },
    "object": {"mesh", "material", "translation", "rotation_axis", "rotation_degrees", "scale"},
    "shader": {"vertex", "fragment", "attributes", "uniforms"},
    # the oracle's proposal for sampler2D uniforms (shaders.md is silent)
    "sampler": {"texture", "srgb", "wrap_s", "wrap_t", "filter"},
}
ATTRIBUTE_QUANTITIES = ("position", "normal", "uv0", "uv1", "tangent", "color")
WRAPS = {"repeat": 10497, "clamp_to_edge": 33071, "mirrored_repeat": 33648}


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

    def boolean(self, key, default):
        if key not in self.t:
            return default
        v = self.t[key]
        if not isinstance(v, bool):
            raise self.err(key, f"expected true or false, found {v!r}")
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


def toml_texture(t, key, base, srgb):
    """A TOML material's texture: a path relative to the scene, TEXCOORD_0,
    REPEAT on both axes, the scene's filter (bilinear in the oracle)."""
    p = t.string(key, None)
    if p is None:
        return None
    return {
        "image": ("file", os.path.join(base, p)),
        "what": f"{t.path}: {t.where}.{key}",
        "srgb": srgb,
        "set": 0,
        "transform": None,
        "wrap": (10497, 10497),
        "nearest": False,
    }


def read_material(t, base):
    t.only(SPEC_KEYS["material"])
    kd = t.vec3("kd", np.full(3, 0.8))
    tex = {
        "kd": toml_texture(t, "kd_texture", base, True),
        "ks": toml_texture(t, "ks_texture", base, False),
        "normal": toml_texture(t, "normal_texture", base, False),
        "emissive": toml_texture(t, "emissive_texture", base, True),
    }
    cutoff = t.number("alpha_cutoff", None)
    if cutoff is not None and not 0.0 <= cutoff <= 1.0:
        raise t.err("alpha_cutoff", f"must be in [0, 1], found {cutoff!r}")
    return {
        "kind": "phong",
        "ka": t.vec3("ka", kd),
        "kd": kd,
        "ks": t.vec3("ks", np.ones(3) if tex["ks"] else np.zeros(3)),
        "shininess": t.number("shininess", 32.0, positive=True),
        "emissive": t.vec3("emissive", np.ones(3) if tex["emissive"] else np.zeros(3)),
        "textures": {k: v for k, v in tex.items() if v},
        "alpha_cutoff": cutoff,
        "double_sided": False,
        "name": t.where,
    }


def read_light(path, i, raw):
    t = Table(path, f"lights[{i}]", raw)
    if not isinstance(raw, dict):
        raise OracleError(f"{path}: lights[{i}]: expected a table")
    kind = t.string("type", None)
    if kind not in ("directional", "point", "spot", "area"):
        raise t.err("type", f"expected directional, point, spot or area, found {kind!r}")
    t.only(SPEC_KEYS[kind])
    diffuse = t.vec3("diffuse", np.ones(3))
    specular = t.vec3("specular", diffuse)
    light = {"type": kind, "diffuse": diffuse, "specular": specular}
    if kind == "directional":
        light["direction"] = t.vec3("direction", None)
    elif kind == "point":
        light["position"] = t.vec3("position", None)
    elif kind == "spot":
        light["position"] = t.vec3("position", None)
        light["target"] = t.vec3("target", None)
        light["inner_cone_deg"] = t.number("inner_cone_deg", None)
        light["outer_cone_deg"] = t.number("outer_cone_deg", None)
    else:
        light["center"] = t.vec3("center", None)
        light["edge_u"] = t.vec3("edge_u", None)
        light["edge_v"] = t.vec3("edge_v", None)
        light["samples"] = t.number("samples", 16, positive=True, integer=True)
    for k, v in light.items():
        if v is None:
            raise t.err(k, "missing")
    if kind == "directional":
        light["direction"] = unit(light["direction"], f"{path}: lights[{i}].direction")
    if kind == "spot":
        inner, outer = light["inner_cone_deg"], light["outer_cone_deg"]
        if not (0.0 <= inner <= outer <= 90.0 and outer > 0.0):
            raise t.err("outer_cone_deg", f"need 0 <= inner <= outer <= 90 and outer > 0, found {inner!r}, {outer!r}")
        light["axis"] = unit(light["target"] - light["position"], f"{path}: lights[{i}].target equals position")
    return light


def uniform_value(t, name, v):
    """A [shader.uniforms] value: a quantity name, a literal (number, bool,
    arrays) or a sampler table {texture = "path", ...}."""
    if isinstance(v, str):
        return ("quantity", v)
    if isinstance(v, dict):
        s = t.sub(name)
        s.only(SPEC_KEYS["sampler"])
        path = s.string("texture", None)
        if path is None:
            raise s.err("texture", "missing (a sampler binds a PNG or JPEG path)")
        wraps = []
        for k in ("wrap_s", "wrap_t"):
            w = s.string(k, "repeat")
            if w not in WRAPS:
                raise s.err(k, f"expected repeat, clamp_to_edge or mirrored_repeat, found {w!r}")
            wraps.append(WRAPS[w])
        f = s.string("filter", "linear")
        if f not in ("linear", "nearest"):
            raise s.err("filter", f"expected linear or nearest, found {f!r}")
        return ("sampler", {"path": path, "srgb": s.boolean("srgb", False), "wrap": tuple(wraps), "nearest": f == "nearest"})

    def check(x):
        if isinstance(x, list):
            for y in x:
                check(y)
        elif isinstance(x, bool) or isinstance(x, int):
            pass
        elif isinstance(x, float):
            if not math.isfinite(x):
                raise t.err(name, f"not finite: {x!r}")
        else:
            raise t.err(name, f"expected a quantity name, a number, a bool, an array or a sampler table, found {x!r}")

    check(v)
    return ("literal", v)


def read_shader(path, root, base):
    s = root.sub("shader")
    s.only(SPEC_KEYS["shader"])
    out = {}
    for k in ("vertex", "fragment"):
        p = s.string(k, None)
        if p is None:
            raise s.err(k, "missing")
        full = os.path.join(base, p)
        try:
            with open(full, encoding="utf-8") as f:
                out[k] = f.read()
        except (OSError, UnicodeDecodeError) as e:
            raise s.err(k, f"cannot read {full}: {e}")
        out[k + "_path"] = full
    a = s.sub("attributes")
    attrs = {}
    for name, q in a.t.items():
        if q not in ATTRIBUTE_QUANTITIES:
            raise a.err(name, f"expected one of {', '.join(ATTRIBUTE_QUANTITIES)}, found {q!r}")
        attrs[name] = q
    u = s.sub("uniforms")
    out["attributes"] = attrs
    out["uniforms"] = {name: uniform_value(u, name, v) for name, v in u.t.items()}
    out["where"] = path
    out["base"] = base
    return out


def read_scene(path):
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as e:
        raise OracleError(f"{path}: cannot read: {e.strerror}")
    except tomllib.TOMLDecodeError as e:
        raise OracleError(f"{path}: not TOML: {e}")
    base = os.path.dirname(os.path.abspath(path))
    root = Table(path, "", doc)
    root.only(SPEC_KEYS[""])
    scene = {"path": path}

    r = root.sub("render")
    r.only(SPEC_KEYS["render"])
    scene["width"] = r.number("width", 640, positive=True, integer=True)
    scene["height"] = r.number("height", 480, positive=True, integer=True)
    scene["shading"] = r.string("shading", "phong")
    if scene["shading"] not in SHADINGS:
        raise r.err("shading", f"expected flat, gouraud or phong, found {scene['shading']!r}")
    scene["background"] = r.vec3("background", np.zeros(3))
    scene["texture_filter"] = r.string("texture_filter", "mipmapped")
    if scene["texture_filter"] not in ("mipmapped", "bilinear"):
        raise r.err("texture_filter", f"expected mipmapped or bilinear, found {scene['texture_filter']!r}")

    c = root.sub("camera")
    c.only(SPEC_KEYS["camera"])
    cam = {
        "position": c.vec3("position", np.array([0.0, 0.0, 4.0])),
        "target": c.vec3("target", np.zeros(3)),
        "up": c.vec3("up", np.array([0.0, 1.0, 0.0])),
        "fov_y": c.number("fov_y", 45.0, positive=True),
        "near": c.number("near", 0.1, positive=True),
        "far": c.number("far", 100.0, positive=True),
        "projection": c.string("projection", "perspective"),
        "ortho_height": c.number("ortho_height", None, positive=True),
    }
    if cam["far"] <= cam["near"]:
        raise c.err("far", "must be greater than near")
    if cam["projection"] not in ("perspective", "orthographic"):
        raise c.err("projection", f"expected perspective or orthographic, found {cam['projection']!r}")
    if cam["projection"] == "orthographic" and cam["ortho_height"] is None:
        raise c.err("ortho_height", "required with projection = \"orthographic\"")
    if cam["projection"] == "perspective" and cam["ortho_height"] is not None:
        raise c.err("ortho_height", "only with projection = \"orthographic\"")
    scene["camera"] = cam

    a = root.sub("ambient")
    a.only(SPEC_KEYS["ambient"])
    scene["ambient"] = a.vec3("intensity", np.zeros(3))

    raw_lights = doc.get("lights", [])
    if not isinstance(raw_lights, list):
        raise root.err("lights", "expected an array of tables")
    scene["lights"] = [read_light(path, i, raw) for i, raw in enumerate(raw_lights)]

    materials = {}
    mats = root.sub("materials")
    for name in mats.t:
        materials[name] = read_material(mats.sub(name), base)

    objects = []
    raw_objects = doc.get("objects", [])
    if not isinstance(raw_objects, list):
        raise root.err("objects", "expected an array of tables")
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
    scene["shader"] = read_shader(path, root, base) if "shader" in doc else None
    return scene
