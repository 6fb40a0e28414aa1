//! The `mstfl` binary as a user runs it: bad arguments fail cleanly (non-zero exit, a
//! message, never a panic), good ones work.

use std::process::Command;

fn mstfl(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mstfl")).args(args).output().expect("runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn bad_arguments_fail_cleanly() {
    // (arguments, text the error message must contain: the flag or the configuration field)
    let cases: &[(&[&str], &str)] = &[
        (&["frobnicate"], "error"),
        (&["check-gains", "--lambda1=-1"], "lambda1"),
        (&["check-gains", "--lambda1", "nan"], "lambda1"),
        (&["check-gains", "--sigma", "2"], "sigma"),
        (&["check-gains", "--delta", "1.5"], "delta"),
        (&["check-gains", "--lambda2", "abc"], "lambda2"),
        (&["simulate", "--controller", "lqr"], "--controller"),
        (&["simulate", "--subject", "Z"], "--subject"),
        (&["simulate", "--subject", "9,9"], "truth.params.subject.height_m"),
        (&["simulate", "--subject", "1.7,500"], "truth.params.subject.mass_kg"),
        (&["simulate", "--sample-period", "0"], "sample_period_s"),
        (&["simulate", "--sample-period=-1"], "sample_period_s"),
        (&["simulate", "--sample-period", "nan"], "sample_period_s"),
        (&["simulate", "--duration", "inf"], "duration_s"),
        (&["simulate", "--duration", "1e9"], "duration_s"),
        (&["simulate", "--plant", "mujoco"], "--plant"),
        (&["simulate", "--lambda1", "0"], "lambda1"),
        (&["simulate", "--delta", "1"], "delta"),
        (&["simulate", "--controller", "pid", "--pid", "1,2"], "--pid"),
        (&["simulate", "--mass-error", "1.5"], "truth.error.mass_rel"),
        (&["simulate", "--mass-error=-0.1"], "truth.error.mass_rel"),
        (&["simulate", "--substeps", "0"], "substeps"),
        (&["simulate", "--velocity-noise", "nan"], "sensor.velocity_noise_std"),
        (&["simulate", "--velocity-noise=-1"], "sensor.velocity_noise_std"),
        (&["simulate", "--friction=-1"], "friction.viscous[0]"),
        (&["simulate", "--disturbance", "nan"], "disturbance.sine_amplitude[0]"),
        (&["simulate", "--tde-cutoff", "nan"], "tde_cutoff_hz"),
        (&["simulate", "--tde-cutoff", "1000"], "tde_cutoff_hz"),
        (&["simulate", "--m-bar-scale", "0"], "nominal.scale"),
        (&["simulate", "--m-bar-scale", "nan"], "nominal.scale"),
        (&["simulate", "--nominal", "rnea", "--controller", "stsmc", "--encoder-counts", "18446744073709551615"], "sensor.counts_per_rev"),
        (&["reproduce", "--duration=-3", "--out", concat!(env!("CARGO_TARGET_TMPDIR"), "/cli-bad")], "duration_s"),
        (&["reproduce", "--threads", "0", "--out", concat!(env!("CARGO_TARGET_TMPDIR"), "/cli-bad")], "threads"),
        (&["export-urdf", "--subject", "tall"], "--subject"),
    ];
    for (args, want) in cases {
        let (code, _out, err) = mstfl(args);
        assert_ne!(code, 0, "{args:?} must fail");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(err.contains("error"), "{args:?}: no error message: {err}");
        assert!(err.contains(want), "{args:?}: the message must name {want:?}: {err}");
    }
}

#[test]
fn check_gains_names_the_bad_field() {
    for (args, field) in [
        (&["check-gains", "--sigma", "2"][..], "--sigma"),
        (&["check-gains", "--delta=-0.5"][..], "--delta"),
        (&["check-gains", "--w0", "inf"][..], "--w0"),
        (&["check-gains", "--disturbance-rate=-1"][..], "--disturbance-rate"),
        (&["check-gains", "--disturbance-rate", "1", "--delta1", "nan"][..], "--delta1"),
    ] {
        let (code, _out, err) = mstfl(args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(field), "{args:?} must name {field}: {err}");
    }
}

#[test]
fn check_gains_reports_table1() {
    let (code, out, _) = mstfl(&["check-gains"]);
    assert_eq!(code, 0);
    assert!(out.contains("all conditions hold") && out.contains("finite-time bound (35)"), "{out}");
    // A failing condition: the report on stdout, exit 1 with a message on stderr.
    let (code, out, err) = mstfl(&["check-gains", "--json", "--disturbance-rate", "5"]);
    assert_eq!(code, 1, "a failing condition must exit 1");
    assert!(err.contains("error") && err.contains("condition fails"), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["near"]["holds"], true);
    assert_eq!(v["all_hold"], false, "λ₂ = 2 cannot reject |dΔh/dt| ≤ 5 (Moreno–Osorio)");
}

#[test]
fn check_gains_tde_condition_with_delay() {
    // Scale 1 of the model-free M̄ on the SREx nominal: μ_max ≈ 2.7 over the workspace, so
    // even d = 0 fails; the recommended scale passes, aligned and unaligned.
    let (code, out, err) = mstfl(&["check-gains", "--delay-samples", "1", "--json"]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t = &v["tde"];
    assert_eq!(t["delay_samples"], 1);
    assert_eq!(t["aligned"], true);
    assert_eq!(t["condition"]["holds"], false);
    let k = t["recommended_scale"].as_f64().unwrap();
    let (lo, hi) = (t["stable_scale_range"][0].as_f64().unwrap(), t["stable_scale_range"][1].as_f64().unwrap());
    assert!(lo < k && k < hi && hi < 1.0, "{t}");
    let (code, out, err) = mstfl(&["check-gains", "--delay-samples", "1", "--m-bar-scale", &k.to_string()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("stable M-bar scale range") && out.contains("recommended M-bar scale") && out.contains("aligned"), "{out}");
    // Unaligned, the range shrinks: the aligned recommendation is outside it.
    let (code, out, _) = mstfl(&["check-gains", "--delay-samples", "1", "--tde-unaligned", "--m-bar-scale", &k.to_string(), "--json"]);
    assert_eq!(code, 1);
    let u: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(u["tde"]["aligned"], false);
    assert!(u["tde"]["stable_scale_range"][1].as_f64().unwrap() < k);
    // Bad values name the flag.
    for (args, want) in [
        (&["check-gains", "--delay-samples", "9"][..], "--delay-samples"),
        (&["check-gains", "--delay-samples", "1", "--m-bar-scale", "0"][..], "--m-bar-scale"),
        (&["check-gains", "--delay-samples", "1", "--tde-margin", "1"][..], "--tde-margin"),
        (&["check-gains", "--delay-samples", "1", "--tde-cutoff", "nan"][..], "--tde-cutoff"),
        (&["check-gains", "--delay-samples=-1"][..], "--delay-samples"),
    ] {
        let (code, _, err) = mstfl(args);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(want) && !err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn check_gains_perturbation_from_a_simulated_log() {
    let dir = concat!(env!("CARGO_TARGET_TMPDIR"), "/cli-perturbation");
    let _ = std::fs::remove_dir_all(dir);
    let (code, _, err) = mstfl(&["simulate", "--duration", "1.0", "--plant", "analytic", "--out", dir]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).find(|p| p.extension().is_some_and(|e| e == "csv")).expect("a CSV log");
    let csv = csv.to_str().unwrap();
    let (code, out, err) = mstfl(&["check-gains", "--perturbation-from", csv, "--json"]);
    assert!(code == 0 || code == 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let p = &v["perturbation_from"];
    let l = p["delta2"].as_f64().unwrap();
    assert!(l.is_finite() && l > 0.0 && p["samples"].as_u64().unwrap() > 100, "{p}");
    assert_eq!(v["input"]["disturbance_rate"].as_f64().unwrap(), l, "the estimate is the δ₂ of the robust check");
    assert_eq!(p["h_hat_rate_max"].as_array().unwrap().len(), 7);
    // Independent recomputation of the estimate from the file.
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let ti = header.iter().position(|h| *h == "t").unwrap();
    let hi: Vec<usize> = (0..7).map(|j| header.iter().position(|h| *h == format!("h_hat_{j}")).unwrap()).collect();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let mut want = 0.0f64;
    for k in 1..rows.len() {
        if rows[k][ti] >= rows[0][ti] + 0.5 {
            for &c in &hi {
                want = want.max((rows[k][c] - rows[k - 1][c]).abs() / (rows[k][ti] - rows[k - 1][ti]));
            }
        }
    }
    assert_eq!(l, want);
    // Conflicts and bad files fail cleanly, naming the file and the column.
    let (code, _, err) = mstfl(&["check-gains", "--perturbation-from", csv, "--disturbance-rate", "1"]);
    assert_eq!(code, 2, "{err}");
    let bad = concat!(env!("CARGO_TARGET_TMPDIR"), "/cli-perturbation/bad.csv");
    for (content, want) in [("t,q_0\n0,1\n", "h_hat_0"), ("x,h_hat_0\n0,1\n", "`t`"), ("t,h_hat_0\n0,1\n0.6,abc\n", "line 3, column `h_hat_0`"), ("t,h_hat_0\n0,1\n0.6,inf\n", "not finite"), ("t,h_hat_0\n0,1\n0.1,2\n", "too short"), ("", "empty")] {
        std::fs::write(bad, content).unwrap();
        let (code, _, err) = mstfl(&["check-gains", "--perturbation-from", bad]);
        assert_eq!(code, 1, "{content:?}: {err}");
        assert!(err.contains("bad.csv") && err.contains(want) && !err.contains("panicked"), "{content:?}: {err}");
    }
    let (code, _, err) = mstfl(&["check-gains", "--perturbation-from", "/nonexistent/run.csv"]);
    assert_eq!(code, 1);
    assert!(err.contains("run.csv") && err.contains("cannot read"), "{err}");
}

#[test]
fn simulate_json_and_export_urdf() {
    let (code, out, err) = mstfl(&["simulate", "--duration", "0.2", "--plant", "analytic", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["controller"], "MSTFLTDC");
    assert!(v["rms_error_rad"].as_f64().unwrap() < 1e-3);
    let (code, out, _) = mstfl(&["export-urdf", "--subject", "A"]);
    assert_eq!(code, 0);
    let imported = srex_model::Model::<f64, 7>::from_urdf_str(&out, "base_link", "tool").expect("the exported URDF imports");
    let want = srex_model::srex(&srex_model::SrexParams { subject: Some(srex_model::Subject::A), ..Default::default() });
    assert!((imported.total_mass() - want.total_mass()).abs() < 1e-9, "exported mass {} vs model {}", imported.total_mass(), want.total_mass());
}
