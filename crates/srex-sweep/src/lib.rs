//! # srex-sweep
//!
//! Population sweeps of srex-sim runs: "over which subjects, parameter errors, delays and
//! disturbances do these gains stay stable and within 3°?"
//!
//! | piece | items |
//! |---|---|
//! | specification | [`SweepSpec`] (TOML for the CLI, the same structure as JSON from Python; [`spec`] module docs list every key), [`Level`], [`Sampling`], [`SpecError`] |
//! | subjects | [`population`]: stature and BMI percentiles by sex ([`Anthropometry`], NHANES 2015–2018) |
//! | runs | [`Plan`] (the specification resolved into numbered, validated runs; [`plan`] module docs: numbering and sampling), [`RunSpec`] |
//! | results | [`row`]: one [`Row`] per run, every input and metric, as Parquet; [`SweepDir`]: the results directory, parts written as runs finish, resumable |
//! | execution | [`run_local`] / [`sweep`] on the local cores (rayon), [`run_batch_parquet`]: a batch of runs as one Parquet part (what a Dask or Ray worker computes), [`replay`]: one run alone with its recording |
//!
//! The same specification gives the same rows on any machine and any executor: rows depend
//! only on the specification and the run number (no wall-clock time in them).
#![deny(missing_docs)]

pub mod plan;
pub mod population;
pub mod row;
mod runner;
pub mod spec;
pub mod store;

pub use plan::{LEVELS, Plan, RunSpec, SampleValues, controller_setup};
pub use population::{Anthropometry, normal_cdf, normal_quantile};
pub use row::{Cell, FINGERPRINT_KEY, PartSummary, Row, read_part_rows, read_part_summary, to_parquet, to_record_batch};
pub use runner::{LocalOptions, Progress, Summary, SweepError, gain_conditions_hold, replay, run_batch, run_batch_parquet, PLAN_CACHE_SIZE, run_local, run_one, sweep, tde_condition};
pub use spec::{ControllerEntry, GainsSpec, Level, MAX_RUNS, OutputSpec, ParameterErrorSpec, PlantLevels, PopulationSpec, Preset, Sampling, SpecError, SweepSpec};
pub use store::{FORMAT, Status, StoreError, SweepDir};
