"""The camera (gluLookAt with gluPerspective or glOrtho) and the lights as
the shaders read them."""

import math

import numpy as np

from .scene import unit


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


def orthographic(height, aspect, near, far):
    """glOrtho(-w/2, w/2, -h/2, h/2, near, far) with w = h·aspect."""
    t = height / 2.0
    r = t * aspect
    m = np.eye(4)
    m[0, 0], m[1, 1] = 1.0 / r, 1.0 / t
    m[2, 2], m[2, 3] = -2.0 / (far - near), -(far + near) / (far - near)
    return m


def matrices(cam, w, h):
    view = look_at(cam["position"], cam["target"], cam["up"])
    if cam["projection"] == "orthographic":
        proj = orthographic(cam["ortho_height"], w / h, cam["near"], cam["far"])
    else:
        proj = perspective(cam["fov_y"], w / h, cam["near"], cam["far"])
    return view, proj


# kinds in the light rows
DIRECTIONAL, POINT, SPOT = 0, 1, 2


def light_rows(lights):
    """Rows of 5 vec4 for the built-in shaders: (where.xyz, kind),
    (Id, 0), (Is, 0), (spot axis, cos outer), (max(0.001, cos inner − cos outer), 0, 0, 0).
    Directional: where = the unit direction toward the light. An area light
    becomes the contract's n×n grid of point lights, n = ceil(sqrt(samples)),
    at the cell centres, each Id/n², Is/n²."""
    rows = []

    def row(where, kind, d, s, axis=(0.0, 0.0, 0.0), cos_outer=0.0, cos_inner=0.0):
        # spot2.x: the falloff's denominator max(0.001, cos inner − cos outer), in float64
        rows.append((*where, float(kind), *d, 0.0, *s, 0.0, *axis, cos_outer, max(0.001, cos_inner - cos_outer), 0.0, 0.0, 0.0))

    for l in lights:
        if l["type"] == "directional":
            row(l["direction"], DIRECTIONAL, l["diffuse"], l["specular"])
        elif l["type"] == "point":
            row(l["position"], POINT, l["diffuse"], l["specular"])
        elif l["type"] == "spot":
            row(
                l["position"],
                SPOT,
                l["diffuse"],
                l["specular"],
                l["axis"],
                math.cos(math.radians(l["outer_cone_deg"])),
                math.cos(math.radians(l["inner_cone_deg"])),
            )
        else:
            n = math.ceil(math.sqrt(l["samples"]))
            d, s = l["diffuse"] / (n * n), l["specular"] / (n * n)
            for i in range(n):
                for j in range(n):
                    p = l["center"] + ((i + 0.5) / n - 0.5) * l["edge_u"] + ((j + 0.5) / n - 0.5) * l["edge_v"]
                    row(p, POINT, d, s)
    if not rows:
        rows.append((0.0,) * 20)  # an SSBO may not be empty; n_lights stays 0
        return np.array(rows, dtype=np.float32), 0
    return np.array(rows, dtype=np.float32), len(rows)


def spot_factor(cos_theta, cos_inner, cos_outer):
    """KHR_lights_punctual's falloff as scene-format.md writes it (float64)."""
    t = np.clip((cos_theta - cos_outer) / max(0.001, cos_inner - cos_outer), 0.0, 1.0)
    return t * t
