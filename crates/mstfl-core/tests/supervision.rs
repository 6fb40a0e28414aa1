//! Supervision over time (`Supervision`): each event is detected, handled as documented
//! (reject and hold, report, latch) and recovered from; a rejected sample is exactly a sample
//! that never arrived (an independent controller that skipped it, stepped once with the summed
//! `dt`, gives the same output bit for bit); the safe defaults (rate limit from zero torque,
//! the `dt` window) and the deployment configuration.

use mstfl_core::{Config, ConstantInertia, Control, FaultKind, Limits, Measurement, MstflGains, Mstfltdc, Reference, Signal, Supervision};
use nalgebra::SVector;

const N: usize = 3;
type V = SVector<f64, N>;
const P: f64 = 1.25e-3;

fn ctl(config: Config<f64, N>) -> Mstfltdc<f64, N, ConstantInertia<f64, N>> {
    Mstfltdc::new(MstflGains::paper(), ConstantInertia::new(V::repeat(0.3)).unwrap(), config).unwrap()
}

/// A smooth measured motion and its reference, sample `k` at time `t`.
fn meas(t: f64) -> Measurement<f64, N> {
    Measurement { q: V::from_fn(|i, _| 0.3 * (2.0 * t + i as f64).sin()), qd: V::from_fn(|i, _| 0.6 * (2.0 * t + i as f64).cos()) }
}
fn reference(t: f64) -> Reference<f64, N> {
    Reference { q: V::from_fn(|i, _| 0.3 * (2.0 * t + i as f64).sin() + 0.01), qd: V::zeros(), qdd: V::zeros() }
}

/// Steps `c` over samples `0..k` at period `P`.
fn warm(c: &mut impl Control<f64, N>, k: usize) {
    for j in 0..k {
        let t = j as f64 * P;
        let o = c.step(&meas(t), &reference(t), P).unwrap();
        assert_eq!(o.event, None);
    }
}

#[test]
fn a_rejected_sample_is_a_sample_that_never_arrived() {
    // Without a rate limit: with one, the command after a rejected sample is limited over its
    // own period, the skipping controller's over the summed one (next test).
    let cfg = Config { limits: Config::<f64, N>::law_only().limits, ..Config::default() };
    for (name, bad_dt, bad_meas) in [
        ("early", 0.3 * P, None),
        ("jump", P, Some(Measurement { q: meas(10.0 * P).q + V::new(0.0, 0.5, 0.0), qd: meas(10.0 * P).qd })),
        ("tiny dt (the issue's 1e-300)", 1e-300, None),
    ] {
        let (mut a, mut b) = (ctl(cfg), ctl(cfg));
        warm(&mut a, 10);
        warm(&mut b, 10);
        let t_bad = 10.0 * P;
        let held = a.step(&meas(9.0 * P), &reference(9.0 * P), P).map(|o| o.tau);
        // Re-run the last good sample on b too, so both have the same torque to hold.
        b.step(&meas(9.0 * P), &reference(9.0 * P), P).unwrap();
        let m = bad_meas.unwrap_or_else(|| meas(t_bad));
        let o = a.step(&m, &reference(t_bad), bad_dt).unwrap();
        let ev = o.event.expect("an event");
        let want = match name {
            "jump" => (Signal::Position, Some(1), FaultKind::Jump),
            _ => (Signal::Dt, None, FaultKind::Early),
        };
        assert_eq!((ev.signal, ev.joint, ev.kind), want, "{name}");
        assert_eq!(Ok(o.tau), held, "{name}: the previous torque is held");
        // The next good sample: `a` saw the bad one, `b` did not and gets the summed dt.
        let t = t_bad + P;
        let oa = a.step(&meas(t), &reference(t), P).unwrap();
        let ob = b.step(&meas(t), &reference(t), bad_dt + P).unwrap();
        assert_eq!(oa, ob, "{name}: output after the rejected sample");
        assert_eq!(oa.event, None);
    }
}

#[test]
fn the_rate_limit_holds_per_command_after_rejected_samples() {
    // Ten stale frames, then a fresh one that asks for a large change: the change is at
    // most 1000 N·m/s over the one period since the last (held) command.
    let mut c = ctl(Config::default());
    warm(&mut c, 10);
    let m = meas(9.0 * P);
    let held = c.step(&m, &reference(9.0 * P), P).unwrap().tau;
    for _ in 0..10 {
        let o = c.step(&m, &reference(9.0 * P), P).unwrap();
        assert_eq!((o.event.map(|e| e.kind), o.tau), (Some(FaultKind::Stale), held));
    }
    let t = 20.0 * P;
    let far = Reference { q: reference(t).q + V::repeat(0.3), ..reference(t) };
    let o = c.step(&meas(t), &far, P).unwrap();
    assert!((o.tau_unsat - held).amax() > 1000.0 * P * 2.0, "the test asks for more than the limit");
    assert!((o.tau - held).amax() <= 1000.0 * P * (1.0 + 1e-12), "{} vs {}", o.tau, held);
}

#[test]
fn a_late_sample_is_used_with_its_real_dt_and_reported() {
    let mut a = ctl(Config::default());
    // The same limits (the default rate limit), no supervision.
    let mut b = ctl(Config { supervision: Config::<f64, N>::law_only().supervision, ..Config::default() });
    warm(&mut a, 10);
    warm(&mut b, 10);
    let t = 13.0 * P; // two missed cycles: dt = 4 P > 2 P
    let oa = a.step(&meas(t), &reference(t), 4.0 * P).unwrap();
    let ob = b.step(&meas(t), &reference(t), 4.0 * P).unwrap();
    let ev = oa.event.expect("late is reported");
    assert_eq!((ev.signal, ev.kind), (Signal::Dt, FaultKind::Late));
    // The same computation as without supervision, the (default) 1000 N·m/s rate limit over 4 P.
    assert_eq!(Limits::<f64, N>::default().tau_rate_max[0], 1000.0);
    assert_eq!(oa.event, Some(ev));
    assert_eq!(ob.event, None);
    assert_eq!((oa.tau, oa.tau_unsat, oa.h_hat), (ob.tau, ob.tau_unsat, ob.h_hat));
}

#[test]
fn persistent_events_latch_and_reset_recovers() {
    // A permanent encoder count jump of 0.2 rad on joint 2 with a realistic velocity limit of
    // 2 rad/s: every later sample is a jump from the last accepted position (0.2 rad is more
    // than 2 rad/s · 20 P + 0.01 rad = 0.06 rad), so the 20th event latches. (A jump
    // smaller than that would end up accepted as motion: no input check can tell a small
    // count jump from real motion.)
    let lim = Limits { qd_max: V::repeat(2.0), ..Limits::default() };
    let mut c = ctl(Config { limits: lim, ..Config::default() });
    warm(&mut c, 10);
    let offset = V::new(0.0, 0.0, 0.2);
    let mut latched_at = None;
    for j in 10..40 {
        let t = j as f64 * P;
        let m = Measurement { q: meas(t).q + offset, qd: meas(t).qd };
        match c.step(&m, &reference(t), P) {
            Ok(o) => assert_eq!(o.event.map(|e| (e.kind, e.joint)), Some((FaultKind::Jump, Some(2)))),
            Err(e) => {
                assert!(matches!(e.fault.kind, FaultKind::Jump | FaultKind::Latched));
                assert!(e.tau.iter().all(|x| x.is_finite()));
                latched_at.get_or_insert(j - 10);
            }
        }
    }
    assert_eq!(latched_at, Some(19), "the 20th event latches");
    c.reset();
    let t = 40.0 * P;
    let o = c.step(&Measurement { q: meas(t).q + offset, qd: meas(t).qd }, &reference(t), P).unwrap();
    assert_eq!(o.event, None, "after reset the offset position is the new reference frame");
    // Events in a row are counted, not events in total: alternating good and bad samples
    // never latch.
    let mut c = ctl(Config::default());
    warm(&mut c, 2);
    for j in 2..200 {
        let t = j as f64 * P;
        let dt = if j % 2 == 0 { 0.1 * P } else { P };
        assert!(c.step(&meas(t), &reference(t), dt).is_ok(), "sample {j}");
    }
}

#[test]
fn a_stale_frame_is_rejected_while_moving_and_accepted_at_rest() {
    let mut c = ctl(Config::default());
    warm(&mut c, 5);
    let m = meas(4.0 * P);
    let o = c.step(&m, &reference(5.0 * P), P).unwrap();
    assert_eq!(o.event.map(|e| e.kind), Some(FaultKind::Stale));
    // The frame compared is the previous one *received*: a frame rejected as early and then
    // received again with a normal `dt` is stale, though it differs from the last accepted one.
    let mut c = ctl(Config::default());
    warm(&mut c, 5);
    let m = meas(5.0 * P);
    let o = c.step(&m, &reference(5.0 * P), 0.3 * P).unwrap();
    assert_eq!(o.event.map(|e| e.kind), Some(FaultKind::Early));
    let o = c.step(&m, &reference(5.0 * P), P).unwrap();
    assert_eq!(o.event.map(|e| e.kind), Some(FaultKind::Stale), "the repeat of a rejected frame");
    // And a fresh frame after it is accepted.
    let o = c.step(&meas(6.0 * P), &reference(6.0 * P), P).unwrap();
    assert_eq!(o.event, None);
    // At rest: the same frame again and again is legitimate.
    let mut c = ctl(Config::default());
    let rest = Measurement { q: V::repeat(0.1), qd: V::zeros() };
    for _ in 0..50 {
        assert_eq!(c.step(&rest, &Reference::hold(V::repeat(0.1)), P).unwrap().event, None);
    }
}

#[test]
fn the_torque_rate_is_limited_from_zero_and_the_following_error_latches_in_deployment() {
    let tau_max = V::new(20.0, 20.0, 5.0);
    let cfg = Config::deployment(P, tau_max).unwrap();
    let mut c = ctl(cfg);
    // A large error asks for a large torque: the first is at most 1000 N·m/s · P from zero.
    let r = Reference::hold(V::repeat(0.2));
    let o = c.step(&Measurement { q: V::zeros(), qd: V::zeros() }, &r, P).unwrap();
    assert!(o.tau_unsat.amax() > 2.0, "{}", o.tau_unsat);
    assert!(o.tau.amax() <= 1000.0 * P + 1e-12, "{}", o.tau);
    // A following error above 0.35 rad on joint 1 latches (the position moves less than the
    // jump bound, the reference jumps).
    let r = Reference::hold(V::new(0.0, 0.24, 0.0));
    let e = c.step(&Measurement { q: V::new(0.0, -0.12, 0.0), qd: V::zeros() }, &r, P).unwrap_err();
    assert_eq!((e.fault.signal, e.fault.joint, e.fault.kind), (Signal::TrackingError, Some(1), FaultKind::OutOfRange));
    assert!(e.fault.to_string().contains("tracking error"));
}

#[test]
fn deployment_requires_finite_limits_and_supervision_settings_are_validated() {
    let mut tau = V::repeat(10.0);
    tau[2] = f64::INFINITY;
    let e = Config::deployment(P, tau).unwrap_err();
    assert_eq!((e.parameter, e.joint), ("tau_max", Some(2)));
    assert!(Config::<f64, N>::default().validate_deployment().is_err(), "the default has no torque limit");
    let bad = |s: Supervision<f64>| Config::<f64, N> { supervision: s, ..Config::default() }.validate().unwrap_err().parameter;
    let d = Supervision::<f64>::default();
    assert_eq!(bad(Supervision { period_s: 0.0, ..d }), "supervision.period_s");
    assert_eq!(bad(Supervision { period_s: f64::NAN, ..d }), "supervision.period_s");
    assert_eq!(bad(Supervision { dt_window: [1.5, 2.0], ..d }), "supervision.dt_window");
    assert_eq!(bad(Supervision { dt_window: [0.5, 0.9], ..d }), "supervision.dt_window");
    assert_eq!(bad(Supervision { jump_margin_rad: -1.0, ..d }), "supervision.jump_margin_rad");
    assert_eq!(bad(Supervision { stale_velocity_rad_s: f64::NAN, ..d }), "supervision.stale_velocity_rad_s");
    assert_eq!(bad(Supervision { max_following_error_rad: 0.0, ..d }), "supervision.max_following_error_rad");
    assert_eq!(bad(Supervision { max_consecutive_events: 0, ..d }), "supervision.max_consecutive_events");
    // A loop at another rate sets its period; 10 kHz at the default period is early.
    let mut c = ctl(Config::default());
    warm(&mut c, 1);
    assert_eq!(c.step(&meas(1e-4), &reference(1e-4), 1e-4).unwrap().event.map(|e| e.kind), Some(FaultKind::Early));
    let mut c = ctl(Config { supervision: Supervision::at_period(1e-4), ..Config::default() });
    for j in 0..5 {
        let t = j as f64 * 1e-4;
        assert_eq!(c.step(&meas(t), &reference(t), 1e-4).unwrap().event, None);
    }
}
