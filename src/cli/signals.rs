//! SIGINT (Ctrl-C), SIGTERM (a scheduler's cancel, a time limit) and
//! SIGHUP: the unfinished output files are removed
//! ([`glint::output::remove_pending`]), a line says so, and glint exits
//! with 128 + the signal's number (130, 143, 129), as a shell reports a
//! process killed by it.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Starts the thread that waits for the signals. Without it (should the
/// handler fail to install) the signals keep their default action.
pub fn install() {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let _ = std::thread::Builder::new()
        .name("glint-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let removed = glint::output::remove_pending();
                let name = match sig {
                    SIGINT => "SIGINT",
                    SIGTERM => "SIGTERM",
                    _ => "SIGHUP",
                };
                let files = match removed {
                    0 => String::new(),
                    1 => ": removed 1 unfinished output file".into(),
                    n => format!(": removed {n} unfinished output files"),
                };
                super::out::last_words(&format!("glint: stopped by {name}{files}"));
                std::process::exit(128 + sig);
            }
        });
}
