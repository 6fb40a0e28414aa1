//! SIGINT and SIGTERM for the long commands (`reproduce`, `simulate`, `sweep`).
//!
//! The first SIGINT (Ctrl-C) or SIGTERM sets a flag and nothing else: the runs stop after
//! their current control period (the cancel flag of `srex_sim::run_with` / `run_many_with`),
//! the file being written is finished and closed (for `simulate`'s streaming MCAP: the
//! open chunk and the summary), no new file is started, the manifest is written with status
//! `interrupted`, and the command exits with `128 + signal`: 130 for SIGINT, 143 for
//! SIGTERM (for `sweep`: the rows of the runs already finished are written as a part and
//! `status.json` says `interrupted`; the same command resumes). A second signal while that
//! happens exits at once with the same code, leaving the files written so far (complete,
//! under their final names) and possibly no manifest.
//!
//! # Limitations
//! Off Unix no handler is installed (the default Ctrl-C behaviour applies).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The signal flags of one command.
pub struct Signals {
    cancel: Arc<AtomicBool>,
    which: Arc<AtomicUsize>,
}

#[cfg(unix)]
const HANDLED: [(i32, &str); 2] = [(signal_hook::consts::SIGINT, "SIGINT"), (signal_hook::consts::SIGTERM, "SIGTERM")];

impl Signals {
    /// Installs the handlers (module docs).
    pub fn install() -> Result<Self, String> {
        let s = Self { cancel: Arc::new(AtomicBool::new(false)), which: Arc::new(AtomicUsize::new(0)) };
        #[cfg(unix)]
        for (sig, name) in HANDLED {
            let err = |e: std::io::Error| format!("cannot install the {name} handler: {e}");
            // The shutdown goes first: it fires only when the flag was set by an earlier signal.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&s.cancel)).map_err(err)?;
            signal_hook::flag::register_usize(sig, Arc::clone(&s.which), sig as usize).map_err(err)?;
            signal_hook::flag::register(sig, Arc::clone(&s.cancel)).map_err(err)?;
        }
        Ok(s)
    }

    /// The flag the first signal sets, for the runs and the run directory.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.cancel)
    }

    /// The signal received, as `(name, exit code)`, if any.
    pub fn received(&self) -> Option<(&'static str, u8)> {
        if !self.cancel.load(Ordering::SeqCst) {
            return None;
        }
        let n = self.which.load(Ordering::SeqCst);
        #[cfg(unix)]
        for (sig, name) in HANDLED {
            if n == sig as usize {
                return Some((name, (128 + sig) as u8));
            }
        }
        Some(("a signal", if n > 0 && n < 128 { 128 + n as u8 } else { 1 }))
    }
}
