"""EXR files and the contract's comparison (shading-contract.md, with the
textured-image rule of textures.md)."""

import os

import numpy as np

from . import NO_TRIANGLE, OracleError

CONTRACT_TOLERANCE = 1e-3
TEXTURED_TOLERANCE = 2e-3
MAX_EXCLUDED = 0.001  # counted-not-compared pixels: under 0.1 % of the image
RULE_ATTRIBUTE = "glintOracleRule"


def read_exr(path):
    """(rgb, TriangleID or None, Excluded bool or None, rule or None)."""
    import OpenEXR

    try:
        with OpenEXR.File(path, separate_channels=True) as f:
            header = f.header()
            ch = f.channels()
            if tuple(header["dataWindow"][0]) != tuple(header["displayWindow"][0]) or tuple(
                header["dataWindow"][1]
            ) != tuple(header["displayWindow"][1]):
                raise OracleError(f"{path}: a region EXR (data window != display window) is not supported")
            for name in ("R", "G", "B"):
                if name not in ch:
                    raise OracleError(f"{path}: no channel {name}")
            rgb = np.stack([ch[c].pixels.astype(np.float32) for c in ("R", "G", "B")], axis=-1)
            tri = ch["TriangleID"].pixels.astype(np.uint32) if "TriangleID" in ch else None
            exc = (ch["Excluded"].pixels > 0.5) if "Excluded" in ch else None
            rule = header.get(RULE_ATTRIBUTE)
    except OracleError:
        raise
    except Exception as e:  # the OpenEXR module raises plain exceptions
        raise OracleError(f"{path}: cannot read EXR: {e}")
    if isinstance(rule, bytes):
        rule = rule.decode()
    return rgb, tri, exc, rule


def write_exr(path, rgb, tri, excluded=None):
    """R, G, B (float32), TriangleID (u32); for textured scenes also
    Excluded (float 0/1: the pixels textures.md counts but does not
    compare) and the header attribute glintOracleRule = "textured"."""
    import OpenEXR

    channels = {
        "R": np.ascontiguousarray(rgb[:, :, 0], dtype=np.float32),
        "G": np.ascontiguousarray(rgb[:, :, 1], dtype=np.float32),
        "B": np.ascontiguousarray(rgb[:, :, 2], dtype=np.float32),
        "TriangleID": np.ascontiguousarray(tri, dtype=np.uint32),
    }
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    if excluded is not None:
        channels["Excluded"] = np.ascontiguousarray(excluded, dtype=np.float32)
        header[RULE_ATTRIBUTE] = "textured"
    tmp = path + ".tmp.exr"
    with OpenEXR.File(header, channels) as f:
        f.write(tmp)
    os.replace(tmp, path)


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


def compare(a_rgb, a_ids, b_rgb, b_ids, tolerance=None, max_differing=0.01, excluded=None, textured=False):
    """`a` is glint's image, `b` the oracle's. textured: textures.md's rule
    (default tolerance 2e-3; `excluded` pixels counted, not compared, under
    0.1 % of the image); else the contract's (1e-3)."""
    if tolerance is None:
        tolerance = TEXTURED_TOLERANCE if textured else CONTRACT_TOLERANCE
    if a_rgb.shape != b_rgb.shape:
        return {"pass": False, "why": f"sizes differ: {a_rgb.shape[1]}x{a_rgb.shape[0]} vs {b_rgb.shape[1]}x{b_rgb.shape[0]}"}
    h, w = a_ids.shape
    edge = edge_mask(a_ids) | edge_mask(b_ids)
    differ = a_ids != b_ids
    if excluded is None:
        excluded = np.zeros((h, w), dtype=bool)
    interior = ~edge & ~differ & ~excluded
    d = np.abs(a_rgb.astype(np.float64) - b_rgb.astype(np.float64))
    d = np.where(np.isfinite(d), d, np.inf).max(axis=2)
    di = np.where(interior, d, -1.0)
    k = int(np.argmax(di))
    y, x = divmod(k, w)
    n_interior = int(interior.sum())
    imax = float(di[y, x]) if n_interior else 0.0
    # an excluded pixel may show a different triangle in each image (a cut-out
    # decided the other way); those are not held against the edge rule
    differ_off_edge = differ & ~edge & ~excluded
    out = {
        "rule": "textured" if textured else "contract",
        "tolerance": tolerance,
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
        "differing_off_edge": int(differ_off_edge.sum()),
        "excluded": int(excluded.sum()),
        "excluded_share": float(excluded.sum()) / (w * h),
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
    if out["excluded_share"] >= MAX_EXCLUDED:
        why.append(
            f"{out['excluded_share'] * 100:.3f}% of the pixels lie at a NEAREST texel boundary or an alpha cutoff "
            f"(bound {MAX_EXCLUDED * 100:g}%)"
        )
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
        f"{name}: {'ok' if c['pass'] else 'FAIL'} ({c['rule']} rule, tolerance {c['tolerance']:g})\n"
        f"  interior   {c['interior']} pixels ({c['interior_shown']} on a triangle), max abs {c['interior_max']:.3e} at ({x}, {y}) "
        f"[glint {c['glint_at_max']} vs GL {c['oracle_at_max']}, triangle {c['triangle_at_max']}], "
        f"mean {c['interior_mean']:.3e}, {c['interior_over']} over\n"
        f"  triangles  differ at {c['differing']} pixels ({c['differing_share'] * 100:.3f}%), "
        f"{c['differing_off_edge']} away from edges; {c['edge']} edge pixels"
    )
    if c["excluded"]:
        s += f"\n  excluded   {c['excluded']} pixels ({c['excluded_share'] * 100:.3f}%) at NEAREST boundaries / alpha cutoffs"
    if not c["pass"]:
        s += f"\n  why: {c['why']}"
    return s
