//! # srex-report
//!
//! Everything that turns [`srex_sim`] runs into files and tables, kept out of the simulator so
//! a firmware or batch user of `srex-sim` does not build a logging and plotting stack:
//!
//! | piece | items |
//! |---|---|
//! | logs | [`write_mcap`], [`write_mcap_file`], [`McapLog`] (streaming, flushed every [`FLUSH_INTERVAL_S`]), [`read_mcap`], [`read_mcap_prefix`] (a cut file), [`read_mcap_attachments`], [`write_csv`], [`write_csv_file`], [`TOPICS`], [`SCENE_TOPICS`], [`ARM_TOPIC`] |
//! | the 3-D scene (Foxglove's 3-D panel) | [`scene`]: [`Scene`] (frames, URDF, primitives; [`Scene::srex`], [`Scene::of_run`]) for the `/tf`, `/scene`, `/robot_description` topics and the URDF attachment |
//! | files that are never half-written | [`atomic`]: temporary, `fsync`, rename; errors name the file |
//! | run directories | [`run_dir`]: [`run_dir::RunDir`], the manifest written last, refusing or replacing a used directory |
//! | JSON that keeps NaN and ±∞ | [`json`]: `"NaN"`, `"Infinity"`, `"-Infinity"` in every JSON written |
//! | figures | [`plots`]: [`plots::run_figures`] with the names [`RUN_FIGURES`] (shared with Python's `mstfl.plot`), [`plots::scatter_plot`], [`plots::time_plot`] |
//! | the SREx as built | [`as_built`]: the `srex` profile's tuning sweep, main table (both subjects, three speeds) and report |
//! | faults | [`faults`]: the fault campaign of `mstfl faults` (every fault on both subjects, the table of detection, reaction and recovery); [`soak`]: one long run with random faults, streaming statistics and memory |
//! | reproduction | [`reproduce`]: the paper's Table 2 with the STSMC sweep and the TDE noise study, its Markdown table and files (used by `mstfl reproduce` and Python's `mstfl.reproduce`) |
//!
//! Signal names are the simulator's ([`srex_sim::JOINT_SIGNALS`], the core's
//! [`mstfl_core::Output::TERM_NAMES`]) in every format.
#![deny(missing_docs)]

pub mod as_built;
pub mod atomic;
pub mod faults;
pub mod json;
mod log;
pub mod plots;
pub mod reproduce;
pub mod run_dir;
pub mod scene;
pub mod soak;

pub use log::{
    ARM_TOPIC, CHUNK_SIZE_BYTES, FLUSH_INTERVAL_S, LogError, LoggedAttachment, LoggedMessage, McapLog, McapOptions, SCENE_RATE_HZ, SCENE_SCHEMAS, SCENE_TOPICS, TOPICS, read_mcap, read_mcap_attachments, read_mcap_prefix, write_csv, write_csv_file, write_mcap, write_mcap_file,
};
pub use scene::{Scene, strap_frame};
pub use plots::RUN_FIGURES;
