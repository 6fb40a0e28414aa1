//! Controllers (mstfl-core `controller.rs`, `laws.rs`, `nominal.rs`): limits, configuration,
//! nominal models and the five controllers behind one step interface, for 1 to `MAX_N`
//! joints (the count is read from the gains; nominal and limits must agree with it).

use crate::convert::{PerJoint, any_n, joint_count, match_n, out_fields, packed_inputs, vec_any, vec_out, with_n, write_fields};
use crate::errors::{controller_fault, gain_error, kind_name, signal_names};
use crate::exclusive::Exclusive;
use crate::gains::{AnyMstflGains, AnyPdGains, AnyPidGains, AnyStsmcGains, PyMstflGains, PyPdGains, PyPidGains, PyStsmcGains, params, per_joint_class};
use crate::model::{AnyModel, PyModel};
use mstfl_core::{Config, ConstantInertia, Control, Ctc, Fault, Limits, Measurement, Mstfltdc, Output, Pid, Reference, SafeTorque, Stsmc, Supervision, Tdc};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srex_model::{Model, RneaNominal};

type LimitsN<const N: usize> = Limits<f64, N>;
type ConstantInertiaN<const N: usize> = ConstantInertia<f64, N>;
type OutputN<const N: usize> = Output<f64, N>;
any_n!(#[derive(Clone, Copy)] #[doc = "Limits of any joint count."] pub AnyLimits = LimitsN);
any_n!(#[derive(Clone, Copy)] #[doc = "A model-free nominal of any joint count."] pub AnyConstantInertia = ConstantInertiaN);
any_n!(#[derive(Clone, Copy)] #[doc = "A step's breakdown of any joint count."] pub AnyOutput = OutputN);

/// Actuator limits, anti-windup bound and input sanity bounds shared by every controller.
///
/// Each argument is a number (every joint) or an array-like of shape (n,); `n` is the joint
/// count (default: the arrays' length, else 7):
/// `tau_max` torque saturation, N·m (default inf = off); `tau_rate_max` torque-rate limit
/// |τ_k − τ_k−1| ≤ rate·dt, N·m/s (default 1000, libfranka's limit; the torque starts at 0, so
/// it also ramps the first torques in; inf = off); `integral_max` anti-windup clamp of the integral state (default 100);
/// `q_min`, `q_max` sanity range of positions, rad (default ∓4π); `qd_max` sanity bound of
/// |velocity|, rad/s (100); `qdd_max` sanity bound of |desired acceleration|, rad/s² (1e4);
/// `dt_max` longest accepted control period, s (1). A value outside a sanity bound is a
/// ControllerFault with kind "out_of_range". Raises GainError on an invalid limit.
#[pyclass(name = "Limits", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyLimits(pub AnyLimits);

fn limits_n<const N: usize>(py: Python<'_>, p: &[Option<PerJoint>; 7], dt_max: Option<f64>) -> PyResult<PyLimits>
where
    AnyLimits: From<Limits<f64, N>>,
{
    let mut l = Limits::<f64, N>::default();
    let dst = [&mut l.tau_max, &mut l.tau_rate_max, &mut l.integral_max, &mut l.q_min, &mut l.q_max, &mut l.qd_max, &mut l.qdd_max];
    for (d, v) in dst.into_iter().zip(p) {
        if let Some(v) = v {
            *d = v.vector();
        }
    }
    if let Some(d) = dt_max {
        l.dt_max = d;
    }
    l.validate().map_err(|e| gain_error(py, e))?;
    Ok(PyLimits(l.into()))
}

per_joint_class!(PyLimits, AnyLimits, "Limits", field, [
    tau_max: "N·m", tau_rate_max: "N·m/s", integral_max: "unit of the integral state", q_min: "rad", q_max: "rad", qd_max: "rad/s", qdd_max: "rad/s²"
], {
    #[new]
    #[pyo3(signature = (*, tau_max=None, tau_rate_max=None, integral_max=None, q_min=None, q_max=None, qd_max=None, qdd_max=None, dt_max=None, n=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        tau_max: Option<&Bound<'_, PyAny>>,
        tau_rate_max: Option<&Bound<'_, PyAny>>,
        integral_max: Option<&Bound<'_, PyAny>>,
        q_min: Option<&Bound<'_, PyAny>>,
        q_max: Option<&Bound<'_, PyAny>>,
        qd_max: Option<&Bound<'_, PyAny>>,
        qdd_max: Option<&Bound<'_, PyAny>>,
        dt_max: Option<f64>,
        #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>,
    ) -> PyResult<Self> {
        const NAMES: [&str; 7] = ["tau_max", "tau_rate_max", "integral_max", "q_min", "q_max", "qd_max", "qdd_max"];
        let objs = [tau_max, tau_rate_max, integral_max, q_min, q_max, qd_max, qdd_max];
        let mut p: [Option<PerJoint>; 7] = Default::default();
        for (k, o) in objs.iter().enumerate() {
            p[k] = o.map(|o| PerJoint::extract(o, NAMES[k])).transpose()?;
        }
        let named: [(&str, Option<&PerJoint>); 7] = core::array::from_fn(|k| (NAMES[k], p[k].as_ref()));
        let n = joint_count(py, n, &named)?;
        with_n!(py, n, "Limits", N => limits_n::<N>(py, &p, dt_max))
    }
    /// Default limits with a torque saturation (N·m, number or (n,)).
    #[staticmethod]
    #[pyo3(signature = (tau_max, *, n=None))]
    fn with_tau_max(py: Python<'_>, tau_max: &Bound<'_, PyAny>, #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>) -> PyResult<Self> {
        let (n, [t]) = params(py, n, [("tau_max", tau_max)])?;
        let mut p: [Option<PerJoint>; 7] = Default::default();
        p[0] = Some(t);
        with_n!(py, n, "Limits", N => limits_n::<N>(py, &p, None))
    }
    /// s.
    #[getter]
    fn dt_max(&self) -> f64 {
        match_n!(AnyLimits, &self.0, l => l.dt_max)
    }
});

/// The torque output while a fault is latched: `Zero` (default, drives off) or
/// `HoldGravity` (the nominal G₀ at the last valid position, saturated).
#[pyclass(name = "SafeTorque", module = "mstfl", from_py_object, eq, eq_int, frozen)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum PySafeTorque {
    /// Zero torque.
    Zero,
    /// Nominal gravity at the last valid position.
    HoldGravity,
}

/// Configuration shared by every controller: `limits` (Limits, or None for the defaults of
/// the controller's joint count), `tde_cutoff_hz` (first-order low-pass on ĥ, Hz; 0 = off,
/// the default), `safe_torque` (SafeTorque), `actuation_delay_samples` (the drive's delay
/// d in control periods, 0..=8, default 0: TDE subtracts the command v_{k−1−d} that
/// produced the measured acceleration), `tde_velocity` ("sampled", the default, or
/// "position_difference" for an encoder-differentiated velocity: TDE then subtracts
/// (v_{k−1−d} + v_{k−2−d})/2) and `supervision` (Supervision of the inputs over time, or
/// None for `Supervision()`: the defaults for the paper's 1.25 ms loop). Bad values raise
/// GainError naming the field (`supervision.period_s`, ...).
///
/// `Config()` is the safe default (torque-rate limit 1000 N·m/s, supervision on);
/// `Config.deployment(period_s, tau_max)` the configuration for running a robot (finite
/// torque limits required, following-error limit, gravity-holding safe torque);
/// `Config.law_only()` the control law as published, for studying it, never for a robot
/// (no rate limit, no supervision over time).
///
/// >>> c = Config.deployment(1e-3, 80.0)
/// >>> c.supervision.period_s, c.supervision.max_following_error_rad, c.safe_torque == SafeTorque.HoldGravity
/// (0.001, 0.35, True)
/// >>> float(c.limits.tau_max[0]), float(c.limits.tau_rate_max[0])
/// (80.0, 1000.0)
/// >>> Config.law_only().supervision.dt_window
/// (0.0, inf)
#[pyclass(name = "Config", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyConfig {
    limits: Option<PyLimits>,
    tde_cutoff_hz: f64,
    safe_torque: PySafeTorque,
    actuation_delay_samples: usize,
    tde_velocity: mstfl_core::TdeVelocity,
    supervision: Option<PySupervision>,
    base: Base,
}

/// What a `Config`'s unset parts (`limits`, `supervision` None) default to.
#[derive(Clone, Copy, PartialEq)]
enum Base {
    /// mstfl-core `Config::default()`: rate limit, supervision on.
    Default,
    /// mstfl-core `Config::law_only()`: the law as published.
    LawOnly,
}

impl Base {
    fn config<const N: usize>(self) -> Config<f64, N> {
        match self {
            Base::Default => Config::default(),
            Base::LawOnly => Config::law_only(),
        }
    }
}

/// The `tde_velocity` names of the binding.
fn tde_velocity_name(v: mstfl_core::TdeVelocity) -> &'static str {
    match v {
        mstfl_core::TdeVelocity::Sampled => "sampled",
        mstfl_core::TdeVelocity::PositionDifference => "position_difference",
    }
}

/// `Config(actuation_delay_samples=...)`: a negative (or huge) int cannot reach the core's
/// `usize`; it is mapped past the maximum so the core's own check names the field (GainError).
fn delay_samples_arg(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    crate::ints::saturating_usize(obj, "actuation_delay_samples")
}

impl PyConfig {
    /// A core configuration as the binding's, every part set (`base` for nothing).
    fn from_core<const N: usize>(c: Config<f64, N>, base: Base) -> Self
    where
        AnyLimits: From<Limits<f64, N>>,
    {
        let safe_torque = match c.safe_torque {
            SafeTorque::Zero => PySafeTorque::Zero,
            SafeTorque::HoldGravity => PySafeTorque::HoldGravity,
        };
        Self {
            limits: Some(PyLimits(c.limits.into())),
            tde_cutoff_hz: c.tde_cutoff_hz,
            safe_torque,
            actuation_delay_samples: c.actuation_delay_samples,
            tde_velocity: c.tde_velocity,
            supervision: Some(PySupervision(c.supervision)),
            base,
        }
    }

    /// The core's `Config` for `N` joints, validated (`config` in errors).
    fn to_n<const N: usize>(py: Python<'_>, c: Option<&Self>) -> PyResult<Config<f64, N>> {
        let Some(c) = c else { return Ok(Config::default()) };
        let base = c.base.config::<N>();
        let limits = match &c.limits {
            Some(l) => l.0.require::<N>(py, "config.limits")?,
            None => base.limits,
        };
        let safe_torque = match c.safe_torque {
            PySafeTorque::Zero => SafeTorque::Zero,
            PySafeTorque::HoldGravity => SafeTorque::HoldGravity,
        };
        let supervision = c.supervision.map_or(base.supervision, |s| s.0);
        let config = Config { limits, tde_cutoff_hz: c.tde_cutoff_hz, safe_torque, actuation_delay_samples: c.actuation_delay_samples, tde_velocity: c.tde_velocity, supervision };
        config.validate().map_err(|e| gain_error(py, e))?;
        Ok(config)
    }
}

#[pymethods]
impl PyConfig {
    #[new]
    #[pyo3(signature = (limits=None, tde_cutoff_hz=0.0, safe_torque=PySafeTorque::Zero, actuation_delay_samples=0, tde_velocity="sampled", supervision=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        limits: Option<PyLimits>,
        tde_cutoff_hz: f64,
        safe_torque: PySafeTorque,
        #[pyo3(from_py_with = delay_samples_arg)] actuation_delay_samples: usize,
        tde_velocity: &str,
        supervision: Option<PySupervision>,
    ) -> PyResult<Self> {
        let tde_velocity = match tde_velocity {
            "sampled" => mstfl_core::TdeVelocity::Sampled,
            "position_difference" => mstfl_core::TdeVelocity::PositionDifference,
            _ => return Err(gain_error(py, mstfl_core::GainError { parameter: "tde_velocity", joint: None, reason: "must be \"sampled\" or \"position_difference\"" })),
        };
        let c = Self { limits, tde_cutoff_hz, safe_torque, actuation_delay_samples, tde_velocity, supervision, base: Base::Default };
        let n = limits.map_or(1, |l| l.0.n());
        with_n!(py, n, "limits", N => Self::to_n::<N>(py, Some(&c)).map(|_| ()))?;
        Ok(c)
    }
    /// The configuration for running a robot (mstfl-core `Config::deployment`): control period
    /// `period_s` (s; the supervision's dt window is [0.5, 2]·period_s), finite torque limits
    /// `tau_max` (N·m, number or (n,); an infinite or non-positive entry raises GainError on
    /// "tau_max" naming the joint), torque-rate limit 1000 N·m/s, following-error limit
    /// 0.35 rad, 20 events in a row latch, safe torque HoldGravity. For a URDF model's own
    /// limits use `limits=Limits(tau_max=..., qd_max=...)` from the model.
    #[staticmethod]
    #[pyo3(signature = (period_s, tau_max, *, n=None))]
    fn deployment(py: Python<'_>, period_s: f64, tau_max: &Bound<'_, PyAny>, #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>) -> PyResult<Self> {
        let (n, [t]) = params(py, n, [("tau_max", tau_max)])?;
        with_n!(py, n, "Config.deployment", N => {
            let c = Config::<f64, N>::deployment(period_s, t.vector()).map_err(|e| gain_error(py, e))?;
            Ok(Self::from_core(c, Base::Default))
        })
    }
    /// The control law as published (mstfl-core `Config::law_only`), for studying it (tests,
    /// the paper reproduction), never for a robot: default limits without the torque-rate limit
    /// (inf), no supervision over time (dt window [0, inf], jump and stale checks off, no
    /// following-error limit). The single-sample checks and the fault latch stay.
    #[staticmethod]
    fn law_only() -> Self {
        let c = Config::<f64, 1>::law_only();
        Self { limits: None, ..Self::from_core(c, Base::LawOnly) }
    }
    /// The supervision of the inputs over time (the default `Supervision()` when not given).
    #[getter]
    fn supervision(&self) -> PySupervision {
        self.supervision.unwrap_or(PySupervision(self.base.config::<1>().supervision))
    }
    /// The limits, or None (the defaults of the controller's joint count).
    #[getter]
    fn limits(&self) -> Option<PyLimits> {
        self.limits
    }
    /// Hz.
    #[getter]
    fn tde_cutoff_hz(&self) -> f64 {
        self.tde_cutoff_hz
    }
    /// The safe torque.
    #[getter]
    fn safe_torque(&self) -> PySafeTorque {
        self.safe_torque
    }
    /// Actuation delay d the TDE compensates, control periods.
    #[getter]
    fn actuation_delay_samples(&self) -> usize {
        self.actuation_delay_samples
    }
    /// "sampled" or "position_difference".
    #[getter]
    fn tde_velocity(&self) -> &'static str {
        tde_velocity_name(self.tde_velocity)
    }
}

/// Supervision of the control loop's inputs over time (mstfl-core `Supervision`): the checks
/// one sample cannot make alone. Per sample k with `dt` and Δt since the last accepted sample:
/// dt < dt_window[0]·period_s is "early" (rejected, previous torque held); dt >
/// dt_window[1]·period_s is "late" (used with the elapsed time, reported); |q_k − q_acc| >
/// qd_max·Δt + jump_margin_rad on a joint is a "jump" (rejected); a frame bit-identical to the
/// previous one while that one reported max|q̇| > stale_velocity_rad_s is "stale" (rejected);
/// |q − q_d| > max_following_error_rad latches; `max_consecutive_events` events in a row latch
/// (ControllerFault) until `reset()`. Each event is `Output.event` of its step.
///
/// Keywords (defaults): `period_s` nominal control period P, s (1.25e-3); `dt_window` accepted
/// dt relative to P, (lo, hi) (0.5, 2.0; hi may be inf); `jump_margin_rad` rad (0.01; inf =
/// off); `stale_velocity_rad_s` rad/s (1e-3; inf = off); `max_following_error_rad` rad (inf =
/// off; `Config.deployment` sets 0.35); `max_consecutive_events` int >= 1 (20, libfranka's 20
/// lost packets). Invalid values raise GainError naming `supervision.<field>`.
///
/// >>> s = Supervision(period_s=1e-3)
/// >>> s.dt_window, s.max_consecutive_events, s.replace(jump_margin_rad=0.02).jump_margin_rad
/// ((0.5, 2.0), 20, 0.02)
#[pyclass(name = "Supervision", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySupervision(pub Supervision<f64>);

/// `Supervision(max_consecutive_events=...)`: out of `1 ..= 65535` is a GainError.
fn max_events_arg(obj: &Bound<'_, PyAny>) -> PyResult<Option<u16>> {
    if obj.is_none() {
        return Ok(None);
    }
    crate::ints::unsigned_gain::<u16>(obj, "supervision.max_consecutive_events", "must be an int in 1 ..= 65535").map(Some)
}

#[pymethods]
impl PySupervision {
    #[new]
    #[pyo3(signature = (*, period_s=None, dt_window=None, jump_margin_rad=None, stale_velocity_rad_s=None, max_following_error_rad=None, max_consecutive_events=None))]
    fn new(
        py: Python<'_>,
        period_s: Option<f64>,
        dt_window: Option<&Bound<'_, PyAny>>,
        jump_margin_rad: Option<f64>,
        stale_velocity_rad_s: Option<f64>,
        max_following_error_rad: Option<f64>,
        #[pyo3(from_py_with = max_events_arg)] max_consecutive_events: Option<u16>,
    ) -> PyResult<Self> {
        let d = Supervision::<f64>::default();
        let dt_window = match dt_window {
            None => d.dt_window,
            Some(w) => w.extract::<[f64; 2]>().map_err(|_| {
                gain_error(py, mstfl_core::GainError { parameter: "supervision.dt_window", joint: None, reason: "must be a pair (lo, hi) of numbers" })
            })?,
        };
        let s = Supervision {
            period_s: period_s.unwrap_or(d.period_s),
            dt_window,
            jump_margin_rad: jump_margin_rad.unwrap_or(d.jump_margin_rad),
            stale_velocity_rad_s: stale_velocity_rad_s.unwrap_or(d.stale_velocity_rad_s),
            max_following_error_rad: max_following_error_rad.unwrap_or(d.max_following_error_rad),
            max_consecutive_events: max_consecutive_events.unwrap_or(d.max_consecutive_events),
        };
        s.validate().map_err(|e| gain_error(py, e))?;
        Ok(Self(s))
    }
    /// Nominal control period P, s.
    #[getter]
    fn period_s(&self) -> f64 {
        self.0.period_s
    }
    /// Accepted dt relative to P, (lo, hi).
    #[getter]
    fn dt_window(&self) -> (f64, f64) {
        (self.0.dt_window[0], self.0.dt_window[1])
    }
    /// rad.
    #[getter]
    fn jump_margin_rad(&self) -> f64 {
        self.0.jump_margin_rad
    }
    /// rad/s.
    #[getter]
    fn stale_velocity_rad_s(&self) -> f64 {
        self.0.stale_velocity_rad_s
    }
    /// rad.
    #[getter]
    fn max_following_error_rad(&self) -> f64 {
        self.0.max_following_error_rad
    }
    /// Events in a row that latch.
    #[getter]
    fn max_consecutive_events(&self) -> u16 {
        self.0.max_consecutive_events
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("period_s", self.period_s())?;
        d.set_item("dt_window", self.dt_window())?;
        d.set_item("jump_margin_rad", self.jump_margin_rad())?;
        d.set_item("stale_velocity_rad_s", self.stale_velocity_rad_s())?;
        d.set_item("max_following_error_rad", self.max_following_error_rad())?;
        d.set_item("max_consecutive_events", self.max_consecutive_events())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        crate::sim::config::replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::sim::config::repr_via_dict(slf.as_any(), "Supervision")
    }
}

/// The model-free nominal of time-delay control (paper eq. 6 with M₀ = M̄ = diag(m_bar),
/// C₀ = G₀ = 0): τ = M̄ v. `m_bar` in kg·m², finite and > 0, number or (n,); `n` as for the
/// gains. See `model_free_m_bar` for the SREx default.
#[pyclass(name = "ConstantInertia", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyConstantInertia(pub AnyConstantInertia);

per_joint_class!(PyConstantInertia, AnyConstantInertia, "ConstantInertia", method, [m_bar: "kg·m²"], {
    #[new]
    #[pyo3(signature = (m_bar, *, n=None))]
    fn new(py: Python<'_>, m_bar: &Bound<'_, PyAny>, #[pyo3(from_py_with = crate::ints::opt_joint_count)] n: Option<usize>) -> PyResult<Self> {
        let (n, [m]) = params(py, n, [("m_bar", m_bar)])?;
        with_n!(py, n, "ConstantInertia", N => ConstantInertia::<f64, N>::new(m.vector()).map(|c| Self(c.into())).map_err(|e| gain_error(py, e)))
    }
});

/// The model-based nominal τ = RNEA(q, q̇, v) = M₀(q)v + C₀(q, q̇)q̇ + G₀(q) (paper eq. 6) on a
/// Model of any joint count (e.g. `srex()`, the exoskeleton without the subject).
#[pyclass(name = "RneaNominal", module = "mstfl", from_py_object, frozen)]
#[derive(Clone)]
pub struct PyRneaNominal(pub AnyModel);

#[pymethods]
impl PyRneaNominal {
    #[new]
    fn new(model: PyRef<'_, PyModel>) -> Self {
        Self(model.0.clone())
    }
    /// The model.
    #[getter]
    fn model(&self) -> PyModel {
        PyModel(self.0.clone())
    }
    /// Joint count.
    #[getter]
    fn n(&self) -> usize {
        self.0.n()
    }
}

/// What one controller step computed, term by term (mstfl-core `Output`, the same names);
/// every attribute is a float64 array of shape (n,). Units: `s` rad/s; `reaching` Q (–);
/// `h_hat` ĥ rad/s²; `equivalent`, `switching`, `integral`, `v` rad/s² (N·m for PID's
/// `switching` and `integral`); `tau_unsat`, `tau` N·m.
#[pyclass(name = "Output", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyOutput(pub AnyOutput);

macro_rules! output_getters {
    ($($f:ident),*) => {
        #[pymethods]
        impl PyOutput {
            $(
                #[doc = concat!("`", stringify!($f), "`, shape (n,).")]
                #[getter]
                fn $f<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    match_n!(AnyOutput, &self.0, o => vec_out(py, &o.$f))
                }
            )*
            /// Joint count.
            #[getter]
            fn n(&self) -> usize {
                self.0.n()
            }
            /// What the supervision reported about this sample, a Fault, or None: kind
            /// "early", "jump" or "stale" when the sample was rejected (`tau` is then the
            /// previous torque held and every term is zero, `reaching` one), "late" when it
            /// came after more than `dt_window[1]` periods and was used with the elapsed time.
            #[getter]
            fn event(&self) -> Option<PyFault> {
                match_n!(AnyOutput, &self.0, o => o.event.map(PyFault))
            }
            /// Every term as a dict of name → array (n,).
            fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                $( d.set_item(stringify!($f), match_n!(AnyOutput, &self.0, o => vec_out(py, &o.$f)))?; )*
                Ok(d)
            }
            fn __repr__(&self) -> String {
                let event = match self.event() {
                    Some(f) => format!(", event={}", f.__repr__()),
                    None => String::new(),
                };
                format!("Output(tau={}{event})", match_n!(AnyOutput, &self.0, o => format!("{:?}", o.tau.as_slice())))
            }
        }
    };
}
output_getters!(s, reaching, h_hat, equivalent, switching, integral, v, tau_unsat, tau);

/// A controller fault or a supervision event: `signal` ("position", "velocity",
/// "desired_position", "desired_velocity", "desired_acceleration", "dt", "nominal",
/// "tracking_error"), `argument` (the `step` argument it came from, or None), `joint`
/// (0-based or None), `kind` ("non_finite", "out_of_range", "latched"; the supervision's
/// "jump", "stale", "early", "late") and `message`. `Controller.fault` is the latched fault;
/// `Output.event` the supervision's report on one sample.
#[pyclass(name = "Fault", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyFault(pub Fault);

#[pymethods]
impl PyFault {
    /// Signal name.
    #[getter]
    fn signal(&self) -> &'static str {
        signal_names(self.0.signal).0
    }
    /// `step` argument name, or None.
    #[getter]
    fn argument(&self) -> Option<&'static str> {
        signal_names(self.0.signal).1
    }
    /// Joint (0-based), or None.
    #[getter]
    fn joint(&self) -> Option<u8> {
        self.0.joint
    }
    /// "non_finite", "out_of_range", "latched", "jump", "stale", "early" or "late".
    #[getter]
    fn kind(&self) -> &'static str {
        kind_name(self.0.kind)
    }
    /// Human-readable description.
    #[getter]
    fn message(&self) -> String {
        self.0.to_string()
    }
    fn __repr__(&self) -> String {
        let joint = self.0.joint.map_or_else(|| "None".to_string(), |j| j.to_string());
        format!("Fault(signal={:?}, joint={joint}, kind={:?})", self.signal(), self.kind())
    }
}

/// A nominal model for `N` joints, read from a `ConstantInertia` or a `RneaNominal`.
enum NominalN<const N: usize> {
    Constant(ConstantInertia<f64, N>),
    Rnea(Model<f64, N>),
}

fn nominal_n<const N: usize>(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<NominalN<N>> {
    if let Ok(c) = obj.cast::<PyConstantInertia>() {
        return c.get().0.require::<N>(py, "nominal").map(NominalN::Constant);
    }
    if let Ok(r) = obj.cast::<PyRneaNominal>() {
        return r.get().0.require::<N>(py, "nominal").map(NominalN::Rnea);
    }
    Err(pyo3::exceptions::PyTypeError::new_err("nominal: expected a ConstantInertia or a RneaNominal"))
}

/// A controller of `N` joints (any law, any nominal) and its last breakdown.
pub struct Ctl<const N: usize> {
    law: Box<dyn Control<f64, N> + Send + Sync>,
    /// The last step's breakdown, written in place by `step_into` (no per-step copy);
    /// meaningful only while `has_last`.
    out: Output<f64, N>,
    has_last: bool,
}
type CtlN<const N: usize> = Ctl<N>;
any_n!(#[doc = "A controller of any joint count."] pub AnyCtl = CtlN);

impl<const N: usize> Ctl<N> {
    fn new<L: Control<f64, N> + Send + Sync + 'static>(law: L) -> Self {
        Self { law: Box::new(law), out: Output::zeros(), has_last: false }
    }

    /// One step on the five inputs (q, qd, q_d, qd_d, qdd_d), as float array-likes `(N,)`.
    fn step(&mut self, py: Python<'_>, x: [&Bound<'_, PyAny>; 5], dt: f64) -> PyResult<&Output<f64, N>> {
        let meas = Measurement { q: vec_any::<N>(x[0], "q")?, qd: vec_any::<N>(x[1], "qd")? };
        let reference = Reference { q: vec_any::<N>(x[2], "q_d")?, qd: vec_any::<N>(x[3], "qd_d")?, qdd: vec_any::<N>(x[4], "qdd_d")? };
        self.step_on(py, &meas, &reference, dt)
    }

    /// `step_packed`: one step on `x`, a C-contiguous float64 ndarray `(5, N)` (rows q, qd,
    /// q_d, qd_d, qdd_d; rad, rad/s, rad/s²), τ (N·m) written into `out` (checked first, as
    /// `step` checks `out=`).
    #[inline(always)]
    pub(crate) fn step_packed(&mut self, py: Python<'_>, x: &Bound<'_, PyAny>, dt: f64, out: &Bound<'_, PyAny>) -> PyResult<()> {
        let dst = out_fields(out, N)?;
        let mut scratch = None;
        let (meas, reference) = packed_inputs::<N>(x, "x", &mut scratch)?;
        let tau = &self.step_on(py, meas, reference, dt)?.tau;
        write_fields(dst, tau);
        Ok(())
    }

    /// The step both entry points share: `step_into`, the fault mapped to ControllerFault.
    #[inline(always)]
    fn step_on(&mut self, py: Python<'_>, meas: &Measurement<f64, N>, reference: &Reference<f64, N>, dt: f64) -> PyResult<&Output<f64, N>> {
        match self.law.step_into(meas, reference, dt, &mut self.out) {
            Ok(()) => {
                self.has_last = true;
                Ok(&self.out)
            }
            Err(e) => {
                // `step_into` leaves `out` unspecified on a fault: there is no last output.
                self.has_last = false;
                Err(controller_fault(py, e.fault, e.tau.as_slice()))
            }
        }
    }

    /// `step_into` (the entry point `step` uses) on the same inputs `iterations` times in Rust:
    /// mean ns per step.
    fn bench_ns(&mut self, py: Python<'_>, x: [&Bound<'_, PyAny>; 5], dt: f64, iterations: usize) -> PyResult<f64> {
        let meas = Measurement { q: vec_any::<N>(x[0], "q")?, qd: vec_any::<N>(x[1], "qd")? };
        let reference = Reference { q: vec_any::<N>(x[2], "q_d")?, qd: vec_any::<N>(x[3], "qd_d")?, qdd: vec_any::<N>(x[4], "qdd_d")? };
        let law = &mut self.law;
        let t0 = std::time::Instant::now();
        for _ in 0..iterations {
            let r = law.step_into(std::hint::black_box(&meas), std::hint::black_box(&reference), std::hint::black_box(dt), &mut self.out);
            if let Err(e) = std::hint::black_box(r) {
                return Err(controller_fault(py, e.fault, e.tau.as_slice()));
            }
        }
        Ok(t0.elapsed().as_nanos() as f64 / iterations.max(1) as f64)
    }
}

/// The step signature shared by the five controllers (the Rust `Measurement` and
/// `Reference` names: `q_d`, `qd_d`, `qdd_d` are the desired signals).
macro_rules! controller_class {
    ($py_ty:ident, $name:literal, $law:ident, $gains_py:ident, $gains_any:ident, $gains_core:ident, $doc:literal) => {
        #[doc = $doc]
        #[doc = ""]
        #[doc = "`step(q, qd, q_d, qd_d, qdd_d, dt=PAPER_SAMPLE_PERIOD_S, *, out=None)` returns the torque τ (N·m, (n,))"]
        #[doc = "and keeps the per-term breakdown in `last_output`; with `out=` (a writeable C-contiguous"]
        #[doc = "float64 array (n,)) τ is written there and `out` returned, so a loop allocates nothing."]
        #[doc = "`step_packed(x, dt, out)` is the fast form of `step(*x, dt, out=out)`: `x` a C-contiguous"]
        #[doc = "float64 ndarray (5, n), rows q, qd, q_d, qd_d, qdd_d; positional only, no conversion."]
        #[doc = "`step_terms(...)` returns the breakdown (an Output). Inputs: float array-likes of shape"]
        #[doc = "(n,) in rad, rad/s, rad/s² (1-D float64 ndarrays take the fast path); `dt` in s. The"]
        #[doc = "joint count n is the gains'; the nominal and `config.limits` must have the same. A"]
        #[doc = "non-finite or out-of-range input (or dt) raises ControllerFault (signal, joint, kind, safe"]
        #[doc = "torque .tau) and latches the fault until `reset()`; a wrong shape raises ArrayError."]
        #[doc = ""]
        #[doc = "Threads: a controller is stateful and serves one caller at a time. A call made while"]
        #[doc = "another thread's call on the same controller has not returned raises"]
        #[doc = "ConcurrentUseError (a RuntimeError) and leaves the state alone; use one controller per"]
        #[doc = "thread, or serialise the calls with a lock. Different controllers run in parallel."]
        #[pyclass(name = $name, module = "mstfl", frozen)]
        pub struct $py_ty {
            inner: Exclusive<AnyCtl>,
            gains: $gains_py,
            nominal: &'static str,
            n: usize,
            law_name: &'static str,
        }

        // `step_packed` is a hand-written METH_FASTCALL method (crate::fastcall), installed at
        // module init; its docstring is `fastcall::STEP_PACKED_DOC`.
        impl crate::fastcall::PackedStep for $py_ty {
            const CLASS_NAME: &'static str = $name;
            fn controller(&self) -> &Exclusive<AnyCtl> {
                &self.inner
            }
            fn method_def() -> &'static crate::fastcall::MethodDef {
                static DEF: crate::fastcall::MethodDef = crate::fastcall::MethodDef::step_packed::<$py_ty>();
                &DEF
            }
        }

        #[pymethods]
        impl $py_ty {
            #[new]
            #[pyo3(signature = (gains, nominal, config=None))]
            fn new(py: Python<'_>, gains: $gains_py, nominal: &Bound<'_, PyAny>, config: Option<PyConfig>) -> PyResult<Self> {
                fn make<const N: usize>(py: Python<'_>, g: mstfl_core::$gains_core<f64, N>, nominal: &Bound<'_, PyAny>, config: Option<&PyConfig>) -> PyResult<(Ctl<N>, &'static str)> {
                    let config = PyConfig::to_n::<N>(py, config)?;
                    Ok(match nominal_n::<N>(py, nominal)? {
                        NominalN::Constant(c) => (Ctl::new($law::new(g, c, config).map_err(|e| gain_error(py, e))?), "ConstantInertia"),
                        NominalN::Rnea(m) => (Ctl::new($law::new(g, RneaNominal::new(m), config).map_err(|e| gain_error(py, e))?), "RneaNominal"),
                    })
                }
                let (inner, kind) = match_n!($gains_any, &gains.0, g => {
                    let (c, kind) = make(py, *g, nominal, config.as_ref())?;
                    (AnyCtl::from(c), kind)
                });
                let (n, law_name) = (inner.n(), match_n!(AnyCtl, &inner, c => c.law.name()));
                Ok(Self { inner: Exclusive::new(inner, $name), gains, nominal: kind, n, law_name })
            }

            /// One control step: returns the commanded torque τ (N·m, shape (n,)), written into
            /// `out` (and `out` returned) if given.
            #[pyo3(signature = (q, qd, q_d, qd_d, qdd_d, dt=mstfl_core::PAPER_SAMPLE_PERIOD_S, *, out=None))]
            #[allow(clippy::too_many_arguments)]
            fn step<'py>(
                &self,
                py: Python<'py>,
                q: &Bound<'py, PyAny>,
                qd: &Bound<'py, PyAny>,
                q_d: &Bound<'py, PyAny>,
                qd_d: &Bound<'py, PyAny>,
                qdd_d: &Bound<'py, PyAny>,
                dt: f64,
                out: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let mut inner = self.inner.lock(py, "step")?;
                match_n!(AnyCtl, &mut *inner, c => {
                    let dst = out.map(|o| out_fields(o, c.law_n())).transpose()?;
                    let tau = &c.step(py, [q, qd, q_d, qd_d, qdd_d], dt)?.tau;
                    match (out, dst) {
                        (Some(o), Some(f)) => {
                            write_fields(f, tau);
                            Ok(o.clone())
                        }
                        _ => Ok(vec_out(py, tau).into_any()),
                    }
                })
            }

            /// One control step: returns the whole per-term breakdown (an Output).
            #[pyo3(signature = (q, qd, q_d, qd_d, qdd_d, dt=mstfl_core::PAPER_SAMPLE_PERIOD_S))]
            #[allow(clippy::too_many_arguments)]
            fn step_terms(
                &self,
                py: Python<'_>,
                q: &Bound<'_, PyAny>,
                qd: &Bound<'_, PyAny>,
                q_d: &Bound<'_, PyAny>,
                qd_d: &Bound<'_, PyAny>,
                qdd_d: &Bound<'_, PyAny>,
                dt: f64,
            ) -> PyResult<PyOutput> {
                let mut inner = self.inner.lock(py, "step_terms")?;
                match_n!(AnyCtl, &mut *inner, c => c.step(py, [q, qd, q_d, qd_d, qdd_d], dt).map(|o| PyOutput((*o).into())))
            }

            /// Clears all state (TDE history, integrals, rate-limit memory, fault latch, last_output).
            fn reset(&self, py: Python<'_>) -> PyResult<()> {
                let mut inner = self.inner.lock(py, "reset")?;
                match_n!(AnyCtl, &mut *inner, c => {
                    c.law.reset();
                    c.has_last = false;
                });
                Ok(())
            }

            /// The breakdown of the last step (None before the first step, after a step that raised
            /// ControllerFault, and after reset()).
            #[getter]
            fn last_output(&self, py: Python<'_>) -> PyResult<Option<PyOutput>> {
                let inner = self.inner.lock(py, "last_output")?;
                Ok(match_n!(AnyCtl, &*inner, c => c.has_last.then(|| PyOutput(c.out.into()))))
            }

            /// The latched fault, or None.
            #[getter]
            fn fault(&self, py: Python<'_>) -> PyResult<Option<PyFault>> {
                let inner = self.inner.lock(py, "fault")?;
                Ok(match_n!(AnyCtl, &*inner, c => c.law.fault().map(PyFault)))
            }

            /// The gains.
            #[getter]
            fn gains(&self) -> $gains_py {
                self.gains
            }

            /// Joint count.
            #[getter]
            fn n(&self) -> usize {
                self.n
            }

            /// Law name, e.g. "MSTFLTDC".
            #[getter]
            fn name(&self) -> &'static str {
                self.law_name
            }

            /// Benchmark hook: `iterations` steps on these inputs in a Rust loop (the controller
            /// state advances), mean ns per step.
            #[pyo3(signature = (q, qd, q_d, qd_d, qdd_d, dt, iterations))]
            #[allow(clippy::too_many_arguments)]
            fn _bench_step_ns(
                &self,
                py: Python<'_>,
                q: &Bound<'_, PyAny>,
                qd: &Bound<'_, PyAny>,
                q_d: &Bound<'_, PyAny>,
                qd_d: &Bound<'_, PyAny>,
                qdd_d: &Bound<'_, PyAny>,
                dt: f64,
                #[pyo3(from_py_with = crate::ints::iterations)] iterations: usize,
            ) -> PyResult<f64> {
                let mut inner = self.inner.lock(py, "_bench_step_ns")?;
                match_n!(AnyCtl, &mut *inner, c => c.bench_ns(py, [q, qd, q_d, qd_d, qdd_d], dt, iterations))
            }

            /// Benchmark hook: a method that does nothing (the cost of a trivial call).
            fn _noop(&self) {}

            fn __repr__(&self) -> String {
                format!("{}(gains=..., nominal={}, n={})", $name, self.nominal, self.n)
            }
        }
    };
}

impl<const N: usize> Ctl<N> {
    /// `N`, for the `out=` check.
    fn law_n(&self) -> usize {
        N
    }
}

controller_class!(
    PyMstfltdc,
    "Mstfltdc",
    Mstfltdc,
    PyMstflGains,
    AnyMstflGains,
    MstflGains,
    "MSTFLTDC (Brahmi et al. 2021): modified super-twisting with the reaching law (15), feedback\nlinearisation (6) and time-delay estimation (17). `Mstfltdc(gains, nominal, config=None)`."
);
controller_class!(
    PyStsmc,
    "Stsmc",
    Stsmc,
    PyStsmcGains,
    AnyStsmcGains,
    StsmcGains,
    "STSMC: conventional super-twisting (no reaching law, no TDE). `Stsmc(gains, nominal, config=None)`."
);
controller_class!(PyTdc, "Tdc", Tdc, PyPdGains, AnyPdGains, PdGains, "TDC: time-delay control with a PD outer loop. `Tdc(gains, nominal, config=None)`.");
controller_class!(PyCtc, "Ctc", Ctc, PyPdGains, AnyPdGains, PdGains, "CTC: computed torque with a PD outer loop. `Ctc(gains, nominal, config=None)`.");
controller_class!(PyPid, "Pid", Pid, PyPidGains, AnyPidGains, PidGains, "PID with gravity feed-forward from the nominal. `Pid(gains, nominal, config=None)`.");
