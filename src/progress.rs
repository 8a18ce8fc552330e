//! Progress reporting for long work.
//!
//! The library reports through the [`Progress`] trait; [`Reporter`] is the
//! command line's: an indicatif bar with elapsed time and ETA when stderr
//! is a terminal, a plain line every 5 s when it is not (logs, CI: printed
//! by a ticker thread, so a long step of the work does not silence it),
//! nothing when quiet.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Receives progress of a piece of work made of `total` units.
pub trait Progress: Sync {
    /// Work named `label` of `total` units starts.
    fn begin(&self, label: &str, total: u64);
    /// `n` more units are done.
    fn advance(&self, n: u64);
    /// The work is over.
    fn end(&self);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn begin(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn end(&self) {}
}

/// How a [`Reporter`] shows progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Nothing at all.
    Quiet,
    /// A live bar (stderr is a terminal).
    Bar,
    /// A plain line at most every few seconds.
    Lines,
}

/// What the reporter and its ticker thread share.
struct Shared {
    mode: Mode,
    bar: Mutex<Option<ProgressBar>>,
    label: Mutex<String>,
    started: Mutex<Instant>,
    done: AtomicU64,
    total: AtomicU64,
    interval: Duration,
    /// The first failed write to stderr.
    failed: Mutex<Option<String>>,
}

impl Shared {
    /// Writes one line to stderr; a failure is remembered, not raised
    /// (progress comes from worker threads).
    fn line(&self, msg: &str) {
        let mut err = std::io::stderr().lock();
        if let Err(e) = writeln!(err, "{msg}").and_then(|_| err.flush())
            && let Ok(mut f) = self.failed.lock()
        {
            f.get_or_insert_with(|| format!("cannot write to standard error: {e}"));
        }
    }

    fn progress_line(&self) {
        let done = self.done.load(Ordering::Relaxed);
        let total = self.total.load(Ordering::Relaxed).max(1);
        let elapsed = self
            .started
            .lock()
            .map_or(0.0, |s| s.elapsed().as_secs_f64());
        let frac = (done as f64 / total as f64).min(1.0);
        let eta = if frac > 0.0 {
            format!("{:.1} s", elapsed * (1.0 - frac) / frac)
        } else {
            "unknown".to_string()
        };
        let label = self.label.lock().map(|l| l.clone()).unwrap_or_default();
        self.line(&format!(
            "{label}: {:.0}% ({done}/{total}), {elapsed:.1} s elapsed, ETA {eta}",
            frac * 100.0
        ));
    }
}

/// The command line's progress reporter on stderr. In [`Mode::Lines`] a
/// ticker thread prints the state every interval (5 s; the environment
/// variable `GLINT_PROGRESS_INTERVAL` in seconds changes it) while work
/// runs, however coarse the work's own steps are. A failed write to stderr
/// is remembered ([`Reporter::write_error`]) for the command to report.
pub struct Reporter {
    shared: Arc<Shared>,
    ticker: Mutex<Option<(mpsc::Sender<()>, JoinHandle<()>)>>,
}

impl Reporter {
    /// A bar on a terminal, plain lines otherwise, nothing if `quiet`.
    pub fn for_stderr(quiet: bool) -> Self {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bar
        } else {
            Mode::Lines
        };
        Self::new(mode)
    }

    /// A reporter in a given mode.
    pub fn new(mode: Mode) -> Self {
        let interval = std::env::var("GLINT_PROGRESS_INTERVAL")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|s| s.is_finite() && *s > 0.0)
            .map_or(Duration::from_secs(5), Duration::from_secs_f64);
        Reporter {
            shared: Arc::new(Shared {
                mode,
                bar: Mutex::new(None),
                label: Mutex::new(String::new()),
                started: Mutex::new(Instant::now()),
                done: AtomicU64::new(0),
                total: AtomicU64::new(0),
                interval,
                failed: Mutex::new(None),
            }),
            ticker: Mutex::new(None),
        }
    }

    /// The reporter's mode.
    pub fn mode(&self) -> Mode {
        self.shared.mode
    }

    /// Prints a message on stderr without tearing the bar (unless quiet).
    pub fn say(&self, msg: &str) {
        if self.shared.mode == Mode::Quiet {
            return;
        }
        match self.shared.bar.lock().unwrap().as_ref() {
            Some(bar) => bar.println(msg),
            None => self.shared.line(msg),
        }
    }

    /// The first write to stderr that failed, if any.
    pub fn write_error(&self) -> Option<String> {
        self.shared.failed.lock().ok().and_then(|f| f.clone())
    }

    fn stop_ticker(&self) {
        if let Some((stop, handle)) = self.ticker.lock().unwrap().take() {
            drop(stop);
            let _ = handle.join();
        }
    }
}

impl Drop for Reporter {
    fn drop(&mut self) {
        self.stop_ticker();
    }
}

impl Progress for Reporter {
    fn begin(&self, label: &str, total: u64) {
        self.stop_ticker();
        let sh = &self.shared;
        sh.done.store(0, Ordering::Relaxed);
        sh.total.store(total, Ordering::Relaxed);
        *sh.label.lock().unwrap() = label.to_string();
        *sh.started.lock().unwrap() = Instant::now();
        match sh.mode {
            Mode::Quiet => {}
            Mode::Bar => {
                let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
                bar.set_style(
                    ProgressStyle::with_template(
                        "{msg:>12} [{bar:32}] {percent:>3}%  {elapsed_precise} elapsed, ETA {eta_precise}",
                    )
                    .expect("a valid template")
                    .progress_chars("=> "),
                );
                bar.set_message(label.to_string());
                *sh.bar.lock().unwrap() = Some(bar);
            }
            Mode::Lines => {
                let (stop, wait) = mpsc::channel::<()>();
                let shared = Arc::clone(sh);
                let handle = std::thread::Builder::new()
                    .name("glint-progress".into())
                    .spawn(move || {
                        while let Err(mpsc::RecvTimeoutError::Timeout) =
                            wait.recv_timeout(shared.interval)
                        {
                            shared.progress_line();
                        }
                    });
                if let Ok(handle) = handle {
                    *self.ticker.lock().unwrap() = Some((stop, handle));
                }
            }
        }
    }

    fn advance(&self, n: u64) {
        let done = self.shared.done.fetch_add(n, Ordering::Relaxed) + n;
        if self.shared.mode == Mode::Bar
            && let Some(bar) = self.shared.bar.lock().unwrap().as_ref()
        {
            bar.set_position(done);
        }
    }

    fn end(&self) {
        self.stop_ticker();
        if let Some(bar) = self.shared.bar.lock().unwrap().take() {
            bar.finish_and_clear();
        }
    }
}
