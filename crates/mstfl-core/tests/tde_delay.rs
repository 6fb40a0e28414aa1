//! Time-delay estimation with an actuation delay of `d` samples: the controller's
//! delay-aligned TDE (`Config::actuation_delay_samples`) and the delayed TDE stability
//! condition of the checker (`TdeLoop`, `TdeCheckInput`), against
//!
//! - the closed forms of the simple loops (`z^{d+1} − (1 − μ)`, `z^{d+1} − z^d + μ`);
//! - numeric roots of the characteristic polynomial (companion-matrix eigenvalues);
//! - a direct time-domain simulation of a scalar double integrator with a zero-order-hold,
//!   `d`-sample-delayed torque under the real `Controller` (TDC with a slow PD), on both
//!   sides of every computed bound.

use mstfl_core::check::{polynomial_radius, schur_stable, TdeCheckInput, TdeLoop};
use mstfl_core::TdeVelocity;
use mstfl_core::{check_gains, Config, ConstantInertia, GainCheckInput, Measurement, PdGains, Reference, Tdc, MAX_ACTUATION_DELAY};
use nalgebra::SVector;

type V1 = SVector<f64, 1>;
const DT: f64 = mstfl_core::PAPER_SAMPLE_PERIOD_S;

fn unaligned_closed_form(d: usize) -> f64 {
    2.0 * (std::f64::consts::PI / (2.0 * (2 * d + 1) as f64)).sin()
}

/// Largest root modulus of `p[0] zⁿ + … + p[n]` by the Durand–Kerner (Weierstrass)
/// iteration on all roots at once: an independent check of `polynomial_radius`.
fn numeric_radius(p: &[f64]) -> f64 {
    use nalgebra::Complex;
    let n = p.len() - 1;
    if n == 0 {
        return 0.0;
    }
    let eval = |z: Complex<f64>| p.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * z + c / p[0]);
    let seed = Complex::new(0.4, 0.9);
    let mut roots: Vec<Complex<f64>> = (0..n).map(|k| seed.powu(k as u32)).collect();
    for _ in 0..5000 {
        let prev = roots.clone();
        for k in 0..n {
            let mut den = Complex::new(1.0, 0.0);
            for j in 0..n {
                if j != k {
                    den *= roots[k] - roots[j];
                }
            }
            let step = eval(roots[k]) / den;
            roots[k] -= step;
        }
        if roots.iter().zip(&prev).all(|(a, b)| (a - b).norm() < 1e-15) {
            break;
        }
    }
    roots.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

#[test]
fn closed_forms_of_the_simple_loops() {
    let mut table = Vec::new();
    for d in 0..=3 {
        let (_, hi_u) = TdeLoop::<f64>::new(d, false).stable_mu_range(0.0).unwrap();
        let (lo_a, hi_a) = TdeLoop::<f64>::new(d, true).stable_mu_range(0.0).unwrap();
        table.push((d, hi_a, hi_u));
        // (to 1e-6: `stable_mu_range` asks for radius < 1 − √ε.)
        assert!((hi_u - unaligned_closed_form(d)).abs() < 1e-6, "d = {d}: unaligned bound {hi_u}, want 2 sin(pi/(2(2d+1))) = {}", unaligned_closed_form(d));
        assert!((hi_a - 2.0).abs() < 1e-6 && lo_a < 1e-6, "d = {d}: aligned range ({lo_a}, {hi_a}), want (0, 2)");
        // The aligned radius is |1 − μ|^{1/(d+1)}.
        for mu in [0.1, 0.5, 1.3, 1.9] {
            let want = (1.0f64 - mu).abs().powf(1.0 / (d + 1) as f64);
            let got = TdeLoop::new(d, true).spectral_radius(mu);
            assert!((got - want).abs() < 1e-9, "d = {d}, mu = {mu}: radius {got}, want {want}");
        }
    }
    println!("(d, aligned mu_max, unaligned mu_max): {table:?}");
    let want = [2.0, 1.0, 0.618_033_988_749_895, 0.445_041_867_912_629];
    for (d, w) in want.iter().enumerate() {
        assert!((table[d].2 - w).abs() < 1e-6, "d = {d}: {} want {w}", table[d].2);
    }
}

/// Every loop variant, on a grid of μ: the Schur–Cohn verdict and the bisected radius agree
/// with the companion-matrix roots; the stable set is one interval (what
/// `stable_mu_range` assumes).
#[test]
fn schur_cohn_and_radius_match_numeric_roots() {
    for d in [0, 1, 3, MAX_ACTUATION_DELAY] {
        for cd in [0, d] {
            for (velocity, paired_velocity) in [(TdeVelocity::Sampled, TdeVelocity::Sampled), (TdeVelocity::PositionDifference, TdeVelocity::Sampled), (TdeVelocity::PositionDifference, TdeVelocity::PositionDifference)] {
                for a in [1.0, 0.19] {
                    let lp = TdeLoop { delay_samples: d, compensated_delay_samples: cd, velocity, paired_velocity, filter_gain: a };
                    // None (never stable) is checked against the roots like any range.
                    let (lo, hi) = lp.stable_mu_range(0.0).unwrap_or((f64::NAN, f64::NAN));
                    for i in 1..80 {
                        // Off-grid (+0.37) so that no point is a multiple root (μ = 1 aligned: zⁿ).
                        let mu = 4.0 / a * (i as f64 + 0.37) / 80.0;
                        let (p, n) = lp.characteristic(mu).unwrap();
                        let p = &p[..=n];
                        let num = numeric_radius(p);
                        let r = polynomial_radius(p);
                        assert!((r - num).abs() < 1e-6 * num.max(1.0), "{lp:?} mu = {mu}: radius {r} vs roots {num}");
                        if (num - 1.0).abs() > 1e-6 {
                            assert_eq!(schur_stable(p), num < 1.0, "{lp:?} mu = {mu}: roots radius {num}");
                            let in_range = mu > lo && mu < hi;
                            assert_eq!(in_range, num < 1.0, "{lp:?} mu = {mu}: range ({lo}, {hi}), roots radius {num}");
                        }
                    }
                }
            }
        }
    }
}

/// A margin shrinks the interval to radius < 1 − margin; d = 0 aligned gives the old
/// `max_scale` form `(margin, 2 − margin)`.
#[test]
fn margin_shrinks_the_interval() {
    let (lo, hi) = TdeLoop::<f64>::new(0, true).stable_mu_range(0.2).unwrap();
    assert!((lo - 0.2).abs() < 1e-9 && (hi - 1.8).abs() < 1e-9, "({lo}, {hi}) want (0.2, 1.8)");
    for d in 1..=3 {
        let (lo, hi) = TdeLoop::<f64>::new(d, false).stable_mu_range(0.1).unwrap();
        assert!(TdeLoop::new(d, false).spectral_radius(lo) > 0.9 - 1e-6 && TdeLoop::new(d, false).spectral_radius(hi) > 0.9 - 1e-6);
        assert!(TdeLoop::new(d, false).spectral_radius(0.5 * (lo + hi)) < 0.9);
    }
    assert!(TdeLoop::<f64>::new(0, true).stable_mu_range(1.0).is_none(), "margin must be < 1");
}

/// The time-domain reference: a scalar double integrator `m q̈ = τ` whose torque acts `d`
/// periods late, held over each period (exact ZOH integration), under the real controller
/// (TDC, slow PD at 2 rad/s) with `M̄ = μ m`. Returns the growth factor of the TDE
/// oscillation: max |Δ²v| (second difference of the command, blind to the slow PD motion)
/// over the last 400 samples / over samples 10..410.
fn simulate(mu: f64, d: usize, lp: &TdeLoop<f64>) -> f64 {
    let m = 0.7;
    let velocity = lp.velocity;
    let cfg = Config { actuation_delay_samples: lp.compensated_delay_samples, tde_velocity: lp.paired_velocity, ..Config::law_only() };
    let mut ctl = Tdc::new(PdGains::critically_damped(2.0).unwrap(), ConstantInertia::new(V1::new(mu * m)).unwrap(), cfg).unwrap();
    let reference = Reference::hold(V1::new(0.0));
    let (mut q, mut qd) = (0.05, 0.0);
    let mut q_prev = q;
    let mut pending = std::collections::VecDeque::from(vec![0.0; d]);
    let (mut dv, mut prev_v, mut prev_dv) = (Vec::new(), 0.0, 0.0);
    for k in 0..3000 {
        let qd_meas = match velocity {
            TdeVelocity::Sampled => qd,
            TdeVelocity::PositionDifference => (q - q_prev) / DT,
        };
        // A diverging loop ends in the controller's sanity fault: growth without bound.
        let Ok(out) = ctl.step(&Measurement { q: V1::new(q), qd: V1::new(qd_meas) }, &reference, DT) else { return f64::INFINITY };
        let step = out.v[0] - prev_v;
        dv.push((step - prev_dv).abs());
        (prev_v, prev_dv) = (out.v[0], step);
        pending.push_back(out.tau[0]);
        let tau = pending.pop_front().unwrap();
        let acc = tau / m;
        q_prev = q;
        q += DT * qd + 0.5 * DT * DT * acc;
        qd += DT * acc;
        if !(q.is_finite() && q.abs() < 1e6) || k == 2999 {
            break;
        }
    }
    let n = dv.len();
    if n < 3000 {
        return f64::INFINITY;
    }
    let late = dv[n - 400..].iter().cloned().fold(0.0, f64::max);
    let early = dv[10..410].iter().cloned().fold(0.0, f64::max);
    late / early
}

#[test]
fn time_domain_simulation_decays_inside_and_grows_outside_every_bound() {
    for d in 0..=3 {
        for velocity in [TdeVelocity::Sampled, TdeVelocity::PositionDifference] {
            for aligned in [true, false] {
                let lp = TdeLoop::with_velocity(d, aligned, velocity);
                let (_, hi) = lp.stable_mu_range(0.0).unwrap();
                let inside = simulate(0.95 * hi, d, &lp);
                let outside = simulate(1.05 * hi, d, &lp);
                println!("d = {d}, {velocity:?}, aligned {aligned}: mu_max = {hi:.6}; growth at 0.95 mu_max {inside:.3e}, at 1.05 mu_max {outside:.3e}");
                assert!(inside < 1e-3, "{lp:?}: at 0.95·{hi} the TDE oscillation should decay, growth {inside}");
                assert!(outside > 1e3, "{lp:?}: at 1.05·{hi} it should grow, growth {outside}");
            }
        }
    }
}

/// With an encoder-differentiated velocity, pairing the measured acceleration with
/// `v_{k−1−d}` alone (delay compensated, pairing not) is never stable for odd `d` (a root
/// at `z = −1` for every μ, the alternating command the averaged acceleration cannot see);
/// the mean pairing gives at least `(0, 2)` at every `d`.
#[test]
fn position_difference_needs_the_mean_pairing() {
    for d in 1..=4 {
        let half = TdeLoop { paired_velocity: TdeVelocity::Sampled, ..TdeLoop::with_velocity(d, true, TdeVelocity::PositionDifference) };
        let range = half.stable_mu_range(0.0);
        let (_, hi_mean) = TdeLoop::<f64>::with_velocity(d, true, TdeVelocity::PositionDifference).stable_mu_range(0.0).unwrap();
        println!("d = {d}: position difference paired with v_(k-1-d): stable mu {range:?}; mean pairing: mu < {hi_mean:.6}");
        let root_at_minus_one = half.characteristic(0.5).map(|(p, n)| p[..=n].iter().rev().enumerate().map(|(j, c)| c * (-1f64).powi(j as i32)).sum::<f64>());
        assert!(hi_mean >= 2.0 - 1e-6, "d = {d}: {hi_mean}");
        let g_mean = simulate(0.5, d, &TdeLoop::with_velocity(d, true, TdeVelocity::PositionDifference));
        assert!(g_mean < 1e-3, "d = {d}, mu = 0.5: growth {g_mean} with the mean pairing");
        if d % 2 == 1 {
            assert!(range.is_none(), "d = {d}: {range:?}");
            assert!(root_at_minus_one.unwrap().abs() < 1e-12, "d = {d}: P(-1) = {root_at_minus_one:?}");
            let g_half = simulate(0.5, d, &half);
            assert!(g_half > 0.5, "d = {d}, mu = 0.5: growth {g_half} paired with v_(k-1-d) must not decay");
        }
    }
}

/// Unaligned TDE with the model-free `M̄ = m` (μ = 1) and a one-sample delay sits on the
/// stability edge (`z² − z + 1`: radius 1) and beyond it for μ > 1; aligned TDE is stable.
/// This is the 0.47 rad limit cycle of MSTFLTDC on the delayed SREx plant.
#[test]
fn one_sample_delay_model_free_unit_scale() {
    assert!(!TdeLoop::<f64>::new(1, false).is_stable(1.2));
    assert!(TdeLoop::<f64>::new(1, true).is_stable(1.2));
    assert!(simulate(1.2, 1, &TdeLoop::new(1, false)) > 1e3);
    assert!(simulate(1.2, 1, &TdeLoop::new(1, true)) < 1e-3);
}

/// The controller subtracts exactly `v_{k−1−d}`: every ĥ equals the backward-difference
/// acceleration minus the realised command `d + 1` steps back (bit for bit), the first
/// `d` of which are the zero history; `reset` clears the history.
#[test]
fn controller_pairs_acceleration_with_the_delayed_command() {
    for velocity in [TdeVelocity::Sampled, TdeVelocity::PositionDifference] {
        for d in 0..=MAX_ACTUATION_DELAY {
            let cfg = Config { actuation_delay_samples: d, tde_velocity: velocity, ..Config::law_only() };
            let mut ctl = Tdc::new(PdGains::critically_damped(20.0).unwrap(), ConstantInertia::new(V1::new(0.3)).unwrap(), cfg).unwrap();
            let run = |ctl: &mut Tdc<f64, 1, ConstantInertia<f64, 1>>| {
                let mut rows = Vec::new();
                for k in 0..40 {
                    let t = k as f64 * DT;
                    let meas = Measurement { q: V1::new(0.1 * t.sin()), qd: V1::new(0.3 * (7.0 * t).cos() + 0.01 * k as f64) };
                    let out = ctl.step(&meas, &Reference::hold(V1::new(0.2)), DT).unwrap();
                    rows.push((meas.qd[0], out.v[0], out.h_hat[0]));
                }
                rows
            };
            let rows = run(&mut ctl);
            assert_eq!(rows[0].2, 0.0, "no history at the first sample");
            // v_{k−1−j}, zero before the start.
            let v_back = |k: usize, j: usize| if k > j { rows[k - 1 - j].1 } else { 0.0 };
            for k in 1..rows.len() {
                let acting = match velocity {
                    TdeVelocity::Sampled => v_back(k, d),
                    TdeVelocity::PositionDifference => (v_back(k, d) + v_back(k, d + 1)) * 0.5,
                };
                let want = (rows[k].0 - rows[k - 1].0) * (1.0 / DT) - acting;
                assert_eq!(rows[k].2.to_bits(), want.to_bits(), "{velocity:?}, d = {d}, k = {k}: h_hat {} want {want}", rows[k].2);
            }
            ctl.reset();
            assert_eq!(run(&mut ctl), rows, "d = {d}: reset must clear the history");
        }
    }
}

#[test]
fn delay_above_the_maximum_is_rejected_naming_the_field() {
    let cfg = Config::<f64, 1> { actuation_delay_samples: MAX_ACTUATION_DELAY + 1, ..Config::law_only() };
    let e = cfg.validate().unwrap_err();
    assert_eq!(e.parameter, "actuation_delay_samples");
    let e = Tdc::new(PdGains::critically_damped(2.0).unwrap(), ConstantInertia::new(V1::new(0.3)).unwrap(), cfg).unwrap_err();
    assert_eq!(e.parameter, "actuation_delay_samples");
    let ok = Config::<f64, 1> { actuation_delay_samples: MAX_ACTUATION_DELAY, ..Config::law_only() };
    assert!(ok.validate().is_ok());
}

fn tde_input(mu_min: f64, mu_max: f64, scale: f64, lp: TdeLoop<f64>) -> TdeCheckInput<f64> {
    TdeCheckInput { mu_min, mu_max, scale, margin: 0.0, tde_loop: lp }
}

/// The recommendation: for d = 0 aligned it is the classic `2/(μ_min + μ_max)`; for every
/// loop it is inside the stable range and no scale on a fine grid has a smaller worst radius.
#[test]
fn recommended_scale_minimises_the_worst_radius() {
    let t = tde_input(0.4, 1.6, 1.0, TdeLoop::new(0, true));
    let (k, r) = t.recommended_scale().unwrap();
    assert!((k - 1.0).abs() < 1e-6 && (r - 0.6).abs() < 1e-6, "k = {k}, r = {r}; want 2/(0.4+1.6) = 1, 0.6");
    for d in 0..=3 {
        for aligned in [true, false] {
            let t = tde_input(0.4, 1.6, 1.0, TdeLoop::new(d, aligned));
            let (lo, hi) = t.stable_scale_range().unwrap();
            let (k, r) = t.recommended_scale().unwrap();
            assert!(k > lo && k < hi && r < 1.0, "d = {d} aligned {aligned}: k = {k} not in ({lo}, {hi})");
            for i in 1..200 {
                let kk = lo + (hi - lo) * i as f64 / 200.0;
                assert!(t.worst_radius(kk) >= r - 1e-9, "d = {d} aligned {aligned}: scale {kk} beats the recommendation {k} ({} < {r})", t.worst_radius(kk));
            }
            println!("mu in [0.4, 1.6], d = {d}, aligned {aligned}: scale range ({lo:.4}, {hi:.4}), recommended {k:.4} (radius {r:.4})");
        }
    }
}

/// In the gain report: a scale outside the stable range fails the report; the range and
/// the recommendation are reported; bad fields are named.
#[test]
fn gain_report_fails_on_an_unstable_tde_loop() {
    let base = GainCheckInput::<f64>::paper();
    let ok = GainCheckInput { tde: Some(tde_input(0.5, 0.9, 1.0, TdeLoop::new(1, false))), ..base };
    let r = check_gains(&ok).unwrap();
    assert!(r.all_hold(), "{r}");
    let bad = GainCheckInput { tde: Some(tde_input(0.5, 1.2, 1.0, TdeLoop::new(1, false))), ..base };
    let r = check_gains(&bad).unwrap();
    println!("{r}");
    assert!(!r.all_hold() && !r.tde.unwrap().condition.holds);
    let (lo, hi) = r.tde.unwrap().stable_scale.unwrap();
    assert!(lo < 1e-6 && (hi - 1.0 / 1.2).abs() < 1e-6, "({lo}, {hi})");
    assert!(r.to_string().contains("recommended M-bar scale"));
    // Aligned, the same μ range passes.
    let aligned = GainCheckInput { tde: Some(tde_input(0.5, 1.2, 1.0, TdeLoop::new(1, true))), ..base };
    assert!(check_gains(&aligned).unwrap().all_hold());
    for (t, field) in [
        (tde_input(0.0, 1.0, 1.0, TdeLoop::new(1, true)), "mu_min"),
        (tde_input(1.0, 0.5, 1.0, TdeLoop::new(1, true)), "mu_max"),
        (tde_input(0.5, 1.0, f64::NAN, TdeLoop::new(1, true)), "scale"),
        (TdeCheckInput { margin: 1.0, ..tde_input(0.5, 1.0, 1.0, TdeLoop::new(1, true)) }, "margin"),
        (tde_input(0.5, 1.0, 1.0, TdeLoop::new(MAX_ACTUATION_DELAY + 1, true)), "actuation_delay_samples"),
        (tde_input(0.5, 1.0, 1.0, TdeLoop { filter_gain: 0.0, ..TdeLoop::new(1, true) }), "filter_gain"),
    ] {
        let e = check_gains(&GainCheckInput { tde: Some(t), ..base }).unwrap_err();
        assert_eq!(e.parameter, field);
    }
}
