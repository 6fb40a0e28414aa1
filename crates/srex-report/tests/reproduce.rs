//! A short reproduction (2 s of the triangle, a 3 × 3 STSMC sweep, both subjects) asserting
//! the structure of the results and the comparison the README reports: MSTFLTDC is not
//! dominated by any STSMC sweep point, the tuned STSMC chatters far more, and which runs are stable.

use srex_report::reproduce::{ReproduceOptions, reproduce, run_count};

#[test]
fn short_reproduction_keeps_the_comparison() {
    let opts = ReproduceOptions {
        duration_s: Some(2.0),
        sweep: vec![(20.0, 100.0), (20.0, 300.0), (60.0, 300.0), (60.0, 1000.0), (150.0, 1000.0), (150.0, 3000.0)],
        ..ReproduceOptions::default()
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let rep = reproduce(&opts, &|_| {
        done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .expect("valid options");
    assert_eq!(done.into_inner(), run_count(&opts), "progress is called once per run");
    for subject in ["A", "B"] {
        let m = rep.row(subject, "MSTFLTDC", "paper").expect("MSTFLTDC row");
        let paper = rep.row(subject, "STSMC", "paper").expect("STSMC paper row");
        let tuned = rep.row(subject, "STSMC", "tuned").expect("a sweep point within the torque cap");
        println!("{subject}: MSTFLTDC {m:?}\n   tuned STSMC {tuned:?}");
        assert!(tuned.metrics.rms_torque_nm <= 1.25 * m.metrics.rms_torque_nm, "tuned respects the torque cap");
        assert!(rep.dominated_by(subject).is_empty(), "a sweep point dominates MSTFLTDC: {:?}", rep.dominated_by(subject));
        assert!(tuned.metrics.chattering > 5.0 * m.metrics.chattering, "tuned STSMC chattering {} vs MSTFLTDC {}", tuned.metrics.chattering, m.metrics.chattering);
        assert!(paper.metrics.rms_error_rad > 100.0 * m.metrics.rms_error_rad, "Table 1 gains do not track without TDE");
        assert!(m.metrics.max_error_rad < 3f64.to_radians());
    }
    // Stability (srex-sim `Stability`): every run is stable except Table 1's STSMC (no TDE: it
    // does not track) and CTC (model error), which fail the error bounds only — no fault, no
    // saturation, no limit cycle.
    for r in &rep.rows {
        let poor_tracking = (r.controller == "STSMC" && r.gains == "paper") || r.controller == "CTC";
        if poor_tracking {
            assert!(!r.stable, "{} {} {} should fail the error bounds", r.subject, r.controller, r.gains);
            assert!(r.unstable_reasons.iter().all(|m| m.starts_with("RMS error") || m.starts_with("max error")), "{:?}", r.unstable_reasons);
        } else {
            assert!(r.stable && r.unstable_reasons.is_empty(), "{} {} {} unstable: {:?}", r.subject, r.controller, r.gains, r.unstable_reasons);
        }
    }
    assert!(rep.noise.iter().all(|n| n.stable), "every noise-study run stable");
    // The JSON the CLI prints: one object per run with the documented keys.
    let v = serde_json::to_value(&rep.rows).unwrap();
    for key in ["subject", "controller", "gains", "rms_error_rad", "rms_error_cartesian_m", "max_error_rad", "rms_torque_nm", "chattering", "seed"] {
        assert!(v[0].get(key).is_some(), "missing {key}");
    }
    let st = v.as_array().unwrap().iter().find(|r| r["controller"] == "STSMC").unwrap();
    assert!(st.get("lambda1").is_some() && st.get("lambda2").is_some());
    // The noise study: a low-pass on ĥ lowers chattering and raises the error.
    let n = |sd: f64, fc: f64| rep.noise.iter().find(|n| n.velocity_noise_std == sd && n.tde_cutoff_hz == fc).unwrap();
    assert!(n(0.002, 30.0).chattering < n(0.002, 0.0).chattering && n(0.002, 30.0).rms_error_rad > n(0.002, 0.0).rms_error_rad);
}
