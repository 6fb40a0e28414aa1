//! One caller at a time for the classes with mutable state (the five controllers,
//! `TdeCondition`).
//!
//! Such a class is `frozen` (no pyo3 borrow flag) and keeps its state in an [`Exclusive`]: a
//! flag taken for the duration of one call, a mutex that never waits. Taking it is one atomic
//! compare-exchange, releasing it one release store (`std::sync::Mutex::try_lock` and its
//! guard cost a second locked instruction, an exchange to wake waiters that cannot exist here,
//! and two reads of the panic count for poisoning: about 20 of the 431 instructions pyo3's
//! `step_packed` added to the step, and each locked instruction also waits for the store buffer
//! to drain). Under the GIL two calls on one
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
use core::cell::UnsafeCell;
use core::ops::{Deref, DerefMut};
use core::sync::atomic::{AtomicBool, Ordering};
use pyo3::prelude::*;

/// State of a Python object that one call at a time may use (see the module).
pub struct Exclusive<T> {
    busy: AtomicBool,
    state: UnsafeCell<T>,
    type_name: &'static str,
}

// SAFETY: `state` is reached only through an `ExclusiveGuard`, and at most one guard exists at a
// time: `lock` creates one only after swapping `busy` from false to true (Acquire), and the
// guard's drop (also on unwinding) stores false (Release), so the next holder sees every write
// of the previous one. That is a mutex, hence `Sync` for `T: Send` as `Mutex<T>` is.
unsafe impl<T: Send> Sync for Exclusive<T> {}

impl<T> Exclusive<T> {
    /// `state` of an instance of the Python class `type_name`.
    pub fn new(state: T, type_name: &'static str) -> Self {
        Self { busy: AtomicBool::new(false), state: UnsafeCell::new(state), type_name }
    }

    /// The state for the call `method`, or `ConcurrentUseError` if another call holds it.
    ///
    /// A panic in an earlier call (raised as `PanicException`) released the state as it
    /// unwound: the next call carries on with the state that call left (pyo3's borrow flag
    /// behaved the same; there is no poisoning).
    #[inline(always)]
    pub fn lock(&self, py: Python<'_>, method: &'static str) -> PyResult<ExclusiveGuard<'_, T>> {
        match self.busy.compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed) {
            Ok(_) => Ok(ExclusiveGuard { owner: self }),
            Err(_) => Err(concurrent_use_error(py, self.type_name, method)),
        }
    }
}

/// The state of an [`Exclusive`] for one call; released when dropped.
pub struct ExclusiveGuard<'a, T> {
    owner: &'a Exclusive<T>,
}

impl<T> Deref for ExclusiveGuard<'_, T> {
    type Target = T;
    #[inline(always)]
    fn deref(&self) -> &T {
        // SAFETY: this guard is the only one (see the `Sync` impl); it lives no longer than `owner`.
        unsafe { &*self.owner.state.get() }
    }
}

impl<T> DerefMut for ExclusiveGuard<'_, T> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut T {
        // SAFETY: as in `deref`; `&mut self` makes this the only reference through the guard.
        unsafe { &mut *self.owner.state.get() }
    }
}

impl<T> Drop for ExclusiveGuard<'_, T> {
    #[inline(always)]
    fn drop(&mut self) {
        self.owner.busy.store(false, Ordering::Release);
    }
}
