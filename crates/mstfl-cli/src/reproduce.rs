//! `mstfl reproduce`: the paper's Table 2 and Figs. 4–13, with the fair STSMC sweep.

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use srex_report::reproduce::{ReproduceOptions, reproduce, run_count, table, write_files};
use srex_sim::PlantKind;
use std::path::PathBuf;

/// Options of `reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Output directory for the table, metrics, MCAP logs, CSV and figures.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Print the metrics as JSON (one object per run) instead of the table.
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

/// Runs the command.
pub fn run(a: &ReproduceArgs) -> Result<(), String> {
    let (ideal, srex) = match a.profile.to_ascii_lowercase().as_str() {
        "both" => (true, true),
        "ideal" => (true, false),
        "srex" => (false, true),
        other => return Err(format!("--profile must be ideal, srex or both (got '{other}')")),
    };
    if ideal {
        run_ideal(a)?;
    }
    if srex {
        run_srex(a)?;
    }
    Ok(())
}

fn progress_bar(n: usize, prefix: &'static str) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) = ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta} {msg}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix);
    bar
}

fn run_srex(a: &ReproduceArgs) -> Result<(), String> {
    use srex_report::as_built::{SrexOptions, reproduce_srex, srex_run_count, srex_table, write_srex_files};
    let mut opts = SrexOptions { seed: a.seed, duration_s: a.duration, ..Default::default() };
    if let Some(t) = a.threads {
        opts.threads = t;
    }
    let out = a.out.join("srex");
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let recommended = srex_report::as_built::recommended(a.seed).map_err(|e| format!("recommended configuration: {e}"))?;
    let n = srex_run_count(&opts);
    let bar = progress_bar(n, "reproduce srex");
    let t0 = std::time::Instant::now();
    let rep = reproduce_srex(&opts, recommended, &|name: &str| {
        bar.set_message(name.to_string());
        bar.inc(1);
    })
    .map_err(|e| format!("invalid configuration: {e}"))?;
    bar.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();
    let json = srex_report::as_built::metrics_json(&rep).map_err(|e| format!("metrics to JSON: {e}"))?;
    let path = out.join("metrics.json");
    std::fs::write(&path, &json).map_err(|e| format!("{}: {e}", path.display()))?;
    let sweep = serde_json::to_string_pretty(&rep.sweep).map_err(|e| format!("sweep to JSON: {e}"))?;
    let path = out.join("sweep.json");
    std::fs::write(&path, &sweep).map_err(|e| format!("{}: {e}", path.display()))?;
    let table = srex_table(&rep, &recommended, elapsed, &opts);
    let path = out.join("table.md");
    std::fs::write(&path, &table).map_err(|e| format!("{}: {e}", path.display()))?;
    if !a.no_files {
        write_srex_files(&rep, &out).map_err(|e| e.to_string())?;
    }
    if a.json {
        println!("{json}");
    } else {
        print!("{table}");
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

fn run_ideal(a: &ReproduceArgs) -> Result<(), String> {
    let plant = PlantKind::from_name(&a.plant).ok_or_else(|| format!("--plant must be 'rapier' or 'analytic' (got '{}')", a.plant))?;
    let mut opts = ReproduceOptions { seed: a.seed, plant, duration_s: a.duration, ..Default::default() };
    if let Some(t) = a.threads {
        opts.threads = t;
    }
    opts.validate().map_err(|e| format!("invalid option: {e}"))?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("cannot create {}: {e}", a.out.display()))?;
    let bar = progress_bar(run_count(&opts), "reproduce ideal");
    let t0 = std::time::Instant::now();
    let rep = reproduce(&opts, &|name: &str| {
        bar.set_message(name.to_string());
        bar.inc(1);
    })
    .map_err(|e| format!("invalid configuration: {e}"))?;
    bar.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();

    let json = serde_json::to_string_pretty(&rep.rows).map_err(|e| format!("metrics to JSON: {e}"))?;
    let path = a.out.join("metrics.json");
    std::fs::write(&path, &json).map_err(|e| format!("{}: {e}", path.display()))?;
    let table = table(&rep, elapsed, &opts);
    let path = a.out.join("table.md");
    std::fs::write(&path, &table).map_err(|e| format!("{}: {e}", path.display()))?;
    if !a.no_files {
        write_files(&rep, &a.out).map_err(|e| e.to_string())?;
    }
    if a.json {
        println!("{json}");
    } else {
        print!("{table}");
        eprintln!("wrote {}", a.out.display());
    }
    Ok(())
}

