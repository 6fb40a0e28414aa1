//! The run directory of `reproduce` and `simulate --out` (srex-report `run_dir`): opened
//! before any work (a used directory is refused unless `--force`), finished with the
//! manifest's status from how the command ended.

use crate::signals::Signals;
use serde_json::Value;
use srex_report::atomic::FileOp;
use srex_report::run_dir::{Refusal, RunDir, Status};
use std::path::Path;
use std::process::ExitCode;

/// Opens `out` for `command` (module docs); the refusal message names the directory and
/// says what `--force` does.
pub fn open(out: &Path, force: bool, command: &str, config: Value, signals: &Signals) -> Result<RunDir, String> {
    RunDir::create(out, force, command, config).map(|d| d.with_cancel(signals.flag())).map_err(|e| {
        if e.op != FileOp::Using || !out.is_dir() {
            return e.to_string();
        }
        match srex_report::run_dir::refusal(out) {
            Ok(Refusal::NotARun) if force => format!("{e}; --force replaces only a run directory: choose another --out or empty it yourself"),
            Ok(Refusal::NotARun) => format!("{e}; choose another --out"),
            _ => format!("{e}; pass --force to replace it whole, or choose another --out"),
        }
    })
}

/// Finishes `dir` after the command's work ended with `result`: the manifest's status is
/// `failed` for an error, else `interrupted` when a signal came, else `complete`. Returns
/// the exit code (0, or 128 + signal) or the error (exit 1), with a line on stderr saying
/// what was written.
pub fn finish(dir: RunDir, result: Result<(), String>, signals: &Signals, details: Value) -> Result<ExitCode, String> {
    let target = dir.target().to_path_buf();
    let n_files = dir.files().count();
    let status = match (&result, signals.received()) {
        (Err(e), _) => Status::Failed { error: e.clone() },
        (Ok(()), Some((name, _))) => Status::Interrupted { signal: name.into() },
        (Ok(()), None) => Status::Complete,
    };
    let finished = dir.finish(status.clone(), details);
    let manifest = target.join(srex_report::run_dir::MANIFEST);
    match (result, finished) {
        (Err(e), Ok(f)) if f.kept_previous => Err(format!("{e} (the previous run in {} is kept)", target.display())),
        (Err(e), Ok(_)) => Err(format!("{e} (the run is marked failed in {})", manifest.display())),
        (Err(e), Err(m)) => Err(format!("{e}; the manifest could not be written either: {m}")),
        (Ok(()), Err(m)) => Err(m.to_string()),
        (Ok(()), Ok(f)) => {
            if let Some(left) = &f.leftover {
                eprintln!("warning: the replaced run could not be removed: {}", left.display());
            }
            match (status, signals.received()) {
                (Status::Interrupted { signal }, Some((_, code))) => {
                    eprintln!("interrupted by {signal}: {n_files} complete files written and listed in {} (status interrupted)", manifest.display());
                    Ok(ExitCode::from(code))
                }
                _ => {
                    eprintln!("wrote {} ({n_files} files, manifest.json)", target.display());
                    Ok(ExitCode::SUCCESS)
                }
            }
        }
    }
}
