//! `mstfl faults`: the fault campaign (every fault on both subjects) and its table.

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use srex_report::faults::{CampaignOptions, campaign, run_count, table};
use std::path::{Path, PathBuf};

/// Options of `faults`.
#[derive(Args, Debug)]
pub struct FaultsArgs {
    /// Print the results as JSON (one object per fault and subject) instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the table (`faults-table.md`) and the results (`faults.json`) into this
    /// directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// Writes `bytes` to `path` atomically (srex-report `atomic`: a hidden temporary in the same
/// directory, `fsync`, rename), so a file under the final name is always complete; the error
/// names the file and the operation.
pub fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), String> {
    srex_report::atomic::write_atomic(path, |f| std::io::Write::write_all(f, bytes)).map_err(|e| e.to_string())
}

/// Runs the command.
pub fn run(a: &FaultsArgs) -> Result<(), String> {
    let mut opts = CampaignOptions { seed: a.seed, ..Default::default() };
    if let Some(t) = a.threads {
        if t == 0 {
            return Err("--threads must be at least 1".into());
        }
        opts.threads = t;
    }
    let bar = ProgressBar::new(run_count(&opts) as u64);
    if let Ok(style) = ProgressStyle::with_template("faults [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta} {msg}") {
        bar.set_style(style.progress_chars("=> "));
    }
    let t0 = std::time::Instant::now();
    let c = campaign(&opts, &|label: &str| {
        bar.set_message(label.to_string());
        bar.inc(1);
    })
    .map_err(|e| format!("invalid configuration: {e}"))?;
    bar.finish_and_clear();
    let json = srex_report::json::to_string_pretty(&c).map_err(|e| format!("results to JSON: {e}"))?;
    let md = table(&c);
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        write_whole(&dir.join("faults-table.md"), md.as_bytes())?;
        write_whole(&dir.join("faults.json"), json.as_bytes())?;
    }
    if a.json {
        crate::print_stdout(&format!("{json}\n"))?;
    } else {
        crate::print_stdout(&md)?;
    }
    eprintln!("{} runs in {:.1} s", run_count(&opts), t0.elapsed().as_secs_f64());
    Ok(())
}
