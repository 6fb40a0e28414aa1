//! Fuzz target `urdf_mutate`: structure-aware edits (numbers, attributes, element order,
//! joint types, axes, parent/child links, nesting) of real URDFs, imported between links of
//! the edited file (see `mstfl_fuzz::urdf` for the invariants).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mstfl_fuzz::urdf::{Case, Element, check_case, parse, seeds};
use std::sync::OnceLock;

type Seeds = (Vec<(String, &'static str, &'static str, usize)>, Vec<Element>);

fn parsed() -> &'static Seeds {
    static SEEDS: OnceLock<Seeds> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let s = seeds();
        let p = s.iter().map(|(x, ..)| parse(x).unwrap_or_else(|| panic!("seed does not parse: {x}"))).collect();
        (s, p)
    })
}

fuzz_target!(|case: Case| {
    let (s, p) = parsed();
    check_case(&case, s, p);
});
