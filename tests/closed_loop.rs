//! Short closed-loop scenarios on the rapier plant (the reproduction's setting: parameter
//! error, the subject's arm unknown to the nominal, friction, disturbance, encoder), with
//! tracking bounds, determinism by seed and the MCAP round trip.

use mstfl_core::{MstflGains, StsmcGains};
use srex_model::Subject;
use srex_report::reproduce::default_task;
use srex_report::{McapOptions, read_mcap, write_mcap};
use srex_sim::{ControllerSpec, NominalSpec, PlantKind, RunConfig, RunResult, run};

fn short(spec: ControllerSpec, subject: Subject, seed: u64, secs: f64) -> RunResult {
    let mut cfg = RunConfig::paper(subject, spec, seed);
    cfg.duration_s = Some(secs);
    run(&cfg, &default_task()).unwrap()
}

#[test]
fn mstfltdc_tracks_the_triangle_on_rapier_for_both_subjects() {
    for subject in [Subject::A, Subject::B] {
        let r = short(ControllerSpec::Mstfltdc(MstflGains::paper()), subject, 3, 2.0);
        let m = &r.metrics;
        println!("MSTFLTDC {subject:?}: {m:?}");
        assert!(r.stable(), "fault: {:?}", r.fault);
        // Paper: max joint error 2–3°; here well below.
        assert!(m.max_error_rad < 3f64.to_radians(), "max error {} rad, want < 3°", m.max_error_rad);
        assert!(m.rms_error_rad < 1e-3, "RMS error {} rad, want < 1e-3", m.rms_error_rad);
        assert!(m.rms_error_cartesian_m < 5e-4, "Cartesian RMS {} m, want < 0.5 mm", m.rms_error_cartesian_m);
        assert!(m.chattering < 0.1, "chattering {}", m.chattering);
    }
}

#[test]
fn stsmc_with_table1_gains_does_not_track_and_mstfltdc_with_rnea_nominal_does() {
    let st = short(ControllerSpec::Stsmc(StsmcGains::paper()), Subject::A, 3, 2.0);
    let ms = short(ControllerSpec::Mstfltdc(MstflGains::paper()), Subject::A, 3, 2.0);
    assert!(st.metrics.rms_error_rad > 20.0 * ms.metrics.rms_error_rad, "STSMC {} vs MSTFLTDC {}", st.metrics.rms_error_rad, ms.metrics.rms_error_rad);
    let mut cfg = RunConfig::paper(Subject::A, ControllerSpec::Mstfltdc(MstflGains::paper()), 3);
    cfg.nominal = NominalSpec::Rnea;
    cfg.duration_s = Some(2.0);
    let rb = run(&cfg, &default_task()).unwrap();
    println!("model-based MSTFLTDC: {:?}", rb.metrics);
    assert!(rb.stable() && rb.metrics.rms_error_rad < 1e-3);
}

#[test]
fn rapier_and_analytic_plants_give_the_same_closed_loop() {
    let mut cfg = RunConfig::paper(Subject::B, ControllerSpec::Mstfltdc(MstflGains::paper()), 5);
    cfg.duration_s = Some(1.0);
    let a = run(&cfg, &default_task()).unwrap();
    cfg.plant = PlantKind::Analytic;
    let b = run(&cfg, &default_task()).unwrap();
    let dq = a.recording.q.iter().zip(&b.recording.q).map(|(x, y)| (x - y).amax()).fold(0.0, f64::max);
    println!("max |q_rapier − q_analytic| over 1 s = {dq:.2e} rad; RMS errors {:.3e} / {:.3e}", a.metrics.rms_error_rad, b.metrics.rms_error_rad);
    // Both are first/fourth-order integrators of the same dynamics under the same feedback.
    assert!(dq < 2e-4, "plants disagree by {dq} rad");
}

#[test]
fn runs_are_deterministic_by_seed() {
    let spec = ControllerSpec::Mstfltdc(MstflGains::paper());
    let a = short(spec, Subject::A, 11, 0.5);
    let b = short(spec, Subject::A, 11, 0.5);
    let c = short(spec, Subject::A, 12, 0.5);
    assert!(a.recording.tau == b.recording.tau && a.recording.q == b.recording.q, "same seed must be bit-for-bit equal");
    assert!(a.recording.tau != c.recording.tau, "another seed must change the run");
}

#[test]
fn mcap_round_trip_of_a_run() {
    let r = short(ControllerSpec::Mstfltdc(MstflGains::paper()), Subject::A, 1, 0.25);
    let mut buf = std::io::Cursor::new(Vec::new());
    let n = write_mcap(&r.recording, None, &mut buf, &McapOptions::default()).unwrap();
    let msgs = read_mcap(buf.get_ref()).unwrap();
    assert_eq!(msgs.len() as u64, n);
    let torque: Vec<_> = msgs.iter().filter(|m| m.topic == "/torque").collect();
    assert_eq!(torque.len(), r.recording.len(), "one /torque message per control step");
    for (k, m) in torque.iter().enumerate().step_by(37) {
        let cmd: Vec<f64> = m.data["tau"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(cmd.as_slice(), r.recording.tau[k].as_slice(), "sample {k}");
        assert_eq!(m.log_time_ns, (r.recording.t[k] * 1e9).round() as u64);
    }
    let meta = msgs.iter().find(|m| m.topic == "/metadata").expect("metadata");
    assert_eq!(meta.data["controller"], "MSTFLTDC");
    assert_eq!(meta.data["seed"], 1);
}
