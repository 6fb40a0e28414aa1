//! Long Rust work that Python signals interrupt (Ctrl-C during `simulate`).
//!
//! CPython runs a signal's Python handler (SIGINT's raises `KeyboardInterrupt`) only when the
//! main thread executes Python code or calls `PyErr_CheckSignals`; a call that releases the
//! GIL for the whole of a long Rust computation never does, so Ctrl-C used to wait for the end
//! of the run. [`run_interruptible`] runs the work on a worker thread with the GIL released
//! and a shared cancel flag, while the calling thread waits for it in slices of [`POLL`]:
//! between two slices it takes the GIL and calls `py.check_signals()`. When a handler raises
//! (`KeyboardInterrupt`, or whatever a user handler raises, e.g. `SystemExit` from a SIGTERM
//! handler), it sets the flag, waits for the worker to stop and returns that exception; the
//! work's result is dropped, never half returned. The work reads the flag once per control
//! period (srex-sim `RunOptions::cancel`, `run_many_with`), so it stops within one period
//! (tens of µs) of the flag being set; a cancelled run skips its metrics, whose cost grows
//! with the recording (srex-sim `RunOptions::cancel`), so the stop does not depend on how far
//! the run got.
//!
//! Latency from the signal to the exception: at most one [`POLL`] plus the time to take the
//! GIL, one control period and the join; `python/tests/test_interrupt.py` measures it against
//! the 0.1 s. Only the main thread runs signal handlers (CPython): called from
//! another thread, the work is not interruptible, as any Python code on that thread is not.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::panic::AssertUnwindSafe;
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Duration;

/// How long the calling thread waits with the GIL released between two signal checks.
pub const POLL: Duration = Duration::from_millis(10);

/// The worker's result, handed to the waiting thread.
struct Slot<R> {
    value: Mutex<Option<R>>,
    ready: Condvar,
}

impl<R> Slot<R> {
    /// Waits up to `timeout` for the result; `None` if it is not there yet.
    fn wait(&self, timeout: Duration) -> Option<R> {
        let guard = self.value.lock().unwrap_or_else(PoisonError::into_inner);
        let (mut guard, _) = self.ready.wait_timeout_while(guard, timeout, |v| v.is_none()).unwrap_or_else(PoisonError::into_inner);
        guard.take()
    }

    fn put(&self, r: R) {
        *self.value.lock().unwrap_or_else(PoisonError::into_inner) = Some(r);
        self.ready.notify_all();
    }
}

/// Runs `work(cancel)` on a worker thread, GIL released, and returns its result; a Python
/// signal handler that raises meanwhile sets `cancel` and its exception is returned instead
/// (see the module). A panic of the work is resumed on the calling thread (pyo3 raises it as
/// `PanicException`), as when the work ran on it.
pub fn run_interruptible<R: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> R + Send) -> PyResult<R> {
    run_interruptible_with(py, work, |_| Ok(()))
}

/// [`run_interruptible`] that also calls `tick` on the calling thread, with the GIL, between
/// two waits (every [`POLL`] at most), e.g. to hand progress to a Python callback. An error of
/// `tick` (the callback raised) stops the work as a signal does and is returned.
pub fn run_interruptible_with<R: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> R + Send, mut tick: impl FnMut(Python<'_>) -> PyResult<()>) -> PyResult<R> {
    let cancel = AtomicBool::new(false);
    let slot = Slot { value: Mutex::new(None), ready: Condvar::new() };
    std::thread::scope(|s| {
        let (cancel, slot) = (&cancel, &slot);
        let worker = s.spawn(move || slot.put(std::panic::catch_unwind(AssertUnwindSafe(|| work(cancel)))));
        loop {
            if let Some(r) = py.detach(|| slot.wait(POLL)) {
                // `put` was the worker's last act: the join (by the scope) is immediate.
                return Ok(r.unwrap_or_else(|panic| std::panic::resume_unwind(panic)));
            }
            if let Err(e) = py.check_signals().and_then(|()| tick(py)) {
                cancel.store(true, Ordering::Relaxed);
                // The work stops within one control period; its result (or panic) is dropped
                // with the slot: the signal's exception is what the caller gets.
                let _stopped = py.detach(move || worker.join());
                return Err(e);
            }
        }
    })
}
