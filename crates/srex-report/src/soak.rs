//! The soak of `mstfl soak`: one long closed-loop run with random faults, nothing recorded,
//! statistics streamed from every sample, the process's memory sampled as it goes.
//!
//! # Setup
//!
//! The fault campaign's run ([`crate::faults::base_config`]: `srex` profile, analytic plant,
//! the recommended MSTFLTDC built for deployment, the measured clock) on the triangle task
//! looped lap after lap ([`Looped`]), with [`srex_sim::faults::RandomFaults`]: one fault of
//! [`srex_sim::faults::standard_faults`] after another, `U(0.5, 1.5) · mean_interval_s` apart
//! (default [`MEAN_INTERVAL_S`]), from [`FIRST_FAULT_S`] on; the runner resets a latched
//! controller 0.1 s after a fault ended. `RunOptions { record: false }`: no sample is kept.
//!
//! # What is measured (streaming, per sample)
//!
//! - non-finite values in the true and measured state, the command and every controller term;
//! - `max |·|` of every controller term ([`mstfl_core::Output::TERM_NAMES`]: the integral
//!   state `w`, `ĥ`, `v`, …), of the command, and of the joint error `q − q_d` (°), over the
//!   run and over its last [`SoakOptions::rss_every_s`] (the state at the end is as bounded
//!   as at the start);
//! - the supervision's counts (events, latches, resets, faults injected) from the run;
//! - the resident set size (`VmRSS` of `/proc/self/status`, KiB; Linux) every
//!   [`SoakOptions::rss_every_s`] of simulated time and at the end. **Flat memory**: the last
//!   sample minus the first (at `rss_every_s`) `≤` [`RSS_GROWTH_BOUND_KIB`].

use mstfl_core::Output;
use serde::Serialize;
use srex_model::Subject;
use srex_sim::faults::{FaultConfig, RandomFaults, SupervisionCounts};
use srex_sim::{ConfigError, ControllerClock, N, PlantKind, Reference, RunOptions, Sample, Trajectory, TriangleTask, run_with};
use std::fmt::Write as _;
use std::ops::ControlFlow;

/// Default mean interval between random faults, s.
pub const MEAN_INTERVAL_S: f64 = 5.0;
/// Earliest onset of the first random fault, s (after the reaching transient).
pub const FIRST_FAULT_S: f64 = 3.0;
/// Largest accepted growth of the resident set between its first and last sample, KiB (the
/// supervision log's bounded entries, `srex_sim::faults::MAX_LOG_ENTRIES` ≈ 10 000 × 64 B,
/// fit many times).
pub const RSS_GROWTH_BOUND_KIB: i64 = 8 * 1024;

/// A task repeated lap after lap: `reference(t) = task.reference(t mod lap)`, for `duration` s.
/// The triangle starts and ends at rest at its first vertex; its joint reference closes to
/// 4·10⁻⁶ rad (the CLIK's residual, below the SREx's encoder count of 3·10⁻⁵ rad), so the
/// wrap is no step for the controller.
pub struct Looped<'a> {
    /// The lap.
    pub task: &'a TriangleTask<N>,
    /// Total duration, s.
    pub duration_s: f64,
}

impl Trajectory<N> for Looped<'_> {
    fn reference(&self, t: f64) -> Reference<N> {
        self.task.reference(t.rem_euclid(self.task.duration()))
    }
    fn duration(&self) -> f64 {
        self.duration_s
    }
    fn cartesian(&self, t: f64) -> Option<nalgebra::Vector3<f64>> {
        self.task.cartesian(t.rem_euclid(self.task.duration()))
    }
}

/// Options of [`soak`].
#[derive(Clone, Debug)]
pub struct SoakOptions {
    /// Simulated time, s (default 3600).
    pub duration_s: f64,
    /// Master seed (default 1).
    pub seed: u64,
    /// Mean interval between random faults, s (default [`MEAN_INTERVAL_S`]).
    pub mean_interval_s: f64,
    /// Subject (default A).
    pub subject: Subject,
    /// Physics (default analytic).
    pub plant: PlantKind,
    /// Memory sample period, s of simulated time (default 60).
    pub rss_every_s: f64,
}

impl Default for SoakOptions {
    fn default() -> Self {
        Self { duration_s: 3600.0, seed: 1, mean_interval_s: MEAN_INTERVAL_S, subject: Subject::A, plant: PlantKind::Analytic, rss_every_s: 60.0 }
    }
}

/// A maximum over the whole run and over its last memory interval.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Extent {
    /// Signal name ([`Output::TERM_NAMES`], `"tau"`, `"error_deg"`).
    pub name: String,
    /// `max |·|` over the run.
    pub max: f64,
    /// `max |·|` over the last interval.
    pub max_last_interval: f64,
}

/// What the soak measured (module docs).
#[derive(Clone, Debug, Serialize)]
pub struct SoakReport {
    /// Requested simulated time, s.
    pub duration_s: f64,
    /// Seed.
    pub seed: u64,
    /// Mean interval between faults, s.
    pub mean_interval_s: f64,
    /// Samples run.
    pub samples: u64,
    /// Samples with a non-finite value.
    pub non_finite_samples: u64,
    /// Time of the first, s.
    pub first_non_finite_s: Option<f64>,
    /// Extents of the controller terms, the command (N·m) and the joint error (°).
    pub extents: Vec<Extent>,
    /// The supervision's counts.
    pub counts: SupervisionCounts,
    /// Supervision log entries not kept (beyond `srex_sim::faults::MAX_LOG_ENTRIES`).
    pub log_entries_dropped: u64,
    /// `(simulated time s, VmRSS KiB)` every `rss_every_s` (empty where `/proc` is not readable).
    pub rss_kib: Vec<(f64, i64)>,
    /// Last RSS sample minus the first, KiB.
    pub rss_growth_kib: Option<i64>,
    /// Wall time, s.
    pub wall_s: f64,
}

impl SoakReport {
    /// The extent called `name`.
    pub fn extent(&self, name: &str) -> Option<&Extent> {
        self.extents.iter().find(|e| e.name == name)
    }
}

/// The resident set size of this process, KiB (`VmRSS` of `/proc/self/status`), if readable.
pub fn rss_kib() -> Option<i64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

struct Stream {
    names: Vec<String>,
    max: Vec<f64>,
    max_interval: Vec<f64>,
    max_last: Vec<f64>,
    non_finite: u64,
    first_non_finite: Option<f64>,
    samples: u64,
    next_rss_s: f64,
    /// Samples up to the last closed interval.
    intervals_samples: u64,
    rss: Vec<(f64, i64)>,
}

/// Runs the soak; `progress(t)` is called every `rss_every_s` of simulated time and at the
/// end (`t` in s).
pub fn soak(opts: &SoakOptions, progress: &mut (dyn FnMut(f64) + Send)) -> Result<SoakReport, ConfigError> {
    if !(opts.rss_every_s.is_finite() && opts.rss_every_s > 0.0) {
        return Err(ConfigError::new("rss_every_s", format!("must be finite and > 0 (got {})", opts.rss_every_s)));
    }
    let campaign = crate::faults::CampaignOptions { seed: opts.seed, plant: opts.plant, duration_s: opts.duration_s, ..Default::default() };
    let mut cfg = crate::faults::base_config(opts.subject, &campaign)?;
    cfg.faults = FaultConfig {
        clock: ControllerClock::Measured,
        random: Some(RandomFaults { mean_interval_s: opts.mean_interval_s, start_s: FIRST_FAULT_S }),
        operator: Some(srex_sim::faults::Operator::default()),
        ..FaultConfig::none()
    };
    cfg.validate()?;
    let lap = crate::reproduce::task_at_speed(1)?;
    let task = Looped { task: &lap, duration_s: opts.duration_s };
    let mut names: Vec<String> = Output::<f64, N>::TERM_NAMES.iter().map(|s| s.to_string()).collect();
    names.push("tau".into());
    names.push("error_deg".into());
    let n = names.len();
    let mut st = Stream { names, max: vec![0.0; n], max_interval: vec![0.0; n], max_last: vec![0.0; n], non_finite: 0, first_non_finite: None, samples: 0, next_rss_s: opts.rss_every_s, intervals_samples: 0, rss: Vec::new() };
    let t0 = std::time::Instant::now();
    let every = opts.rss_every_s;
    let mut observer = |s: &Sample<'_, N>| {
        st.samples += 1;
        let finite = [s.q, s.qd, s.meas.q, s.meas.qd, s.tau].iter().chain(s.terms.iter()).all(|v| v.iter().all(|x| x.is_finite()));
        if !finite {
            st.non_finite += 1;
            st.first_non_finite.get_or_insert(s.t);
        }
        // Against the task (after an operator reset the controller tracks the re-entry blend).
        let error_deg = (s.q - task.reference(s.t).q).amax().to_degrees();
        for (j, v) in s.terms.iter().enumerate().take(n - 2) {
            st.max_interval[j] = st.max_interval[j].max(v.amax());
        }
        st.max_interval[n - 2] = st.max_interval[n - 2].max(s.tau.amax());
        st.max_interval[n - 1] = st.max_interval[n - 1].max(error_deg);
        if s.t + 0.5 * srex_sim::PAPER_SAMPLE_PERIOD_S >= st.next_rss_s {
            for j in 0..n {
                st.max[j] = st.max[j].max(st.max_interval[j]);
            }
            st.max_last = std::mem::replace(&mut st.max_interval, vec![0.0; n]);
            st.intervals_samples = st.samples;
            if let Some(kib) = rss_kib() {
                st.rss.push((st.next_rss_s, kib));
            }
            progress(st.next_rss_s);
            st.next_rss_s += every;
        }
        ControlFlow::Continue(())
    };
    let r = run_with(&cfg, &task, RunOptions { observer: Some(&mut observer), record: false, ..RunOptions::default() })?;
    // The end closes the open interval (the tail after the last full one).
    if st.samples > st.intervals_samples {
        for j in 0..n {
            st.max[j] = st.max[j].max(st.max_interval[j]);
        }
        st.max_last = std::mem::take(&mut st.max_interval);
        if let Some(kib) = rss_kib() {
            st.rss.push((opts.duration_s, kib));
        }
        progress(opts.duration_s);
    }
    let extents = (0..n).map(|j| Extent { name: st.names[j].clone(), max: st.max[j], max_last_interval: st.max_last[j] }).collect();
    let rss_growth_kib = match (st.rss.first(), st.rss.last()) {
        (Some(a), Some(b)) if st.rss.len() >= 2 => Some(b.1 - a.1),
        _ => None,
    };
    Ok(SoakReport {
        duration_s: opts.duration_s,
        seed: opts.seed,
        mean_interval_s: opts.mean_interval_s,
        samples: st.samples,
        non_finite_samples: st.non_finite,
        first_non_finite_s: st.first_non_finite,
        extents,
        counts: r.supervision.counts,
        log_entries_dropped: r.supervision.entries_dropped,
        rss_kib: st.rss,
        rss_growth_kib,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// The report as Markdown.
pub fn report(r: &SoakReport) -> String {
    let mut s = String::new();
    let c = &r.counts;
    let _ = writeln!(s, "Soak: {} s simulated ({} samples), seed {}, a random fault every {} s on average, {:.0} s wall.", r.duration_s, r.samples, r.seed, r.mean_interval_s, r.wall_s);
    let _ = writeln!(s);
    let _ = writeln!(s, "- faults injected: {}; supervision: {} rejected (early {}, jump {}, stale {}), {} late, {} latches ({} latched steps), {} operator resets, {} missed calls", c.injected, c.early + c.jump + c.stale, c.early, c.jump, c.stale, c.late, c.latches, c.latched_steps, c.resets, c.missed_calls);
    let _ = writeln!(s, "- non-finite samples: {}{}", r.non_finite_samples, r.first_non_finite_s.map_or(String::new(), |t| format!(" (first at {t} s)")));
    let rss = match (r.rss_kib.first(), r.rss_kib.last(), r.rss_growth_kib) {
        (Some(a), Some(b), Some(g)) => format!("{} KiB at {} s, {} KiB at {} s: growth {g} KiB (bound {RSS_GROWTH_BOUND_KIB} KiB)", a.1, a.0, b.1, b.0),
        _ => "not measured (no /proc or fewer than two samples)".into(),
    };
    let _ = writeln!(s, "- resident memory: {rss}");
    let _ = writeln!(s);
    let _ = writeln!(s, "| signal | max \\|·\\| over the run | over the last interval |");
    let _ = writeln!(s, "|---|---:|---:|");
    for e in &r.extents {
        let _ = writeln!(s, "| {} | {:.4e} | {:.4e} |", e.name, e.max, e.max_last_interval);
    }
    s
}
