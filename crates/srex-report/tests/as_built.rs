//! The `srex` reproduction's machinery on short runs: the grid holds every published tuned
//! setup, the budgets reject what they should, the dominance check, and a short end-to-end
//! run that writes its files.

use srex_model::Subject;
use srex_report::as_built::*;
use srex_sim::{ControllerSetup, ControllerSpec, NominalSpec, PlantKind, RunConfig, run};

#[test]
fn published_tuned_setups_are_points_of_the_grid() {
    let grid = tuning_grid();
    for fam in FAMILIES {
        let t = tuned_setup(fam).unwrap_or_else(|| panic!("no tuned setup for {fam}"));
        assert!(grid.iter().any(|(f, s)| *f == fam && *s == t), "{fam}: {} is not in the sweep", t.label());
    }
    assert_eq!(tuned_setup("nope"), None);
}

#[test]
fn budgets_reject_the_paper_configuration_on_srex_and_accept_a_tuned_baseline() {
    let task = srex_report::reproduce::task_at_speed(1).unwrap();
    let mut bad = RunConfig::srex(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
    bad.plant = PlantKind::Analytic;
    let r = run(&bad, &task).unwrap();
    assert!(!admissible(&r, &rms_torque_per_joint(&r)), "MSTFLTDC at M̄ × 1 with eq. 17 as printed oscillates on srex");
    let good = tuned_setup("TDC").unwrap().apply(bad);
    let r = run(&good, &task).unwrap();
    assert!(r.stable(), "{:?}", r.stability().describe());
    assert!(admissible(&r, &rms_torque_per_joint(&r)), "chattering {:?}", r.metrics.chattering_per_joint_rel);
}

#[test]
fn short_srex_reproduction_runs_and_writes_its_files() {
    let opts = SrexOptions { duration_s: Some(0.4), plant: PlantKind::Analytic, subjects: vec![("A".into(), Subject::A)], speeds: vec![1], ..SrexOptions::default() };
    let rec = recommended(1).unwrap();
    assert!(matches!(rec.nominal, NominalSpec::ModelFree { scale } if scale > 0.0 && scale < 1.0));
    assert_eq!((rec.tde_delay_samples, rec.tde_velocity), (1, mstfl_core::TdeVelocity::PositionDifference));
    let rep = reproduce_srex(&opts, rec, &|_| {}).unwrap();
    assert_eq!(rep.sweep.len(), tuning_grid().len() + 1);
    assert!(rep.rows.iter().any(|r| r.label.contains("recommended")));
    assert_eq!(rep.change.len(), 4);
    assert!(!rep.robust.is_empty());
    let dir = std::env::temp_dir().join(format!("srex-report-as-built-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut run_dir = srex_report::run_dir::RunDir::create(&dir, false, "test", serde_json::json!({})).unwrap();
    let root = run_dir.root().to_path_buf();
    write_srex_files(&rep, &mut run_dir, &root).unwrap();
    let listed: Vec<String> = run_dir.files().map(|f| f.path.clone()).collect();
    for f in ["figures/srex_pareto.png", "figures/srex_robustness_delay_error.png", "figures/srex_robustness_encoder_chattering.png"] {
        assert!(dir.join(f).is_file(), "{f} missing");
        assert!(listed.iter().any(|l| l == f), "{f} is not recorded for the manifest");
    }
    run_dir.finish(srex_report::run_dir::Status::Complete, serde_json::json!({})).unwrap();
    srex_report::run_dir::Manifest::read(&dir).unwrap().verify(&dir).unwrap();
    let json = metrics_json(&rep).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v["table"].is_array() && v["controller_change"].is_array() && v["robustness"].is_array());
    let table = srex_table(&rep, &rec, 1.0, &opts);
    assert!(table.contains("against the paper's experiment") && table.contains("Tuning sweep"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A point dominates only when it is at least as good on both axes and better on one, and
/// MSTFLTDC's own families never count as baselines.
#[test]
fn dominance_is_strict_and_ignores_mstfltdc_families() {
    let task = srex_report::reproduce::task_at_speed(1).unwrap();
    let mut cfg = RunConfig::paper(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
    cfg.plant = PlantKind::Analytic;
    cfg.duration_s = Some(0.3);
    let r = run(&cfg, &task).unwrap();
    let mk = |family: &str, e: f64, c: f64| {
        let mut m = r.metrics.clone();
        m.rms_error_rad = e;
        m.chattering_max_rel = c;
        SweepPoint::new(family, &ControllerSetup::of(&cfg), m, [0.0; 7], true, true)
    };
    let me = mk(RECOMMENDED_FAMILY, 0.02, 0.05);
    let pts = vec![mk("TDC", 0.02, 0.05), mk("TDC", 0.019, 0.05), mk("STSMC RNEA", 0.03, 0.01), mk("MSTFLTDC tuned gains", 0.001, 0.001)];
    let d = dominating(&pts, &me);
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].metrics.rms_error_rad, 0.019);
}
