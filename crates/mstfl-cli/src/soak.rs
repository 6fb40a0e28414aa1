//! `mstfl soak`: one long closed-loop run with random faults; fails when a value became
//! non-finite or the resident memory grew past its bound.

use clap::Args;
use srex_report::soak::{RSS_GROWTH_BOUND_KIB, SoakOptions, report, soak};
use std::path::PathBuf;

/// Options of `soak`.
#[derive(Args, Debug)]
pub struct SoakArgs {
    /// Simulated time, s.
    #[arg(long, default_value_t = 3600.0)]
    duration_s: f64,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Mean interval between random faults, s.
    #[arg(long, default_value_t = srex_report::soak::MEAN_INTERVAL_S)]
    mean_interval_s: f64,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Also write the report (`soak.md`, `soak.json`) into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: &SoakArgs) -> Result<(), String> {
    let opts = SoakOptions { duration_s: a.duration_s, seed: a.seed, mean_interval_s: a.mean_interval_s, ..Default::default() };
    let mut progress = |t: f64| eprintln!("soak: {t:.0} s of {} s simulated", a.duration_s);
    let r = soak(&opts, &mut progress).map_err(|e| format!("invalid configuration: {e}"))?;
    let json = srex_report::json::to_string_pretty(&r).map_err(|e| format!("report to JSON: {e}"))?;
    let md = report(&r);
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        crate::faults::write_whole(&dir.join("soak.md"), md.as_bytes())?;
        crate::faults::write_whole(&dir.join("soak.json"), json.as_bytes())?;
    }
    if a.json {
        crate::print_stdout(&format!("{json}\n"))?;
    } else {
        crate::print_stdout(&md)?;
    }
    if r.non_finite_samples > 0 {
        return Err(format!("soak failed: {} samples with a non-finite value (first at {:?} s)", r.non_finite_samples, r.first_non_finite_s));
    }
    if let Some(g) = r.rss_growth_kib {
        if g > RSS_GROWTH_BOUND_KIB {
            return Err(format!("soak failed: resident memory grew by {g} KiB (bound {RSS_GROWTH_BOUND_KIB} KiB)"));
        }
    }
    Ok(())
}
