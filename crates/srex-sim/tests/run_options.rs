//! `run_with`: the observer sees every sample in order and can stop the run, the cancel flag
//! stops it, `record: false` keeps no samples; a stopped run says where it stopped.

use srex_model::Subject;
use srex_sim::*;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

fn setup() -> (RunConfig, TriangleTask<7>) {
    let mut cfg = RunConfig::paper(Subject::A, ControllerSpec::Tdc(ControllerSpec::baseline_pd()), 3);
    cfg.plant = PlantKind::Analytic;
    cfg.duration_s = Some(0.5);
    let task = TriangleTask::new(&cfg.truth.nominal(), TriangleTaskConfig::srex_default());
    (cfg, task)
}

#[test]
fn the_observer_sees_what_is_recorded_and_can_stop_the_run() {
    let (cfg, task) = setup();
    let full = run(&cfg, &task).unwrap();
    assert_eq!(full.stopped_at, None);
    let mut seen = Vec::new();
    let mut obs = |s: &Sample<'_, 7>| {
        seen.push((s.t, s.tau));
        if seen.len() == 100 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    };
    let r = run_with(&cfg, &task, RunOptions { observer: Some(&mut obs), ..RunOptions::default() }).unwrap();
    assert_eq!(seen.len(), 100);
    assert_eq!(r.recording.len(), 100);
    assert_eq!(r.stopped_at, Some(99.0 * cfg.sample_period_s));
    // The first 100 samples are those of the complete run, bit for bit.
    for (k, (t, tau)) in seen.iter().enumerate() {
        assert_eq!((*t, *tau), (full.recording.t[k], full.recording.tau[k]));
    }
}

#[test]
fn a_set_cancel_flag_stops_after_one_sample_and_record_false_keeps_nothing() {
    let (cfg, task) = setup();
    let cancel = AtomicBool::new(true);
    let r = run_with(&cfg, &task, RunOptions { cancel: Some(&cancel), ..RunOptions::default() }).unwrap();
    assert_eq!((r.recording.len(), r.stopped_at), (1, Some(0.0)));

    let mut n = 0usize;
    let mut count = |_: &Sample<'_, 7>| {
        n += 1;
        ControlFlow::Continue(())
    };
    let r = run_with(&cfg, &task, RunOptions { observer: Some(&mut count), record: false, ..RunOptions::default() }).unwrap();
    assert!(r.recording.is_empty() && r.stopped_at.is_none());
    assert_eq!(n, cfg.steps_for(0.5).unwrap());
    assert!(r.metrics.rms_error_rad.is_nan());

    cancel.store(true, Ordering::Relaxed);
    let rs = run_many_with(&[cfg.clone(), cfg], &task, 1, &|_, _| {}, Some(&cancel));
    assert!(rs.iter().all(|r| r.is_err()), "no run starts once cancelled");
}
