//! The closed-loop runner: controller at `t_s`, plant substeps, sensor model, recording of
//! every signal and of the controller's per-term breakdown, metrics (DESIGN.md §7–8).
//!
//! One control period `k` (`t = k·t_s`):
//!
//! 1. the sensor measures the plant's true `(q, q̇)` (quantisation, velocity estimate or
//!    noise, optional one-sample delay);
//! 2. the controller steps on the measurement and the task's reference at `t`;
//! 3. the plant holds that torque for `t_s` (zero-order hold) over its substeps, with its
//!    own torque limits, friction and disturbance;
//! 4. the sample is recorded (true and measured state, reference, command, disturbance,
//!    desired and actual tool position from forward kinematics, controller terms).
//!
//! A controller fault (e.g. the state left its sanity range: an unstable run) is recorded in
//! [`RunResult::fault`]; the run then continues with the controller's safe torque so the log
//! shows what happened (or, with injected faults and an operator, until the operator resets
//! it: [`crate::faults`]; what the supervision reported is in [`RunResult::supervision`]).

use crate::config::{ControllerSpec, N, NominalSpec, PlantKind, RunConfig};
use crate::error::ConfigError;
use crate::faults::{ControllerClock, FaultRuntime, InjectedLink, LinkInjection, LogWhat, StepStatus, SupervisionLog};
use crate::{AnalyticOptions, AnalyticPlant, AsBuiltPlant, Integrator, Drive, HumanArm, Metrics, Plant, RapierOptions, RapierPlant, Recording, RunMetadata, Sample, Sensor, Trajectory, loads_from_model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cell::Cell;
use std::collections::VecDeque;
use std::rc::Rc;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use mstfl_core::{Config, ConstantInertia, Control, Ctc, GainError, Limits, Mstfltdc, Output, Pid, Stsmc, Tdc};
use nalgebra::{SVector, Vector3};
use serde_json::json;
use srex_model::{Model, RneaNominal, Subject, Workspace, crba, forward_kinematics, srex_home};
use std::collections::BTreeMap;

type V7 = SVector<f64, N>;

/// Result of one run.
#[derive(Debug)]
pub struct RunResult {
    /// Every signal.
    pub recording: Recording<N>,
    /// Metrics over the whole run (DESIGN.md §8; [`Metrics`]).
    pub metrics: Metrics,
    /// The first controller fault, with the time it happened, if any.
    pub fault: Option<(f64, String)>,
    /// `Some(t)` when the run was stopped before its end (an observer returned
    /// [`ControlFlow::Break`] or the cancel flag of [`RunOptions`] was set) after the sample
    /// at `t` (s); the recording covers `[0, t]`, and so do the metrics when an observer
    /// stopped it (the cancel flag: NaN, see [`RunOptions::cancel`]). `None` for a complete run.
    pub stopped_at: Option<f64>,
    /// What the controller's supervision reported (events, latches, the operator's resets, the
    /// injected faults; per sample when the run records). Counts only, and nothing injected,
    /// in a run without faults.
    pub supervision: SupervisionLog,
}

/// What a run does besides the control loop: a per-sample observer (streaming logs, live
/// statistics), a cancel flag (Ctrl-C, a failed sibling run) and whether samples are kept in
/// memory. [`run`] is [`run_with`] with the defaults: no observer, no cancel flag, every
/// sample recorded.
pub struct RunOptions<'a> {
    /// Called with every sample, after it is recorded, in time order; returning
    /// [`ControlFlow::Break`] stops the run after that sample ([`RunResult::stopped_at`]).
    pub observer: Option<&'a mut (dyn FnMut(&Sample<'_, N>) -> ControlFlow<()> + Send)>,
    /// Read (relaxed) once per control period; when `true` the run stops after the current
    /// sample ([`RunResult::stopped_at`]). Setting it is how another thread interrupts a run.
    /// A cancelled run is abandoned: its metrics are not computed (NaN, as with `record:
    /// false`; the limit-cycle detector alone costs about 0.1 s per 10 000 samples), so
    /// `run_with` returns within one control period of the flag; [`Metrics::of_recording`]
    /// computes them from the recording if wanted.
    pub cancel: Option<&'a AtomicBool>,
    /// Keep every sample in [`RunResult::recording`] (default `true`). With `false` the
    /// recording holds no samples and the metrics are NaN: memory stays constant over any
    /// duration (soak runs), the observer sees every sample.
    pub record: bool,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self { observer: None, cancel: None, record: true }
    }
}

impl RunResult {
    /// A run is stable when [`RunResult::stability`] found no failed condition.
    pub fn stable(&self) -> bool {
        self.stability().is_stable()
    }

    /// The stability verdict with every failed condition ([`crate::Stability::assess`]).
    pub fn stability(&self) -> crate::Stability {
        crate::Stability::assess(self.fault.as_ref().map(|(_, f)| f.as_str()), &self.metrics)
    }
}

fn gain_error(field: &str, e: GainError) -> ConfigError {
    let joint = e.joint.map_or(String::new(), |j| format!("[{j}]"));
    ConfigError::new(format!("{field}.{}{joint}", e.parameter), e.reason)
}

/// Builds the controller of `cfg` against the exoskeleton's nominal model: the law as
/// published ([`Config::law_only`]) with the model's torque limits, or, with
/// [`RunConfig::deployment`], [`srex_model::deployment_config`] of the nominal model (rate
/// limit, supervision, following-error limit). Fails, naming the field, when the
/// controller's own validation rejects a setting (e.g. `tde_cutoff_hz`).
pub fn build_controller(cfg: &RunConfig, nominal_model: &Model<f64, N>) -> Result<Box<dyn Control<f64, N> + Send>, ConfigError> {
    let base = if cfg.deployment {
        srex_model::deployment_config(nominal_model, cfg.sample_period_s).map_err(|e| gain_error("deployment", e))?
    } else {
        let tau_max = V7::from_fn(|i, _| nominal_model.limits()[i].tau_max);
        let law = Config::law_only();
        Config { limits: Limits { tau_max, ..law.limits }, ..law }
    };
    let config = Config {
        tde_cutoff_hz: cfg.tde_cutoff_hz,
        actuation_delay_samples: cfg.tde_delay_samples,
        tde_velocity: cfg.tde_velocity,
        ..base
    };
    fn make<Nm: mstfl_core::NominalModel<f64, N> + Send + 'static>(spec: &ControllerSpec, nom: Nm, config: Config<f64, N>) -> Result<Box<dyn Control<f64, N> + Send>, GainError> {
        Ok(match *spec {
            ControllerSpec::Mstfltdc(g) => Box::new(Mstfltdc::new(g, nom, config)?),
            ControllerSpec::Stsmc(g) => Box::new(Stsmc::new(g, nom, config)?),
            ControllerSpec::Tdc(g) => Box::new(Tdc::new(g, nom, config)?),
            ControllerSpec::Ctc(g) => Box::new(Ctc::new(g, nom, config)?),
            ControllerSpec::Pid(g) => Box::new(Pid::new(g, nom, config)?),
        })
    }
    let built = match cfg.nominal {
        NominalSpec::ModelFree { scale } => {
            let nom = ConstantInertia::new(srex_model::model_free_m_bar(nominal_model, &srex_home(), scale)).map_err(|e| gain_error("nominal", e))?;
            make(&cfg.controller, nom, config)
        }
        NominalSpec::Rnea => make(&cfg.controller, RneaNominal::new(nominal_model.clone()), config),
    };
    // The controller's settings that come from the run configuration are `tde_cutoff_hz` and
    // the limits; its gains were validated when they were built.
    built.map_err(|e| match e.parameter {
        "tde_cutoff_hz" => ConfigError::new("tde_cutoff_hz", e.reason),
        "actuation_delay_samples" => ConfigError::new("tde_delay_samples", e.reason),
        _ => gain_error("controller", e),
    })
}

/// The plant of `cfg`: the rigid-body link plant, wrapped in an [`AsBuiltPlant`] when the
/// configuration has a drive train or an arm on cuffs (the ideal profile runs the link plant
/// alone, exactly as before those existed). `q_start` is the task's start (the arm's neutral
/// posture and the pose at which the drive's damping is computed). With `link_faults` the link
/// plant is wrapped so the runner can add the subject's torques and a payload to it
/// ([`crate::faults`]; validation guarantees a drive then).
fn build_plant(cfg: &RunConfig, q_start: &V7, seeds: &crate::RunSeeds, link_faults: Option<Rc<Cell<LinkInjection>>>) -> Box<dyn Plant<N>> {
    let truth = cfg.truth;
    let true_model = if cfg.human.is_some() { truth.exo_true_model(seeds.parameter_error) } else { truth.true_model(seeds.parameter_error) };
    let mut loads = loads_from_model(&true_model, cfg.friction, &cfg.disturbance, seeds.disturbance);
    let link_model = if cfg.drive.is_some() {
        // The amplifier limits the torque; the armature is the drive's motor side.
        loads.tau_max = V7::repeat(f64::INFINITY);
        true_model.with_armature(V7::zeros())
    } else {
        true_model.clone()
    };
    let link_loads = link_faults.as_ref().map(|_| loads.clone());
    let link: Box<dyn Plant<N>> = match cfg.plant {
        PlantKind::Rapier => Box::new(RapierPlant::new(&link_model, loads, RapierOptions { substeps: cfg.substeps, ..Default::default() })),
        PlantKind::Analytic => {
            // With a drive the spring torque is held over each substep (explicit coupling);
            // semi-implicit Euler, as rapier and the drive's motor side, converges on the
            // gear's torsional modes at the profile's 50 µs, RK4 with a held coupling does not.
            let integrator = if cfg.drive.is_some() { Integrator::SemiImplicitEuler } else { Integrator::Rk4 };
            Box::new(AnalyticPlant::new(link_model.clone(), loads, AnalyticOptions { substeps: cfg.substeps, integrator }))
        }
    };
    let link = match (link_faults, link_loads) {
        (Some(cell), Some(loads)) => Box::new(InjectedLink::new(link, link_model.clone(), loads, cell)),
        _ => link,
    };
    if cfg.drive.is_none() && cfg.human.is_none() {
        return link;
    }
    let drive = cfg.drive.map(|d| {
        let m = crba(&link_model, &mut Workspace::new(), q_start);
        Drive::new(d, *true_model.armature(), V7::from_fn(|i, _| m[(i, i)]), seeds.drive)
    });
    let human = match (cfg.human, truth.human_model()) {
        (Some(h), Some(model)) => Some(HumanArm::new(h, model, *q_start, seeds.human)),
        _ => None,
    };
    Box::new(AsBuiltPlant::new(link, drive, human))
}

fn subject_label(s: Option<Subject>) -> String {
    match s {
        Some(s) if s == Subject::A => "A".into(),
        Some(s) if s == Subject::B => "B".into(),
        Some(s) => format!("{} m, {} kg", s.height_m, s.mass_kg),
        None => "none".into(),
    }
}

/// Runs `cfg` on `task`, checked as by [`RunConfig::validate`]; a configuration error names the field.
pub fn run(cfg: &RunConfig, task: &dyn Trajectory<N>) -> Result<RunResult, ConfigError> {
    run_with(cfg, task, RunOptions::default())
}

/// [`run`] with an observer, a cancel flag and the choice of recording ([`RunOptions`]).
///
/// With faults ([`RunConfig::faults`], [`crate::faults`]) one period `k` also: starts the
/// faults whose onset is `k`; passes the encoder reading and the measurement through them;
/// skips the controller on a missed cycle (the drive holds the last torque) and gives it the
/// measured time since its previous call; delays, clamps or cuts the command at the drive;
/// adds the subject's torques and the payload to the link plant; jitters the next sample
/// instant in a late-cycle window; and, as the operator, resets a latched controller and
/// blends the reference back to the task ([`crate::faults::Operator`]; the recorded reference is
/// the one the controller tracked). Without faults every one of these is skipped and
/// the run is bit for bit the fault-free one.
pub fn run_with(cfg: &RunConfig, task: &dyn Trajectory<N>, mut opts: RunOptions<'_>) -> Result<RunResult, ConfigError> {
    // The fields here; the controller's own checks when it is built below (once).
    cfg.validate_fields()?;
    let duration = cfg.duration_s.unwrap_or_else(|| task.duration());
    let steps = cfg.steps_for(duration)?;
    let seeds = cfg.seeds();
    let truth = cfg.truth;
    let nominal_model = truth.nominal();
    let r0 = task.reference(0.0);
    let mut faults = FaultRuntime::new(&cfg.faults, cfg.sample_period_s, cfg.sensor.resolution_rad(), seeds.faults);
    let link_cell = (faults.is_some() && cfg.faults.acts_on_plant()).then(InjectedLink::cell);
    let mut plant = build_plant(cfg, &r0.q, &seeds, link_cell.clone());
    let mut sensor = Sensor::<N>::new(cfg.sensor, cfg.sample_period_s, seeds.sensor);
    let mut ctl = build_controller(cfg, &nominal_model)?;

    let metadata = run_metadata(cfg, task);
    let mut rec = Recording::new(metadata, &Output::<f64, N>::TERM_NAMES, if opts.record { steps } else { 0 });
    let mut stopped_at = None;
    let measured_clock = cfg.faults.clock == ControllerClock::Measured;
    let mut sup = SupervisionLog { steps: Vec::with_capacity(if opts.record && measured_clock { steps } else { 0 }), ..SupervisionLog::default() };

    plant.reset(&(r0.q + V7::repeat(cfg.initial_offset_rad)), &r0.qd);
    sensor.reset();
    ctl.reset();
    let mut ws = Workspace::<f64, N>::new();
    let mut fault = None;
    let dt = cfg.sample_period_s;
    let delay = cfg.timing.actuation_delay_samples;
    let tau_max = V7::from_fn(|i, _| nominal_model.limits()[i].tau_max);
    // Commands sent to the drive, newest last: enough for the delay and a comm-delay spike.
    let history_len = delay + if faults.is_some() { crate::faults::MAX_COMM_DELAY_SAMPLES } else { 0 } + 1;
    let mut history: VecDeque<V7> = VecDeque::with_capacity(history_len + 1);
    let mut jitter_rng = ChaCha8Rng::seed_from_u64(seeds.timing);
    let mut jitter_prev = 0.0;
    let mut late_prev = 0.0;
    // Time since the controller's previous call (the measured clock), s.
    let mut elapsed = dt;
    // The plant period before the current sample (the sensor's interval with faults), s.
    let mut last_period = dt;
    let mut held: (V7, [V7; 8]) = (V7::zeros(), [V7::zeros(); 8]);
    let mut latched_since: Option<u64> = None;
    // The operator's last reset: (time s, measured position rad).
    let mut reentry: Option<(f64, V7)> = None;
    for k in 0..steps {
        let t = k as f64 * dt;
        let kk = k as u64;
        if let Some(f) = &mut faults {
            for inj in f.begin(kk) {
                sup.counts.injected += 1;
                sup.log(t, LogWhat::Injected(inj));
            }
        }
        let (q, qd) = plant.state();
        let (q_enc, qd_enc) = plant.encoder_state();
        let q_read = match &mut faults {
            None => q_enc,
            Some(f) => f.encoder(kk, &q_enc),
        };
        let meas = if measured_clock { sensor.measure_after(&q_read, &qd_enc, last_period) } else { sensor.measure(&q_read, &qd_enc) };
        let meas = match &mut faults {
            None => meas,
            Some(f) => f.measurement(kk, meas),
        };
        let reference = match (&reentry, &cfg.faults.operator) {
            (Some((t_r, q_r)), Some(op)) => op.reentry(&task.reference(t), q_r, t - t_r),
            _ => task.reference(t),
        };
        let called = faults.as_ref().is_none_or(|f| f.controller_called(kk));
        let ctl_dt = if measured_clock { elapsed } else { dt };
        let (mut event, mut latched) = (None, None);
        let (tau, terms) = if called {
            sup.counts.calls += 1;
            match ctl.step(&meas, &reference, ctl_dt) {
                Ok(o) => {
                    event = o.event;
                    (o.tau, o.terms())
                }
                Err(e) => {
                    if fault.is_none() {
                        fault = Some((t, e.fault.to_string()));
                    }
                    latched = Some(e.fault);
                    (e.tau, [V7::zeros(); 8])
                }
            }
        } else {
            // A missed cycle: the drive holds the last command.
            sup.counts.missed_calls += 1;
            held
        };
        held = (tau, terms);
        if let Some(f) = &event {
            sup.count_event(f);
            sup.log(t, LogWhat::Event(*f));
        }
        match (latched, called) {
            (Some(f), _) => {
                sup.counts.latched_steps += 1;
                if latched_since.is_none() {
                    latched_since = Some(kk);
                    sup.counts.latches += 1;
                    sup.log(t, LogWhat::Latched(f));
                }
            }
            (None, true) => latched_since = None,
            (None, false) => {}
        }
        let tau_ex = plant.applied().disturbance;
        let x = if q.iter().all(|v| v.is_finite()) {
            forward_kinematics(&nominal_model, &mut ws, &q);
            ws.tool_pose().translation.vector
        } else {
            Vector3::repeat(f64::NAN)
        };
        forward_kinematics(&nominal_model, &mut ws, &reference.q);
        let x_d = task.cartesian(t).unwrap_or(ws.tool_pose().translation.vector);
        let sample = Sample { t, q, qd, meas, reference, tau, tau_ex, x_d, x, arm: plant.arm_state(), terms: &terms };
        if opts.record {
            rec.push(&sample);
        }
        // The operator: reset a latched controller once the faults are over (module faults).
        let reset = match (&faults, latched_since) {
            (Some(f), Some(k0)) => f.reset_due(kk, k0),
            _ => false,
        };
        if reset {
            ctl.reset();
            reentry = Some((t, meas.q));
            latched_since = None;
            sup.counts.resets += 1;
            sup.log(t, LogWhat::Reset);
        }
        // Actuation delay: the torque computed now takes effect `delay` periods later (and
        // `extra` more in a comm-delay spike); zero before the first.
        history.push_back(tau);
        if history.len() > history_len {
            history.pop_front();
        }
        let d = delay + faults.as_ref().map_or(0, |f| f.extra_delay(kk));
        let cmd = if history.len() > d { history[history.len() - 1 - d] } else { V7::zeros() };
        let applied = match &faults {
            None => cmd,
            Some(f) => f.amplifier(kk, &cmd, &tau_max),
        };
        if opts.record && measured_clock {
            let injected = faults.as_ref().map_or(0, |f| f.active_mask(kk));
            sup.steps.push(StepStatus { t_real_s: t + jitter_prev + late_prev, dt_s: ctl_dt, called, event, latched, reset, drive_command: applied, injected });
        }
        let observer_stop = opts.observer.as_mut().is_some_and(|f| f(&sample).is_break());
        if observer_stop || opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            stopped_at = Some(t);
            break;
        }
        // Jitter: the next sample instant is `(k+1) t_s + j_{k+1}`.
        let mut period = if cfg.timing.jitter_s > 0.0 {
            let j = jitter_rng.random_range(-cfg.timing.jitter_s..=cfg.timing.jitter_s);
            let p = dt + j - jitter_prev;
            jitter_prev = j;
            p
        } else {
            dt
        };
        if let Some(f) = &mut faults {
            let late = f.instant_offset(kk + 1);
            if late != 0.0 || late_prev != 0.0 {
                period += late - late_prev;
            }
            late_prev = late;
            if let Some(cell) = &link_cell {
                cell.set(f.link(kk));
            }
            f.end(kk);
        }
        plant.step(&applied, period);
        elapsed = if called { period } else { elapsed + period };
        last_period = period;
    }
    // Cancelled: no metrics (`t_from = +∞` takes no sample; `RunOptions::cancel`).
    let abandoned = stopped_at.is_some() && opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let metrics = Metrics::of_recording(&rec, &std::array::from_fn(|i| nominal_model.limits()[i].tau_max), if abandoned { f64::INFINITY } else { 0.0 });
    Ok(RunResult { recording: rec, metrics, fault, stopped_at, supervision: sup })
}

/// The metadata [`run_with`] records for `cfg` on `task` ([`Recording::metadata`], the
/// `/metadata` message of an MCAP log): controller, gains, subject, plant, the run length
/// (`task`: `"<duration> s"`), seed, sample period and the plant options in `extra`. A log
/// that streams while the run runs writes it before the first sample.
pub fn run_metadata(cfg: &RunConfig, task: &dyn Trajectory<N>) -> RunMetadata {
    let duration = cfg.duration_s.unwrap_or_else(|| task.duration());
    let truth = cfg.truth;
    let mut extra = BTreeMap::new();
    extra.insert("nominal".into(), json!(match cfg.nominal { NominalSpec::ModelFree { scale } => format!("model-free (M_bar = {scale} diag M0(q_home))"), NominalSpec::Rnea => "RNEA".into() }));
    extra.insert("substeps".into(), json!(cfg.substeps));
    extra.insert("tde_cutoff_hz".into(), json!(cfg.tde_cutoff_hz));
    extra.insert("tde_delay_samples".into(), json!(cfg.tde_delay_samples));
    extra.insert("tde_velocity".into(), json!(format!("{:?}", cfg.tde_velocity)));
    extra.insert("profile".into(), json!(cfg.profile_name()));
    extra.insert("drive".into(), json!(cfg.drive.is_some()));
    extra.insert("arm_on_cuffs".into(), json!(cfg.human.is_some()));
    extra.insert("actuation_delay_samples".into(), json!(cfg.timing.actuation_delay_samples));
    extra.insert("jitter_s".into(), json!(cfg.timing.jitter_s));
    extra.insert("initial_offset_rad".into(), json!(cfg.initial_offset_rad));
    extra.insert("parameter_error".into(), json!({"mass_rel": truth.error.mass_rel, "com_abs_m": truth.error.com_abs_m, "inertia_rel": truth.error.inertia_rel}));
    if cfg.faults != crate::FaultConfig::none() {
        extra.insert("faults".into(), serde_json::to_value(cfg.faults).unwrap_or_else(|e| json!(e.to_string())));
    }
    RunMetadata {
        controller: cfg.controller.name().into(),
        gains: cfg.controller.gains_json(),
        subject: subject_label(truth.subject()),
        plant: cfg.plant.name().into(),
        task: format!("{duration} s"),
        seed: cfg.seed,
        sample_period_s: cfg.sample_period_s,
        extra,
    }
}

/// Runs `configs` on `task` on `threads` worker threads (a shared queue: each worker takes the
/// next configuration when it finishes one), calling `progress(i, &result)` from the worker
/// as run `i` finishes. Results are in `configs` order; each run is independent and
/// deterministic, so the results do not depend on `threads`. Used by the reproduction, the
/// CLI and Python's `simulate_many`.
pub fn run_many(
    configs: &[RunConfig],
    task: &(dyn Trajectory<N> + Sync),
    threads: usize,
    progress: &(dyn Fn(usize, &Result<RunResult, ConfigError>) + Sync),
) -> Vec<Result<RunResult, ConfigError>> {
    run_many_with(configs, task, threads, progress, None)
}

/// [`run_many`] with a cancel flag: when it is set, running runs stop after their current
/// sample ([`RunResult::stopped_at`]) and runs not yet started are not started (their
/// slot is an error `"run cancelled before it started"`).
pub fn run_many_with(
    configs: &[RunConfig],
    task: &(dyn Trajectory<N> + Sync),
    threads: usize,
    progress: &(dyn Fn(usize, &Result<RunResult, ConfigError>) + Sync),
    cancel: Option<&AtomicBool>,
) -> Vec<Result<RunResult, ConfigError>> {
    use std::sync::Mutex;
    use std::sync::atomic::AtomicUsize;
    let next = AtomicUsize::new(0);
    let out: Vec<Mutex<Option<Result<RunResult, ConfigError>>>> = (0..configs.len()).map(|_| Mutex::new(None)).collect();
    let workers = threads.clamp(1, configs.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(cfg) = configs.get(i) else { break };
                    if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                        *out[i].lock().unwrap_or_else(|p| p.into_inner()) = Some(Err(ConfigError::new("", "run cancelled before it started")));
                        continue;
                    }
                    let r = run_with(cfg, task, RunOptions { cancel, ..RunOptions::default() });
                    progress(i, &r);
                    // A poisoned slot can only come from a panic in `progress`; keep the result anyway.
                    *out[i].lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
                }
            });
        }
    });
    out.into_iter()
        .map(|m| m.into_inner().unwrap_or_else(|p| p.into_inner()).unwrap_or_else(|| Err(ConfigError::new("", "run did not complete"))))
        .collect()
}
