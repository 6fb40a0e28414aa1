//! Mapping of Rust errors onto the package's exception hierarchy.
//!
//! The classes are defined in Python (`mstfl/_errors.py`) so that they carry ordinary
//! constructors and attributes; they are imported once, on the first error.
//!
//! ```text
//! MstflError(Exception)
//! ├── ArrayError(MstflError, ValueError)        wrong shape / non-numeric / non-finite array
//! ├── GainError(MstflError, ValueError)         .parameter, .joint
//! ├── ControllerFault(MstflError, ValueError)   .signal, .argument, .joint, .kind, .tau
//! ├── ConfigError(MstflError, ValueError)       .field
//! │   └── SweepSpecError(ConfigError)           .field (key path of the sweep specification)
//! ├── ModelError(MstflError, ValueError)
//! │   └── UrdfError(ModelError)
//! ├── LogError(MstflError, OSError)             .filename
//! ├── SweepDirError(MstflError, OSError)        .filename (the results directory or file)
//! └── ConcurrentUseError(MstflError, RuntimeError)  .type_name, .method
//! ```

use crate::convert::slice_out;
use mstfl_core::{Fault, FaultKind, GainError, Signal};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};

fn class<'py>(py: Python<'py>, cell: &'static PyOnceLock<Py<PyType>>, name: &str) -> PyResult<&'py Bound<'py, PyType>> {
    cell.import(py, "mstfl._errors", name)
}

macro_rules! error_class {
    ($fn:ident, $name:literal) => {
        fn $fn(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
            static CELL: PyOnceLock<Py<PyType>> = PyOnceLock::new();
            class(py, &CELL, $name)
        }
    };
}
error_class!(array_error_class, "ArrayError");
error_class!(gain_error_class, "GainError");
error_class!(fault_class, "ControllerFault");
error_class!(model_error_class, "ModelError");
error_class!(urdf_error_class, "UrdfError");
error_class!(log_error_class, "LogError");
error_class!(config_error_class, "ConfigError");
error_class!(concurrent_use_class, "ConcurrentUseError");
error_class!(sweep_spec_error_class, "SweepSpecError");
error_class!(sweep_dir_error_class, "SweepDirError");

/// `mstfl.SweepSpecError` (a `ConfigError`) from srex-sweep: `.field` is the key's path.
pub fn sweep_spec_error(py: Python<'_>, e: &srex_sweep::SpecError) -> PyErr {
    instantiate(sweep_spec_error_class(py), |c| c.call1((e.to_string(), e.field.clone())))
}

/// `mstfl.SweepDirError` (an `OSError`) from srex-sweep's results directory: `.filename` is
/// the directory or the file.
pub fn sweep_dir_error(py: Python<'_>, e: &srex_sweep::StoreError) -> PyErr {
    use srex_sweep::StoreError as S;
    let path = match e {
        S::File(f) => &f.path,
        S::Refused { dir, .. } => dir,
        S::BadPart { path, .. } => path,
    };
    instantiate(sweep_dir_error_class(py), |c| c.call1((e.to_string(), path.display().to_string())))
}

/// `mstfl.ConfigError` from srex-sim's configuration check: `.field` is the field's path.
pub fn config_error(py: Python<'_>, e: &srex_sim::ConfigError) -> PyErr {
    instantiate(config_error_class(py), |c| c.call1((e.to_string(), e.field.clone())))
}

/// `mstfl.ConcurrentUseError` (a `RuntimeError`): `type_name.method` was called while another
/// call on the same object had not returned (another thread; see `exclusive.rs`).
pub fn concurrent_use_error(py: Python<'_>, type_name: &'static str, method: &'static str) -> PyErr {
    let message = format!(
        "{type_name}.{method}: this {type_name} is in use by another thread (a call on it has not returned); \
         it keeps state from call to call, so calls from several threads would interleave it: \
         use one {type_name} per thread, or serialise the calls with a lock"
    );
    instantiate(concurrent_use_class(py), |c| c.call1((message, type_name, method)))
}

fn instantiate<'py>(cls: PyResult<&Bound<'py, PyType>>, args: impl FnOnce(&Bound<'py, PyType>) -> PyResult<Bound<'py, PyAny>>) -> PyErr {
    match cls.and_then(|c| args(c)) {
        Ok(instance) => PyErr::from_value(instance),
        Err(e) => e,
    }
}

/// `mstfl.ArrayError(message)`: a bad array argument (a `ValueError`).
pub fn array_error(py: Python<'_>, message: String) -> PyErr {
    instantiate(array_error_class(py), |c| c.call1((message,)))
}

/// `mstfl.GainError` from a rejected gain, limit or nominal parameter.
pub fn gain_error(py: Python<'_>, e: GainError) -> PyErr {
    instantiate(gain_error_class(py), |c| c.call1((e.to_string(), e.parameter, e.joint)))
}

/// `mstfl.ModelError(message)`.
pub fn model_error(py: Python<'_>, message: String) -> PyErr {
    instantiate(model_error_class(py), |c| c.call1((message,)))
}

/// `mstfl.UrdfError(message)`.
pub fn urdf_error(py: Python<'_>, e: &srex_model::UrdfError) -> PyErr {
    instantiate(urdf_error_class(py), |c| c.call1((e.to_string(),)))
}

/// `mstfl.UrdfError(message)` for a problem found by the bindings (a joint count not compiled).
pub fn urdf_error_message(py: Python<'_>, message: String) -> PyErr {
    instantiate(urdf_error_class(py), |c| c.call1((message,)))
}

/// `mstfl.LogError` (an `OSError`) naming the file.
pub fn log_error(py: Python<'_>, path: &std::path::Path, e: &srex_report::LogError) -> PyErr {
    instantiate(log_error_class(py), |c| c.call1((format!("{}: {e}", path.display()), path.display().to_string())))
}

/// The Python spelling of a [`Signal`] and the argument of `step` it comes from.
pub fn signal_names(s: Signal) -> (&'static str, Option<&'static str>) {
    match s {
        Signal::Position => ("position", Some("q")),
        Signal::Velocity => ("velocity", Some("qd")),
        Signal::DesiredPosition => ("desired_position", Some("q_d")),
        Signal::DesiredVelocity => ("desired_velocity", Some("qd_d")),
        Signal::DesiredAcceleration => ("desired_acceleration", Some("qdd_d")),
        Signal::Dt => ("dt", Some("dt")),
        Signal::Nominal => ("nominal", None),
        Signal::TrackingError => ("tracking_error", None),
    }
}

/// The Python spelling of a [`FaultKind`].
pub fn kind_name(k: FaultKind) -> &'static str {
    match k {
        FaultKind::NonFinite => "non_finite",
        FaultKind::OutOfRange => "out_of_range",
        FaultKind::Latched => "latched",
        FaultKind::Jump => "jump",
        FaultKind::Stale => "stale",
        FaultKind::Early => "early",
        FaultKind::Late => "late",
    }
}

/// `mstfl.ControllerFault` from a rejected step: the fault and the safe torque.
pub fn controller_fault(py: Python<'_>, fault: Fault, tau: &[f64]) -> PyErr {
    let (signal, argument) = signal_names(fault.signal);
    let message = match argument {
        Some(a) => format!("{a}: {fault} (the controller latched the fault; its safe torque is in .tau; call reset())"),
        None => format!("{fault} (the controller latched the fault; its safe torque is in .tau; call reset())"),
    };
    instantiate(fault_class(py), |c| {
        let kw = PyDict::new(py);
        kw.set_item("signal", signal)?;
        kw.set_item("argument", argument)?;
        kw.set_item("joint", fault.joint)?;
        kw.set_item("kind", kind_name(fault.kind))?;
        kw.set_item("tau", slice_out(py, tau))?;
        c.call((message,), Some(&kw))
    })
}
