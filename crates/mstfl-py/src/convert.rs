//! Conversions between Python objects and nalgebra vectors/matrices.
//!
//! Inputs: any float array-like of the right shape — a float64 ndarray (fast path, no
//! copy of the Python object), or anything `numpy.asarray(x, dtype=float64)` accepts (lists,
//! tuples, float32 or integer arrays, non-contiguous views). A wrong shape or a non-numeric
//! value raises `mstfl.ArrayError` (a `ValueError`) naming the argument and the expected
//! shape. Outputs: new float64 ndarrays (C order).

use crate::errors;
use nalgebra::{SMatrix, SVector};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyArrayDescr, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods, npyffi};
use mstfl_core::{Measurement, Reference};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyFloat, PyInt};
use std::sync::atomic::{AtomicPtr, Ordering};

/// Largest joint count bound from Python. Every class with per-joint data (models, gains,
/// limits, nominals, controllers, outputs) is an enum over `N = 1..=MAX_N`, each variant a
/// monomorphised copy of the Rust code: compile time and the size of the extension grow
/// linearly in `MAX_N` (README of the Python package, "Joint count").
pub const MAX_N: usize = 16;
/// The SREx joint count: the default of `.paper()`, `.uniform()` and of per-joint
/// parameters given as numbers only; the simulation binds this count.
pub const N: usize = 7;
/// A 7-joint vector (the simulation).
pub type V7 = SVector<f64, N>;

/// Calls `$crate::convert::$callback! { $args [1 N1] [2 N2] … [16 N16] }`: the one list of the joint counts
/// the bindings are compiled for (keep in step with [`MAX_N`]).
macro_rules! joint_counts {
    ($callback:ident ! $args:tt) => {
        $crate::convert::$callback! { $args
            [1 N1] [2 N2] [3 N3] [4 N4] [5 N5] [6 N6] [7 N7] [8 N8]
            [9 N9] [10 N10] [11 N11] [12 N12] [13 N13] [14 N14] [15 N15] [16 N16]
        }
    };
}
pub(crate) use joint_counts;

/// `any_n!(pub AnyFoo = Foo)`: an enum with one variant `N<k>(Foo<k>)` per joint count,
/// `From<Foo<k>>`, `n()` (the joint count) and `get::<N>()` (the variant of count `N`).
/// `Foo` is a type alias generic over `const N: usize` only.
macro_rules! any_n {
    ($(#[$meta:meta])* $vis:vis $name:ident = $alias:ident) => {
        $crate::convert::joint_counts!(any_n_impl! { $(#[$meta])* $vis $name $alias });
    };
}
pub(crate) use any_n;

macro_rules! any_n_impl {
    ({ $(#[$meta:meta])* $vis:vis $name:ident $alias:ident } $([$k:literal $v:ident])*) => {
        $(#[$meta])*
        #[allow(clippy::large_enum_variant)]
        $vis enum $name {
            $(
                #[doc = concat!(stringify!($k), " joints.")]
                $v($alias<$k>),
            )*
        }
        $(
            impl From<$alias<$k>> for $name {
                fn from(x: $alias<$k>) -> Self {
                    Self::$v(x)
                }
            }
        )*
        #[allow(dead_code)]
        impl $name {
            /// Joint count.
            pub fn n(&self) -> usize {
                match self {
                    $( Self::$v(_) => $k, )*
                }
            }
            /// The value if it has `N` joints.
            pub fn get<const N: usize>(&self) -> Option<&$alias<N>> {
                match self {
                    $( Self::$v(x) => (x as &dyn core::any::Any).downcast_ref::<$alias<N>>(), )*
                }
            }
            /// A copy of the value with `N` joints, or an `ArrayError` naming `what`.
            pub fn require<const N: usize>(&self, py: pyo3::Python<'_>, what: &str) -> pyo3::PyResult<$alias<N>>
            where
                $alias<N>: Clone,
            {
                self.get::<N>().cloned().ok_or_else(|| {
                    $crate::errors::array_error(py, format!("{what}: has {} joints, expected {}", self.n(), N))
                })
            }
        }
    };
}
pub(crate) use any_n_impl;

/// `match_n!(AnyFoo, expr, x => body)`: `body` with `x` bound to the variant's value (its
/// type fixes `N` for the generic functions `body` calls).
macro_rules! match_n {
    ($name:ident, $e:expr, $x:pat => $body:expr) => {
        $crate::convert::joint_counts!(match_n_impl! { ($name) ($e) ($x) ($body) })
    };
}
pub(crate) use match_n;

macro_rules! match_n_impl {
    ({ ($name:ident) ($e:expr) ($x:pat) ($body:expr) } $([$k:literal $v:ident])*) => {
        match $e {
            $( $name::$v($x) => $body, )*
        }
    };
}
pub(crate) use match_n_impl;

/// `with_n!(py, n, "what", N => body)`: `body` (a `PyResult`) with the const `N` equal to the
/// runtime joint count `n`; an `ArrayError` naming `what` if `n` is not in `1..=MAX_N`.
macro_rules! with_n {
    ($py:expr, $n:expr, $what:expr, $N:ident => $body:expr) => {
        $crate::convert::joint_counts!(with_n_impl! { ($py) ($n) ($what) $N ($body) })
    };
}
pub(crate) use with_n;

macro_rules! with_n_impl {
    ({ ($py:expr) ($n:expr) ($what:expr) $N:ident ($body:expr) } $([$k:literal $v:ident])*) => {
        match $n {
            $( $k => {
                const $N: usize = $k;
                $body
            } )*
            other => Err($crate::convert::joint_count_error($py, $what, other)),
        }
    };
}
pub(crate) use with_n_impl;

/// `ArrayError`: `what` has `n` joints, outside `1..=MAX_N`.
pub fn joint_count_error(py: Python<'_>, what: &str, n: impl core::fmt::Display) -> PyErr {
    errors::array_error(py, format!("{what}: {n} joints; the Python bindings are compiled for 1 to {MAX_N} joints"))
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!("({})", s.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// `numpy.asarray(obj, dtype=numpy.float64)`, as a float64 array of any dimension.
fn as_f64_array<'py>(obj: &Bound<'py, PyAny>, name: &str, expected: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let py = obj.py();
    let asarray = ASARRAY.get_or_try_init(py, || py.import("numpy")?.getattr("asarray").map(Bound::unbind))?;
    let converted = asarray.bind(py).call1((obj, "float64")).map_err(|e| {
        let tname = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
        errors::array_error(py, format!("{name}: expected a float array-like of shape {expected}, got a {tname} that numpy cannot convert to float64 ({e})"))
    })?;
    Ok(converted.cast_into::<PyArrayDyn<f64>>()?)
}

/// `numpy.ndarray` and the float64 descriptor numpy shares between all native float64
/// arrays, looked up once: the step's fast path compares pointers only (two relaxed loads
/// here, the lookup itself out of line).
#[inline(always)]
fn array_type_and_f64_descr(py: Python<'_>) -> (*mut pyo3::ffi::PyTypeObject, *mut npyffi::PyArray_Descr) {
    let (tp, descr) = (ARRAY_TYPE.load(Ordering::Relaxed), F64_DESCR.load(Ordering::Relaxed));
    if tp.is_null() || descr.is_null() {
        return look_up_array_type_and_f64_descr(py);
    }
    (tp, descr)
}

static ARRAY_TYPE: AtomicPtr<pyo3::ffi::PyTypeObject> = AtomicPtr::new(core::ptr::null_mut());
static F64_DESCR: AtomicPtr<npyffi::PyArray_Descr> = AtomicPtr::new(core::ptr::null_mut());

/// The first call of [`array_type_and_f64_descr`]: looks both up and stores them.
#[cold]
#[inline(never)]
fn look_up_array_type_and_f64_descr(py: Python<'_>) -> (*mut pyo3::ffi::PyTypeObject, *mut npyffi::PyArray_Descr) {
    // Holds the strong reference that keeps the descriptor alive (numpy's builtin descriptors
    // live as long as the interpreter anyway).
    static DESCR: PyOnceLock<Py<PyArrayDescr>> = PyOnceLock::new();
    // SAFETY: the GIL is held; numpy's type object lives as long as the interpreter.
    let tp = unsafe { npyffi::get_type_object(py, npyffi::NpyTypes::PyArray_Type) };
    let descr: *mut npyffi::PyArray_Descr = DESCR.get_or_init(py, || numpy::dtype::<f64>(py).unbind()).as_ptr().cast();
    ARRAY_TYPE.store(tp, Ordering::Relaxed);
    F64_DESCR.store(descr, Ordering::Relaxed);
    (tp, descr)
}

/// The fields of `obj` if it is a 1-D native float64 ndarray of length `len`.
#[inline(always)]
fn f64_vector_fields(obj: &Bound<'_, PyAny>, len: usize) -> Option<*mut npyffi::PyArrayObject_fields> {
    let (array_type, f64_descr) = array_type_and_f64_descr(obj.py());
    // SAFETY: the GIL is held; the type check guards the cast to an array object, whose
    // `nd`, `dimensions` and `descr` are then valid to read.
    unsafe {
        let tp = pyo3::ffi::Py_TYPE(obj.as_ptr());
        if tp != array_type && pyo3::ffi::PyType_IsSubtype(tp, array_type) == 0 {
            return None;
        }
        let f = npyffi::_PyArray_GET_ITEM_DATA(obj.as_ptr().cast());
        ((*f).nd == 1 && *(*f).dimensions == len as npyffi::npy_intp && (*f).descr == f64_descr).then_some(f)
    }
}

/// Fast path of the vector inputs: a 1-D float64 ndarray of length `D` (any strides) is
/// copied, without numpy's borrow tracking (`PyReadonlyArray`, which costs more than the
/// copy). Sound: the GIL is held, the `D` values are copied before any Python code can run,
/// and nothing in this extension keeps a mutable view of an array across a call into Python.
#[inline(always)]
fn vec_fast<const D: usize>(obj: &Bound<'_, PyAny>) -> Option<SVector<f64, D>> {
    let f = f64_vector_fields(obj, D)?;
    let mut v = SVector::<f64, D>::zeros();
    // SAFETY: a 1-D float64 array of length D: element i is at data + i·stride.
    unsafe {
        let (data, stride) = ((*f).data, *(*f).strides);
        if stride == core::mem::size_of::<f64>() as npyffi::npy_intp {
            core::ptr::copy_nonoverlapping(data.cast::<u8>(), v.as_mut_ptr().cast::<u8>(), D * core::mem::size_of::<f64>());
        } else {
            for (i, x) in v.iter_mut().enumerate() {
                *x = core::ptr::read_unaligned(data.offset(i as isize * stride).cast::<f64>());
            }
        }
    }
    Some(v)
}

/// Copies a float array-like of shape `(D,)` into a vector. Non-finite entries are accepted
/// (the controllers check them and raise `ControllerFault`); see [`vec_finite`].
#[inline]
pub fn vec_any<const D: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, D>> {
    if let Some(v) = vec_fast::<D>(obj) {
        return Ok(v);
    }
    let expected = shape_str(&[D]);
    let a = as_f64_array(obj, name, &expected)?;
    if a.shape() != [D] {
        return Err(errors::array_error(obj.py(), format!("{name}: expected shape {expected}, got shape {}", shape_str(a.shape()))));
    }
    let r = a.readonly();
    let v = r.as_array();
    Ok(SVector::from_fn(|i, _| v[[i]]))
}

/// The packed inputs of `step_packed`, read in place: `obj` must be a native float64 ndarray of
/// shape `(5, N)` with the C-contiguous flag set, rows q, q̇, q_d, q̇_d, q̈_d. One type check and
/// one shape/descriptor/flag check; anything else (a list, another dtype, a non-contiguous
/// view, a wrong shape) is an `ArrayError` naming `name` (no `numpy.asarray` fallback: the
/// packed entry point is the fast one).
///
/// Rows 0–1 are a [`Measurement`] and rows 2–4 a [`Reference`] as they lie in memory (both
/// `#[repr(C)]`, `2N` and `3N` values without padding): an array aligned to 8 bytes (every
/// array numpy allocates) is not copied at all; the copy of its 35 values was about 45
/// instructions, a tenth of the call's own cost. An unaligned one (numpy allows it, e.g.
/// `frombuffer` at an odd offset) is copied into `scratch` (the caller's `None`), out of line.
#[inline(always)]
pub fn packed_inputs<'a, const N: usize>(
    obj: &'a Bound<'_, PyAny>,
    name: &str,
    scratch: &'a mut Option<(Measurement<f64, N>, Reference<f64, N>)>,
) -> PyResult<(&'a Measurement<f64, N>, &'a Reference<f64, N>)> {
    const { assert!(core::mem::size_of::<Measurement<f64, N>>() == 2 * N * 8 && core::mem::size_of::<Reference<f64, N>>() == 3 * N * 8) };
    let (array_type, f64_descr) = array_type_and_f64_descr(obj.py());
    // SAFETY: the GIL is held; the type check guards the cast to an array object, whose `nd`,
    // `dimensions`, `descr` and `flags` are then valid to read; a C-contiguous (5, N) float64
    // array holds its 5·N values in one block from `data`. Aligned to 8 bytes, that block is a
    // `Measurement` followed by a `Reference` (layouts above; every bit pattern is an f64),
    // borrowed for `'a`, as long as `obj` is: the array object keeps its data alive, and no
    // Python code runs while the step reads them (see `vec_fast`; nothing in this extension
    // writes an input array). Unaligned, the bytes are copied. Not covered, as for any C
    // extension reading an array: another thread writing the same memory with the GIL
    // released (a large numpy operation on a base array of `x`) is the caller's data race;
    // the copy this replaced did not make that sound either, and whatever values the step
    // reads, its torque is finite (mstfl-core: every torque the step returns is finite).
    unsafe {
        let tp = pyo3::ffi::Py_TYPE(obj.as_ptr());
        if tp == array_type || pyo3::ffi::PyType_IsSubtype(tp, array_type) != 0 {
            let f = npyffi::_PyArray_GET_ITEM_DATA(obj.as_ptr().cast());
            let ok = (*f).nd == 2
                && *(*f).dimensions == 5
                && *(*f).dimensions.add(1) == N as npyffi::npy_intp
                && (*f).descr == f64_descr
                && (*f).flags & npyffi::NPY_ARRAY_C_CONTIGUOUS != 0;
            if ok {
                let data = (*f).data.cast::<f64>();
                if data.is_aligned() {
                    return Ok((&*data.cast::<Measurement<f64, N>>(), &*data.add(2 * N).cast::<Reference<f64, N>>()));
                }
                let (m, r) = scratch.insert(packed_copy(data));
                return Ok((m, r));
            }
        }
    }
    Err(packed_error(obj, name, &[5, N]))
}

/// The unaligned case of [`packed_inputs`]: the 5·N values copied bytewise.
///
/// # Safety
/// `data` points at 5·N readable f64 values (any alignment).
#[cold]
#[inline(never)]
unsafe fn packed_copy<const N: usize>(data: *const f64) -> (Measurement<f64, N>, Reference<f64, N>) {
    let row = |r: usize| {
        let mut v = SVector::<f64, N>::zeros();
        // SAFETY: row r is N values at data + r·N (the caller's contract), copied bytewise.
        unsafe { core::ptr::copy_nonoverlapping(data.add(r * N).cast::<u8>(), v.as_mut_ptr().cast::<u8>(), N * core::mem::size_of::<f64>()) };
        v
    };
    (Measurement { q: row(0), qd: row(1) }, Reference { q: row(2), qd: row(3), qdd: row(4) })
}

/// The `ArrayError` of [`packed_inputs`]: what was expected and what `obj` is.
#[cold]
#[inline(never)]
fn packed_error(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyErr {
    let got = match obj.cast::<numpy::PyUntypedArray>() {
        Ok(a) => {
            let dtype = a.dtype().str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into());
            let order = if a.is_c_contiguous() { "C-contiguous" } else { "not C-contiguous" };
            format!("an ndarray of shape {}, dtype {dtype}, {order}", shape_str(a.shape()))
        }
        Err(_) => format!("a {}", obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())),
    };
    errors::array_error(obj.py(), format!("{name}: expected a C-contiguous float64 ndarray of shape {} (no conversion on this entry point), got {got}", shape_str(shape)))
}

/// The `out=` argument of the steps: a writeable C-contiguous float64 ndarray of shape
/// `(len,)`, checked before the step runs (a loop that passes it allocates nothing).
#[inline(always)]
pub fn out_fields(out: &Bound<'_, PyAny>, len: usize) -> PyResult<OutFields> {
    const WANT: i32 = npyffi::NPY_ARRAY_C_CONTIGUOUS | npyffi::NPY_ARRAY_WRITEABLE;
    match f64_vector_fields(out, len) {
        // SAFETY: `f` points at the fields of a live array object (`out` is borrowed).
        Some(f) if unsafe { (*f).flags } & WANT == WANT => Ok(OutFields(f)),
        _ => Err(out_error(out.py(), len)),
    }
}

/// The `ArrayError` of [`out_fields`].
#[cold]
#[inline(never)]
fn out_error(py: Python<'_>, len: usize) -> PyErr {
    errors::array_error(py, format!("out: expected a writeable C-contiguous float64 ndarray of shape {}", shape_str(&[len])))
}

/// A checked `out=` array (see [`out_fields`]); valid while the array object is borrowed.
pub struct OutFields(*mut npyffi::PyArrayObject_fields);

/// Writes `v` into the array checked by [`out_fields`] with `len == D`.
pub fn write_fields<const D: usize>(f: OutFields, v: &SVector<f64, D>) {
    // SAFETY: a writeable, contiguous float64 array of length D (checked by `out_fields`),
    // still borrowed by the caller; the GIL is held and no Rust view of it is alive (see
    // `vec_fast`).
    unsafe {
        debug_assert_eq!(*(*f.0).dimensions, D as npyffi::npy_intp);
        core::ptr::copy_nonoverlapping(v.as_ptr().cast::<u8>(), (*f.0).data.cast::<u8>(), D * core::mem::size_of::<f64>());
    }
}

/// Like [`vec_any`], and every entry must be finite.
pub fn vec_finite<const D: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, D>> {
    let v = vec_any::<D>(obj, name)?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(errors::array_error(
            obj.py(),
            format!("{name}: expected finite values in an array of shape {}, got {} at index {i}", shape_str(&[D]), v[i]),
        ));
    }
    Ok(v)
}

/// A finite 7-joint vector (the simulation).
pub fn vec7_finite(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<V7> {
    vec_finite::<N>(obj, name)
}

/// A per-joint parameter as given: a number (the same on every joint) or a 1-D array.
#[derive(Clone, Debug)]
pub enum PerJoint {
    /// Broadcast to every joint.
    Number(f64),
    /// One value per joint.
    Array(Vec<f64>),
}

impl PerJoint {
    /// Reads a number or a 1-D float array-like; anything else is an `ArrayError` naming `name`.
    pub fn extract(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Self> {
        if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
            return Ok(Self::Number(obj.extract::<f64>()?));
        }
        let a = as_f64_array(obj, name, "(N,)")
            .map_err(|_| errors::array_error(obj.py(), format!("{name}: expected a number or a float array-like of shape (N,)")))?;
        let r = a.readonly();
        let v = r.as_array();
        match v.ndim() {
            0 => Ok(Self::Number(v.first().copied().unwrap_or(f64::NAN))),
            1 => Ok(Self::Array(v.iter().copied().collect())),
            _ => Err(errors::array_error(obj.py(), format!("{name}: expected a number or a float array-like of shape (N,), got shape {}", shape_str(a.shape())))),
        }
    }

    /// The vector for `N` joints (the length was checked by [`joint_count`]).
    pub fn vector<const D: usize>(&self) -> SVector<f64, D> {
        match self {
            Self::Number(x) => SVector::repeat(*x),
            Self::Array(v) => SVector::from_fn(|i, _| v.get(i).copied().unwrap_or(f64::NAN)),
        }
    }
}

/// The joint count of per-joint parameters: `n` if given, else the length of the arrays
/// among `params`, else [`N`] (7, SREx). Every array must have that length; an
/// `ArrayError` names the first that does not.
pub fn joint_count(py: Python<'_>, n: Option<usize>, params: &[(&str, Option<&PerJoint>)]) -> PyResult<usize> {
    let mut count: Option<(usize, &str)> = n.map(|n| (n, "n"));
    for (name, p) in params {
        if let Some(PerJoint::Array(v)) = p {
            match count {
                None => count = Some((v.len(), name)),
                Some((c, from)) if c != v.len() => {
                    return Err(errors::array_error(
                        py,
                        format!("{name}: expected a number or shape {} (the joint count of {from}), got shape {}", shape_str(&[c]), shape_str(&[v.len()])),
                    ));
                }
                _ => {}
            }
        }
    }
    let n = count.map_or(N, |(c, _)| c);
    if !(1..=MAX_N).contains(&n) {
        return Err(joint_count_error(py, "joint count", n));
    }
    Ok(n)
}

/// A per-joint parameter of the 7-DOF simulation: a number or an array-like `(7,)`.
/// Validity (finite, positive, ...) is left to the Rust constructors, which name the parameter.
pub fn per_joint(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<V7> {
    let p = PerJoint::extract(obj, name)?;
    joint_count(obj.py(), Some(N), &[(name, Some(&p))])?;
    Ok(p.vector::<N>())
}

/// A float matrix `(R, C)`, every entry finite.
pub fn mat_finite<const R: usize, const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SMatrix<f64, R, C>> {
    let expected = shape_str(&[R, C]);
    let a = as_f64_array(obj, name, &expected)?;
    if a.shape() != [R, C] {
        return Err(errors::array_error(obj.py(), format!("{name}: expected shape {expected}, got shape {}", shape_str(a.shape()))));
    }
    let r = a.readonly();
    let v = r.as_array();
    let m = SMatrix::<f64, R, C>::from_fn(|i, j| v[[i, j]]);
    if m.iter().any(|x| !x.is_finite()) {
        return Err(errors::array_error(obj.py(), format!("{name}: expected finite values in an array of shape {expected}")));
    }
    Ok(m)
}

/// A vector as a new 1-D ndarray.
pub fn vec_out<'py, const D: usize>(py: Python<'py>, v: &SVector<f64, D>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A matrix as a new 2-D C-order ndarray.
pub fn mat_out<'py, const R: usize, const C: usize>(py: Python<'py>, m: &SMatrix<f64, R, C>) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]))
}

/// A vector as a new 1-D ndarray, from a slice.
pub fn slice_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A time series of vectors as a `(T, D)` ndarray (time × component).
pub fn series_out<'py, const D: usize>(py: Python<'py>, v: &[SVector<f64, D>]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    let a = Array2::from_shape_vec((v.len(), D), flat).expect("T × D elements");
    PyArray2::from_owned_array(py, a)
}
