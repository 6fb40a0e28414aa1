//! The subject's arm on cuffs (srex-sim `human.rs`): `HumanConfig` with its optional `Tremor`
//! and `Spasticity`, frozen values like the other configuration classes (keyword
//! constructors, getters, `as_dict`, `replace`). Per-joint fields take a number or a (7,)
//! array-like and read back as lists of 7. Every value is checked by srex-sim's
//! `RunConfig::validate`, which names the field by its path (`human.cuff_stiffness[2]`,
//! `human.tremor.freq_hz`, `human.spasticity.delay_s`).

use super::config::{opt_v7, replace_via_init, repr_via_dict, v7_list};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srex_sim::{HumanConfig, Spasticity, Tremor};

/// Tremor torques at the arm's joints (srex-sim `Tremor`, sheet §5.3):
/// `τ_i = A_i (1 + m sin(2π f_m t + ψ)) sin(2π f t + φ_i)`, phases drawn from the run's seed.
/// `freq_hz` f (Hz), `amplitude` A per joint (N·m, a number or (7,)), `modulation_depth` m in
/// [0, 1], `modulation_hz` f_m (Hz). Defaults: `Tremor::pathological()`, also
/// `Tremor.pathological()` (6 Hz, up to 0.5 N·m at the elbow); `Tremor.physiological()` is 8 Hz,
/// 0.003 N·m at the wrist.
#[pyclass(name = "Tremor", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyTremor(pub Tremor<7>);

#[pymethods]
impl PyTremor {
    #[new]
    #[pyo3(signature = (*, freq_hz=None, amplitude=None, modulation_depth=None, modulation_hz=None))]
    fn new(freq_hz: Option<f64>, amplitude: Option<&Bound<'_, PyAny>>, modulation_depth: Option<f64>, modulation_hz: Option<f64>) -> PyResult<Self> {
        let d = Tremor::pathological();
        Ok(Self(Tremor {
            freq_hz: freq_hz.unwrap_or(d.freq_hz),
            amplitude: opt_v7(amplitude, "amplitude", d.amplitude)?,
            modulation_depth: modulation_depth.unwrap_or(d.modulation_depth),
            modulation_hz: modulation_hz.unwrap_or(d.modulation_hz),
        }))
    }
    /// The sheet's pathological tremor (essential / parkinsonian class).
    #[staticmethod]
    fn pathological() -> Self {
        Self(Tremor::pathological())
    }
    /// The sheet's physiological tremor.
    #[staticmethod]
    fn physiological() -> Self {
        Self(Tremor::physiological())
    }
    /// Frequency, Hz.
    #[getter]
    fn freq_hz(&self) -> f64 {
        self.0.freq_hz
    }
    /// Amplitude, N·m per joint.
    #[getter]
    fn amplitude(&self) -> Vec<f64> {
        v7_list(&self.0.amplitude)
    }
    /// Amplitude modulation depth in [0, 1].
    #[getter]
    fn modulation_depth(&self) -> f64 {
        self.0.modulation_depth
    }
    /// Modulation frequency, Hz.
    #[getter]
    fn modulation_hz(&self) -> f64 {
        self.0.modulation_hz
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("freq_hz", self.freq_hz())?;
        d.set_item("amplitude", self.amplitude())?;
        d.set_item("modulation_depth", self.modulation_depth())?;
        d.set_item("modulation_hz", self.modulation_hz())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "Tremor")
    }
}

/// A velocity-dependent stretch reflex on one joint (srex-sim `Spasticity`, sheet §5.4):
/// `joint` (int, 0-based), `stretch_sign` σ (1 or −1: −1 when a negative joint velocity
/// stretches the muscle), `delay_s` reflex delay (s), `threshold_rad_s` ω_th (rad/s), `gain`
/// K_r (N·m per rad/s), `activation_s` τ_a (s), `torque_max` τ_max (N·m). Defaults:
/// `Spasticity::elbow()`, also `Spasticity.elbow()` (joint 3, 40 ms, 30 °/s, 5 N·m).
#[pyclass(name = "Spasticity", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySpasticity(pub Spasticity);

#[pymethods]
impl PySpasticity {
    #[new]
    #[pyo3(signature = (*, joint=None, stretch_sign=None, delay_s=None, threshold_rad_s=None, gain=None, activation_s=None, torque_max=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        joint: Option<&Bound<'_, PyAny>>,
        stretch_sign: Option<f64>,
        delay_s: Option<f64>,
        threshold_rad_s: Option<f64>,
        gain: Option<f64>,
        activation_s: Option<f64>,
        torque_max: Option<f64>,
    ) -> PyResult<Self> {
        let d = Spasticity::elbow();
        Ok(Self(Spasticity {
            joint: crate::ints::unsigned_or(joint, "joint", d.joint)?,
            stretch_sign: stretch_sign.unwrap_or(d.stretch_sign),
            delay_s: delay_s.unwrap_or(d.delay_s),
            threshold_rad_s: threshold_rad_s.unwrap_or(d.threshold_rad_s),
            gain: gain.unwrap_or(d.gain),
            activation_s: activation_s.unwrap_or(d.activation_s),
            torque_max: torque_max.unwrap_or(d.torque_max),
        }))
    }
    /// The sheet's elbow catch.
    #[staticmethod]
    fn elbow() -> Self {
        Self(Spasticity::elbow())
    }
    /// Joint index (0-based).
    #[getter]
    fn joint(&self) -> usize {
        self.0.joint
    }
    /// Direction of stretch σ (1 or −1).
    #[getter]
    fn stretch_sign(&self) -> f64 {
        self.0.stretch_sign
    }
    /// Reflex delay, s.
    #[getter]
    fn delay_s(&self) -> f64 {
        self.0.delay_s
    }
    /// Velocity threshold, rad/s.
    #[getter]
    fn threshold_rad_s(&self) -> f64 {
        self.0.threshold_rad_s
    }
    /// Reflex gain, N·m per rad/s.
    #[getter]
    fn gain(&self) -> f64 {
        self.0.gain
    }
    /// Activation time constant, s.
    #[getter]
    fn activation_s(&self) -> f64 {
        self.0.activation_s
    }
    /// Saturation torque, N·m.
    #[getter]
    fn torque_max(&self) -> f64 {
        self.0.torque_max
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("joint", self.joint())?;
        d.set_item("stretch_sign", self.stretch_sign())?;
        d.set_item("delay_s", self.delay_s())?;
        d.set_item("threshold_rad_s", self.threshold_rad_s())?;
        d.set_item("gain", self.gain())?;
        d.set_item("activation_s", self.activation_s())?;
        d.set_item("torque_max", self.torque_max())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "Spasticity")
    }
}

/// The subject's arm as its own chain on cuffs (srex-sim `HumanConfig`, sheet §5): per joint
/// (a number or (7,)) `cuff_stiffness` K_c (N·m/rad), `passive_stiffness` K_p (N·m/rad),
/// `passive_damping` C_p (N·m·s/rad); `cuff_damping_ratio` ζ_c; `tremor` (Tremor or None) and
/// `spasticity` (Spasticity or None), both off by default. Defaults: `HumanConfig::srex()`,
/// also `HumanConfig.srex()` (the healthy, relaxed subject of the paper's experiments). Needs
/// a subject in `RunConfig.truth`.
///
/// >>> h = HumanConfig.srex().replace(tremor=Tremor.pathological(), spasticity=Spasticity.elbow())
/// >>> h.cuff_stiffness[2], h.tremor.freq_hz, h.spasticity.joint
/// (2.0, 6.0, 3)
#[pyclass(name = "HumanConfig", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyHumanConfig(pub HumanConfig<7>);

#[pymethods]
impl PyHumanConfig {
    #[new]
    #[pyo3(signature = (*, cuff_stiffness=None, cuff_damping_ratio=None, passive_stiffness=None, passive_damping=None, tremor=None, spasticity=None))]
    fn new(
        cuff_stiffness: Option<&Bound<'_, PyAny>>,
        cuff_damping_ratio: Option<f64>,
        passive_stiffness: Option<&Bound<'_, PyAny>>,
        passive_damping: Option<&Bound<'_, PyAny>>,
        tremor: Option<PyTremor>,
        spasticity: Option<PySpasticity>,
    ) -> PyResult<Self> {
        let d = HumanConfig::srex();
        Ok(Self(HumanConfig {
            cuff_stiffness: opt_v7(cuff_stiffness, "cuff_stiffness", d.cuff_stiffness)?,
            cuff_damping_ratio: cuff_damping_ratio.unwrap_or(d.cuff_damping_ratio),
            passive_stiffness: opt_v7(passive_stiffness, "passive_stiffness", d.passive_stiffness)?,
            passive_damping: opt_v7(passive_damping, "passive_damping", d.passive_damping)?,
            tremor: tremor.map(|t| t.0),
            spasticity: spasticity.map(|s| s.0),
        }))
    }
    /// The sheet's healthy, relaxed subject: cuffs and passive joints, no tremor, no spasticity.
    #[staticmethod]
    fn srex() -> Self {
        Self(HumanConfig::srex())
    }
    /// Cuff stiffness K_c, N·m/rad per joint.
    #[getter]
    fn cuff_stiffness(&self) -> Vec<f64> {
        v7_list(&self.0.cuff_stiffness)
    }
    /// Cuff damping ratio ζ_c.
    #[getter]
    fn cuff_damping_ratio(&self) -> f64 {
        self.0.cuff_damping_ratio
    }
    /// Passive joint stiffness K_p, N·m/rad per joint.
    #[getter]
    fn passive_stiffness(&self) -> Vec<f64> {
        v7_list(&self.0.passive_stiffness)
    }
    /// Passive joint damping C_p, N·m·s/rad per joint.
    #[getter]
    fn passive_damping(&self) -> Vec<f64> {
        v7_list(&self.0.passive_damping)
    }
    /// Tremor, or None.
    #[getter]
    fn tremor(&self) -> Option<PyTremor> {
        self.0.tremor.map(PyTremor)
    }
    /// Spastic catch, or None.
    #[getter]
    fn spasticity(&self) -> Option<PySpasticity> {
        self.0.spasticity.map(PySpasticity)
    }
    /// The fields as a dict (the constructor's keywords; `tremor` and `spasticity` as their
    /// classes or None).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("cuff_stiffness", self.cuff_stiffness())?;
        d.set_item("cuff_damping_ratio", self.cuff_damping_ratio())?;
        d.set_item("passive_stiffness", self.passive_stiffness())?;
        d.set_item("passive_damping", self.passive_damping())?;
        d.set_item("tremor", self.tremor())?;
        d.set_item("spasticity", self.spasticity())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "HumanConfig")
    }
}
