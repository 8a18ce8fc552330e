"""The built-in shading models in GLSL 4.50, written from the contract's text
(shading-contract.md) and its texture part (textures.md). One program per
model: a vertex shader that transforms, a geometry shader that knows the
whole triangle (the flat rule's face normal, doubleSided's facing, flat's
one evaluation and Gouraud's per-corner one) and a fragment shader that
samples the textures (bilinear written out with texelFetch) and finishes.
"""

COMMON = """
#version 450
struct Light { vec4 where; vec4 diffuse; vec4 specular; vec4 spot; vec4 spot2; };
layout(std430, binding = 0) readonly buffer Lights { Light lights[]; };
uniform int n_lights;
uniform vec3 eye;          // camera position, world space
uniform int ortho;         // 1: V = view_dir everywhere (orthographic camera)
uniform vec3 view_dir;     // normalize(position - target)
uniform vec3 ia;           // ambient intensity

// material (uploaded per primitive; see render.py)
uniform int mat_kind;      // 0: Phong terms (TOML, default), 1: glTF metallic-roughness
uniform int use_vc;        // COLOR_0 multiplies c and a (glTF materials only)
uniform vec3 m_ka, m_kd, m_ks, m_emissive;   // kind 0
uniform float m_shininess;
uniform vec4 g_base;       // kind 1: baseColorFactor
uniform float g_metallic, g_roughness, g_occlusion, g_normal_scale, g_emissive_strength, g_f0;
uniform vec3 g_emissive;
uniform int g_spec;        // KHR_materials_specular present
uniform float g_spec_factor;
uniform vec3 g_spec_color;
uniform ivec4 x_on;        // extras given: ka, kd, ks, shininess
uniform vec3 x_ka, x_kd, x_ks;
uniform float x_shininess;
uniform int double_sided;

vec3 view_vector(vec3 P) {
    return ortho != 0 ? view_dir : normalize(eye - P);
}

// s = clamp(2/α² − 2, 1, 1000), α = r², s = 1000 where r = 0
float shininess_of(float r) {
    if (r == 0.0) return 1000.0;
    float a = r * r;
    return clamp(2.0 / (a * a) - 2.0, 1.0, 1000.0);
}

// The lecture's sum without the material: D = Σ Id·f·max(N·L, 0),
// S = Σ Is·f·[N·L > 0]·max(R·V, 0)^s, R = reflect(−L, N), f the spot
// falloff (1 for other lights); world space, N of unit length.
void light_sums(vec3 P, vec3 N, vec3 V, float s, out vec3 D, out vec3 S) {
    D = vec3(0.0);
    S = vec3(0.0);
    for (int i = 0; i < n_lights; ++i) {
        Light l = lights[i];
        int kind = int(l.where.w);
        vec3 L = kind == 0 ? l.where.xyz : normalize(l.where.xyz - P);
        float f = 1.0;
        if (kind == 2) {
            // t = clamp((cos θ − cos outer) / max(0.001, cos inner − cos outer), 0, 1), factor t²
            float ct = dot(l.spot.xyz, -L);
            float t = clamp((ct - l.spot.w) / l.spot2.x, 0.0, 1.0);
            f = t * t;
        }
        float nl = dot(N, L);
        D += l.diffuse.rgb * f * max(nl, 0.0);
        if (nl > 0.0) {
            float rv = max(dot(reflect(-L, N), V), 0.0);
            if (rv > 0.0) {
                S += l.specular.rgb * f * pow(rv, s);
            }
        }
    }
}

// The untextured terms of flat and Gouraud (textures.md: c = baseColorFactor.rgb · vc.rgb,
// factors only for m, r, F; occlusion does not apply). tex_a / tex_d: whether the
// base colour texture multiplies the Ka / Kd term (not when extras set it).
void vertex_terms(vec4 vc, out vec3 Ka, out vec3 Kd, out vec3 Ks, out float s, out bool tex_a, out bool tex_d) {
    if (mat_kind == 0) {
        Ka = m_ka; Kd = m_kd; Ks = m_ks; s = m_shininess;
        tex_a = true; tex_d = true;
        return;
    }
    vec3 c = g_base.rgb * (use_vc != 0 ? vc.rgb : vec3(1.0));
    float m = g_metallic;
    vec3 F = g_spec != 0 ? min(g_f0 * g_spec_color, vec3(1.0)) * g_spec_factor : vec3(g_f0);
    Kd = c * (1.0 - m);
    Ks = F * (1.0 - m) + c * m;
    s = shininess_of(g_roughness);
    Ka = c;
    tex_a = x_on.x == 0; tex_d = x_on.y == 0;
    if (x_on.x != 0) Ka = x_ka;
    if (x_on.y != 0) Kd = x_kd;
    if (x_on.z != 0) Ks = x_ks;
    if (x_on.w != 0) s = x_shininess;
}
"""

VS = """
#version 450
uniform mat4 model;
uniform mat3 normal_matrix;   // inverse-transpose of model's upper-left 3×3
in vec3 in_pos;
in vec3 in_normal;
in vec4 in_tangent;
in vec4 in_color;
in vec2 in_uv0;
in vec2 in_uv1;
in vec2 in_uv2;
in vec2 in_uv3;
out V {
    vec3 object;
    vec3 world;
    vec3 normal;
    vec4 tangent;
    vec4 color;
    vec2 uv[4];
} v;
void main() {
    vec4 p = model * vec4(in_pos, 1.0);
    v.object = in_pos;
    v.world = p.xyz;
    v.normal = normalize(normal_matrix * in_normal);   // normalized before interpolation
    // TANGENT xyz through the model matrix's upper 3×3, normalized
    v.tangent = vec4(normalize(mat3(model) * in_tangent.xyz), in_tangent.w);
    v.color = in_color;
    v.uv[0] = in_uv0; v.uv[1] = in_uv1; v.uv[2] = in_uv2; v.uv[3] = in_uv3;
    gl_Position = p;
}
"""

GS = COMMON + """
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
uniform mat4 view_proj;
uniform mat3 normal_matrix;
uniform int model_kind;   // 0 flat, 1 gouraud, 2 phong
in V {
    vec3 object;
    vec3 world;
    vec3 normal;
    vec4 tangent;
    vec4 color;
    vec2 uv[4];
} v[];
out vec3 f_world;
out vec3 f_normal;
out vec4 f_tangent;
out vec4 f_color;
out vec2 f_uv[4];
out vec3 f_adt;           // Gouraud: AD's terms the base colour texture multiplies
out vec3 f_adu;           //          AD's terms it does not (extras)
out vec3 f_s;             //          S
flat out vec3 k_adt;      // flat: the same, one evaluation per face
flat out vec3 k_adu;
flat out vec3 k_s;
flat out vec4 k_color;    // flat: the mean of the corners' vertex colours
flat out float k_flip;    // -1 where doubleSided and the face looks away

void lit(vec3 P, vec3 N, vec4 vc, out vec3 adt, out vec3 adu, out vec3 spec) {
    vec3 Ka, Kd, Ks; float s; bool ta, td;
    vertex_terms(vc, Ka, Kd, Ks, s, ta, td);
    vec3 D, S;
    light_sums(P, N, view_vector(P), s, D, S);
    adt = (ta ? Ka * ia : vec3(0.0)) + (td ? Kd * D : vec3(0.0));
    adu = (ta ? vec3(0.0) : Ka * ia) + (td ? vec3(0.0) : Kd * D);
    spec = Ks * S;
}

void main() {
    // the flat rule's face normal: the object-space (v1 − v0) × (v2 − v0)
    // through the normal matrix, normalized
    vec3 n = cross(v[1].object - v[0].object, v[2].object - v[0].object);
    vec3 ng = normalize(normal_matrix * n);
    vec3 mid = (v[0].world + v[1].world + v[2].world) / 3.0;
    float flip = (double_sided != 0 && dot(ng, view_vector(mid)) < 0.0) ? -1.0 : 1.0;
    vec4 mean = (v[0].color + v[1].color + v[2].color) / 3.0;
    vec3 a0 = vec3(0.0), a1 = vec3(0.0), a2 = vec3(0.0);
    if (model_kind == 0) {
        lit(mid, flip * ng, mean, a0, a1, a2);
    }
    for (int k = 0; k < 3; ++k) {
        f_world = v[k].world;
        f_normal = v[k].normal;
        f_tangent = v[k].tangent;
        f_color = v[k].color;
        for (int j = 0; j < 4; ++j) f_uv[j] = v[k].uv[j];
        f_adt = vec3(0.0); f_adu = vec3(0.0); f_s = vec3(0.0);
        if (model_kind == 1) {
            // Gouraud: per corner, its triangle's facing decides the side
            lit(v[k].world, flip * v[k].normal, v[k].color, f_adt, f_adu, f_s);
        }
        k_adt = a0; k_adu = a1; k_s = a2;
        k_color = mean;
        k_flip = flip;
        gl_PrimitiveID = gl_PrimitiveIDIn;
        gl_Position = view_proj * vec4(v[k].world, 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
"""

FS = COMMON + """
uniform int model_kind;   // 0 flat, 1 gouraud, 2 phong
uniform int id_offset;
uniform int flag_pass;    // 1: write only the counted-not-compared flag
uniform int alpha_test;   // 1: MASK
uniform float cutoff;

// texture slots: 0 base colour / kd_texture, 1 metallic-roughness,
// 2 occlusion, 3 emissive, 4 normal, 5 specular / ks_texture, 6 specular colour
#define SLOTS 7
uniform sampler2D t_img[SLOTS];
uniform int t_on[SLOTS];
uniform int t_set[SLOTS];
uniform int t_tf[SLOTS];
uniform vec3 t_row0[SLOTS];
uniform vec3 t_row1[SLOTS];
uniform ivec2 t_size[SLOTS];
uniform ivec2 t_wrap[SLOTS];
uniform int t_nearest[SLOTS];

in vec3 f_world;
in vec3 f_normal;
in vec4 f_tangent;
in vec4 f_color;
in vec2 f_uv[4];
in vec3 f_adt;
in vec3 f_adu;
in vec3 f_s;
flat in vec3 k_adt;
flat in vec3 k_adu;
flat in vec3 k_s;
flat in vec4 k_color;
flat in float k_flip;

layout(location = 0) out vec4 colour;
layout(location = 1) out float triangle;
layout(location = 2) out float excluded;

float nearest_margin = 1e30;   // distance (texel units) to a NEAREST texel boundary

// i mod n for n > 0 without GLSL's undefined % of negative operands
int modulo(int i, int n) {
    return i >= 0 ? i % n : (n - 1) - ((-i - 1) % n);
}

// OpenGL's wrap modes on an integer texel index (GL 4.5, table 8.20)
int wrap(int i, int n, int mode) {
    if (mode == 33071) return clamp(i, 0, n - 1);                // CLAMP_TO_EDGE
    if (mode == 33648) {                                          // MIRRORED_REPEAT
        int a = modulo(i, 2 * n) - n;
        int mirror = a >= 0 ? a : -(1 + a);
        return (n - 1) - mirror;
    }
    return modulo(i, n);                                          // REPEAT
}

vec2 uv_set(int k) {
    if (k == 1) return f_uv[1];
    if (k == 2) return f_uv[2];
    if (k == 3) return f_uv[3];
    return f_uv[0];
}

vec4 fetch(int k, int i, int j) {
    ivec2 n = t_size[k];
    return texelFetch(t_img[k], ivec2(wrap(i, n.x, t_wrap[k].x), wrap(j, n.y, t_wrap[k].y)), 0);
}

// tex(t, uv) of textures.md, bilinear mode: level 0, decoded values
vec4 tex(int k) {
    if (t_on[k] == 0) return vec4(1.0);
    vec2 uv = uv_set(t_set[k]);
    if (t_tf[k] != 0) {
        vec3 h = vec3(uv, 1.0);
        uv = vec2(dot(t_row0[k], h), dot(t_row1[k], h));
    }
    vec2 n = vec2(t_size[k]);
    float xs = uv.x * n.x;
    float ys = uv.y * n.y;
    if (t_nearest[k] != 0) {
        // NEAREST: the texel (floor(u·W), floor(v·H))
        float i = floor(xs), j = floor(ys);
        nearest_margin = min(nearest_margin, min(min(xs - i, i + 1.0 - xs), min(ys - j, j + 1.0 - ys)));
        return fetch(k, int(i), int(j));
    }
    // texel space x = u·W − 0.5, y = v·H − 0.5; the four texels around it
    float x = xs - 0.5;
    float y = ys - 0.5;
    float x0 = floor(x), y0 = floor(y);
    float fx = x - x0, fy = y - y0;
    int i0 = int(x0), j0 = int(y0);
    vec4 t00 = fetch(k, i0, j0), t10 = fetch(k, i0 + 1, j0);
    vec4 t01 = fetch(k, i0, j0 + 1), t11 = fetch(k, i0 + 1, j0 + 1);
    return (1.0 - fx) * (1.0 - fy) * t00 + fx * (1.0 - fy) * t10 + (1.0 - fx) * fy * t01 + fx * fy * t11;
}

void main() {
    vec4 vc = model_kind == 0 ? k_color : f_color;
    vec4 base = tex(0);
    float a;
    if (mat_kind == 0) {
        a = base.a;                                   // kd_texture's alpha (1 without it)
    } else {
        a = g_base.a * base.a * (use_vc != 0 ? vc.a : 1.0);
    }
    vec3 I;
    if (model_kind == 2) {
        // Phong: every input sampled at the pixel
        vec3 Ka, Kd, Ks, E; float s;
        if (mat_kind == 0) {
            Ka = m_ka * base.rgb;
            Kd = m_kd * base.rgb;
            Ks = m_ks * tex(5).rgb;
            s = m_shininess;
            E = m_emissive * tex(3).rgb;
        } else {
            vec3 c = g_base.rgb * base.rgb * (use_vc != 0 ? vc.rgb : vec3(1.0));
            vec4 mr = tex(1);
            float m = g_metallic * mr.b;
            float r = g_roughness * mr.g;
            float ao = 1.0 + g_occlusion * (tex(2).r - 1.0);
            E = g_emissive * tex(3).rgb * g_emissive_strength;
            vec3 F = vec3(g_f0);
            if (g_spec != 0) {
                F = min(g_f0 * g_spec_color * tex(6).rgb, vec3(1.0)) * g_spec_factor * tex(5).a;
            }
            Kd = c * (1.0 - m);
            Ks = F * (1.0 - m) + c * m;
            s = shininess_of(r);
            Ka = c * ao;
            if (x_on.x != 0) Ka = x_ka;
            if (x_on.y != 0) Kd = x_kd;
            if (x_on.z != 0) Ks = x_ks;
            if (x_on.w != 0) s = x_shininess;
        }
        vec3 N = normalize(f_normal);
        if (t_on[4] != 0) {
            vec3 T = normalize(f_tangent.xyz - N * dot(N, f_tangent.xyz));
            vec3 B = cross(N, T) * sign(f_tangent.w);
            float scale = mat_kind == 0 ? 1.0 : g_normal_scale;
            vec3 n = (2.0 * tex(4).rgb - 1.0) * vec3(scale, scale, 1.0);
            N = normalize(n.x * T + n.y * B + n.z * N);
        }
        N *= k_flip;
        vec3 D, S;
        light_sums(f_world, N, view_vector(f_world), s, D, S);
        I = E + Ka * ia + Kd * D + Ks * S;
    } else {
        // flat and Gouraud: E + decode_srgb(tex(baseColor)).rgb · AD + S
        vec3 E = mat_kind == 0 ? m_emissive * tex(3).rgb : g_emissive * tex(3).rgb * g_emissive_strength;
        vec3 adt = model_kind == 0 ? k_adt : f_adt;
        vec3 adu = model_kind == 0 ? k_adu : f_adu;
        vec3 sp = model_kind == 0 ? k_s : f_s;
        I = E + base.rgb * adt + adu + sp;
    }
    bool near_cutoff = alpha_test != 0 && abs(a - cutoff) < 1e-4;
    if (flag_pass != 0) {
        if (!(near_cutoff || nearest_margin < 1e-5)) discard;
        colour = vec4(0.0);
        triangle = 0.0;
        excluded = 1.0;
        return;
    }
    if (alpha_test != 0 && a < cutoff) discard;
    colour = vec4(I, 1.0);
    triangle = float(id_offset + gl_PrimitiveID);
    excluded = 0.0;
}
"""
