//! The fault campaign of `mstfl faults`: every fault of [`standard_faults`] on both subjects,
//! and the table of what the controller's supervision did about each.
//!
//! # Setup (stated before the campaign was run)
//!
//! The `srex` profile on the analytic plant (the sweeps' plant, cross-checked against rapier in
//! srex-sim's tests), the library's recommended MSTFLTDC configuration
//! ([`srex_sim::recommended_setup`], as in the `srex` reproduction) built for deployment
//! ([`RunConfig::deployment`]: torque-rate limit 1000 N·m/s, supervision at the 1.25 ms
//! period, 0.35 rad following-error limit, gravity-holding safe torque), the triangle task at
//! 1× for [`DURATION_S`], seed 1. Each fault is injected alone at [`ONSET_S`] (the reaching
//! transient from the profile's 5° start offset is over by then) with the measured clock; the
//! runner plays the operator ([`srex_sim::faults::Operator::default`]): it resets a latched
//! controller 0.1 s after the fault has ended and brings the reference back to the task from
//! where the arm is over 1 s ([`FaultConfig::injecting`]). The **baseline** of a subject is the
//! same run with the measured clock and no fault.
//!
//! # Columns, per (fault, subject), from the onset `t₀` to the end of the run
//!
//! - **detected**: the first supervision event (`Output::event`: a sample rejected and the
//!   torque held, or a late one) or latched fault (`Err`) at or after `t₀`, and whether the
//!   controller latched; **time to detect**: its time minus `t₀`, ms;
//! - **reaction**: rejected samples, late samples, latch episodes, operator resets;
//! - **max error**: `max_k,i |q_i − q_d,i|` of the true joint positions against the task's
//!   reference (not the operator's re-entry blend), °;
//! - **max |τ|**: of the commanded torque, N·m;
//! - **max |τ̇|**: `max |τ_k − τ_j| / dt_k` over successive controller calls `j < k` (`dt_k` the
//!   measured time between them: the rate the drive sees), N·m/s; **running**: the same over
//!   the calls that were neither latched nor the first after an operator reset (a latch
//!   switches to the safe torque in one period; a reset restarts the rate limit from zero);
//! - **recovered**: the error is back in the band (the baseline's max error over the same
//!   interval + [`RECOVERY_BAND_DEG`]) and stays there to the end, for at least
//!   [`RECOVERY_DWELL_S`], and the controller is not latched at the end; **time to recover**: from the end of the fault's window (the onset for
//!   a step change: count jump, payload) to the last time the error left the band (0 when it
//!   never did after the window), s.

use mstfl_core::{Fault, FaultKind, Signal};
use serde::Serialize;
use srex_model::Subject;
use srex_sim::faults::{FaultConfig, Injection, ScheduledFault, StepStatus, standard_faults};
use srex_sim::{ConfigError, ControllerClock, ControllerSpec, PlantKind, RunConfig, RunResult, Trajectory, recommended_setup, run_many};
use std::fmt::Write as _;

/// Onset of every fault, s.
pub const ONSET_S: f64 = 3.0;
/// Length of every run, s.
pub const DURATION_S: f64 = 8.0;
/// Width of the recovery band above the baseline's max error, °.
pub const RECOVERY_BAND_DEG: f64 = 0.5;
/// A run has recovered only if its error is in the band for at least this long before its end, s.
pub const RECOVERY_DWELL_S: f64 = 0.5;

/// Options of [`campaign`].
#[derive(Clone, Debug)]
pub struct CampaignOptions {
    /// Master seed.
    pub seed: u64,
    /// Physics (default analytic).
    pub plant: PlantKind,
    /// Worker threads.
    pub threads: usize,
    /// Subjects, with their labels.
    pub subjects: Vec<(String, Subject)>,
    /// The faults (default [`standard_faults`]).
    pub faults: Vec<Injection>,
    /// Onset, s (default [`ONSET_S`]).
    pub onset_s: f64,
    /// Run length, s (default [`DURATION_S`]).
    pub duration_s: f64,
}

impl Default for CampaignOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            plant: PlantKind::Analytic,
            threads: std::thread::available_parallelism().map_or(2, |n| n.get()),
            subjects: vec![("A".into(), Subject::A), ("B".into(), Subject::B)],
            faults: standard_faults().to_vec(),
            onset_s: ONSET_S,
            duration_s: DURATION_S,
        }
    }
}

/// One row of the table: one fault on one subject (module docs: the columns).
#[derive(Clone, Debug, Serialize)]
pub struct FaultRow {
    /// The fault's kind (`srex_sim::faults::INJECTION_KINDS`).
    pub kind: String,
    /// The fault's label with its parameters.
    pub fault: String,
    /// Subject label.
    pub subject: String,
    /// Onset as sampled, s.
    pub onset_s: f64,
    /// End of the fault's window, s.
    pub window_end_s: f64,
    /// The first event or latched fault at or after the onset, described.
    pub detected: Option<String>,
    /// Its time after the onset, ms.
    pub time_to_detect_ms: Option<f64>,
    /// Whether the controller latched.
    pub latched: bool,
    /// Samples rejected (early, jump, stale).
    pub rejected: u64,
    /// Samples reported late.
    pub late: u64,
    /// Latch episodes.
    pub latches: u64,
    /// Operator resets.
    pub resets: u64,
    /// Max joint error from the onset, °.
    pub max_error_deg: f64,
    /// Max commanded torque from the onset, N·m.
    pub max_tau_nm: f64,
    /// Max commanded torque rate from the onset, N·m/s.
    pub max_tau_rate_nm_s: f64,
    /// Max commanded torque rate from the onset over calls that were neither latched nor the
    /// first after an operator reset, N·m/s (what the rate limit bounds).
    pub max_tau_rate_running_nm_s: f64,
    /// The recovery band, °.
    pub band_deg: f64,
    /// Recovered (module docs).
    pub recovered: bool,
    /// Time to recover after the window's end, s.
    pub time_to_recover_s: Option<f64>,
    /// Every recorded signal finite.
    pub finite: bool,
}

/// The fault-free run of a subject.
#[derive(Clone, Debug, Serialize)]
pub struct Baseline {
    /// Subject label.
    pub subject: String,
    /// Max joint error from the onset, °.
    pub max_error_deg: f64,
    /// Max commanded torque from the onset, N·m.
    pub max_tau_nm: f64,
    /// Max commanded torque rate from the onset, N·m/s.
    pub max_tau_rate_nm_s: f64,
    /// Supervision events of the fault-free run (should be none).
    pub events: u64,
}

/// The campaign's results.
#[derive(Clone, Debug, Serialize)]
pub struct Campaign {
    /// [`srex_sim::ControllerSetup::label`] of the controller.
    pub controller: String,
    /// Seed.
    pub seed: u64,
    /// Plant name.
    pub plant: String,
    /// Onset, s.
    pub onset_s: f64,
    /// Run length, s.
    pub duration_s: f64,
    /// The fault-free runs.
    pub baselines: Vec<Baseline>,
    /// One row per (fault, subject), faults in order, subjects within.
    pub rows: Vec<FaultRow>,
}

impl CampaignOptions {
    /// Checks the options: `0 ≤ onset_s`, every fault's window plus [`RECOVERY_DWELL_S`] within
    /// `duration_s` (else recovery could not be judged), `threads ≥ 1`, at least one subject;
    /// errors name the option (`onset_s`, `faults[i]`, …).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.onset_s.is_finite() && self.onset_s >= 0.0) {
            return Err(ConfigError::new("onset_s", format!("must be finite and >= 0 (got {})", self.onset_s)));
        }
        if self.threads == 0 {
            return Err(ConfigError::new("threads", "must be at least 1"));
        }
        if self.subjects.is_empty() {
            return Err(ConfigError::new("subjects", "must not be empty"));
        }
        let period = srex_sim::PAPER_SAMPLE_PERIOD_S;
        for (i, f) in self.faults.iter().enumerate() {
            let end = ScheduledFault::new(self.onset_s, *f).end_s(period);
            if !(end + RECOVERY_DWELL_S <= self.duration_s) {
                return Err(ConfigError::new(format!("faults[{i}]"), format!("{} ends at {end} s: the run (duration_s = {} s) must last {RECOVERY_DWELL_S} s longer to judge recovery", f.label(), self.duration_s)));
            }
        }
        Ok(())
    }
}

/// The campaign's run configuration for `subject` (no faults yet; the measured clock).
pub fn base_config(subject: Subject, opts: &CampaignOptions) -> Result<RunConfig, ConfigError> {
    let c = RunConfig::srex(subject, ControllerSpec::mstfltdc_paper(), opts.seed);
    let mut c = recommended_setup(&c)?.apply(c);
    c.plant = opts.plant;
    c.deployment = true;
    c.duration_s = Some(opts.duration_s);
    c.faults = FaultConfig { clock: ControllerClock::Measured, ..FaultConfig::none() };
    Ok(c)
}

/// Number of runs of [`campaign`] (for a progress bar).
pub fn run_count(opts: &CampaignOptions) -> usize {
    opts.subjects.len() * (opts.faults.len() + 1)
}

/// A short description of a supervision fault, e.g. `"stale frame"`, `"jump on joint 3"`,
/// `"q̇ out of range on joint 3"`.
pub fn describe(f: &Fault) -> String {
    let on = f.joint.map_or(String::new(), |j| format!(" on joint {j}"));
    let signal = match f.signal {
        Signal::Position => "q",
        Signal::Velocity => "q̇",
        Signal::DesiredPosition => "q_d",
        Signal::DesiredVelocity => "q̇_d",
        Signal::DesiredAcceleration => "q̈_d",
        Signal::Dt => "dt",
        Signal::Nominal => "nominal model",
        Signal::TrackingError => "following error",
    };
    match f.kind {
        FaultKind::Jump => format!("jump{on}"),
        FaultKind::Stale => "stale frame".into(),
        FaultKind::Early => "early sample".into(),
        FaultKind::Late => "late sample".into(),
        FaultKind::OutOfRange => format!("{signal} out of range{on}"),
        FaultKind::NonFinite => format!("{signal} not finite{on}"),
        FaultKind::Latched => "latched".into(),
    }
}

/// Statistics of one run from sample `k0` on.
struct Stats {
    max_error_deg: f64,
    error_deg: Vec<f64>,
    max_tau_nm: f64,
    max_rate: f64,
    max_rate_running: f64,
    finite: bool,
}

fn stats(r: &RunResult, task: &dyn Trajectory<7>, k0: usize) -> Stats {
    let rec = &r.recording;
    let steps = &r.supervision.steps;
    // Against the task (after an operator reset the recorded reference is the re-entry blend).
    let error_deg: Vec<f64> = (k0..rec.len()).map(|k| (rec.q[k] - task.reference(rec.t[k]).q).amax().to_degrees()).collect();
    let max_error_deg = error_deg.iter().copied().fold(0.0, f64::max);
    let max_tau_nm = rec.tau[k0..].iter().map(|t| t.amax()).fold(0.0, f64::max);
    // Successive controller calls: the rate over the measured time between them.
    let (mut max_rate, mut max_rate_running) = (0.0f64, 0.0f64);
    let mut prev: Option<usize> = None;
    let mut after_reset = false;
    for (k, s) in steps.iter().enumerate() {
        if !s.called {
            continue;
        }
        if let Some(j) = prev {
            if k >= k0 {
                let rate = (rec.tau[k] - rec.tau[j]).amax() / s.dt_s;
                max_rate = max_rate.max(rate);
                if s.latched.is_none() && steps[j].latched.is_none() && !after_reset {
                    max_rate_running = max_rate_running.max(rate);
                }
            }
        }
        after_reset = s.reset;
        prev = Some(k);
    }
    let finite = (0..rec.len()).all(|k| {
        [rec.q[k], rec.qd[k], rec.q_meas[k], rec.qd_meas[k], rec.tau[k]].iter().all(|v| v.iter().all(|x| x.is_finite())) && rec.terms_at(k).iter().all(|v| v.iter().all(|x| x.is_finite()))
    });
    Stats { max_error_deg, error_deg, max_tau_nm, max_rate, max_rate_running, finite }
}

fn first_detection(steps: &[StepStatus], k0: usize) -> Option<(usize, Fault, bool)> {
    steps.iter().enumerate().skip(k0).find_map(|(k, s)| s.event.map(|e| (k, e, false)).or(s.latched.map(|e| (k, e, true))))
}

/// Runs the campaign: the baselines and every fault on every subject ([`run_count`] runs,
/// `progress(label)` after each).
pub fn campaign(opts: &CampaignOptions, progress: &(dyn Fn(&str) + Sync)) -> Result<Campaign, ConfigError> {
    opts.validate()?;
    let period = srex_sim::PAPER_SAMPLE_PERIOD_S;
    let task = crate::reproduce::task_at_speed(1)?;
    let mut jobs = Vec::new();
    let mut labels = Vec::new();
    for (name, subject) in &opts.subjects {
        let base = base_config(*subject, opts)?;
        jobs.push(base);
        labels.push(format!("{name}: no fault"));
        for f in &opts.faults {
            let mut c = base;
            c.faults = FaultConfig::injecting(&[ScheduledFault::new(opts.onset_s, *f)])?;
            jobs.push(c);
            labels.push(format!("{name}: {}", f.label()));
        }
    }
    for c in &jobs {
        c.validate()?;
    }
    let results = run_many(&jobs, &task, opts.threads, &|i, _| progress(&labels[i]));
    let mut results = results.into_iter();
    let mut baselines = Vec::new();
    let mut rows = Vec::new();
    let k0 = (opts.onset_s / period).round() as usize;
    for (name, _) in &opts.subjects {
        let base = results.next().ok_or_else(|| ConfigError::new("", "missing baseline run"))??;
        let b = stats(&base, &task, k0);
        baselines.push(Baseline { subject: name.clone(), max_error_deg: b.max_error_deg, max_tau_nm: b.max_tau_nm, max_tau_rate_nm_s: b.max_rate, events: base.supervision.entries.len() as u64 });
        let band = b.max_error_deg + RECOVERY_BAND_DEG;
        for f in &opts.faults {
            let r = results.next().ok_or_else(|| ConfigError::new("", "missing fault run"))??;
            let sf = ScheduledFault::new(opts.onset_s, *f);
            let s = stats(&r, &task, k0);
            let c = &r.supervision.counts;
            let detection = first_detection(&r.supervision.steps, k0);
            let latched = c.latches > 0;
            let detected = detection.map(|(_, f, is_latch)| {
                let first = if is_latch { format!("latched: {}", describe(&f)) } else { describe(&f) };
                match (is_latch, latched) {
                    (false, true) => {
                        let l = r.supervision.steps.iter().skip(k0).find_map(|s| s.latched).map_or(String::new(), |l| describe(&l));
                        format!("{first} → latched: {l}")
                    }
                    _ => first,
                }
            });
            let end_s = sf.end_s(period);
            let k_end = ((end_s / period).round() as usize).max(k0);
            let latched_at_end = r.supervision.steps.last().is_some_and(|s| s.latched.is_some());
            // The last sample at or after the window's end whose error is outside the band.
            let last_out = s.error_deg.iter().enumerate().skip(k_end - k0).rev().find(|(_, e)| **e > band).map(|(i, _)| i + k0);
            let dwell = (RECOVERY_DWELL_S / period).round() as usize;
            let recovered = !latched_at_end && last_out.is_none_or(|k| k + 1 + dwell <= r.recording.len());
            let time_to_recover_s = recovered.then(|| last_out.map_or(0.0, |k| ((k + 1) as f64 * period - end_s).max(0.0)));
            rows.push(FaultRow {
                kind: f.kind().into(),
                fault: f.label(),
                subject: name.clone(),
                onset_s: sf.onset_s(period),
                window_end_s: end_s,
                detected,
                time_to_detect_ms: detection.map(|(k, _, _)| (k - k0) as f64 * period * 1e3),
                latched,
                rejected: c.early + c.jump + c.stale,
                late: c.late,
                latches: c.latches,
                resets: c.resets,
                max_error_deg: s.max_error_deg,
                max_tau_nm: s.max_tau_nm,
                max_tau_rate_nm_s: s.max_rate,
                max_tau_rate_running_nm_s: s.max_rate_running,
                band_deg: band,
                recovered,
                time_to_recover_s,
                finite: s.finite,
            });
        }
    }
    let controller = base_config(Subject::A, opts)?;
    Ok(Campaign {
        controller: srex_sim::ControllerSetup::of(&controller).label(),
        seed: opts.seed,
        plant: opts.plant.name().into(),
        onset_s: opts.onset_s,
        duration_s: opts.duration_s,
        baselines,
        rows,
    })
}

/// The campaign as a Markdown table with its setup (the README's and `docs/faults-table.md`'s).
pub fn table(c: &Campaign) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "`srex` profile, {} plant, {} built for deployment, triangle task at 1×, seed {}; each fault alone at t₀ = {} s, runs of {} s; the runner resets a latched controller 0.1 s after the fault ended and re-enters the task over 1 s.", c.plant, c.controller, c.seed, c.onset_s, c.duration_s);
    let _ = writeln!(s);
    for b in &c.baselines {
        let _ = writeln!(
            s,
            "Subject {} without a fault, from t₀: max error {:.3}°, max |τ| {:.2} N·m, max |τ̇| {:.0} N·m/s, {} supervision events; recovery band {:.3}°.",
            b.subject,
            b.max_error_deg,
            b.max_tau_nm,
            b.max_tau_rate_nm_s,
            b.events,
            b.max_error_deg + RECOVERY_BAND_DEG
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "| fault | subj. | detected | t detect (ms) | reaction | max error (°) | max \\|τ\\| (N·m) | max \\|τ̇\\| (N·m/s) | running | recovered | t recover (s) |");
    let _ = writeln!(s, "|---|---|---|---:|---|---:|---:|---:|---:|---|---:|");
    for r in &c.rows {
        let mut reaction = Vec::new();
        if r.rejected > 0 {
            reaction.push(format!("{} rejected", r.rejected));
        }
        if r.late > 0 {
            reaction.push(format!("{} late", r.late));
        }
        if r.latches > 0 {
            reaction.push(format!("{} latch{}", r.latches, if r.latches > 1 { "es" } else { "" }));
        }
        if r.resets > 0 {
            reaction.push(format!("{} reset{}", r.resets, if r.resets > 1 { "s" } else { "" }));
        }
        let reaction = if reaction.is_empty() { "none".to_string() } else { reaction.join(", ") };
        let recovered = match (r.recovered, r.resets) {
            (false, _) => "**no**".to_string(),
            (true, 0) => "yes (auto)".to_string(),
            (true, _) => "yes (reset)".to_string(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.3} | {:.2} | {:.0} | {:.0} | {} | {} |",
            r.fault,
            r.subject,
            r.detected.as_deref().unwrap_or("no"),
            r.time_to_detect_ms.map_or("–".into(), |t| format!("{t:.2}")),
            reaction,
            r.max_error_deg,
            r.max_tau_nm,
            r.max_tau_rate_nm_s,
            r.max_tau_rate_running_nm_s,
            recovered,
            r.time_to_recover_s.map_or("–".into(), |t| format!("{t:.3}")),
        );
    }
    s
}
