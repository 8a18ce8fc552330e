//! The hostile-input inventory shared by `tests/hostile_inventory.rs` (one
//! test per class, each case's expected refusal or warning) and
//! `tests/hostile_harness.rs` (every case under an address-space and a
//! time limit): how a case is set up, run and judged.
#![allow(dead_code)]

pub mod cases;
pub mod degenerate;
pub mod round1;
pub mod shaders;
pub mod skins;
pub mod textures;

use std::ffi::OsString;
use std::io::Read;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Address space a case may use (`setrlimit(RLIMIT_AS)`): 2 GiB.
pub const ADDRESS_SPACE: u64 = 2 << 30;

/// Time a case may take before it counts as a hang.
pub const TIME_LIMIT: Duration = Duration::from_secs(60);

/// Where a case's standard streams go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Io {
    /// Captured.
    Normal,
    /// stdout is a pipe whose reader is gone (EPIPE).
    StdoutClosed,
    /// stdout is /dev/full (ENOSPC).
    StdoutFull,
    /// stderr is /dev/full.
    StderrFull,
}

/// What a case must do.
#[derive(Debug, Clone, Copy)]
pub enum Expect {
    /// Exit 1 with one line on stderr holding every string, and no output.
    Refused(&'static [&'static str]),
    /// Exit 0 with stderr holding every string (warnings).
    Done(&'static [&'static str]),
    /// This exit status, stderr holding every string.
    Exit(i32, &'static [&'static str]),
}

/// A case made in its folder: the command line and the files to watch.
pub struct Setup {
    /// Arguments of `glint` (run in the case's folder).
    pub args: Vec<OsString>,
    /// Extra environment.
    pub env: Vec<(String, String)>,
    /// Where the streams go.
    pub io: Io,
    /// Input files whose bytes must not change.
    pub inputs: Vec<PathBuf>,
    /// Files that must not exist afterwards when the case is refused.
    pub outputs: Vec<PathBuf>,
}

impl Setup {
    /// `glint ARGS...`, output `out.png` watched.
    pub fn new(args: &[&str]) -> Setup {
        Setup {
            args: args.iter().map(OsString::from).collect(),
            env: Vec::new(),
            io: Io::Normal,
            inputs: Vec::new(),
            outputs: Vec::new(),
        }
    }

    /// Watches `files` (relative to the case's folder) as inputs.
    pub fn inputs(mut self, dir: &Path, files: &[&str]) -> Setup {
        self.inputs.extend(files.iter().map(|f| dir.join(f)));
        self
    }

    /// Files that must not be written.
    pub fn outputs(mut self, dir: &Path, files: &[&str]) -> Setup {
        self.outputs.extend(files.iter().map(|f| dir.join(f)));
        self
    }

    /// An environment variable.
    pub fn env(mut self, k: &str, v: &str) -> Setup {
        self.env.push((k.into(), v.into()));
        self
    }

    /// Where the streams go.
    pub fn io(mut self, io: Io) -> Setup {
        self.io = io;
        self
    }
}

/// One hostile case.
pub struct Case {
    /// What it tries.
    pub name: String,
    /// The class of issue 15 (1 files that are not files ... 9 promises),
    /// 0 for the first round's inventory.
    pub class: u8,
    /// Makes its files in the folder and says how to run it.
    pub setup: Box<dyn Fn(&Path) -> Setup>,
    /// What it must do.
    pub expect: Expect,
}

impl Case {
    /// A case of `class`.
    pub fn new(
        class: u8,
        name: &str,
        expect: Expect,
        setup: impl Fn(&Path) -> Setup + 'static,
    ) -> Case {
        Case {
            name: name.to_string(),
            class,
            setup: Box::new(setup),
            expect,
        }
    }
}

/// What a run did.
#[derive(Debug)]
pub struct Ran {
    /// Exit code (None when killed by a signal).
    pub code: Option<i32>,
    /// The signal that killed it.
    pub signal: Option<i32>,
    /// Killed for running past the time limit.
    pub timed_out: bool,
    /// Captured stdout and stderr (empty when redirected).
    pub stdout: String,
    pub stderr: String,
    /// How long it took.
    pub elapsed: Duration,
}

fn hash(p: &Path) -> Option<u64> {
    use std::hash::{Hash, Hasher};
    let bytes = std::fs::read(p).ok()?;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    bytes.hash(&mut h);
    Some(h.finish())
}

/// A fresh folder for a case.
pub fn case_dir(group: &str, name: &str) -> PathBuf {
    let slug: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(slug);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `glint` as `setup` says, in `dir`, with the address space limited
/// to `address_space` bytes (None: unlimited) and killed after `time`.
/// The binary under test: glint's, or `GLINT_HOSTILE_BIN` (to show that
/// the cases fail on another build, e.g. an older main:
/// `GLINT_HOSTILE_BIN=/path/to/old/glint cargo test --release --test
/// hostile_inventory`).
pub fn binary() -> PathBuf {
    std::env::var_os("GLINT_HOSTILE_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_glint")))
}

pub fn run(dir: &Path, setup: &Setup, address_space: Option<u64>, time: Duration) -> Ran {
    let mut cmd = Command::new(binary());
    cmd.args(&setup.args).current_dir(dir).stdin(Stdio::null());
    for (k, v) in &setup.env {
        cmd.env(k, v);
    }
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    match setup.io {
        Io::Normal | Io::StdoutClosed => {
            cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
        }
        Io::StdoutFull => {
            cmd.stdout(full()).stderr(Stdio::piped());
        }
        Io::StderrFull => {
            cmd.stdout(Stdio::piped()).stderr(full());
        }
    }
    if let Some(limit) = address_space {
        // SAFETY: setrlimit is async-signal-safe; nothing else runs here.
        unsafe {
            cmd.pre_exec(move || {
                let l = libc::rlimit {
                    rlim_cur: limit,
                    rlim_max: limit,
                };
                if libc::setrlimit(libc::RLIMIT_AS, &l) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    let start = Instant::now();
    let mut child = cmd.spawn().expect("glint runs");
    let mut stdout = child.stdout.take();
    if setup.io == Io::StdoutClosed {
        drop(stdout.take());
    }
    let mut stderr = child.stderr.take();
    // Drain the pipes in threads so a chatty child never blocks.
    let reader = |p: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut s = Vec::new();
            if let Some(mut p) = p {
                let _ = p.read_to_end(&mut s);
            }
            String::from_utf8_lossy(&s).into_owned()
        })
    };
    let out_t = reader(stdout.take().map(|p| Box::new(p) as Box<dyn Read + Send>));
    let err_t = reader(stderr.take().map(|p| Box::new(p) as Box<dyn Read + Send>));
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > time {
            timed_out = true;
            let _ = child.kill();
            break child.wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Ran {
        code: status.code(),
        signal: status.signal(),
        timed_out,
        stdout: out_t.join().unwrap(),
        stderr: err_t.join().unwrap(),
        elapsed: start.elapsed(),
    }
}

/// The harness's rule for any case: no hang, no signal, no abort, no
/// panic (exit 101, "internal error"), no input changed. `Err` says which.
pub fn check_harness(
    name: &str,
    ran: &Ran,
    before: &[(PathBuf, Option<u64>)],
) -> Result<(), String> {
    if ran.timed_out {
        return Err(format!("{name}: hung (killed after {:?})", ran.elapsed));
    }
    if let Some(sig) = ran.signal {
        return Err(format!(
            "{name}: killed by signal {sig} (abort?); stderr: {}",
            ran.stderr
        ));
    }
    if ran.code == Some(101)
        || ran.stderr.contains("internal error")
        || ran.stderr.contains("panicked")
    {
        return Err(format!("{name}: panicked: {}", ran.stderr));
    }
    for (p, h) in before {
        if hash(p) != *h {
            return Err(format!("{name}: the input {} changed", p.display()));
        }
    }
    Ok(())
}

/// The case's expectation. `Err` says what differs.
pub fn check_expect(name: &str, setup: &Setup, expect: Expect, ran: &Ran) -> Result<(), String> {
    let has = |all: &[&str]| -> Result<(), String> {
        for e in all {
            if !ran.stderr.contains(e) {
                return Err(format!("{name}: expected {e:?} in stderr: {}", ran.stderr));
            }
        }
        Ok(())
    };
    match expect {
        Expect::Refused(msg) => {
            if ran.code != Some(1) {
                return Err(format!(
                    "{name}: exit {:?}, not 1: {}",
                    ran.code, ran.stderr
                ));
            }
            if setup.io != Io::StderrFull && ran.stderr.trim_end().lines().count() != 1 {
                return Err(format!("{name}: not one line: {}", ran.stderr));
            }
            for o in &setup.outputs {
                if o.exists() {
                    return Err(format!("{name}: wrote {}", o.display()));
                }
            }
            has(msg)
        }
        Expect::Done(msg) => {
            if ran.code != Some(0) {
                return Err(format!("{name}: exit {:?}: {}", ran.code, ran.stderr));
            }
            has(msg)
        }
        Expect::Exit(code, msg) => {
            if ran.code != Some(code) {
                return Err(format!(
                    "{name}: exit {:?}, not {code}: {}",
                    ran.code, ran.stderr
                ));
            }
            has(msg)
        }
    }
}

/// Sets up and runs one case under the limits; both rules checked.
pub fn run_case(group: &str, case: &Case, limited: bool) -> Result<Ran, String> {
    let dir = case_dir(group, &case.name);
    let setup = (case.setup)(&dir);
    let before: Vec<(PathBuf, Option<u64>)> =
        setup.inputs.iter().map(|p| (p.clone(), hash(p))).collect();
    let ran = run(&dir, &setup, limited.then_some(ADDRESS_SPACE), TIME_LIMIT);
    check_harness(&case.name, &ran, &before)?;
    check_expect(&case.name, &setup, case.expect, &ran)?;
    Ok(ran)
}

/// Runs every case of `class` (all with `None`), collecting failures.
pub fn run_class(group: &str, class: Option<u8>) {
    let mut failures = Vec::new();
    let mut count = 0;
    let mut all = cases::all();
    all.extend(round1::all());
    all.extend(shaders::class10());
    all.extend(textures::class11());
    all.extend(skins::class12());
    for case in all.iter().filter(|c| class.is_none_or(|k| c.class == k)) {
        count += 1;
        if let Err(e) = run_case(group, case, true) {
            failures.push(e);
        }
    }
    assert!(count > 0, "no cases in class {class:?}");
    assert!(
        failures.is_empty(),
        "{} of {count} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Writes `bytes` at `dir/name`, returning the path.
pub fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Makes a FIFO at `dir/name`.
pub fn fifo(dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(name);
    let c = std::ffi::CString::new(p.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    p
}

/// A scene that renders quickly: a cube under a point light.
pub const SMALL: &str = "[render]\nwidth = 24\nheight = 16\n[[objects]]\nprimitive = \"cube\"\n[[lights]]\ntype = \"point\"\nposition = [0, 3, 4]\n";
