#!/usr/bin/env python3
"""The oracle's own checks, without glint: exit 0 when all pass, 1 when one
fails (3 when GL or a package is missing).

  selftest.py [--cases DIR] [--step N]

1. texture, spot and ortho cases (make_cases.py): the GL image against the
   numpy float64 reference (reference.py) at a grid of pixel centres, per
   shading model: same triangle, colour within 1e-4 (not at edges, not at
   NEAREST boundaries or alpha cutoffs);
2. the spot falloff at known angles against the formula; t = 1 at the
   inner cone, 0 at the outer;
3. an orthographic camera's projection of a known point to its pixel;
4. the lecture's Phong and Gouraud programs in GL against the oracle's
   built-in Phong and Gouraud, 1e-5 on interior pixels (light at the eye
   for Phong, so [N·L > 0] does not matter; Ks = 0 for Gouraud);
5. the shader cases: all render; the checker and the sampler against the
   reference's UVs; discard shows what is behind;
6. line numbers kept by the dialect rewrite; compare's textured rule.
"""

import argparse
import math
import os
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from gloracle import NO_TRIANGLE, OracleError  # noqa: E402
from gloracle.compare import compare, edge_mask  # noqa: E402
from gloracle.scene import read_scene  # noqa: E402

FAILS = []


def check(ok, what):
    print(f"{'ok  ' if ok else 'FAIL'} {what}", flush=True)
    if not ok:
        FAILS.append(what)


def reference_cases(orc, cases_dir, manifest, step):
    from reference import Reference

    for case in manifest["cases"]:
        if case["models"] is None:
            continue
        if "mikktspace" in case["needs"]:
            from gloracle import tangents

            if not tangents.available():
                print(f"skip {case['name']}: pymikktspace is not installed (install_mikktspace.sh)")
                continue
        scene = read_scene(os.path.join(cases_dir, case["scene"]))
        for model in case["models"]:
            rgb, ids, exc = orc.render(scene, model)
            ref = Reference(orc, scene, model)
            edge = edge_mask(ids)
            worst, n, bad_ids, where = 0.0, 0, 0, None
            for j in range(step // 2, scene["height"], step):
                for i in range(step // 2, scene["width"], step):
                    if edge[j, i] or (exc is not None and exc[j, i]):
                        continue
                    r = ref.pixel(i, j)
                    if r is None:
                        bad_ids += ids[j, i] != NO_TRIANGLE
                        continue
                    colour, tid, margin = r
                    if margin < 1e-4:
                        continue
                    if tid != ids[j, i]:
                        bad_ids += 1
                        continue
                    d = float(np.abs(colour - rgb[j, i]).max())
                    n += 1
                    if d > worst:
                        worst, where = d, (i, j, list(np.round(colour, 6)), list(np.round(rgb[j, i].astype(float), 6)))
            check(n >= 25 and worst <= 1e-4 and bad_ids == 0,
                  f"{case['name']} {model}: GL vs numpy at {n} pixel centres, max {worst:.2e}, {bad_ids} other triangles"
                  + (f" (worst at {where})" if worst > 1e-4 else ""))


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def spot_angles(orc, tmp, cases_dir):
    from gloracle import camera as cameras

    ci, co = math.cos(math.radians(10.0)), math.cos(math.radians(30.0))
    check(abs(cameras.spot_factor(ci, ci, co) - 1.0) < 1e-15 and cameras.spot_factor(co, ci, co) == 0.0,
          "spot falloff: t² = 1 at the inner cone, 0 at the outer")
    t = (math.cos(math.radians(20.0)) - co) / (ci - co)
    check(abs(cameras.spot_factor(math.cos(math.radians(20.0)), ci, co) - t * t) < 1e-15, "spot falloff at 20° is t² of the spec")
    w, h = 200, 21  # odd: the middle row's centres lie on y = 0
    scene = (
        f"[render]\nwidth = {w}\nheight = {h}\n"
        '[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\nprojection = "orthographic"\northo_height = 0.4\n'
        '[[lights]]\ntype = "spot"\nposition = [0.0, 0.0, 1.0]\ntarget = [0.0, 0.0, 0.0]\ninner_cone_deg = 10.0\nouter_cone_deg = 30.0\n'
        'diffuse = [1.0, 1.0, 1.0]\nspecular = [0.0, 0.0, 0.0]\n'
        '[materials.white]\nkd = [1.0, 1.0, 1.0]\nka = [0.0, 0.0, 0.0]\n'
        f'[[objects]]\nmesh = "{os.path.join(cases_dir, "floor.glb")}"\nmaterial = "white"\n'
    )
    write(os.path.join(tmp, "spot.toml"), scene)
    s = read_scene(os.path.join(tmp, "spot.toml"))
    rgb, ids, _ = orc.render(s, "phong")
    hw = 0.2 * w / h  # half the view's width (ortho_height 0.4)
    for deg in (5.0, 10.0, 20.0, 29.0, 40.0):
        x_want = math.tan(math.radians(deg))
        i = int(round((x_want / hw + 1) / 2 * w - 0.5))
        x = (2 * (i + 0.5) / w - 1) * hw
        th = math.atan(x)
        tt = min(max((math.cos(th) - co) / (ci - co), 0.0), 1.0)
        want = tt * tt * math.cos(th)
        got = float(rgb[h // 2, i, 0])
        check(abs(got - want) < 1e-5, f"spot at θ = {math.degrees(th):.3f}°: GL {got:.6f}, formula t²·cos θ = {want:.6f}")


def ortho_point(orc, tmp):
    from glb_writer import Glb

    w, h = 160, 120
    p = np.array([0.37, -0.21, 0.5])
    eye, target = np.array([1.0, 0.5, 4.0]), np.zeros(3)
    f = (target - eye) / np.linalg.norm(target - eye)
    s = np.cross(f, [0, 1, 0])
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    r = 0.02  # a small square around p in the camera's plane
    quad = np.array([p - r * s - r * u, p + r * s - r * u, p + r * s + r * u, p - r * s + r * u])
    g = Glb()
    g.mesh([{"positions": quad, "normals": np.tile(-f, (4, 1)), "triangles": np.array([[0, 1, 2], [0, 2, 3]])}])
    g.write(os.path.join(tmp, "dot.glb"))
    write(os.path.join(tmp, "ortho.toml"),
          f"[render]\nwidth = {w}\nheight = {h}\n[camera]\nposition = {[float(x) for x in eye]}\ntarget = [0.0, 0.0, 0.0]\n"
          'projection = "orthographic"\northo_height = 2.0\n[[objects]]\nmesh = "dot.glb"\n')
    rgb, ids, _ = orc.render(read_scene(os.path.join(tmp, "ortho.toml")), "phong")
    ys, xs = np.nonzero(ids != NO_TRIANGLE)
    e = np.array([s @ (p - eye), u @ (p - eye)])
    px = (e[0] / (1.0 * w / h) + 1) / 2 * w
    py = (1 - e[1] / 1.0) / 2 * h
    cx, cy = xs.mean() + 0.5, ys.mean() + 0.5
    check(len(xs) > 0 and abs(cx - px) < 0.5 and abs(cy - py) < 0.5,
          f"ortho: the point {[float(x) for x in p]} projects to pixel ({px:.2f}, {py:.2f}); GL's square centred at ({cx:.2f}, {cy:.2f})")


def lecture_vs_builtin(orc, tmp, cases_dir):
    sphere = os.path.join(cases_dir, "shader-sphere.glb")
    sh = os.path.join(cases_dir, "shaders")
    common = ('[render]\nwidth = 160\nheight = 120\n[camera]\nposition = [0.0, 0.0, 3.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n'
              '[ambient]\nintensity = [0.25, 0.25, 0.25]\n')
    phong_mat = '[materials.orange]\nka = [1.0, 0.3, 0.0]\nkd = [1.0, 0.3, 0.0]\nks = [0.8, 0.8, 0.8]\nshininess = 20.0\n'
    phong = (common + '[[lights]]\ntype = "point"\nposition = [0.0, 0.0, 3.2]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1.0, 1.0, 1.0]\n'
             + phong_mat + f'[[objects]]\nmesh = "{sphere}"\nmaterial = "orange"\nrotation_axis = [1.0, 1.0, 0.0]\nrotation_degrees = 25.0\n')
    phong_prog = (f'[shader]\nvertex = "{sh}/phong.vert"\nfragment = "{sh}/phong.frag"\n'
                  '[shader.attributes]\naVertexPosition = "position"\naVertexNormal = "normal"\n'
                  '[shader.uniforms]\nuMVMMatrix = "model_view"\nuPMMatrix = "projection"\nuNMatrix = "normal_matrix"\n'
                  'uLightSourcePosition = "light0_position_model"\nIa = "ambient"\nIs = "light0_specular"\nId = "light0_diffuse"\n'
                  'Ka = "material_ka"\nKs = "material_ks"\nKd = "material_kd"\ns = "material_shininess"\n')
    gour_mat = '[materials.orange]\nka = [1.0, 0.3, 0.0]\nkd = [1.0, 0.3, 0.0]\n'
    gour = (common + '[[lights]]\ntype = "directional"\ndirection = [0.3, 0.5, 1.0]\ndiffuse = [0.8, 0.8, 0.8]\n'
            + gour_mat + f'[[objects]]\nmesh = "{sphere}"\nmaterial = "orange"\n')
    gour_prog = (f'[shader]\nvertex = "{sh}/gouraud.vert"\nfragment = "{sh}/gouraud.frag"\n'
                 '[shader.attributes]\naVertexPosition = "position"\naVertexNormal = "normal"\n'
                 '[shader.uniforms]\nuMVMatrix = "model_view"\nuPMatrix = "projection"\nuNMatrix = "normal_matrix"\n'
                 'L = "light0_direction_eye"\nIa = "ambient"\nIp = "light0_diffuse"\nKa = "material_ka"\nKd = "material_kd"\n')
    for name, base, prog, model in (("phong", phong, phong_prog, "phong"), ("gouraud", gour, gour_prog, "gouraud")):
        write(os.path.join(tmp, f"b-{name}.toml"), base)
        write(os.path.join(tmp, f"l-{name}.toml"), base + prog)
        b_rgb, b_ids, _ = orc.render(read_scene(os.path.join(tmp, f"b-{name}.toml")), model)
        l_rgb, l_ids, _ = orc.render(read_scene(os.path.join(tmp, f"l-{name}.toml")))
        c = compare(l_rgb, l_ids, b_rgb, b_ids, 1e-5)
        check(c["pass"] and c["interior_shown"] > 2000,
              f"the lecture's {name} program vs the built-in {name}: {c['interior_shown']} interior pixels, max {c['interior_max']:.2e}"
              + ("" if c["pass"] else f" ({c['why']})"))


def shader_cases(orc, cases_dir, manifest):
    from reference import Reference, sample

    for case in manifest["cases"]:
        if case["models"] is not None:
            continue
        scene = read_scene(os.path.join(cases_dir, case["scene"]))
        rgb, ids, _ = orc.render(scene)
        shown = int((ids != NO_TRIANGLE).sum())
        check(shown > 2000 and np.isfinite(rgb).all(), f"{case['name']}: renders ({shown} pixels on a triangle)")
        if case["name"] in ("shader-checker", "shader-texture", "shader-discard"):
            ref = Reference(orc, scene, "phong")
            edge = edge_mask(ids)
            worst, n, holes = 0.0, 0, 0
            for j in range(2, scene["height"], 4):
                for i in range(2, scene["width"], 4):
                    if edge[j, i]:
                        continue
                    hits = ref.hits(*ref.ray(i, j))
                    if not hits:
                        continue
                    _, k, tri, b = hits[0]
                    c = ref.draws[k]["c"]
                    uv = b @ c.uv[0][[3 * tri, 3 * tri + 1, 3 * tri + 2]]
                    if case["name"] == "shader-checker":
                        kk = (math.floor(uv[0] * 5.0) + math.floor(uv[1] * 5.0)) % 2
                        if min(abs(uv[0] * 5 - round(uv[0] * 5)), abs(uv[1] * 5 - round(uv[1] * 5))) < 1e-4:
                            continue
                        want = np.array([0.9, 0.9, 0.85]) if kk == 0 else np.array([0.1, 0.2, 0.5])
                    elif case["name"] == "shader-texture":
                        kind, spec = scene["shader"]["uniforms"]["uTex"]
                        path = os.path.join(cases_dir, spec["path"])
                        vals = orc.images.values({"image": ("file", path), "what": path, "srgb": True}).astype(np.float32)
                        t = sample(vals, {"transform": None, "wrap": spec["wrap"], "nearest": False}, uv)[:3]
                        N = ref.draws[k]["N"][3 * tri]
                        want = t * (0.3 + 0.7 * max(float(N @ np.array([0.0, 0.6, 0.8])), 0.0))
                    else:
                        cc = uv * 3.0 - np.floor(uv * 3.0) - 0.5
                        hole = cc @ cc < 0.09
                        if abs(cc @ cc - 0.09) < 1e-4 or k != 0:
                            continue
                        holes += hole
                        if hole:
                            check_ok = ids[j, i] != tri
                            if not check_ok:
                                worst = max(worst, 1.0)
                            continue
                        want = np.array([uv[0], uv[1], 0.6])
                    d = float(np.abs(rgb[j, i] - want).max())
                    worst, n = max(worst, d), n + 1
            extra = f", {holes} hole pixels show what is behind" if case["name"] == "shader-discard" else ""
            check(n > 100 and worst < 1e-4, f"{case['name']}: GL vs numpy at {n} pixel centres, max {worst:.2e}{extra}")


def dialects(orc):
    from gloracle.usershader import translate

    bad = {
        "es100": "attribute vec3 a;\nvoid main() {\n  gl_Position = vec4(a, 1.0);\n  oops = 1;\n}\n",
        "es100 #version 100": "#version 100\nattribute vec3 a;\nvoid main() {\n  oops = 1;\n}\n",
        "es300": "#version 300 es\nin vec3 a;\nvoid main() {\n  oops = 1;\n}\n",
        "330": "#version 330 core\nin vec3 a;\n\nvoid main() {\n  oops = 1;\n}\n",
    }
    for name, src in bad.items():
        want = src.split("\n").index("  oops = 1;") + 1
        fs = "#version 330 core\nout vec4 o;\nvoid main() { o = vec4(1.0); }\n"
        try:
            orc.ctx.program(vertex_shader=translate(src, "vertex", "x.vert"), fragment_shader=translate(fs, "fragment", "x.frag"))
            got = None
        except Exception as e:
            import re

            m = re.search(r"0:(\d+)\(\d+\): error", str(e))
            got = int(m.group(1)) if m else str(e)
        check(got == want, f"dialect {name}: the error is reported at line {got}, the source's line {want}")


def texel_override(orc, tmp, cases_dir):
    """--texel-override: the JPEG's texels come from DIR/<glb>.images0.png;
    without that file the render is refused."""
    from PIL import Image

    from gloracle.gltf import Gltf
    from gloracle.render import Oracle

    scene = read_scene(os.path.join(cases_dir, "tex-jpeg.toml"))
    over = os.path.join(tmp, "override")
    os.makedirs(over, exist_ok=True)
    try:
        Oracle.set_texel_override(orc, over)
        orc.render(scene, "phong")
        check(False, "texel override: a JPEG without its override PNG is refused")
    except OracleError as e:
        check("tex-jpeg.glb.images0.png" in str(e), f"texel override: a JPEG without its override PNG is refused ({e})")
    g = Gltf(os.path.join(cases_dir, "tex-jpeg.glb"))
    import io

    decoded = np.asarray(Image.open(io.BytesIO(g.view_bytes(g.doc["images"][0]["bufferView"], "image"))).convert("RGB")).copy()
    base_rgb, _, _ = (Oracle.set_texel_override(orc, None), orc.render(scene, "phong"))[1]
    Image.fromarray(decoded).save(os.path.join(over, "tex-jpeg.glb.images0.png"))
    Oracle.set_texel_override(orc, over)
    same_rgb, _, _ = orc.render(scene, "phong")
    decoded[:, :, 0] = 255 - decoded[:, :, 0]
    Image.fromarray(decoded).save(os.path.join(over, "tex-jpeg.glb.images0.png"))
    Oracle.set_texel_override(orc, None)
    Oracle.set_texel_override(orc, over)
    other_rgb, _, _ = orc.render(scene, "phong")
    Oracle.set_texel_override(orc, None)
    check(np.array_equal(base_rgb, same_rgb) and float(np.abs(other_rgb[..., 0] - base_rgb[..., 0]).max()) > 0.1,
          "texel override: the PNG of the same texels renders the same image, changed texels change it")


def missing_binding(orc, tmp, cases_dir):
    sh = os.path.join(cases_dir, "shaders")
    write(os.path.join(tmp, "unbound.toml"),
          f'[render]\nwidth = 32\nheight = 24\n[[objects]]\nmesh = "{cases_dir}/shader-sphere.glb"\n'
          f'[shader]\nvertex = "{sh}/rim.vert"\nfragment = "{sh}/rim.frag"\n'
          '[shader.attributes]\nposition = "position"\nnormal = "normal"\n'
          '[shader.uniforms]\nmvp = "model_view_projection"\nmodel = "model"\nnworld = "world_normal_matrix"\n'
          'eye = "camera_position"\nbase = [0.2, 0.3, 0.6]\nrim_color = [1.0, 0.8, 0.3]\n')
    try:
        orc.render(read_scene(os.path.join(tmp, "unbound.toml")))
        check(False, "[shader]: an unbound uniform is an error naming it")
    except OracleError as e:
        check("rim_power" in str(e), f"[shader]: an unbound uniform is an error naming it ({e})")


def excluded_mask(orc, tmp):
    """Pixels whose centres fall on NEAREST texel boundaries (u·W = 2i + 1
    exactly), and an alpha equal to the cutoff, are all marked Excluded."""
    from glb_writer import Glb, plane
    from make_cases import png_bytes

    w, h = 8, 6
    for label, tex, extra in (
        ("nearest", np.full((4, 16, 4), 200), {"mag": 9728}),
        ("cutoff", np.concatenate([np.full((4, 4, 3), 200), np.full((4, 4, 1), 128)], axis=2), {}),
    ):
        g = Glb()
        p = plane(1.0)
        info = {"index": g.texture(g.image(png_bytes(tex)), g.sampler(10497, 10497, extra.get("mag")))}
        more = {"alphaMode": "MASK", "alphaCutoff": 128 / 255} if label == "cutoff" else {}
        p["material"] = g.material({"pbrMetallicRoughness": {"baseColorTexture": info, "metallicFactor": 0.0}, **more})
        g.mesh([p])
        g.write(os.path.join(tmp, f"ex-{label}.glb"))
        write(os.path.join(tmp, f"ex-{label}.toml"),
              f'[render]\nwidth = {w}\nheight = {h}\ntexture_filter = "bilinear"\n'
              '[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nprojection = "orthographic"\northo_height = 1.5\n'
              f"[[objects]]\nmesh = \"ex-{label}.glb\"\n")  # the plane spans the view's width 2 exactly
        rgb, ids, exc = orc.render(read_scene(os.path.join(tmp, f"ex-{label}.toml")), "phong")
        check(exc is not None and int(exc.sum()) == w * h, f"Excluded: {label}: {int(exc.sum()) if exc is not None else None} of {w * h} pixels marked")


def compare_rules():
    h, w = 40, 50
    ids = np.zeros((h, w), dtype=np.uint32)
    a = np.full((h, w, 3), 0.5, dtype=np.float32)
    b = a.copy()
    b[20, 20] += 1.5e-3
    check(compare(a, ids, b, ids, textured=True)["pass"] and not compare(a, ids, b, ids)["pass"],
          "compare: 1.5e-3 passes the textured rule (2e-3), fails the contract's (1e-3)")
    b[20, 20] += 1e-3
    check(not compare(a, ids, b, ids, textured=True)["pass"], "compare: 2.5e-3 fails the textured rule")
    exc = np.zeros((h, w), dtype=bool)
    exc[20, 20] = True
    c = compare(a, ids, b, ids, excluded=exc, textured=True)
    check(c["pass"] and c["excluded"] == 1, "compare: an excluded pixel (NEAREST boundary / cutoff) is counted, not compared")
    exc[:2, :] = True
    check(not compare(a, ids, b, ids, excluded=exc, textured=True)["pass"], "compare: excluded pixels over 0.1 % of the image fail")


def main(argv):
    ap = argparse.ArgumentParser(description="the GL oracle's self-checks")
    ap.add_argument("--cases", help="a folder written by make_cases.py (default: a new temporary one)")
    ap.add_argument("--step", type=int, default=6, help="pixel grid step of the reference checks")
    args = ap.parse_args(argv)
    import json

    from gloracle.render import Oracle

    try:
        orc = Oracle()
    except Exception as e:
        print(f"selftest: no OpenGL: {e}", file=sys.stderr)
        return 3
    with tempfile.TemporaryDirectory() as tmp:
        cases = args.cases
        if cases is None:
            import make_cases

            cases = os.path.join(tmp, "cases")
            if make_cases.main([cases]) != 0:
                return 1
        with open(os.path.join(cases, "cases.json")) as f:
            manifest = json.load(f)
        try:
            compare_rules()
            dialects(orc)
            excluded_mask(orc, tmp)
            texel_override(orc, tmp, cases)
            missing_binding(orc, tmp, cases)
            spot_angles(orc, tmp, cases)
            ortho_point(orc, tmp)
            lecture_vs_builtin(orc, tmp, cases)
            shader_cases(orc, cases, manifest)
            reference_cases(orc, cases, manifest, args.step)
        except OracleError as e:
            check(False, f"oracle error: {e}")
    print(f"{len(FAILS)} failed" if FAILS else "all passed")
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
