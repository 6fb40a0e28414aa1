//! Results (srex-sim `RunResult`, `Metrics`, `Recording`) with numpy views of every signal,
//! under the simulator's signal names (`q`, `qd`, `q_meas`, `qd_meas`, `q_d`, `qd_d`, `qdd_d`,
//! `tau`, `tau_ex`, `x_d`, `x`, and the controller terms of mstfl-core's `Output::TERM_NAMES`).

use crate::convert::{V7, series_out};
use crate::errors::{log_error, model_error};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;
use srex_report::McapOptions;
use srex_sim::{Metrics, RunResult};
use std::sync::Arc;

/// The metrics of one run (srex-sim `Metrics`): `rms_error_rad` (joint RMS error norm, rad),
/// `rms_error_cartesian_m` (m), `max_error_rad` (rad), `rms_torque_nm` (N·m), `chattering`
/// (RMS of τ minus its 15 Hz zero-phase low-pass, relative to the RMS torque) and
/// `torque_tv_per_s` (torque total variation per second, N·m/s), and the scalars and per-joint
/// lists of the srex-sim metrics docs (`chattering_max_nm`, `saturation_fraction`,
/// `reaching_active_fraction`, `settling_time_s`, `chattering_per_joint_nm`, …); `as_dict` has them all.
#[pyclass(name = "Metrics", module = "mstfl", from_py_object, frozen)]
#[derive(Clone)]
pub struct PyMetrics(pub Metrics);

/// A serialisable Rust value as the Python dict `json.loads(serde_json::to_string(v))`, so
/// `as_dict` keys are the JSON keys of `metrics.json`.
pub fn to_py_dict<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyDict>> {
    let s = serde_json::to_string(v).map_err(|e| model_error(py, e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (s,))?.cast_into::<PyDict>()?)
}

macro_rules! metric_getters {
    ([$($name:ident),*] [$($list:ident),*] $($extra:item)*) => {
        #[pymethods]
        impl PyMetrics {
            $(
                #[getter]
                fn $name(&self) -> f64 {
                    self.0.$name
                }
            )*
            $(
                #[getter]
                fn $list(&self) -> Vec<f64> {
                    self.0.$list.clone()
                }
            )*
            $($extra)*
        }
    };
}

metric_getters! {
    [rms_error_rad, rms_error_cartesian_m, max_error_rad, rms_torque_nm, chattering, torque_tv_per_s, chattering_max_nm, chattering_max_rel, saturation_fraction,
     reaching_active_fraction, settling_time_s, rms_error_steady_rad, max_error_steady_rad, saturation_fraction_steady]
    [chattering_per_joint_nm, chattering_per_joint_rel, torque_tv_per_joint_per_s, saturation_fraction_per_joint, oscillation_amplitude_rad, oscillation_periodicity,
     oscillation_period_s]
    /// The metrics as a dict (the keys of `metrics.json`).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_py_dict(py, &self.0)
    }
    fn __repr__(&self) -> String {
        let m = &self.0;
        format!(
            "Metrics(rms_error_rad={:.6}, rms_error_cartesian_m={:.6}, max_error_rad={:.6}, rms_torque_nm={:.4}, chattering={:.5}, torque_tv_per_s={:.3})",
            m.rms_error_rad, m.rms_error_cartesian_m, m.max_error_rad, m.rms_torque_nm, m.chattering, m.torque_tv_per_s
        )
    }
}

pub fn py_callable(py: Python<'_>, module: &str, name: &str, cell: &'static PyOnceLock<Py<PyAny>>) -> PyResult<Py<PyAny>> {
    cell.get_or_try_init(py, || py.import(module)?.getattr(name).map(Bound::unbind)).map(|f| f.clone_ref(py))
}

/// The result of one run: every signal as a float64 array (time × joint), the metrics, the
/// first controller fault and the run metadata. Arrays are copied out on each access.
///
/// Signals: `t` (T,) s; `q`, `qd` true state; `q_meas`, `qd_meas` measured; `q_d`, `qd_d`,
/// `qdd_d` reference; `tau` commanded torque; `tau_ex` disturbance; `error` = q − q_d — all
/// (T, 7) in rad, rad/s, rad/s², N·m; `x_d`, `x`, `cartesian_error` (T, 3) m (tool position);
/// `terms` dict of controller terms (T, 7) named as `term_names` (see `Output`); `q_h`,
/// `qd_h` the subject's arm on cuffs (`ARM_SIGNALS`; (T, 7) rad, rad/s) for a run with one
/// (the `srex` profile with a subject), else `None`.
#[pyclass(name = "RunResult", module = "mstfl", frozen)]
pub struct PyRunResult(pub Arc<RunResult>);


#[pymethods]
impl PyRunResult {
    /// True position, rad, (T, 7).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.q)
    }
    /// True velocity, rad/s, (T, 7).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.qd)
    }
    /// Measured position, rad, (T, 7).
    #[getter]
    fn q_meas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.q_meas)
    }
    /// Measured velocity, rad/s, (T, 7).
    #[getter]
    fn qd_meas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.qd_meas)
    }
    /// Desired position, rad, (T, 7).
    #[getter]
    fn q_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.q_d)
    }
    /// Desired velocity, rad/s, (T, 7).
    #[getter]
    fn qd_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.qd_d)
    }
    /// Desired acceleration, rad/s², (T, 7).
    #[getter]
    fn qdd_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.qdd_d)
    }
    /// Commanded torque, N·m, (T, 7).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.tau)
    }
    /// Disturbance torque, N·m, (T, 7).
    #[getter]
    fn tau_ex<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.tau_ex)
    }
    /// The subject's arm joint position `q_h`, rad, (T, 7), in the exoskeleton's joint
    /// coordinates: the arm on compliant cuffs of the `srex` profile; `None` for a run without one.
    #[getter]
    fn q_h<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.0.recording.has_arm().then(|| series_out(py, &self.0.recording.q_h))
    }
    /// The subject's arm joint velocity `qd_h`, rad/s, (T, 7); `None` as for `q_h`.
    #[getter]
    fn qd_h<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.0.recording.has_arm().then(|| series_out(py, &self.0.recording.qd_h))
    }
    /// Desired tool position, m, (T, 3).
    #[getter]
    fn x_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.x_d)
    }
    /// Actual tool position, m, (T, 3).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.x)
    }
    /// Time, s, (T,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.0.recording.t)
    }
    /// Joint tracking error q − q_d, rad, (T, 7).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.joint_error())
    }
    /// Cartesian error x − x_d, m, (T, 3).
    #[getter]
    fn cartesian_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, &self.0.recording.cartesian_error())
    }
    /// Names of the controller terms, in `terms` order.
    #[getter]
    fn term_names(&self) -> Vec<String> {
        self.0.recording.term_names().to_vec()
    }
    /// Controller term `name` over time, (T, 7).
    fn term<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rec = &self.0.recording;
        let Some(j) = rec.term_names().iter().position(|n| n == name) else {
            return Err(pyo3::exceptions::PyKeyError::new_err(format!("{name:?}: not a controller term; terms are {:?}", rec.term_names())));
        };
        let v: Vec<V7> = (0..rec.len()).map(|k| *rec.term(k, j)).collect();
        Ok(series_out(py, &v))
    }
    /// Every controller term: dict name → (T, 7).
    #[getter]
    fn terms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in self.0.recording.term_names() {
            d.set_item(name, self.term(py, name)?)?;
        }
        Ok(d)
    }
    /// Metrics over the whole run.
    #[getter]
    fn metrics(&self) -> PyMetrics {
        PyMetrics(self.0.metrics.clone())
    }
    /// The first controller fault as (time s, message), or None.
    #[getter]
    fn fault(&self) -> Option<(f64, String)> {
        self.0.fault.clone()
    }
    /// Stable by srex-sim's `Stability`: no fault, finite, errors and saturation within bounds,
    /// no limit cycle.
    #[getter]
    fn stable(&self) -> bool {
        self.0.stable()
    }
    /// Why the run is not stable, one sentence per failed condition (empty when stable).
    #[getter]
    fn unstable_reasons(&self) -> Vec<String> {
        self.0.stability().describe()
    }
    /// Run metadata (controller, gains, subject, plant, task, seed, sample period, extra) as a dict.
    #[getter]
    fn metadata<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = serde_json::to_string(&self.0.recording.metadata).map_err(|e| model_error(py, e.to_string()))?;
        py.import("json")?.call_method1("loads", (s,))
    }
    /// Number of samples T.
    fn __len__(&self) -> usize {
        self.0.recording.len()
    }
    /// Writes the run as MCAP (topics `TOPICS`, JSON messages; NaN, +inf and -inf as the
    /// strings "NaN", "Infinity", "-Infinity", which `float()` reads back) with the 3-D scene
    /// (`SCENE_TOPICS`: `/tf` as foxglove.FrameTransforms at most 60 per simulated second,
    /// `/scene`, `/robot_description`, and the URDF attachment `srex.urdf`): every
    /// `decimate`-th sample, chunks compressed with "zstd" (default) or None and closed every
    /// 0.25 s of simulated time. The file appears under its name only when complete (it is
    /// written to a hidden temporary beside it, synced, then renamed). Returns the number of
    /// messages written. Raises LogError (an OSError) naming the file.
    #[pyo3(signature = (path, *, decimate=1, compression=Some("zstd")))]
    fn save_mcap(&self, py: Python<'_>, path: std::path::PathBuf, #[pyo3(from_py_with = crate::ints::decimate)] decimate: usize, compression: Option<&str>) -> PyResult<u64> {
        let compression = match compression {
            None => None,
            Some("zstd") => Some(mcap::Compression::Zstd),
            Some(other) => return Err(pyo3::exceptions::PyValueError::new_err(format!("compression: expected \"zstd\" or None, got {other:?}"))),
        };
        let opts = McapOptions { compression, decimate, ..McapOptions::default() };
        let rec = &self.0.recording;
        py.detach(|| srex_report::Scene::of_run(&rec.metadata).and_then(|scene| srex_report::write_mcap_file(rec, Some(&scene), &path, &opts))).map_err(|e| log_error(py, &path, &e))
    }
    /// Writes the run as CSV (one row per sample; non-finite values as NaN, inf, -inf), under
    /// its name only when complete, as `save_mcap`. Raises LogError naming the file.
    fn save_csv(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let rec = &self.0.recording;
        py.detach(|| srex_report::write_csv_file(rec, &path)).map_err(|e| log_error(py, &path, &e))
    }
    /// The signals as a pandas DataFrame indexed by time (columns `q_0` … `tau_6`, `x_d_x` …);
    /// needs pandas (ImportError otherwise).
    fn to_pandas(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
        static F: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
        let py = slf.py();
        Ok(py_callable(py, "mstfl._frames", "result_to_pandas", &F)?.call1(py, (slf,))?)
    }
    fn __repr__(&self) -> String {
        let md = &self.0.recording.metadata;
        format!("RunResult(controller={:?}, subject={:?}, plant={:?}, samples={}, stable={})", md.controller, md.subject, md.plant, self.0.recording.len(), if self.0.stable() { "True" } else { "False" })
    }
}

