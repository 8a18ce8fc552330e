//! The README's farm recipes, run on real engines: GNU parallel with local
//! jobs, and Slurm on the one-node cluster of `tools/farm/slurm-up.sh`.
//!
//! Each test takes its recipe's code block out of README.md and runs it as
//! it is written, with only these changes, each of which must match the
//! README exactly once (so that an edited recipe fails here, not silently):
//! - GNU parallel: `-S host1,host2` becomes `-S :` (GNU parallel's name
//!   for the local machine), `--spp 256` becomes `--spp 1`;
//! - Slurm: `--array=0-15` becomes `--array=0-3`, `/16` becomes `/4`,
//!   `--spp 256` becomes `--spp 1`, and `--cpus-per-task=8` becomes the
//!   node's CPU count when that is smaller.
//!
//! The tiles are merged by the README's own `glint merge` lines and must be
//! the same bytes as a whole render of the scene (EXR and PNG). The whole
//! render is the independent side: `tests/tiles.rs` shows that a region is
//! computed as in a whole render; this shows that the recipes put every
//! tile where `merge` finds it.
//!
//! A test whose engine is missing is skipped with a message, unless
//! `GLINT_REQUIRE_PARALLEL=1` or `GLINT_REQUIRE_SLURM=1` (set by `.ci/run`)
//! makes that a failure. By hand:
//! ```sh
//! apt-get install parallel slurm-wlm munge
//! tools/farm/slurm-up.sh          # as root; prints the SLURM_CONF to export
//! GLINT_REQUIRE_PARALLEL=1 GLINT_REQUIRE_SLURM=1 cargo test --release --test farm
//! ```

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const README: &str = include_str!("../README.md");

/// The longest a recipe may run before the test gives up on it.
const RECIPE_TIMEOUT: Duration = Duration::from_secs(150);

fn required(var: &str) -> bool {
    std::env::var(var).is_ok_and(|v| v == "1")
}

/// Skips the test (returns false) or, when `var` is set, fails it.
fn engine_missing(var: &str, why: &str) -> bool {
    if required(var) {
        panic!("{why} ({var}=1 requires it)");
    }
    eprintln!("skipped: {why} (set {var}=1 to make this a failure)");
    false
}

/// The first ```sh block after `marker` in README.md.
fn readme_block(marker: &str) -> &'static str {
    let at = README
        .find(marker)
        .unwrap_or_else(|| panic!("README.md has no `{marker}`"));
    let rest = &README[at..];
    let start = rest.find("```sh\n").expect("a ```sh block follows") + "```sh\n".len();
    let len = rest[start..].find("```").expect("the block ends");
    &rest[start..start + len]
}

/// The inline `code` that follows `marker` in README.md.
fn readme_inline(marker: &str) -> &'static str {
    let at = README
        .find(marker)
        .unwrap_or_else(|| panic!("README.md has no `{marker}`"));
    let rest = &README[at + marker.len()..];
    let start = rest.find('`').expect("inline code follows") + 1;
    let len = rest[start..].find('`').expect("the inline code ends");
    &rest[start..start + len]
}

/// `text` with each `from` (which must occur exactly once) replaced.
fn substitute(text: &str, subs: &[(&str, String)]) -> String {
    let mut out = text.to_string();
    for (from, to) in subs {
        let n = out.matches(from).count();
        assert_eq!(
            n, 1,
            "the README recipe changed: `{from}` occurs {n} times in\n{text}"
        );
        out = out.replace(from, to);
    }
    out
}

fn glint_bin_dir() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_glint"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// PATH with this build's `glint` first, as a farm node has it installed.
fn path_with_glint() -> String {
    let old = std::env::var("PATH").unwrap_or_default();
    format!("{}:{old}", glint_bin_dir().display())
}

/// A fresh folder with `scenes` linked to the repository's, as a farm's
/// shared working directory has the checkout.
fn work_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("farm-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::symlink(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"),
        dir.join("scenes"),
    )
    .unwrap();
    dir
}

/// Runs a POSIX shell script in `dir` (killed after `timeout`).
fn sh(dir: &Path, script: &str, timeout: Duration) -> Output {
    Command::new("timeout")
        .args([
            "-k",
            "5",
            &timeout.as_secs().to_string(),
            "sh",
            "-c",
            script,
        ])
        .current_dir(dir)
        .env("PATH", path_with_glint())
        .output()
        .expect("sh and timeout (coreutils) run")
}

fn check(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed ({}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// scenes/still.toml rendered whole at 1 spp, as EXR and PNG (once).
fn whole_render() -> &'static (PathBuf, PathBuf) {
    static WHOLE: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    WHOLE.get_or_init(|| {
        let dir = work_dir("whole");
        let out = sh(
            &dir,
            "glint render scenes/still.toml --spp 1 -o whole.exr --quiet && \
             glint render scenes/still.toml --spp 1 -o whole.png --quiet",
            RECIPE_TIMEOUT,
        );
        check(&out, "the whole render");
        (dir.join("whole.exr"), dir.join("whole.png"))
    })
}

/// The merged file must be the whole render's bytes; when it is not, say
/// how many pixels differ.
fn assert_same_file(merged: &Path, whole: &Path) {
    let (m, w) = (
        std::fs::read(merged).unwrap(),
        std::fs::read(whole).unwrap(),
    );
    if m == w {
        return;
    }
    let (mi, wi) = (
        glint::image_io::read(merged).unwrap().image,
        glint::image_io::read(whole).unwrap().image,
    );
    let differing = if mi.region == wi.region {
        let n = mi
            .rgb
            .iter()
            .zip(&wi.rgb)
            .filter(|(a, b)| a.to_array().map(f32::to_bits) != b.to_array().map(f32::to_bits))
            .count();
        format!("{n} pixels differ")
    } else {
        format!("regions {:?} vs {:?}", mi.region, wi.region)
    };
    panic!(
        "{} is not the bytes of the whole render {} ({} vs {} bytes; {differing})",
        merged.display(),
        whole.display(),
        m.len(),
        w.len()
    );
}

/// The Slurm paragraph's merge line (also used after GNU parallel, whose
/// tiles have the same names, to get the EXR).
fn merge_exr_line() -> &'static str {
    readme_inline("then, once the array is done:")
}

#[test]
fn gnu_parallel_recipe_merges_to_the_whole_render() {
    let version = Command::new("parallel").arg("--version").output();
    let gnu = version
        .as_ref()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).starts_with("GNU parallel"));
    if !gnu {
        engine_missing(
            "GLINT_REQUIRE_PARALLEL",
            "GNU parallel is not installed (Debian: apt-get install parallel)",
        );
        return;
    }
    let recipe = readme_block("GNU parallel over ssh hosts:");
    let script = substitute(
        recipe,
        &[
            ("-S host1,host2", "-S :".into()),
            ("--spp 256", "--spp 1".into()),
        ],
    );
    let (whole_exr, whole_png) = whole_render();
    let dir = work_dir("parallel");
    let out = sh(&dir, &script, RECIPE_TIMEOUT);
    check(&out, &format!("the GNU parallel recipe\n{script}"));
    assert_same_file(&dir.join("still.png"), whole_png);
    let out = sh(&dir, merge_exr_line(), RECIPE_TIMEOUT);
    check(&out, merge_exr_line());
    assert_same_file(&dir.join("still.exr"), whole_exr);
}

/// `SLURM_CONF` as given, else that of tools/farm/slurm-up.sh, else the
/// system's; `None` when the file does not exist (sinfo would retry for a
/// minute before saying so).
fn slurm_conf() -> Option<PathBuf> {
    let conf = match std::env::var_os("SLURM_CONF") {
        Some(c) => PathBuf::from(c),
        None => {
            let dir =
                std::env::var_os("GLINT_SLURM_DIR").unwrap_or_else(|| "/tmp/glint-slurm".into());
            let ours = Path::new(&dir).join("slurm.conf");
            if ours.exists() {
                ours
            } else {
                PathBuf::from("/etc/slurm/slurm.conf")
            }
        }
    };
    conf.exists().then_some(conf)
}

fn slurm(conf: &Path, program: &str, args: &[&str]) -> Output {
    let mut c = Command::new(program);
    c.args(args)
        .env("PATH", path_with_glint())
        .env("SLURM_CONF", conf);
    c.output()
        .unwrap_or_else(|e| panic!("{program} does not run: {e}"))
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

#[test]
fn slurm_recipe_merges_to_the_whole_render() {
    let have_sinfo = Command::new("sinfo").arg("--version").output().is_ok();
    let Some(conf) = slurm_conf().filter(|_| have_sinfo) else {
        engine_missing(
            "GLINT_REQUIRE_SLURM",
            "Slurm is not installed or has no slurm.conf (Debian: apt-get install slurm-wlm munge; then tools/farm/slurm-up.sh as root)",
        );
        return;
    };
    let node = slurm(&conf, "sinfo", &["-h", "-N", "-o", "%T %c"]);
    let state = text(&node);
    let cpus: Option<u32> = state
        .lines()
        .filter(|l| l.starts_with("idle") || l.starts_with("mix") || l.starts_with("alloc"))
        .filter_map(|l| l.split_whitespace().nth(1)?.parse().ok())
        .max();
    let Some(cpus) = cpus else {
        engine_missing(
            "GLINT_REQUIRE_SLURM",
            &format!(
                "no Slurm node is up (SLURM_CONF {}; sinfo says {state:?}, {}); start one with tools/farm/slurm-up.sh as root",
                conf.display(),
                String::from_utf8_lossy(&node.stderr).trim()
            ),
        );
        return;
    };
    let recipe = readme_block("A Slurm array job");
    let script = substitute(
        recipe,
        &[
            ("--array=0-15", "--array=0-3".into()),
            (
                "--cpus-per-task=8",
                format!("--cpus-per-task={}", cpus.min(8)),
            ),
            ("--spp 256", "--spp 1".into()),
            ("_ID/16\"", "_ID/4\"".into()),
        ],
    );
    let (whole_exr, _) = whole_render();
    let dir = work_dir("slurm");
    std::fs::write(dir.join("render.sh"), &script).unwrap();
    // `sbatch render.sh`, as the README says, from the shared folder.
    let mut c = Command::new("sbatch");
    c.arg("render.sh")
        .current_dir(&dir)
        .env("PATH", path_with_glint())
        .env("SLURM_CONF", &conf);
    let submitted = c.output().expect("sbatch runs");
    check(&submitted, &format!("sbatch render.sh\n{script}"));
    let job = text(&submitted)
        .strip_prefix("Submitted batch job ")
        .and_then(|id| id.trim().parse::<u64>().ok())
        .unwrap_or_else(|| panic!("sbatch said {:?}", text(&submitted)));

    // Wait until no task of the array is pending or running.
    let start = Instant::now();
    loop {
        let q = slurm(
            &conf,
            "squeue",
            &["-h", "-j", &job.to_string(), "-o", "%i %T"],
        );
        if q.status.success() && text(&q).is_empty() {
            break;
        }
        if start.elapsed() > RECIPE_TIMEOUT {
            let _ = slurm(&conf, "scancel", &[&job.to_string()]);
            panic!(
                "job {job} not done after {:?}: squeue says {:?} {:?}",
                RECIPE_TIMEOUT,
                text(&q),
                String::from_utf8_lossy(&q.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(250));
    }
    let shown = slurm(&conf, "scontrol", &["show", "job", &job.to_string(), "-o"]);
    let tasks: Vec<String> = text(&shown).lines().map(str::to_string).collect();
    let logs = || {
        let mut s = String::new();
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("slurm-") {
                s += &format!(
                    "--- {name}\n{}",
                    std::fs::read_to_string(e.path()).unwrap_or_default()
                );
            }
        }
        s
    };
    assert_eq!(tasks.len(), 4, "job {job}: {tasks:#?}\n{}", logs());
    for t in &tasks {
        assert!(
            t.contains("JobState=COMPLETED") && t.contains("ExitCode=0:0"),
            "job {job}: a task did not complete: {t}\n{}",
            logs()
        );
    }
    let out = sh(&dir, merge_exr_line(), RECIPE_TIMEOUT);
    check(&out, merge_exr_line());
    assert_same_file(&dir.join("still.exr"), whole_exr);
    eprintln!(
        "slurm: array job {job} of 4 tasks at --cpus-per-task={} done in {:.1} s",
        cpus.min(8),
        start.elapsed().as_secs_f64()
    );
}
