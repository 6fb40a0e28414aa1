//! `step_packed` of the five controller classes as a hand-written `METH_FASTCALL` method: the
//! one entry point of the bindings whose call overhead is a target (issue 10, item 7: the
//! Python step at most the Rust step plus 3 trivial pyo3 calls, `python/bench_step.py`).
//!
//! Everything else is a `#[pymethods]` method. For `step_packed` pyo3's generic method glue
//! was most of the cost beside the step (callgrind, instructions per call on Python 3.11):
//! its trampoline and attach guard, argument parser and `f64` extraction were 201 of the 431
//! instructions the method added to `step_into`, against 106 for a trivial call's whole Rust
//! side (`BENCHMARKS.md`, "Step cost and tail"; 138 with this method); and a `METH_FASTCALL |
//! METH_KEYWORDS` method, the only kind pyo3 generates, is not specialised by CPython 3.11's
//! call instruction (`PRECALL_NO_KW_METHOD_DESCRIPTOR_FAST` takes plain `METH_FASTCALL`), so it
//! pays a generic vectorcall as well. Here the method is a `PyMethodDef` with `METH_FASTCALL`,
//! installed on each class at module init by [`install`]:
//!
//! - CPython checks that `self` is an instance of the class (the method descriptor's check;
//!   the classes cannot be subclassed) and rejects keyword arguments ("takes no keyword
//!   arguments", a `TypeError`); [`step_packed`] checks that there are three positional ones.
//! - `dt` goes through `PyFloat_AsDouble`, as pyo3's `f64` extraction does: a float, an int or
//!   anything with `__float__`/`__index__`; otherwise the same `TypeError` as pyo3's
//!   ("argument 'dt': must be real number, not str", the original error as `__cause__`).
//! - The body is the `#[pymethods]` one was: `Ctl::step_packed` (the same checks of `x` and
//!   `out`, the same step, `ControllerFault` and latch), under the same [`Exclusive`] lock.
//! - A panic (none is reachable: the step and the checks do not panic) is caught and raised as
//!   `pyo3_runtime.PanicException`, as pyo3 does; it never unwinds into CPython.
//!
//! The `Python` token is [`Python::assume_attached`]: CPython calls a method with the thread
//! attached (holding the GIL: this extension is built for the stable ABI, which only
//! interpreters with a GIL load). pyo3's own attach count is not raised, so a `Py` dropped in
//! an error path has its reference count decremented at the next pyo3 call instead of at once
//! (pyo3's reference pool, as for a `Py` dropped on a detached thread); the path without an
//! error creates and drops no Python object.

use crate::controllers::AnyCtl;
use crate::convert::match_n;
use crate::exclusive::Exclusive;
use core::cell::UnsafeCell;
use core::ffi::CStr;
use core::panic::AssertUnwindSafe;
use pyo3::exceptions::PyTypeError;
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::pyclass::boolean_struct::True;
use pyo3::types::PyType;
use pyo3::{Borrowed, PyClass};

/// A controller class with a [`step_packed`] method: its state and its `PyMethodDef`.
pub trait PackedStep: PyClass<Frozen = True> + Sync {
    /// The class's Python name (for error messages).
    const CLASS_NAME: &'static str;
    /// The controller state the method steps.
    fn controller(&self) -> &Exclusive<AnyCtl>;
    /// The class's `PyMethodDef` of `step_packed` (a `static`: CPython keeps a pointer to it).
    fn method_def() -> &'static MethodDef;
}

/// `__doc__` of `step_packed`, with the text signature `inspect.signature` (and stubtest) read.
pub const STEP_PACKED_DOC: &CStr = c"step_packed($self, x, dt, out, /)
--

One control step on packed inputs, the fast entry point: `x` a C-contiguous float64
ndarray of shape (5, n), rows q (rad), qd (rad/s), q_d (rad), qd_d (rad/s), qdd_d
(rad/s²); `dt` in s; τ (N·m) written into `out` (a writeable C-contiguous float64
array (n,)) and `out` returned. Positional only, no conversion: anything else raises
ArrayError naming `x` or `out`. Otherwise exactly `step(*x, dt, out=out)`: the same
result bit for bit, the same ControllerFault (its `argument` names the row) and latch.";

/// A `PyMethodDef` in a `static`. CPython reads it (and keeps a pointer to it) but never writes
/// it; `UnsafeCell` because its C API takes a `*mut`.
pub struct MethodDef(UnsafeCell<ffi::PyMethodDef>);

// SAFETY: the definition is never written after construction (CPython only reads it), and its
// pointers are to 'static C strings and functions.
unsafe impl Sync for MethodDef {}

impl MethodDef {
    /// `step_packed` of the class `C`.
    pub const fn step_packed<C: PackedStep>() -> Self {
        Self(UnsafeCell::new(ffi::PyMethodDef {
            ml_name: c"step_packed".as_ptr(),
            ml_meth: ffi::PyMethodDefPointer { PyCFunctionFast: step_packed::<C> },
            ml_flags: ffi::METH_FASTCALL,
            ml_doc: STEP_PACKED_DOC.as_ptr(),
        }))
    }
}

/// Sets `C.step_packed` to the method of `C::method_def()`.
pub fn install<C: PackedStep>(py: Python<'_>) -> PyResult<()> {
    let ty: Bound<'_, PyType> = py.get_type::<C>();
    // SAFETY: the GIL is held; the definition is 'static and valid (see `MethodDef`);
    // `PyDescr_NewMethod` returns a new reference or null with an exception set.
    let descr = unsafe { Bound::from_owned_ptr_or_err(py, ffi::PyDescr_NewMethod(ty.as_type_ptr(), C::method_def().0.get()))? };
    ty.setattr("step_packed", descr)
}

/// The `METH_FASTCALL` function of `C.step_packed(x, dt, out, /)` (see the module).
///
/// # Safety
/// Called by CPython only, as a `METH_FASTCALL` method of `C`: attached, `slf` an instance of
/// `C`, `args` `nargs` borrowed references valid for the call.
unsafe extern "C" fn step_packed<C: PackedStep>(slf: *mut ffi::PyObject, args: *mut *mut ffi::PyObject, nargs: ffi::Py_ssize_t) -> *mut ffi::PyObject {
    // SAFETY: CPython calls a method on an attached thread, which stays attached until it
    // returns; the token does not outlive this call.
    let py = unsafe { Python::assume_attached() };
    // SAFETY: the caller's contract, forwarded.
    match std::panic::catch_unwind(AssertUnwindSafe(|| unsafe { step_packed_body::<C>(py, slf, args, nargs) })) {
        Ok(Ok(out)) => out,
        Ok(Err(e)) => {
            e.restore(py);
            core::ptr::null_mut()
        }
        Err(payload) => {
            panic_error(py, payload).restore(py);
            core::ptr::null_mut()
        }
    }
}

/// The body of [`step_packed`]: a new reference to `out`, or the error to raise.
///
/// # Safety
/// As [`step_packed`].
#[inline(always)]
unsafe fn step_packed_body<C: PackedStep>(py: Python<'_>, slf: *mut ffi::PyObject, args: *mut *mut ffi::PyObject, nargs: ffi::Py_ssize_t) -> PyResult<*mut ffi::PyObject> {
    if nargs != 3 {
        return Err(arity_error(C::CLASS_NAME, nargs));
    }
    // SAFETY: `slf` is an instance of `C` and the three arguments are borrowed references, all
    // valid for the call (the caller's contract).
    let (this, x, dt, out) = unsafe {
        (
            Borrowed::from_ptr(py, slf).cast_unchecked::<C>(),
            Borrowed::from_ptr(py, *args),
            Borrowed::from_ptr(py, *args.add(1)),
            Borrowed::from_ptr(py, *args.add(2)),
        )
    };
    // SAFETY: the GIL is held and `dt` is a valid object.
    let dt_s = unsafe { ffi::PyFloat_AsDouble(dt.as_ptr()) };
    // -1.0 is also a valid dt (rejected by the step as out of range): an error only if one is set.
    if dt_s == -1.0
        && let Some(e) = PyErr::take(py)
    {
        return Err(dt_error(py, e));
    }
    let mut inner = this.get().controller().lock(py, "step_packed")?;
    match_n!(AnyCtl, &mut *inner, c => c.step_packed(py, &x, dt_s, &out))?;
    drop(inner);
    Ok(out.to_owned().into_ptr())
}

/// The `TypeError` of a call with other than three positional arguments (in CPython's words).
#[cold]
#[inline(never)]
fn arity_error(class: &str, nargs: ffi::Py_ssize_t) -> PyErr {
    PyTypeError::new_err(format!("{class}.step_packed() takes exactly 3 positional arguments (x, dt, out) ({nargs} given)"))
}

/// The `TypeError` of a `dt` that is not a number, as pyo3 words it for its methods.
#[cold]
#[inline(never)]
fn dt_error(py: Python<'_>, cause: PyErr) -> PyErr {
    let e = PyTypeError::new_err(format!("argument 'dt': {}", cause.value(py)));
    e.set_cause(py, Some(cause));
    e
}

/// A caught panic as `pyo3_runtime.PanicException`, its message the panic's.
#[cold]
#[inline(never)]
fn panic_error(_py: Python<'_>, payload: Box<dyn core::any::Any + Send>) -> PyErr {
    let msg = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or("panic in step_packed");
    pyo3::panic::PanicException::new_err(msg.to_string())
}
