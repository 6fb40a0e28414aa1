//! The run configuration (srex-sim `config.rs`, `truth.rs`, `loads.rs`, `sensor.rs`; the drive
//! train and the arm on cuffs are in the sibling modules `drive` and `human`): one Python
//! class per Rust struct, nested as in Rust. These classes only convert; every value is
//! checked by srex-sim's `RunConfig::validate` (called by `simulate`, or `RunConfig.validate()`),
//! which raises `ConfigError` naming the field by its path (`sensor.velocity_noise_std`).
//!
//! The nested classes are frozen values: change one with `replace(**changes)` and assign it
//! back, e.g. `cfg.sensor = cfg.sensor.replace(velocity_noise_std=0.002)`. Their defaults are
//! the Rust constructors' (`SensorConfig::default()`, `Friction::srex_default()`, …).

use super::drive::PyDriveConfig;
use super::human::PyHumanConfig;
use crate::convert::{V7, per_joint};
use crate::errors::config_error;
use crate::gains::{PyMstflGains, PyPdGains, PyPidGains, PyStsmcGains};
use crate::model::PySubject;
use mstfl_core::{MstflGains, StsmcGains, TdeVelocity};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srex_model::SrexParams;
use srex_sim::{
    ConfigError, ControllerSpec, DEFAULT_M_BAR_SCALE, DisturbanceConfig, Friction, NominalSpec, ParameterError, PlantKind, Profile, RunConfig, SensorConfig, Timing, TruthConfig,
    VelocitySource,
};

pub(crate) fn v7_list(v: &V7) -> Vec<f64> {
    v.as_slice().to_vec()
}

pub(crate) fn opt_v7(obj: Option<&Bound<'_, PyAny>>, name: &str, default: V7) -> PyResult<V7> {
    obj.map_or(Ok(default), |o| per_joint(o, name))
}

/// `type(self)(**{**self.as_dict(), **changes})`: every frozen configuration class's
/// `replace`, so unknown names raise the constructor's `TypeError`.
pub(crate) fn replace_via_init<'py>(slf: &Bound<'py, PyAny>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
    let merged = slf.call_method0("as_dict")?.cast_into::<PyDict>()?;
    if let Some(ch) = changes {
        merged.update(ch.as_mapping())?;
    }
    slf.get_type().call((), Some(&merged))
}

pub(crate) fn repr_via_dict(slf: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    let d = slf.call_method0("as_dict")?.cast_into::<PyDict>()?;
    let mut parts = Vec::new();
    for (k, v) in d.iter() {
        parts.push(format!("{}={}", k.str()?, v.repr()?));
    }
    Ok(format!("{name}({})", parts.join(", ")))
}

/// Which controller, with its gains (srex-sim `ControllerSpec`). Build with
/// `ControllerSpec.mstfltdc(gains=None)`, `.stsmc`, `.tdc`, `.ctc`, `.pid` (None = the
/// library's defaults: Table 1 for MSTFLTDC/STSMC, the fixed baselines for the others).
#[pyclass(name = "ControllerSpec", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyControllerSpec(pub ControllerSpec);

fn default_spec(name: &str) -> ControllerSpec {
    ControllerSpec::default_for(name).unwrap_or_else(ControllerSpec::mstfltdc_paper)
}

#[pymethods]
impl PyControllerSpec {
    /// MSTFLTDC (default gains: Table 1).
    #[staticmethod]
    #[pyo3(signature = (gains=None))]
    fn mstfltdc(py: Python<'_>, gains: Option<PyMstflGains>) -> PyResult<Self> {
        let g = gains.map(|g| g.0.require::<7>(py, "gains")).transpose()?;
        Ok(Self(ControllerSpec::Mstfltdc(g.unwrap_or_else(MstflGains::paper))))
    }
    /// STSMC (default gains: Table 1's ρ, λ₁, λ₂).
    #[staticmethod]
    #[pyo3(signature = (gains=None))]
    fn stsmc(py: Python<'_>, gains: Option<PyStsmcGains>) -> PyResult<Self> {
        let g = gains.map(|g| g.0.require::<7>(py, "gains")).transpose()?;
        Ok(Self(ControllerSpec::Stsmc(g.unwrap_or_else(StsmcGains::paper))))
    }
    /// TDC (default: critically damped PD, ω = 20 rad/s).
    #[staticmethod]
    #[pyo3(signature = (gains=None))]
    fn tdc(py: Python<'_>, gains: Option<PyPdGains>) -> PyResult<Self> {
        let g = gains.map(|g| g.0.require::<7>(py, "gains")).transpose()?;
        Ok(Self(g.map_or_else(|| default_spec("TDC"), ControllerSpec::Tdc)))
    }
    /// CTC (default: critically damped PD, ω = 20 rad/s).
    #[staticmethod]
    #[pyo3(signature = (gains=None))]
    fn ctc(py: Python<'_>, gains: Option<PyPdGains>) -> PyResult<Self> {
        let g = gains.map(|g| g.0.require::<7>(py, "gains")).transpose()?;
        Ok(Self(g.map_or_else(|| default_spec("CTC"), ControllerSpec::Ctc)))
    }
    /// PID (default: K_p = 200, K_i = 100, K_d = 10).
    #[staticmethod]
    #[pyo3(signature = (gains=None))]
    fn pid(py: Python<'_>, gains: Option<PyPidGains>) -> PyResult<Self> {
        let g = gains.map(|g| g.0.require::<7>(py, "gains")).transpose()?;
        Ok(Self(g.map_or_else(|| default_spec("PID"), ControllerSpec::Pid)))
    }
    /// "MSTFLTDC", "STSMC", "TDC", "CTC" or "PID".
    #[getter]
    fn name(&self) -> &'static str {
        self.0.name()
    }
    /// The gains object (MstflGains, StsmcGains, PdGains or PidGains).
    #[getter]
    fn gains(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(match self.0 {
            ControllerSpec::Mstfltdc(g) => PyMstflGains(g.into()).into_pyobject(py)?.into_any().unbind(),
            ControllerSpec::Stsmc(g) => PyStsmcGains(g.into()).into_pyobject(py)?.into_any().unbind(),
            ControllerSpec::Tdc(g) | ControllerSpec::Ctc(g) => PyPdGains(g.into()).into_pyobject(py)?.into_any().unbind(),
            ControllerSpec::Pid(g) => PyPidGains(g.into()).into_pyobject(py)?.into_any().unbind(),
        })
    }
    fn __repr__(&self) -> String {
        format!("ControllerSpec.{}({})", self.0.name().to_lowercase(), self.0.gains_json())
    }
}

/// The controller's nominal model in a simulation: `NominalSpec.model_free(scale=1.0)`
/// (M̄ = scale · diag M₀(q_home), C₀ = G₀ = 0) or `NominalSpec.rnea()` (RNEA on the
/// exoskeleton's nominal model, without the subject and the parameter error).
#[pyclass(name = "NominalSpec", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyNominalSpec(pub NominalSpec);

#[pymethods]
impl PyNominalSpec {
    /// Model-free nominal with the M̄ scale.
    #[staticmethod]
    #[pyo3(signature = (scale=DEFAULT_M_BAR_SCALE))]
    fn model_free(scale: f64) -> Self {
        Self(NominalSpec::ModelFree { scale })
    }
    /// RNEA nominal.
    #[staticmethod]
    fn rnea() -> Self {
        Self(NominalSpec::Rnea)
    }
    /// "model_free" or "rnea".
    #[getter]
    fn kind(&self) -> &'static str {
        self.0.name()
    }
    /// The M̄ scale, or None for RNEA.
    #[getter]
    fn scale(&self) -> Option<f64> {
        match self.0 {
            NominalSpec::ModelFree { scale } => Some(scale),
            NominalSpec::Rnea => None,
        }
    }
    fn __repr__(&self) -> String {
        match self.0 {
            NominalSpec::ModelFree { scale } => format!("NominalSpec.model_free(scale={scale})"),
            NominalSpec::Rnea => "NominalSpec.rnea()".into(),
        }
    }
}

/// Physics of the plant: `PlantKind.Rapier` (rapier3d-f64 multibody, the reproduction's) or
/// `PlantKind.Analytic` (srex-model ABA integrated by RK4).
#[pyclass(name = "PlantKind", module = "mstfl", from_py_object, eq, eq_int, frozen)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum PyPlantKind {
    /// rapier3d-f64.
    Rapier,
    /// ABA + RK4.
    Analytic,
}

impl From<PyPlantKind> for PlantKind {
    fn from(p: PyPlantKind) -> Self {
        match p {
            PyPlantKind::Rapier => PlantKind::Rapier,
            PyPlantKind::Analytic => PlantKind::Analytic,
        }
    }
}

impl From<PlantKind> for PyPlantKind {
    fn from(p: PlantKind) -> Self {
        match p {
            PlantKind::Rapier => PyPlantKind::Rapier,
            PlantKind::Analytic => PyPlantKind::Analytic,
        }
    }
}

/// Joint friction of the plant (srex-sim `Friction`): `τ_f = b q̇ + f_c tanh(q̇/ε)`.
/// `viscous` b (N·m·s/rad) and `coulomb` f_c (N·m): a number or (7,); `epsilon` ε (rad/s).
/// Defaults: `Friction::srex_default()`. `Friction.none()` is no friction.
#[pyclass(name = "Friction", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyFriction(pub Friction<7>);

#[pymethods]
impl PyFriction {
    #[new]
    #[pyo3(signature = (*, viscous=None, coulomb=None, epsilon=None))]
    fn new(viscous: Option<&Bound<'_, PyAny>>, coulomb: Option<&Bound<'_, PyAny>>, epsilon: Option<f64>) -> PyResult<Self> {
        let d = Friction::srex_default();
        Ok(Self(Friction { viscous: opt_v7(viscous, "viscous", d.viscous)?, coulomb: opt_v7(coulomb, "coulomb", d.coulomb)?, epsilon: epsilon.unwrap_or(d.epsilon) }))
    }
    /// No friction.
    #[staticmethod]
    fn none() -> Self {
        Self(Friction::none())
    }
    /// N·m·s/rad per joint.
    #[getter]
    fn viscous(&self) -> Vec<f64> {
        v7_list(&self.0.viscous)
    }
    /// N·m per joint.
    #[getter]
    fn coulomb(&self) -> Vec<f64> {
        v7_list(&self.0.coulomb)
    }
    /// rad/s.
    #[getter]
    fn epsilon(&self) -> f64 {
        self.0.epsilon
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("viscous", self.viscous())?;
        d.set_item("coulomb", self.coulomb())?;
        d.set_item("epsilon", self.epsilon())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "Friction")
    }
}

/// External disturbance of the plant (srex-sim `DisturbanceConfig`): per joint a sinusoid of
/// amplitude `sine_amplitude` (N·m) at a frequency drawn in `freq_hz` (Hz), plus smoothed steps
/// up to `step_amplitude` (N·m) every `step_interval_s` with a `step_rise_s` raised-cosine rise,
/// drawn over `horizon_s`. Amplitudes: a number or (7,). Defaults:
/// `DisturbanceConfig::srex_default()`; `DisturbanceConfig.none()` is none. Its random draws
/// come from the run's master seed.
#[pyclass(name = "DisturbanceConfig", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyDisturbanceConfig(pub DisturbanceConfig<7>);

#[pymethods]
impl PyDisturbanceConfig {
    #[new]
    #[pyo3(signature = (*, sine_amplitude=None, freq_hz=None, step_amplitude=None, step_interval_s=None, step_rise_s=None, horizon_s=None))]
    fn new(
        sine_amplitude: Option<&Bound<'_, PyAny>>,
        freq_hz: Option<(f64, f64)>,
        step_amplitude: Option<&Bound<'_, PyAny>>,
        step_interval_s: Option<f64>,
        step_rise_s: Option<f64>,
        horizon_s: Option<f64>,
    ) -> PyResult<Self> {
        let d = DisturbanceConfig::srex_default();
        Ok(Self(DisturbanceConfig {
            sine_amplitude: opt_v7(sine_amplitude, "sine_amplitude", d.sine_amplitude)?,
            freq_hz: freq_hz.map_or(d.freq_hz, |(a, b)| [a, b]),
            step_amplitude: opt_v7(step_amplitude, "step_amplitude", d.step_amplitude)?,
            step_interval_s: step_interval_s.unwrap_or(d.step_interval_s),
            step_rise_s: step_rise_s.unwrap_or(d.step_rise_s),
            horizon_s: horizon_s.unwrap_or(d.horizon_s),
        }))
    }
    /// No disturbance.
    #[staticmethod]
    fn none() -> Self {
        Self(DisturbanceConfig::none())
    }
    /// N·m per joint.
    #[getter]
    fn sine_amplitude(&self) -> Vec<f64> {
        v7_list(&self.0.sine_amplitude)
    }
    /// (f_min, f_max), Hz.
    #[getter]
    fn freq_hz(&self) -> (f64, f64) {
        (self.0.freq_hz[0], self.0.freq_hz[1])
    }
    /// N·m per joint.
    #[getter]
    fn step_amplitude(&self) -> Vec<f64> {
        v7_list(&self.0.step_amplitude)
    }
    /// s.
    #[getter]
    fn step_interval_s(&self) -> f64 {
        self.0.step_interval_s
    }
    /// s.
    #[getter]
    fn step_rise_s(&self) -> f64 {
        self.0.step_rise_s
    }
    /// s.
    #[getter]
    fn horizon_s(&self) -> f64 {
        self.0.horizon_s
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("sine_amplitude", self.sine_amplitude())?;
        d.set_item("freq_hz", self.freq_hz())?;
        d.set_item("step_amplitude", self.step_amplitude())?;
        d.set_item("step_interval_s", self.step_interval_s())?;
        d.set_item("step_rise_s", self.step_rise_s())?;
        d.set_item("horizon_s", self.horizon_s())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "DisturbanceConfig")
    }
}

/// Joint sensor (srex-sim `SensorConfig`): `counts_per_rev` encoder counts per joint
/// revolution (0 = no quantisation; default 2¹⁷·100), `velocity` "backward_difference" (the
/// default: quantised position differenced over the sample period) or "true",
/// `velocity_noise_std` white noise on the velocity (rad/s, default 0), `one_sample_delay`
/// (default False). `SensorConfig.ideal()` is a perfect sensor. Its noise comes from the run's
/// master seed and its sample period is the run's `sample_period_s`.
#[pyclass(name = "SensorConfig", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySensorConfig(pub SensorConfig);

fn velocity_name(v: VelocitySource) -> &'static str {
    match v {
        VelocitySource::BackwardDifference => "backward_difference",
        VelocitySource::True => "true",
    }
}

#[pymethods]
impl PySensorConfig {
    #[new]
    #[pyo3(signature = (*, counts_per_rev=None, velocity=None, velocity_noise_std=None, one_sample_delay=None))]
    fn new(#[pyo3(from_py_with = crate::ints::counts_per_rev)] counts_per_rev: Option<u64>, velocity: Option<&str>, velocity_noise_std: Option<f64>, one_sample_delay: Option<bool>) -> PyResult<Self> {
        let d = SensorConfig::default();
        let velocity = match velocity {
            None => d.velocity,
            Some("backward_difference") => VelocitySource::BackwardDifference,
            Some("true") => VelocitySource::True,
            Some(other) => return Err(pyo3::exceptions::PyValueError::new_err(format!("velocity: expected \"backward_difference\" or \"true\", got {other:?}"))),
        };
        Ok(Self(SensorConfig {
            counts_per_rev: counts_per_rev.unwrap_or(d.counts_per_rev),
            velocity,
            velocity_noise_std: velocity_noise_std.unwrap_or(d.velocity_noise_std),
            one_sample_delay: one_sample_delay.unwrap_or(d.one_sample_delay),
        }))
    }
    /// A perfect sensor: no quantisation, true velocity, no noise, no delay.
    #[staticmethod]
    fn ideal() -> Self {
        Self(SensorConfig::ideal())
    }
    /// Counts per joint revolution (0 = off).
    #[getter]
    fn counts_per_rev(&self) -> u64 {
        self.0.counts_per_rev
    }
    /// "backward_difference" or "true".
    #[getter]
    fn velocity(&self) -> &'static str {
        velocity_name(self.0.velocity)
    }
    /// rad/s.
    #[getter]
    fn velocity_noise_std(&self) -> f64 {
        self.0.velocity_noise_std
    }
    /// One-sample measurement delay.
    #[getter]
    fn one_sample_delay(&self) -> bool {
        self.0.one_sample_delay
    }
    /// Quantisation step 2π / counts_per_rev, rad (0 when off).
    #[getter]
    fn resolution_rad(&self) -> f64 {
        self.0.resolution_rad()
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("counts_per_rev", self.counts_per_rev())?;
        d.set_item("velocity", self.velocity())?;
        d.set_item("velocity_noise_std", self.velocity_noise_std())?;
        d.set_item("one_sample_delay", self.one_sample_delay())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "SensorConfig")
    }
}

/// Parameter error of the true plant vs the nominal (srex-sim `ParameterError`): relative
/// bounds `mass_rel` (0.2), `inertia_rel` (0.2), `armature_rel` (0) in [0, 1), `com_abs_m` COM
/// offset bound per axis (0.01 m). `ParameterError.none()` is an exact model. Its draws come
/// from the run's master seed.
#[pyclass(name = "ParameterError", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyParameterError(pub ParameterError);

#[pymethods]
impl PyParameterError {
    #[new]
    #[pyo3(signature = (*, mass_rel=None, com_abs_m=None, inertia_rel=None, armature_rel=None))]
    fn new(mass_rel: Option<f64>, com_abs_m: Option<f64>, inertia_rel: Option<f64>, armature_rel: Option<f64>) -> Self {
        let d = ParameterError::default();
        Self(ParameterError {
            mass_rel: mass_rel.unwrap_or(d.mass_rel),
            com_abs_m: com_abs_m.unwrap_or(d.com_abs_m),
            inertia_rel: inertia_rel.unwrap_or(d.inertia_rel),
            armature_rel: armature_rel.unwrap_or(d.armature_rel),
        })
    }
    /// No error.
    #[staticmethod]
    fn none() -> Self {
        Self(ParameterError::none())
    }
    /// Relative mass error bound.
    #[getter]
    fn mass_rel(&self) -> f64 {
        self.0.mass_rel
    }
    /// COM offset bound per axis, m.
    #[getter]
    fn com_abs_m(&self) -> f64 {
        self.0.com_abs_m
    }
    /// Relative inertia error bound.
    #[getter]
    fn inertia_rel(&self) -> f64 {
        self.0.inertia_rel
    }
    /// Relative armature error bound.
    #[getter]
    fn armature_rel(&self) -> f64 {
        self.0.armature_rel
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("mass_rel", self.mass_rel())?;
        d.set_item("com_abs_m", self.com_abs_m())?;
        d.set_item("inertia_rel", self.inertia_rel())?;
        d.set_item("armature_rel", self.armature_rel())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "ParameterError")
    }
}

/// The true plant (srex-sim `TruthConfig`): the default SREx exoskeleton with `subject`
/// strapped in (a Subject, or None for the exoskeleton alone; default Subject.A), the
/// `armature` J_m n² per joint (kg·m², a number or (7,); default the placeholder of
/// `SrexParams::default()`, 0.12 on joints 1–4 and 0.03 on 5–7; `RunConfig.srex()` sets the
/// sheet's `DriveConfig.srex_armature()`) and the parameter `error` of its links (default
/// ParameterError()). With a drive train the armature is the drive's motor side.
#[pyclass(name = "TruthConfig", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyTruthConfig(pub TruthConfig);

#[pymethods]
impl PyTruthConfig {
    #[new]
    #[pyo3(signature = (*, subject=Some(PySubject(srex_model::Subject::A)), armature=None, error=None))]
    fn new(subject: Option<PySubject>, armature: Option<&Bound<'_, PyAny>>, error: Option<PyParameterError>) -> PyResult<Self> {
        let d = SrexParams::default();
        let armature = opt_v7(armature, "armature", V7::from(d.armature))?;
        Ok(Self(TruthConfig {
            params: SrexParams { subject: subject.map(|s| s.0), armature: armature.into(), ..d },
            error: error.map_or_else(ParameterError::default, |e| e.0),
        }))
    }
    /// The subject strapped in, or None.
    #[getter]
    fn subject(&self) -> Option<PySubject> {
        self.0.subject().map(PySubject)
    }
    /// Armature J_m n² per joint, kg·m².
    #[getter]
    fn armature(&self) -> Vec<f64> {
        self.0.params.armature.to_vec()
    }
    /// The parameter error.
    #[getter]
    fn error(&self) -> PyParameterError {
        PyParameterError(self.0.error)
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("subject", self.subject())?;
        d.set_item("armature", self.armature())?;
        d.set_item("error", self.error())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "TruthConfig")
    }
}

/// Loop timing of the real-time controller (srex-sim `Timing`, sheet §1): the torque computed
/// from the sample at t_k takes effect `actuation_delay_samples` control periods later (an int,
/// 0 ..= 8; zero-order hold), and the plant's sample instants jitter by U(−jitter_s, jitter_s)
/// (s, in [0, sample_period_s / 4]), drawn from the run's master seed. Defaults:
/// `Timing::ideal()` (0, 0.0); `Timing.srex()` is one period of delay and ±10 µs.
#[pyclass(name = "Timing", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyTiming(pub Timing);

#[pymethods]
impl PyTiming {
    #[new]
    #[pyo3(signature = (*, actuation_delay_samples=None, jitter_s=None))]
    fn new(actuation_delay_samples: Option<&Bound<'_, PyAny>>, jitter_s: Option<f64>) -> PyResult<Self> {
        let d = Timing::ideal();
        Ok(Self(Timing {
            actuation_delay_samples: crate::ints::unsigned_or(actuation_delay_samples, "actuation_delay_samples", d.actuation_delay_samples)?,
            jitter_s: jitter_s.unwrap_or(d.jitter_s),
        }))
    }
    /// No delay, no jitter (the ideal profile).
    #[staticmethod]
    fn ideal() -> Self {
        Self(Timing::ideal())
    }
    /// The SREx's loop: one period of actuation delay, ±10 µs jitter (the srex profile).
    #[staticmethod]
    fn srex() -> Self {
        Self(Timing::srex())
    }
    /// Actuation delay, control periods.
    #[getter]
    fn actuation_delay_samples(&self) -> usize {
        self.0.actuation_delay_samples
    }
    /// Half-width of the sample-instant jitter, s.
    #[getter]
    fn jitter_s(&self) -> f64 {
        self.0.jitter_s
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("actuation_delay_samples", self.actuation_delay_samples())?;
        d.set_item("jitter_s", self.jitter_s())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "Timing")
    }
}

/// Everything one run needs besides the task (srex-sim `RunConfig`).
///
/// `RunConfig(subject=Subject.A, controller=None, seed=1)` is `RunConfig::paper`, the "ideal"
/// profile: rapier plant with 4 substeps, ±20 % parameter error, friction, disturbance and
/// encoder quantisation, sample_period_s = 1.25 ms, model-free nominal for MSTFLTDC/STSMC/TDC
/// and RNEA for CTC/PID, no drive train, the arm rigidly on the links, no delay.
/// `RunConfig.srex(...)` is the SREx as built (`docs/srex-as-built.md`): drive train, arm on
/// cuffs, motor encoder, one period of delay and ±10 µs jitter, 25 substeps, a 5° start
/// offset; `RunConfig.for_profile(name, ...)` takes a name of `PROFILES`. The read-only
/// `profile` is "ideal", "srex" or "custom" (the plant-side fields match neither).
/// Attributes (as in Rust): `controller`, `nominal`, `truth`, `plant`, `substeps`, `friction`,
/// `disturbance`, `sensor`, `drive` (DriveConfig or None), `human` (HumanConfig or None),
/// `timing`, `initial_offset_rad`, `tde_cutoff_hz`, `tde_delay_samples`, `tde_velocity`,
/// `deployment`, `sample_period_s`, `duration_s`, `seed`; every one is settable, and `replace(**changes)`
/// returns a modified copy. Values are checked when the run starts (or by `validate()`), with a
/// `ConfigError` naming the field. `recommended()` applies the library's recommended TDE
/// configuration for the plant, `with_tuned(family)` a published tuned setup of the `srex`
/// profile (`TUNED_FAMILIES`). Threads: a RunConfig is a value that may be shared;
/// `simulate` copies it when called, and an assignment is atomic (the value is converted
/// before the object is touched), so it never raises `ConcurrentUseError`.
///
/// >>> cfg = RunConfig(Subject.B, ControllerSpec.stsmc(), seed=3).replace(duration_s=0.5)
/// >>> cfg.controller.name, cfg.duration_s, cfg.sample_period_s, cfg.profile
/// ('STSMC', 0.5, 0.00125, 'ideal')
/// >>> s = RunConfig.srex(seed=3)
/// >>> s.profile, s.timing.actuation_delay_samples, s.drive is not None, s.substeps
/// ('srex', 1, True, 25)
/// >>> s.replace(timing=Timing.ideal()).profile
/// 'custom'
#[pyclass(name = "RunConfig", module = "mstfl", from_py_object, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyRunConfig(pub RunConfig);

#[pymethods]
impl PyRunConfig {
    #[new]
    #[pyo3(signature = (subject=None, controller=None, seed=1))]
    fn new(subject: Option<PySubject>, controller: Option<PyControllerSpec>, #[pyo3(from_py_with = crate::ints::seed)] seed: u64) -> Self {
        Self::paper(subject, controller, seed)
    }
    /// The reproduction's setting (same as the constructor).
    #[staticmethod]
    #[pyo3(signature = (subject=None, controller=None, seed=1))]
    fn paper(subject: Option<PySubject>, controller: Option<PyControllerSpec>, #[pyo3(from_py_with = crate::ints::seed)] seed: u64) -> Self {
        Self::for_profile_enum(Profile::Ideal, subject, controller, seed)
    }
    /// The srex profile (srex-sim `RunConfig::srex`): the plant-side fields of `paper` replaced
    /// by the SREx as built; controller-side fields (gains, nominal, tde_cutoff_hz,
    /// tde_delay_samples, tde_velocity) as in `paper`.
    #[staticmethod]
    #[pyo3(signature = (subject=None, controller=None, seed=1))]
    fn srex(subject: Option<PySubject>, controller: Option<PyControllerSpec>, #[pyo3(from_py_with = crate::ints::seed)] seed: u64) -> Self {
        Self::for_profile_enum(Profile::Srex, subject, controller, seed)
    }
    /// `paper` ("ideal") or `srex` ("srex") by name (case-insensitive); any other name raises
    /// `ConfigError` with field "profile".
    #[staticmethod]
    #[pyo3(signature = (profile, subject=None, controller=None, seed=1))]
    fn for_profile(py: Python<'_>, profile: &str, subject: Option<PySubject>, controller: Option<PyControllerSpec>, #[pyo3(from_py_with = crate::ints::seed)] seed: u64) -> PyResult<Self> {
        let names: Vec<&str> = Profile::ALL.iter().map(|p| p.name()).collect();
        let p = Profile::from_name(profile).ok_or_else(|| config_error(py, &ConfigError::new("profile", format!("must be one of {names:?} (got {profile:?})"))))?;
        Ok(Self::for_profile_enum(p, subject, controller, seed))
    }
    /// "ideal" or "srex" when every plant-side field equals that profile's, else "custom"
    /// (srex-sim `RunConfig::profile_name`; the physics engine does not change it).
    #[getter]
    fn profile(&self) -> &'static str {
        self.0.profile_name()
    }
    /// Checks every field (srex-sim `RunConfig::validate`); raises `ConfigError` naming the
    /// field, e.g. `sensor.velocity_noise_std`.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        self.0.validate().map_err(|e| config_error(py, &e))
    }
    /// A copy with the given attributes changed, e.g. `cfg.replace(duration_s=2.0, seed=4)`.
    #[pyo3(signature = (**changes))]
    fn replace(slf: &Bound<'_, Self>, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Py<Self>> {
        let py = slf.py();
        let copy = Bound::new(py, *slf.borrow())?;
        if let Some(ch) = changes {
            for (k, v) in ch.iter() {
                let name: String = k.extract()?;
                if !FIELDS.contains(&name.as_str()) {
                    return Err(pyo3::exceptions::PyTypeError::new_err(format!("RunConfig.replace: unknown attribute {name:?}; attributes are {FIELDS:?}")));
                }
                copy.setattr(name.as_str(), v)?;
            }
        }
        Ok(copy.unbind())
    }
    fn __copy__(&self) -> Self {
        *self
    }
    fn __repr__(&self) -> String {
        let c = &self.0;
        let subject = c.truth.subject().map_or("none".to_string(), |s| format!("({} m, {} kg)", s.height_m, s.mass_kg));
        format!("RunConfig(controller={}, subject={subject}, plant={}, profile={}, duration_s={:?}, seed={})", c.controller.name(), c.plant.name(), c.profile_name(), c.duration_s, c.seed)
    }

    /// Controller and gains.
    #[getter]
    fn get_controller(&self) -> PyControllerSpec {
        PyControllerSpec(self.0.controller)
    }
    #[setter]
    fn set_controller(&mut self, v: PyControllerSpec) {
        self.0.controller = v.0;
    }
    /// Nominal model of the controller.
    #[getter]
    fn get_nominal(&self) -> PyNominalSpec {
        PyNominalSpec(self.0.nominal)
    }
    #[setter]
    fn set_nominal(&mut self, v: PyNominalSpec) {
        self.0.nominal = v.0;
    }
    /// The true plant: subject and parameter error.
    #[getter]
    fn get_truth(&self) -> PyTruthConfig {
        PyTruthConfig(self.0.truth)
    }
    #[setter]
    fn set_truth(&mut self, v: PyTruthConfig) {
        self.0.truth = v.0;
    }
    /// Physics.
    #[getter]
    fn get_plant(&self) -> PyPlantKind {
        self.0.plant.into()
    }
    #[setter]
    fn set_plant(&mut self, v: PyPlantKind) {
        self.0.plant = v.into();
    }
    /// Physics substeps per control period (1 ..= 1000).
    #[getter]
    fn get_substeps(&self) -> usize {
        self.0.substeps
    }
    #[setter]
    fn set_substeps(&mut self, #[pyo3(from_py_with = crate::ints::substeps)] v: usize) {
        self.0.substeps = v;
    }
    /// Joint friction of the plant.
    #[getter]
    fn get_friction(&self) -> PyFriction {
        PyFriction(self.0.friction)
    }
    #[setter]
    fn set_friction(&mut self, v: PyFriction) {
        self.0.friction = v.0;
    }
    /// External disturbance of the plant.
    #[getter]
    fn get_disturbance(&self) -> PyDisturbanceConfig {
        PyDisturbanceConfig(self.0.disturbance)
    }
    #[setter]
    fn set_disturbance(&mut self, v: PyDisturbanceConfig) {
        self.0.disturbance = v.0;
    }
    /// Sensor model.
    #[getter]
    fn get_sensor(&self) -> PySensorConfig {
        PySensorConfig(self.0.sensor)
    }
    #[setter]
    fn set_sensor(&mut self, v: PySensorConfig) {
        self.0.sensor = v.0;
    }
    /// Drive train (DriveConfig), or None for a rigid ideal actuator (the ideal profile).
    #[getter]
    fn get_drive(&self) -> Option<PyDriveConfig> {
        self.0.drive.map(PyDriveConfig)
    }
    #[setter]
    fn set_drive(&mut self, v: Option<PyDriveConfig>) {
        self.0.drive = v.map(|d| d.0);
    }
    /// The subject's arm on cuffs (HumanConfig), or None for the arm rigidly on the links.
    #[getter]
    fn get_human(&self) -> Option<PyHumanConfig> {
        self.0.human.map(PyHumanConfig)
    }
    #[setter]
    fn set_human(&mut self, v: Option<PyHumanConfig>) {
        self.0.human = v.map(|h| h.0);
    }
    /// Loop timing: actuation delay and jitter.
    #[getter]
    fn get_timing(&self) -> PyTiming {
        PyTiming(self.0.timing)
    }
    #[setter]
    fn set_timing(&mut self, v: PyTiming) {
        self.0.timing = v.0;
    }
    /// Start offset from q_d(0) on every joint, rad, in [−0.5, 0.5] (ideal 0, srex 5°).
    #[getter]
    fn get_initial_offset_rad(&self) -> f64 {
        self.0.initial_offset_rad
    }
    #[setter]
    fn set_initial_offset_rad(&mut self, v: f64) {
        self.0.initial_offset_rad = v;
    }
    /// Low-pass cut-off on ĥ, Hz (0 = off; below the Nyquist frequency).
    #[getter]
    fn get_tde_cutoff_hz(&self) -> f64 {
        self.0.tde_cutoff_hz
    }
    #[setter]
    fn set_tde_cutoff_hz(&mut self, v: f64) {
        self.0.tde_cutoff_hz = v;
    }
    /// Actuation delay the controller's TDE compensates, control periods (an int >= 0; 0 =
    /// eq. 17 as printed, the default). A controller setting, independent of the plant's
    /// `timing.actuation_delay_samples`; its range is checked when the run starts.
    #[getter]
    fn get_tde_delay_samples(&self) -> usize {
        self.0.tde_delay_samples
    }
    #[setter]
    fn set_tde_delay_samples(&mut self, #[pyo3(from_py_with = crate::ints::tde_delay_samples)] v: usize) {
        self.0.tde_delay_samples = v;
    }
    /// Velocity estimator the TDE pairs its command with: "sampled" (a sampled q̇, eq. 17 as
    /// printed, the default) or "position_difference" (q̇ as the encoder's backward difference;
    /// the same names as `mstfl.Config(tde_velocity=...)`). Any other value raises `ConfigError` with field "tde_velocity".
    #[getter]
    fn get_tde_velocity(&self) -> &'static str {
        tde_velocity_name(self.0.tde_velocity)
    }
    #[setter]
    fn set_tde_velocity(&mut self, #[pyo3(from_py_with = tde_velocity_arg)] v: TdeVelocity) {
        self.0.tde_velocity = v;
    }
    /// A copy with the library's recommended TDE configuration for this plant applied
    /// (srex-sim `recommended_setup`): TDE aligned with the plant's actuation delay and
    /// velocity estimator (`tde_delay_samples`, `tde_velocity`), model-free M̄ with the
    /// smallest scale whose delayed TDE loop converges ten times faster than the outer loop,
    /// no ĥ low-pass; the controller's gains are kept. The recommendation follows the plant:
    /// apply it again after changing `timing`, `sensor` or `drive`. Raises `ConfigError`
    /// (field "nominal") when no scale keeps the loop stable.
    ///
    /// >>> r = RunConfig.srex().recommended()
    /// >>> r.tde_delay_samples, r.tde_velocity, r.nominal.kind, 0.0 < r.nominal.scale < 1.0
    /// (1, 'position_difference', 'model_free', True)
    fn recommended(&self, py: Python<'_>) -> PyResult<Self> {
        let setup = srex_sim::recommended_setup(&self.0).map_err(|e| config_error(py, &e))?;
        Ok(Self(setup.apply(self.0)))
    }
    /// A copy with the published tuned setup of `family` (one of `TUNED_FAMILIES`, e.g.
    /// "TDC", "STSMC RNEA", "MSTFLTDC tuned gains") applied: controller and gains, nominal,
    /// ĥ low-pass and TDE alignment (srex-report `as_built::tuned_setup`); the plant side is
    /// kept. These setups were tuned on the `srex` profile (subject A, 1× speed, the analytic
    /// plant) by the documented sweep in srex-report's `as_built` (the admissible point with
    /// the smallest RMS error within the torque, saturation and chattering budgets); on other
    /// plants they are a starting point, not a tuning. An unknown family raises `ValueError`
    /// listing the families.
    ///
    /// >>> t = RunConfig.srex().with_tuned("TDC")
    /// >>> t.controller.name, t.nominal.scale, t.tde_cutoff_hz, t.tde_delay_samples, t.tde_velocity
    /// ('TDC', 0.3, 100.0, 1, 'position_difference')
    fn with_tuned(&self, family: &str) -> PyResult<Self> {
        Ok(Self(super::as_built::tuned(family)?.apply(self.0)))
    }
    /// Build the controller as for a robot (default False): False runs the control law as
    /// published (`Config.law_only()`: no torque-rate limit, no supervision over time; the
    /// paper reproduction and the `srex` table); True the deployment configuration of the
    /// nominal model (srex-model `deployment_config`: torque-rate limit 1000 N·m/s from zero
    /// torque, qd_max 1.5× the joints' rated speed, the dt window at `sample_period_s`, 20
    /// events in a row latch, 0.35 rad following-error limit, gravity-holding safe torque),
    /// with this configuration's TDE settings.
    #[getter]
    fn get_deployment(&self) -> bool {
        self.0.deployment
    }
    #[setter]
    fn set_deployment(&mut self, v: bool) {
        self.0.deployment = v;
    }
    /// Control period t_s, s (default: the paper's 1.25 ms).
    #[getter]
    fn get_sample_period_s(&self) -> f64 {
        self.0.sample_period_s
    }
    #[setter]
    fn set_sample_period_s(&mut self, v: f64) {
        self.0.sample_period_s = v;
    }
    /// Run length, s; None = the task's duration.
    #[getter]
    fn get_duration_s(&self) -> Option<f64> {
        self.0.duration_s
    }
    #[setter]
    fn set_duration_s(&mut self, v: Option<f64>) {
        self.0.duration_s = v;
    }
    /// Master seed (parameter error, disturbance and noise derive from it).
    #[getter]
    fn get_seed(&self) -> u64 {
        self.0.seed
    }
    #[setter]
    fn set_seed(&mut self, #[pyo3(from_py_with = crate::ints::seed)] v: u64) {
        self.0.seed = v;
    }
}

/// The `tde_velocity` names of `RunConfig` (the CLI's `--tde-velocity`).
const TDE_VELOCITY_NAMES: [&str; 2] = ["sampled", "position_difference"];

/// `RunConfig.tde_velocity = v`: one of [`TDE_VELOCITY_NAMES`], else `ConfigError`. Read
/// before the setter borrows the config (as every setter's value), so no Python code runs
/// while it is borrowed and no other thread can find it borrowed.
fn tde_velocity_arg(v: &Bound<'_, PyAny>) -> PyResult<TdeVelocity> {
    let bad = || config_error(v.py(), &ConfigError::new("tde_velocity", format!("must be one of {TDE_VELOCITY_NAMES:?} (got {})", v.repr().map_or_else(|_| "?".into(), |r| r.to_string()))));
    match v.extract::<String>().map_err(|_| bad())?.as_str() {
        "sampled" => Ok(TdeVelocity::Sampled),
        "position_difference" => Ok(TdeVelocity::PositionDifference),
        _ => Err(bad()),
    }
}

fn tde_velocity_name(v: TdeVelocity) -> &'static str {
    match v {
        TdeVelocity::Sampled => TDE_VELOCITY_NAMES[0],
        TdeVelocity::PositionDifference => TDE_VELOCITY_NAMES[1],
    }
}

impl PyRunConfig {
    fn for_profile_enum(profile: Profile, subject: Option<PySubject>, controller: Option<PyControllerSpec>, seed: u64) -> Self {
        let spec = controller.map_or_else(ControllerSpec::mstfltdc_paper, |c| c.0);
        Self(RunConfig::for_profile(profile, subject.map_or(srex_model::Subject::A, |s| s.0), spec, seed))
    }
}

/// The attributes of `RunConfig`, in Rust's field order.
pub const FIELDS: [&str; 19] = [
    "controller",
    "nominal",
    "truth",
    "plant",
    "substeps",
    "friction",
    "disturbance",
    "sensor",
    "drive",
    "human",
    "timing",
    "initial_offset_rad",
    "tde_cutoff_hz",
    "tde_delay_samples",
    "tde_velocity",
    "deployment",
    "sample_period_s",
    "duration_s",
    "seed",
];
