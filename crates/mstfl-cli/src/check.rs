//! `mstfl check-gains`: the mstfl-core gain-condition checker on the command line.

use clap::Args;
use mstfl_core::check::{Condition, LyapunovAnalysis, PerturbationBound};
use mstfl_core::{check_gains, GainCheckInput, GainReport};
use serde_json::{json, Value};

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
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// The command-line flag of a `GainCheckInput` field, for error messages.
fn flag(field: &str) -> &str {
    match field {
        "delta2" => "disturbance-rate",
        "sample_period_s" => "sample-period",
        f => f,
    }
}

/// Runs the command; `Err` is a message for the user. The values are forwarded as parsed:
/// mstfl-core's `GainCheckInput::validate` owns their ranges.
pub fn run(a: &CheckArgs) -> Result<(), String> {
    let input = GainCheckInput {
        lambda1: a.lambda1,
        lambda2: a.lambda2,
        sample_period_s: a.sample_period,
        sigma: a.sigma,
        delta: (a.delta != 0.0).then_some(a.delta),
        s0: a.s0,
        w0: a.w0,
        perturbation: a.disturbance_rate.map(|l| PerturbationBound { delta1: a.delta1, delta2: l }),
        tde: None,
    };
    let report = check_gains(&input).map_err(|e| format!("--{}: {e}", flag(e.parameter)))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report_json(&report)).expect("json"));
    } else {
        print!("{report}");
    }
    Ok(())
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
        "all_hold": r.all_hold(),
    })
}
