//! The reproduction's `metrics.json` is bit-for-bit the one committed in
//! `tests/reproduce-3s-metrics.json` (3 s of the triangle, the full STSMC sweep and noise
//! study, both subjects, rapier plant, seed 1: `mstfl reproduce --duration 3 --no-files`).
//! The files are compared as the command writes them ([`metrics_json`]: NaN as `"NaN"`,
//! srex-report `json`); the switch from `null` to `"NaN"` changed no number.
//!
//! The file was generated with the code before the configuration/reporting refactor; a change
//! that moves any metric by one ULP fails here. Regenerate it only with a documented reason
//! (and rerun the full reproduction for the README).

use srex_report::reproduce::{ReproduceOptions, metrics_json, reproduce};

#[test]
fn reproduction_metrics_are_bit_for_bit_unchanged() {
    let opts = ReproduceOptions { duration_s: Some(3.0), ..ReproduceOptions::default() };
    let rep = reproduce(&opts, &|_| {}).expect("valid options");
    let got = metrics_json(&rep).expect("rows serialise");
    let want = include_str!("reproduce-3s-metrics.json");
    if got != want {
        let first = got.lines().zip(want.lines()).enumerate().find(|(_, (a, b))| a != b);
        panic!("metrics.json changed; first differing line: {first:?}");
    }
}

/// The full reproduction (one 15 s lap; `mstfl reproduce`) against `docs/reproduction-metrics.json`,
/// the README table's source. About a minute in release on two cores, several in debug: run it
/// with `cargo test --release -p srex-report --test golden -- --ignored`.
#[test]
#[ignore = "full reproduction: run with --release -- --ignored"]
fn full_reproduction_metrics_are_bit_for_bit_the_readme_ones() {
    let rep = reproduce(&ReproduceOptions::default(), &|_| {}).expect("valid options");
    let got = metrics_json(&rep).expect("rows serialise");
    let want = include_str!("../../../docs/reproduction-metrics.json");
    if got != want {
        let first = got.lines().zip(want.lines()).enumerate().find(|(_, (a, b))| a != b);
        panic!("metrics.json changed; first differing line: {first:?}");
    }
}

/// The `srex` reproduction (`mstfl reproduce --profile srex`: tuning sweep, main table,
/// controller change on both profiles, robustness study) against `docs/srex-metrics.json`,
/// the README's `srex` table source, and the tuned setups the notebooks and Python use
/// ([`srex_report::as_built::tuned_setup`]) against the sweep's choice. About 5 minutes in
/// release on two cores: run it with `cargo test --release -p srex-report --test golden -- --ignored`.
#[test]
#[ignore = "full srex reproduction: run with --release -- --ignored"]
fn srex_reproduction_metrics_are_bit_for_bit_the_docs_ones() {
    use srex_report::as_built::{FAMILIES, SrexOptions, recommended, reproduce_srex, tuned, tuned_setup};
    let opts = SrexOptions::default();
    let rec = recommended(opts.seed).expect("recommended configuration");
    let rep = reproduce_srex(&opts, rec, &|_| {}).expect("valid options");
    for fam in FAMILIES {
        let swept = tuned(&rep.sweep, fam).and_then(|p| p.controller_setup());
        assert_eq!(swept, tuned_setup(fam), "the published tuned setup of {fam} is not the sweep's choice");
    }
    // The sliding floor of Table 1's ρ is below what MSTFLTDC recommended reaches in the sweep.
    let point = rep.sweep.iter().find(|p| p.family == srex_report::as_built::RECOMMENDED_FAMILY).expect("the recommended point is in the sweep");
    assert!(rep.sliding_floor_rad.is_finite() && rep.sliding_floor_rad < point.metrics.rms_error_rad, "floor {} vs {}", rep.sliding_floor_rad, point.metrics.rms_error_rad);
    let got = srex_report::as_built::metrics_json(&rep).expect("rows serialise");
    let want = include_str!("../../../docs/srex-metrics.json");
    if got != want {
        let first = got.lines().zip(want.lines()).enumerate().find(|(_, (a, b))| a != b);
        panic!("srex metrics changed; first differing line: {first:?}");
    }
}
