//! Figures: render every per-run figure and the helpers to PNG and check the files.

#[path = "../../srex-sim/tests/common/mod.rs"]
mod common;

use common::*;
use srex_model::{SrexParams, Subject};
use srex_report::plots::*;
use srex_sim::*;
use std::path::PathBuf;

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("srex-sim-figures");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn run_figures_render() {
    let tc = TruthConfig { params: SrexParams { subject: Some(Subject::A), ..SrexParams::default() }, error: ParameterError::default() };
        let tc_seed: u64 = 3;
    let truth = tc.true_model(tc_seed);
    let nominal = tc.nominal();
    let mut cfg = TriangleTaskConfig::srex_default();
    cfg.lap_s = 6.0;
    let task = TriangleTask::new(&nominal, cfg);
    let loads = loads_from_model(&truth, Friction::srex_default(), &DisturbanceConfig::srex_default(), 5);
    let mut plant = RapierPlant::new(&truth, loads, RapierOptions::default());
    let rec = run_ctc(&mut plant, &nominal, &task, SensorConfig::default(), 0, 6.0, 400.0, 40.0);
    let files = run_figures(&rec, &out_dir(), "ctc_A", "CTC (test), subject A").unwrap();
    for f in &files {
        let len = std::fs::metadata(f).unwrap().len();
        println!("{} ({len} bytes)", f.display());
        assert!(len > 10_000, "{} looks empty", f.display());
    }
    let e: Vec<f64> = rec.joint_error().iter().map(|e| e.norm()).collect();
    let tau0: Vec<f64> = rec.tau.iter().map(|t| t[0]).collect();
    time_plot(&out_dir().join("time_plot.png"), "Generic time plot", "value (mixed units)", &rec.t, &[("|e| (rad)", &e), ("tau_1 (N·m)", &tau0)]).unwrap();
    let pts: Vec<ScatterPoint> = (1..8).map(|i| ScatterPoint { x: 0.01 * i as f64, y: 0.5 / i as f64, label: format!("λ1={}", 10 * i) }).collect();
    let star = ScatterPoint { x: 0.02, y: 0.05, label: "MSTFLTDC".into() };
    scatter_plot(&out_dir().join("scatter.png"), "Pareto front (test data)", "joint RMS error (rad)", "chattering index (-)", &pts, Some(&star), false, true).unwrap();
}

#[test]
fn minmax_decimation_keeps_every_excursion() {
    // 10 000 samples of a ±1 square wave at 2 samples per period with one spike of 5 at k = 7777.
    let x: Vec<f64> = (0..10_000).map(|k| k as f64).collect();
    let mut y: Vec<f64> = (0..10_000).map(|k| if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
    y[7777] = 5.0;
    let d = minmax_decimate(&x, &y, 100);
    assert!(d.len() <= 200, "two points per column: {}", d.len());
    assert!(d.iter().any(|p| p.1 == 5.0 && p.0 == 7777.0), "the spike survives");
    assert!(d.iter().filter(|p| p.1 == -1.0).count() >= 99, "every column keeps its minimum");
    assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "time order");
    // short inputs unchanged, NaN dropped
    assert_eq!(minmax_decimate(&[0.0, 1.0, 2.0], &[1.0, f64::NAN, 3.0], 100), vec![(0.0, 1.0), (2.0, 3.0)]);
}

#[test]
fn task_plane_of_the_default_triangle_is_y_z() {
    let task = TriangleTask::new(&TruthConfig::with_subject(Subject::A).nominal(), TriangleTaskConfig::srex_default());
    let pts: Vec<nalgebra::Vector3<f64>> = (0..300).filter_map(|k| task.cartesian(k as f64 * 0.05)).collect();
    assert!(pts.len() > 100);
    assert_eq!(task_plane_axes(&pts), (1, 2));
    // a circle in the X–Y plane
    let c: Vec<nalgebra::Vector3<f64>> = (0..100).map(|k| nalgebra::Vector3::new((k as f64 * 0.1).cos(), (k as f64 * 0.1).sin(), 0.3)).collect();
    assert_eq!(task_plane_axes(&c), (0, 1));
}

#[test]
fn overlay_robustness_and_reaching_figures_render() {
    let d = out_dir();
    let task = TriangleTask::new(&TruthConfig::with_subject(Subject::A).nominal(), TriangleTaskConfig::srex_default());
    let mut cfg = RunConfig::paper(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
    cfg.duration_s = Some(2.0);
    let m = run(&cfg, &task).unwrap();
    cfg.controller = ControllerSpec::stsmc_paper();
    let s = run(&cfg, &task).unwrap();
    let files = [d.join("overlay.png"), d.join("robustness.png"), d.join("reaching_tde.png"), d.join("groups.png")];
    torque_overlay(&files[0], "MSTFLTDC vs STSMC (test)", &[("MSTFLTDC", &m.recording), ("STSMC", &s.recording)], &[0, 3, 99], Some((0.5, 1.5))).unwrap();
    let x = [0.0, 1.0, 2.0, 3.0];
    robustness_figure_marked(
        &files[1],
        "error against delay (test data)",
        "transport delay (samples)",
        "joint RMS error (rad)",
        &x,
        &[("MSTFLTDC", vec![1e-4, 2e-4, f64::NAN, 0.4]), ("STSMC", vec![3e-4, 3e-4, 4e-4, 5e-4])],
        &[vec![false, false, false, true]],
        false,
        true,
    )
    .unwrap();
    reaching_and_tde(&m.recording, &files[2], "Q and h_hat (test)").unwrap();
    let g = [
        ScatterGroup { legend: "sweep".into(), points: (1..6).map(|i| ScatterPoint { x: i as f64, y: i as f64, label: format!("p{i}") }).collect(), color: MEASURED, marker: Marker::Dot },
        ScatterGroup { legend: "TDC".into(), points: vec![ScatterPoint { x: 5.0, y: 1.0, label: "TDC".into() }], color: PALETTE[2], marker: Marker::Square },
    ];
    scatter_groups(&files[3], "groups (test)", "x", "y", &g, true, true).unwrap();
    for f in &files {
        let len = std::fs::metadata(f).unwrap().len();
        assert!(len > 10_000, "{} looks empty ({len} bytes)", f.display());
    }
}
