//! `mstfl reproduce`: the paper's Table 2 and Figs. 4–13, with the fair STSMC sweep.

use crate::signals::Signals;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use srex_report::as_built::SrexOptions;
use srex_report::reproduce::{ReproduceOptions, metrics_json, reproduce, run_count, table, write_files};
use srex_report::run_dir::RunDir;
use srex_sim::PlantKind;
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `reproduce`.
#[derive(Args, Debug, Serialize)]
pub struct ReproduceArgs {
    /// Output directory (a run directory with manifest.json) for the table, metrics, MCAP
    /// logs, CSV and figures. It must be new or empty, unless --force.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Replace the run in --out whole (it is written beside it and swapped in when done).
    #[arg(long, alias = "replace")]
    force: bool,
    /// Print the metrics as JSON (one object per run; non-finite numbers as "NaN",
    /// "Infinity", "-Infinity") instead of the table.
    #[arg(long)]
    json: bool,
    /// Run length in seconds (default: one 15 s lap of the triangle).
    #[arg(long)]
    duration: Option<f64>,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Plant: rapier (default) or analytic.
    #[arg(long, default_value = "rapier")]
    plant: String,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Skip writing MCAP, CSV and figures (metrics and table only).
    #[arg(long)]
    no_files: bool,
    /// Which plant profile: ideal (Table 2 on the reproduction's plant, into OUT), srex (the
    /// SREx as built: tuning sweep, both subjects, three speeds, into OUT/srex) or both.
    #[arg(long, default_value = "both")]
    profile: String,
}

/// Runs the command: every option is checked first, then `--out` is opened as a run
/// directory; the profiles run, each writing its files; the manifest is written last. A
/// signal stops the runs (their results are dropped: nothing of an unfinished profile is
/// written) or, while files are written, stops before the next file; the manifest then says
/// `interrupted` and the exit code is 130 (SIGINT) or 143 (SIGTERM).
pub fn run(a: &ReproduceArgs, signals: &Signals) -> Result<ExitCode, String> {
    let (ideal, srex) = match a.profile.to_ascii_lowercase().as_str() {
        "both" => (true, true),
        "ideal" => (true, false),
        "srex" => (false, true),
        other => return Err(format!("--profile must be ideal, srex or both (got '{other}')")),
    };
    let ideal_opts = ideal.then(|| ideal_options(a)).transpose()?;
    let srex_opts = srex.then(|| srex_options(a));
    let config = serde_json::json!({
        "arguments": a,
        "ideal_options": ideal_opts.as_ref().map(|o| format!("{o:?}")),
        "srex_options": srex_opts.as_ref().map(|o| format!("{o:?}")),
    });
    let mut dir = crate::outputs::open(&a.out, a.force, "mstfl reproduce", config, signals)?;
    let mut done: Vec<&str> = Vec::new();
    let result = (|| {
        if let Some(mut opts) = ideal_opts {
            opts.cancel = Some(signals.flag());
            run_ideal(a, opts, &mut dir, signals)?;
            if dir.cancelled() {
                return Ok(());
            }
            done.push("ideal");
        }
        if let Some(mut opts) = srex_opts {
            opts.cancel = Some(signals.flag());
            run_srex(a, opts, &mut dir, signals)?;
            if !dir.cancelled() {
                done.push("srex");
            }
        }
        Ok(())
    })();
    let details = serde_json::json!({"profiles_complete": done});
    crate::outputs::finish(dir, result, signals, details)
}

fn ideal_options(a: &ReproduceArgs) -> Result<ReproduceOptions, String> {
    let plant = PlantKind::from_name(&a.plant).ok_or_else(|| format!("--plant must be 'rapier' or 'analytic' (got '{}')", a.plant))?;
    let mut opts = ReproduceOptions { seed: a.seed, plant, duration_s: a.duration, ..Default::default() };
    if let Some(t) = a.threads {
        opts.threads = t;
    }
    opts.validate().map_err(|e| format!("invalid option: {e}"))?;
    Ok(opts)
}

fn srex_options(a: &ReproduceArgs) -> SrexOptions {
    let mut opts = SrexOptions { seed: a.seed, duration_s: a.duration, ..Default::default() };
    if let Some(t) = a.threads {
        opts.threads = t;
    }
    opts
}

fn progress_bar(n: usize, prefix: &'static str) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) = ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta} {msg}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix);
    bar
}

fn run_srex(a: &ReproduceArgs, opts: SrexOptions, dir: &mut RunDir, signals: &Signals) -> Result<(), String> {
    use srex_report::as_built::{reproduce_srex, srex_run_count, srex_table, write_srex_files};
    let out = dir.root().join("srex");
    dir.create_dir(&out).map_err(|e| e.to_string())?;
    let recommended = srex_report::as_built::recommended(a.seed).map_err(|e| format!("recommended configuration: {e}"))?;
    let bar = progress_bar(srex_run_count(&opts), "reproduce srex");
    let t0 = std::time::Instant::now();
    let rep = reproduce_srex(&opts, recommended, &|name: &str| {
        bar.set_message(name.to_string());
        bar.inc(1);
    });
    bar.finish_and_clear();
    if signals.received().is_some() {
        return Ok(());
    }
    let rep = rep.map_err(|e| format!("invalid configuration: {e}"))?;
    let elapsed = t0.elapsed().as_secs_f64();
    let json = srex_report::as_built::metrics_json(&rep).map_err(|e| format!("metrics to JSON: {e}"))?;
    dir.write_bytes(&out.join("metrics.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    let sweep = srex_report::json::to_string_pretty(&rep.sweep).map_err(|e| format!("sweep to JSON: {e}"))?;
    dir.write_bytes(&out.join("sweep.json"), sweep.as_bytes()).map_err(|e| e.to_string())?;
    let table = srex_table(&rep, &recommended, elapsed, &opts);
    dir.write_bytes(&out.join("table.md"), table.as_bytes()).map_err(|e| e.to_string())?;
    if a.json {
        crate::print_stdout(&format!("{json}\n"))?;
    } else {
        crate::print_stdout(&table)?;
    }
    if !a.no_files {
        write_srex_files(&rep, dir, &out).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn run_ideal(a: &ReproduceArgs, opts: ReproduceOptions, dir: &mut RunDir, signals: &Signals) -> Result<(), String> {
    let bar = progress_bar(run_count(&opts), "reproduce ideal");
    let t0 = std::time::Instant::now();
    let rep = reproduce(&opts, &|name: &str| {
        bar.set_message(name.to_string());
        bar.inc(1);
    });
    bar.finish_and_clear();
    if signals.received().is_some() {
        return Ok(());
    }
    let rep = rep.map_err(|e| format!("invalid configuration: {e}"))?;
    let elapsed = t0.elapsed().as_secs_f64();
    let root = dir.root().to_path_buf();
    let json = metrics_json(&rep).map_err(|e| format!("metrics to JSON: {e}"))?;
    dir.write_bytes(&root.join("metrics.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    let table = table(&rep, elapsed, &opts);
    dir.write_bytes(&root.join("table.md"), table.as_bytes()).map_err(|e| e.to_string())?;
    if a.json {
        crate::print_stdout(&format!("{json}\n"))?;
    } else {
        crate::print_stdout(&table)?;
    }
    if !a.no_files {
        write_files(&rep, dir, &root).map_err(|e| e.to_string())?;
    }
    Ok(())
}
