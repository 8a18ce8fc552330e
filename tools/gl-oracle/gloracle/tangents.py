"""MikkTSpace tangents where a mesh has no TANGENT (textures.md: per
triangle corner, model space, from the mesh's normals and TEXCOORD_0 before
any texture transform, w negated because glTF's UVs run v-down). The
oracle does not implement MikkTSpace itself: it calls pymikktspace (the
reference C code; install_mikktspace.sh builds it). Without it, a normal
map on a mesh without TANGENT is refused."""

import numpy as np

from . import OracleError


def available():
    try:
        import mikktspace  # noqa: F401
    except ImportError:
        return False
    return True


def corner_tangents(pos, nrm, uv0, tris, what):
    """(3·triangles, 4) float64 tangents, one per corner in triangle order."""
    try:
        import mikktspace
    except ImportError:
        raise OracleError(
            f"{what}: a normal map on a mesh without TANGENT needs MikkTSpace: "
            "run tools/gl-oracle/install_mikktspace.sh PYTHON (pymikktspace), or give the mesh TANGENT"
        )
    corners = tris.reshape(-1)
    p = np.ascontiguousarray(pos[corners], dtype=np.float32).reshape(-1)
    n = np.ascontiguousarray(nrm[corners], dtype=np.float32).reshape(-1)
    t = np.ascontiguousarray(uv0[corners], dtype=np.float32).reshape(-1)
    index = list(range(len(corners)))
    out = mikktspace.gen_default(index, p, n, t)
    if out is None:
        raise OracleError(f"{what}: MikkTSpace failed on this mesh")
    tan = np.frombuffer(out, dtype=np.float32).reshape(-1, 4).astype(np.float64)
    tan[:, 3] = -tan[:, 3]
    return tan
