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

use crate::config::{ControllerSetup, ControllerSpec, NominalSpec, RunConfig};
use crate::error::ConfigError;
use crate::VelocitySource;
use mstfl_core::{TdeCondition, TdeLoop, TdeVelocity};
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

/// The TDE loop the recommendation designs for on the plant of `cfg`: the plant's actuation
/// delay, the velocity estimator of its sensor (a backward difference of the encoder, or a
/// sampled velocity), TDE aligned with both.
pub fn recommended_tde_loop(cfg: &RunConfig) -> TdeLoop<f64> {
    let velocity = match cfg.sensor.velocity {
        VelocitySource::BackwardDifference => TdeVelocity::PositionDifference,
        VelocitySource::True => TdeVelocity::Sampled,
    };
    TdeLoop::with_velocity(cfg.timing.actuation_delay_samples, true, velocity)
}

/// Time-scale separation the recommendation asks of the TDE loop: it must converge this many
/// times faster than the outer loop (the sliding surface `ė = −ρ e`, or the PD's `ω`).
pub const TDE_SEPARATION: f64 = 10.0;

/// The outer loop's rate of `controller`, 1/s: the largest surface slope `ρ` (MSTFLTDC,
/// STSMC), the PD's natural frequency `√K_p` (TDC, CTC), `K_p/K_d` for PID.
pub fn outer_loop_rate(controller: &ControllerSpec) -> f64 {
    let max = |v: &V7| v.iter().copied().fold(0.0, f64::max);
    match controller {
        ControllerSpec::Mstfltdc(g) => max(g.rho()),
        ControllerSpec::Stsmc(g) => max(g.rho()),
        ControllerSpec::Tdc(g) | ControllerSpec::Ctc(g) => max(g.kp()).sqrt(),
        ControllerSpec::Pid(g) => max(&g.kp().component_div(g.kd())),
    }
}

/// The library's recommended configuration of a TDE controller on the plant of `cfg` (gains:
/// `cfg.controller`'s, e.g. Table 1's for MSTFLTDC):
///
/// - TDE aligned with the plant's actuation delay and velocity estimator
///   ([`recommended_tde_loop`]: the command whose torque produced the measured
///   acceleration);
/// - model-free `M̄ = k diag M₀(q_home)` with the **smallest** scale `k` whose delayed TDE loop
///   (worst spectral radius `r(k)` over the `μ` range of [`tde_mu_range`], mstfl-core's
///   `TdeCheckInput::worst_radius`) converges [`TDE_SEPARATION`] times faster than the outer
///   loop: `r(k) ≤ exp(−TDE_SEPARATION · ω_o · t_s)`, `ω_o` = [`outer_loop_rate`]. A smaller
///   `M̄` multiplies the noise of the acceleration estimate (quantised velocity ÷ `t_s`) by
///   less, a larger one converges faster; past the separation the outer loop no longer sees
///   the difference. If no scale reaches the target, the scale of the smallest radius
///   (`TdeCheckInput::recommended_scale`);
/// - no `ĥ` low-pass (it adds lag inside the TDE loop, DESIGN.md §3).
///
/// **Limitation.** The rule weighs the TDE loop's stability and speed, not the sensor's noise:
/// the quantised encoder's acceleration estimate (÷ `t_s²`) reaches the torque through `M̄`
/// unfiltered. On the `srex` profile the result (Table 1 gains: `M̄ × 0.204`, aligned) is
/// outside srex-report's chattering budget on joints 2–4, and a smaller `M̄` or a 100 Hz `ĥ`
/// low-pass is better on both error and chattering (the `srex` reproduction's "Targets"
/// section, `mstfl reproduce --profile srex`).
///
/// Errors when a field of `cfg` is invalid (as [`RunConfig::validate`] names it) or no scale
/// keeps the loop stable (naming `nominal`).
pub fn recommended_setup(cfg: &RunConfig) -> Result<ControllerSetup, ConfigError> {
    cfg.validate_fields()?;
    let (cond, _) = tde_mu_range(cfg);
    let lp = recommended_tde_loop(cfg);
    let none = || ConfigError::new("nominal", "no model-free M̄ scale keeps the delayed TDE loop stable on this plant");
    let input = cond.check_input(lp, 1.0, 0.0).ok_or_else(none)?;
    let (k_best, r_best) = input.recommended_scale().ok_or_else(none)?;
    let target = (-TDE_SEPARATION * outer_loop_rate(&cfg.controller) * cfg.sample_period_s).exp();
    let scale = if r_best > target {
        k_best
    } else {
        // r(k) falls monotonically from k → 0 (r → 1) to k_best: bisect for r(k) = target.
        let (mut lo, mut hi) = (0.0, k_best);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if input.worst_radius(mid) > target { lo = mid } else { hi = mid }
        }
        hi
    };
    Ok(ControllerSetup {
        controller: cfg.controller,
        nominal: NominalSpec::ModelFree { scale },
        tde_cutoff_hz: 0.0,
        tde_delay_samples: lp.compensated_delay_samples,
        tde_velocity: lp.paired_velocity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ControllerSpec;
    use srex_model::Subject;

    /// On the srex plant the printed TDE (one period late) is stable only for small scales and
    /// the recommendation is aligned and inside the aligned loop's stable range; the rigid
    /// ideal plant's μ range is narrower (no motor-side inertia observed).
    #[test]
    fn recommendation_follows_the_plant() {
        let srex = RunConfig::srex(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
        let ideal = RunConfig::paper(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
        let (cs, _) = tde_mu_range(&srex);
        let (ci, _) = tde_mu_range(&ideal);
        assert!(cs.mu_range().1 > ci.mu_range().1, "the motor side raises μ_max: {:?} vs {:?}", cs.mu_range(), ci.mu_range());
        let printed = TdeLoop::with_velocity(1, false, TdeVelocity::PositionDifference);
        let aligned = recommended_tde_loop(&srex);
        let (_, hi_printed) = cs.stable_scale_range(printed, 0.0).unwrap();
        let (_, hi_aligned) = cs.stable_scale_range(aligned, 0.0).unwrap();
        assert!(hi_printed < 0.4 && hi_aligned > 2.0 * hi_printed, "{hi_printed} {hi_aligned}");
        let rec = recommended_setup(&srex).unwrap();
        let NominalSpec::ModelFree { scale } = rec.nominal else { panic!("model-free expected") };
        assert!(scale > 0.0 && scale < hi_aligned);
        assert_eq!((rec.tde_delay_samples, rec.tde_velocity), (1, TdeVelocity::PositionDifference));
        // The separation target holds at the recommended scale.
        let input = cs.check_input(aligned, 1.0, 0.0).unwrap();
        let target = (-TDE_SEPARATION * 3.2 * srex.sample_period_s).exp();
        assert!(input.worst_radius(scale) <= target + 1e-9);
        let mut bad = srex;
        bad.sample_period_s = f64::NAN;
        assert_eq!(recommended_setup(&bad).unwrap_err().field, "sample_period_s");
    }
}
