//! Fuzz target `controller_step`: see `mstfl_fuzz::controller` for the invariants.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|case: mstfl_fuzz::controller::Case| {
    mstfl_fuzz::controller::check(&case);
});
