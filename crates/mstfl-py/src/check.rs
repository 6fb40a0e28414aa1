//! The gain-condition checker (mstfl-core `check.rs`): Lyapunov conditions of Section 2.4,
//! the finite-time bound (35), the Moreno–Osorio robust condition, and the TDE condition.

use crate::convert::{any_n, mat_finite, mat_out, match_n, vec_out, with_n};
use crate::errors::gain_error;
use crate::exclusive::Exclusive;
use crate::gains::params;
use mstfl_core::check::{Condition, LyapunovAnalysis, PerturbationBound};
use mstfl_core::{GainCheckInput, GainReport, TdeCondition};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, DimDiff, DimSub, U1, Vector2};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// One inequality `lhs > rhs` with its `margin = lhs − rhs` and whether it `holds`.
#[pyclass(name = "Condition", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyCondition(pub Condition<f64>);

#[pymethods]
impl PyCondition {
    /// The inequality, e.g. "lambda1 > 2 sigma ts".
    #[getter]
    fn name(&self) -> &'static str {
        self.0.name
    }
    /// Left-hand side.
    #[getter]
    fn lhs(&self) -> f64 {
        self.0.lhs
    }
    /// Right-hand side (inf when the inequality cannot be met).
    #[getter]
    fn rhs(&self) -> f64 {
        self.0.rhs
    }
    /// lhs − rhs; > 0 when the condition holds.
    #[getter]
    fn margin(&self) -> f64 {
        self.0.margin
    }
    /// Whether lhs > rhs.
    #[getter]
    fn holds(&self) -> bool {
        self.0.holds
    }
    fn __repr__(&self) -> String {
        format!("Condition({:?}, lhs={}, rhs={}, margin={}, holds={})", self.0.name, self.0.lhs, self.0.rhs, self.0.margin, if self.0.holds { "True" } else { "False" })
    }
}

/// The Lyapunov analysis of one gain pair (λ₁, λ₂): conditions `c1` (λ₁ > 2σt_s) and `c2`
/// (λ₂ > σ²t_s²λ₁/(8λ₁ − 16σt_s)), the matrices `r` (R of eq. 21) and `d` (D of eq. 31) as
/// (2, 2) arrays, their ascending eigenvalues `eig_r`, `eig_d` ((2,)), `det_d`, `v0` = V(γ₀)
/// and `time_bound` (eq. 35, s; None when D is not positive definite).
#[pyclass(name = "LyapunovAnalysis", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyLyapunovAnalysis(pub LyapunovAnalysis<f64>);

#[pymethods]
impl PyLyapunovAnalysis {
    /// λ₁ used.
    #[getter]
    fn lambda1(&self) -> f64 {
        self.0.lambda1
    }
    /// λ₂ used.
    #[getter]
    fn lambda2(&self) -> f64 {
        self.0.lambda2
    }
    /// λ₁ > 2σt_s.
    #[getter]
    fn c1(&self) -> PyCondition {
        PyCondition(self.0.c1)
    }
    /// λ₂ > σ²t_s²λ₁/(8λ₁ − 16σt_s).
    #[getter]
    fn c2(&self) -> PyCondition {
        PyCondition(self.0.c2)
    }
    /// R of (21), (2, 2).
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, &self.0.r)
    }
    /// D of (31), (2, 2).
    #[getter]
    fn d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, &self.0.d)
    }
    /// Eigenvalues of R, ascending, (2,).
    #[getter]
    fn eig_r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &Vector2::from(self.0.eig_r))
    }
    /// Eigenvalues of D, ascending, (2,).
    #[getter]
    fn eig_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &Vector2::from(self.0.eig_d))
    }
    /// det D.
    #[getter]
    fn det_d(&self) -> f64 {
        self.0.det_d
    }
    /// V(γ₀) = γ₀ᵀRγ₀.
    #[getter]
    fn v0(&self) -> f64 {
        self.0.v0
    }
    /// Finite-time bound (35), s, or None.
    #[getter]
    fn time_bound(&self) -> Option<f64> {
        self.0.time_bound
    }
    /// Both conditions hold (equivalently D ≻ 0).
    fn holds(&self) -> bool {
        self.0.holds()
    }
    fn __repr__(&self) -> String {
        format!("LyapunovAnalysis(lambda1={}, lambda2={}, holds={}, time_bound={:?})", self.0.lambda1, self.0.lambda2, self.0.holds(), self.0.time_bound)
    }
}

/// Perturbation bounds of the reduced loop for the Moreno–Osorio condition: `delta1` δ₁ ≥ 0
/// (rad^½/s^{3/2}) and `delta2` δ₂ = L ≥ 0 (rad/s³).
#[pyclass(name = "PerturbationBound", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyPerturbationBound(pub PerturbationBound<f64>);

#[pymethods]
impl PyPerturbationBound {
    #[new]
    fn new(delta1: f64, delta2: f64) -> Self {
        Self(PerturbationBound { delta1, delta2 })
    }
    /// δ₁.
    #[getter]
    fn delta1(&self) -> f64 {
        self.0.delta1
    }
    /// δ₂ = L.
    #[getter]
    fn delta2(&self) -> f64 {
        self.0.delta2
    }
}

/// Inputs of `check_gains`; the defaults are `GainCheckInput.paper()`: λ₁ = 10, λ₂ = 2,
/// t_s = 1.25 ms, σ = 1, δ = 0.5 (None skips the far-from-surface analysis), s₀ = 1 rad/s,
/// w₀ = 0 rad/s², no perturbation bound (None skips the Moreno–Osorio condition).
#[pyclass(name = "GainCheckInput", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyGainCheckInput(pub GainCheckInput<f64>);

#[pymethods]
impl PyGainCheckInput {
    #[new]
    #[pyo3(signature = (lambda1=10.0, lambda2=2.0, sample_period_s=mstfl_core::PAPER_SAMPLE_PERIOD_S, sigma=1.0, delta=Some(0.5), s0=1.0, w0=0.0, perturbation=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(lambda1: f64, lambda2: f64, sample_period_s: f64, sigma: f64, delta: Option<f64>, s0: f64, w0: f64, perturbation: Option<PyPerturbationBound>) -> Self {
        Self(GainCheckInput { lambda1, lambda2, sample_period_s, sigma, delta, s0, w0, perturbation: perturbation.map(|p| p.0), tde: None })
    }
    /// Table 1 gains, t_s = 1.25 ms, σ = 1, s₀ = 1, w₀ = 0.
    #[staticmethod]
    fn paper() -> Self {
        Self(GainCheckInput::paper())
    }
    /// λ₁.
    #[getter]
    fn lambda1(&self) -> f64 {
        self.0.lambda1
    }
    /// λ₂.
    #[getter]
    fn lambda2(&self) -> f64 {
        self.0.lambda2
    }
    /// t_s, s.
    #[getter]
    fn sample_period_s(&self) -> f64 {
        self.0.sample_period_s
    }
    /// σ.
    #[getter]
    fn sigma(&self) -> f64 {
        self.0.sigma
    }
    /// δ or None.
    #[getter]
    fn delta(&self) -> Option<f64> {
        self.0.delta
    }
    /// s₀, rad/s.
    #[getter]
    fn s0(&self) -> f64 {
        self.0.s0
    }
    /// w₀, rad/s².
    #[getter]
    fn w0(&self) -> f64 {
        self.0.w0
    }
    /// The perturbation bound or None.
    #[getter]
    fn perturbation(&self) -> Option<PyPerturbationBound> {
        self.0.perturbation.map(PyPerturbationBound)
    }
}

/// The checker's report: `near` (LyapunovAnalysis with (λ₁, λ₂), Q = 1), `far` (with
/// (λ₁/δ, λ₂/δ), Remark A1; None without δ), `robust_near` / `robust_far` (the two
/// Moreno–Osorio Conditions, or None), `all_hold()`; `str(report)` is the readable report.
#[pyclass(name = "GainReport", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyGainReport(pub GainReport<f64>);

#[pymethods]
impl PyGainReport {
    /// What was checked.
    #[getter]
    fn input(&self) -> PyGainCheckInput {
        PyGainCheckInput(self.0.input)
    }
    /// Near the surface.
    #[getter]
    fn near(&self) -> PyLyapunovAnalysis {
        PyLyapunovAnalysis(self.0.near)
    }
    /// Far from the surface, or None.
    #[getter]
    fn far(&self) -> Option<PyLyapunovAnalysis> {
        self.0.far.map(PyLyapunovAnalysis)
    }
    /// Moreno–Osorio conditions with (λ₁, λ₂), or None.
    #[getter]
    fn robust_near(&self) -> Option<Vec<PyCondition>> {
        self.0.robust_near.map(|c| c.iter().copied().map(PyCondition).collect())
    }
    /// Moreno–Osorio conditions with (λ₁/δ, λ₂/δ), or None.
    #[getter]
    fn robust_far(&self) -> Option<Vec<PyCondition>> {
        self.0.robust_far.map(|c| c.iter().copied().map(PyCondition).collect())
    }
    /// Every computed condition holds.
    fn all_hold(&self) -> bool {
        self.0.all_hold()
    }
    fn __str__(&self) -> String {
        self.0.to_string()
    }
    fn __repr__(&self) -> String {
        format!("GainReport(all_hold={})", if self.0.all_hold() { "True" } else { "False" })
    }
}

/// Runs every check on `input` (default: `GainCheckInput.paper()`). Raises `GainError`
/// (with `.parameter` naming the field) when a field is outside its valid range.
///
/// >>> report = check_gains(GainCheckInput(lambda1=10.0, lambda2=2.0))
/// >>> report.all_hold(), report.near.c1.holds
/// (True, True)
#[pyfunction]
#[pyo3(signature = (input=None))]
pub fn check_gains(py: Python<'_>, input: Option<PyGainCheckInput>) -> PyResult<PyGainReport> {
    let input = input.map_or_else(GainCheckInput::paper, |i| i.0);
    mstfl_core::check_gains(&input).map(PyGainReport).map_err(|e| gain_error(py, e))
}

/// The TDE condition for a constant nominal M̄ = diag(m_bar): observe mass matrices M(q)
/// ((n, n) array-likes), then read the spectral radius of I − M⁻¹(kM̄) with `radius(k)`.
/// `m_bar` is an array-like (n,) (n = 1 to 16) or a number with `n=` (default 7).
/// Stateful (the observed matrices): a call made while another thread's call on the same
/// object has not returned raises ConcurrentUseError (a RuntimeError); use one per thread or
/// a lock.
#[pyclass(name = "TdeCondition", module = "mstfl", frozen)]
pub struct PyTdeCondition {
    inner: Exclusive<AnyTde>,
    n: usize,
}

type TdeN<const N: usize> = TdeCondition<f64, N>;
any_n!(#[doc = "A TDE condition of any joint count."] AnyTde = TdeN);

fn observe_n<const N: usize>(t: &mut TdeCondition<f64, N>, mass: &Bound<'_, PyAny>) -> PyResult<bool>
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>,
{
    let m = mat_finite::<N, N>(mass, "mass")?;
    Ok(t.observe(&m))
}

#[pymethods]
impl PyTdeCondition {
    #[new]
    #[pyo3(signature = (m_bar, *, n=None))]
    fn new(py: Python<'_>, m_bar: &Bound<'_, PyAny>, #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>) -> PyResult<Self> {
        let (n, [m]) = params(py, n, [("m_bar", m_bar)])?;
        let inner: AnyTde = with_n!(py, n, "TdeCondition", N => Ok(TdeCondition::<f64, N>::new(m.vector()).into()))?;
        Ok(Self { n: inner.n(), inner: Exclusive::new(inner, "TdeCondition") })
    }
    /// Adds one mass matrix (n, n); False (and ignored) if it is not positive definite.
    fn observe(&self, py: Python<'_>, mass: &Bound<'_, PyAny>) -> PyResult<bool> {
        let mut inner = self.inner.lock(py, "observe")?;
        match_n!(AnyTde, &mut *inner, t => observe_n(t, mass))
    }
    /// Joint count.
    #[getter]
    fn n(&self) -> usize {
        self.n
    }
    /// Number of matrices observed.
    #[getter]
    fn samples(&self, py: Python<'_>) -> PyResult<usize> {
        let inner = self.inner.lock(py, "samples")?;
        Ok(match_n!(AnyTde, &*inner, t => t.samples()))
    }
    /// (μ_min, μ_max) of M⁻¹M̄ seen so far.
    fn mu_range(&self, py: Python<'_>) -> PyResult<(f64, f64)> {
        let inner = self.inner.lock(py, "mu_range")?;
        Ok(match_n!(AnyTde, &*inner, t => t.mu_range()))
    }
    /// Largest spectral radius of I − M⁻¹(k M̄) over the observed matrices.
    #[pyo3(signature = (scale=1.0))]
    fn radius(&self, py: Python<'_>, scale: f64) -> PyResult<f64> {
        let inner = self.inner.lock(py, "radius")?;
        Ok(match_n!(AnyTde, &*inner, t => t.radius(scale)))
    }
    /// Largest scale k with radius ≤ 1 − margin, or None.
    fn max_scale(&self, py: Python<'_>, margin: f64) -> PyResult<Option<f64>> {
        let inner = self.inner.lock(py, "max_scale")?;
        Ok(match_n!(AnyTde, &*inner, t => t.max_scale(margin)))
    }
    /// (k*, radius) minimising the radius, or None.
    fn best_scale(&self, py: Python<'_>) -> PyResult<Option<(f64, f64)>> {
        let inner = self.inner.lock(py, "best_scale")?;
        Ok(match_n!(AnyTde, &*inner, t => t.best_scale()))
    }
}
