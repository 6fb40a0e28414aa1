//! `mstfl`: the project's front door. See `mstfl --help`.

mod check;
mod faults;
mod outputs;
mod reproduce;
mod signals;
mod simulate;
mod soak;
mod sweep;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// MSTFLTDC for the SREx exoskeleton (Brahmi et al., Micromachines 2021, 12, 597).
#[derive(Parser, Debug)]
#[command(name = "mstfl", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check super-twisting gains against the paper's Lyapunov conditions (Section 2.4,
    /// Appendix A.2), the finite-time bound (35) and the Moreno–Osorio robust condition.
    CheckGains(check::CheckArgs),
    /// Reproduce the paper's Table 2 and Figs. 4–13: subjects A and B × MSTFLTDC, STSMC
    /// (Table 1 gains, a gain sweep and the tuned point), TDC, CTC, PID on the rapier plant.
    Reproduce(reproduce::ReproduceArgs),
    /// One closed-loop run with every option (controller, gains, subject, plant,
    /// disturbance, noise, duration, seed).
    Simulate(simulate::SimulateArgs),
    /// Write the SREx URDF (optionally with a subject's arm segments merged into the links).
    ExportUrdf(simulate::ExportArgs),
    /// Inject every fault (missed and late cycles, spikes, dropouts, stuck encoder, count
    /// jump, velocity noise, amplifier saturation, power loss, comm delay, spasm, payload) on
    /// both subjects and tabulate what the controller detected, how it reacted and recovered.
    Faults(faults::FaultsArgs),
    /// One long closed-loop run with random faults: no NaN, bounded state, flat memory.
    Soak(soak::SoakArgs),
    /// A population sweep from a specification (subjects, plant levels, controllers): every
    /// run's metrics and verdicts as Parquet rows in --out, resumable; --replay RUN re-runs
    /// one run alone with its full outputs.
    Sweep(sweep::SweepArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help/version to stdout with exit 0, usage errors to stderr with 2.
            let _ = e.print();
            return if e.use_stderr() { ExitCode::from(2) } else { ExitCode::SUCCESS };
        }
    };
    let result = match &cli.command {
        Command::CheckGains(a) => check::run(a).map(|()| ExitCode::SUCCESS),
        Command::Reproduce(a) => signals::Signals::install().and_then(|s| reproduce::run(a, &s)),
        Command::Simulate(a) => signals::Signals::install().and_then(|s| simulate::run_simulate(a, &s)),
        Command::ExportUrdf(a) => simulate::run_export(a).map(|()| ExitCode::SUCCESS),
        Command::Faults(a) => faults::run(a).map(|()| ExitCode::SUCCESS),
        Command::Soak(a) => soak::run(a).map(|()| ExitCode::SUCCESS),
        Command::Sweep(a) => signals::Signals::install().and_then(|s| sweep::run(a, &s)),
    };
    match result {
        Ok(code) => code,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

/// Writes `text` to standard output; a failure (a full disk, a closed pipe) is an error
/// naming standard output instead of a panic.
pub fn print_stdout(text: &str) -> Result<(), String> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).map_err(|e| format!("writing standard output: {e}"))
}
