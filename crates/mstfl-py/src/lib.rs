//! Python bindings of mstfl-core, srex-model and srex-sim (the `mstfl._mstfl` extension
//! module of the `mstfl` Python package).
//!
//! Thin by design: every function converts its arguments,
//! forwards to the Rust crates and converts the result back. The only logic here is input
//! conversion (any float array-like of the right shape, with a `ValueError` naming the
//! argument and the expected shape otherwise) and the mapping of Rust errors onto the Python
//! exception hierarchy defined in `python/mstfl/_errors.py`. Every method is pyo3's
//! `#[pymethods]` except the controllers' `step_packed`, a hand-written `METH_FASTCALL`
//! method (`fastcall.rs`: the one entry point whose call overhead is a target).
//!
//! Joint counts: models, gains, limits, nominals, controllers and the TDE condition work for
//! every `N` from 1 to `MAX_N` = 16. A Python class cannot be generic, so each holds an enum
//! with one variant per `N` (`convert::any_n!`), and each variant is monomorphised Rust code;
//! the count is read from the data (the gains' length, the URDF chain). The simulation binds
//! SREx's `N = 7`.

use pyo3::prelude::*;

mod check;
mod controllers;
mod convert;
mod errors;
mod exclusive;
mod fastcall;
mod gains;
mod interrupt;
mod ints;
mod model;
mod sim;
mod sweep;

/// `mstfl._mstfl`: the compiled part of the `mstfl` package. Import from `mstfl` instead.
#[pymodule]
mod _mstfl {
    #[pymodule_export]
    use crate::gains::{PyMstflGains, PyPdGains, PyPidGains, PyStsmcGains};

    #[pymodule_export]
    use crate::controllers::{
        PyConfig, PyConstantInertia, PyCtc, PyFault, PyLimits, PyMstfltdc, PyOutput, PyPid, PyRneaNominal, PySafeTorque, PyStsmc, PySupervision, PyTdc,
    };

    #[pymodule_export]
    use crate::check::{PyCondition, PyGainCheckInput, PyGainReport, PyLyapunovAnalysis, PyPerturbationBound, PyTdeCondition, check_gains};

    #[pymodule_export]
    use crate::model::{
        PyModel, PyPoses, PySubject, aba, crba, forward_dynamics_crba, forward_kinematics, gravity, model_free_m_bar, nonlinear_effects, recommended_m_bar, rnea, srex,
        srex_home, tool_jacobian, tool_jacobian_dot_qd,
    };

    #[pymodule_export]
    use crate::sim::config::{
        PyControllerSpec, PyDisturbanceConfig, PyFriction, PyNominalSpec, PyParameterError, PyPlantKind, PyRunConfig, PySensorConfig, PyTiming, PyTruthConfig,
    };
    #[pymodule_export]
    use crate::sim::drive::{PyDriveConfig, PyStiffness, PyStribeckFriction};
    #[pymodule_export]
    use crate::sim::human::{PyHumanConfig, PySpasticity, PyTremor};
    #[pymodule_export]
    use crate::sim::reproduce::{PyReproduction, PyRow, reproduce};
    #[pymodule_export]
    use crate::sim::result::{PyMetrics, PyRunResult};
    #[pymodule_export]
    use crate::sim::task::{PyJointSineTask, PyTriangleTask};
    #[pymodule_export]
    use crate::sim::{simulate, simulate_many};
    #[pymodule_export]
    use crate::sweep::{PySweepDir, PySweepPlan, PySweepProgress, PySweepSpec, sweep_batch, sweep_local};

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        // The package version: the workspace version (Cargo.toml), which maturin also gives the
        // wheel (pyproject.toml `dynamic = ["version"]`), so there is one place to change it.
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        // The controllers' `step_packed` (a METH_FASTCALL method: crate::fastcall).
        {
            use crate::controllers::{PyCtc, PyMstfltdc, PyPid, PyStsmc, PyTdc};
            use crate::fastcall::install;
            let py = m.py();
            install::<PyMstfltdc>(py)?;
            install::<PyStsmc>(py)?;
            install::<PyTdc>(py)?;
            install::<PyCtc>(py)?;
            install::<PyPid>(py)?;
        }
        m.add("N", crate::convert::N)?;
        m.add("MAX_N", crate::convert::MAX_N)?;
        m.add("PAPER_TABLE_2", srex_report::reproduce::PAPER_TABLE_2.to_vec())?;
        m.add("STSMC_SWEEP_LAMBDA1", srex_report::reproduce::STSMC_SWEEP_LAMBDA1.to_vec())?;
        m.add("STSMC_SWEEP_LAMBDA2", srex_report::reproduce::STSMC_SWEEP_LAMBDA2.to_vec())?;
        m.add("TERM_NAMES", mstfl_core::Output::<f64, 7>::TERM_NAMES.to_vec())?;
        m.add("JOINT_SIGNALS", srex_sim::JOINT_SIGNALS.iter().map(|s| s.0).collect::<Vec<_>>())?;
        m.add("ARM_SIGNALS", srex_sim::ARM_SIGNALS.iter().map(|s| s.0).collect::<Vec<_>>())?;
        m.add("ARM_TOPIC", srex_report::ARM_TOPIC)?;
        m.add("TOPICS", srex_report::TOPICS.to_vec())?;
        m.add("SCENE_TOPICS", srex_report::SCENE_TOPICS.to_vec())?;
        m.add("RUN_FIGURES", srex_report::RUN_FIGURES.to_vec())?;
        m.add("PAPER_SAMPLE_PERIOD_S", mstfl_core::PAPER_SAMPLE_PERIOD_S)?;
        let profiles: Vec<&str> = srex_sim::Profile::ALL.iter().map(|p| p.name()).collect();
        m.add("PROFILES", pyo3::types::PyTuple::new(m.py(), profiles)?)?;
        m.add("TUNED_FAMILIES", pyo3::types::PyTuple::new(m.py(), srex_report::as_built::FAMILIES)?)?;
        Ok(())
    }
}
