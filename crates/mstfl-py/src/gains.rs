//! Gains (mstfl-core `gains.rs`): validated, immutable, per joint, for 1 to `MAX_N` joints.
//! Every parameter accepts a number (the same on every joint) or an array-like of shape
//! `(N,)`; the joint count is `n=` if given, else the arrays' length, else 7 (SREx).

use crate::convert::{PerJoint, any_n, joint_count, with_n};
use crate::errors::gain_error;
use mstfl_core::{MstflGains, PdGains, PidGains, StsmcGains};
use nalgebra::SVector;
use pyo3::prelude::*;

type MstflGainsN<const N: usize> = MstflGains<f64, N>;
type StsmcGainsN<const N: usize> = StsmcGains<f64, N>;
type PdGainsN<const N: usize> = PdGains<f64, N>;
type PidGainsN<const N: usize> = PidGains<f64, N>;
any_n!(#[derive(Clone, Copy, PartialEq)] #[doc = "MSTFLTDC gains of any joint count."] pub AnyMstflGains = MstflGainsN);
any_n!(#[derive(Clone, Copy, PartialEq)] #[doc = "STSMC gains of any joint count."] pub AnyStsmcGains = StsmcGainsN);
any_n!(#[derive(Clone, Copy, PartialEq)] #[doc = "PD gains of any joint count."] pub AnyPdGains = PdGainsN);
any_n!(#[derive(Clone, Copy, PartialEq)] #[doc = "PID gains of any joint count."] pub AnyPidGains = PidGainsN);

pub(crate) fn fmt_gain<const N: usize>(v: &SVector<f64, N>) -> String {
    if v.iter().all(|x| *x == v[0]) { format!("{}", v[0]) } else { format!("{:?}", v.as_slice()) }
}

/// Reads the named per-joint parameters and their joint count.
pub(crate) fn params<const K: usize>(py: Python<'_>, n: Option<usize>, args: [(&'static str, &Bound<'_, PyAny>); K]) -> PyResult<(usize, [PerJoint; K])> {
    let mut out: [PerJoint; K] = core::array::from_fn(|_| PerJoint::Number(0.0));
    for (k, (name, obj)) in args.iter().enumerate() {
        out[k] = PerJoint::extract(obj, name)?;
    }
    let named: [(&str, Option<&PerJoint>); K] = core::array::from_fn(|k| (args[k].0, Some(&out[k])));
    Ok((joint_count(py, n, &named)?, out))
}

/// Reads per-joint value `$f` of `$g`: `method` for `g.f()`, `field` for `g.f`.
macro_rules! per_joint_get {
    (method, $g:ident, $f:ident) => {
        $g.$f()
    };
    (field, $g:ident, $f:ident) => {
        &$g.$f
    };
}
pub(crate) use per_joint_get;

/// One `#[pymethods]` block for a class of per-joint data stored as `$any` (an `any_n!`
/// enum): the hand-written items `$methods`, then the per-joint getters, `n` and `__repr__`,
/// written once for the gains, limits and nominal classes.
macro_rules! per_joint_class {
    ($py_ty:ident, $any:ident, $name:literal, $acc:ident, [$($f:ident: $unit:literal),*], { $($methods:tt)* }) => {
        #[pymethods]
        impl $py_ty {
            $($methods)*
            $(
                #[doc = concat!("`", stringify!($f), "` per joint, ", $unit, ", shape (n,).")]
                #[getter]
                fn $f<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
                    $crate::convert::match_n!($any, &self.0, g => $crate::convert::vec_out(py, $crate::gains::per_joint_get!($acc, g, $f)))
                }
            )*
            /// Joint count.
            #[getter]
            fn n(&self) -> usize {
                self.0.n()
            }
            fn __repr__(&self) -> String {
                let fields: Vec<String> = vec![$(
                    format!("{}={}", stringify!($f), $crate::convert::match_n!($any, &self.0, g => $crate::gains::fmt_gain($crate::gains::per_joint_get!($acc, g, $f))))
                ),*];
                format!("{}({}, n={})", $name, fields.join(", "), self.0.n())
            }
        }
    };
}
pub(crate) use per_joint_class;

/// MSTFLTDC gains per joint (paper eqs. 11, 15, 16; Table 1): `rho` ρ (1/s), `lambda1` λ₁,
/// `lambda2` λ₂, `delta` δ ∈ (0, 1), `alpha` α > 0, `p` p > 0.
///
/// Each argument is a number (every joint) or an array-like of shape (n,); `n` is the joint
/// count (1 to 16; default: the arrays' length, else 7). Raises GainError naming the
/// parameter and joint if a value is invalid, ArrayError if the lengths disagree.
///
/// >>> g = MstflGains.paper()
/// >>> float(g.lambda1[0]), float(g.p[6]), g.n
/// (10.0, 15.0, 7)
/// >>> MstflGains.paper(n=4).n
/// 4
#[pyclass(name = "MstflGains", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMstflGains(pub AnyMstflGains);

per_joint_class!(PyMstflGains, AnyMstflGains, "MstflGains", method, [rho: "1/s", lambda1: "–", lambda2: "–", delta: "–", alpha: "–", p: "–"], {
    #[new]
    #[pyo3(signature = (rho, lambda1, lambda2, delta, alpha, p, *, n=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        rho: &Bound<'_, PyAny>,
        lambda1: &Bound<'_, PyAny>,
        lambda2: &Bound<'_, PyAny>,
        delta: &Bound<'_, PyAny>,
        alpha: &Bound<'_, PyAny>,
        p: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>,
    ) -> PyResult<Self> {
        let (n, [r, l1, l2, d, a, pp]) = params(py, n, [("rho", rho), ("lambda1", lambda1), ("lambda2", lambda2), ("delta", delta), ("alpha", alpha), ("p", p)])?;
        with_n!(py, n, "MstflGains", N => MstflGains::<f64, N>::new(r.vector(), l1.vector(), l2.vector(), d.vector(), a.vector(), pp.vector())
            .map(|g| Self(g.into()))
            .map_err(|e| gain_error(py, e)))
    }
    /// Table 1 of the paper on every joint: ρ = 3.2, λ₁ = 10, λ₂ = 2, δ = 0.5, α = 1/2, p = 15.
    #[staticmethod]
    #[pyo3(signature = (n=7))]
    fn paper(py: Python<'_>, #[pyo3(from_py_with = crate::ints::joint_count)] n: usize) -> PyResult<Self> {
        with_n!(py, n, "n", N => Ok(Self(MstflGains::<f64, N>::paper().into())))
    }
    /// The same scalar gains on every one of `n` joints.
    #[staticmethod]
    #[pyo3(signature = (rho, lambda1, lambda2, delta, alpha, p, n=7))]
    #[allow(clippy::too_many_arguments)]
    fn uniform(py: Python<'_>, rho: f64, lambda1: f64, lambda2: f64, delta: f64, alpha: f64, p: f64, #[pyo3(from_py_with = crate::ints::joint_count)] n: usize) -> PyResult<Self> {
        with_n!(py, n, "n", N => MstflGains::<f64, N>::uniform(rho, lambda1, lambda2, delta, alpha, p).map(|g| Self(g.into())).map_err(|e| gain_error(py, e)))
    }
});

/// Conventional super-twisting (STSMC) gains per joint: `rho` ρ (1/s), `lambda1` λ₁,
/// `lambda2` λ₂, all > 0. No reaching law and no TDE. Numbers or arrays (n,), as MstflGains.
#[pyclass(name = "StsmcGains", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyStsmcGains(pub AnyStsmcGains);

per_joint_class!(PyStsmcGains, AnyStsmcGains, "StsmcGains", method, [rho: "1/s", lambda1: "–", lambda2: "–"], {
    #[new]
    #[pyo3(signature = (rho, lambda1, lambda2, *, n=None))]
    fn new(py: Python<'_>, rho: &Bound<'_, PyAny>, lambda1: &Bound<'_, PyAny>, lambda2: &Bound<'_, PyAny>, #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>) -> PyResult<Self> {
        let (n, [r, l1, l2]) = params(py, n, [("rho", rho), ("lambda1", lambda1), ("lambda2", lambda2)])?;
        with_n!(py, n, "StsmcGains", N => StsmcGains::<f64, N>::new(r.vector(), l1.vector(), l2.vector()).map(|g| Self(g.into())).map_err(|e| gain_error(py, e)))
    }
    /// Table 1's ρ = 3.2, λ₁ = 10, λ₂ = 2 on `n` joints (the paper gives no STSMC gains).
    #[staticmethod]
    #[pyo3(signature = (n=7))]
    fn paper(py: Python<'_>, #[pyo3(from_py_with = crate::ints::joint_count)] n: usize) -> PyResult<Self> {
        with_n!(py, n, "n", N => Ok(Self(StsmcGains::<f64, N>::paper().into())))
    }
    /// The same gains on every one of `n` joints.
    #[staticmethod]
    #[pyo3(signature = (rho, lambda1, lambda2, n=7))]
    fn uniform(py: Python<'_>, rho: f64, lambda1: f64, lambda2: f64, #[pyo3(from_py_with = crate::ints::joint_count)] n: usize) -> PyResult<Self> {
        with_n!(py, n, "n", N => StsmcGains::<f64, N>::uniform(rho, lambda1, lambda2).map(|g| Self(g.into())).map_err(|e| gain_error(py, e)))
    }
});

/// PD gains on the acceleration level for TDC and CTC, `v = q̈_d − K_d ė − K_p e`:
/// `kp` (1/s²) and `kd` (1/s), > 0. `PdGains()` is K_p = 100, K_d = 20 (ω = 10 rad/s) on 7
/// joints; `PdGains(n=4)` on 4.
#[pyclass(name = "PdGains", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyPdGains(pub AnyPdGains);

fn pd_default<const N: usize>(py: Python<'_>, kp: Option<&PerJoint>, kd: Option<&PerJoint>) -> PyResult<PyPdGains>
where
    AnyPdGains: From<PdGains<f64, N>>,
{
    let d = PdGains::<f64, N>::default();
    let kp = kp.map_or(*d.kp(), PerJoint::vector);
    let kd = kd.map_or(*d.kd(), PerJoint::vector);
    PdGains::new(kp, kd).map(|g| PyPdGains(g.into())).map_err(|e| gain_error(py, e))
}

per_joint_class!(PyPdGains, AnyPdGains, "PdGains", method, [kp: "1/s²", kd: "1/s"], {
    #[new]
    #[pyo3(signature = (kp=None, kd=None, *, n=None))]
    fn new(py: Python<'_>, kp: Option<&Bound<'_, PyAny>>, kd: Option<&Bound<'_, PyAny>>, #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>) -> PyResult<Self> {
        let kp = kp.map(|o| PerJoint::extract(o, "kp")).transpose()?;
        let kd = kd.map(|o| PerJoint::extract(o, "kd")).transpose()?;
        let n = joint_count(py, n, &[("kp", kp.as_ref()), ("kd", kd.as_ref())])?;
        with_n!(py, n, "PdGains", N => pd_default::<N>(py, kp.as_ref(), kd.as_ref()))
    }
    /// Critically damped error dynamics ë + 2ωė + ω²e = 0 on every one of `n` joints (ω in rad/s).
    #[staticmethod]
    #[pyo3(signature = (omega, n=7))]
    fn critically_damped(py: Python<'_>, omega: f64, #[pyo3(from_py_with = crate::ints::joint_count)] n: usize) -> PyResult<Self> {
        with_n!(py, n, "n", N => PdGains::<f64, N>::critically_damped(omega).map(|g| Self(g.into())).map_err(|e| gain_error(py, e)))
    }
});

/// Independent-joint PID gains with gravity feed-forward, `τ = −K_p e − K_i ∫e − K_d ė + G₀(q)`:
/// `kp` (N·m/rad) > 0, `ki` (N·m/(rad·s)) ≥ 0, `kd` (N·m·s/rad) > 0. Numbers or arrays (n,).
#[pyclass(name = "PidGains", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyPidGains(pub AnyPidGains);

per_joint_class!(PyPidGains, AnyPidGains, "PidGains", method, [kp: "N·m/rad", ki: "N·m/(rad·s)", kd: "N·m·s/rad"], {
    #[new]
    #[pyo3(signature = (kp, ki, kd, *, n=None))]
    fn new(py: Python<'_>, kp: &Bound<'_, PyAny>, ki: &Bound<'_, PyAny>, kd: &Bound<'_, PyAny>, #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>) -> PyResult<Self> {
        let (n, [p, i, d]) = params(py, n, [("kp", kp), ("ki", ki), ("kd", kd)])?;
        with_n!(py, n, "PidGains", N => PidGains::<f64, N>::new(p.vector(), i.vector(), d.vector()).map(|g| Self(g.into())).map_err(|e| gain_error(py, e)))
    }
});
