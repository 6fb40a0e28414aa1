//! The soak of `mstfl soak` in its short form (60 s simulated, ~15 s in a debug build): random
//! faults throughout, no non-finite value, bounded controller state, flat resident memory.
//! Its own test binary, so the process's memory is this run's alone. The full hour is the
//! documented command `mstfl soak --duration-s 3600` (README, Faults).

use srex_report::soak::{RSS_GROWTH_BOUND_KIB, SoakOptions, soak};

#[test]
fn a_minute_of_random_faults_keeps_everything_finite_bounded_and_flat() {
    let opts = SoakOptions { duration_s: 60.0, rss_every_s: 10.0, mean_interval_s: 2.0, ..Default::default() };
    let mut ticks = Vec::new();
    let r = soak(&opts, &mut |t| ticks.push(t)).unwrap();
    assert_eq!(ticks, vec![10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
    assert_eq!(r.samples, 48_000);
    assert!(r.counts.injected >= 15, "{:?}", r.counts);
    assert!(r.counts.early + r.counts.jump + r.counts.stale + r.counts.late + r.counts.latches > 0, "the faults must reach the supervision: {:?}", r.counts);
    assert_eq!(r.counts.latches, r.counts.resets, "every latch was reset by the operator: {:?}", r.counts);
    assert_eq!(r.non_finite_samples, 0);
    // Bounded state: the integral by its anti-windup clamp (100 rad/s²), the command by τ_max;
    // ĥ and v finite and as bounded at the end as over the run.
    let e = |n: &str| r.extent(n).unwrap();
    assert!(e("integral").max <= 100.0 + 1e-9, "{:?}", e("integral"));
    assert!(e("tau").max <= 40.0 + 1e-9);
    for n in ["h_hat", "v", "s", "tau_unsat"] {
        assert!(e(n).max.is_finite() && e(n).max_last_interval <= e(n).max, "{:?}", e(n));
    }
    let g = r.rss_growth_kib.expect("/proc/self/status is readable on Linux");
    assert!(g <= RSS_GROWTH_BOUND_KIB, "resident memory grew by {g} KiB over {:?}", r.rss_kib);
}
