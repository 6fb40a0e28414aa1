//! The gain-condition checker against independent computations: the paper's printed
//! closed form of D, numeric symmetric eigen-decompositions, the determinant criterion, a
//! simulation of the perturbed super-twisting algorithm, and numeric eigenvalues of
//! `I − M⁻¹M̄`.

use mstfl_core::check::{moreno_osorio, sym2_eigenvalues, LyapunovAnalysis, PerturbationBound};
use mstfl_core::{check_gains, sig_half, sign, GainCheckInput, TdeCondition};
use nalgebra::{Matrix2, Matrix3, SymmetricEigen, Vector3};
use proptest::prelude::*;

fn paper_closed_form_d(l1: f64, l2: f64, st: f64) -> Matrix2<f64> {
    // The closed form printed after eq. (31).
    let k = l1 / 2.0;
    Matrix2::new(l1 * l1 + 2.0 * l2 - st * (l1 + 4.0 * l2 / l1), 0.5 * st - l1, 0.5 * st - l1, 1.0) * k
}

proptest! {
    #[test]
    fn closed_forms_match_numeric(l1 in 1e-3f64..200.0, l2 in 1e-3f64..5e3, sigma in 0.0f64..1.0, ts in 1e-5f64..1e-1,
                                  s0 in -10.0f64..10.0, w0 in -10.0f64..10.0) {
        let a = LyapunovAnalysis::new(l1, l2, sigma, ts, s0, w0);
        let d_paper = paper_closed_form_d(l1, l2, sigma * ts);
        let scale = d_paper.abs().max().max(1.0);
        prop_assert!((a.d - d_paper).abs().max() <= 1e-12 * scale, "D {:?} vs paper {:?}", a.d, d_paper);
        for (m, eig) in [(a.r, a.eig_r), (a.d, a.eig_d)] {
            let mut num: Vec<f64> = SymmetricEigen::new(m).eigenvalues.iter().copied().collect();
            num.sort_by(|x, y| x.partial_cmp(y).unwrap());
            let sc = m.abs().max().max(1.0);
            prop_assert!((num[0] - eig[0]).abs() <= 1e-9 * sc && (num[1] - eig[1]).abs() <= 1e-9 * sc, "{:?} vs {:?}", num, eig);
        }
        // The paper's two conditions are exactly det D > 0 (with D₂₂ = λ₁/2 > 0 that is D ≻ 0).
        let det = a.d.determinant();
        if (det.abs() > 1e-9 * scale * scale) && (a.c1.margin.abs() > 1e-12) && (a.c2.margin.abs() > 1e-12 * l2) {
            prop_assert_eq!(a.holds(), det > 0.0 && a.eig_d[0] > 0.0, "det {} c1 {:?} c2 {:?}", det, a.c1, a.c2);
        }
    }
}

#[test]
fn table1_gains_pass_with_huge_margins() {
    let r = check_gains(&GainCheckInput::<f64>::paper()).unwrap();
    println!("{r}");
    assert!(r.all_hold());
    assert!((r.near.c1.margin - (10.0 - 2.0 * mstfl_core::PAPER_SAMPLE_PERIOD_S)).abs() < 1e-12);
    let far = r.far.unwrap();
    assert_eq!((far.lambda1, far.lambda2), (20.0, 4.0), "Remark A1 uses λ/δ");
    assert!(far.holds());
    assert!(r.near.time_bound.unwrap() > 0.0);
    // The same in f32.
    assert!(check_gains(&GainCheckInput::<f32>::paper()).unwrap().all_hold());
}

/// Every field of `GainCheckInput`, driven with values outside its domain, is rejected by
/// `check_gains` with an error naming that field; boundary values inside it are accepted.
#[test]
fn each_bad_input_field_is_named() {
    let (nan, inf) = (f64::NAN, f64::INFINITY);
    let p = GainCheckInput::<f64>::paper();
    let robust = GainCheckInput { perturbation: Some(PerturbationBound { delta1: 0.5, delta2: 3.0 }), ..p };
    let with_p = |delta1: f64, delta2: f64| GainCheckInput { perturbation: Some(PerturbationBound { delta1, delta2 }), ..p };
    let mut cases: Vec<(&str, GainCheckInput<f64>)> = Vec::new();
    for x in [nan, inf, -inf, -1.0, 0.0, -0.0] {
        cases.push(("lambda1", GainCheckInput { lambda1: x, ..p }));
        cases.push(("lambda2", GainCheckInput { lambda2: x, ..p }));
        cases.push(("sample_period_s", GainCheckInput { sample_period_s: x, ..p }));
    }
    for x in [nan, inf, -inf, -1e-12, -1.0, 1.0 + 1e-12, 2.0] {
        cases.push(("sigma", GainCheckInput { sigma: x, ..p }));
    }
    for x in [nan, inf, -inf, -0.5, 0.0, 1.0, 1.5] {
        cases.push(("delta", GainCheckInput { delta: Some(x), ..p }));
    }
    for x in [nan, inf, -inf] {
        cases.push(("s0", GainCheckInput { s0: x, ..p }));
        cases.push(("w0", GainCheckInput { w0: x, ..p }));
    }
    for x in [nan, inf, -inf, -1.0, -1e-300] {
        cases.push(("delta1", with_p(x, 3.0)));
        cases.push(("delta2", with_p(0.5, x)));
    }
    // Consistency: finite fields whose derived quantities overflow.
    cases.push(("lambda1", GainCheckInput { lambda1: 1e200, ..p }));
    cases.push(("lambda2", GainCheckInput { lambda2: 1e308, ..p }));
    cases.push(("delta", GainCheckInput { lambda1: 1e153, delta: Some(1e-10), ..p }));
    cases.push(("sample_period_s", GainCheckInput { sample_period_s: 1e306, ..p }));
    cases.push(("w0", GainCheckInput { w0: 1e200, ..p }));
    cases.push(("s0", GainCheckInput { s0: 1e306, ..p }));
    for (field, input) in &cases {
        match check_gains(input) {
            Err(e) => {
                assert_eq!(e.parameter, *field, "{input:?}: named {e}");
                assert_eq!(e.joint, None);
                assert!(e.to_string().contains(field), "the message names the field: {e}");
            }
            Ok(r) => panic!("{field} must be rejected in {input:?}, got a report:\n{r}"),
        }
    }
    // The edges of the domain are valid.
    for ok in [
        GainCheckInput { sigma: 0.0, ..p },
        GainCheckInput { sigma: 1.0, ..p },
        GainCheckInput { delta: None, ..p },
        GainCheckInput { delta: Some(1e-6), ..p },
        GainCheckInput { s0: -3.0, w0: -2.0, ..p },
        GainCheckInput { s0: 0.0, w0: 0.0, ..p },
        with_p(0.0, 0.0),
        robust,
    ] {
        assert!(check_gains(&ok).is_ok(), "{ok:?} is valid");
    }
    // The checker is generic: the same in f32.
    let e = check_gains(&GainCheckInput { sigma: 2.0f32, ..GainCheckInput::paper() }).unwrap_err();
    assert_eq!(e.parameter, "sigma");
}

#[test]
fn violating_gains_are_flagged() {
    let ts = mstfl_core::PAPER_SAMPLE_PERIOD_S;
    let base = GainCheckInput { lambda1: 0.001, lambda2: 1.0, sample_period_s: ts, sigma: 1.0, delta: None, s0: 1.0, w0: 0.0, perturbation: None, tde: None };
    let r = check_gains(&base).unwrap();
    assert!(!r.near.c1.holds && !r.all_hold() && r.near.time_bound.is_none(), "λ₁ < 2σt_s must fail: {r}");
    let r = check_gains(&GainCheckInput { lambda1: 0.01, lambda2: 1e-7, ..base }).unwrap();
    assert!(r.near.c1.holds && !r.near.c2.holds && !r.all_hold(), "λ₂ below the bound must fail: {r}");
    assert!(r.near.eig_d[0] <= 0.0);
    println!("{r}");
    // Moreno–Osorio with a real disturbance rate: Table 1's λ₂ = 2 cannot reject |Δḣ| ≤ 5.
    let r = check_gains(&GainCheckInput { perturbation: Some(PerturbationBound { delta1: 0.0, delta2: 5.0 }), ..GainCheckInput::paper() }).unwrap();
    let c = r.robust_near.unwrap();
    assert!(c[0].holds && !c[1].holds && !r.all_hold());
    assert!((c[1].rhs - (15.0f64 + 2.0 * 25.0 / 100.0)).abs() < 1e-12, "δ₁ = 0 closed form 3δ₂ + 2δ₂²/k₁²");
}

/// Simulates the perturbed super-twisting algorithm with an adversarial perturbation
/// `ρ₂ = L sign(x₂)` (always pushing away) and returns the final `|x₁| + |x₂|`.
fn perturbed_st(k1: f64, k2: f64, l: f64) -> f64 {
    let h = 1e-5;
    let (mut x1, mut x2) = (1.0f64, 0.0f64);
    for _ in 0..(20.0 / h) as usize {
        let r2 = l * sign(x2);
        let d1 = -k1 * sig_half(x1) + x2;
        let d2 = -k2 * sign(x1) + r2;
        x1 += h * d1;
        x2 += h * d2;
    }
    x1.abs() + x2.abs()
}

#[test]
fn moreno_osorio_gains_converge_under_worst_case_perturbation() {
    let l = 3.0;
    let k1 = 6.0;
    let c = moreno_osorio(k1, 0.0, &PerturbationBound { delta1: 0.0, delta2: l });
    let k2 = c[1].rhs * 1.05;
    assert!(moreno_osorio(k1, k2, &PerturbationBound { delta1: 0.0, delta2: l })[1].holds);
    let end = perturbed_st(k1, k2, l);
    println!("k1 = {k1}, k2 = {k2:.3} (condition {:.3}): final |x| = {end:.2e}", c[1].rhs);
    assert!(end < 1e-2, "a gain pair meeting the condition must converge: {end}");
    // And with k₂ < L the perturbation wins (necessary condition), so the check must fail there too.
    assert!(!moreno_osorio(k1, 0.9 * l, &PerturbationBound { delta1: 0.0, delta2: l })[1].holds);
    assert!(perturbed_st(k1, 0.9 * l, l) > 1.0);
}

#[test]
fn tde_condition_matches_numeric_eigenvalues() {
    // Diagonal M: μᵢ = m̄ᵢ/mᵢ exactly.
    let mut c = TdeCondition::new(Vector3::new(0.5f64, 1.0, 0.2));
    assert!(c.observe(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 1.0))));
    assert!((c.radius(1.0) - 0.8).abs() < 1e-12);
    // A full SPD M: compare with the complex eigenvalues of I − M⁻¹M̄ computed by Schur.
    let a = Matrix3::new(1.0, 0.2, 0.1, 0.3, 0.9, 0.2, 0.0, 0.4, 0.7);
    let m = a * a.transpose() + Matrix3::identity() * 0.2;
    let m_bar = Vector3::new(0.3, 0.5, 0.4);
    let mut c = TdeCondition::new(m_bar);
    assert!(c.observe(&m));
    let t = Matrix3::identity() - m.try_inverse().unwrap() * Matrix3::from_diagonal(&m_bar);
    let rho = t.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!((c.radius(1.0) - rho).abs() < 1e-10, "radius {} vs numeric {rho}", c.radius(1.0));
    let k = c.max_scale(0.1).unwrap();
    assert!((c.radius(k) - 0.9).abs() < 1e-10 && c.radius(k * 1.01) > 0.9);
    let (kb, rb) = c.best_scale().unwrap();
    assert!(rb < 1.0 && c.radius(kb * 1.05) >= rb && c.radius(kb * 0.95) >= rb);
    // A non-PD matrix is rejected.
    assert!(!c.observe(&(-m)));
    assert_eq!(c.samples(), 1);
}

#[test]
fn sym2_eigenvalues_of_a_known_matrix() {
    let e = sym2_eigenvalues(&Matrix2::new(2.0, 1.0, 1.0, 2.0));
    assert_eq!(e, [1.0, 3.0]);
}
