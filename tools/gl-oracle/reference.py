"""A CPU reference of the same arithmetic in numpy float64, for selftest.py:
one ray per chosen pixel centre (the contract's camera rays, perspective or
orthographic), the nearest hit in [near, far] (MASK cut-outs skipped), its
barycentrics (= GL's perspective-correct weights), and textures.md's
material, sampling and lighting written again in numpy. It reads the scene
and meshes with the oracle's readers but shares none of its GLSL: it
catches a wrong formula in the shaders."""

import math

import numpy as np

from gloracle import camera as cameras
from gloracle.render import DEFAULT_MATERIAL

F32 = np.float32


def wrap(i, n, mode):
    if mode == 33071:
        return min(max(i, 0), n - 1)
    if mode == 33648:
        a = i % (2 * n) - n
        return (n - 1) - (a if a >= 0 else -(1 + a))
    return i % n


def sample(values, ref, uv):
    """tex(t, uv) of textures.md, bilinear mode, on float32 decoded values."""
    if ref["transform"] is not None:
        (a, b, c), (d, e, f) = ref["transform"]
        uv = np.array([a * uv[0] + b * uv[1] + c, d * uv[0] + e * uv[1] + f])
    h, w = values.shape[:2]
    ws, wt = ref["wrap"]
    xs, ys = uv[0] * w, uv[1] * h
    if ref["nearest"]:
        return values[wrap(int(math.floor(ys)), h, wt), wrap(int(math.floor(xs)), w, ws)].astype(np.float64)
    x, y = xs - 0.5, ys - 0.5
    x0, y0 = math.floor(x), math.floor(y)
    fx, fy = x - x0, y - y0

    def t(i, j):
        return values[wrap(j, h, wt), wrap(i, w, ws)].astype(np.float64)

    return (1 - fx) * (1 - fy) * t(x0, y0) + fx * (1 - fy) * t(x0 + 1, y0) + (1 - fx) * fy * t(x0, y0 + 1) + fx * fy * t(x0 + 1, y0 + 1)


def shininess_of(r):
    if r == 0:
        return 1000.0
    a = r * r
    return min(max(2 / (a * a) - 2, 1.0), 1000.0)


def point_lights(scene):
    """(kind, where, Id, Is, spot) per light; an area light as the contract's
    n×n grid of point lights at the cell centres, each Id/n², Is/n²."""
    out = []
    for l in scene["lights"]:
        if l["type"] == "directional":
            out.append(("dir", l["direction"], l["diffuse"], l["specular"], None))
        elif l["type"] == "point":
            out.append(("point", l["position"], l["diffuse"], l["specular"], None))
        elif l["type"] == "spot":
            out.append(("point", l["position"], l["diffuse"], l["specular"], l))
        else:
            n = math.ceil(math.sqrt(l["samples"]))
            for i in range(n):
                for j in range(n):
                    p = l["center"] + ((i + 0.5) / n - 0.5) * l["edge_u"] + ((j + 0.5) / n - 0.5) * l["edge_v"]
                    out.append(("point", p, l["diffuse"] / n**2, l["specular"] / n**2, None))
    return out


def spot(l, P):
    """scene-format.md: t = clamp((cos θ − cos outer) / max(0.001, cos inner − cos outer), 0, 1), t²."""
    axis = l["target"] - l["position"]
    ray = P - l["position"]
    cos_t = np.dot(axis, ray) / (np.linalg.norm(axis) * np.linalg.norm(ray))
    ci, co = math.cos(math.radians(l["inner_cone_deg"])), math.cos(math.radians(l["outer_cone_deg"]))
    t = min(max((cos_t - co) / max(0.001, ci - co), 0.0), 1.0)
    return t * t


def light_sums(scene, P, N, V, s):
    D, S = np.zeros(3), np.zeros(3)
    for kind, where, Id, Is, sp in point_lights(scene):
        L = where if kind == "dir" else (where - P) / np.linalg.norm(where - P)
        f = spot(sp, P) if sp is not None else 1.0
        nl = np.dot(N, L)
        D += Id * f * max(nl, 0.0)
        if nl > 0:
            R = 2 * nl * N - L
            rv = max(np.dot(R, V), 0.0)
            if rv > 0:
                S += Is * f * rv**s
    return D, S


class Reference:
    def __init__(self, oracle, scene, shading):
        self.oracle, self.scene, self.shading = oracle, scene, shading
        self.w, self.h = scene["width"], scene["height"]
        cam = scene["camera"]
        self.view, _ = cameras.matrices(cam, self.w, self.h)
        self.draws = []
        for obj in scene["objects"]:
            for corners in oracle.load(obj["mesh"]):
                if corners.triangles == 0:
                    continue
                m = obj["material"] or corners.prim["material"] or DEFAULT_MATERIAL
                model = obj["transform"] @ corners.prim["node"]
                nm = np.linalg.inv(model[:3, :3]).T
                P = (model[:3, :3] @ corners.position.T).T + model[:3, 3]
                N = (nm @ corners.normal.T).T
                N /= np.linalg.norm(N, axis=1, keepdims=True)
                obj_p = corners.position.reshape(-1, 3, 3)
                ng = (nm @ np.cross(obj_p[:, 1] - obj_p[:, 0], obj_p[:, 2] - obj_p[:, 0]).T).T
                ng /= np.linalg.norm(ng, axis=1, keepdims=True)
                used = {k: v for k, v in m["textures"].items() if shading == "phong" or k in ("base", "kd", "emissive")}
                tex = {k: oracle.images.values(v).astype(F32) for k, v in used.items()}
                T = None
                if "normal" in used:
                    tg = corners.tangent(True)
                    T = np.concatenate([(model[:3, :3] @ tg[:, :3].T).T, tg[:, 3:]], axis=1)
                    T[:, :3] /= np.linalg.norm(T[:, :3], axis=1, keepdims=True)
                self.draws.append({"c": corners, "m": m, "P": P, "N": N, "ng": ng, "T": T, "used": used, "tex": tex})

    def ray(self, i, j):
        cam = self.scene["camera"]
        x = 2 * (i + 0.5) / self.w - 1
        y = 1 - 2 * (j + 0.5) / self.h
        rot = self.view[:3, :3].T
        if cam["projection"] == "orthographic":
            hh = cam["ortho_height"] / 2
            o = cam["position"] + rot @ np.array([x * hh * self.w / self.h, y * hh, 0.0])
            return o, rot @ np.array([0.0, 0.0, -1.0])
        t = math.tan(math.radians(cam["fov_y"]) / 2)
        d = rot @ np.array([x * t * self.w / self.h, y * t, -1.0])
        return cam["position"].astype(np.float64), d  # not normalized: t is eye depth

    def hits(self, o, d):
        """All hits in [near, far] by depth: (depth, draw, triangle, barycentrics)."""
        out = []
        fwd = -self.view[2, :3]
        for k, dr in enumerate(self.draws):
            P = dr["P"].reshape(-1, 3, 3)
            e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
            p = np.cross(d, e2)
            det = np.einsum("ij,ij->i", e1, p)
            ok = np.abs(det) > 1e-14
            inv = np.where(ok, 1 / np.where(ok, det, 1), 0)
            s = o - P[:, 0]
            u = np.einsum("ij,ij->i", s, p) * inv
            q = np.cross(s, e1)
            v = (q @ d) * inv
            t = np.einsum("ij,ij->i", e2, q) * inv
            depth = t * np.dot(d, fwd)
            cam = self.scene["camera"]
            good = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (depth >= cam["near"]) & (depth <= cam["far"])
            for tri in np.nonzero(good)[0]:
                out.append((depth[tri], k, int(tri), np.array([1 - u[tri] - v[tri], u[tri], v[tri]])))
        out.sort(key=lambda h: h[0])
        return out

    def pixel(self, i, j):
        """(rgb, global triangle id, |alpha − cutoff|) or None for the background."""
        o, d = self.ray(i, j)
        for depth, k, tri, b in self.hits(o, d):
            dr = self.draws[k]
            r = self.shade(dr, tri, b, o)
            if r is None:
                continue  # cut out
            rgb, margin = r
            tid = sum(x["c"].triangles for x in self.draws[:k]) + tri
            return rgb, tid, margin
        return None

    def view_vector(self, P, o):
        cam = self.scene["camera"]
        if cam["projection"] == "orthographic":
            v = cam["position"] - cam["target"]
        else:
            v = cam["position"] - P
        return v / np.linalg.norm(v)

    def terms_untextured(self, m, vc):
        if m["kind"] == "phong":
            return m["ka"], m["kd"], m["ks"], m["shininess"], True, True
        c = m["base_color"][:3] * vc[:3]
        metal = m["metallic"]
        sp = m["specular"]
        F = np.minimum(m["f0"] * sp["color_factor"], 1) * sp["factor"] if sp else np.full(3, m["f0"])
        Ka, Kd, Ks, s = c, c * (1 - metal), F * (1 - metal) + c * metal, shininess_of(m["roughness"])
        x = m["extras"]
        return x.get("ka", Ka), x.get("kd", Kd), x.get("ks", Ks), x.get("shininess", s), "ka" not in x, "kd" not in x

    def shade(self, dr, tri, b, o):
        c, m, scene = dr["c"], dr["m"], self.scene
        idx = [3 * tri, 3 * tri + 1, 3 * tri + 2]
        P = b @ dr["P"][idx]
        uv = {k: b @ v[idx] for k, v in c.uv.items()}
        gltf = m["kind"] == "gltf"
        vcs = c.color[idx] if gltf else np.ones((3, 4))
        ng = dr["ng"][tri]
        flip = -1.0 if m["double_sided"] and np.dot(ng, self.view_vector(b @ dr["P"][idx], o)) < 0 else 1.0
        vc = vcs.mean(axis=0) if self.shading == "flat" else b @ vcs

        def tex(key):
            if key not in dr["used"]:
                return np.ones(4)
            ref = dr["used"][key]
            return sample(dr["tex"][key], ref, uv[ref["set"]])

        base = tex("kd" if not gltf else "base")
        a = base[3] if not gltf else m["base_color"][3] * base[3] * vc[3]
        cutoff = m["alpha_cutoff"]
        if cutoff is not None and a < cutoff:
            return None
        margin = abs(a - cutoff) if cutoff is not None else 1.0
        if self.shading == "phong":
            if not gltf:
                Ka, Kd, Ks, s = m["ka"] * base[:3], m["kd"] * base[:3], m["ks"] * tex("ks")[:3], m["shininess"]
                E = m["emissive"] * tex("emissive")[:3]
            else:
                col = m["base_color"][:3] * base[:3] * vc[:3]
                mr = tex("mr")
                metal, rough = m["metallic"] * mr[2], m["roughness"] * mr[1]
                ao = 1 + m["occlusion_strength"] * (tex("occlusion")[0] - 1)
                E = m["emissive"] * tex("emissive")[:3] * m["emissive_strength"]
                F = np.full(3, m["f0"])
                if m["specular"]:
                    F = np.minimum(m["f0"] * m["specular"]["color_factor"] * tex("specular_color")[:3], 1) * m["specular"]["factor"] * tex("specular")[3]
                Ka, Kd, Ks, s = col * ao, col * (1 - metal), F * (1 - metal) + col * metal, shininess_of(rough)
                x = m["extras"]
                Ka, Kd, Ks, s = x.get("ka", Ka), x.get("kd", Kd), x.get("ks", Ks), x.get("shininess", s)
            N = b @ dr["N"][idx]
            N /= np.linalg.norm(N)
            if dr["T"] is not None:
                t4 = b @ dr["T"][idx]
                T = t4[:3] - N * np.dot(N, t4[:3])
                T /= np.linalg.norm(T)
                B = np.cross(N, T) * np.sign(t4[3])
                sc = m.get("normal_scale", 1.0) if gltf else 1.0
                n = (2 * tex("normal")[:3] - 1) * [sc, sc, 1]
                N = n[0] * T + n[1] * B + n[2] * N
                N /= np.linalg.norm(N)
            N = N * flip
            D, S = light_sums(scene, P, N, self.view_vector(P, o), s)
            return E + Ka * scene["ambient"] + Kd * D + Ks * S, margin

        def lit(Pk, Nk, vck):
            Ka, Kd, Ks, s, ta, td = self.terms_untextured(m, vck)
            D, S = light_sums(scene, Pk, Nk, self.view_vector(Pk, o), s)
            adt = (Ka * scene["ambient"] if ta else 0) + (Kd * D if td else 0)
            adu = (0 if ta else Ka * scene["ambient"]) + (0 if td else Kd * D)
            return np.array([adt + np.zeros(3), adu + np.zeros(3), Ks * S])

        if self.shading == "flat":
            sums = lit(dr["P"][idx].mean(axis=0), flip * ng, vcs.mean(axis=0))
        else:
            sums = sum(b[k] * lit(dr["P"][idx[k]], flip * dr["N"][idx[k]], vcs[k]) for k in range(3))
        E = m["emissive"] * tex("emissive")[:3] * (m["emissive_strength"] if gltf else 1.0)
        return E + base[:3] * sums[0] + sums[1] + sums[2], margin
