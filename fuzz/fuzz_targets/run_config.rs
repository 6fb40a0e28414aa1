//! Fuzz target `run_config`: see `mstfl_fuzz::run_config` for the invariants. The short runs
//! follow the elbow-flexion task (no precomputation per input).
#![no_main]

use libfuzzer_sys::fuzz_target;
use srex_sim::JointSineTask;
use std::sync::OnceLock;

fuzz_target!(|case: mstfl_fuzz::run_config::Case| {
    static TASK: OnceLock<JointSineTask<7>> = OnceLock::new();
    mstfl_fuzz::run_config::check(&case, TASK.get_or_init(JointSineTask::elbow_flexion));
});
