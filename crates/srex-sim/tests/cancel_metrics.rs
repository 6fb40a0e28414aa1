//! A run stopped by the cancel flag is abandoned: it returns at once with its recording and
//! NaN metrics (not the seconds the metrics of a long recording take); a run an observer
//! stops keeps its metrics.

use srex_model::Subject;
use srex_sim::*;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

fn setup() -> (RunConfig, TriangleTask<7>) {
    let mut cfg = RunConfig::paper(Subject::A, ControllerSpec::Tdc(ControllerSpec::baseline_pd()), 3);
    cfg.plant = PlantKind::Analytic;
    cfg.duration_s = Some(2.0);
    let task = TriangleTask::new(&cfg.truth.nominal(), TriangleTaskConfig::srex_default());
    (cfg, task)
}

#[test]
fn a_cancelled_run_keeps_its_samples_and_skips_the_metrics() {
    let (cfg, task) = setup();
    let full = run(&cfg, &task).unwrap();
    let cancel = AtomicBool::new(false);
    let mut n = 0usize;
    // The flag is set from the observer at sample 1000, as another thread would.
    let mut obs = |_: &Sample<'_, 7>| {
        n += 1;
        if n == 1000 {
            cancel.store(true, Ordering::Relaxed);
        }
        ControlFlow::Continue(())
    };
    let r = run_with(&cfg, &task, RunOptions { observer: Some(&mut obs), cancel: Some(&cancel), ..RunOptions::default() }).unwrap();
    assert_eq!(r.recording.len(), 1000);
    assert_eq!(r.stopped_at, Some(999.0 * cfg.sample_period_s));
    assert_eq!(&r.recording.tau[..], &full.recording.tau[..1000]);
    assert!(r.metrics.rms_error_rad.is_nan() && r.metrics.rms_torque_nm.is_nan() && r.metrics.chattering.is_nan());
    // The metrics, when wanted, from the recording.
    let tau_max = std::array::from_fn(|i| cfg.truth.nominal().limits()[i].tau_max);
    assert!(Metrics::of_recording(&r.recording, &tau_max, 0.0).rms_error_rad.is_finite());
}

#[test]
fn a_run_an_observer_stops_keeps_its_metrics() {
    let (cfg, task) = setup();
    let mut n = 0usize;
    let mut obs = |_: &Sample<'_, 7>| {
        n += 1;
        if n == 1000 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    };
    let r = run_with(&cfg, &task, RunOptions { observer: Some(&mut obs), ..RunOptions::default() }).unwrap();
    let tau_max = std::array::from_fn(|i| cfg.truth.nominal().limits()[i].tau_max);
    assert_eq!(r.recording.len(), 1000);
    // Debug: NaN fields (e.g. no oscillation period) compare equal as text.
    assert_eq!(format!("{:?}", r.metrics), format!("{:?}", Metrics::of_recording(&r.recording, &tau_max, 0.0)));
    assert!(r.metrics.rms_error_rad.is_finite());
}
