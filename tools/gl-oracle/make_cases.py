#!/usr/bin/env python3
"""Writes the oracle's cross-check cases into a folder: scenes with the spec
keys only (scene-format.md, textures.md, shaders.md), their .glb meshes
(glb_writer.py), PNG textures (Pillow; 16-bit ones with pypng), GLSL
programs, and cases.json, the manifest that tests/gl_oracle.rs reads.

  make_cases.py OUT_DIR [--lecture SEED.md]

The lecture's two WebGL programs are the repository's verbatim copies in
scenes/shaders/{gouraud,phong}.{vert,frag}, written to OUT_DIR/shaders/. Where
the lecture itself is at hand (--lecture SEED.md, $GLINT_LECTURE, or
shared/seed/illumination-lecture.md beside the checkout), the copies are first
checked against its code blocks, byte for byte.

Manifest (cases.json): {"version": 1, "cases": [case, ...]}, each case
  name        file stem; the scene is "<name>.toml" in OUT_DIR
  scene       the scene's path relative to OUT_DIR
  checks      what the case shows
  backends    ["raytrace", "raster"]
  models      the shading models to run (["flat", "gouraud", "phong"]), or
              null for a [shader] scene (shading does not apply)
  rule        "textured" (textures.md: 2e-3, NEAREST / cutoff pixels
              counted, not compared, under 0.1 %) or "contract" (1e-3)
  tolerance   2e-3 or 1e-3
  width, height
  needs       extra requirements: "mikktspace" (a mesh without TANGENT under
              a normal map), "texel_override" (a JPEG: both sides need the
              same decoded texels)
  texel_overrides  for "texel_override": the PNG file names the oracle
              looks for in --texel-override DIR (README, "Texel overrides")
"""

import argparse
import io
import json
import math
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from glb_writer import U8, U16, FLOAT, Glb, plane, uv_sphere  # noqa: E402

W, H = 160, 120
MODELS = ["flat", "gouraud", "phong"]
HERE = os.path.dirname(os.path.abspath(__file__))


def png_bytes(rgba8):
    from PIL import Image

    a = np.asarray(rgba8, dtype=np.uint8)
    mode = {2: "L", 3: "RGB", 4: "RGBA"}[a.shape[2]] if a.ndim == 3 else "L"
    buf = io.BytesIO()
    Image.fromarray(a if a.ndim == 2 or a.shape[2] != 2 else a, mode).save(buf, "PNG")
    return buf.getvalue()


def png16_bytes(rgb16):
    import png

    a = np.asarray(rgb16, dtype=np.uint16)
    h, w, c = a.shape
    buf = io.BytesIO()
    png.Writer(w, h, greyscale=False, alpha=c == 4, bitdepth=16).write(buf, a.reshape(h, w * c).tolist())
    return buf.getvalue()


def jpeg_bytes(rgb8):
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.asarray(rgb8, dtype=np.uint8), "RGB").save(buf, "JPEG", quality=90)
    return buf.getvalue()


# textures (8-bit values, row 0 at the top)
def grid4():
    """4×4 distinct colours, opaque."""
    rng = np.random.default_rng(4)
    c = rng.integers(20, 236, size=(4, 4, 3))
    return np.concatenate([c, np.full((4, 4, 1), 255)], axis=2)


def checker(n=8, a=(230, 200, 40), b=(40, 70, 200)):
    out = np.zeros((n, n, 4), dtype=int)
    for j in range(n):
        for i in range(n):
            out[j, i, :3] = a if (i + j) % 2 == 0 else b
            out[j, i, 3] = 255
    return out


def gradient(w=16, h=8):
    """Smooth colours, for filtering checks away from discontinuities."""
    x = np.linspace(0, 1, w)[None, :]
    y = np.linspace(0, 1, h)[:, None]
    r = 30 + 200 * x + 0 * y
    g = 40 + 180 * y + 0 * x
    b = 200 - 150 * x * y
    return np.stack([r, g, b, np.full((h, w), 255.0)], axis=2).round().astype(int)


def alpha_pattern(n=8):
    """Opaque colour with alpha 0 / 255 in blobs (MASK cut-outs)."""
    c = gradient(n, n)
    yy, xx = np.mgrid[0:n, 0:n]
    c[..., 3] = np.where(((xx // 2 + yy // 2) % 2 == 0) | ((xx == 3) & (yy == 4)), 255, 0)
    c[2, 2, 3] = 160  # one partly transparent texel
    return c


LIGHTS = """[[lights]]
type = "directional"
direction = [0.3, 0.4, 1.0]
diffuse = [0.7, 0.7, 0.7]
specular = [0.6, 0.6, 0.6]
"""


def render(extra=""):
    return f'[render]\nwidth = {W}\nheight = {H}\nbackground = [0.05, 0.05, 0.08]\ntexture_filter = "bilinear"\n{extra}'


def camera(pos=(0.0, 0.0, 3.2), target=(0.0, 0.0, 0.0), fov=40.0, extra=""):
    return f"[camera]\nposition = {list(pos)}\ntarget = {list(target)}\nfov_y = {fov}\n{extra}"


AMBIENT = "[ambient]\nintensity = [0.25, 0.25, 0.25]\n"


def obj(mesh, material=None, translation=None, scale=None, axis=None, degrees=None):
    s = f'[[objects]]\nmesh = "{mesh}"\n'
    if material:
        s += f'material = "{material}"\n'
    if translation is not None:
        s += f"translation = {list(translation)}\n"
    if scale is not None:
        s += f"scale = {list(scale)}\n"
    if axis is not None:
        s += f"rotation_axis = {list(axis)}\nrotation_degrees = {degrees}\n"
    return s


def pbr(base=None, metallic=0.0, roughness=0.5, factor=(1.0, 1.0, 1.0, 1.0), **more):
    m = {"pbrMetallicRoughness": {"baseColorFactor": list(factor), "metallicFactor": metallic, "roughnessFactor": roughness}}
    if base is not None:
        m["pbrMetallicRoughness"]["baseColorTexture"] = base
    m.update(more)
    return m


class Cases:
    def __init__(self, out):
        self.out = out
        self.cases = []
        os.makedirs(out, exist_ok=True)
        os.makedirs(os.path.join(out, "shaders"), exist_ok=True)

    def file(self, name, data):
        path = os.path.join(self.out, name)
        with open(path, "wb" if isinstance(data, bytes) else "w") as f:
            f.write(data)

    def add(self, name, toml, checks, textured=True, models=MODELS, needs=(), overrides=()):
        self.file(f"{name}.toml", toml)
        case = {
            "name": name,
            "scene": f"{name}.toml",
            "checks": checks,
            "backends": ["raytrace", "raster"],
            "models": list(models) if models is not None else None,
            "rule": "textured" if textured else "contract",
            "tolerance": 2e-3 if textured else 1e-3,
            "width": W,
            "height": H,
            "needs": list(needs),
        }
        if overrides:
            case["texel_overrides"] = list(overrides)
        self.cases.append(case)

    def manifest(self):
        self.file("cases.json", json.dumps({"version": 1, "cases": self.cases}, indent=1) + "\n")


# --------------------------------------------------------------------------
# Texture cases

def textured_plane(c, name, material, uv_min=(0.0, 0.0), uv_max=(1.0, 1.0), uv1=None, n=1, extra_prims=()):
    g = Glb()
    m = material(g)
    p = plane(1.0, uv_min, uv_max, n, uv1)
    p["material"] = g.material(m)
    g.mesh([p, *extra_prims])
    g.write(os.path.join(c.out, f"{name}.glb"))


def texture_cases(c):
    scene = render() + camera() + AMBIENT + LIGHTS
    for label, ws, wt in (
        ("repeat", 10497, 10497),
        ("clamp", 33071, 33071),
        ("mirror", 33648, 33648),
        ("mixed", 10497, 33648),
    ):
        name = f"tex-wrap-{label}"

        def mat(g, ws=ws, wt=wt):
            return pbr({"index": g.texture(g.image(png_bytes(grid4())), g.sampler(ws, wt))})

        textured_plane(c, name, mat, (-1.25, -0.75), (2.25, 1.6))
        c.add(name, scene + obj(f"{name}.glb"), f"wrap S/T = {ws}/{wt} on a plane with UVs in [-1.25, 2.25] x [-0.75, 1.6]")

    # sRGB (base colour) vs linear (occlusion) decode of the same image
    name = "tex-srgb-linear"
    g = Glb()
    img = g.image(png_bytes(gradient()))
    t = g.texture(img, g.sampler())
    left = plane(0.7)
    left["positions"] = left["positions"] + [-0.75, 0, 0]
    left["material"] = g.material(pbr({"index": t}))
    right = plane(0.7)
    right["positions"] = right["positions"] + [0.75, 0, 0]
    right["material"] = g.material(pbr(None, factor=(0.9, 0.9, 0.9, 1.0), occlusionTexture={"index": t, "strength": 1.0}))
    g.mesh([left, right])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, render() + camera() + "[ambient]\nintensity = [0.8, 0.8, 0.8]\n" + obj(f"{name}.glb"),
          "one image as sRGB base colour (left) and as linear occlusion under ambient light only (right)")

    # KHR_texture_transform (offset, rotation, scale, and texCoord override)
    name = "tex-transform"

    def mat(g):
        tt = {"offset": [0.3, -0.2], "rotation": 0.6, "scale": [1.7, 0.8]}
        return pbr({"index": g.texture(g.image(png_bytes(gradient())), g.sampler()), "extensions": {"KHR_texture_transform": tt}})

    textured_plane(c, name, mat)
    c.add(name, scene + obj(f"{name}.glb"), "KHR_texture_transform: offset (0.3, -0.2), rotation 0.6, scale (1.7, 0.8), REPEAT")

    name = "tex-nearest"

    def mat(g):
        return pbr({"index": g.texture(g.image(png_bytes(grid4())), g.sampler(10497, 33071, 9728))})

    textured_plane(c, name, mat, (-0.3, 0.1), (1.4, 0.9))
    c.add(name, scene + obj(f"{name}.glb"), "magFilter NEAREST (9728): texel (floor(u·W), floor(v·H)); boundary pixels counted, not compared")

    # MASK cut-outs over a second plane
    name = "tex-mask"
    g = Glb()
    front = plane(1.0)
    front["material"] = g.material(
        pbr({"index": g.texture(g.image(png_bytes(alpha_pattern())), g.sampler())}, alphaMode="MASK", alphaCutoff=0.4)
    )
    back = plane(1.4)
    back["positions"] = back["positions"] + [0, 0, -0.6]
    back["uv"] = {0: back["uv"][0]}
    back["material"] = g.material(pbr(None, factor=(0.3, 0.8, 0.4, 1.0)))
    g.mesh([front, back])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, scene + obj(f"{name}.glb", axis=[0, 1, 0], degrees=15.0),
          "alphaMode MASK, cutoff 0.4: cut-outs show the plane behind; one texel of alpha 160/255")

    # normal map tilting the normal by a known angle (30° toward +T)
    for label, with_tangent in (("tangent", True), ("mikktspace", False)):
        name = f"tex-normal-map-{label}"
        g = Glb()
        th = math.radians(30.0)
        n = np.array([math.sin(th), 0.0, math.cos(th)])
        t16 = np.tile(np.round((n * 0.5 + 0.5) * 65535), (4, 4, 1))
        p = plane(1.0)
        if not with_tangent:
            p["tangents"] = None
        p["material"] = g.material(pbr(None, factor=(0.8, 0.8, 0.8, 1.0), roughness=0.6,
                                       normalTexture={"index": g.texture(g.image(png16_bytes(t16)), g.sampler())}))
        g.mesh([p])
        g.write(os.path.join(c.out, f"{name}.glb"))
        light = '[[lights]]\ntype = "directional"\ndirection = [0.0, 0.0, 1.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [0.0, 0.0, 0.0]\n'
        c.add(name, render() + camera() + AMBIENT + light + obj(f"{name}.glb"),
              f"a 16-bit normal map tilting N by 30° toward +T ({'TANGENT given' if with_tangent else 'MikkTSpace tangents'}); "
              "phong: N·L = cos 30° under a light along +z",
              needs=() if with_tangent else ("mikktspace",))

    name = "tex-emission"

    def mat(g):
        em = {"index": g.texture(g.image(png_bytes(checker(4, (250, 120, 30), (20, 30, 90)))), g.sampler())}
        return pbr({"index": g.texture(g.image(png_bytes(gradient())), g.sampler())}, emissiveTexture=em,
                   emissiveFactor=[0.6, 0.5, 0.4], extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 1.5}})

    textured_plane(c, name, mat)
    c.add(name, scene + obj(f"{name}.glb", axis=[1, 0, 0], degrees=-25.0),
          "emissive texture (sRGB) × emissiveFactor × KHR_materials_emissive_strength 1.5, per pixel in every model")

    name = "tex-vertex-colors"
    g = Glb()
    img = g.texture(g.image(png_bytes(gradient())), g.sampler())
    prims = []
    for k, (comp, norm, width) in enumerate(((U8, True, 4), (U16, True, 3), (FLOAT, False, 3))):
        p = plane(0.45, n=2)
        p["positions"] = p["positions"] + [-1.0 + k * 1.0, 0, 0]
        m = len(p["positions"])
        rng = np.random.default_rng(k)
        col = rng.uniform(0.2, 1.0, size=(m, width))
        if width == 4:
            col[:, 3] = 1.0
        scale = {U8: 255, U16: 65535, FLOAT: 1}[comp]
        values = np.round(col * scale) if comp != FLOAT else col
        p["colors"] = (values, comp, norm)
        p["material"] = g.material(pbr({"index": img}, factor=(1.0, 0.9, 0.8, 1.0)))
        prims.append(p)
    g.mesh(prims)
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, scene + obj(f"{name}.glb"),
          "COLOR_0 as normalized u8 VEC4, normalized u16 VEC3 and float VEC3, times base colour texture and factor; "
          "flat uses the mean of the corners")

    name = "tex-texcoord1"
    g = Glb()
    img = g.image(png_bytes(gradient()))
    a = plane(0.7, uv1=((1.0, 0.0), (0.0, 1.0)))
    a["positions"] = a["positions"] + [-0.75, 0, 0]
    a["material"] = g.material(pbr({"index": g.texture(img, g.sampler()), "texCoord": 1}))
    b = plane(0.7, uv1=((0.0, 1.0), (2.0, 0.0)))
    b["positions"] = b["positions"] + [0.75, 0, 0]
    b["material"] = g.material(pbr({"index": g.texture(img, g.sampler()), "texCoord": 0,
                                    "extensions": {"KHR_texture_transform": {"texCoord": 1, "offset": [0.1, 0.0]}}}))
    g.mesh([a, b])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, scene + obj(f"{name}.glb"), "TEXCOORD_1 by texCoord (left) and by KHR_texture_transform's texCoord override (right)")

    name = "tex-specular-ior"
    g = Glb()
    spec_tex = gradient(8, 8)
    spec_tex[..., 3] = np.linspace(80, 255, 8).round().astype(int)[None, :]
    sp = g.texture(g.image(png_bytes(spec_tex)), g.sampler())
    spc = g.texture(g.image(png_bytes(checker(4, (255, 200, 150), (150, 200, 255)))), g.sampler())
    s1 = uv_sphere(0.75)
    s1["positions"] = s1["positions"] + [-0.85, 0, 0]
    s1["material"] = g.material(pbr(None, factor=(0.5, 0.2, 0.1, 1.0), roughness=0.35, extensions={
        "KHR_materials_specular": {"specularFactor": 0.8, "specularColorFactor": [1.0, 0.6, 0.3],
                                   "specularTexture": {"index": sp}, "specularColorTexture": {"index": spc}},
        "KHR_materials_ior": {"ior": 2.2}}))
    s2 = uv_sphere(0.75)
    s2["positions"] = s2["positions"] + [0.85, 0, 0]
    s2["material"] = g.material(pbr(None, factor=(0.2, 0.4, 0.6, 1.0), roughness=0.3, extensions={"KHR_materials_ior": {"ior": 1.33}}))
    g.mesh([s1, s2])
    g.write(os.path.join(c.out, f"{name}.glb"))
    point = '[[lights]]\ntype = "point"\nposition = [1.0, 2.0, 4.0]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1.0, 1.0, 1.0]\n'
    c.add(name, render() + camera() + AMBIENT + point + obj(f"{name}.glb"),
          "KHR_materials_specular (factor, colour factor, both textures) with KHR_materials_ior 2.2; ior 1.33 alone")

    name = "tex-pbr-maps"

    def mat(g):
        m = pbr({"index": g.texture(g.image(png_bytes(checker(4))), g.sampler())}, metallic=0.9, roughness=0.8,
                occlusionTexture={"index": g.texture(g.image(png_bytes(gradient(4, 4)[..., ::-1])), g.sampler()), "strength": 0.7})
        mr = gradient(8, 8)
        m["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {"index": g.texture(g.image(png_bytes(mr)), g.sampler())}
        return m

    textured_plane(c, name, mat)
    c.add(name, render() + camera() + AMBIENT + point + obj(f"{name}.glb", axis=[1, 0, 0], degrees=-20.0),
          "metallicRoughness texture (b metallic, g roughness) and occlusion with strength 0.7, per texel")

    name = "tex-double-sided"
    g = Glb()
    img = g.texture(g.image(png_bytes(gradient())), g.sampler())
    a = plane(0.7)
    a["positions"] = a["positions"] + [-0.75, 0, 0]
    a["triangles"] = a["triangles"][:, ::-1]  # clockwise from +z: its back faces the camera
    a["normals"] = -a["normals"]
    a["material"] = g.material(pbr({"index": img}, doubleSided=True))
    b = plane(0.7)
    b["positions"] = b["positions"] + [0.75, 0, 0]
    b["triangles"] = b["triangles"][:, ::-1]
    b["normals"] = -b["normals"]
    b["material"] = g.material(pbr({"index": img}, doubleSided=False))
    g.mesh([a, b])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, scene + obj(f"{name}.glb", axis=[0, 1, 0], degrees=20.0),
          "planes seen from behind: doubleSided true (left, ng and N negated) vs false (right, the lecture's rule)")

    name = "tex-sphere-models"
    g = Glb()
    s = uv_sphere(1.0, 20, 10)
    s["material"] = g.material(pbr({"index": g.texture(g.image(png_bytes(checker(8))), g.sampler())}, roughness=0.45,
                                   emissiveFactor=[0.1, 0.05, 0.0]))
    g.mesh([s])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, render() + camera() + AMBIENT + point + obj(f"{name}.glb", axis=[1, 1, 0], degrees=30.0),
          "a textured sphere: flat (face lighting, GL_MODULATE), Gouraud (AD and S interpolated apart), phong per texel")

    name = "tex-no-material-extras"
    g = Glb()
    a = plane(0.7)
    a["positions"] = a["positions"] + [-0.75, 0, 0]
    b = plane(0.7)
    b["positions"] = b["positions"] + [0.75, 0, 0]
    b["material"] = g.material(pbr({"index": g.texture(g.image(png_bytes(gradient())), g.sampler())},
                                   extras={"kd": [0.2, 0.5, 0.9], "ks": [0.5, 0.5, 0.5], "shininess": 12.0}))
    g.mesh([a, b])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, render() + camera() + AMBIENT + point + obj(f"{name}.glb"),
          "a primitive without material (the default Kd 0.8) and extras kd/ks/shininess over a base colour texture "
          "(the texture still colours Ka only)")

    # TOML material with every texture key
    name = "tex-toml-material"
    c.file("toml-kd.png", png_bytes(alpha_pattern()))
    c.file("toml-ks.png", png_bytes(gradient(8, 8)))
    th = math.radians(20.0)
    c.file("toml-normal.png", png_bytes(np.tile(np.round((np.array([0.0, math.sin(th), math.cos(th)]) * 0.5 + 0.5) * 255), (2, 2, 1)).astype(int)))
    c.file("toml-emissive.png", png_bytes(checker(2, (200, 60, 0), (0, 0, 0))))
    g = Glb()
    p = plane(1.0, (0.0, 0.0), (2.0, 2.0))
    back = plane(1.4)
    back["positions"] = back["positions"] + [0, 0, -0.5]
    g.mesh([p])
    g.write(os.path.join(c.out, f"{name}.glb"))
    g = Glb()
    g.mesh([back])
    g.write(os.path.join(c.out, f"{name}-back.glb"))
    mat = (
        '[materials.tex]\nkd = [0.9, 0.8, 0.7]\nka = [0.5, 0.5, 0.5]\nks = [0.6, 0.6, 0.6]\nshininess = 24.0\n'
        'kd_texture = "toml-kd.png"\nks_texture = "toml-ks.png"\nnormal_texture = "toml-normal.png"\n'
        'emissive = [0.5, 0.5, 0.5]\nemissive_texture = "toml-emissive.png"\nalpha_cutoff = 0.5\n'
        '[materials.grey]\nkd = [0.5, 0.5, 0.5]\n'
    )
    c.add(name, render() + camera() + AMBIENT + point + mat + obj(f"{name}.glb", "tex") + obj(f"{name}-back.glb", "grey"),
          "a TOML material with kd_texture (alpha cut at 0.5), ks_texture, normal_texture, emissive_texture; REPEAT on TEXCOORD_0")

    # WebP (lossless, so every decoder gives the same texels) by EXT_texture_webp
    name = "tex-webp"
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(checker(8, (240, 90, 60), (30, 160, 120)).astype(np.uint8), "RGBA").save(buf, "WEBP", lossless=True)
    g = Glb()
    p = plane(1.0, (0.0, 0.0), (1.5, 1.5))
    fallback = g.image(png_bytes(grid4()))
    p["material"] = g.material(pbr({"index": g.texture(fallback, g.sampler(), webp_image=g.image(buf.getvalue(), "image/webp"))}))
    g.mesh([p])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, scene + obj(f"{name}.glb"), "a lossless WebP by EXT_texture_webp (preferred over the PNG fallback source)")

    # JPEG: both sides need the same decoded texels
    name = "tex-jpeg"
    rng = np.random.default_rng(7)
    jp = np.clip(gradient(16, 16)[..., :3] + rng.integers(-30, 30, size=(16, 16, 3)), 0, 255)
    g = Glb()
    p = plane(1.0)
    p["material"] = g.material(pbr({"index": g.texture(g.image(jpeg_bytes(jp), "image/jpeg"), g.sampler())}))
    g.mesh([p])
    g.write(os.path.join(c.out, f"{name}.glb"))
    c.add(name, scene + obj(f"{name}.glb"), "a JPEG base colour texture, compared with the same decoded texels on both sides",
          needs=("texel_override",), overrides=(f"{name}.glb.images0.png",))


# --------------------------------------------------------------------------
# Spot light and orthographic camera (untextured: the contract's rule)

def light_camera_cases(c):
    g = Glb()
    p = plane(2.0, n=8)
    p["uv"] = {}
    g.mesh([p])
    g.write(os.path.join(c.out, "floor.glb"))
    g = Glb()
    s = uv_sphere(0.6, 24, 12)
    g.mesh([s])
    g.write(os.path.join(c.out, "ball.glb"))
    mats = '[materials.matte]\nkd = [0.8, 0.8, 0.8]\nks = [0.5, 0.5, 0.5]\nshininess = 20.0\n[materials.red]\nkd = [0.8, 0.2, 0.1]\nks = [0.6, 0.6, 0.6]\nshininess = 40.0\n'
    spot = (
        '[[lights]]\ntype = "spot"\nposition = [0.0, 0.0, 2.5]\ntarget = [0.3, 0.2, 0.0]\n'
        'inner_cone_deg = 12.0\nouter_cone_deg = 25.0\ndiffuse = [0.9, 0.85, 0.7]\n'
        '[[lights]]\ntype = "spot"\nposition = [-2.0, 1.5, 1.5]\ntarget = [-0.8, -0.4, 0.0]\n'
        'inner_cone_deg = 0.0\nouter_cone_deg = 18.0\ndiffuse = [0.1, 0.3, 0.8]\nspecular = [0.4, 0.4, 0.9]\n'
    )
    scene = render() + camera((0.0, -1.5, 3.5), fov=50.0) + "[ambient]\nintensity = [0.05, 0.05, 0.05]\n" + spot + mats
    c.add("spot-light", scene + obj("floor.glb", "matte") + obj("ball.glb", "red", translation=[0.9, 0.6, 0.6]),
          "spot lights: full inside inner_cone_deg, t² falloff in the band, zero outside; inner 0 on the second",
          textured=False)
    ortho = render() + camera((1.5, 1.0, 4.0), (0.0, 0.0, 0.0), extra='projection = "orthographic"\northo_height = 3.0\nnear = 1.0\nfar = 9.0\n')
    point = '[[lights]]\ntype = "point"\nposition = [2.0, 2.0, 3.0]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1.0, 1.0, 1.0]\n'
    c.add("ortho-camera", ortho + AMBIENT + point + mats + obj("floor.glb", "matte", axis=[1, 0, 0], degrees=-60.0)
          + obj("ball.glb", "red", translation=[0.2, 0.3, 0.5]),
          "orthographic camera, ortho_height 3, near 1 / far 9; V = normalize(position - target) everywhere",
          textured=False)


# --------------------------------------------------------------------------
# [shader] programs

LECTURE_FILES = ("gouraud.vert", "gouraud.frag", "phong.vert", "phong.frag")


def lecture_programs(seed):
    """The four programs of the lecture's 'Shading in WebGL' section:
    Gouraud vertex, Gouraud fragment, Phong vertex, Phong fragment, read from
    the repository's copies; checked against the lecture when `seed` names it."""
    shaders = os.path.normpath(os.path.join(HERE, "../../scenes/shaders"))
    copies = []
    for name in LECTURE_FILES:
        with open(os.path.join(shaders, name), encoding="utf-8") as f:
            copies.append(f.read())
    if seed is None:
        return copies
    with open(seed, encoding="utf-8") as f:
        text = f.read()
    blocks = re.findall(r"```\n(.*?)```", text, re.S)
    glsl = [b for b in blocks if "gl_Position" in b or "gl_FragColor" in b]
    if len(glsl) != 4:
        raise SystemExit(f"{seed}: expected the lecture's 4 GLSL blocks, found {len(glsl)}")
    for name, copy, block in zip(LECTURE_FILES, copies, glsl):
        if copy != block:
            raise SystemExit(f"scenes/shaders/{name}: not a verbatim copy of the lecture's block in {seed}")
    return copies


TOON_VERT = """// GLSL ES 1.00 (WebGL 1): toon bands, world-space lighting
attribute vec3 aPos;
attribute vec3 aNormal;
uniform mat4 uModel;
uniform mat4 uViewProj;
uniform mat3 uWorldNormal;
varying vec3 vNormal;
void main() {
    vNormal = uWorldNormal * aNormal;
    gl_Position = uViewProj * uModel * vec4(aPos, 1.0);
}
"""
TOON_FRAG = """precision mediump float;
uniform vec3 uLightDir;
uniform vec3 uColor;
uniform float uBands;
varying vec3 vNormal;
void main() {
    float nl = max(dot(normalize(vNormal), normalize(uLightDir)), 0.0);
    float band = floor(nl * uBands + 0.5) / uBands;
    gl_FragColor = vec4(uColor * (0.2 + 0.8 * band), 1.0);
}
"""
RIM_VERT = """#version 300 es
in vec3 position;
in vec3 normal;
uniform mat4 mvp;
uniform mat4 model;
uniform mat3 nworld;
out vec3 n_world;
out vec3 p_world;
void main() {
    n_world = nworld * normal;
    p_world = (model * vec4(position, 1.0)).xyz;
    gl_Position = mvp * vec4(position, 1.0);
}
"""
RIM_FRAG = """#version 300 es
precision highp float;
in vec3 n_world;
in vec3 p_world;
uniform vec3 eye;
uniform vec3 base;
uniform vec3 rim_color;
uniform float rim_power;
out vec4 frag;
void main() {
    vec3 N = normalize(n_world);
    vec3 V = normalize(eye - p_world);
    float rim = pow(1.0 - max(dot(N, V), 0.0), rim_power);
    frag = vec4(base * max(dot(N, V), 0.0) + rim_color * rim, 1.0);
}
"""
CHECKER_VERT = """#version 330
layout(location = 0) in vec3 pos;
in vec2 uv;
uniform mat4 mvp;
out vec2 v_uv;
void main() {
    v_uv = uv;
    gl_Position = mvp * vec4(pos, 1.0);
}
"""
CHECKER_FRAG = """#version 330
in vec2 v_uv;
uniform float freq;
uniform vec3 colors[2];
out vec4 color;
void main() {
    // a procedural checker: no texture
    float k = mod(floor(v_uv.x * freq) + floor(v_uv.y * freq), 2.0);
    color = vec4(mix(colors[0], colors[1], k), 1.0);
}
"""
DISCARD_VERT = """attribute vec3 aPos;
attribute vec2 aUV;
uniform mat4 uMVP;
varying vec2 vUV;
void main() {
    vUV = aUV;
    gl_Position = uMVP * vec4(aPos, 1.0);
}
"""
DISCARD_FRAG = """precision mediump float;
varying vec2 vUV;
uniform bool uInvert;
void main() {
    vec2 c = fract(vUV * 3.0) - 0.5;
    bool hole = dot(c, c) < 0.09;
    if (hole != uInvert) {
        discard;
    }
    gl_FragColor = vec4(vUV, 0.6, 1.0);
}
"""
FLAT_VERT = """#version 300 es
in vec3 p;
in vec3 n;
uniform mat4 mvp;
uniform mat3 nm;
flat out vec3 face_color;
out float shade;
void main() {
    // flat: each triangle takes its last (provoking) vertex's colour
    face_color = 0.5 + 0.5 * normalize(p);
    shade = 0.6 + 0.4 * normalize(nm * n).z;
    gl_Position = mvp * vec4(p, 1.0);
}
"""
FLAT_FRAG = """#version 300 es
precision mediump float;
flat in vec3 face_color;
in float shade;
out vec4 o;
void main() {
    o = vec4(face_color * shade, 1.0);
}
"""
LOOP_VERT = """#version 330 core
in vec3 position;
in vec3 normal;
uniform mat4 model;
uniform mat4 view_projection;
uniform mat3 world_normal_matrix;
out vec3 P;
out vec3 N;
void main() {
    P = (model * vec4(position, 1.0)).xyz;
    N = normalize(world_normal_matrix * normal);
    gl_Position = view_projection * vec4(P, 1.0);
}
"""
LOOP_FRAG = """#version 330 core
#define MAX_LIGHTS 4
in vec3 P;
in vec3 N;
uniform int count;
uniform vec3 positions[MAX_LIGHTS];
uniform vec3 diffuse[MAX_LIGHTS];
uniform int types[MAX_LIGHTS];
uniform vec3 kd;
uniform vec3 ia;
out vec4 color;
void main() {
    vec3 n = normalize(N);
    vec3 sum = kd * ia;
    for (int i = 0; i < count; ++i) {
        if (types[i] != 1) continue;           // point lights only
        vec3 L = normalize(positions[i] - P);
        sum += kd * diffuse[i] * max(dot(n, L), 0.0);
    }
    color = vec4(sum, 1.0);
}
"""
TEX_VERT = """attribute vec3 aPos;
attribute vec2 aUV;
attribute vec3 aNormal;
uniform mat4 uMVP;
uniform mat3 uN;
varying vec2 vUV;
varying vec3 vN;
void main() {
    vUV = aUV;
    vN = uN * aNormal;
    gl_Position = uMVP * vec4(aPos, 1.0);
}
"""
TEX_FRAG = """precision mediump float;
uniform sampler2D uTex;
uniform vec3 uL;
varying vec2 vUV;
varying vec3 vN;
void main() {
    vec3 c = texture2D(uTex, vUV).rgb;
    gl_FragColor = vec4(c * (0.3 + 0.7 * max(dot(normalize(vN), uL), 0.0)), 1.0);
}
"""

DERIV_VERT = """#version 330
layout(location = 0) in vec3 pos;
uniform mat4 mvp;
out vec2 v_uv;
void main() {
    v_uv = pos.xy;  // the plane's own coordinates: no texture coordinates needed
    gl_Position = mvp * vec4(pos, 1.0);
}
"""
AA_CHECKER_FRAG = """#version 330
in vec2 v_uv;
uniform float freq;
uniform vec3 colors[2];
out vec4 color;
// a checker whose edges blend over one pixel: fwidth on a perspective varying
float stripe(float u, float w) {
    float t = 0.25 - abs(fract(u + 0.25) - 0.5);
    return clamp(2.0 * t / max(w, 1e-6), -1.0, 1.0);
}
void main() {
    vec2 uv = v_uv * (0.5 * freq);
    vec2 w = fwidth(uv);
    float k = 0.5 - 0.5 * stripe(uv.x, w.x) * stripe(uv.y, w.y);
    color = vec4(mix(colors[0], colors[1], k), 1.0);
}
"""
GRID_FRAG = """#version 450
in vec2 v_uv;
uniform float freq;
uniform vec3 colors[2];
out vec4 color;
// one-pixel lines: distance to the nearest line over its screen gradient
void main() {
    vec2 uv = v_uv * freq;
    vec2 d = abs(fract(uv - 0.5) - 0.5);
    vec2 dx = dFdx(uv);
    vec2 dy = dFdyFine(uv);
    vec2 px = d / max(sqrt(dx * dx + dy * dy), vec2(1e-6));
    float line = 1.0 - clamp(min(px.x, px.y) - 0.5, 0.0, 1.0);
    color = vec4(mix(colors[0], colors[1], line), 1.0);
}
"""

def shader_cases(c, seed):
    gv, gf, pv, pf = lecture_programs(seed)
    for name, src in (("gouraud.vert", gv), ("gouraud.frag", gf), ("phong.vert", pv), ("phong.frag", pf)):
        c.file(f"shaders/{name}", src)
    g = Glb()
    g.mesh([uv_sphere(1.0, 32, 16)])
    g.write(os.path.join(c.out, "shader-sphere.glb"))
    g = Glb()
    g.mesh([plane(1.0, (0.0, 0.0), (2.0, 2.0), n=4)])
    g.write(os.path.join(c.out, "shader-plane.glb"))
    orange = '[materials.orange]\nka = [1.0, 0.3, 0.0]\nkd = [1.0, 0.3, 0.0]\nks = [0.8, 0.8, 0.8]\nshininess = 20.0\n'
    base = render() + camera() + AMBIENT
    directional = '[[lights]]\ntype = "directional"\ndirection = [0.3, 0.5, 1.0]\ndiffuse = [0.8, 0.8, 0.8]\n'
    point = '[[lights]]\ntype = "point"\nposition = [1.5, 2.0, 4.0]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1.0, 1.0, 1.0]\n'
    sphere = obj("shader-sphere.glb", "orange")

    def program(vs, fs, attrs, uniforms):
        s = f'[shader]\nvertex = "{vs}"\nfragment = "{fs}"\n[shader.attributes]\n'
        s += "".join(f"{k} = {json.dumps(v)}\n" for k, v in attrs.items())
        s += "[shader.uniforms]\n" + "".join(f"{k} = {v}\n" for k, v in uniforms.items())
        return s

    c.add("shader-lecture-gouraud", base + directional + orange + sphere + program(
        "shaders/gouraud.vert", "shaders/gouraud.frag", {"aVertexPosition": "position", "aVertexNormal": "normal"},
        {"uMVMatrix": '"model_view"', "uPMatrix": '"projection"', "uNMatrix": '"normal_matrix"', "L": '"light0_direction_eye"',
         "Ia": '"ambient"', "Ip": '"light0_diffuse"', "Ka": '"material_ka"', "Kd": '"material_kd"'}),
        "the lecture's Gouraud program (WebGL 1), verbatim, directional light in eye space", textured=False, models=None)
    c.add("shader-lecture-phong", base + point + orange + sphere + program(
        "shaders/phong.vert", "shaders/phong.frag", {"aVertexPosition": "position", "aVertexNormal": "normal"},
        {"uMVMMatrix": '"model_view"', "uPMMatrix": '"projection"', "uNMatrix": '"normal_matrix"',
         "uLightSourcePosition": '"light0_position_model"', "Ia": '"ambient"', "Is": '"light0_specular"', "Id": '"light0_diffuse"',
         "Ka": '"material_ka"', "Ks": '"material_ks"', "Kd": '"material_kd"', "s": '"material_shininess"'}),
        "the lecture's Phong program (WebGL 1), verbatim, point light given in model space", textured=False, models=None)
    for name, vs, fs in (("toon", TOON_VERT, TOON_FRAG), ("rim", RIM_VERT, RIM_FRAG), ("checker", CHECKER_VERT, CHECKER_FRAG),
                         ("discard", DISCARD_VERT, DISCARD_FRAG), ("flat", FLAT_VERT, FLAT_FRAG), ("loop", LOOP_VERT, LOOP_FRAG),
                         ("texture", TEX_VERT, TEX_FRAG), ("aa-checker", DERIV_VERT, AA_CHECKER_FRAG),
                         ("grid", DERIV_VERT, GRID_FRAG)):
        c.file(f"shaders/{name}.vert", vs)
        c.file(f"shaders/{name}.frag", fs)
    c.add("shader-toon", base + directional + orange + obj("shader-sphere.glb", "orange", scale=[1.0, 0.8, 1.0]) + program(
        "shaders/toon.vert", "shaders/toon.frag", {"aPos": "position", "aNormal": "normal"},
        {"uModel": '"model"', "uViewProj": '"view_projection"', "uWorldNormal": '"world_normal_matrix"', "uLightDir": '"light0_direction"',
         "uColor": "[0.9, 0.5, 0.2]", "uBands": "4.0"}),
        "toon bands (GLSL ES 1.00): N·L quantized to 4 bands, a non-uniformly scaled sphere", textured=False, models=None)
    c.add("shader-rim", base + point + orange + sphere + program(
        "shaders/rim.vert", "shaders/rim.frag", {"position": "position", "normal": "normal"},
        {"mvp": '"model_view_projection"', "model": '"model"', "nworld": '"world_normal_matrix"', "eye": '"camera_position"',
         "base": "[0.2, 0.3, 0.6]", "rim_color": "[1.0, 0.8, 0.3]", "rim_power": "3.0"}),
        "rim light (GLSL ES 3.00): pow(1 - N·V, 3)", textured=False, models=None)
    c.add("shader-checker", base + obj("shader-plane.glb", axis=[1, 0, 0], degrees=-50.0) + program(
        "shaders/checker.vert", "shaders/checker.frag", {"pos": "position", "uv": "uv0"},
        {"mvp": '"model_view_projection"', "freq": "5.0", "colors": "[[0.9, 0.9, 0.85], [0.1, 0.2, 0.5]]"}),
        "a procedural checker in the fragment shader (desktop 330), an array-of-vec3 literal", textured=False, models=None)
    for name, degrees, freq, what in (("aa-checker", -65.0, "8.0", "fwidth antialiases a checker's edges over one pixel"),
                                      ("grid", -40.0, "5.0", "one-pixel grid lines from dFdx and dFdyFine")):
        c.add(f"shader-{name}", base + obj("shader-plane.glb", axis=[1, 0, 0], degrees=degrees) + program(
            f"shaders/{name}.vert", f"shaders/{name}.frag", {"pos": "position"},
            {"mvp": '"model_view_projection"', "freq": freq, "colors": "[[0.9, 0.9, 0.85], [0.1, 0.2, 0.5]]"}),
            f"derivatives on a perspective varying, per 2x2 quad: {what}", textured=False, models=None)
    c.add("shader-discard", base + obj("shader-plane.glb") + obj("shader-sphere.glb", translation=[0.0, 0.0, -1.5]) + program(
        "shaders/discard.vert", "shaders/discard.frag", {"aPos": "position", "aUV": "uv0"},
        {"uMVP": '"model_view_projection"', "uInvert": "false"}),
        "discard cut-outs (GLSL ES 1.00): round holes show the sphere behind; a bool literal", textured=False, models=None)
    c.add("shader-flat-varying", base + obj("shader-sphere.glb", axis=[0, 1, 0], degrees=30.0) + program(
        "shaders/flat.vert", "shaders/flat.frag", {"p": "position", "n": "normal"},
        {"mvp": '"model_view_projection"', "nm": '"normal_matrix"'}),
        "a flat varying (GLSL ES 3.00): the provoking (last) vertex's colour per triangle", textured=False, models=None)
    lights3 = (point + '[[lights]]\ntype = "point"\nposition = [-3.0, 0.5, 2.0]\ndiffuse = [0.1, 0.3, 0.8]\n'
               + directional + '[[lights]]\ntype = "point"\nposition = [0.0, -3.0, 1.0]\ndiffuse = [0.5, 0.1, 0.1]\n')
    c.add("shader-light-loop", base + lights3 + orange + sphere + program(
        "shaders/loop.vert", "shaders/loop.frag", {"position": "position", "normal": "normal"},
        {"model": '"model"', "view_projection": '"view_projection"', "world_normal_matrix": '"world_normal_matrix"',
         "count": '"num_lights"', "positions": '"light_positions"', "diffuse": '"light_diffuse"', "types": '"light_types"',
         "kd": '"material_kd"', "ia": '"ambient"'}),
        "a loop over the light_* arrays (desktop 330 core): 4 lights, one directional skipped by type", textured=False, models=None)
    c.file("shader-checker.png", png_bytes(gradient(8, 8)))
    c.add("shader-texture", base + obj("shader-plane.glb", axis=[1, 0, 0], degrees=-30.0) + program(
        "shaders/texture.vert", "shaders/texture.frag", {"aPos": "position", "aUV": "uv0", "aNormal": "normal"},
        {"uMVP": '"model_view_projection"', "uN": '"world_normal_matrix"', "uL": "[0.0, 0.6, 0.8]",
         "uTex": '{ texture = "shader-checker.png", srgb = true, wrap_s = "repeat", wrap_t = "mirrored_repeat" }'}),
        "a sampler2D bound by the oracle's proposed table { texture, srgb, wrap_s, wrap_t }; GL's LINEAR filter, level 0",
        textured=False, models=None)


def main(argv):
    ap = argparse.ArgumentParser(description="write the GL oracle's cross-check cases")
    ap.add_argument("out")
    ap.add_argument("--lecture", default=os.environ.get("GLINT_LECTURE"))
    args = ap.parse_args(argv)
    if args.lecture is None:
        # the shared folder beside the checkout (or beside a worktree's parent)
        for up in ("../../..", "../../../.."):
            cand = os.path.normpath(os.path.join(HERE, up, "shared/seed/illumination-lecture.md"))
            if os.path.exists(cand):
                args.lecture = cand
                break
        # else: no lecture at hand (a clone on its own); the copies are used unchecked
    c = Cases(args.out)
    texture_cases(c)
    light_camera_cases(c)
    shader_cases(c, args.lecture)
    c.manifest()
    print(f"wrote {len(c.cases)} cases to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
