//! One caller at a time for the classes with mutable state (the five controllers,
//! `TdeCondition`).
//!
//! Such a class is `frozen` (no pyo3 borrow flag) and keeps its state in an [`Exclusive`]: a
//! mutex taken with `try_lock` for the duration of one call. Under the GIL two calls on one
//! object overlap only when the first runs Python code while it holds the state (converting
//! an array-like with a Python `__array__`, a pandas Series, ...) and another thread takes the
//! GIL meanwhile; the second call then raises `mstfl.ConcurrentUseError` (a `RuntimeError`
//! naming the class and the method) at once, without touching the state. It never waits:
//! waiting for the lock while holding the GIL would deadlock with the first call, which needs
//! the GIL to finish. A controller's state is a time series (TDE history, integrals, rate
//! limit, fault latch): interleaving two threads' steps on it is a bug in the caller, which
//! this reports instead of serialising; calls that do not overlap in time cannot be told
//! apart from one thread's and are not reported.

use crate::errors::concurrent_use_error;
use pyo3::prelude::*;
use std::sync::{Mutex, MutexGuard, TryLockError};

/// State of a Python object that one call at a time may use (see the module).
pub struct Exclusive<T> {
    state: Mutex<T>,
    type_name: &'static str,
}

impl<T> Exclusive<T> {
    /// `state` of an instance of the Python class `type_name`.
    pub fn new(state: T, type_name: &'static str) -> Self {
        Self { state: Mutex::new(state), type_name }
    }

    /// The state for the call `method`, or `ConcurrentUseError` if another call holds it.
    pub fn lock(&self, py: Python<'_>, method: &'static str) -> PyResult<MutexGuard<'_, T>> {
        match self.state.try_lock() {
            Ok(g) => Ok(g),
            // A panic in an earlier call (raised as PanicException) poisoned the mutex: carry on
            // with the state it left, as pyo3's borrow flag did (it is released on a panic).
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(concurrent_use_error(py, self.type_name, method)),
        }
    }
}
