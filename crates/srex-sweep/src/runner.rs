//! Running the runs: one run to one [`Row`], a batch of runs (the unit shipped to a cluster
//! worker), and a whole sweep on the local cores (rayon's work-stealing pool), writing parts
//! as runs finish.

use crate::plan::{Plan, RunSpec};
use crate::row::{Cell, Row, to_parquet};
use crate::spec::{SpecError, SweepSpec};
use crate::store::{Status, StoreError, SweepDir};
use mstfl_core::{GainCheckInput, TdeLoop, TdeVelocity, check_gains};
use rayon::prelude::*;
use srex_sim::{ControllerSetup, ControllerSpec, MAX_ERROR_BOUND_RAD, NominalSpec, RunOptions, VelocitySource, run_with, tde_mu_range};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Whether the super-twisting gain conditions of mstfl-core's checker hold for `setup` on
/// every joint (σ = 1, the paper's `s₀`, `w₀`; MSTFLTDC with its δ), `None` for laws without
/// them (TDC, CTC, PID).
pub fn gain_conditions_hold(setup: &ControllerSetup, sample_period_s: f64) -> Option<bool> {
    let (l1, l2, delta) = match &setup.controller {
        ControllerSpec::Mstfltdc(g) => (*g.lambda1(), *g.lambda2(), Some(*g.delta())),
        ControllerSpec::Stsmc(g) => (*g.lambda1(), *g.lambda2(), None),
        _ => return None,
    };
    Some((0..7).all(|i| {
        let input = GainCheckInput { lambda1: l1[i], lambda2: l2[i], sample_period_s, delta: delta.map(|d| d[i]), ..GainCheckInput::paper() };
        check_gains(&input).is_ok_and(|r| r.all_hold())
    }))
}

/// The worst spectral radius of the run's delayed TDE loop (see [`crate::row`]) and whether it
/// is below 1; `None` for laws without TDE or with the RNEA nominal.
pub fn tde_condition(spec: &RunSpec) -> Option<(f64, bool)> {
    let cfg = &spec.config;
    if !matches!(cfg.controller, ControllerSpec::Mstfltdc(_) | ControllerSpec::Tdc(_)) {
        return None;
    }
    let NominalSpec::ModelFree { scale } = cfg.nominal else { return None };
    let (cond, _) = tde_mu_range(cfg);
    let dt = cfg.sample_period_s;
    let fc = cfg.tde_cutoff_hz;
    let filter_gain = if fc > 0.0 { dt / (dt + 1.0 / (2.0 * core::f64::consts::PI * fc)) } else { 1.0 };
    let velocity = match cfg.sensor.velocity {
        VelocitySource::BackwardDifference => TdeVelocity::PositionDifference,
        VelocitySource::True => TdeVelocity::Sampled,
    };
    let lp = TdeLoop { delay_samples: cfg.timing.actuation_delay_samples, compensated_delay_samples: cfg.tde_delay_samples, velocity, paired_velocity: cfg.tde_velocity, filter_gain };
    let input = cond.check_input(lp, scale, 0.0)?;
    let r = input.worst_radius(scale);
    Some((r, r < 1.0))
}

fn identity_and_inputs(plan: &Plan, s: &RunSpec) -> Row {
    let spec = plan.spec();
    let v = &s.values;
    let setup = &plan.setups()[s.controller];
    let mut row = Row::default();
    row.push("run", Cell::U64(s.run as u64));
    row.push("sample", Cell::U64(s.sample as u64));
    row.push("controller", Cell::Str(spec.controllers[s.controller].name.clone()));
    row.push("law", Cell::Str(setup.controller.name().into()));
    row.push("setup", Cell::Str(setup.label()));
    row.push("seed", Cell::U64(s.config.seed));
    row.push("profile", Cell::Str(spec.profile.to_ascii_lowercase()));
    row.push("plant", Cell::Str(spec.plant.to_ascii_lowercase()));
    row.push("sex", Cell::Str(v.sex.clone()));
    row.f("height_percentile", v.height_percentile);
    row.f("bmi_percentile", v.bmi_percentile);
    row.f("height_m", v.height_m);
    row.f("mass_kg", v.mass_kg);
    row.f("mass_rel", v.mass_rel);
    row.f("com_abs_m", v.com_abs_m);
    row.f("inertia_rel", v.inertia_rel);
    row.f("armature_rel", v.armature_rel);
    row.f("friction_scale", v.friction_scale);
    row.f("disturbance_scale", v.disturbance_scale);
    row.f("velocity_noise_std", v.velocity_noise_std);
    row.push("delay_samples", Cell::I64(v.delay_samples as i64));
    row.push("encoder_counts_per_rev", Cell::I64(v.encoder_counts_per_rev as i64));
    row.f("payload_kg", v.payload_kg);
    row.f("m_bar_scale", match setup.nominal {
        NominalSpec::ModelFree { scale } => scale,
        NominalSpec::Rnea => f64::NAN,
    });
    row.f("tde_cutoff_hz", setup.tde_cutoff_hz);
    row.push("tde_delay_samples", Cell::I64(setup.tde_delay_samples as i64));
    row
}

fn metrics_cells(row: &mut Row, m: &srex_sim::Metrics) {
    row.f("rms_error_rad", m.rms_error_rad);
    row.f("rms_error_cartesian_m", m.rms_error_cartesian_m);
    row.f("max_error_rad", m.max_error_rad);
    row.f("rms_error_steady_rad", m.rms_error_steady_rad);
    row.f("max_error_steady_rad", m.max_error_steady_rad);
    row.f("rms_torque_nm", m.rms_torque_nm);
    row.f("chattering", m.chattering);
    row.f("chattering_max_nm", m.chattering_max_nm);
    row.f("chattering_max_rel", m.chattering_max_rel);
    row.f("torque_tv_per_s", m.torque_tv_per_s);
    row.f("saturation_fraction", m.saturation_fraction);
    row.f("saturation_fraction_steady", m.saturation_fraction_steady);
    row.f("reaching_active_fraction", m.reaching_active_fraction);
    row.f("settling_time_s", m.settling_time_s);
    row.per_joint("chattering_per_joint_nm", &m.chattering_per_joint_nm);
    row.per_joint("chattering_per_joint_rel", &m.chattering_per_joint_rel);
    row.per_joint("torque_tv_per_joint_per_s", &m.torque_tv_per_joint_per_s);
    row.per_joint("saturation_fraction_per_joint", &m.saturation_fraction_per_joint);
    row.per_joint("oscillation_amplitude_rad", &m.oscillation_amplitude_rad);
    row.per_joint("oscillation_periodicity", &m.oscillation_periodicity);
    row.per_joint("oscillation_period_s", &m.oscillation_period_s);
}

fn verdict_cells(row: &mut Row, error: &str, stable: bool, metrics: &srex_sim::Metrics, instability: &str, fault: Option<&(f64, String)>, gains: Option<bool>, tde: Option<(f64, bool)>) {
    row.push("error", Cell::Str(error.into()));
    row.push("stable", Cell::Bool(Some(error.is_empty() && stable)));
    row.push("within_3deg", Cell::Bool(Some(error.is_empty() && metrics.max_error_steady_rad <= MAX_ERROR_BOUND_RAD)));
    row.push("instability", Cell::Str(instability.into()));
    row.push("fault", Cell::Str(fault.map_or(String::new(), |(_, f)| f.clone())));
    row.f("fault_time_s", fault.map_or(f64::NAN, |(t, _)| *t));
    row.push("gain_conditions_hold", Cell::Bool(gains));
    row.f("tde_radius", tde.map_or(f64::NAN, |(r, _)| r));
    row.push("tde_condition_holds", Cell::Bool(tde.map(|(_, ok)| ok)));
}

/// Runs run `r` of `plan` and returns its row; `None` when `cancel` stopped it (nothing of it
/// is kept). With `mcap`, the run's full log is written there (atomically) as it is produced.
/// A panic inside the simulation (a bug) is caught and becomes the row's `error`, so one run
/// cannot lose a batch.
pub fn run_one(plan: &Plan, r: usize, cancel: Option<&AtomicBool>, mcap: Option<&std::path::Path>) -> Option<Row> {
    let spec = match plan.run(r) {
        Ok(s) => s,
        Err(e) => {
            // Plan::new validated every run, so this is unreachable for a plan that exists;
            // still a row, never a panic.
            let mut row = Row::default();
            row.push("run", Cell::U64(r as u64));
            row.push("error", Cell::Str(e.to_string()));
            return Some(row);
        }
    };
    let mut row = identity_and_inputs(plan, &spec);
    let gains = gain_conditions_hold(&plan.setups()[spec.controller], spec.config.sample_period_s);
    let tde = tde_condition(&spec);
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_logged(&spec, plan, cancel, mcap)));
    match result {
        Ok(Ok(res)) => {
            if res.stopped_at.is_some() && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return None;
            }
            result_cells(&mut row, &res, gains, tde);
        }
        Ok(Err(e)) => {
            let m = srex_sim::Metrics::nan(7);
            verdict_cells(&mut row, &e, false, &m, "", None, gains, tde);
            metrics_cells(&mut row, &m);
        }
        Err(p) => {
            let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "unknown panic".into());
            let m = srex_sim::Metrics::nan(7);
            verdict_cells(&mut row, &format!("panic in the simulation: {msg}"), false, &m, "", None, gains, tde);
            metrics_cells(&mut row, &m);
        }
    }
    Some(row)
}

/// The verdict and metric cells of a finished run.
fn result_cells(row: &mut Row, res: &srex_sim::RunResult, gains: Option<bool>, tde: Option<(f64, bool)>) {
    // Metrics over the whole run (the runner's); the verdict excludes the transient.
    let st = res.stability();
    verdict_cells(row, "", st.is_stable(), &res.metrics, &st.describe().join("; "), res.fault.as_ref(), gains, tde);
    metrics_cells(row, &res.metrics);
}

/// Run `r` of `plan` alone, as a sweep runs it (the same configuration, task and options),
/// keeping its full result: the row a sweep writes for it and the [`srex_sim::RunResult`]
/// with the recording (for the run's log, CSV and figures). `Ok(None)` when `cancel` stopped
/// it; an error names the run when `r` is out of range or the run cannot start.
pub fn replay(plan: &Plan, r: usize, cancel: Option<&AtomicBool>) -> Result<Option<(Row, srex_sim::RunResult)>, SpecError> {
    if r >= plan.runs() {
        return Err(SpecError::new("run", format!("{r} is out of range: the sweep has runs 0 ..= {}", plan.runs().saturating_sub(1))));
    }
    let spec = plan.run(r)?;
    let mut row = identity_and_inputs(plan, &spec);
    let gains = gain_conditions_hold(&plan.setups()[spec.controller], spec.config.sample_period_s);
    let tde = tde_condition(&spec);
    // A panic in the simulation (a bug) becomes an error naming the run, as in a sweep.
    let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_with(&spec.config, plan.task(), RunOptions { cancel, ..RunOptions::default() })))
        .map_err(|p| {
            let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "unknown panic".into());
            SpecError::new(format!("run {r}"), format!("panic in the simulation: {msg}"))
        })?
        .map_err(|e| SpecError::new(format!("run {r}"), e.to_string()))?;
    if res.stopped_at.is_some() && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
        return Ok(None);
    }
    result_cells(&mut row, &res, gains, tde);
    Ok(Some((row, res)))
}

fn run_logged(spec: &RunSpec, plan: &Plan, cancel: Option<&AtomicBool>, mcap: Option<&std::path::Path>) -> Result<srex_sim::RunResult, String> {
    let task = plan.task();
    let Some(path) = mcap else {
        return run_with(&spec.config, task, RunOptions { cancel, ..RunOptions::default() }).map_err(|e| e.to_string());
    };
    let res = run_with(&spec.config, task, RunOptions { cancel, ..RunOptions::default() }).map_err(|e| e.to_string())?;
    srex_report::atomic::write_atomic(path, |f| srex_report::write_mcap(&res.recording, Some(&srex_report::Scene::srex(&spec.config.truth.params)), f, &srex_report::McapOptions::default())).map_err(|e| e.to_string())?;
    Ok(res)
}

/// Runs `runs` of `plan` one after another (the unit of work of a cluster worker) and returns
/// their rows in `runs` order; stops early, dropping the unfinished run, when `cancel` is set.
pub fn run_batch(plan: &Plan, runs: &[usize], cancel: Option<&AtomicBool>) -> Vec<Row> {
    let mut rows = Vec::with_capacity(runs.len());
    for &r in runs {
        if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            break;
        }
        match run_one(plan, r, cancel, None) {
            Some(row) => rows.push(row),
            None => break,
        }
    }
    rows
}

/// What a cluster worker does with a batch: resolves the specification (JSON, as
/// [`SweepSpec::canonical_json`] gives it), runs `runs` and returns them as one Parquet part
/// for [`SweepDir::write_part_bytes`].
///
/// The resolved plan (the presets' gain and TDE design, the task's inverse kinematics: tens of
/// milliseconds) is cached per process for the last [`PLAN_CACHE_SIZE`] specifications, keyed
/// by the exact JSON text, so a worker that receives many batches of one sweep builds it once.
/// The cache holds only values derived from the text, so a hit and a miss give the same bytes.
pub fn run_batch_parquet(spec_json: &str, runs: &[usize]) -> Result<Vec<u8>, SpecError> {
    let (plan, fingerprint) = cached_plan(spec_json)?;
    for &r in runs {
        plan.run(r)?;
    }
    let rows = run_batch(&plan, runs, None);
    to_parquet(&rows, &fingerprint).map_err(|e| SpecError::new("", e))
}

/// How many resolved plans [`run_batch_parquet`] keeps per process.
pub const PLAN_CACHE_SIZE: usize = 4;

type CachedPlan = (String, Arc<Plan>, String);

static PLAN_CACHE: Mutex<Vec<CachedPlan>> = Mutex::new(Vec::new());

/// The plan and fingerprint of `spec_json`, from the cache or built (outside the lock: two
/// threads that miss together both build, and the second insert is dropped).
fn cached_plan(spec_json: &str) -> Result<(Arc<Plan>, String), SpecError> {
    {
        let cache = PLAN_CACHE.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some((_, plan, fp)) = cache.iter().find(|(k, _, _)| k == spec_json) {
            return Ok((Arc::clone(plan), fp.clone()));
        }
    }
    let spec = SweepSpec::from_json(spec_json)?;
    let plan = Arc::new(Plan::new_unchecked(&spec)?);
    let fp = spec.fingerprint();
    let mut cache = PLAN_CACHE.lock().unwrap_or_else(PoisonError::into_inner);
    if !cache.iter().any(|(k, _, _)| k == spec_json) {
        if cache.len() >= PLAN_CACHE_SIZE {
            cache.remove(0);
        }
        cache.push((spec_json.to_owned(), Arc::clone(&plan), fp.clone()));
    }
    Ok((plan, fp))
}

/// Progress of a sweep, reported after every finished run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Runs done, including those done before a resume.
    pub done: usize,
    /// Total runs.
    pub total: usize,
    /// Runs done before this session (resumed).
    pub resumed: usize,
    /// Unstable runs this session.
    pub unstable: usize,
    /// Runs with an error this session.
    pub errors: usize,
    /// Seconds since this session started.
    pub elapsed_s: f64,
}

impl Progress {
    /// Runs per second this session.
    pub fn runs_per_s(&self) -> f64 {
        let n = self.done - self.resumed;
        if self.elapsed_s > 0.0 { n as f64 / self.elapsed_s } else { 0.0 }
    }

    /// Estimated seconds to the end at this session's rate (NaN before the first run).
    pub fn eta_s(&self) -> f64 {
        let rate = self.runs_per_s();
        if rate > 0.0 { (self.total - self.done) as f64 / rate } else { f64::NAN }
    }
}

/// Options of a local sweep.
pub struct LocalOptions<'a> {
    /// Worker threads; 0 = every core.
    pub threads: usize,
    /// Called after every finished run (from the writing thread).
    pub progress: Option<&'a (dyn Fn(&Progress) + Sync)>,
    /// Set to stop: running runs stop within a control period and are dropped; rows already
    /// finished are written; the status says interrupted.
    pub cancel: Option<&'a AtomicBool>,
    /// Longest time finished rows wait in memory before they are written as a part, s.
    pub flush_interval_s: f64,
}

impl Default for LocalOptions<'_> {
    fn default() -> Self {
        Self { threads: 0, progress: None, cancel: None, flush_interval_s: 10.0 }
    }
}

/// How a local sweep ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Final status (complete or interrupted).
    pub status: Status,
    /// The last progress.
    pub progress: Progress,
}

/// An error of a sweep.
#[derive(Debug)]
pub enum SweepError {
    /// The specification is invalid.
    Spec(SpecError),
    /// The results directory could not be used or written.
    Store(StoreError),
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Spec(e) => e.fmt(f),
            Self::Store(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SweepError {}

impl From<SpecError> for SweepError {
    fn from(e: SpecError) -> Self {
        Self::Spec(e)
    }
}
impl From<StoreError> for SweepError {
    fn from(e: StoreError) -> Self {
        Self::Store(e)
    }
}

/// Runs every pending run of `dir` on the local cores: a rayon pool of `opts.threads` takes
/// runs one at a time (work stealing), finished rows go to this thread, which writes a part
/// every `output.rows_per_part` rows or `flush_interval_s`, and `status.json` with each part.
/// Runs in `output.mcap_runs` also write their log to `mcap/`.
pub fn run_local(plan: &Plan, dir: &mut SweepDir, opts: &LocalOptions<'_>) -> Result<Summary, SweepError> {
    let pending = dir.pending();
    let rows_per_part = plan.spec().output.rows_per_part;
    let mcap: std::collections::BTreeSet<usize> = plan.spec().output.mcap_runs.iter().map(|&r| r as usize).collect();
    let threads = if opts.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { opts.threads };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| SpecError::new("threads", e.to_string()))?;
    let local_cancel = AtomicBool::new(false);
    let started = Instant::now();
    dir.write_status(Status::Running, "")?;
    let (tx, rx) = mpsc::channel::<Row>();
    let mut result: Result<(), StoreError> = Ok(());
    std::thread::scope(|scope| {
        let local_cancel = &local_cancel;
        let pending = &pending;
        let mcap = &mcap;
        let dir_path = dir.path().to_path_buf();
        scope.spawn(move || {
            pool.install(|| {
                pending.par_iter().for_each_with(tx, |tx, &r| {
                    if local_cancel.load(Ordering::Relaxed) {
                        return;
                    }
                    let log = mcap.contains(&r).then(|| dir_path.join("mcap").join(format!("run-{r:06}.mcap")));
                    let row = run_one(plan, r, Some(local_cancel), log.as_deref());
                    if let Some(row) = row {
                        let _ = tx.send(row);
                    }
                });
            });
        });
        let mut buffer: Vec<Row> = Vec::new();
        let mut last_flush = Instant::now();
        let progress = |dir: &SweepDir, buffered: &[Row]| {
            if let Some(p) = opts.progress {
                let (mut unstable, mut errors) = dir.failures();
                for r in buffered {
                    if matches!(r.get("error"), Some(Cell::Str(e)) if !e.is_empty()) {
                        errors += 1;
                    } else if matches!(r.get("stable"), Some(Cell::Bool(Some(false)))) {
                        unstable += 1;
                    }
                }
                p(&Progress { done: dir.done() + buffered.len(), total: dir.total(), resumed: dir.resumed(), unstable, errors, elapsed_s: started.elapsed().as_secs_f64() });
            }
        };
        let flush = |dir: &mut SweepDir, buffer: &mut Vec<Row>| -> Result<(), StoreError> {
            if !buffer.is_empty() {
                buffer.sort_by_key(|r| r.run());
                dir.write_rows(buffer)?;
                buffer.clear();
                dir.write_status(Status::Running, "")?;
            }
            Ok(())
        };
        loop {
            // The runs watch `local_cancel`; the caller's flag is copied into it here.
            if opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                local_cancel.store(true, Ordering::Relaxed);
            }
            match rx.recv_timeout(Duration::from_millis(20)) {
                Ok(row) => {
                    buffer.push(row);
                    progress(dir, &buffer);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            if result.is_ok() && (buffer.len() >= rows_per_part || (!buffer.is_empty() && last_flush.elapsed().as_secs_f64() >= opts.flush_interval_s)) {
                result = flush(dir, &mut buffer);
                last_flush = Instant::now();
                if result.is_err() {
                    local_cancel.store(true, Ordering::Relaxed);
                }
            }
        }
        if result.is_ok() {
            result = flush(dir, &mut buffer);
        }
    });
    let (unstable, errors) = dir.failures();
    let progress = Progress { done: dir.done(), total: dir.total(), resumed: dir.resumed(), unstable, errors, elapsed_s: started.elapsed().as_secs_f64() };
    if let Err(e) = result {
        let _ = dir.write_status(Status::Failed, &e.to_string());
        return Err(e.into());
    }
    let status = if dir.done() == dir.total() { Status::Complete } else { Status::Interrupted };
    dir.write_status(status, if status == Status::Interrupted { "stopped before every run was done; run the same sweep again to resume" } else { "" })?;
    Ok(Summary { status, progress })
}

/// The whole sweep of `spec` into `out` on the local cores ([`run_local`]), resuming what
/// `out` already holds.
pub fn sweep(spec: &SweepSpec, out: &std::path::Path, opts: &LocalOptions<'_>) -> Result<Summary, SweepError> {
    let plan = Plan::new(spec)?;
    let mut dir = SweepDir::open(out, spec, plan.runs())?;
    run_local(&plan, &mut dir, opts)
}
