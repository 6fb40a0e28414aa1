//! # srex-sim
//!
//! Closed-loop simulation of the SREx exoskeleton with a subject strapped in (DESIGN.md §7–8):
//! the plants, the true model, joint loads, sensors, tasks, the run configuration and the
//! runner that closes the loop with an mstfl-core controller. Physics only: logs, figures and
//! the paper reproduction are in `srex-report`.
//!
//! | piece | items |
//! |---|---|
//! | configuration | [`RunConfig`] (validated by [`RunConfig::validate`], errors [`ConfigError`] name the field), [`ControllerSpec`], [`NominalSpec`], [`PlantKind`], [`RunSeeds`] |
//! | closed loop | [`run`], [`run_with`] ([`RunOptions`]: observer, cancel, recording), [`run_many`], [`run_many_with`], [`RunResult`], [`build_controller`] |
//! | plants | [`Plant`], [`RapierPlant`] (rapier3d-f64 multibody), [`AnalyticPlant`] (ABA + RK4/Euler), [`AsBuiltPlant`] (either, with the drive train and the arm on cuffs) |
//! | the SREx as built | [`Profile`] (`ideal`, `srex`), [`DriveConfig`], [`Drive`], [`HumanConfig`], [`HumanArm`], [`Timing`] (values: `docs/srex-as-built.md`) |
//! | true model | [`ParameterError`], [`true_model`], [`TruthConfig`] |
//! | joint loads | [`Friction`], [`DisturbanceConfig`], [`Disturbance`], [`JointLoads`] |
//! | sensors | [`SensorConfig`], [`Sensor`] (yields the core's [`mstfl_core::Measurement`]) |
//! | tasks | [`Trajectory`] (yields the core's [`mstfl_core::Reference`]), [`TriangleTask`], [`JointSineTask`], [`MinJerk`] |
//! | faults | [`faults`]: [`FaultConfig`] ([`RunConfig::faults`]), [`Injection`], [`ScheduledFault`], [`faults::RandomFaults`], [`faults::Operator`] (resets a latched controller, re-enters the task), [`ControllerClock`]; what the controller's supervision did: [`SupervisionLog`] ([`RunResult::supervision`]) |
//! | recording and metrics | [`Recording`], [`Sample`], [`JOINT_SIGNALS`], [`ARM_SIGNALS`], [`Metrics`], [`Stability`] (why a run is unstable) |
//!
//! Every random draw is seeded (ChaCha8) from the run's one master seed, so a run is
//! bit-for-bit repeatable.
#![deny(missing_docs)]

mod analytic_plant;
mod as_built;
mod closed_loop;
mod config;
mod drive;
mod error;
pub mod faults;
mod human;
mod loads;
mod metrics;
mod plant;
mod rapier_plant;
mod recommend;
mod recording;
mod sensor;
mod task;
mod truth;

pub use analytic_plant::{AnalyticOptions, AnalyticPlant, Integrator};
pub use as_built::AsBuiltPlant;
pub use drive::{Drive, DriveConfig, DriveSignals, Stiffness, StribeckFriction};
pub use human::{HumanArm, HumanConfig, Spasticity, Tremor};
pub use closed_loop::{RunOptions, RunResult, build_controller, run, run_many, run_many_with, run_metadata, run_with};
pub use config::{
    BASELINE_PD_OMEGA, BASELINE_PID, ControllerSetup, ControllerSpec, DEFAULT_M_BAR_SCALE, MAX_RECORDED_STEPS, MAX_SAMPLE_PERIOD_S, MAX_SUBSTEPS, N, NominalSpec, PlantKind,
    RunConfig, RunSeeds, MAX_ACTUATION_DELAY_SAMPLES, MAX_DRIVE_SUBSTEP_S, Profile, SREX_INITIAL_OFFSET_RAD, SREX_SUBSTEPS, Timing,
};
pub use error::ConfigError;
pub use faults::{ControllerClock, FaultConfig, Injection, ScheduledFault, SupervisionLog};
pub use loads::{AppliedTorques, Disturbance, DisturbanceConfig, Friction, JointLoads};
pub use metrics::{
    CHATTER_CUTOFF_HZ, Instability, LIMIT_CYCLE_HIGHPASS_HZ, LIMIT_CYCLE_MIN_AMPLITUDE_RAD, LIMIT_CYCLE_MIN_FREQUENCY_HZ, LIMIT_CYCLE_MIN_PERIODICITY, LIMIT_CYCLE_MIN_WINDOW_S,
    LIMIT_CYCLE_SEGMENTS, MAX_ERROR_BOUND_RAD, Metrics, RMS_ERROR_BOUND_RAD, SATURATION_FRACTION_BOUND, SATURATION_REL_TOL, SETTLING_BAND_RAD, Stability, TRANSIENT_S, butterworth2,
    chattering_index, chattering_per_joint, is_limit_cycle, limit_cycle, limit_cycle_per_joint, lowpass_zero_phase, max_abs, reaching_active_fraction, rms_norm, saturation_fraction, saturation_fraction_per_joint,
    settling_time, sliding_floor_rms_error_rad, total_variation_rate, total_variation_rate_per_joint,
};
pub use mstfl_core::{Measurement, Output, PAPER_SAMPLE_PERIOD_S};
pub use plant::Plant;
pub use rapier_plant::{RapierOptions, RapierPlant};
pub use recommend::{recommended_setup, tde_mu_range};
pub use recording::{ARM_SIGNALS, CARTESIAN_SIGNALS, JOINT_SIGNALS, Recording, RunMetadata, Sample};
pub use sensor::{Sensor, SensorConfig, VelocitySource};
pub use task::{JointSineTask, MinJerk, Reference, Trajectory, TriangleTask, TriangleTaskConfig};
pub use truth::{ParameterError, SUBJECT_HEIGHT_RANGE_M, SUBJECT_MASS_RANGE_KG, TruthConfig, loads_from_model, true_model};
