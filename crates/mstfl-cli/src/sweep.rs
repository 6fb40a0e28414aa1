//! `mstfl sweep`: a population sweep (srex-sweep) on the local cores, resumable, and
//! `mstfl sweep SPEC --replay RUN --out DIR`: one run of it alone, with its full outputs.
//!
//! # A sweep
//!
//! The specification (TOML; a `.json` file is read as the same structure in JSON) is parsed
//! and every run validated before anything is written; an error names the file and the key
//! (exit 1, as every other command's bad input). `--out` is then opened as a results
//! directory (srex-sweep's `SweepDir`: `sweep.json`, `status.json`, `parts/*.parquet`,
//! `mcap/`), resuming it when it holds this specification's sweep and refusing another's.
//! Runs go to a pool of `--threads` workers; finished rows are written as Parquet parts
//! (every `output.rows_per_part` rows, or after [`FLUSH_INTERVAL_S`]), atomically, with
//! `status.json` after each part. Progress goes to stderr: a bar on a terminal, else one
//! plain line every [`PLAIN_INTERVAL_S`] (CI logs; also with `--no-progress`). The summary
//! goes to stdout.
//!
//! SIGINT or SIGTERM ([`crate::signals`]) stops the runs after their current control
//! period; the rows already finished are written, `status.json` says `interrupted`, and the
//! command exits 130 (SIGINT) or 143 (SIGTERM). The same command resumes: the runs in the
//! parts are never computed again, and the rows do not depend on how the sweep was split.
//!
//! # A replay
//!
//! `--replay RUN` runs run `RUN` alone with exactly the configuration the sweep gave it
//! (`Plan::run`) and writes a run directory like `mstfl simulate --out` (srex-report
//! `run_dir`: atomic files, `manifest.json` last): `metrics.json` (the sweep's row for the run,
//! column for column, and srex-sim's metrics; non-finite numbers as `"NaN"`, srex-report
//! `json`), `run-NNNNNN.mcap`, `run-NNNNNN.csv` and the run's figures. The metrics are the
//! sweep row's, bit for bit.

use crate::signals::Signals;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use serde_json::{Map, Value, json};
use srex_report::atomic::{FileError, FileOp};
use srex_report::run_dir::RunDir;
use srex_sim::Trajectory;
use srex_sweep::{Cell, LocalOptions, Plan, Progress, Row, Status, SweepDir, SweepSpec, run_local};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

/// Seconds between the plain progress lines (stderr not a terminal, or `--no-progress`).
pub const PLAIN_INTERVAL_S: f64 = 10.0;
/// Longest time finished rows wait in memory before they are written as a part, s.
pub const FLUSH_INTERVAL_S: f64 = 10.0;
/// Most worker threads `--threads` accepts.
pub const MAX_THREADS: usize = 256;
/// Runs listed by `--dry-run`.
const DRY_RUN_SHOWN: usize = 10;

/// Options of `sweep`.
#[derive(Args, Debug, Serialize)]
pub struct SweepArgs {
    /// The sweep specification: TOML, or JSON when the file name ends in `.json` (the same
    /// structure). Every key with its unit and default is listed in the docs of srex-sweep's
    /// `spec` module; examples are in examples/sweeps/.
    #[arg(value_name = "SPEC")]
    spec: PathBuf,
    /// Results directory: sweep.json (the specification), status.json, parts/*.parquet (one
    /// row per run) and mcap/. It must be new, empty, or hold this specification's sweep,
    /// which is then resumed; another specification's is refused. With --replay: the run
    /// directory of that one run (new or empty, unless --force).
    #[arg(long, value_name = "DIR", required_unless_present = "dry_run")]
    out: Option<PathBuf>,
    /// Worker threads (0 = every core).
    #[arg(long, value_name = "N", default_value_t = 0)]
    threads: usize,
    /// No progress bar: one plain progress line every 10 s on stderr (what is printed when
    /// stderr is not a terminal).
    #[arg(long)]
    no_progress: bool,
    /// Print the number of samples, controllers and runs and the first runs' inputs, and
    /// run nothing.
    #[arg(long, conflicts_with = "replay")]
    dry_run: bool,
    /// Run run number RUN of the sweep alone, with the configuration the sweep gives it, and
    /// write its metrics.json (the sweep's row for it), MCAP log, CSV and figures into --out.
    #[arg(long, value_name = "RUN")]
    replay: Option<usize>,
    /// With --replay: replace the run directory in --out whole.
    #[arg(long, requires = "replay")]
    force: bool,
}

/// Runs the command (module docs).
pub fn run(a: &SweepArgs, signals: &Signals) -> Result<ExitCode, String> {
    if a.threads > MAX_THREADS {
        return Err(format!("--threads must be in 0 ..= {MAX_THREADS} (0 = every core; got {})", a.threads));
    }
    let (spec, plan) = load(&a.spec)?;
    if a.dry_run {
        return dry_run(&a.spec, &spec, &plan).map(|()| ExitCode::SUCCESS);
    }
    let Some(out) = &a.out else {
        return Err("--out DIR is required (except with --dry-run)".into());
    };
    match a.replay {
        Some(r) => replay(a, &spec, &plan, r, out, signals),
        None => sweep(a, &spec, &plan, out, signals),
    }
}

/// Reads and resolves the specification at `path`; errors name the file and the key.
fn load(path: &Path) -> Result<(SweepSpec, Plan), String> {
    let text = std::fs::read_to_string(path).map_err(|e| FileError::new(FileOp::Reading, path, e).to_string())?;
    let json = path.extension().is_some_and(|x| x.eq_ignore_ascii_case("json"));
    let spec = if json { SweepSpec::from_json(&text) } else { SweepSpec::from_toml(&text) }.map_err(|e| format!("{}: {e}", path.display()))?;
    let plan = Plan::new(&spec).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((spec, plan))
}

/// `12 s`, `3 min 05 s`, `2 h 07 min`; `?` when unknown.
fn duration(s: f64) -> String {
    if !s.is_finite() || s < 0.0 {
        return "?".into();
    }
    let t = s.round() as u64;
    match t {
        0..60 => format!("{t} s"),
        60..3600 => format!("{} min {:02} s", t / 60, t % 60),
        _ => format!("{} h {:02} min", t / 3600, (t % 3600) / 60),
    }
}

fn label(spec: &SweepSpec) -> String {
    if spec.name.is_empty() { "sweep".into() } else { format!("sweep {:?}", spec.name) }
}

/// A warning when the runs are too short for srex-sim's verdicts: fewer than
/// `LIMIT_CYCLE_MIN_WINDOW_S` of samples after the `TRANSIENT_S` transient, so every run is
/// "not judged" (`stable` false, instability `too_short`) and `within_3deg` judges nothing.
fn short_run_warning(spec: &SweepSpec, plan: &Plan) -> Option<String> {
    let run_s = spec.duration_s.unwrap_or_else(|| plan.task().duration());
    let needed_s = srex_sim::TRANSIENT_S + srex_sim::LIMIT_CYCLE_MIN_WINDOW_S;
    (run_s < needed_s).then(|| {
        format!(
            "warning: the runs last {run_s} s, less than the {needed_s} s the verdicts need ({} s transient, then {} s to judge): every run will be `not judged` (stable = false, instability too_short)",
            srex_sim::TRANSIENT_S,
            srex_sim::LIMIT_CYCLE_MIN_WINDOW_S
        )
    })
}

fn dry_run(path: &Path, spec: &SweepSpec, plan: &Plan) -> Result<(), String> {
    use std::fmt::Write as _;
    let task_s = plan.task().duration();
    let run_s = spec.duration_s.unwrap_or(task_s);
    if let Some(w) = short_run_warning(spec, plan) {
        eprintln!("{w}");
    }
    let c = spec.controllers.len();
    let mut s = String::new();
    let _ = writeln!(s, "{} ({}): seed {}, {} sampling, profile {}, plant {}, task speed {}, {} s per run", label(spec), path.display(), spec.seed, format!("{:?}", spec.sampling).to_lowercase(), spec.profile, spec.plant, spec.speed, run_s);
    let _ = writeln!(s, "  samples      {}", plan.samples());
    let names: Vec<String> = spec.controllers.iter().map(|c| format!("{:?}", c.name)).collect();
    let _ = writeln!(s, "  controllers  {c}: {}", names.join(", "));
    let _ = writeln!(s, "  runs         {} (every sample × every controller: run r is sample r / {c}, controller r mod {c})", plan.runs());
    let _ = writeln!(s, "  simulated    {} in total", duration(plan.runs() as f64 * run_s));
    let _ = writeln!(s, "  parts        {} rows each", spec.output.rows_per_part);
    let shown = plan.runs().min(DRY_RUN_SHOWN);
    let _ = writeln!(s, "the first {shown} runs:");
    let _ = writeln!(s, "{:>6} {:>6}  {:<6} {:>8} {:>8} {:>6} {:>8} {:>5} {:>11}  controller", "run", "sample", "sex", "height%", "height_m", "bmi%", "mass_kg", "delay", "disturbance");
    for r in 0..shown {
        let run = plan.run(r).map_err(|e| format!("{}: {e}", path.display()))?;
        let v = &run.values;
        let _ = writeln!(
            s,
            "{:>6} {:>6}  {:<6} {:>8.1} {:>8.3} {:>6.1} {:>8.2} {:>5} {:>11}  {}",
            r, run.sample, v.sex, v.height_percentile, v.height_m, v.bmi_percentile, v.mass_kg, v.delay_samples, v.disturbance_scale, spec.controllers[run.controller].name
        );
    }
    let _ = writeln!(s, "(delay: plant actuation delay, control periods; disturbance: × the profile's disturbance)");
    crate::print_stdout(&s)
}

/// Progress on stderr: a bar, or a plain line every [`PLAIN_INTERVAL_S`].
struct Reporter {
    bar: Option<ProgressBar>,
    last_line: Mutex<Instant>,
}

fn progress_text(p: &Progress) -> String {
    format!("{:.2} runs/s, eta {}, {} unstable, {} errors", p.runs_per_s(), duration(p.eta_s()), p.unstable, p.errors)
}

impl Reporter {
    fn new(total: usize, resumed: usize, bar: bool) -> Self {
        let bar = bar.then(|| {
            let b = ProgressBar::new(total as u64).with_position(resumed as u64);
            if let Ok(style) = ProgressStyle::with_template("sweep [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, {msg}") {
                b.set_style(style.progress_chars("=> "));
            }
            b.enable_steady_tick(std::time::Duration::from_secs(1));
            b
        });
        Self { bar, last_line: Mutex::new(Instant::now()) }
    }

    fn update(&self, p: &Progress) {
        if let Some(b) = &self.bar {
            b.set_position(p.done as u64);
            b.set_message(progress_text(p));
            return;
        }
        let Ok(mut last) = self.last_line.lock() else { return };
        if last.elapsed().as_secs_f64() >= PLAIN_INTERVAL_S {
            *last = Instant::now();
            eprintln!("sweep: {}/{} runs, {}", p.done, p.total, progress_text(p));
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

fn sweep(a: &SweepArgs, spec: &SweepSpec, plan: &Plan, out: &Path, signals: &Signals) -> Result<ExitCode, String> {
    let mut dir = SweepDir::open(out, spec, plan.runs()).map_err(|e| e.to_string())?;
    let threads = if a.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { a.threads };
    let (total, resumed) = (dir.total(), dir.resumed());
    let resuming = if resumed > 0 { format!(", resuming: {resumed} already done") } else { String::new() };
    eprintln!("{}: {total} runs ({} samples × {} controllers){resuming}, {threads} thread{}, into {}", label(spec), plan.samples(), spec.controllers.len(), if threads == 1 { "" } else { "s" }, out.display());
    if let Some(w) = short_run_warning(spec, plan) {
        eprintln!("{w}");
    }
    let reporter = Reporter::new(total, resumed, !a.no_progress && std::io::stderr().is_terminal());
    let progress = |p: &Progress| reporter.update(p);
    let flag = signals.flag();
    let result = run_local(plan, &mut dir, &LocalOptions { threads, progress: Some(&progress), cancel: Some(&flag), flush_interval_s: FLUSH_INTERVAL_S });
    reporter.finish();
    let summary = result.map_err(|e| format!("{e}; the parts already in {} are complete, and the same command resumes from them", out.display()))?;
    crate::print_stdout(&summary_text(a, spec, plan, out, threads, &summary))?;
    match (summary.status, signals.received()) {
        (Status::Complete, _) => Ok(ExitCode::SUCCESS),
        (_, Some((name, code))) => {
            eprintln!("interrupted by {name}: {} of {} runs done; run the same command again to resume", summary.progress.done, summary.progress.total);
            Ok(ExitCode::from(code))
        }
        (status, None) => Err(format!("the sweep stopped ({}) with {} of {} runs done; run the same command again to resume", status.name(), summary.progress.done, summary.progress.total)),
    }
}

/// A path as a Python string literal (for the `pandas` hint).
fn py_str(p: &Path) -> String {
    let s = p.display().to_string();
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn summary_text(a: &SweepArgs, spec: &SweepSpec, plan: &Plan, out: &Path, threads: usize, summary: &srex_sweep::Summary) -> String {
    use std::fmt::Write as _;
    let p = &summary.progress;
    let mut s = String::new();
    let _ = writeln!(s, "{} {}: {} of {} runs done ({} samples × {} controllers)", label(spec), summary.status.name(), p.done, p.total, plan.samples(), spec.controllers.len());
    let threads = if threads == 1 { "1 thread".to_string() } else { format!("{threads} threads") };
    let _ = writeln!(s, "  this session  {} runs in {} ({:.2} runs/s, {threads}): {} unstable, {} errors", p.done - p.resumed, duration(p.elapsed_s), p.runs_per_s(), p.unstable, p.errors);
    if p.resumed > 0 {
        let _ = writeln!(s, "  resumed: {} runs already done (kept, not recomputed)", p.resumed);
    }
    let parts = out.join("parts");
    let _ = writeln!(s, "  results       {} (Parquet, one row per run; status in {})", parts.display(), out.join("status.json").display());
    let _ = writeln!(s, "  read them     pandas.read_parquet({})", py_str(&parts));
    let _ = writeln!(s, "  one run again mstfl sweep {} --replay RUN --out RUN_DIR (its full log, CSV, figures)", a.spec.display());
    s
}

fn cell_json(c: &Cell) -> Value {
    match c {
        Cell::U64(x) => json!(x),
        Cell::I64(x) => json!(x),
        Cell::F64(x) => srex_report::json::non_finite_name(*x).map_or_else(|| json!(x), |n| json!(n)),
        Cell::Bool(b) => json!(b),
        Cell::Str(t) => json!(t),
    }
}

/// A row as a JSON object, column → value (non-finite floats as srex-report's `json` spells them).
fn row_json(row: &Row) -> Value {
    Value::Object(row.cells.iter().map(|(n, c)| (n.clone(), cell_json(c))).collect::<Map<String, Value>>())
}

fn replay(a: &SweepArgs, spec: &SweepSpec, plan: &Plan, r: usize, out: &Path, signals: &Signals) -> Result<ExitCode, String> {
    if r >= plan.runs() {
        return Err(format!("--replay {r}: {} has runs 0 ..= {}", a.spec.display(), plan.runs().saturating_sub(1)));
    }
    let run = plan.run(r).map_err(|e| format!("{}: {e}", a.spec.display()))?;
    let spec_value: Value = serde_json::from_str(&spec.canonical_json()).unwrap_or(Value::Null);
    let config = json!({
        "arguments": a,
        "sweep": {"name": spec.name, "fingerprint": spec.fingerprint(), "spec": spec_value},
        "run": r, "sample": run.sample, "controller": spec.controllers[run.controller].name,
        "run_config": format!("{:?}", run.config),
    });
    let mut dir = crate::outputs::open(out, a.force, "mstfl sweep --replay", config, signals)?;
    let result = replay_into(a, spec, plan, r, &mut dir, signals);
    let details = match &result {
        Ok(Some(row)) => json!({"run": r, "stable": cell_json(row.get("stable").unwrap_or(&Cell::Bool(None)))}),
        _ => json!({"run": r}),
    };
    crate::outputs::finish(dir, result.map(|_| ()), signals, details)
}

fn replay_into(a: &SweepArgs, spec: &SweepSpec, plan: &Plan, r: usize, dir: &mut RunDir, signals: &Signals) -> Result<Option<Row>, String> {
    let flag = signals.flag();
    let t0 = Instant::now();
    let Some((row, res)) = srex_sweep::replay(plan, r, Some(&flag)).map_err(|e| format!("{}: {e}", a.spec.display()))? else {
        return Ok(None);
    };
    let run = plan.run(r).map_err(|e| format!("{}: {e}", a.spec.display()))?;
    let name = &spec.controllers[run.controller].name;
    let v = &run.values;
    let inputs = format!("{} {:.3} m {:.1} kg, delay {}, disturbance × {}", v.sex, v.height_m, v.mass_kg, v.delay_samples, v.disturbance_scale);
    let st = res.stability();
    let m = &res.metrics;
    let mut text = format!("run {r} of {}: {name}, sample {} ({inputs}), {:.2} s simulated in {:.2} s\n", label(spec), run.sample, res.recording.t.last().copied().unwrap_or(0.0), t0.elapsed().as_secs_f64());
    text += &format!("  joint RMS error   {:.6} rad\n  max joint error   {:.6} rad ({:.3}°)\n  RMS torque        {:.4} N·m\n  chattering index  {:.5}\n", m.rms_error_rad, m.max_error_rad, m.max_error_rad.to_degrees(), m.rms_torque_nm, m.chattering);
    text += &format!("  stable            {}\n", if st.is_stable() { "yes".to_string() } else { format!("NO: {}", st.describe().join("; ")) });
    crate::print_stdout(&text)?;
    let metrics = srex_report::json::to_value(m).map_err(|e| format!("metrics to JSON: {e}"))?;
    let doc = json!({
        "run": r,
        "sample": run.sample,
        "controller": name,
        "seed": run.config.seed,
        "sweep": {"name": spec.name, "fingerprint": spec.fingerprint(), "spec_file": a.spec.display().to_string()},
        "row": row_json(&row),
        "metrics": metrics,
        "stable": st.is_stable(),
        "unstable_reasons": st.describe(),
        "fault": res.fault.as_ref().map(|(t, f)| format!("t = {t:.4} s: {f}")),
    });
    let body = serde_json::to_string_pretty(&doc).map_err(|e| format!("metrics to JSON: {e}"))?;
    let root = dir.root().to_path_buf();
    dir.write_bytes(&root.join("metrics.json"), format!("{body}\n").as_bytes()).map_err(|e| e.to_string())?;
    let stem = format!("run-{r:06}");
    let title = format!("sweep run {r}: {name}, {inputs}");
    srex_report::reproduce::write_run_files(dir, &root, &root, &stem, &title, &res.recording).map_err(|e| e.to_string())?;
    Ok(Some(row))
}
