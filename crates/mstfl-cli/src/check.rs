//! `mstfl check-gains`: the mstfl-core gain-condition checker on the command line.
//!
//! Exit status: 0 when every computed condition holds, 1 when one fails (the report is
//! still printed on stdout; the message is on stderr) or when an argument or file is bad.

use clap::{Args, ValueEnum};
use mstfl_core::check::{Condition, LyapunovAnalysis, PerturbationBound, TdeReport};
use mstfl_core::{check_gains, GainCheckInput, GainReport, TdeLoop, TdeVelocity};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Velocity estimator of the TDE loop model (`--tde-velocity`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum VelocityArg {
    /// Sampled velocity (tachometer, observer, or the simulator's true velocity).
    Sampled,
    /// Backward difference of encoder positions (the simulator's default sensor).
    PositionDifference,
}

/// Seconds skipped at the start of a log before the perturbation bounds are taken (the
/// transient, when TDE has no history and the integral winds up).
pub const PERTURBATION_SKIP_S: f64 = 0.5;

/// Options of `check-gains`. Defaults are the paper's Table 1 with σ = 1, t_s = 1.25 ms.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// λ₁ (super-twisting proportional gain).
    #[arg(long, default_value_t = GainCheckInput::<f64>::paper().lambda1)]
    lambda1: f64,
    /// λ₂ (super-twisting integral gain).
    #[arg(long, default_value_t = GainCheckInput::<f64>::paper().lambda2)]
    lambda2: f64,
    /// Control period t_s, s.
    #[arg(long, default_value_t = GainCheckInput::<f64>::paper().sample_period_s)]
    sample_period: f64,
    /// Lipschitz constant σ of eq. (18), in [0, 1]; 1 is the worst case.
    #[arg(long, default_value_t = GainCheckInput::<f64>::paper().sigma)]
    sigma: f64,
    /// Reaching-law floor δ in (0, 1) for Remark A1 (λ/δ); 0 skips it.
    #[arg(long, default_value_t = GainCheckInput::<f64>::paper().delta.unwrap_or(0.0))]
    delta: f64,
    /// Initial surface value s₀, rad/s, for the finite-time bound (35).
    #[arg(long, default_value_t = GainCheckInput::<f64>::paper().s0)]
    s0: f64,
    /// Initial integral state w₀, rad/s², for the bound (35).
    #[arg(long, default_value_t = GainCheckInput::<f64>::paper().w0)]
    w0: f64,
    /// Moreno–Osorio: bound δ₂ = L on |dΔh/dt|, rad/s³ (enables the robust check).
    #[arg(long)]
    disturbance_rate: Option<f64>,
    /// Moreno–Osorio: bound δ₁ in |ρ₁| ≤ δ₁|s|^½ (the paper's ϱ); default 0.
    #[arg(long, default_value_t = 0.0)]
    delta1: f64,
    /// Moreno–Osorio: estimate δ₂ = L from a run's CSV log (`mstfl simulate --out`): the
    /// largest |ĥᵢ(t_k) − ĥᵢ(t_{k−1})| / (t_k − t_{k−1}) over every joint and every sample
    /// after the first 0.5 s (columns `t`, `h_hat_0`, `h_hat_1`, …). Conflicts with
    /// --disturbance-rate.
    #[arg(long, value_name = "LOG.csv", conflicts_with = "disturbance_rate")]
    perturbation_from: Option<PathBuf>,
    /// TDE condition with an actuation delay of D control periods (enables the check on the
    /// SREx nominal with the model-free M̄ = scale · diag M(q_home)); at most 8.
    #[arg(long, value_name = "D")]
    delay_samples: Option<usize>,
    /// The TDE pairs the measured acceleration with v_{k−1} (eq. 17 as printed) instead of
    /// the command that produced it (the default, aligned: v_{k−1−D}).
    #[arg(long)]
    tde_unaligned: bool,
    /// Velocity estimator the controller is fed (and, when aligned, pairs for).
    #[arg(long, value_enum, default_value_t = VelocityArg::PositionDifference)]
    tde_velocity: VelocityArg,
    /// M̄ scale in use (M̄ = scale · diag M(q_home)); the simulator's default is 1.
    #[arg(long, default_value_t = srex_sim::DEFAULT_M_BAR_SCALE)]
    m_bar_scale: f64,
    /// Required margin on the TDE loop's spectral radius (radius < 1 − margin), in [0, 1).
    #[arg(long, default_value_t = 0.0)]
    tde_margin: f64,
    /// Cut-off of the controller's ĥ low-pass, Hz (0 = none), for the TDE loop model.
    #[arg(long, default_value_t = 0.0)]
    tde_cutoff: f64,
    /// Configurations sampled (uniform within the joint limits, seed 7) besides q_home.
    #[arg(long, default_value_t = 200)]
    tde_samples: usize,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// The command-line flag of a `GainCheckInput` field, for error messages.
fn flag(field: &str) -> &str {
    match field {
        "delta2" => "disturbance-rate",
        "sample_period_s" => "sample-period",
        "actuation_delay_samples" => "delay-samples",
        "scale" => "m-bar-scale",
        "margin" => "tde-margin",
        "filter_gain" | "tde_cutoff_hz" => "tde-cutoff",
        f => f,
    }
}

/// Perturbation bounds estimated from a run's log ([`perturbation_from_csv`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LogBounds {
    /// max |ĥᵢ| per joint after the skip, rad/s².
    pub h_hat_max: Vec<f64>,
    /// max |Δĥᵢ/Δt| per joint after the skip, rad/s³.
    pub h_hat_rate_max: Vec<f64>,
    /// Samples used.
    pub samples: usize,
}

impl LogBounds {
    /// The bound used as δ₂ = L: the largest rate over the joints.
    pub fn rate_bound(&self) -> f64 {
        self.h_hat_rate_max.iter().copied().fold(0.0, f64::max)
    }
}

/// Reads `t` and `h_hat_<i>` (i = 0, 1, … while present) from a CSV log and returns, per
/// joint, max |ĥ| and max |ĥ_k − ĥ_{k−1}|/(t_k − t_{k−1}) over the samples with
/// `t ≥ t_0 + 0.5 s`. Errors name the file, the column and the line.
pub fn perturbation_from_csv(path: &Path) -> Result<LogBounds, String> {
    let file = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("--perturbation-from {file}: cannot read: {e}"))?;
    let mut lines = text.lines().enumerate();
    let (_, header) = lines.next().ok_or_else(|| format!("--perturbation-from {file}: empty file (want a CSV header with t, h_hat_0, ...)"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| names.iter().position(|n| *n == name);
    let t_col = col("t").ok_or_else(|| format!("--perturbation-from {file}: no column `t` in the header"))?;
    let h_cols: Vec<usize> = (0..).map_while(|i| col(&format!("h_hat_{i}"))).collect();
    if h_cols.is_empty() {
        return Err(format!("--perturbation-from {file}: no column `h_hat_0` in the header (a log of a TDE controller, written by `mstfl simulate --out`)"));
    }
    let n = h_cols.len();
    let (mut t0, mut prev): (Option<f64>, Option<(f64, Vec<f64>)>) = (None, None);
    let mut bounds = LogBounds { h_hat_max: vec![0.0; n], h_hat_rate_max: vec![0.0; n], samples: 0 };
    for (ln, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        let value = |c: usize| -> Result<f64, String> {
            let raw = fields.get(c).ok_or_else(|| format!("--perturbation-from {file}, line {}: missing column `{}`", ln + 1, names[c]))?;
            let x: f64 = raw.trim().parse().map_err(|_| format!("--perturbation-from {file}, line {}, column `{}`: not a number: {raw:?}", ln + 1, names[c]))?;
            if x.is_finite() { Ok(x) } else { Err(format!("--perturbation-from {file}, line {}, column `{}`: not finite: {raw}", ln + 1, names[c])) }
        };
        let t = value(t_col)?;
        let h = h_cols.iter().map(|&c| value(c)).collect::<Result<Vec<f64>, String>>()?;
        let start = *t0.get_or_insert(t);
        if let Some((tp, hp)) = &prev {
            if t <= *tp {
                return Err(format!("--perturbation-from {file}, line {}, column `t`: time does not increase ({t} after {tp})", ln + 1));
            }
            if t >= start + PERTURBATION_SKIP_S {
                for i in 0..n {
                    bounds.h_hat_max[i] = bounds.h_hat_max[i].max(h[i].abs());
                    bounds.h_hat_rate_max[i] = bounds.h_hat_rate_max[i].max((h[i] - hp[i]).abs() / (t - tp));
                }
                bounds.samples += 1;
            }
        }
        prev = Some((t, h));
    }
    if bounds.samples == 0 {
        return Err(format!("--perturbation-from {file}: no samples after the first {PERTURBATION_SKIP_S} s (the run is too short)"));
    }
    Ok(bounds)
}

/// The TDE condition's input for the SREx nominal (`srex(&SrexParams::default())`) with the
/// model-free M̄ = scale · diag M(q_home), sampled over the joint limits.
fn tde_input(a: &CheckArgs, delay: usize) -> Result<mstfl_core::TdeCheckInput<f64>, String> {
    let model = srex_model::srex(&srex_model::SrexParams::default());
    let (_, cond) = srex_model::sampled_tde_condition(&model, Some(&srex_model::srex_home()), a.tde_samples, 7);
    let velocity = match a.tde_velocity {
        VelocityArg::Sampled => TdeVelocity::Sampled,
        VelocityArg::PositionDifference => TdeVelocity::PositionDifference,
    };
    if !(a.tde_cutoff.is_finite() && a.tde_cutoff >= 0.0) {
        return Err(format!("--tde-cutoff: must be finite and >= 0, got {}", a.tde_cutoff));
    }
    let mut lp = TdeLoop::with_velocity(delay, !a.tde_unaligned, velocity);
    if a.tde_cutoff > 0.0 {
        let dt = a.sample_period;
        lp.filter_gain = dt / (dt + 1.0 / (2.0 * std::f64::consts::PI * a.tde_cutoff));
    }
    cond.check_input(lp, a.m_bar_scale, a.tde_margin).ok_or_else(|| "TDE condition: no positive definite mass matrix was sampled".to_string())
}

/// Runs the command; `Err` is a message for the user (exit 1). The values are forwarded as
/// parsed: mstfl-core's `GainCheckInput::validate` owns their ranges. A report in which a
/// condition fails is printed, then returned as `Err`.
pub fn run(a: &CheckArgs) -> Result<(), String> {
    let log = a.perturbation_from.as_deref().map(perturbation_from_csv).transpose()?;
    let rate = log.as_ref().map(LogBounds::rate_bound).or(a.disturbance_rate);
    let tde = a.delay_samples.map(|d| tde_input(a, d)).transpose()?;
    let input = GainCheckInput {
        lambda1: a.lambda1,
        lambda2: a.lambda2,
        sample_period_s: a.sample_period,
        sigma: a.sigma,
        delta: (a.delta != 0.0).then_some(a.delta),
        s0: a.s0,
        w0: a.w0,
        perturbation: rate.map(|l| PerturbationBound { delta1: a.delta1, delta2: l }),
        tde,
    };
    let report = check_gains(&input).map_err(|e| format!("--{}: {e}", flag(e.parameter)))?;
    if a.json {
        let mut v = report_json(&report);
        if let (Some(b), Some(path)) = (&log, &a.perturbation_from) {
            v["perturbation_from"] = json!({ "file": path.display().to_string(), "skip_s": PERTURBATION_SKIP_S, "samples": b.samples,
                                              "h_hat_max": b.h_hat_max, "h_hat_rate_max": b.h_hat_rate_max, "delta2": b.rate_bound() });
        }
        println!("{}", serde_json::to_string_pretty(&v).map_err(|e| format!("JSON: {e}"))?);
    } else {
        if let (Some(b), Some(path)) = (&log, &a.perturbation_from) {
            println!("Perturbation bound from {} ({} samples after the first {PERTURBATION_SKIP_S} s):", path.display(), b.samples);
            println!("  max |h_hat_i| (rad/s^2): {:?}", b.h_hat_max);
            println!("  max |d h_hat_i / dt| (rad/s^3): {:?}; delta2 = L = {}", b.h_hat_rate_max, b.rate_bound());
        }
        print!("{report}");
    }
    if report.all_hold() { Ok(()) } else { Err("a gain condition fails (see the report)".into()) }
}

fn cond_json(c: &Condition<f64>) -> Value {
    json!({ "condition": c.name, "lhs": c.lhs, "rhs": num(c.rhs), "margin": num(c.margin), "holds": c.holds })
}

/// JSON has no infinity: unbounded right-hand sides become `null`.
fn num(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn analysis_json(a: &LyapunovAnalysis<f64>) -> Value {
    let m = |m: &nalgebra::Matrix2<f64>| json!([[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]]);
    json!({
        "lambda1": a.lambda1, "lambda2": a.lambda2,
        "conditions": [cond_json(&a.c1), cond_json(&a.c2)],
        "R": m(&a.r), "D": m(&a.d), "eig_R": a.eig_r, "eig_D": a.eig_d, "det_D": a.det_d,
        "V0": a.v0, "time_bound_s": a.time_bound, "holds": a.holds(),
    })
}

/// The report as a JSON object (used by `--json` and by tests).
pub fn report_json(r: &GainReport<f64>) -> Value {
    let i = &r.input;
    json!({
        "input": { "lambda1": i.lambda1, "lambda2": i.lambda2, "sample_period_s": i.sample_period_s, "sigma": i.sigma, "delta": i.delta, "s0": i.s0, "w0": i.w0,
                   "delta1": i.perturbation.map(|p| p.delta1), "disturbance_rate": i.perturbation.map(|p| p.delta2) },
        "near": analysis_json(&r.near),
        "far": r.far.as_ref().map(analysis_json),
        "robust_near": r.robust_near.as_ref().map(|c| c.iter().map(cond_json).collect::<Vec<_>>()),
        "robust_far": r.robust_far.as_ref().map(|c| c.iter().map(cond_json).collect::<Vec<_>>()),
        "tde": r.tde.as_ref().map(tde_json),
        "all_hold": r.all_hold(),
    })
}

fn tde_json(t: &TdeReport<f64>) -> Value {
    let i = &t.input;
    let l = &i.tde_loop;
    let pair = |p: Option<(f64, f64)>| p.map(|(a, b)| json!([a, b]));
    let vel = |v: TdeVelocity| match v {
        TdeVelocity::Sampled => "sampled",
        TdeVelocity::PositionDifference => "position-difference",
    };
    json!({
        "delay_samples": l.delay_samples, "compensated_delay_samples": l.compensated_delay_samples, "aligned": l.aligned(),
        "velocity": vel(l.velocity), "paired_velocity": vel(l.paired_velocity), "filter_gain": l.filter_gain,
        "mu_range": [i.mu_min, i.mu_max], "m_bar_scale": i.scale, "margin": i.margin,
        "stable_mu_range": pair(t.stable_mu), "stable_scale_range": pair(t.stable_scale),
        "recommended_scale": t.recommended.map(|r| r.0), "recommended_radius": t.recommended.map(|r| r.1),
        "worst_radius": num(t.worst_radius), "condition": cond_json(&t.condition),
    })
}
