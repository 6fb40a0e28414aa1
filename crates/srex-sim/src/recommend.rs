//! The library's recommended controller configuration for a plant: the model-free `M̄` scale
//! from the time-delay-estimation stability condition on the inertia the estimator actually
//! sees, and the `ĥ` low-pass.
//!
//! TDE closes a loop at the sample rate through the measured acceleration. What inertia that
//! loop sees depends on where the encoder is: on the link of a rigid drive it is the joint-space
//! inertia `M(q)` (sampled over the task's workspace); on the motor shaft of a compliant drive
//! ([`crate::DriveConfig::encoder_on_motor`]) the torque first accelerates the motor side alone,
//! so above the gear's torsional mode (tens to hundreds of Hz, below the 400 Hz Nyquist rate
//! of the SREx loop) the loop sees the armature `J = (J_m + J_wg) N²` and below it `J + M_link`.
//! The condition must hold on both, so both are observed.

use crate::config::{ControllerSetup, NominalSpec, RunConfig};
use crate::error::ConfigError;
use mstfl_core::TdeCondition;
use nalgebra::{SMatrix, SVector};
use srex_model::{Workspace, crba, model_free_m_bar, srex_home};

type V7 = SVector<f64, 7>;

/// The extreme eigenvalues `(μ_min, μ_max)` of `M_eff⁻¹ M̄` for `M̄ = diag M₀(q_home)` (scale 1)
/// over the inertias the TDE loop of `cfg` sees (see the module docs): `M(q)` of the true
/// exoskeleton at the home pose and ±0.3 rad around it on every joint (3⁷ would be too many:
/// the 15 one-joint-at-a-time poses and the two all-joint corners), and, with a motor-side
/// encoder, `diag J`.
pub fn tde_mu_range(cfg: &RunConfig) -> (TdeCondition<f64, 7>, V7) {
    let nominal = cfg.truth.nominal();
    let m_bar = model_free_m_bar(&nominal, &srex_home(), 1.0);
    let mut cond = TdeCondition::new(m_bar);
    let truth = cfg.truth.true_model(cfg.seeds().parameter_error);
    let mut ws = Workspace::new();
    let home = srex_home();
    let mut poses = vec![home, home + V7::repeat(0.3), home - V7::repeat(0.3)];
    for i in 0..7 {
        for d in [-0.3, 0.3] {
            let mut q = home;
            q[i] += d;
            poses.push(q);
        }
    }
    for q in &poses {
        cond.observe(&crba(&truth, &mut ws, q));
    }
    if let Some(d) = &cfg.drive {
        if d.encoder_on_motor {
            cond.observe(&SMatrix::<f64, 7, 7>::from_diagonal(truth.armature()));
        }
    }
    (cond, m_bar)
}

/// MSTFLTDC's recommended configuration on the plant of `cfg` (gains: `cfg.controller`'s):
/// model-free `M̄` with the scale that minimises the TDE loop's worst spectral radius over
/// [`tde_mu_range`], and no `ĥ` low-pass.
pub fn recommended_setup(cfg: &RunConfig) -> Result<ControllerSetup, ConfigError> {
    let (cond, _) = tde_mu_range(cfg);
    let Some((scale, _radius)) = cond.best_scale() else {
        return Err(ConfigError::new("nominal", "no mass matrix of the plant could be observed for the TDE condition"));
    };
    Ok(ControllerSetup { controller: cfg.controller, nominal: NominalSpec::ModelFree { scale }, tde_cutoff_hz: 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ControllerSpec;
    use srex_model::Subject;

    #[test]
    fn print_mu() {
        for cfg in [RunConfig::paper(Subject::A, ControllerSpec::mstfltdc_paper(), 1), RunConfig::srex(Subject::A, ControllerSpec::mstfltdc_paper(), 1)] {
            let (c, m) = tde_mu_range(&cfg);
            eprintln!("{} m_bar {:?} mu {:?} best {:?}", cfg.profile_name(), m.as_slice(), c.mu_range(), c.best_scale());
        }
    }
}
