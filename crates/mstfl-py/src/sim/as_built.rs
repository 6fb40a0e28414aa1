//! srex-report's `as_built`: the published tuned setups of the `srex` profile
//! (`tuned_setup`, `FAMILIES`), bound as `RunConfig.with_tuned(family)` and
//! `mstfl.TUNED_FAMILIES`.

use pyo3::prelude::*;
use srex_report::as_built::{FAMILIES, tuned_setup};
use srex_sim::ControllerSetup;

/// The published tuned setup of `family` (exact spelling of one of [`FAMILIES`], bound as
/// `mstfl.TUNED_FAMILIES`); an unknown
/// family is a `ValueError` listing the families.
pub fn tuned(family: &str) -> PyResult<ControllerSetup> {
    tuned_setup(family).ok_or_else(|| pyo3::exceptions::PyValueError::new_err(format!("with_tuned: unknown family {family:?}; families are {FAMILIES:?}")))
}
