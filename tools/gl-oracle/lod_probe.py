"""Which level-of-detail rule the GL at hand uses for an implicit-LOD
texture lookup in a fragment shader (glint's rasterizer follows it:
docs/conventions.md, "Texture rules").

A 1024² texture whose mip level k holds the constant k/16 (R32F,
GL_LINEAR_MIPMAP_LINEAR) is sampled on a 16×16 framebuffer object at a UV
that is a non-linear function of gl_FragCoord, so the returned value ×16
is λ (clamped to the chain). Each candidate rule predicts λ per pixel from
the same UV function in float64: one λ per 2×2 quad (coarse, based at each
of the quad's four pixels) or per pixel (fine; forward or central
differences at the pixel), with ρ = max(|∂uv/∂x|, |∂uv/∂y|) in texels and
λ = log2 ρ, exact or as llvmpipe's piecewise-linear log2 (exponent +
mantissa − 1) of ρ², halved. Prints each rule's largest and mean
difference from GL. Exit 0 when the closest rule is the coarse quad based
at its bottom-left pixel (window rows counted up from the bottom), 1
otherwise, 3 without GL.

Measured with Mesa llvmpipe (LLVM 15.0.6): coarse bottom-left with the
piecewise-linear log2 matches to 0 (float32 reads); with the exact log2
(glint's, GL's formula) to 0.043 of a level, the piecewise-linear
approximation's largest error; every fine or per-pixel rule is off by
0.6 of a level or more somewhere.

    target/gl-oracle-venv/bin/python tools/gl-oracle/lod_probe.py
"""

import sys

try:
    import numpy as np
except ImportError as e:  # not the oracle's venv: no GL stack here either
    print(f"lod_probe: no OpenGL: {e}", file=sys.stderr)
    sys.exit(3)

N, LEVELS, W, H = 1024, 11, 16, 16

FRAG = """#version 450
uniform sampler2D t; out vec4 o;
vec2 uvf(vec2 f) { return vec2(0.002*f.x*f.x + 0.003*f.x*f.y, 0.0003*f.y*f.y*f.x); }
void main() { o = vec4(texture(t, uvf(gl_FragCoord.xy)).r * 16.0, 0.0, 0.0, 1.0); }
"""


def uvf(x, y):
    return np.array([0.002 * x * x + 0.003 * x * y, 0.0003 * y * y * x])


def piecewise_log2(x):
    m, e = np.frexp(x)  # x = m·2^e, m in [0.5, 1)
    return (e - 1) + (2 * m - 1)


def lam(dx, dy, log):
    rho2 = max(float(np.dot(dx, dx)), float(np.dot(dy, dy))) * N * N
    l = 0.5 * piecewise_log2(rho2) if log == "piecewise" else 0.5 * np.log2(rho2)
    return float(np.clip(l, 0, LEVELS - 1))


def predict(rule, log):
    out = np.zeros((H, W))
    for yw in range(H):
        for xw in range(W):
            qx, qy = xw & ~1, yw & ~1
            c = lambda i, j: uvf(qx + i + 0.5, qy + j + 0.5)
            fx, fy = xw + 0.5, yw + 0.5
            if rule.startswith("coarse"):
                j = 0 if rule[-2] == "B" else 1
                i = 0 if rule[-1] == "L" else 1
                dx, dy = c(1, j) - c(0, j), c(i, 1) - c(i, 0)
            elif rule == "fine":
                i, j = xw - qx, yw - qy
                dx, dy = c(1, j) - c(0, j), c(i, 1) - c(i, 0)
            elif rule == "forward":
                dx, dy = uvf(fx + 1, fy) - uvf(fx, fy), uvf(fx, fy + 1) - uvf(fx, fy)
            else:  # central
                dx = (uvf(fx + 1, fy) - uvf(fx - 1, fy)) / 2
                dy = (uvf(fx, fy + 1) - uvf(fx, fy - 1)) / 2
            out[yw, xw] = lam(dx, dy, log)
    return out


def main():
    try:
        import moderngl
        ctx = moderngl.create_standalone_context(backend="egl", require=450)
    except Exception as e:  # no GL here
        print(f"lod_probe: no OpenGL: {e}", file=sys.stderr)
        return 3
    print(ctx.info["GL_RENDERER"])
    tex = ctx.texture((N, N), 1, dtype="f4")
    tex.build_mipmaps(0, LEVELS - 1)
    for k in range(LEVELS):
        n = N >> k
        tex.write(np.full((n, n), k / 16.0, dtype="f4").tobytes(), level=k)
    tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    prog = ctx.program(
        vertex_shader="#version 450\nin vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }",
        fragment_shader=FRAG,
    )
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], dtype="f4").tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "2f", "p")])
    fbo = ctx.framebuffer(color_attachments=[ctx.texture((W, H), 4, dtype="f4")])
    fbo.use()
    tex.use(0)
    vao.render(moderngl.TRIANGLES)
    # row 0 of the read-back is window row 0 (the bottom)
    gl = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype="f4").reshape(H, W, 4)[:, :, 0]
    rules = ["coarseBL", "coarseBR", "coarseTL", "coarseTR", "fine", "forward", "central"]
    best = None
    for log in ["piecewise", "exact"]:
        for rule in rules:
            d = np.abs(predict(rule, log) - gl)
            print(f"{rule:9s} {log:9s} log2: max |Δλ| {d.max():.4f}, mean {d.mean():.4f}")
            if best is None or d.max() < best[0]:
                best = (d.max(), rule, log)
    print(f"closest: {best[1]} with the {best[2]} log2 (max |Δλ| {best[0]:.4f})")
    return 0 if best[1] == "coarseBL" else 1


if __name__ == "__main__":
    sys.exit(main())
