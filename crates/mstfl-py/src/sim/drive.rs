//! The drive train (srex-sim `drive.rs`): `DriveConfig` with its nested `Stiffness` and
//! `StribeckFriction`, frozen values like the other configuration classes (keyword
//! constructors whose defaults are `DriveConfig::srex()`'s, getters, `as_dict`, `replace`).
//! Per-joint fields take a number or a (7,) array-like and read back as lists of 7. Every
//! value is checked by srex-sim's `RunConfig::validate`, which names the field by its path
//! (`drive.stiffness.k1[3]`, `drive.friction.coulomb[5]`, `drive.voltage_max_v`).

use super::config::{opt_v7, replace_via_init, repr_via_dict, v7_list};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srex_sim::{DriveConfig, Stiffness, StribeckFriction};

fn srex_stiffness() -> Stiffness<7> {
    DriveConfig::srex().stiffness
}

fn srex_friction() -> StribeckFriction<7> {
    DriveConfig::srex().friction
}

/// Harmonic-drive torsional stiffness, piecewise linear in the transmitted torque (srex-sim
/// `Stiffness`, sheet §3.2): `k1`, `k2`, `k3` N·m/rad below `t1`, between `t1` and `t2`, above
/// `t2` (N·m, `t2 >= t1`); all per joint. Defaults: `DriveConfig::srex()`'s (CSF-17-100 on
/// joints 1–4, CSF-14-100 on 5–7).
#[pyclass(name = "Stiffness", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyStiffness(pub Stiffness<7>);

#[pymethods]
impl PyStiffness {
    #[new]
    #[pyo3(signature = (*, k1=None, k2=None, k3=None, t1=None, t2=None))]
    fn new(k1: Option<&Bound<'_, PyAny>>, k2: Option<&Bound<'_, PyAny>>, k3: Option<&Bound<'_, PyAny>>, t1: Option<&Bound<'_, PyAny>>, t2: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let d = srex_stiffness();
        Ok(Self(Stiffness { k1: opt_v7(k1, "k1", d.k1)?, k2: opt_v7(k2, "k2", d.k2)?, k3: opt_v7(k3, "k3", d.k3)?, t1: opt_v7(t1, "t1", d.t1)?, t2: opt_v7(t2, "t2", d.t2)? }))
    }
    /// K1, N·m/rad per joint.
    #[getter]
    fn k1(&self) -> Vec<f64> {
        v7_list(&self.0.k1)
    }
    /// K2, N·m/rad per joint.
    #[getter]
    fn k2(&self) -> Vec<f64> {
        v7_list(&self.0.k2)
    }
    /// K3, N·m/rad per joint.
    #[getter]
    fn k3(&self) -> Vec<f64> {
        v7_list(&self.0.k3)
    }
    /// First breakpoint T1, N·m per joint.
    #[getter]
    fn t1(&self) -> Vec<f64> {
        v7_list(&self.0.t1)
    }
    /// Second breakpoint T2, N·m per joint.
    #[getter]
    fn t2(&self) -> Vec<f64> {
        v7_list(&self.0.t2)
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("k1", self.k1())?;
        d.set_item("k2", self.k2())?;
        d.set_item("k3", self.k3())?;
        d.set_item("t1", self.t1())?;
        d.set_item("t2", self.t2())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "Stiffness")
    }
}

/// Stribeck friction with stiction on the motor side, joint-referred (srex-sim
/// `StribeckFriction`, sheet §3.4): level `F(ω) = F_c + (F_s − F_c) exp(−(ω/v_s)²)` plus viscous
/// `b ω`. `breakaway` F_s and `coulomb` F_c (N·m, `F_c <= F_s`), `viscous` b (N·m·s/rad): per
/// joint; `stribeck_velocity` v_s (rad/s). Defaults: `DriveConfig::srex()`'s.
#[pyclass(name = "StribeckFriction", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyStribeckFriction(pub StribeckFriction<7>);

#[pymethods]
impl PyStribeckFriction {
    #[new]
    #[pyo3(signature = (*, breakaway=None, coulomb=None, stribeck_velocity=None, viscous=None))]
    fn new(breakaway: Option<&Bound<'_, PyAny>>, coulomb: Option<&Bound<'_, PyAny>>, stribeck_velocity: Option<f64>, viscous: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let d = srex_friction();
        Ok(Self(StribeckFriction {
            breakaway: opt_v7(breakaway, "breakaway", d.breakaway)?,
            coulomb: opt_v7(coulomb, "coulomb", d.coulomb)?,
            stribeck_velocity: stribeck_velocity.unwrap_or(d.stribeck_velocity),
            viscous: opt_v7(viscous, "viscous", d.viscous)?,
        }))
    }
    /// Breakaway (static) level F_s, N·m per joint.
    #[getter]
    fn breakaway(&self) -> Vec<f64> {
        v7_list(&self.0.breakaway)
    }
    /// Coulomb (kinetic) level F_c, N·m per joint.
    #[getter]
    fn coulomb(&self) -> Vec<f64> {
        v7_list(&self.0.coulomb)
    }
    /// Stribeck velocity v_s, rad/s (joint side).
    #[getter]
    fn stribeck_velocity(&self) -> f64 {
        self.0.stribeck_velocity
    }
    /// Viscous coefficient b, N·m·s/rad per joint.
    #[getter]
    fn viscous(&self) -> Vec<f64> {
        v7_list(&self.0.viscous)
    }
    /// The fields as a dict (the constructor's keywords).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("breakaway", self.breakaway())?;
        d.set_item("coulomb", self.coulomb())?;
        d.set_item("stribeck_velocity", self.stribeck_velocity())?;
        d.set_item("viscous", self.viscous())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "StribeckFriction")
    }
}

/// The drive train of every joint (srex-sim `DriveConfig`, `docs/srex-as-built.md` §2–§4):
/// current loop, brushless motor with ripple and cogging, harmonic drive with piecewise
/// stiffness, lost motion and structural damping, Stribeck friction, motor-side encoder. Every
/// quantity is joint-referred unless its name says `motor`. Per joint (a number or (7,)):
/// `gear_ratio` N, `torque_constant` k_t,nom N·m/A, `back_emf_constant` k_e V·s/rad,
/// `resistance_ohm` Ω, `current_peak_a` A, `cogging_motor_nm` N·m at the motor shaft. Scalars:
/// `torque_constant_error` (relative, unit-to-unit, drawn from the run's seed),
/// `current_lag_s` s, `voltage_max_v` V, `ripple` (fraction), `ripple_per_motor_rev` (cycles),
/// `lost_motion_rad` rad (band width), `damping_ratio` ζ. Nested: `stiffness` (Stiffness),
/// `friction` (StribeckFriction). `encoder_on_motor` (bool): the encoder reads the motor side.
/// Defaults: `DriveConfig::srex()`, also `DriveConfig.srex()`. The motor-side inertia is the
/// true model's armature (`TruthConfig.armature`; `DriveConfig.srex_armature()` is the sheet's).
///
/// >>> d = DriveConfig.srex()
/// >>> d.gear_ratio[0], d.stiffness.k1[3], d.friction.stribeck_velocity
/// (100.0, 10000.0, 0.01)
/// >>> d.replace(stiffness=d.stiffness.replace(k1=2e4)).stiffness.k1 == [2e4] * 7
/// True
#[pyclass(name = "DriveConfig", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyDriveConfig(pub DriveConfig<7>);

#[pymethods]
impl PyDriveConfig {
    #[new]
    #[pyo3(signature = (
        *, gear_ratio=None, torque_constant=None, torque_constant_error=None, back_emf_constant=None, resistance_ohm=None, current_lag_s=None,
        current_peak_a=None, voltage_max_v=None, ripple=None, ripple_per_motor_rev=None, cogging_motor_nm=None, stiffness=None, lost_motion_rad=None,
        damping_ratio=None, friction=None, encoder_on_motor=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        gear_ratio: Option<&Bound<'_, PyAny>>,
        torque_constant: Option<&Bound<'_, PyAny>>,
        torque_constant_error: Option<f64>,
        back_emf_constant: Option<&Bound<'_, PyAny>>,
        resistance_ohm: Option<&Bound<'_, PyAny>>,
        current_lag_s: Option<f64>,
        current_peak_a: Option<&Bound<'_, PyAny>>,
        voltage_max_v: Option<f64>,
        ripple: Option<f64>,
        ripple_per_motor_rev: Option<f64>,
        cogging_motor_nm: Option<&Bound<'_, PyAny>>,
        stiffness: Option<PyStiffness>,
        lost_motion_rad: Option<f64>,
        damping_ratio: Option<f64>,
        friction: Option<PyStribeckFriction>,
        encoder_on_motor: Option<bool>,
    ) -> PyResult<Self> {
        let d = DriveConfig::srex();
        Ok(Self(DriveConfig {
            gear_ratio: opt_v7(gear_ratio, "gear_ratio", d.gear_ratio)?,
            torque_constant: opt_v7(torque_constant, "torque_constant", d.torque_constant)?,
            torque_constant_error: torque_constant_error.unwrap_or(d.torque_constant_error),
            back_emf_constant: opt_v7(back_emf_constant, "back_emf_constant", d.back_emf_constant)?,
            resistance_ohm: opt_v7(resistance_ohm, "resistance_ohm", d.resistance_ohm)?,
            current_lag_s: current_lag_s.unwrap_or(d.current_lag_s),
            current_peak_a: opt_v7(current_peak_a, "current_peak_a", d.current_peak_a)?,
            voltage_max_v: voltage_max_v.unwrap_or(d.voltage_max_v),
            ripple: ripple.unwrap_or(d.ripple),
            ripple_per_motor_rev: ripple_per_motor_rev.unwrap_or(d.ripple_per_motor_rev),
            cogging_motor_nm: opt_v7(cogging_motor_nm, "cogging_motor_nm", d.cogging_motor_nm)?,
            stiffness: stiffness.map_or(d.stiffness, |s| s.0),
            lost_motion_rad: lost_motion_rad.unwrap_or(d.lost_motion_rad),
            damping_ratio: damping_ratio.unwrap_or(d.damping_ratio),
            friction: friction.map_or(d.friction, |f| f.0),
            encoder_on_motor: encoder_on_motor.unwrap_or(d.encoder_on_motor),
        }))
    }
    /// The SREx as built (sheet §7): joints 1–4 EC 45 flat 70 W + CSF-17-100, joints 5–7
    /// EC 45 flat 30 W + CSF-14-100, ESCON 50/5-class amplifier at 24 V.
    #[staticmethod]
    fn srex() -> Self {
        Self(DriveConfig::srex())
    }
    /// The sheet's armature (J_m + J_wg) N² per joint (§3.5), kg·m²: 0.260 (1–4), 0.126 (5–7).
    #[staticmethod]
    fn srex_armature() -> Vec<f64> {
        DriveConfig::srex_armature().to_vec()
    }
    /// Gear ratio N per joint.
    #[getter]
    fn gear_ratio(&self) -> Vec<f64> {
        v7_list(&self.0.gear_ratio)
    }
    /// Nominal torque constant k_t,nom, N·m/A per joint (motor side).
    #[getter]
    fn torque_constant(&self) -> Vec<f64> {
        v7_list(&self.0.torque_constant)
    }
    /// Relative unit-to-unit torque-constant error bound.
    #[getter]
    fn torque_constant_error(&self) -> f64 {
        self.0.torque_constant_error
    }
    /// Back-EMF constant k_e, V·s/rad per joint (motor side).
    #[getter]
    fn back_emf_constant(&self) -> Vec<f64> {
        v7_list(&self.0.back_emf_constant)
    }
    /// Terminal resistance, Ω per joint.
    #[getter]
    fn resistance_ohm(&self) -> Vec<f64> {
        v7_list(&self.0.resistance_ohm)
    }
    /// Time constant of the closed current loop, s.
    #[getter]
    fn current_lag_s(&self) -> f64 {
        self.0.current_lag_s
    }
    /// Amplifier peak current, A per joint.
    #[getter]
    fn current_peak_a(&self) -> Vec<f64> {
        v7_list(&self.0.current_peak_a)
    }
    /// Largest output voltage, V.
    #[getter]
    fn voltage_max_v(&self) -> f64 {
        self.0.voltage_max_v
    }
    /// Commutation torque ripple (fraction of the motor torque).
    #[getter]
    fn ripple(&self) -> f64 {
        self.0.ripple
    }
    /// Ripple and cogging cycles per motor revolution.
    #[getter]
    fn ripple_per_motor_rev(&self) -> f64 {
        self.0.ripple_per_motor_rev
    }
    /// Cogging amplitude at the motor shaft, N·m per joint.
    #[getter]
    fn cogging_motor_nm(&self) -> Vec<f64> {
        v7_list(&self.0.cogging_motor_nm)
    }
    /// Torsional stiffness of the gear.
    #[getter]
    fn stiffness(&self) -> PyStiffness {
        PyStiffness(self.0.stiffness)
    }
    /// Total width of the lost-motion band, rad.
    #[getter]
    fn lost_motion_rad(&self) -> f64 {
        self.0.lost_motion_rad
    }
    /// Structural damping ratio ζ of the gear's torsional mode.
    #[getter]
    fn damping_ratio(&self) -> f64 {
        self.0.damping_ratio
    }
    /// Gear and motor friction (joint-referred, motor side).
    #[getter]
    fn friction(&self) -> PyStribeckFriction {
        PyStribeckFriction(self.0.friction)
    }
    /// Whether the encoder is on the motor shaft (else on the link).
    #[getter]
    fn encoder_on_motor(&self) -> bool {
        self.0.encoder_on_motor
    }
    /// The fields as a dict (the constructor's keywords; `stiffness` and `friction` as their
    /// classes).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("gear_ratio", self.gear_ratio())?;
        d.set_item("torque_constant", self.torque_constant())?;
        d.set_item("torque_constant_error", self.torque_constant_error())?;
        d.set_item("back_emf_constant", self.back_emf_constant())?;
        d.set_item("resistance_ohm", self.resistance_ohm())?;
        d.set_item("current_lag_s", self.current_lag_s())?;
        d.set_item("current_peak_a", self.current_peak_a())?;
        d.set_item("voltage_max_v", self.voltage_max_v())?;
        d.set_item("ripple", self.ripple())?;
        d.set_item("ripple_per_motor_rev", self.ripple_per_motor_rev())?;
        d.set_item("cogging_motor_nm", self.cogging_motor_nm())?;
        d.set_item("stiffness", self.stiffness())?;
        d.set_item("lost_motion_rad", self.lost_motion_rad())?;
        d.set_item("damping_ratio", self.damping_ratio())?;
        d.set_item("friction", self.friction())?;
        d.set_item("encoder_on_motor", self.encoder_on_motor())?;
        Ok(d)
    }
    /// A copy with the given fields changed.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(slf: &Bound<'py, Self>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        replace_via_init(slf.as_any(), changes)
    }
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_via_dict(slf.as_any(), "DriveConfig")
    }
}
