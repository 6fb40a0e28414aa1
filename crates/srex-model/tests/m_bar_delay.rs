//! `recommended_m_bar_delayed`: the model-free `M̄` scale for a drive with an actuation
//! delay, on the SREx nominal, against the undelayed `recommended_m_bar` and the checker.

use mstfl_core::{TdeLoop, TdeVelocity};
use srex_model::{SrexParams, model_free_m_bar, recommended_m_bar, recommended_m_bar_delayed, sampled_tde_condition, srex, srex_home};

#[test]
fn delay_zero_aligned_matches_the_undelayed_recommendation() {
    let m = srex(&SrexParams::default());
    let plain = recommended_m_bar(&m, Some(&srex_home()), 200, 7).unwrap();
    let delayed = recommended_m_bar_delayed(&m, Some(&srex_home()), 200, 7, TdeLoop::new(0, true)).unwrap();
    assert_eq!(plain.diagonal, delayed.diagonal);
    assert_eq!(plain.diagonal, model_free_m_bar(&m, &srex_home(), 1.0));
    assert!((plain.scale - delayed.scale).abs() < 1e-6 * plain.scale, "{} vs {}", plain.scale, delayed.scale);
    assert!((plain.radius - delayed.radius).abs() < 1e-6, "{} vs {}", plain.radius, delayed.radius);
    assert!((plain.radius_at_unit_scale - delayed.radius_at_unit_scale).abs() < 1e-9);
    assert_eq!(plain.samples, delayed.samples);
}

/// The SREx numbers quoted in the docs: the stable scale range and the recommendation of
/// the model-free `M̄ = k diag(M(q_home))` for d = 0, 1, aligned or not.
#[test]
fn srex_stable_scale_ranges_with_delay() {
    let m = srex(&SrexParams::default());
    let (_, cond) = sampled_tde_condition(&m, Some(&srex_home()), 200, 7);
    let (mu_min, mu_max) = cond.mu_range();
    println!("SREx nominal, M-bar = diag M(q_home), 201 configurations: mu in [{mu_min:.4}, {mu_max:.4}]");
    for velocity in [TdeVelocity::Sampled, TdeVelocity::PositionDifference] {
        for d in 0..=1 {
            for aligned in [true, false] {
                let lp = TdeLoop::with_velocity(d, aligned, velocity);
                let r = recommended_m_bar_delayed(&m, Some(&srex_home()), 200, 7, lp).unwrap();
                let (lo, hi) = r.stable_scale_range;
                println!("{velocity:?}, d = {d}, aligned {aligned}: stable scale ({lo:.4}, {hi:.4}), recommended {:.4} (worst radius {:.4}), radius at scale 1: {:.4}", r.scale, r.radius, r.radius_at_unit_scale);
                assert!(r.scale > lo && r.scale < hi && r.radius < 1.0);
                assert_eq!(r.stable_scale_range, cond.stable_scale_range(lp, 0.0).unwrap());
                assert_eq!(r.mu_range, (mu_min, mu_max));
                // Unit scale stable iff it is inside the range.
                assert_eq!(r.radius_at_unit_scale < 1.0, lo < 1.0 && 1.0 < hi, "{r:?}");
            }
        }
    }
    // The measured failure: scale 1 with a one-sample delay, unaligned TDE, is unstable
    // once mu_max > 1; aligned it is stable while mu_max < 2.
    let un = recommended_m_bar_delayed(&m, Some(&srex_home()), 200, 7, TdeLoop::new(1, false)).unwrap();
    assert_eq!(un.radius_at_unit_scale >= 1.0, mu_max >= 1.0);
    assert!((un.stable_scale_range.1 - 1.0 / mu_max).abs() < 1e-6, "{:?}", un.stable_scale_range);
}
