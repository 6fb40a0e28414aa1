//! Population sweeps (srex-sweep): the specification, its plan, the local sweep, one batch
//! (what a cluster worker computes) and the results directory. The driver for
//! `concurrent.futures` executors (Dask, Ray, process pools) is Python, `mstfl/sweep.py`;
//! it uses [`sweep_batch`] and [`PySweepDir`] from here, so both paths write the same parts.
//!
//! Errors: a bad specification (TOML/JSON syntax, unknown key, bad value, a run srex-sim's
//! check refuses) is `mstfl.SweepSpecError` (a `ConfigError`, hence a `ValueError`) whose
//! `.field` is the key's path (`plant_levels.delay_samples`, `controllers[1].law`,
//! `run 41: truth.params.subject.mass_kg`, or `line N` for a syntax error); a results
//! directory that cannot be used (it holds another sweep, a file operation failed, a part is
//! unreadable or repeats a run) is `mstfl.SweepDirError` (an `OSError`) whose `.filename` is the
//! directory or file.

use crate::errors::{config_error, sweep_dir_error, sweep_spec_error};
use crate::exclusive::Exclusive;
use crate::interrupt::run_interruptible_with;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use srex_sweep::{LocalOptions, Plan, Progress, Status, SweepDir, SweepSpec};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

/// A sweep specification (srex-sweep `SweepSpec`): read from TOML text
/// (`SweepSpec.from_toml`) or from the same structure as JSON (`SweepSpec.from_json`; a
/// `dict` goes through `json.dumps`). Unknown keys are errors. Every default is filled in
/// by `canonical_json`, whose SHA-256 is `fingerprint`: a results directory belongs to one
/// specification.
#[pyclass(name = "SweepSpec", module = "mstfl", frozen)]
pub struct PySweepSpec(pub Arc<SweepSpec>);

#[pymethods]
impl PySweepSpec {
    /// Parses TOML text. Raises `SweepSpecError` naming the key (or the line).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        SweepSpec::from_toml(text).map(|s| Self(Arc::new(s))).map_err(|e| sweep_spec_error(py, &e))
    }

    /// Parses JSON text (the TOML's structure). Raises `SweepSpecError`.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        SweepSpec::from_json(text).map(|s| Self(Arc::new(s))).map_err(|e| sweep_spec_error(py, &e))
    }

    /// The specification as JSON, every default filled in (what workers receive).
    fn canonical_json(&self) -> String {
        self.0.canonical_json()
    }

    /// SHA-256 (hex) of `canonical_json()`.
    #[getter]
    fn fingerprint(&self) -> String {
        self.0.fingerprint()
    }

    /// The specification's `name`.
    #[getter]
    fn name(&self) -> String {
        self.0.name.clone()
    }

    /// Rows per Parquet part of a local sweep (`output.rows_per_part`).
    #[getter]
    fn rows_per_part(&self) -> usize {
        self.0.output.rows_per_part
    }

    /// Resolves the specification into its numbered runs and validates every run (GIL
    /// released). Raises `SweepSpecError` naming the key, or the run and the field.
    fn plan(&self, py: Python<'_>) -> PyResult<PySweepPlan> {
        let spec = Arc::clone(&self.0);
        let plan = py.detach(|| Plan::new(&spec)).map_err(|e| sweep_spec_error(py, &e))?;
        Ok(PySweepPlan { runs: plan.runs(), samples: plan.samples(), controllers: spec.controllers.iter().map(|c| c.name.clone()).collect(), spec })
    }

    fn __repr__(&self) -> String {
        format!("SweepSpec(name={:?}, fingerprint={:?})", self.0.name, self.0.fingerprint())
    }
}

/// A validated specification resolved into runs: run `r` is plant sample `r // C` with
/// controller `r % C` (`C = len(controllers)`).
#[pyclass(name = "SweepPlan", module = "mstfl", frozen)]
pub struct PySweepPlan {
    spec: Arc<SweepSpec>,
    runs: usize,
    samples: usize,
    controllers: Vec<String>,
}

#[pymethods]
impl PySweepPlan {
    /// Total runs (samples × controllers).
    #[getter]
    fn runs(&self) -> usize {
        self.runs
    }

    /// Plant samples.
    #[getter]
    fn samples(&self) -> usize {
        self.samples
    }

    /// The controllers' names, in specification order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.controllers.clone()
    }

    /// The specification's fingerprint.
    #[getter]
    fn fingerprint(&self) -> String {
        self.spec.fingerprint()
    }

    /// The specification's canonical JSON.
    fn canonical_json(&self) -> String {
        self.spec.canonical_json()
    }

    /// The specification.
    #[getter]
    fn spec(&self) -> PySweepSpec {
        PySweepSpec(Arc::clone(&self.spec))
    }

    fn __repr__(&self) -> String {
        format!("SweepPlan(runs={}, samples={}, controllers={:?})", self.runs, self.samples, self.controllers)
    }
}

macro_rules! count_args {
    ($($f:ident = $name:literal;)*) => { $(
        fn $f(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
            crate::ints::unsigned(obj, $name)
        }
    )* };
}
count_args! {
    threads_arg = "threads";
    total_arg = "total";
    done_arg = "done";
    resumed_arg = "resumed";
    unstable_arg = "unstable";
    errors_arg = "errors";
}

/// Progress of a sweep: `done` runs of `total` (including `resumed`, those done before this
/// session), `unstable` runs and runs with an `errors` this session, `elapsed_s` of this
/// session, `runs_per_s` (this session's runs / elapsed) and `eta_s` (NaN before the first run).
#[pyclass(name = "SweepProgress", module = "mstfl", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySweepProgress(pub Progress);

#[pymethods]
impl PySweepProgress {
    #[new]
    #[pyo3(signature = (done, total, resumed=0, unstable=0, errors=0, elapsed_s=0.0))]
    fn new(
        py: Python<'_>,
        #[pyo3(from_py_with = done_arg)] done: usize,
        #[pyo3(from_py_with = total_arg)] total: usize,
        #[pyo3(from_py_with = resumed_arg)] resumed: usize,
        #[pyo3(from_py_with = unstable_arg)] unstable: usize,
        #[pyo3(from_py_with = errors_arg)] errors: usize,
        elapsed_s: f64,
    ) -> PyResult<Self> {
        if done > total || resumed > done {
            return Err(config_error(py, &srex_sim::ConfigError::new("done", format!("need resumed <= done <= total (got resumed={resumed}, done={done}, total={total})"))));
        }
        Ok(Self(Progress { done, total, resumed, unstable, errors, elapsed_s }))
    }

    /// Runs done, including those resumed.
    #[getter]
    fn done(&self) -> usize {
        self.0.done
    }
    /// Total runs.
    #[getter]
    fn total(&self) -> usize {
        self.0.total
    }
    /// Runs done before this session.
    #[getter]
    fn resumed(&self) -> usize {
        self.0.resumed
    }
    /// Unstable runs this session.
    #[getter]
    fn unstable(&self) -> usize {
        self.0.unstable
    }
    /// Runs with an error this session.
    #[getter]
    fn errors(&self) -> usize {
        self.0.errors
    }
    /// Seconds since this session started.
    #[getter]
    fn elapsed_s(&self) -> f64 {
        self.0.elapsed_s
    }
    /// Runs per second this session.
    #[getter]
    fn runs_per_s(&self) -> f64 {
        self.0.runs_per_s()
    }
    /// Estimated seconds to the end (NaN before the first run of this session).
    #[getter]
    fn eta_s(&self) -> f64 {
        self.0.eta_s()
    }

    fn __repr__(&self) -> String {
        let p = &self.0;
        format!(
            "SweepProgress(done={}, total={}, resumed={}, unstable={}, errors={}, elapsed_s={:.3}, runs_per_s={:.3}, eta_s={:.3})",
            p.done,
            p.total,
            p.resumed,
            p.unstable,
            p.errors,
            p.elapsed_s,
            p.runs_per_s(),
            p.eta_s()
        )
    }
}

/// The local sweep (srex-sweep `sweep` on rayon) of `spec` into `out`, resuming what `out`
/// holds; see `mstfl.sweep`. Returns the final progress (status complete). `progress` is
/// called on this thread with a `SweepProgress` at most every `progress_interval_s` while runs
/// finish, and once at the end. Ctrl-C (or `progress` raising) stops the runs, writes the
/// finished rows and status interrupted, and raises that exception.
#[pyfunction]
#[pyo3(signature = (spec, out, *, threads=0, progress=None, progress_interval_s=1.0, flush_interval_s=10.0))]
pub fn sweep_local(
    py: Python<'_>,
    spec: &PySweepSpec,
    out: PathBuf,
    #[pyo3(from_py_with = threads_arg)] threads: usize,
    progress: Option<Py<PyAny>>,
    progress_interval_s: f64,
    flush_interval_s: f64,
) -> PyResult<PySweepProgress> {
    for (name, v) in [("progress_interval_s", progress_interval_s), ("flush_interval_s", flush_interval_s)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(config_error(py, &srex_sim::ConfigError::new(name, format!("must be finite and >= 0 (got {v})"))));
        }
    }
    let spec = Arc::clone(&spec.0);
    let plan = py.detach(|| Plan::new(&spec)).map_err(|e| sweep_spec_error(py, &e))?;
    let mut dir = {
        let (spec, runs, out) = (&spec, plan.runs(), &out);
        py.detach(|| SweepDir::open(out, spec, runs)).map_err(|e| sweep_dir_error(py, &e))?
    };
    // The runner reports every finished run on its writing thread; the latest is kept here and
    // handed to `progress` on this thread (with the GIL) at most every progress_interval_s.
    let latest: Mutex<(u64, Option<Progress>)> = Mutex::new((0, None));
    let mut reported = 0_u64;
    let mut last_call: Option<Instant> = None;
    let call = |py: Python<'_>, p: Progress| -> PyResult<()> {
        match &progress {
            Some(cb) => cb.call1(py, (PySweepProgress(p),)).map(drop),
            None => Ok(()),
        }
    };
    let result = {
        let latest = &latest;
        let plan = &plan;
        let dir = &mut dir;
        run_interruptible_with(
            py,
            move |cancel| {
                let on_progress = |p: &Progress| {
                    let mut g = latest.lock().unwrap_or_else(PoisonError::into_inner);
                    g.0 += 1;
                    g.1 = Some(*p);
                };
                let opts = LocalOptions { threads, progress: Some(&on_progress), cancel: Some(cancel), flush_interval_s };
                srex_sweep::run_local(plan, dir, &opts)
            },
            |py| {
                if progress.is_none() || last_call.is_some_and(|t| t.elapsed().as_secs_f64() < progress_interval_s) {
                    return Ok(());
                }
                let (seq, p) = *latest.lock().unwrap_or_else(PoisonError::into_inner);
                match p {
                    Some(p) if seq != reported => {
                        reported = seq;
                        last_call = Some(Instant::now());
                        call(py, p)
                    }
                    _ => Ok(()),
                }
            },
        )?
    };
    let summary = result.map_err(|e| match e {
        srex_sweep::SweepError::Spec(e) => sweep_spec_error(py, &e),
        srex_sweep::SweepError::Store(e) => sweep_dir_error(py, &e),
    })?;
    // The report at the end (done == total), always.
    call(py, summary.progress)?;
    Ok(PySweepProgress(summary.progress))
}

/// Runs `runs` of the specification `spec_json` (its `canonical_json()`) and returns them as
/// one Parquet part (bytes) for `SweepDir.write_part`: what a cluster worker computes. GIL
/// released. Raises `SweepSpecError` for a bad specification or a run out of range.
#[pyfunction]
pub fn sweep_batch<'py>(py: Python<'py>, spec_json: &str, runs: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyBytes>> {
    let mut list = Vec::new();
    for (i, r) in runs.try_iter()?.enumerate() {
        list.push(crate::ints::unsigned::<usize>(&r?, &format!("runs[{i}]"))?);
    }
    let bytes = py.detach(|| srex_sweep::run_batch_parquet(spec_json, &list)).map_err(|e| sweep_spec_error(py, &e))?;
    Ok(PyBytes::new(py, &bytes))
}

/// A sweep's results directory (srex-sweep `SweepDir`): `sweep.json`, `status.json`,
/// `parts/part-NNNNNN.parquet`. Opening a directory that holds this specification's sweep
/// resumes it; another specification's, or a non-empty directory without a sweep, raises
/// `SweepDirError`. Every file is written atomically. One call at a time (another thread's
/// overlapping call raises `ConcurrentUseError`).
#[pyclass(name = "SweepDir", module = "mstfl", frozen)]
pub struct PySweepDir(Exclusive<SweepDir>);

fn status_arg(py: Python<'_>, status: &str) -> PyResult<Status> {
    match status {
        "running" => Ok(Status::Running),
        "complete" => Ok(Status::Complete),
        "interrupted" => Ok(Status::Interrupted),
        "failed" => Ok(Status::Failed),
        _ => Err(config_error(py, &srex_sim::ConfigError::new("status", format!("must be \"running\", \"complete\", \"interrupted\" or \"failed\" (got {status:?})")))),
    }
}

#[pymethods]
impl PySweepDir {
    /// Opens (creating or resuming) `out` for `spec` with `total` runs (`spec.plan().runs`).
    #[staticmethod]
    fn open(py: Python<'_>, out: PathBuf, spec: &PySweepSpec, #[pyo3(from_py_with = total_arg)] total: usize) -> PyResult<Self> {
        let spec = Arc::clone(&spec.0);
        let d = py.detach(|| SweepDir::open(&out, &spec, total)).map_err(|e| sweep_dir_error(py, &e))?;
        Ok(Self(Exclusive::new(d, "SweepDir")))
    }

    /// The runs not yet done, ascending.
    fn pending(&self, py: Python<'_>) -> PyResult<Vec<usize>> {
        Ok(self.0.lock(py, "pending")?.pending())
    }

    /// Writes a part from `sweep_batch` (atomically) after checking it (readable, this
    /// specification's, runs in range and not done) and marks its runs done. GIL released.
    fn write_part(&self, py: Python<'_>, part: &[u8]) -> PyResult<()> {
        let mut g = self.0.lock(py, "write_part")?;
        let d: &mut SweepDir = &mut g;
        py.detach(|| d.write_part_bytes(part)).map_err(|e| sweep_dir_error(py, &e))
    }

    /// Writes `status.json` (atomically): `status` ("running", "complete", "interrupted",
    /// "failed"), runs done, this session's counts and times, and `message`.
    #[pyo3(signature = (status, message=""))]
    fn write_status(&self, py: Python<'_>, status: &str, message: &str) -> PyResult<()> {
        let status = status_arg(py, status)?;
        let g = self.0.lock(py, "write_status")?;
        let d: &SweepDir = &g;
        py.detach(|| d.write_status(status, message)).map_err(|e| sweep_dir_error(py, &e))
    }

    /// Runs done (in parts), this session and before.
    fn done(&self, py: Python<'_>) -> PyResult<usize> {
        Ok(self.0.lock(py, "done")?.done())
    }

    /// Total runs.
    fn total(&self, py: Python<'_>) -> PyResult<usize> {
        Ok(self.0.lock(py, "total")?.total())
    }

    /// Runs already done when the directory was opened.
    fn resumed(&self, py: Python<'_>) -> PyResult<usize> {
        Ok(self.0.lock(py, "resumed")?.resumed())
    }

    /// (unstable runs, runs with an error) written this session.
    fn failures(&self, py: Python<'_>) -> PyResult<(usize, usize)> {
        Ok(self.0.lock(py, "failures")?.failures())
    }

    /// The directory.
    #[getter]
    fn path(&self, py: Python<'_>) -> PyResult<PathBuf> {
        Ok(self.0.lock(py, "path")?.path().to_path_buf())
    }

    /// The specification's fingerprint.
    #[getter]
    fn fingerprint(&self, py: Python<'_>) -> PyResult<String> {
        Ok(self.0.lock(py, "fingerprint")?.fingerprint().to_string())
    }
}
