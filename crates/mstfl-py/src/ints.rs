//! Integer arguments: every count, index, seed and joint count the bindings take.
//!
//! pyo3 converts a Python int to a Rust `usize` / `u64` with an `OverflowError` for a
//! negative or too large value, and names no argument. Every unsigned argument of the
//! bindings goes through this module instead: any int (anything with `__index__`, e.g. a
//! numpy integer or a bool; not a float or a str) in range is accepted; a value out of range
//! raises `mstfl.ConfigError` (a `ValueError`) whose `.field` is the argument's name and
//! whose message starts with it (`substeps: expected an int in 0 ..= 18446744073709551615,
//! got -1`); a joint count `n` out of range raises `mstfl.ArrayError`, as `n=0` and `n=17`
//! do; not an int raises `TypeError` naming the argument.
//!
//! Arguments take the extractors below with `#[pyo3(from_py_with = ints::substeps)]`, so
//! the Rust type and the default of the signature (and with them the Python signature) stay
//! as they were: one named extractor per argument name (pyo3 hands an extractor the object
//! only, not the argument's name), each a one-line call of [`unsigned`].

use crate::convert::{MAX_N, joint_count_error};
use crate::errors::{config_error, gain_error};
use core::fmt::Display;
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use srex_sim::ConfigError;

/// The unsigned Rust integer types arguments are converted to.
pub trait Unsigned: Copy + Display + TryFrom<i128> {
    /// The largest value (for the message).
    const MAX: Self;
}

macro_rules! unsigned_types {
    ($($t:ty),*) => { $( impl Unsigned for $t { const MAX: Self = <$t>::MAX; } )* };
}
unsigned_types!(u8, u16, u32, u64, usize);

/// The value of the Python int `obj` (via `__index__`), `Ok(None)` when it does not fit an
/// `i128`; `TypeError` naming `name` when `obj` is not an int.
fn index(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<i128>> {
    match obj.extract::<i128>() {
        Ok(v) => Ok(Some(v)),
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => Ok(None),
        Err(e) if e.is_instance_of::<PyTypeError>(obj.py()) => {
            let tname = obj.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
            Err(PyTypeError::new_err(format!("{name}: expected an int, got {tname}")))
        }
        Err(e) => Err(e),
    }
}

fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map_or_else(|_| "?".into(), |r| r.to_string())
}

/// `obj` as an unsigned integer `T`; out of `0 ..= T::MAX`: `ConfigError` with field `name`.
pub fn unsigned<T: Unsigned>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<T> {
    match index(obj, name)?.and_then(|v| T::try_from(v).ok()) {
        Some(v) => Ok(v),
        None => Err(config_error(obj.py(), &ConfigError::new(name, format!("expected an int in 0 ..= {}, got {}", T::MAX, repr(obj))))),
    }
}

/// `obj` as `T` for a controller setting: out of range is a `GainError` on `parameter`
/// (with `reason`), as the core's own check of that setting raises.
pub fn unsigned_gain<T: Unsigned>(obj: &Bound<'_, PyAny>, parameter: &'static str, reason: &'static str) -> PyResult<T> {
    match index(obj, parameter)?.and_then(|v| T::try_from(v).ok()) {
        Some(v) => Ok(v),
        None => Err(gain_error(obj.py(), mstfl_core::GainError { parameter, joint: None, reason })),
    }
}

/// [`unsigned`], `None` for Python's `None`.
pub fn optional<T: Unsigned>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<T>> {
    if obj.is_none() { Ok(None) } else { unsigned(obj, name).map(Some) }
}

/// `obj` as `usize`, or `default` when absent (the keyword-argument constructors that read
/// `Option<&Bound>`).
pub fn unsigned_or(obj: Option<&Bound<'_, PyAny>>, name: &str, default: usize) -> PyResult<usize> {
    obj.map_or(Ok(default), |o| unsigned(o, name))
}

/// A joint count `n`: out of `1 ..= MAX_N` (negative included) is the `ArrayError` of
/// [`joint_count_error`], whatever the int.
pub fn joint_count(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let v = index(obj, "n")?;
    match v.and_then(|v| usize::try_from(v).ok()) {
        Some(n) if (1..=MAX_N).contains(&n) => Ok(n),
        _ => Err(joint_count_error(obj.py(), "n", v.map_or_else(|| repr(obj), |v| v.to_string()))),
    }
}

/// [`joint_count`], `None` for Python's `None`.
pub fn opt_joint_count(obj: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
    if obj.is_none() { Ok(None) } else { joint_count(obj).map(Some) }
}

/// `name: type` → `pub fn name(obj) -> PyResult<type>` calling [`unsigned`] (or, for
/// `Option<type>`, [`optional`]) with the argument's name.
macro_rules! named {
    ($($f:ident: $kind:ident $t:ty;)*) => {
        $( named!(@one $f $kind $t); )*
    };
    (@one $f:ident req $t:ty) => {
        #[doc = concat!("The `", stringify!($f), "` argument (see the module).")]
        pub fn $f(obj: &Bound<'_, PyAny>) -> PyResult<$t> {
            unsigned(obj, stringify!($f))
        }
    };
    (@one $f:ident opt $t:ty) => {
        #[doc = concat!("The optional `", stringify!($f), "` argument (see the module).")]
        pub fn $f(obj: &Bound<'_, PyAny>) -> PyResult<Option<$t>> {
            optional(obj, stringify!($f))
        }
    };
}

named! {
    seed: req u64;
    substeps: req usize;
    tde_delay_samples: req usize;
    samples: req usize;
    iterations: req usize;
    threads: opt usize;
    laps: opt usize;
    counts_per_rev: opt u64;
    decimate: req usize;
}

/// `name=value` of a count that is only range-checked later by the core (e.g.
/// `Config(actuation_delay_samples=...)`, whose core check names the field in a
/// `GainError`): any int; a negative or huge one saturates to `usize::MAX`, out of every
/// range the core accepts.
pub fn saturating_usize(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    Ok(index(obj, name)?.map_or(usize::MAX, |v| usize::try_from(v).unwrap_or(usize::MAX)))
}

