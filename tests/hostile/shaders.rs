//! Class 10, hostile scene programs (`[shader]`, shared/spec/shaders.md):
//! GLSL that does not parse, does not type-check, uses what the executor
//! refuses, never ends or asks for too much; bindings to nothing or of
//! the wrong type; shader files that are not files. Each is refused
//! before a pixel is written, in one line that names the file (and the
//! line and column, when there is one) and what is wrong. NaN-producing
//! arithmetic is not hostile: it renders, with the non-finite warning.
//! Unlike classes 1–9, most of these were already refused cleanly when
//! they were added; three messages named neither the problem nor `main`
//! (direct recursion: naga's "Unknown function 'f'", no
//! `main`: "Missing entry point", no `gl_Position`: "must return a
//! `@builtin(position)`") and are now fixed in glint-glsl's front end.
//! Three more took naga minutes, gigabytes or its whole stack (a 200,000-
//! term expression, a macro bomb, a macro that opens a bracket): now
//! bounded after macro expansion before naga parses.

use super::{Case, Expect, SMALL, Setup, fifo, write};

/// The vertex shader of the cases that break the fragment shader.
pub const VERT: &str = "attribute vec3 aPos;\nuniform mat4 uMVP;\nvoid main() {\n    gl_Position = uMVP * vec4(aPos, 1.0);\n}\n";
/// The fragment shader of the cases that break the vertex shader.
pub const FRAG: &str = "precision mediump float;\nuniform vec3 uColor;\nvoid main() {\n    gl_FragColor = vec4(uColor, 1.0);\n}\n";
/// The bindings of [`VERT`] and [`FRAG`].
pub const BINDINGS: &str = "[shader.attributes]\naPos = \"position\"\n[shader.uniforms]\nuMVP = \"model_view_projection\"\nuColor = [1.0, 0.5, 0.25]\n";

/// `s.toml` (a cube with the program `s.vert` / `s.frag`, `bindings`).
pub fn scene(bindings: &str) -> String {
    format!("{SMALL}[shader]\nvertex = \"s.vert\"\nfragment = \"s.frag\"\n{bindings}")
}

/// A fragment shader whose `main` body is `body`, with [`FRAG`]'s head.
fn frag(body: &str) -> String {
    format!("precision mediump float;\nuniform vec3 uColor;\nvoid main() {{\n{body}\n}}\n")
}

/// A case that writes `s.toml`, `s.vert`, `s.frag` and renders to
/// `out.png`, which must not be written when it is refused.
fn case(name: &str, expect: Expect, vert: String, frag: String, bindings: &'static str) -> Case {
    Case::new(10, name, expect, move |d| {
        write(d, "s.toml", scene(bindings));
        write(d, "s.vert", &vert);
        write(d, "s.frag", &frag);
        render(d)
    })
}

/// A fragment shader that samples `uTex`.
const TEX_FRAG: &str = "precision mediump float;\nuniform sampler2D uTex;\nuniform vec3 uColor;\nvoid main() {\n    gl_FragColor = texture2D(uTex, vec2(0.5)) * vec4(uColor, 1.0);\n}\n";

/// A case of [`TEX_FRAG`] with `t.png` (scenes/textures/checker.png)
/// beside the scene and `uniforms` after `uMVP` (and `uColor`, unless
/// they bind it).
fn tex_case(name: &str, expect: Expect, uniforms: &'static str) -> Case {
    Case::new(10, name, expect, move |d| {
        let color = if uniforms.contains("uColor") {
            ""
        } else {
            "uColor = [1.0, 0.5, 0.25]\n"
        };
        let bindings = format!(
            "[shader.attributes]\naPos = \"position\"\n[shader.uniforms]\nuMVP = \"model_view_projection\"\n{color}{uniforms}"
        );
        write(d, "s.toml", scene(&bindings));
        write(d, "s.vert", VERT);
        write(d, "s.frag", TEX_FRAG);
        let png =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/textures/checker.png");
        std::fs::copy(png, d.join("t.png")).unwrap();
        render(d)
    })
}

fn render(d: &std::path::Path) -> Setup {
    Setup::new(&["render", "s.toml", "-o", "out.png", "--quiet"])
        .inputs(d, &["s.toml", "s.vert"])
        .outputs(d, &["out.png"])
}

/// A case whose fragment shader file is made by `make` (a folder, a FIFO,
/// bytes that are not text).
fn file_case(name: &str, expect: Expect, make: impl Fn(&std::path::Path) + 'static) -> Case {
    Case::new(10, name, expect, move |d| {
        write(d, "s.toml", scene(BINDINGS));
        write(d, "s.vert", VERT);
        make(d);
        render(d)
    })
}

pub fn class10() -> Vec<Case> {
    let v = || VERT.to_string();
    let f = || FRAG.to_string();
    let refused = Expect::Refused;
    let mut c = vec![
        case(
            "a syntax error, by file:line:col",
            refused(&["s.frag:4:36: ", "Expected"]),
            v(),
            frag("    gl_FragColor = vec4(uColor, 1.0;"),
            BINDINGS,
        ),
        case(
            "a type error: a vec3 for the vec4 gl_FragColor",
            refused(&["s.frag:4:"]),
            v(),
            frag("    gl_FragColor = uColor;"),
            BINDINGS,
        ),
        case(
            "derivatives (dFdx under GL_OES_standard_derivatives) render: 2×2 quads",
            Expect::Done(&[]),
            "attribute vec3 aPos;\nuniform mat4 uMVP;\nvarying vec3 vP;\nvoid main() {\n    vP = aPos;\n    gl_Position = uMVP * vec4(aPos, 1.0);\n}\n".into(),
            "#extension GL_OES_standard_derivatives : enable\nprecision mediump float;\nvarying vec3 vP;\nuniform vec3 uColor;\nvoid main() {\n    gl_FragColor = vec4(uColor * abs(dFdx(vP)), 1.0);\n}\n".into(),
            BINDINGS,
        ),
        case(
            "derivatives in the vertex shader (GL has them only between fragments)",
            refused(&["s.vert: ", "dFdx/dFdy/fwidth", "outside the fragment shader"]),
            "#version 330\nin vec3 aPos;\nuniform mat4 uMVP;\nout float q;\nvoid main() {\n    q = dFdx(aPos.x);\n    gl_Position = uMVP * vec4(aPos, 1.0);\n}\n".into(),
            "#version 330\nin float q;\nuniform vec3 uColor;\nout vec4 o;\nvoid main() {\n    o = vec4(uColor * q, 1.0);\n}\n".into(),
            BINDINGS,
        ),
        case(
            "an unsupported feature: a 3D texture",
            refused(&["s.frag:", "sampler3D"]),
            "#version 300 es\nin vec3 aPos;\nuniform mat4 uMVP;\nvoid main() {\n    gl_Position = uMVP * vec4(aPos, 1.0);\n}\n".into(),
            "#version 300 es\nprecision mediump float;\nprecision mediump sampler3D;\nuniform sampler3D uVol;\nuniform vec3 uColor;\nout vec4 color;\nvoid main() {\n    color = texture(uVol, vec3(0.5)) * vec4(uColor, 1.0);\n}\n".into(),
            BINDINGS,
        ),
        case(
            "a texture lookup with no texture bound",
            refused(&["s.toml:", "uTex", "not bound"]),
            v(),
            "precision mediump float;\nuniform sampler2D uTex;\nuniform vec3 uColor;\nvoid main() {\n    gl_FragColor = texture2D(uTex, vec2(0.5)) * vec4(uColor, 1.0);\n}\n".into(),
            BINDINGS,
        ),
        tex_case(
            "a texture table naming a missing image",
            refused(&["s.toml:", "uniforms.uTex.texture", "uniform `uTex`", "missing.png"]),
            "uTex = { texture = \"missing.png\" }\n",
        ),
        tex_case(
            "a texture table with an unknown wrap",
            refused(&["s.toml:", "uniforms.uTex.wrap_s", "uniform `uTex`", "\"spiral\""]),
            "uTex = { texture = \"t.png\", wrap_s = \"spiral\" }\n",
        ),
        tex_case(
            "a texture table with an unknown key",
            refused(&["s.toml:", "uniforms.uTex.lod_bias", "unknown key"]),
            "uTex = { texture = \"t.png\", lod_bias = 1.0 }\n",
        ),
        tex_case(
            "a texture table whose srgb is not a bool",
            refused(&["s.toml:", "uniforms.uTex.srgb", "expected true or false"]),
            "uTex = { texture = \"t.png\", srgb = \"yes\" }\n",
        ),
        tex_case(
            "a texture table bound to a vec3 uniform",
            refused(&["s.toml:", "uColor", "vec3", "a texture table binds only a sampler2D"]),
            "uTex = { texture = \"t.png\" }\nuColor = { texture = \"t.png\" }\n",
        ),
        tex_case(
            "a sampler2D bound to a number",
            refused(&["s.toml:", "uTex", "texture table"]),
            "uTex = 0\n",
        ),
        case(
            "a loop that never ends stops at the instruction budget",
            refused(&["s.frag:5:5: ", "within 16777216 instructions"]),
            v(),
            frag("    float x = 1.0;\n    while (x > 0.0) { x = x + 1.0; }\n    gl_FragColor = vec4(uColor * x, 1.0);"),
            BINDINGS,
        ),
        case(
            "recursion",
            refused(&["s.frag:3:", "recursion", "`f`"]),
            v(),
            "precision mediump float;\nuniform vec3 uColor;\nfloat f(float x) { return f(x - 1.0) + 1.0; }\nvoid main() {\n    gl_FragColor = vec4(uColor * f(1.0), 1.0);\n}\n".into(),
            BINDINGS,
        ),
        case(
            "mutual recursion through a prototype",
            refused(&["s.frag:", "recursion"]),
            v(),
            "precision mediump float;\nuniform vec3 uColor;\nfloat g(float x);\nfloat f(float x) { return g(x) + 1.0; }\nfloat g(float x) { return f(x) * 0.5; }\nvoid main() {\n    gl_FragColor = vec4(uColor * f(1.0), 1.0);\n}\n".into(),
            BINDINGS,
        ),
        case(
            "an array of a million floats",
            refused(&["s.frag:", "4096"]),
            v(),
            frag("    float a[1000000];\n    a[0] = 1.0;\n    gl_FragColor = vec4(uColor * a[0], 1.0);"),
            BINDINGS,
        ),
        case(
            "brackets nested 5000 deep",
            refused(&["s.frag:", "nest"]),
            v(),
            frag(&format!(
                "    gl_FragColor = vec4(uColor * {}1.0{}, 1.0);",
                "(".repeat(5000),
                ")".repeat(5000)
            )),
            BINDINGS,
        ),
        case(
            "one expression of 200,000 additions (minutes in naga's front end)",
            refused(&["s.frag:3:1:", "longer than 16384 tokens after macro expansion"]),
            v(),
            frag(&format!("    float s = {};\n    gl_FragColor = vec4(uColor * s, 1.0);", vec!["1.0"; 200_000].join("+"))),
            BINDINGS,
        ),
        case(
            "a macro bomb (2^30 tokens through thirty #defines)",
            refused(&["s.frag:", "after macro expansion"]),
            v(),
            {
                let defs: String = (0..30).map(|i| format!("#define M{i} (M{} + M{})\n", i + 1, i + 1)).collect();
                format!("precision mediump float;\n{defs}#define M30 1.0\nuniform vec3 uColor;\nvoid main() {{\n    gl_FragColor = vec4(uColor * M0, 1.0);\n}}\n")
            },
            BINDINGS,
        ),
        case(
            "a macro that opens a bracket, used 200,000 times (naga overflowed its stack)",
            refused(&["s.frag:2:1:", "unbalanced brackets"]),
            v(),
            format!(
                "precision mediump float;\n#define O (\n#define C )\nuniform vec3 uColor;\nvoid main() {{\n    gl_FragColor = vec4(uColor * {}1.0{}, 1.0);\n}}\n",
                "O ".repeat(200_000),
                " C".repeat(200_000)
            ),
            BINDINGS,
        ),
        case(
            "no main",
            refused(&["s.frag", "void main()"]),
            v(),
            "precision mediump float;\nuniform vec3 uColor;\nvoid mane() {\n    gl_FragColor = vec4(uColor, 1.0);\n}\n".into(),
            BINDINGS,
        ),
        case(
            "a fragment shader reading a varying the vertex shader does not write",
            refused(&["vNope"]),
            v(),
            "precision mediump float;\nvarying vec3 vNope;\nuniform vec3 uColor;\nvoid main() {\n    gl_FragColor = vec4(uColor + vNope, 1.0);\n}\n".into(),
            BINDINGS,
        ),
        case(
            "a uniform bound to an unknown quantity",
            refused(&["s.toml:", "uMVP", "model_view_projektion"]),
            v(),
            f(),
            "[shader.attributes]\naPos = \"position\"\n[shader.uniforms]\nuMVP = \"model_view_projektion\"\nuColor = [1.0, 0.5, 0.25]\n",
        ),
        case(
            "a uniform of the wrong type for its quantity",
            refused(&["s.toml:", "uColor", "mat4"]),
            v(),
            f(),
            "[shader.attributes]\naPos = \"position\"\n[shader.uniforms]\nuMVP = \"model_view_projection\"\nuColor = \"model_view_projection\"\n",
        ),
        case(
            "a uniform with no binding",
            refused(&["uColor"]),
            v(),
            f(),
            "[shader.attributes]\naPos = \"position\"\n[shader.uniforms]\nuMVP = \"model_view_projection\"\n",
        ),
        case(
            "an attribute bound to no mesh attribute",
            refused(&["s.toml:", "aPos", "positon"]),
            v(),
            f(),
            "[shader.attributes]\naPos = \"positon\"\n[shader.uniforms]\nuMVP = \"model_view_projection\"\nuColor = [1.0, 0.5, 0.25]\n",
        ),
        case(
            "an unsupported #version",
            refused(&["s.frag:1:", "version"]),
            v(),
            format!("#version 110\n{}", FRAG),
            BINDINGS,
        ),
        case(
            "a vertex shader that never writes gl_Position",
            refused(&["s.vert", "never writes gl_Position"]),
            "attribute vec3 aPos;\nuniform mat4 uMVP;\nvarying vec3 vP;\nvoid main() {\n    vP = (uMVP * vec4(aPos, 1.0)).xyz;\n}\n".into(),
            f(),
            BINDINGS,
        ),
        case(
            "an empty fragment shader",
            refused(&["s.frag", "empty"]),
            v(),
            String::new(),
            BINDINGS,
        ),
    ];
    // Not hostile: NaN from sqrt(-1) renders, and the image says so.
    c.push(Case::new(
        10,
        "NaN-producing arithmetic renders with the non-finite warning",
        Expect::Done(&["out.png: ", "pixels are not finite numbers", "NaN"]),
        |d| {
            write(d, "s.toml", scene(BINDINGS));
            write(d, "s.vert", VERT);
            write(
                d,
                "s.frag",
                frag("    gl_FragColor = vec4(sqrt(-uColor), 1.0);"),
            );
            Setup::new(&["render", "s.toml", "-o", "out.png"])
                .inputs(d, &["s.toml", "s.vert", "s.frag"])
        },
    ));
    c.push(file_case(
        "the fragment shader is a folder",
        refused(&["s.frag", "folder"]),
        |d| std::fs::create_dir_all(d.join("s.frag")).unwrap(),
    ));
    c.push(file_case(
        "the fragment shader is a FIFO",
        refused(&["s.frag", "FIFO"]),
        |d| {
            fifo(d, "s.frag");
        },
    ));
    c.push(file_case(
        "the fragment shader is not UTF-8",
        refused(&["s.frag", "invalid UTF-8 at byte 25"]),
        |d| {
            let mut b = FRAG.as_bytes()[..25].to_vec();
            b.extend_from_slice(&[0xff, 0xfe, 0x00]);
            write(d, "s.frag", b);
        },
    ));
    c.push(file_case(
        "a 5 MiB fragment shader",
        refused(&["s.frag", "4194304"]),
        |d| {
            let mut s = String::from("// ");
            s.push_str(&"x".repeat(5 << 20));
            s.push('\n');
            s.push_str(FRAG);
            write(d, "s.frag", s);
        },
    ));
    c
}
