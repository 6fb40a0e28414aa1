//! `mstfl simulate`: one closed-loop run with every option, and `mstfl export-urdf`.

use crate::signals::Signals;
use clap::Args;
use mstfl_core::{MstflGains, Output, PAPER_SAMPLE_PERIOD_S, PdGains, PidGains, StsmcGains};
use nalgebra::SVector;
use serde::Serialize;
use srex_model::{SrexParams, Subject, srex};
use srex_report::atomic::{FileError, FileOp};
use srex_report::plots::run_figure_jobs;
use srex_report::reproduce::task_at_speed;
use srex_report::run_dir::RunDir;
use srex_report::{LogError, McapLog, McapOptions, Scene, write_csv};
use srex_sim::{
    BASELINE_PD_OMEGA, BASELINE_PID, ControllerSpec, DEFAULT_M_BAR_SCALE, JointSineTask, NominalSpec, ParameterError, PlantKind, Profile, RunConfig, RunOptions, RunResult, Sample, SensorConfig,
    Trajectory, TruthConfig, VelocitySource, run_metadata, run_with,
};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;

/// Table 1's value of a per-joint MSTFLTDC gain (every joint is equal), for CLI defaults.
fn paper(f: fn(&MstflGains<f64, 7>) -> &SVector<f64, 7>) -> f64 {
    f(&MstflGains::paper())[0]
}

/// Options of `simulate`. Defaults: MSTFLTDC with Table 1 gains, subject A, rapier plant,
/// the triangle task, the reproduction's plant and sensor settings ([`RunConfig::paper`]).
/// Every default is read from the library's constructors; every value is checked by
/// [`RunConfig::validate`] (the error names the field).
#[derive(Args, Debug, Serialize)]
pub struct SimulateArgs {
    /// Controller: mstfltdc, stsmc, tdc, ctc or pid.
    #[arg(long, default_value = "mstfltdc")]
    controller: String,
    /// Surface slope ρ, 1/s (MSTFLTDC, STSMC).
    #[arg(long, default_value_t = paper(MstflGains::rho))]
    rho: f64,
    /// λ₁ (MSTFLTDC, STSMC).
    #[arg(long, default_value_t = paper(MstflGains::lambda1))]
    lambda1: f64,
    /// λ₂ (MSTFLTDC, STSMC).
    #[arg(long, default_value_t = paper(MstflGains::lambda2))]
    lambda2: f64,
    /// Reaching-law δ (MSTFLTDC).
    #[arg(long, default_value_t = paper(MstflGains::delta))]
    delta: f64,
    /// Reaching-law α (MSTFLTDC).
    #[arg(long, default_value_t = paper(MstflGains::alpha))]
    alpha: f64,
    /// Reaching-law p (MSTFLTDC).
    #[arg(long, default_value_t = paper(MstflGains::p))]
    p: f64,
    /// PD natural frequency ω, rad/s (TDC, CTC: K_p = ω², K_d = 2ω).
    #[arg(long, default_value_t = BASELINE_PD_OMEGA)]
    omega: f64,
    /// PID gains K_p (N·m/rad), K_i (N·m/(rad·s)), K_d (N·m·s/rad), comma-separated.
    #[arg(long, default_value_t = format!("{},{},{}", BASELINE_PID.0, BASELINE_PID.1, BASELINE_PID.2))]
    pid: String,
    /// Nominal model: model-free or rnea (default: model-free for MSTFLTDC/STSMC/TDC, rnea for CTC/PID).
    #[arg(long)]
    nominal: Option<String>,
    /// Scale of M̄ = scale · diag M₀(q_home) for the model-free nominal.
    #[arg(long, default_value_t = DEFAULT_M_BAR_SCALE)]
    m_bar_scale: f64,
    /// Subject: A, B, or HEIGHT_M,MASS_KG (e.g. 1.60,55).
    #[arg(long, default_value = "A")]
    subject: String,
    /// Plant: rapier or analytic.
    #[arg(long, default_value = "rapier")]
    plant: String,
    /// Plant profile: ideal (the reproduction's plant) or srex (the SREx as built:
    /// drive train, motor encoder, delay, arm on cuffs; docs/srex-as-built.md). The options
    /// below without a default take the profile's value.
    #[arg(long, default_value = "ideal")]
    profile: String,
    /// Task speed: 1 (the paper's 15 s lap), 2 or 3 (laps of 7.5 s, 5 s; the run repeats
    /// the lap so it lasts 15 s at every speed).
    #[arg(long, default_value_t = 1)]
    speed: usize,
    /// Physics substeps per control period (default: the profile's; ideal 4, srex 25).
    #[arg(long)]
    substeps: Option<usize>,
    /// Actuation delay, control periods (default: the profile's; ideal 0, srex 1).
    #[arg(long)]
    actuation_delay: Option<usize>,
    /// Half-width of the sample-instant jitter, s (default: the profile's; ideal 0, srex 1e-5).
    #[arg(long)]
    jitter: Option<f64>,
    /// Start offset from the reference on every joint, degrees (default: the profile's; ideal 0, srex 5).
    #[arg(long)]
    initial_offset_deg: Option<f64>,
    /// Task: triangle or elbow (elbow flexion–extension in joint space).
    #[arg(long, default_value = "triangle")]
    task: String,
    /// Scale of the default external disturbance (0 = none).
    #[arg(long, default_value_t = 1.0)]
    disturbance: f64,
    /// Scale of the default joint friction (0 = none).
    #[arg(long, default_value_t = 1.0)]
    friction: f64,
    /// Relative mass/inertia error bound of the plant vs the nominal.
    #[arg(long, default_value_t = ParameterError::default().mass_rel)]
    mass_error: f64,
    /// White velocity noise standard deviation, rad/s.
    #[arg(long, default_value_t = SensorConfig::default().velocity_noise_std)]
    velocity_noise: f64,
    /// Encoder counts per joint revolution (0 = no quantisation; default: the profile's,
    /// ideal 13107200 at the link, srex 200000 = 2000 per motor revolution through 100:1).
    #[arg(long)]
    encoder_counts: Option<u64>,
    /// Use the true velocity (plus noise) instead of the encoder's backward difference.
    #[arg(long)]
    true_velocity: bool,
    /// One-sample measurement delay.
    #[arg(long)]
    delay: bool,
    /// Low-pass cut-off on ĥ, Hz (0 = off).
    #[arg(long, default_value_t = 0.0)]
    tde_cutoff: f64,
    /// Actuation delay the controller's TDE compensates, samples (0 = eq. 17 as printed).
    #[arg(long, default_value_t = 0)]
    tde_delay: usize,
    /// Velocity estimator the TDE pairs with: sampled (eq. 17 as printed) or
    /// position-difference (the encoder's backward difference; as in check-gains).
    #[arg(long, default_value = "sampled")]
    tde_velocity: String,
    /// Use the library's recommended TDE configuration for this plant (aligned TDE and the
    /// M̄ scale from the delayed TDE condition; overrides --m-bar-scale, --tde-delay,
    /// --tde-velocity and --tde-cutoff).
    #[arg(long)]
    recommended: bool,
    /// Control period t_s, s.
    #[arg(long, default_value_t = PAPER_SAMPLE_PERIOD_S)]
    sample_period: f64,
    /// Run length, s (default: the task's).
    #[arg(long)]
    duration: Option<f64>,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory (a run directory with manifest.json) for the MCAP log, written while
    /// the run runs, the CSV and the figures (nothing is written without it). It must be new
    /// or empty, unless --force.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the run in --out whole (it is written beside it and swapped in when done).
    #[arg(long, alias = "replace")]
    force: bool,
    /// Print the metrics as JSON (non-finite numbers as "NaN", "Infinity", "-Infinity").
    #[arg(long)]
    json: bool,
}

/// Parses `A`, `B` or `HEIGHT,MASS` (the ranges are checked by the run's validation).
pub fn parse_subject(s: &str) -> Result<Subject, String> {
    match s {
        "A" | "a" => Ok(Subject::A),
        "B" | "b" => Ok(Subject::B),
        _ => {
            let bad = || format!("--subject must be A, B or HEIGHT_M,MASS_KG (got '{s}')");
            let (h, m) = s.split_once(',').ok_or_else(bad)?;
            let h: f64 = h.trim().parse().map_err(|_| bad())?;
            let m: f64 = m.trim().parse().map_err(|_| bad())?;
            Ok(Subject { height_m: h, mass_kg: m })
        }
    }
}

fn controller(a: &SimulateArgs) -> Result<ControllerSpec, String> {
    let e = |g: mstfl_core::GainError| format!("invalid gains: {g}");
    Ok(match a.controller.to_lowercase().as_str() {
        "mstfltdc" => ControllerSpec::Mstfltdc(MstflGains::uniform(a.rho, a.lambda1, a.lambda2, a.delta, a.alpha, a.p).map_err(e)?),
        "stsmc" => ControllerSpec::Stsmc(StsmcGains::uniform(a.rho, a.lambda1, a.lambda2).map_err(e)?),
        "tdc" => ControllerSpec::Tdc(PdGains::critically_damped(a.omega).map_err(e)?),
        "ctc" => ControllerSpec::Ctc(PdGains::critically_damped(a.omega).map_err(e)?),
        "pid" => {
            let v: Result<Vec<f64>, _> = a.pid.split(',').map(|x| x.trim().parse::<f64>()).collect();
            match v.as_deref() {
                Ok(&[kp, ki, kd]) => ControllerSpec::Pid(PidGains::new(SVector::repeat(kp), SVector::repeat(ki), SVector::repeat(kd)).map_err(e)?),
                _ => return Err(format!("--pid must be three comma-separated numbers KP,KI,KD (got '{}')", a.pid)),
            }
        }
        other => return Err(format!("--controller must be one of mstfltdc, stsmc, tdc, ctc, pid (got '{other}')")),
    })
}

/// Builds the run configuration from the arguments (parsed, not validated: [`run_simulate`] validates).
pub fn config(a: &SimulateArgs) -> Result<RunConfig, String> {
    let spec = controller(a)?;
    let subject = parse_subject(&a.subject)?;
    let profile = Profile::from_name(&a.profile).ok_or_else(|| format!("--profile must be 'ideal' or 'srex' (got '{}')", a.profile))?;
    let mut cfg = RunConfig::for_profile(profile, subject, spec, a.seed);
    cfg.plant = PlantKind::from_name(&a.plant).ok_or_else(|| format!("--plant must be 'rapier' or 'analytic' (got '{}')", a.plant))?;
    if let Some(n) = a.substeps {
        cfg.substeps = n;
    }
    if let Some(d) = a.actuation_delay {
        cfg.timing.actuation_delay_samples = d;
    }
    if let Some(j) = a.jitter {
        cfg.timing.jitter_s = j;
    }
    if let Some(o) = a.initial_offset_deg {
        cfg.initial_offset_rad = o.to_radians();
    }
    cfg.nominal = match a.nominal.as_deref() {
        Some("model-free") => NominalSpec::ModelFree { scale: a.m_bar_scale },
        Some("rnea") => NominalSpec::Rnea,
        Some(n) => return Err(format!("--nominal must be 'model-free' or 'rnea' (got '{n}')")),
        None => match cfg.nominal {
            NominalSpec::ModelFree { .. } => NominalSpec::ModelFree { scale: a.m_bar_scale },
            n => n,
        },
    };
    cfg.scale_disturbance(a.disturbance);
    cfg.scale_friction(a.friction);
    cfg.truth.error = ParameterError { mass_rel: a.mass_error, inertia_rel: a.mass_error, ..ParameterError::default() };
    cfg.sensor = SensorConfig {
        counts_per_rev: a.encoder_counts.unwrap_or(cfg.sensor.counts_per_rev),
        velocity: if a.true_velocity { VelocitySource::True } else { VelocitySource::BackwardDifference },
        velocity_noise_std: a.velocity_noise,
        one_sample_delay: a.delay,
    };
    cfg.tde_cutoff_hz = a.tde_cutoff;
    cfg.tde_delay_samples = a.tde_delay;
    cfg.tde_velocity = match a.tde_velocity.to_ascii_lowercase().as_str() {
        "sampled" => mstfl_core::TdeVelocity::Sampled,
        "position-difference" => mstfl_core::TdeVelocity::PositionDifference,
        other => return Err(format!("--tde-velocity must be 'sampled' or 'position-difference' (got '{other}')")),
    };
    cfg.sample_period_s = a.sample_period;
    cfg.duration_s = a.duration;
    if a.recommended {
        cfg = srex_sim::recommended_setup(&cfg).map_err(|e| format!("--recommended: {e}"))?.apply(cfg);
    }
    Ok(cfg)
}

/// Runs `simulate`: the configuration is checked first, then `--out` is opened (a run
/// directory), the run streams its MCAP log (srex-report `McapLog`, chunks every 0.25 s of
/// simulated time) and the metrics are printed; then the CSV and the figures are written
/// and the manifest last. A signal stops the run after its current sample; the MCAP is
/// closed (complete up to that sample), the CSV and the figures are skipped, the manifest
/// says `interrupted` with `stopped_at_s`, and the exit code is 130 (SIGINT) or 143 (SIGTERM).
pub fn run_simulate(a: &SimulateArgs, signals: &Signals) -> Result<ExitCode, String> {
    let cfg = config(a)?;
    // Validate before building the task: the triangle's inverse kinematics is the costly part
    // of a run's set-up (seconds in a debug build), and a bad argument must not wait for it.
    cfg.validate().map_err(|e| format!("invalid configuration: {e}"))?;
    let task: Box<dyn Trajectory<7> + Sync> = match a.task.as_str() {
        "triangle" => Box::new(task_at_speed(a.speed).map_err(|e| e.to_string())?),
        "elbow" => Box::new(JointSineTask::elbow_flexion()),
        other => return Err(format!("--task must be 'triangle' or 'elbow' (got '{other}')")),
    };
    let samples = cfg.steps_for(cfg.duration_s.unwrap_or_else(|| task.duration())).map_err(|e| format!("invalid configuration: {e}"))?;
    let Some(out) = &a.out else {
        return simulate(a, &cfg, task.as_ref(), samples, None, signals).map(|_| exit_code(signals));
    };
    let config = serde_json::json!({"arguments": a, "run_config": format!("{cfg:?}"), "samples": samples});
    let mut dir = crate::outputs::open(out, a.force, "mstfl simulate", config, signals)?;
    let result = simulate(a, &cfg, task.as_ref(), samples, Some(&mut dir), signals);
    let details = match &result {
        Ok((r, messages)) => serde_json::json!({
            "stopped_at_s": r.stopped_at, "samples": r.recording.len(), "mcap_messages": messages,
            "mcap_flush_interval_s": McapOptions::default().flush_interval_s,
        }),
        Err(_) => serde_json::json!({}),
    };
    crate::outputs::finish(dir, result.map(|_| ()), signals, details)
}

fn exit_code(signals: &Signals) -> ExitCode {
    match signals.received() {
        Some((name, code)) => {
            eprintln!("interrupted by {name}");
            ExitCode::from(code)
        }
        None => ExitCode::SUCCESS,
    }
}

/// The run, its printed metrics and (with `dir`) its files; returns the run and the number of
/// MCAP messages written.
fn simulate(a: &SimulateArgs, cfg: &RunConfig, task: &(dyn Trajectory<7> + Sync), samples: usize, dir: Option<&mut RunDir>, signals: &Signals) -> Result<(RunResult, u64), String> {
    let stem = cfg.controller.name().to_lowercase();
    let names: Vec<String> = Output::<f64, 7>::TERM_NAMES.iter().map(|s| s.to_string()).collect();
    let log_error = |dir: &RunDir, path: &std::path::Path, e: LogError| match e {
        LogError::File(f) => f.to_string(),
        e => FileError::new(FileOp::Writing, &dir.shown(path), e).to_string(),
    };
    let mut log = match &dir {
        Some(d) => {
            let path = d.root().join(format!("{stem}.mcap"));
            let file = d.open(&path).map_err(|e| e.to_string())?;
            Some((McapLog::<_, 7>::new(file, &run_metadata(cfg, task), &names, samples, Some(&Scene::srex(&cfg.truth.params)), &McapOptions::default()).map_err(|e| log_error(d, &path, e))?, path))
        }
        None => None,
    };
    let mut log_failure = None;
    let flag = signals.flag();
    let t0 = std::time::Instant::now();
    let r = {
        let mut observer = |s: &Sample<'_, 7>| {
            if let Some((l, _)) = &mut log {
                if let Err(e) = l.push(s) {
                    log_failure = Some(e);
                    return ControlFlow::Break(());
                }
            }
            ControlFlow::Continue(())
        };
        run_with(cfg, task, RunOptions { observer: Some(&mut observer), cancel: Some(&flag), record: true })
    };
    if let (Some(e), Some(d), Some((_, path))) = (log_failure, &dir, &log) {
        return Err(log_error(d, path, e));
    }
    let r = r.map_err(|e| format!("invalid configuration: {e}"))?;
    print_metrics(a, cfg, &r, t0.elapsed().as_secs_f64())?;
    let Some(dir) = dir else { return Ok((r, 0)) };
    let mut messages = 0;
    if let Some((l, path)) = log {
        let (n, file) = l.finish().map_err(|e| log_error(dir, &path, e))?;
        messages = n;
        dir.commit(file).map_err(|e| e.to_string())?;
    }
    if r.stopped_at.is_some() || dir.cancelled() {
        return Ok((r, messages));
    }
    let root = dir.root().to_path_buf();
    dir.write(&root.join(format!("{stem}.csv")), |f| write_csv(&r.recording, f)).map_err(|e| e.to_string())?;
    for (path, render) in run_figure_jobs(&r.recording, &root, &stem, cfg.controller.name()) {
        if dir.cancelled() {
            break;
        }
        dir.render(&path, render).map_err(|e| e.to_string())?;
    }
    Ok((r, messages))
}

fn print_metrics(a: &SimulateArgs, cfg: &RunConfig, r: &RunResult, elapsed_s: f64) -> Result<(), String> {
    let m = &r.metrics;
    if a.json {
        let mut v = srex_report::json::to_value(m).map_err(|e| format!("metrics to JSON: {e}"))?;
        v["controller"] = cfg.controller.name().into();
        v["gains"] = cfg.controller.gains_json();
        v["seed"] = cfg.seed.into();
        v["stable"] = r.stable().into();
        v["unstable_reasons"] = r.stability().describe().into();
        v["fault"] = r.fault.as_ref().map(|(t, f)| format!("t = {t:.4} s: {f}")).into();
        v["stopped_at_s"] = srex_report::json::to_value(&r.stopped_at).map_err(|e| format!("metrics to JSON: {e}"))?;
        let text = serde_json::to_string_pretty(&v).map_err(|e| format!("metrics to JSON: {e}"))?;
        return crate::print_stdout(&format!("{text}\n"));
    }
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "{} on the {} plant, {:.2} s simulated in {:.2} s", cfg.controller.name(), cfg.plant.name(), r.recording.t.last().copied().unwrap_or(0.0), elapsed_s);
    if let Some(t) = r.stopped_at {
        let _ = writeln!(s, "  STOPPED at t = {t:.4} s (interrupted): the metrics cover [0, {t:.4}] s");
    }
    let _ = writeln!(s, "  joint RMS error   {:.6} rad", m.rms_error_rad);
    let _ = writeln!(s, "  Cartesian RMS     {:.6} m", m.rms_error_cartesian_m);
    let _ = writeln!(s, "  max joint error   {:.6} rad ({:.3}°)", m.max_error_rad, m.max_error_rad.to_degrees());
    let _ = writeln!(s, "  RMS torque        {:.4} N·m", m.rms_torque_nm);
    let _ = writeln!(s, "  chattering index  {:.5}", m.chattering);
    let _ = writeln!(s, "  torque TV         {:.1} N·m/s", m.torque_tv_per_s);
    let _ = writeln!(s, "  worst-joint chattering {:.4} N·m ({:.2} % of its limit)", m.chattering_max_nm, 100.0 * m.chattering_max_rel);
    let _ = writeln!(s, "  torque saturated  {:.1} % of samples", 100.0 * m.saturation_fraction);
    let _ = writeln!(s, "  reaching active   {:.1} % of samples", 100.0 * m.reaching_active_fraction);
    let v = r.stability();
    let _ = writeln!(s, "  stable            {}", if v.is_stable() { "yes".to_string() } else { format!("NO: {}", v.describe().join("; ")) });
    if let Some((t, f)) = &r.fault {
        let _ = writeln!(s, "  FAULT at t = {t:.4} s: {f}");
    }
    crate::print_stdout(&s)
}

/// Options of `export-urdf`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Subject whose arm segments are merged into the links: A, B, none, or HEIGHT_M,MASS_KG.
    #[arg(long, default_value = "none")]
    subject: String,
    /// Output file (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `export-urdf`.
pub fn run_export(a: &ExportArgs) -> Result<(), String> {
    let subject = if a.subject == "none" { None } else { Some(parse_subject(&a.subject)?) };
    if let Some(s) = subject {
        TruthConfig::with_subject(s).validate().map_err(|e| format!("invalid subject: truth.{e}"))?;
    }
    let model = srex(&SrexParams { subject, ..SrexParams::default() });
    let xml = model.to_urdf_string("srex");
    match &a.out {
        Some(p) => srex_report::atomic::write_atomic(p, |f| std::io::Write::write_all(f, xml.as_bytes())).map_err(|e| e.to_string()),
        None => crate::print_stdout(&format!("{xml}\n")),
    }
}
