"""A scene's own GLSL program (shaders.md's [shader] table) in real GL.

GLSL ES 1.00 (no #version, or #version 100) and ES 3.00 are rewritten
minimally into `#version 330 core` (attribute → in, varying → out / in,
gl_FragColor → a declared output, texture2D → texture; precision
statements kept), desktop 330+ runs as written. Line numbers are kept
(`#line`). The fragment shader's main is renamed and called from a new
main that also writes the triangle id (gl_PrimitiveID) to a second output,
so the user's colour is untouched and `discard` drops the id too."""

import re

import numpy as np

from . import OracleError, warn
from .scene import unit

GL_TYPES = {
    5126: ("float", 1),
    35664: ("vec2", 2),
    35665: ("vec3", 3),
    35666: ("vec4", 4),
    5124: ("int", 1),
    35667: ("ivec2", 2),
    35668: ("ivec3", 3),
    35669: ("ivec4", 4),
    35670: ("bool", 1),
    35671: ("bvec2", 2),
    35672: ("bvec3", 3),
    35673: ("bvec4", 4),
    35674: ("mat2", 4),
    35675: ("mat3", 9),
    35676: ("mat4", 16),
    35678: ("sampler2D", 1),
}
LIGHT_QUANTITY = re.compile(r"light(\d+)_(position|position_eye|position_model|direction|direction_eye|diffuse|specular|type)$")
ARRAY_QUANTITIES = {
    "light_positions": "vec3",
    "light_positions_eye": "vec3",
    "light_directions": "vec3",
    "light_directions_eye": "vec3",
    "light_diffuse": "vec3",
    "light_specular": "vec3",
    "light_types": "int",
}
ID_OUTPUT = "glint_oracle_triangle"
ID_OFFSET = "glint_oracle_id_offset"
FRAG_COLOR = "glint_oracle_FragColor"


# --------------------------------------------------------------------------
# Dialects

def dialect(src, path):
    """('es100' | 'es300' | 'desktop', index of the #version line or None)."""
    lines = src.split("\n")
    in_comment = False
    for i, line in enumerate(lines):
        s = line.strip()
        if in_comment:
            if "*/" in s:
                in_comment = False
                s = s.split("*/", 1)[1].strip()
            else:
                continue
        if s.startswith("/*") and "*/" not in s:
            in_comment = True
            continue
        if s == "" or s.startswith("//") or (s.startswith("/*") and s.endswith("*/")):
            continue
        if s.startswith("#version"):
            words = s.split("//")[0].split()
            if words[1:] == ["100"]:
                return "es100", i
            if words[1:] == ["300", "es"]:
                return "es300", i
            if len(words) >= 2 and words[1].isdigit() and int(words[1]) >= 330 and "es" not in words[2:]:
                return "desktop", i
            raise OracleError(f"{path}:{i + 1}: {s}: the dialects are GLSL ES 1.00, ES 3.00 and desktop 330 or later")
        return "es100", None
    return "es100", None


def header_end(lines, start):
    """The index after the version line and any #extension lines that follow."""
    end = start
    for i in range(start, len(lines)):
        s = lines[i].strip()
        if s.startswith("#extension"):
            end = i + 1
    return end


def translate(src, stage, path):
    kind, vi = dialect(src, path)
    lines = src.split("\n")
    if kind == "desktop":
        head, body_from = lines[: vi + 1], vi + 1
    else:
        head = lines[:vi] + ["#version 330 core"] if vi is not None else ["#version 330 core"]
        body_from = vi + 1 if vi is not None else 0
    end = header_end(lines, body_from)
    head += lines[body_from:end]
    body = lines[end:]
    text = "\n".join(body)
    decls = []
    if kind == "es100":
        if stage == "vertex":
            text = re.sub(r"\battribute\b", "in", text)
            text = re.sub(r"\bvarying\b", "out", text)
        else:
            if re.search(r"\bgl_FragData\b", text):
                raise OracleError(f"{path}: gl_FragData is not supported (one colour output)")
            text = re.sub(r"\bvarying\b", "in", text)
            text = re.sub(r"\bgl_FragColor\b", FRAG_COLOR, text)
            text = re.sub(r"\btexture2D\b", "texture", text)
            text = re.sub(r"\btexture2DProj\b", "textureProj", text)
            text = re.sub(r"\btextureCube\b", "texture", text)
            decls.append(f"layout(location = 0) out vec4 {FRAG_COLOR};")
    elif stage == "fragment":
        outs = list(re.finditer(r"^([ \t]*)((?:layout\s*\([^)]*\)\s*)?)out\s+(\w+)\s+(\w+)\s*;", text, re.M))
        if len(outs) != 1:
            raise OracleError(f"{path}: a fragment shader with {len(outs)} colour outputs (exactly one is supported)")
        o = outs[0]
        if not o.group(2):
            text = text[: o.start()] + o.group(1) + "layout(location = 0) " + text[o.start() + len(o.group(1)) :]
    if stage == "fragment":
        if not re.search(r"\bvoid\s+main\s*\(", text):
            raise OracleError(f"{path}: no main function")
        text = re.sub(r"\bvoid\s+main\s*\(", "void glint_oracle_user_main(", text, count=1)
        text += (
            f"\nuniform int {ID_OFFSET};\nlayout(location = 1) out float {ID_OUTPUT};\n"
            f"void main() {{ glint_oracle_user_main(); {ID_OUTPUT} = float({ID_OFFSET} + gl_PrimitiveID); }}\n"
        )
    out = head + decls + [f"#line {end + 1}", text]
    return "\n".join(out)


def declared_arrays(src):
    """Declared lengths of uniform arrays, by name (GL reports active lengths)."""
    out = {}
    for m in re.finditer(r"\buniform\s+([^;{}]*);", src):
        for part in m.group(1).split(","):
            a = re.search(r"(\w+)\s*\[\s*(\d+)\s*\]\s*$", part.strip())
            if a:
                out[a.group(1)] = int(a.group(2))
    return out


# --------------------------------------------------------------------------
# Quantities (shaders.md's table); matrices in float64, given as float32

def inv_t3(m):
    return np.linalg.inv(m[:3, :3]).T


def factor_terms(m):
    """material_* of shaders.md: the TOML material, or textures.md's
    factor-only mapping of a glTF material (c = baseColorFactor.rgb)."""
    if m["kind"] == "phong":
        return {"ka": m["ka"], "kd": m["kd"], "ks": m["ks"], "shininess": m["shininess"], "emissive": m["emissive"]}
    c = m["base_color"][:3]
    metal, r = m["metallic"], m["roughness"]
    sp = m["specular"]
    f = np.minimum(m["f0"] * sp["color_factor"], 1.0) * sp["factor"] if sp else np.full(3, m["f0"])
    a = r * r
    s = 1000.0 if r == 0 else min(max(2.0 / (a * a) - 2.0, 1.0), 1000.0)
    out = {"ka": c, "kd": c * (1 - metal), "ks": f * (1 - metal) + c * metal, "shininess": s, "emissive": m["emissive"] * m["emissive_strength"]}
    for k in ("ka", "kd", "ks", "shininess"):
        if k in m["extras"]:
            out[k] = m["extras"][k]
    return out


class Quantities:
    def __init__(self, scene, frame, model, material):
        self.scene, self.frame, self.model, self.material = scene, frame, model, material
        self.view, self.proj = frame["view"], frame["proj"]

    def light(self, n, what):
        lights = self.scene["lights"]
        if n >= len(lights):
            return None
        l = lights[n]
        kind = {"directional": 0, "point": 1, "area": 2, "spot": 3}[l["type"]]
        pos = l.get("position", l.get("center"))
        pos = np.zeros(3) if pos is None else pos
        d = l["direction"] if kind == 0 else np.zeros(3)
        v3 = self.view[:3, :3]
        if what == "position":
            return pos
        if what == "position_eye":
            return (self.view @ np.append(pos, 1.0))[:3] if kind else np.zeros(3)
        if what == "position_model":
            return (np.linalg.inv(self.model) @ np.append(pos, 1.0))[:3] if kind else np.zeros(3)
        if what == "direction":
            return d
        if what == "direction_eye":
            return unit(v3 @ d, "light direction") if kind == 0 else np.zeros(3)
        if what == "diffuse":
            return l["diffuse"]
        if what == "specular":
            return l["specular"]
        return kind

    def get(self, name, where):
        """(type, value) of a quantity, or raises naming it."""
        v, p, m = self.view, self.proj, self.model
        mv = v @ m
        cam = self.scene["camera"]["position"]
        simple = {
            "model": ("mat4", m),
            "view": ("mat4", v),
            "projection": ("mat4", p),
            "model_view": ("mat4", mv),
            "model_view_projection": ("mat4", p @ mv),
            "view_projection": ("mat4", p @ v),
            "normal_matrix": ("mat3", None),
            "world_normal_matrix": ("mat3", None),
            "camera_position": ("vec3", cam),
            "camera_position_model": ("vec3", None),
            "ambient": ("vec3", self.scene["ambient"]),
            "num_lights": ("int", len(self.scene["lights"])),
            "viewport_size": ("vec2", np.array([self.frame["w"], self.frame["h"]], dtype=np.float64)),
        }
        if name in simple:
            t, val = simple[name]
            if name == "normal_matrix":
                val = inv_t3(mv)
            elif name == "world_normal_matrix":
                val = inv_t3(m)
            elif name == "camera_position_model":
                val = (np.linalg.inv(m) @ np.append(cam, 1.0))[:3]
            return t, val
        if name.startswith("material_"):
            terms = factor_terms(self.material)
            k = name[len("material_") :]
            if k in terms:
                return ("float" if k == "shininess" else "vec3"), np.asarray(terms[k], dtype=np.float64)
        g = LIGHT_QUANTITY.match(name)
        if g:
            n, what = int(g.group(1)), g.group(2)
            val = self.light(n, what)
            if val is None:
                raise OracleError(f"{where}: {name}: the scene has {len(self.scene['lights'])} lights")
            return ("int" if what == "type" else "vec3"), val
        if name in ARRAY_QUANTITIES:
            what = {
                "light_positions": "position",
                "light_positions_eye": "position_eye",
                "light_directions": "direction",
                "light_directions_eye": "direction_eye",
                "light_diffuse": "diffuse",
                "light_specular": "specular",
                "light_types": "type",
            }[name]
            vals = [self.light(i, what) for i in range(len(self.scene["lights"]))]
            return ARRAY_QUANTITIES[name] + "[]", vals
        raise OracleError(f"{where}: {name!r} is not a quantity of shaders.md")


# --------------------------------------------------------------------------
# Binding and drawing

def pack(type_name, value, where):
    """float32 / int32 bytes of one value of a GLSL type (matrices column-major)."""
    if type_name in ("mat2", "mat3", "mat4"):
        n = int(type_name[-1])
        a = np.asarray(value, dtype=np.float64)
        if a.shape != (n, n):
            raise OracleError(f"{where}: expected a {type_name}")
        return a.T.astype("<f4").tobytes()  # a[row, col] → columns first
    n = {"float": 1, "int": 1, "bool": 1, "vec2": 2, "vec3": 3, "vec4": 4, "ivec2": 2, "ivec3": 3, "ivec4": 4, "bvec2": 2, "bvec3": 3, "bvec4": 4}[
        type_name
    ]
    a = np.asarray(value).reshape(-1)
    if a.size != n:
        raise OracleError(f"{where}: expected a {type_name}, found {value!r}")
    if type_name.startswith(("int", "ivec", "bool", "bvec")):
        return a.astype("<i4").tobytes()
    return a.astype("<f4").tobytes()


def literal(type_name, length, declared, v, where):
    """Bytes of a TOML literal for a uniform of this type and active length."""

    def number(x, integer=False, boolean=False):
        if boolean:
            if not isinstance(x, bool):
                raise OracleError(f"{where}: expected true or false for a {type_name}, found {x!r}")
            return int(x)
        if isinstance(x, bool) or not isinstance(x, (int, float)) or (integer and not isinstance(x, int)):
            raise OracleError(f"{where}: expected {'an integer' if integer else 'a number'} for a {type_name}, found {x!r}")
        return x

    integer = type_name.startswith(("int", "ivec"))
    boolean = type_name.startswith(("bool", "bvec"))

    def one(x):
        if type_name in ("mat2", "mat3", "mat4"):
            n = int(type_name[-1])
            if not (isinstance(x, list) and len(x) == n and all(isinstance(c, list) and len(c) == n for c in x)):
                raise OracleError(f"{where}: a {type_name} is {n} arrays of {n} numbers (the columns), found {x!r}")
            cols = [[number(y) for y in c] for c in x]
            return np.array(cols, dtype="<f4").tobytes()  # columns in order
        n = GL_TYPES_BY_NAME[type_name]
        if n == 1:
            if isinstance(x, list):
                raise OracleError(f"{where}: expected one value for a {type_name}, found {x!r}")
            return np.array([number(x, integer, boolean)], dtype="<i4" if integer or boolean else "<f4").tobytes()
        if not (isinstance(x, list) and len(x) == n):
            raise OracleError(f"{where}: expected an array of {n} for a {type_name}, found {x!r}")
        return np.array([number(y, integer, boolean) for y in x], dtype="<i4" if integer or boolean else "<f4").tobytes()

    if declared is None:
        return one(v)
    if not isinstance(v, list) or len(v) != declared:
        raise OracleError(f"{where}: a {type_name}[{declared}] takes an array of {declared} values, found {v!r}")
    return b"".join(one(x) for x in v[:length])


GL_TYPES_BY_NAME = {name: n for name, n in GL_TYPES.values()}

_GL = {}


def set_wrap(texture, wrap_s, wrap_t):
    """glTexParameteri(GL_TEXTURE_WRAP_S / _T) on a moderngl texture (whose
    own API has no MIRRORED_REPEAT), through EGL's function pointers."""
    import ctypes

    if not _GL:
        egl = ctypes.CDLL("libEGL.so.1")
        egl.eglGetProcAddress.restype = ctypes.c_void_p
        egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        f = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint)
        g = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int)
        _GL["bind"] = f(egl.eglGetProcAddress(b"glBindTexture"))
        _GL["param"] = g(egl.eglGetProcAddress(b"glTexParameteri"))
    GL_TEXTURE_2D, WRAP_S, WRAP_T = 0x0DE1, 0x2802, 0x2803
    _GL["bind"](GL_TEXTURE_2D, texture.glo)
    _GL["param"](GL_TEXTURE_2D, WRAP_S, wrap_s)
    _GL["param"](GL_TEXTURE_2D, WRAP_T, wrap_t)
    _GL["bind"](GL_TEXTURE_2D, 0)


class Program:
    def __init__(self, oracle, shader):
        self.oracle, self.shader = oracle, shader
        vs = translate(shader["vertex"], "vertex", shader["vertex_path"])
        fs = translate(shader["fragment"], "fragment", shader["fragment_path"])
        try:
            self.prog = oracle.ctx.program(vertex_shader=vs, fragment_shader=fs)
        except Exception as e:
            msg = str(e).strip()
            paths = f"{shader['vertex_path']} / {shader['fragment_path']}"
            for stage, p in (("vertex_shader", shader["vertex_path"]), ("fragment_shader", shader["fragment_path"])):
                if stage in msg:
                    paths = p
            raise OracleError(f"{paths}: GLSL does not compile or link: {' '.join(msg.split())}")
        self.declared = declared_arrays(shader["vertex"]) | declared_arrays(shader["fragment"])
        self.attributes, self.uniforms = {}, {}
        import moderngl

        for name in self.prog:
            member = self.prog[name]
            if isinstance(member, moderngl.Attribute):
                if not name.startswith("gl_"):
                    self.attributes[name] = member
            elif isinstance(member, moderngl.Uniform):
                if name != ID_OFFSET:
                    self.uniforms[name] = member
            elif isinstance(member, moderngl.UniformBlock):
                raise OracleError(f"{shader['where']}: uniform block {name}: not supported (bind plain uniforms)")
        where = f"{shader['where']}: shader"
        for name in self.attributes:
            if name not in shader["attributes"]:
                raise OracleError(f"{where}.attributes.{name}: the program's attribute {name} is not bound")
        for name in shader["attributes"]:
            if name not in self.attributes:
                warn(f"{where}.attributes.{name}: bound, but not an active attribute of the program")
        for name in self.uniforms:
            if name not in shader["uniforms"]:
                raise OracleError(f"{where}.uniforms.{name}: the program's uniform {name} is not bound")
        for name in shader["uniforms"]:
            if name not in self.uniforms:
                warn(f"{where}.uniforms.{name}: bound, but not an active uniform of the program")
        self.samplers = {}
        unit_no = 0
        for name, (kind, v) in shader["uniforms"].items():
            if name not in self.uniforms:
                continue
            gl_type = GL_TYPES.get(self.uniforms[name].gl_type, ("?", 0))[0]
            if (kind == "sampler") != (gl_type == "sampler2D"):
                raise OracleError(f"{where}.uniforms.{name}: a {gl_type} uniform {'needs' if gl_type == 'sampler2D' else 'cannot take'} a sampler table")
            if kind == "sampler":
                self.samplers[name] = (unit_no, self.sampler_texture(name, v))
                unit_no += 1

    def sampler_texture(self, name, spec):
        """A sampler's texture: decoded per the table (srgb or UNORM), RGBA32F,
        level 0 only, GL's own LINEAR or NEAREST filtering, the given wraps."""
        import os

        gl = self.oracle.gl
        path = os.path.join(self.shader["base"], spec["path"])
        ref = {"image": ("file", path), "what": f"{self.shader['where']}: shader.uniforms.{name}.texture", "srgb": spec["srgb"]}
        v = self.oracle.images.values(ref).astype(np.float32)
        h, w = v.shape[:2]
        t = self.oracle.ctx.texture((w, h), 4, data=np.ascontiguousarray(v).tobytes(), dtype="f4")
        f = gl.NEAREST if spec["nearest"] else gl.LINEAR
        t.filter = (f, f)
        set_wrap(t, *spec["wrap"])
        return t

    def bind_uniforms(self, q):
        where = f"{self.shader['where']}: shader.uniforms"
        for name, u in self.uniforms.items():
            kind, v = self.shader["uniforms"][name]
            gl_type = GL_TYPES.get(u.gl_type, ("?", 0))[0]
            declared = self.declared.get(name)
            at = f"{where}.{name}"
            if kind == "sampler":
                unit_no, _ = self.samplers[name]
                u.value = unit_no
                continue
            if kind == "literal":
                u.write(literal(gl_type, u.array_length, declared, v, at))
                continue
            t, val = q.get(v, at)
            if t.endswith("[]"):
                elem = t[:-2]
                if elem != gl_type:
                    raise OracleError(f"{at}: {v} is an array of {elem}, the uniform a {gl_type}")
                slots = declared or u.array_length
                if len(val) > slots:
                    warn(f"{at}: {len(val)} lights for {slots} slots: the first {slots} are given")
                zero = 0 if elem == "int" else np.zeros(3)
                vals = (list(val) + [zero] * slots)[: u.array_length]
                u.write(b"".join(pack(elem, x, at) for x in vals))
                continue
            if declared is not None:
                raise OracleError(f"{at}: {v} is one {t}, the uniform an array")
            if t != gl_type:
                raise OracleError(f"{at}: {v} is a {t}, the uniform a {gl_type}")
            u.write(pack(t, val, at))

    def attribute_data(self, corners, name, quantity):
        where = f"{self.shader['where']}: shader.attributes.{name}"
        if quantity == "position":
            return corners.position, 3
        if quantity == "normal":
            return corners.normal, 3
        if quantity in ("uv0", "uv1"):
            k = int(quantity[-1])
            if k not in corners.uv:
                raise OracleError(f"{where}: {corners.prim['where']} has no TEXCOORD_{k}")
            return corners.uv[k], 2
        if quantity == "tangent":
            return corners.tangent(True), 4
        return corners.color, 4


def draw_program(oracle, scene, frame):
    """Draws every primitive with the scene's program; returns the triangle count."""
    from .render import DEFAULT_MATERIAL

    key = ("user", scene["path"], scene["shader"]["vertex"], scene["shader"]["fragment"])
    if key not in oracle.programs:
        oracle.programs[key] = Program(oracle, scene["shader"])
    prog = oracle.programs[key]
    ctx = oracle.ctx
    for name, (unit_no, tex) in prog.samplers.items():
        tex.use(location=unit_no)
    offset = 0
    for obj in scene["objects"]:
        for corners in oracle.load(obj["mesh"]):
            if corners.triangles == 0:
                continue
            m = obj["material"] or corners.prim["material"] or DEFAULT_MATERIAL
            model = obj["transform"] @ corners.prim["node"]
            prog.bind_uniforms(Quantities(scene, frame, model, m))
            if ID_OFFSET in prog.prog:
                prog.prog[ID_OFFSET].value = offset
            buffers, content = [], []
            for name, attr in prog.attributes.items():
                data, width = prog.attribute_data(corners, name, scene["shader"]["attributes"][name])
                b = ctx.buffer(np.ascontiguousarray(data, dtype="f4").tobytes())
                buffers.append(b)
                content.append((b, f"{width}f", name))
            vao = ctx.vertex_array(prog.prog, content)
            vao.render(oracle.gl.TRIANGLES)
            vao.release()
            for b in buffers:
                b.release()
            offset += corners.triangles
    return offset
