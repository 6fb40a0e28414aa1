//! The reduced closed loop (19) integrated with a bounded TDE error `Δh`: the sliding
//! variable must reach a small band around zero no later than the checker's bound (35).

use mstfl_core::{check_gains, reaching_law, sig_half, sign, GainCheckInput};

/// Integrates (19) by explicit Euler at `h = 1e-5` s: returns the first time `|s| < band`
/// after which it stays in the band for the rest of the run.
fn reach_time(l1: f64, l2: f64, delta: Option<f64>, s0: f64, w0: f64, dh_amp: f64, t_end: f64, band: f64) -> Option<f64> {
    let h = 1e-5;
    let (mut s, mut w) = (s0, w0);
    let mut entered: Option<f64> = None;
    let steps = (t_end / h) as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let q = delta.map_or(1.0, |d| reaching_law(s, d, 0.5, 15.0));
        let dh = dh_amp * (7.0 * t).sin();
        let sd = -(l1 / q) * sig_half(s) + dh + w;
        let wd = -(l2 / q) * sign(s);
        s += h * sd;
        w += h * wd;
        if s.abs() < band {
            entered.get_or_insert(t);
        } else {
            entered = None;
        }
    }
    entered
}

#[test]
fn reduced_loop_converges_within_the_bound() {
    let ts = mstfl_core::PAPER_SAMPLE_PERIOD_S;
    let sigma = 1.0;
    let cases = [
        (10.0, 2.0, 1.0, 0.0),
        (10.0, 2.0, -2.0, 1.0),
        (5.0, 10.0, 0.5, -3.0),
        (20.0, 50.0, 3.0, 2.0),
        (3.0, 1.0, -1.0, -0.5),
    ];
    for &(l1, l2, s0, w0) in &cases {
        let input = GainCheckInput { lambda1: l1, lambda2: l2, sample_period_s: ts, sigma, delta: Some(0.5), s0, w0, perturbation: None, tde: None };
        let r = check_gains(&input).expect("valid input");
        let bound: f64 = r.near.time_bound.expect("conditions hold");
        let band = 1e-3;
        for delta in [None, Some(0.5)] {
            let t_end = bound.min(60.0);
            let t = reach_time(l1, l2, delta, s0, w0, sigma * ts, t_end, band);
            println!("λ₁={l1} λ₂={l2} s₀={s0} w₀={w0} Q={}: reached |s|<{band} at {t:?} s; bound (35) {bound:.3} s", if delta.is_some() { "eq.15" } else { "1" });
            let t = t.unwrap_or_else(|| panic!("did not reach the band within min(T, 60 s) = {t_end} s"));
            assert!(t <= bound, "reach time {t} exceeds the bound {bound}");
        }
    }
}
