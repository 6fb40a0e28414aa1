//! The paper reproduction (srex-report `reproduce.rs`).

use super::config::PyPlantKind;
use super::result::{PyRunResult, py_callable, to_py_dict};
use crate::errors::config_error;
use crate::model::PySubject;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;
use srex_report::reproduce::{self as rp, ReproduceOptions, Reproduction, Row};
use srex_sim::RunResult;
use std::sync::Arc;

/// One row of the reproduction (srex-sim `reproduce::Row`): `subject`, `controller`, `gains`
/// ("paper", "tuned" or "sweep"), `lambda1`/`lambda2` (STSMC rows, else None), the metrics
/// (`rms_error_rad`, `rms_error_cartesian_m`, `max_error_rad`, `rms_torque_nm`, `chattering`,
/// `torque_tv_per_s`), `stable` and `seed`.
#[pyclass(name = "Row", module = "mstfl", from_py_object, frozen)]
#[derive(Clone)]
pub struct PyRow(pub Row);

impl From<&Row> for PyRow {
    fn from(r: &Row) -> Self {
        Self(r.clone())
    }
}

/// Getters named as `metrics.json`'s keys (the metrics are flattened into the row there).
macro_rules! row_getters {
    ($($name:ident: $ty:ty = |$r:ident| $e:expr;)* ; $($extra:item)*) => {
        #[pymethods]
        impl PyRow {
            $(
                #[getter]
                fn $name(&self) -> $ty {
                    let $r = &self.0;
                    $e
                }
            )*
            $($extra)*
        }
    };
}

row_getters! {
    subject: String = |r| r.subject.clone();
    controller: String = |r| r.controller.clone();
    gains: String = |r| r.gains.clone();
    lambda1: Option<f64> = |r| r.lambda1;
    lambda2: Option<f64> = |r| r.lambda2;
    rms_error_rad: f64 = |r| r.metrics.rms_error_rad;
    rms_error_cartesian_m: f64 = |r| r.metrics.rms_error_cartesian_m;
    max_error_rad: f64 = |r| r.metrics.max_error_rad;
    rms_torque_nm: f64 = |r| r.metrics.rms_torque_nm;
    chattering: f64 = |r| r.metrics.chattering;
    torque_tv_per_s: f64 = |r| r.metrics.torque_tv_per_s;
    stable: bool = |r| r.stable;
    seed: u64 = |r| r.seed;
    ;
    /// The row as a dict (one record of `metrics.json`).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_py_dict(py, &self.0)
    }
    fn __repr__(&self) -> String {
        format!(
            "Row({} {} {}, rms_error_rad={:.5}, rms_torque_nm={:.4}, chattering={:.5}, stable={})",
            self.0.subject,
            self.0.controller,
            self.0.gains,
            self.0.metrics.rms_error_rad,
            self.0.metrics.rms_torque_nm,
            self.0.metrics.chattering,
            if self.0.stable { "True" } else { "False" }
        )
    }
}

/// What `reproduce` returns: `noise` (the TDE noise study), `rows` (every run's Row: per subject MSTFLTDC paper, STSMC paper,
/// STSMC tuned, TDC, CTC, PID, then the STSMC sweep) and `runs` (list of (row index, RunResult)
/// for the non-sweep rows, for figures and logs).
#[pyclass(name = "Reproduction", module = "mstfl", frozen)]
pub struct PyReproduction {
    inner: Reproduction,
    runs: Vec<(usize, Arc<RunResult>)>,
}

#[pymethods]
impl PyReproduction {
    /// Every row.
    #[getter]
    fn rows(&self) -> Vec<PyRow> {
        self.inner.rows.iter().map(PyRow::from).collect()
    }
    /// The TDE noise study (MSTFLTDC, subject A, velocity noise × ĥ low-pass cut-off): a list of
    /// dicts with `velocity_noise_std` (rad/s), `tde_cutoff_hz` (Hz), `rms_error_rad`,
    /// `chattering`, `rms_torque_nm`, `stable`.
    #[getter]
    fn noise<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner.noise.iter().map(|n| to_py_dict(py, n)).collect()
    }
    /// (row index, RunResult) of the non-sweep rows.
    #[getter]
    fn runs(&self) -> Vec<(usize, PyRunResult)> {
        self.runs.iter().map(|(i, r)| (*i, PyRunResult(r.clone()))).collect()
    }
    /// The row of (subject, controller, gains), or None.
    #[pyo3(signature = (subject, controller, gains="paper"))]
    fn row(&self, subject: &str, controller: &str, gains: &str) -> Option<PyRow> {
        self.inner.row(subject, controller, gains).map(PyRow::from)
    }
    /// The RunResult of (subject, controller, gains), or None (sweep rows keep no run).
    #[pyo3(signature = (subject, controller, gains="paper"))]
    fn run(&self, subject: &str, controller: &str, gains: &str) -> Option<PyRunResult> {
        let idx = self.inner.rows.iter().position(|r| r.subject == subject && r.controller == controller && r.gains == gains)?;
        self.runs.iter().find(|(i, _)| *i == idx).map(|(_, r)| PyRunResult(r.clone()))
    }
    /// Sweep rows of `subject` with both RMS error and chattering ≤ MSTFLTDC's (should be none).
    fn dominated_by(&self, subject: &str) -> Vec<PyRow> {
        self.inner.dominated_by(subject).into_iter().map(PyRow::from).collect()
    }
    /// The rows as a pandas DataFrame (needs pandas).
    fn to_pandas(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
        static F: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
        let py = slf.py();
        Ok(py_callable(py, "mstfl._frames", "rows_to_pandas", &F)?.call1(py, (slf.get().rows(),))?)
    }
    fn __len__(&self) -> usize {
        self.inner.rows.len()
    }
}

/// The paper reproduction (srex-sim `reproduce`): for each subject, MSTFLTDC and STSMC with
/// Table 1's gains, STSMC "tuned" from the λ₁ × λ₂ sweep (`STSMC_SWEEP_LAMBDA1/2`), TDC, CTC and
/// PID, on the rapier plant, in parallel with the GIL released.
///
/// `duration_s` (None = one 15 s lap), `seed` (1), `plant`, `threads` (None = CPU count),
/// `subjects` (list of (name, Subject); default [("A", Subject.A), ("B", Subject.B)]),
/// `sweep` (list of (λ₁, λ₂); default the full grid, [] to skip), `progress` (callable
/// receiving the controller name after each run, called from worker threads).
#[pyfunction]
#[pyo3(signature = (*, duration_s=None, seed=1, plant=PyPlantKind::Rapier, threads=None, subjects=None, sweep=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn reproduce(
    py: Python<'_>,
    duration_s: Option<f64>,
    #[pyo3(from_py_with = crate::ints::seed)] seed: u64,
    plant: PyPlantKind,
    #[pyo3(from_py_with = crate::ints::threads)] threads: Option<usize>,
    subjects: Option<Vec<(String, PySubject)>>,
    sweep: Option<Vec<(f64, f64)>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyReproduction> {
    let mut opts = ReproduceOptions { duration_s, seed, plant: plant.into(), ..ReproduceOptions::default() };
    if let Some(t) = threads {
        opts.threads = t;
    }
    if let Some(s) = subjects {
        opts.subjects = s.into_iter().map(|(name, subj)| (name, subj.0)).collect();
    }
    if let Some(sw) = sweep {
        opts.sweep = sw;
    }
    opts.validate().map_err(|e| config_error(py, &e))?;
    let callback = move |name: &str| {
        if let Some(cb) = &progress {
            Python::attach(|py| {
                if let Err(e) = cb.call1(py, (name,)) {
                    e.print(py);
                }
            });
        }
    };
    let mut rep = py.detach(|| rp::reproduce(&opts, &callback)).map_err(|e| config_error(py, &e))?;
    let runs = std::mem::take(&mut rep.runs).into_iter().map(|(i, r)| (i, Arc::new(r))).collect();
    Ok(PyReproduction { inner: rep, runs })
}

