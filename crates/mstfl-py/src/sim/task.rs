//! Tasks (srex-sim `task.rs`): the Cartesian triangle and a joint sine, as the simulator runs
//! them.

use crate::convert::{V7, per_joint, series_out, vec_out, vec7_finite};
use crate::errors::config_error;
use crate::model::PyModel;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use srex_sim::{JointSineTask, Trajectory, TriangleTask, TriangleTaskConfig};
use std::sync::{Arc, OnceLock};

/// A task the simulator can run.
#[derive(Clone)]
pub enum Task {
    /// The Cartesian triangle (shared, precomputed).
    Triangle(Arc<TriangleTask<7>>),
    /// A joint sine.
    Sine(JointSineTask<7>),
}

impl Task {
    pub fn as_dyn(&self) -> &(dyn Trajectory<7> + Sync) {
        match self {
            Task::Triangle(t) => t.as_ref(),
            Task::Sine(s) => s,
        }
    }
}

fn default_triangle() -> Arc<TriangleTask<7>> {
    static TASK: OnceLock<Arc<TriangleTask<7>>> = OnceLock::new();
    TASK.get_or_init(|| Arc::new(srex_report::reproduce::default_task())).clone()
}

/// The Cartesian triangle of the reproduction (Section 3.2), mapped to joint space by
/// closed-loop inverse kinematics (eq. 36) on `model` (default: the SREx nominal): side
/// `side_m` (0.18 m), `lap_s` s per lap (15), `laps` (1), in the vertical plane in front of
/// the shoulder, starting at `srex_home()`. `speed` (an int, 1 ..= 10; srex-sim
/// `TriangleTaskConfig::srex_at_speed`) runs laps of 15 s / speed, `speed` of them, so every
/// speed lasts 15 s (the sheet's 1×, 2×, 3×; the CLI's `--speed`); it sets `lap_s` and `laps`,
/// so it cannot be given with them. A speed out of range raises `ConfigError` with field
/// "speed".
///
/// >>> TriangleTask(speed=3).duration
/// 15.0
#[pyclass(name = "TriangleTask", module = "mstfl", from_py_object, frozen)]
#[derive(Clone)]
pub struct PyTriangleTask(pub Arc<TriangleTask<7>>);

#[pymethods]
impl PyTriangleTask {
    #[new]
    #[pyo3(signature = (model=None, *, side_m=None, lap_s=None, laps=None, speed=None))]
    fn new(py: Python<'_>, model: Option<PyRef<'_, PyModel>>, side_m: Option<f64>, lap_s: Option<f64>, #[pyo3(from_py_with = crate::ints::laps)] laps: Option<usize>, speed: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let speed = speed.map(|s| crate::ints::unsigned::<usize>(s, "speed")).transpose()?;
        if speed.is_some() && (lap_s.is_some() || laps.is_some()) {
            return Err(pyo3::exceptions::PyValueError::new_err("TriangleTask: speed sets lap_s and laps; give either speed or lap_s/laps"));
        }
        let mut cfg = match speed {
            Some(s) => TriangleTaskConfig::srex_at_speed(s).map_err(|e| config_error(py, &e))?,
            None => TriangleTaskConfig::srex_default(),
        };
        if let Some(s) = side_m {
            cfg.side_m = s;
        }
        if let Some(l) = lap_s {
            cfg.lap_s = l;
        }
        if let Some(n) = laps {
            cfg.laps = n;
        }
        if !(cfg.side_m.is_finite() && cfg.side_m > 0.0 && cfg.lap_s.is_finite() && cfg.lap_s > 0.0 && cfg.laps >= 1) {
            return Err(pyo3::exceptions::PyValueError::new_err("TriangleTask: side_m and lap_s must be finite and > 0, laps >= 1"));
        }
        if model.is_none() && cfg == TriangleTaskConfig::srex_default() {
            return Ok(Self(default_triangle()));
        }
        let m = match model {
            Some(m) => m.0.require::<7>(py, "model")?,
            None => srex_sim::TruthConfig::with_subject(srex_model::Subject::A).nominal(),
        };
        Ok(Self(Arc::new(py.detach(move || TriangleTask::new(&m, cfg)))))
    }
    /// Task length, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.0.duration()
    }
    /// Triangle vertices in the base frame, m, (3, 3) (one per row).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        series_out(py, self.0.vertices())
    }
    /// (q_d, q̇_d, q̈_d) at time t (s), each (7,).
    fn reference<'py>(&self, py: Python<'py>, t: f64) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let r = self.0.reference(t);
        (vec_out(py, &r.q), vec_out(py, &r.qd), vec_out(py, &r.qdd))
    }
    /// Desired tool position at time t (s), m, (3,).
    fn cartesian<'py>(&self, py: Python<'py>, t: f64) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.0.cartesian_state(t).0)
    }
}

/// A joint-space task: `q_d(t) = q0 + A (1 − cos 2πft)/2` for 0 ≤ t ≤ duration_s, then held.
/// `q0` rad (7,), `amplitude` A rad (number or (7,)), `freq_hz` f, `duration_s` s.
#[pyclass(name = "JointSineTask", module = "mstfl", from_py_object, frozen)]
#[derive(Clone, Copy)]
pub struct PyJointSineTask(pub JointSineTask<7>);

#[pymethods]
impl PyJointSineTask {
    #[new]
    fn new(q0: &Bound<'_, PyAny>, amplitude: &Bound<'_, PyAny>, freq_hz: f64, duration_s: f64) -> PyResult<Self> {
        if !(freq_hz.is_finite() && duration_s.is_finite() && duration_s >= 0.0) {
            return Err(pyo3::exceptions::PyValueError::new_err("JointSineTask: freq_hz and duration_s must be finite, duration_s >= 0"));
        }
        let amplitude: V7 = per_joint(amplitude, "amplitude")?;
        if amplitude.iter().any(|a| !a.is_finite()) {
            return Err(pyo3::exceptions::PyValueError::new_err("amplitude: expected finite values"));
        }
        Ok(Self(JointSineTask { q0: vec7_finite(q0, "q0")?, amplitude, freq_hz, duration_s }))
    }
    /// Elbow flexion–extension from `srex_home()`: −60°, 0.25 Hz, 8 s.
    #[staticmethod]
    fn elbow_flexion() -> Self {
        Self(JointSineTask::elbow_flexion())
    }
    /// Task length, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.0.duration_s
    }
    /// (q_d, q̇_d, q̈_d) at time t (s), each (7,).
    fn reference<'py>(&self, py: Python<'py>, t: f64) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let r = self.0.reference(t);
        (vec_out(py, &r.q), vec_out(py, &r.qd), vec_out(py, &r.qdd))
    }
}

pub fn task_arg(task: Option<&Bound<'_, PyAny>>) -> PyResult<Task> {
    let Some(t) = task else { return Ok(Task::Triangle(default_triangle())) };
    if t.is_none() {
        return Ok(Task::Triangle(default_triangle()));
    }
    if let Ok(tri) = t.cast::<PyTriangleTask>() {
        return Ok(Task::Triangle(tri.get().0.clone()));
    }
    if let Ok(s) = t.cast::<PyJointSineTask>() {
        return Ok(Task::Sine(s.get().0));
    }
    Err(pyo3::exceptions::PyTypeError::new_err("task: expected a TriangleTask, a JointSineTask or None"))
}

