#![doc = include_str!("../README.md")]
#![no_std]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![deny(missing_docs)]

#[cfg(feature = "std")]
extern crate std;

pub mod check;
mod controller;
mod error;
mod gains;
pub mod laws;
mod math;
mod nominal;
mod supervision;
mod tde_loop;

/// The paper's control period `t_s = 1.25 ms` (Section 4: the PXI-8108 runs the controller
/// at 1.25 ms), s. The one place this number is written; every default derives from it.
pub const PAPER_SAMPLE_PERIOD_S: f64 = 1.25e-3;

pub use check::{check_gains, GainCheckInput, GainReport, TdeCheckInput, TdeCondition, TdeLoop, TdeReport};
pub use controller::{Command, Config, TdeVelocity, MAX_ACTUATION_DELAY, Control, Controller, Law, LawInput, Measurement, Output, Reference, SafeTorque, StepError};
pub use error::{Fault, FaultKind, GainError, Signal};
pub use gains::{Limits, MstflGains, PdGains, PidGains, StsmcGains};
pub use laws::{Ctc, CtcLaw, Mstfltdc, MstflLaw, Pid, PidLaw, Stsmc, StsmcLaw, Tdc, TdcLaw};
pub use math::{powi, reaching_law, reaching_law_int, sig_half, sign};
pub use nominal::{ConstantInertia, NominalModel};
pub use supervision::Supervision;
