"""The GL side: a headless EGL context (moderngl), float32 targets, the
scene's meshes drawn unindexed (one vertex per triangle corner, so that
MikkTSpace's per-corner tangents fit and gl_PrimitiveID is the triangle's
index), with the built-in programs of glsl.py or the scene's own program
(usershader.py)."""

import numpy as np

from . import NO_TRIANGLE, OracleError, warn
from . import camera as cameras
from . import glsl, tangents
from .gltf import derived_normals, read_gltf
from .images import Images

SLOTS = {
    # glTF material textures
    "base": 0,
    "mr": 1,
    "occlusion": 2,
    "emissive": 3,
    "normal": 4,
    "specular": 5,
    "specular_color": 6,
    # TOML material textures
    "kd": 0,
    "ks": 5,
}
N_SLOTS = 7
MODEL_KIND = {"flat": 0, "gouraud": 1, "phong": 2}
DEFAULT_MATERIAL = {
    "kind": "phong",
    "ka": np.full(3, 0.8),
    "kd": np.full(3, 0.8),
    "ks": np.zeros(3),
    "shininess": 32.0,
    "emissive": np.zeros(3),
    "textures": {},
    "alpha_cutoff": None,
    "double_sided": False,
    "name": "the default material",
}


def f32(m):
    return tuple(float(x) for x in np.asarray(m, dtype=np.float64).T.flatten())


class Corners:
    """A primitive's attributes per triangle corner (float32 rows)."""

    def __init__(self, prim):
        tris = prim["triangles"]
        c = tris.reshape(-1)
        pos = prim["positions"]
        nrm = prim["normals"] if prim["normals"] is not None else derived_normals(pos, tris)
        self.prim = prim
        self.count = len(c)
        self.triangles = len(tris)
        self.position = pos[c]
        self.normal = nrm[c]
        self.mesh_normals = nrm
        self.uv = {k: v[c] for k, v in prim["uvs"].items()}
        self.color = prim["colors"][c] if prim["colors"] is not None else np.ones((len(c), 4))
        self.given_tangent = prim["tangents"][c] if prim["tangents"] is not None else None
        self._mikk = None

    def tangent(self, needed):
        if self.given_tangent is not None:
            return self.given_tangent
        if not needed:
            return np.tile([1.0, 0.0, 0.0, 1.0], (self.count, 1))
        if self._mikk is None:
            if 0 not in self.prim["uvs"]:
                raise OracleError(f"{self.prim['where']}: a normal map without TANGENT needs TEXCOORD_0 for MikkTSpace")
            self._mikk = tangents.corner_tangents(
                self.prim["positions"], self.mesh_normals, self.prim["uvs"][0], self.prim["triangles"], self.prim["where"]
            )
        return self._mikk


class Oracle:
    def __init__(self, texel_override=None):
        import moderngl

        self.gl = moderngl
        self.ctx = moderngl.create_standalone_context(backend="egl", require=450)
        self.programs = {}
        self.meshes = {}
        self.images = Images(texel_override)
        self.textures = {}
        self.warned = set()
        self.dummy = self.ctx.texture((1, 1), 4, data=np.ones(4, dtype="f4").tobytes(), dtype="f4")

    def set_texel_override(self, folder):
        """Another texel-override folder: the decoded images are read again."""
        if folder != self.images.override:
            for t, _ in self.textures.values():
                t.release()
            self.textures = {}
            self.images = Images(folder)

    def renderer(self):
        info = self.ctx.info
        return f"{info['GL_RENDERER']} | {info['GL_VERSION']}"

    def program(self, shading):
        if "builtin" not in self.programs:
            self.programs["builtin"] = self.ctx.program(vertex_shader=glsl.VS, geometry_shader=glsl.GS, fragment_shader=glsl.FS)
        return self.programs["builtin"]

    def load(self, path):
        if path not in self.meshes:
            self.meshes[path] = [Corners(p) for p in read_gltf(path)]
        return self.meshes[path]

    def texture(self, ref):
        """The GL texture of ref's decoded values (RGBA32F, texelFetch only)."""
        key = (ref["image"], ref["srgb"])
        if key not in self.textures:
            v = self.images.values(ref).astype(np.float32)
            h, w = v.shape[:2]
            t = self.ctx.texture((w, h), 4, data=np.ascontiguousarray(v).tobytes(), dtype="f4")
            t.filter = (self.gl.NEAREST, self.gl.NEAREST)
            t.repeat_x = t.repeat_y = False
            self.textures[key] = (t, (w, h))
        return self.textures[key]

    # -- one frame ---------------------------------------------------------

    def targets(self, w, h, bg):
        ctx = self.ctx
        t = {
            "colour": ctx.texture((w, h), 4, dtype="f4"),
            "ids": ctx.texture((w, h), 1, dtype="f4"),
            "excluded": ctx.texture((w, h), 1, dtype="f4"),
            "scratch_c": ctx.texture((w, h), 4, dtype="f4"),
            "scratch_i": ctx.texture((w, h), 1, dtype="f4"),
            "depth": ctx.depth_renderbuffer((w, h)),
        }
        t["fbo"] = ctx.framebuffer(color_attachments=[t["colour"], t["ids"], t["excluded"]], depth_attachment=t["depth"])
        t["flags"] = ctx.framebuffer(color_attachments=[t["scratch_c"], t["scratch_i"], t["excluded"]], depth_attachment=t["depth"])
        for name, value in (("colour", (*bg, 1.0)), ("ids", (-1.0,) * 4), ("excluded", (0.0,) * 4)):
            f = ctx.framebuffer(color_attachments=[t[name]])
            f.use()
            f.clear(*[float(x) for x in value])
            f.release()
        return t

    def render(self, scene, shading=None, width=None, height=None):
        """Returns (rgb float32 (h, w, 3), ids uint32 (h, w), excluded bool
        (h, w) or None when the scene has no textures), row 0 at the top."""
        shading = shading or scene["shading"]
        w, h = width or scene["width"], height or scene["height"]
        cam = scene["camera"]
        view, proj = cameras.matrices(cam, w, h)
        ctx = self.ctx
        bg = scene["background"]
        t = self.targets(w, h, bg)
        depth_fbo = ctx.framebuffer(depth_attachment=t["depth"])
        depth_fbo.use()
        depth_fbo.clear(depth=1.0)
        depth_fbo.release()
        ctx.viewport = (0, 0, w, h)
        ctx.enable_only(self.gl.DEPTH_TEST)
        ctx.depth_func = "<"
        frame = {"scene": scene, "w": w, "h": h, "view": view, "proj": proj, "shading": shading}
        if scene["shader"] is not None:
            from .usershader import draw_program

            textured = False
            t["fbo"].use()
            offset = draw_program(self, scene, frame)
        else:
            offset, textured = self.draw_builtin(scene, frame, t)
        if offset >= 1 << 24:
            raise OracleError("more than 2^24 triangles: ids do not fit the float target")
        ctx.finish()
        fbo = t["fbo"]
        rgb = np.frombuffer(fbo.read(components=4, dtype="f4", attachment=0), dtype="f4").reshape(h, w, 4)[::-1, :, :3]
        tri = np.frombuffer(fbo.read(components=1, dtype="f4", attachment=1), dtype="f4").reshape(h, w)[::-1]
        exc = np.frombuffer(fbo.read(components=1, dtype="f4", attachment=2), dtype="f4").reshape(h, w)[::-1]
        tri_ids = np.where(tri < 0, NO_TRIANGLE, tri.astype(np.int64)).astype(np.uint32)
        for k in ("fbo", "flags", "colour", "ids", "excluded", "scratch_c", "scratch_i", "depth"):
            t[k].release()
        depth_fbo.release()
        excluded = np.ascontiguousarray(exc > 0.5) if textured else None
        return np.ascontiguousarray(rgb), np.ascontiguousarray(tri_ids), excluded

    def draw_builtin(self, scene, frame, t):
        ctx = self.ctx
        shading = frame["shading"]
        cam = scene["camera"]
        rows, n = cameras.light_rows(scene["lights"])
        lights = ctx.buffer(rows.tobytes())
        lights.bind_to_storage_buffer(0)
        prog = self.program(shading)

        def put(name, value):
            if name in prog:
                prog[name].value = value

        def put_array(name, values, fmt):
            if name in prog:
                u = prog[name]
                prog[name].write(np.array(values[: u.array_length], dtype=fmt).tobytes())

        put("n_lights", n)
        put("eye", tuple(cam["position"]))
        put("ortho", 1 if cam["projection"] == "orthographic" else 0)
        vd = cam["position"] - cam["target"]
        put("view_dir", tuple(vd / np.linalg.norm(vd)))
        put("ia", tuple(scene["ambient"]))
        put("view_proj", f32(frame["proj"] @ frame["view"]))
        put("model_kind", MODEL_KIND[shading])
        put_array("t_img", list(range(N_SLOTS)), "i4")

        # draws: (object, corners, material)
        draws = []
        for obj in scene["objects"]:
            for corners in self.load(obj["mesh"]):
                if corners.triangles == 0:
                    draws.append((obj, corners, None))
                    continue
                own = corners.prim["material"]
                m = obj["material"] or own or DEFAULT_MATERIAL
                draws.append((obj, corners, m))
        textured = any(m is not None and m["textures"] for _, _, m in draws)
        if textured and scene["texture_filter"] != "bilinear":
            raise OracleError(
                f"{scene['path']}: render.texture_filter: the oracle implements the bilinear mode only "
                '(set texture_filter = "bilinear" for a cross-check)'
            )

        offset = 0
        passes = [(0, t["fbo"])] + ([(1, t["flags"])] if textured else [])
        for flag_pass, fbo in passes:
            fbo.use()
            ctx.depth_func = "<" if flag_pass == 0 else "<="
            ctx.depth_mask = flag_pass == 0
            put("flag_pass", flag_pass)
            offset = 0
            for obj, corners, m in draws:
                if m is None:
                    continue
                self.draw_primitive(prog, put, put_array, obj, corners, m, shading, offset)
                offset += corners.triangles
        ctx.depth_mask = True
        lights.release()
        return offset, textured

    def set_material(self, put, put_array, m, corners, shading):
        kind = m["kind"]
        put("mat_kind", 0 if kind == "phong" else 1)
        put("double_sided", 1 if m["double_sided"] else 0)
        if kind == "phong":
            put("use_vc", 0)
            put("m_ka", tuple(m["ka"]))
            put("m_kd", tuple(m["kd"]))
            put("m_ks", tuple(m["ks"]))
            put("m_emissive", tuple(m["emissive"]))
            put("m_shininess", float(m["shininess"]))
            put("x_on", (0, 0, 0, 0))
            cutoff = m["alpha_cutoff"]
        else:
            put("use_vc", 1)
            put("g_base", tuple(m["base_color"]))
            put("g_metallic", m["metallic"])
            put("g_roughness", m["roughness"])
            put("g_occlusion", m["occlusion_strength"])
            put("g_normal_scale", m["normal_scale"])
            put("g_emissive", tuple(m["emissive"]))
            put("g_emissive_strength", m["emissive_strength"])
            put("g_f0", float(m["f0"]))
            sp = m["specular"]
            put("g_spec", 1 if sp else 0)
            put("g_spec_factor", sp["factor"] if sp else 1.0)
            put("g_spec_color", tuple(sp["color_factor"]) if sp else (1.0, 1.0, 1.0))
            x = m["extras"]
            put("x_on", tuple(1 if k in x else 0 for k in ("ka", "kd", "ks", "shininess")))
            put("x_ka", tuple(x.get("ka", np.zeros(3))))
            put("x_kd", tuple(x.get("kd", np.zeros(3))))
            put("x_ks", tuple(x.get("ks", np.zeros(3))))
            put("x_shininess", float(x.get("shininess", 1.0)))
            cutoff = m["alpha_cutoff"]
            if m["alpha_mode"] == "BLEND" and m["name"] not in self.warned:
                self.warned.add(m["name"])
                warn(f"{m['name']}: alphaMode BLEND is rendered as MASK at 0.5 (textures.md); not part of the cross-check")
        put("alpha_test", 1 if cutoff is not None else 0)
        put("cutoff", float(cutoff) if cutoff is not None else 0.0)

        # textures: flat and Gouraud use only the base colour (kd) and emissive ones
        used = dict(m["textures"])
        if shading != "phong":
            used = {k: v for k, v in used.items() if k in ("base", "kd", "emissive")}
        on = [0] * N_SLOTS
        sets, tfs, size, wraps, nearest = [0] * N_SLOTS, [0] * N_SLOTS, [(1, 1)] * N_SLOTS, [(10497, 10497)] * N_SLOTS, [0] * N_SLOTS
        row0, row1 = [(1.0, 0.0, 0.0)] * N_SLOTS, [(0.0, 1.0, 0.0)] * N_SLOTS
        for k in range(N_SLOTS):
            self.dummy.use(location=k)
        for key, ref in used.items():
            s = SLOTS[key]
            if ref["set"] not in corners.uv:
                raise OracleError(f"{corners.prim['where']}: {m['name']}: its {key} texture reads TEXCOORD_{ref['set']}, which the mesh has not")
            tex, (tw, th) = self.texture(ref)
            tex.use(location=s)
            on[s], sets[s], size[s], wraps[s], nearest[s] = 1, ref["set"], (tw, th), ref["wrap"], 1 if ref["nearest"] else 0
            if ref["transform"] is not None:
                tfs[s] = 1
                row0[s], row1[s] = ref["transform"]
        put_array("t_on", on, "i4")
        put_array("t_set", sets, "i4")
        put_array("t_tf", tfs, "i4")
        put_array("t_row0", row0, "f4")
        put_array("t_row1", row1, "f4")
        put_array("t_size", size, "i4")
        put_array("t_wrap", wraps, "i4")
        put_array("t_nearest", nearest, "i4")
        return "normal" in used

    def draw_primitive(self, prog, put, put_array, obj, corners, m, shading, offset):
        ctx = self.ctx
        model = obj["transform"] @ corners.prim["node"]
        put("model", f32(model))
        put("normal_matrix", f32(np.linalg.inv(model[:3, :3]).T))
        put("id_offset", offset)
        normal_mapped = self.set_material(put, put_array, m, corners, shading)
        n = corners.count
        cols = [
            ("in_pos", corners.position, 3),
            ("in_normal", corners.normal, 3),
            ("in_tangent", corners.tangent(normal_mapped), 4),
            ("in_color", corners.color, 4),
        ]
        for k in range(4):
            cols.append((f"in_uv{k}", corners.uv.get(k, np.zeros((n, 2))), 2))
        buffers, content = [], []
        for name, data, width in cols:
            if name not in prog:
                continue
            b = ctx.buffer(np.ascontiguousarray(data, dtype="f4").tobytes())
            buffers.append(b)
            content.append((b, f"{width}f", name))
        vao = ctx.vertex_array(prog, content)
        vao.render(self.gl.TRIANGLES)
        vao.release()
        for b in buffers:
            b.release()
