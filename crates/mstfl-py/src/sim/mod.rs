//! Simulation bindings, one module per Rust module they mirror: `config` (srex-sim
//! `RunConfig` and its parts, `Timing`), `drive` (`DriveConfig`, `Stiffness`,
//! `StribeckFriction`), `human` (`HumanConfig`, `Tremor`, `Spasticity`), `task` (tasks), `result` (`RunResult`, `Metrics`), `reproduce`
//! (srex-report's reproduction), `as_built` (srex-report's published tuned setups of the
//! `srex` profile). `simulate` and `simulate_many` run entirely in Rust with the GIL released,
//! through srex-sim's `run_with` / `run_many_with` (the same runner the reproduction and the
//! CLI use), on worker threads that Python signals interrupt (`crate::interrupt`).

pub mod as_built;
pub mod config;
pub mod drive;
pub mod human;
pub mod reproduce;
pub mod result;
pub mod task;

use crate::errors::config_error;
use crate::interrupt::run_interruptible;
use config::PyRunConfig;
use pyo3::prelude::*;
use result::PyRunResult;
use srex_sim::{ConfigError, RunConfig, RunOptions};
use std::sync::Arc;
use task::task_arg;

/// Runs `config` on `task` (default: the reproduction's triangle) and returns the result.
/// Raises `ConfigError` (a `ValueError`) naming the field when the configuration is invalid.
/// Ctrl-C (any Python signal handler that raises) stops the run within 0.1 s (the calling
/// thread checks for signals every 10 ms) and raises its exception (`KeyboardInterrupt`);
/// nothing is returned.
#[pyfunction]
#[pyo3(signature = (config, task=None))]
pub fn simulate(py: Python<'_>, config: PyRunConfig, task: Option<&Bound<'_, PyAny>>) -> PyResult<PyRunResult> {
    let task = task_arg(task)?;
    let cfg = config.0;
    let r = run_interruptible(py, |cancel| srex_sim::run_with(&cfg, task.as_dyn(), RunOptions { cancel: Some(cancel), ..RunOptions::default() }))?;
    r.map(|r| PyRunResult(Arc::new(r))).map_err(|e| config_error(py, &e))
}

fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(2, |n| n.get())
}

/// Runs every configuration on `task` on `threads` worker threads (default: the CPU count),
/// GIL released; results in input order, independent of `threads`. Every configuration is
/// validated before any run starts: an invalid one raises `ConfigError` naming
/// `configs[i].<field>`, and nothing runs. Ctrl-C stops every run and raises
/// `KeyboardInterrupt` within 0.1 s (as `simulate`); no result is returned.
#[pyfunction]
#[pyo3(signature = (configs, task=None, threads=None))]
pub fn simulate_many(py: Python<'_>, configs: Vec<PyRunConfig>, task: Option<&Bound<'_, PyAny>>, #[pyo3(from_py_with = crate::ints::threads)] threads: Option<usize>) -> PyResult<Vec<PyRunResult>> {
    let task = task_arg(task)?;
    let jobs: Vec<RunConfig> = configs.iter().map(|c| c.0).collect();
    let threads = threads.unwrap_or_else(default_threads);
    if threads == 0 {
        return Err(config_error(py, &ConfigError::new("threads", "must be >= 1")));
    }
    let checked: Result<(), ConfigError> = py.detach(|| jobs.iter().enumerate().try_for_each(|(i, c)| c.validate().map_err(|e| e.within(&format!("configs[{i}]")))));
    checked.map_err(|e| config_error(py, &e))?;
    let results = run_interruptible(py, |cancel| srex_sim::run_many_with(&jobs, task.as_dyn(), threads, &|_, _| {}, Some(cancel)))?;
    results
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.map(|r| PyRunResult(Arc::new(r))).map_err(|e| config_error(py, &e.within(&format!("configs[{i}]")))))
        .collect()
}
