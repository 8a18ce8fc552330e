#!/usr/bin/env python3
"""An independent OpenGL implementation of glint's shading contract.

It renders a scene written with the scene format's keys only
(shared/spec/scene-format.md with its added keys, textures.md's TOML
materials, shaders.md's [shader] table; meshes as .glb / .gltf files) with
real OpenGL: moderngl on a headless EGL context (Mesa's llvmpipe on a
machine without a GPU), float32 targets, a 24-bit depth buffer, no MSAA,
and GLSL written from the contract's text (shared/spec/shading-contract.md,
textures.md) or the scene's own GLSL program. It shares no code with glint:
the modules are in gloracle/ beside this file.

Commands:
  oracle.py probe
      prints the GL renderer; exits 1 when no GL context can be made.
  oracle.py render SCENE.toml -o REF.exr [--shading M] [--width W] [--height H]
                   [--texel-override DIR]
      writes the linear float image (R, G, B) and the triangle each pixel
      shows (TriangleID, u32, 4294967295 for none) as an EXR that
      `glint compare` reads too; a textured scene adds Excluded (1 where
      textures.md counts a pixel but does not compare it) and the header
      attribute glintOracleRule = "textured".
  oracle.py compare GLINT.exr REF.exr [--tolerance T] [--max-differing 0.01]
                   [--rule contract|textured]
      the contract's comparison: prints the figures, exits 1 when it fails.
      The rule is the textured one when either EXR says so (or --rule).
  oracle.py check SCENE.toml --shading M --against GLINT.exr [...] [--json]
      renders, then compares with each glint image.
  oracle.py batch MANIFEST.json
      many checks in one process (one GL context): the manifest is a list of
      {"scene", "shading", "width", "height", "against": [paths],
      "save": optional path, "tolerance": optional, "texel_override":
      optional folder}; prints one JSON object per check on stdout.

Triangle ids: meshes in scene order (objects in file order; within a glTF
file, nodes depth first in the scene's order, a mesh's primitives in
order), triangles in index order, counted from 0 over the whole scene.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

try:
    import numpy as np  # noqa: F401
except ImportError as _e:  # reported by main() as a missing package
    np, NUMPY_MISSING = None, _e

from gloracle import SHADINGS, OracleError  # noqa: E402


def oracle(texel_override=None):
    from gloracle.render import Oracle

    return Oracle(texel_override)


def cmd_probe(args):
    print(oracle().renderer())
    return 0


def cmd_render(args):
    from gloracle.compare import write_exr
    from gloracle.scene import read_scene

    scene = read_scene(args.scene)
    rgb, tri, exc = oracle(args.texel_override).render(scene, args.shading, args.width, args.height)
    write_exr(args.output, rgb, tri, exc)
    print(f"wrote {args.output}")
    return 0


def cmd_compare(args):
    from gloracle.compare import compare, read_exr, report

    a_rgb, a_ids, a_exc, a_rule = read_exr(args.glint)
    b_rgb, b_ids, b_exc, b_rule = read_exr(args.reference)
    if a_ids is None or b_ids is None:
        raise OracleError("both EXR files need a TriangleID channel (glint: --aov triangle)")
    textured = args.rule == "textured" if args.rule else "textured" in (a_rule, b_rule)
    exc = None
    for e in (a_exc, b_exc):
        if e is not None and e.shape == a_ids.shape:
            exc = e if exc is None else exc | e
    c = compare(a_rgb, a_ids, b_rgb, b_ids, args.tolerance, args.max_differing, exc, textured)
    print(json.dumps(c) if args.json else report(args.glint, c))
    return 0 if c["pass"] else 1


def check(orc, scene_path, shading, width, height, against, save, tolerance, max_differing):
    from gloracle.compare import compare, read_exr, write_exr
    from gloracle.scene import read_scene

    scene = read_scene(scene_path)
    rgb, tri, exc = orc.render(scene, shading, width, height)
    if save:
        write_exr(save, rgb, tri, exc)
    results = []
    for g in against:
        a_rgb, a_ids, a_exc, _ = read_exr(g)
        if a_ids is None:
            raise OracleError(f"{g}: no TriangleID channel (render with --aov triangle)")
        mask = exc
        if a_exc is not None and exc is not None and a_exc.shape == exc.shape:
            mask = exc | a_exc
        c = compare(a_rgb, a_ids, rgb, tri, tolerance, max_differing, mask, exc is not None)
        c["glint"] = g
        c["scene"] = scene_path
        c["shading"] = shading or scene["shading"]
        results.append(c)
    return results


def cmd_check(args):
    results = check(
        oracle(args.texel_override), args.scene, args.shading, args.width, args.height, args.against, args.save,
        args.tolerance, args.max_differing,
    )
    for c in results:
        print(json.dumps(c) if args.json else report_line(c))
    return 0 if all(c["pass"] for c in results) else 1


def report_line(c):
    from gloracle.compare import report

    return report(c["glint"], c)


def cmd_batch(args):
    with open(args.manifest) as f:
        jobs = json.load(f)
    orc = oracle()
    ok = True
    for job in jobs:
        try:
            orc.set_texel_override(job.get("texel_override"))
            results = check(
                orc,
                job["scene"],
                job.get("shading"),
                job.get("width"),
                job.get("height"),
                job.get("against", []),
                job.get("save"),
                job.get("tolerance", args.tolerance),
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
        p.add_argument("--tolerance", type=float, help="default 1e-3, 2e-3 under the textured rule")
        p.add_argument("--max-differing", type=float, default=0.01)

    def size(p):
        p.add_argument("--shading", choices=SHADINGS)
        p.add_argument("--width", type=int)
        p.add_argument("--height", type=int)
        p.add_argument("--texel-override", metavar="DIR", help="PNG re-encodes of decoded texels (README)")

    p = sub.add_parser("render", help="render a scene to EXR")
    p.add_argument("scene")
    p.add_argument("-o", "--output", required=True)
    size(p)
    p = sub.add_parser("compare", help="compare glint's EXR with the oracle's")
    p.add_argument("glint")
    p.add_argument("reference")
    p.add_argument("--json", action="store_true")
    p.add_argument("--rule", choices=("contract", "textured"))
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
