//! The controller configuration for running a robot described by a [`Model`] (e.g. one
//! imported from a URDF): [`mstfl_core::Config::deployment`] with the model's joint limits.

use crate::Model;
use mstfl_core::{Config, GainError, Limits};
use nalgebra::SVector;

/// Factor between a joint's rated speed (the URDF `<limit velocity>`) and the controller's
/// velocity sanity bound `qd_max`, which is also the speed the jump check allows
/// ([`mstfl_core::Supervision`]): a measured speed 1.5× the rated one is a sensor fault, not motion.
pub const VELOCITY_SANITY_FACTOR: f64 = 1.5;

/// [`Config::deployment`] at control period `period_s` (s) with the model's torque limits
/// (`tau_max`, N·m: the URDF `<limit effort>`; every joint must have a finite one, else the
/// error names `tau_max` and the joint) and velocity bound `qd_max = 1.5 · <limit velocity>`
/// (rad/s; [`VELOCITY_SANITY_FACTOR`]) where the model has a finite velocity limit (the
/// default 100 rad/s where it does not). Everything else is the deployment default: torque
/// rate ≤ 1000 N·m/s from zero, the `dt` window `[0.5, 2]·period_s`, 20 events in a row
/// latch, a 0.35 rad following-error limit, gravity-holding safe torque.
pub fn deployment_config<const N: usize>(model: &Model<f64, N>, period_s: f64) -> Result<Config<f64, N>, GainError> {
    let lim = model.limits();
    // An unlimited joint carries `f64::MAX` ([`crate::JointLimits::unlimited`]): no effort.
    if let Some(j) = (0..N).find(|&i| !(lim[i].tau_max < f64::MAX)) {
        return Err(GainError { parameter: "tau_max", joint: Some(j as u8), reason: "the model has no finite torque limit (URDF <limit effort>) for this joint" });
    }
    let tau_max = SVector::<f64, N>::from_fn(|i, _| lim[i].tau_max);
    let mut config = Config::deployment(period_s, tau_max)?;
    let default_qd = Limits::<f64, N>::default().qd_max;
    config.limits.qd_max = SVector::from_fn(|i, _| {
        let v = lim[i].qd_max * VELOCITY_SANITY_FACTOR;
        if v.is_finite() && v > 0.0 && v < f64::MAX { v } else { default_qd[i] }
    });
    config.validate_deployment()?;
    Ok(config)
}
