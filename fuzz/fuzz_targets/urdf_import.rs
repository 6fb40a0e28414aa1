//! Fuzz target `urdf_import`: arbitrary bytes as URDF text, imported between the link pairs
//! of the seed URDFs (see `mstfl_fuzz::urdf` for the invariants). Seeded with real URDFs
//! (`corpus/urdf_import`) and run with the XML dictionary `urdf.dict`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let xml = String::from_utf8_lossy(data);
    for (base, tip, n) in [("base_link", "tool", 7), ("base", "l2", 2), ("base", "tcp", 2), ("world", "tcp", 3)] {
        mstfl_fuzz::urdf::check(&xml, base, tip, n);
    }
});
