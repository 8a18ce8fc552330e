//! Progress reporting for long work.
//!
//! The library reports through the [`Progress`] trait; [`Reporter`] is the
//! command line's: an indicatif bar with elapsed time and ETA when stderr
//! is a terminal, plain periodic lines when it is not (logs, CI), nothing
//! when quiet.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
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

struct Lines {
    label: String,
    started: Instant,
    last: Instant,
}

/// The command line's progress reporter on stderr.
pub struct Reporter {
    mode: Mode,
    bar: Mutex<Option<ProgressBar>>,
    lines: Mutex<Option<Lines>>,
    done: AtomicU64,
    total: AtomicU64,
    interval: Duration,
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
        Reporter {
            mode,
            bar: Mutex::new(None),
            lines: Mutex::new(None),
            done: AtomicU64::new(0),
            total: AtomicU64::new(0),
            interval: Duration::from_secs(5),
        }
    }

    /// The reporter's mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Prints a message on stderr without tearing the bar (unless quiet).
    pub fn say(&self, msg: &str) {
        if self.mode == Mode::Quiet {
            return;
        }
        match self.bar.lock().unwrap().as_ref() {
            Some(bar) => bar.println(msg),
            None => eprintln!("{msg}"),
        }
    }
}

impl Progress for Reporter {
    fn begin(&self, label: &str, total: u64) {
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
        match self.mode {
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
                *self.bar.lock().unwrap() = Some(bar);
            }
            Mode::Lines => {
                let now = Instant::now();
                *self.lines.lock().unwrap() = Some(Lines {
                    label: label.to_string(),
                    started: now,
                    last: now,
                });
            }
        }
    }

    fn advance(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        match self.mode {
            Mode::Quiet => {}
            Mode::Bar => {
                if let Some(bar) = self.bar.lock().unwrap().as_ref() {
                    bar.set_position(done);
                }
            }
            Mode::Lines => {
                let mut guard = self.lines.lock().unwrap();
                if let Some(l) = guard.as_mut() {
                    let now = Instant::now();
                    if now.duration_since(l.last) >= self.interval {
                        l.last = now;
                        let total = self.total.load(Ordering::Relaxed).max(1);
                        let elapsed = now.duration_since(l.started).as_secs_f64();
                        let frac = done as f64 / total as f64;
                        let eta = if frac > 0.0 {
                            elapsed * (1.0 - frac) / frac
                        } else {
                            0.0
                        };
                        let mut err = std::io::stderr().lock();
                        let _ = writeln!(
                            err,
                            "{}: {:.0}% ({done}/{total}), {elapsed:.1} s elapsed, ETA {eta:.1} s",
                            l.label,
                            frac * 100.0
                        );
                    }
                }
            }
        }
    }

    fn end(&self) {
        if let Some(bar) = self.bar.lock().unwrap().take() {
            bar.finish_and_clear();
        }
        self.lines.lock().unwrap().take();
    }
}
