//! Edge inputs of the `controller_step` fuzz target (`fuzz/`), replayed through the same
//! entry points (`Controller::new`, `step`, `reset`) with the target's invariants: every
//! torque, `Ok` or `Err`, is finite and within `±tau_max`; an `Err` latches until `reset()`;
//! a rejected sample holds the previous torque; construction refuses, naming the parameter.
//! The fuzzer found no violation in ~20 million executions; these are the corner cases its
//! corpus keeps (subnormal and overflowing values where the arithmetic breaks down).

use mstfl_core::{
    Config, ConstantInertia, Control, FaultKind, Limits, Measurement, MstflGains, Mstfltdc, PdGains, Pid, PidGains, Reference, SafeTorque, Signal, StepError, Stsmc,
    StsmcGains, Supervision, Tdc,
};
use nalgebra::SVector;

type V = SVector<f64, 3>;

/// One call: `Some((measurement, reference, dt))`, or `None` for `reset()`.
type Call = Option<(Measurement<f64, 3>, Reference<f64, 3>, f64)>;

fn call(q: f64, qd: f64, q_d: f64, dt: f64) -> Call {
    Some((Measurement { q: V::repeat(q), qd: V::repeat(qd) }, Reference { q: V::repeat(q_d), qd: V::zeros(), qdd: V::zeros() }, dt))
}

/// Steps `ctl` through `calls` and asserts the fuzz target's invariants; returns every
/// outcome (the torque, and the fault of an `Err` or the event of an `Ok`).
fn replay(ctl: &mut dyn Control<f64, 3>, tau_max: f64, calls: &[Call]) -> Vec<(V, Option<(Signal, FaultKind)>, bool)> {
    let mut latched: Option<V> = None;
    let mut last = V::zeros();
    let mut outcomes = Vec::new();
    for (k, c) in calls.iter().enumerate() {
        let Some((m, r, dt)) = c else {
            ctl.reset();
            latched = None;
            last = V::zeros();
            continue;
        };
        match ctl.step(m, r, *dt) {
            Ok(out) => {
                assert!(latched.is_none(), "{}: call {k}: Ok after an Err without reset()", ctl.name());
                assert!(out.tau.iter().all(|t| t.is_finite() && t.abs() <= tau_max), "{}: call {k}: torque {:?}", ctl.name(), out.tau);
                assert!(out.terms().iter().all(|t| t.iter().all(|x| x.is_finite())), "{}: call {k}: a term is not finite", ctl.name());
                if let Some(f) = out.event {
                    if f.kind != FaultKind::Late {
                        assert_eq!(out.tau, last, "{}: call {k}: a rejected sample ({f}) must hold the torque", ctl.name());
                    }
                }
                last = out.tau;
                outcomes.push((out.tau, out.event.map(|f| (f.signal, f.kind)), true));
            }
            Err(StepError { fault, tau }) => {
                assert!(tau.iter().all(|t| t.is_finite() && t.abs() <= tau_max), "{}: call {k}: safe torque {tau:?}", ctl.name());
                match latched {
                    Some(t) => assert_eq!((fault.kind, tau), (FaultKind::Latched, t), "{}: call {k}: not latched", ctl.name()),
                    None => latched = Some(tau),
                }
                outcomes.push((tau, Some((fault.signal, fault.kind)), false));
            }
        }
    }
    outcomes
}

fn all(nom: ConstantInertia<f64, 3>, cfg: Config<f64, 3>) -> Vec<Box<dyn Control<f64, 3>>> {
    vec![
        Box::new(Mstfltdc::new(MstflGains::paper(), nom, cfg).unwrap()),
        Box::new(Stsmc::new(StsmcGains::paper(), nom, cfg).unwrap()),
        Box::new(Tdc::new(PdGains::default(), nom, cfg).unwrap()),
        Box::new(mstfl_core::Ctc::new(PdGains::default(), nom, cfg).unwrap()),
        Box::new(Pid::new(PidGains::new(V::repeat(10.0), V::repeat(1.0), V::repeat(1.0)).unwrap(), nom, cfg).unwrap()),
    ]
}

/// A subnormal `dt` passes `0 < dt ≤ dt_max` with the law as published (no dt window) and
/// makes the TDE acceleration `Δq̇/dt` infinite (`1/5e-324 = ∞`): the non-finite torque is
/// a `Nominal` fault with a finite safe torque, latched until reset, after which the
/// controller runs again.
#[test]
fn a_subnormal_dt_latches_a_nominal_fault() {
    let cfg = Config { limits: Limits::with_tau_max(V::repeat(5.0)), ..Config::law_only() };
    for ctl in all(ConstantInertia::new(V::repeat(0.2)).unwrap(), cfg).iter_mut() {
        let calls = [call(0.1, 0.0, 0.0, 1.25e-3), call(0.1, 0.5, 0.0, 5e-324), call(0.1, 0.5, 0.0, 1.25e-3), None, call(0.1, 0.0, 0.0, 1.25e-3)];
        let o = replay(ctl.as_mut(), 5.0, &calls);
        assert!(o[0].2, "{}: first step must succeed", ctl.name());
        assert!(o[3].2, "{}: the step after reset() must succeed", ctl.name());
        if ctl.name() == "MSTFLTDC" || ctl.name() == "TDC" {
            assert_eq!(o[1].1, Some((Signal::Nominal, FaultKind::NonFinite)), "{}", ctl.name());
            assert_eq!(o[2].1, Some((Signal::Nominal, FaultKind::Latched)));
        }
    }
}

/// Sanity bounds at `±f64::MAX` accept positions whose error `q − q_d` overflows to `∞`:
/// no law may turn that into a non-finite or unbounded torque.
#[test]
fn an_overflowing_tracking_error_gives_a_finite_torque() {
    let limits = Limits { q_min: V::repeat(-f64::MAX), q_max: V::repeat(f64::MAX), qd_max: V::repeat(f64::INFINITY), ..Limits::with_tau_max(V::repeat(3.0)) };
    let cfg = Config { limits, safe_torque: SafeTorque::HoldGravity, ..Config::law_only() };
    for ctl in all(ConstantInertia::new(V::repeat(1e300)).unwrap(), cfg).iter_mut() {
        let calls = [call(f64::MAX, 0.0, -f64::MAX, 1e-3), call(1e308, -1e308, -1e308, 1e-3), None, call(0.5, 1e300, 0.0, 1e-3), None, call(0.1, 0.0, 0.0, 1e-3)];
        let o = replay(ctl.as_mut(), 3.0, &calls);
        assert!(o.last().is_some_and(|x| x.2), "{}: an ordinary step after reset() must succeed", ctl.name());
    }
}

/// Extreme but valid gains and limits: `α = f64::MAX` and a subnormal `δ` (the reaching law
/// `Q` can underflow towards `δ`, so `λ/Q` overflows), a subnormal rate limit and a
/// nominal inertia of `f64::MIN_POSITIVE`.
#[test]
fn extreme_valid_gains_keep_the_torque_finite_and_bounded() {
    let g = MstflGains::uniform(1e300, 1e300, 1e300, 5e-324, f64::MAX, 0.5).unwrap();
    let limits = Limits { tau_rate_max: V::repeat(5e-324), integral_max: V::repeat(f64::INFINITY), ..Limits::with_tau_max(V::repeat(1e-300)) };
    let cfg = Config { limits, ..Config::law_only() };
    for m_bar in [f64::MIN_POSITIVE, 1.0, 1e300] {
        let mut ctl = Mstfltdc::new(g, ConstantInertia::new(V::repeat(m_bar)).unwrap(), cfg).unwrap();
        let calls = [call(0.0, 0.0, 0.0, 1e-3), call(1e-3, 2.0, 0.0, 1e-3), call(-3.0, -50.0, 1.0, 1.0), call(1e-300, 1e-300, 0.0, 1e-3)];
        replay(&mut ctl, 1e-300, &calls);
    }
}

/// With `max_consecutive_events = 1` the first stale frame latches (no held sample is ever
/// returned), and with the default 20 a run of stale frames holds the torque 19 times, then
/// latches.
#[test]
fn stale_frames_hold_then_latch_at_the_event_limit() {
    for (max, held) in [(1u16, 0usize), (20, 19)] {
        let cfg = Config { supervision: Supervision { max_consecutive_events: max, ..Supervision::default() }, ..Config::default() };
        let mut ctl = Tdc::new(PdGains::default(), ConstantInertia::new(V::repeat(0.5)).unwrap(), cfg).unwrap();
        let mut calls = vec![call(0.0, 0.2, 0.1, 1.25e-3)];
        calls.extend(std::iter::repeat_n(call(0.0, 0.2, 0.1, 1.25e-3), 25));
        let o = replay(&mut ctl, f64::INFINITY, &calls);
        let stale_ok = o.iter().filter(|x| x.2 && x.1 == Some((Signal::Position, FaultKind::Stale))).count();
        assert_eq!(stale_ok, held, "max_consecutive_events = {max}");
        assert_eq!(o[held + 1].1, Some((Signal::Position, FaultKind::Stale)), "the event that latches");
        assert!(!o[held + 1].2 && o[held + 2].1.is_some_and(|f| f.1 == FaultKind::Latched));
    }
}

/// Refused configurations name their parameter (and joint): an actuation delay above the
/// maximum, `q_min = q_max`, a NaN integral bound, a zero event limit.
#[test]
fn refused_configurations_name_the_parameter() {
    let nom = ConstantInertia::new(V::repeat(1.0)).unwrap();
    let bad = [
        (Config { actuation_delay_samples: 9, ..Config::default() }, "actuation_delay_samples", None),
        (Config { limits: Limits { q_min: V::repeat(1.0), q_max: V::repeat(1.0), ..Limits::default() }, ..Config::default() }, "q_max", Some(0)),
        (Config { limits: Limits { integral_max: V::new(1.0, f64::NAN, 1.0), ..Limits::default() }, ..Config::default() }, "integral_max", Some(1)),
        (Config { supervision: Supervision { max_consecutive_events: 0, ..Supervision::default() }, ..Config::default() }, "supervision.max_consecutive_events", None),
    ];
    for (cfg, parameter, joint) in bad {
        match Tdc::new(PdGains::default(), nom, cfg) {
            Err(e) => assert_eq!((e.parameter, e.joint), (parameter, joint), "{e}"),
            Ok(_) => panic!("{parameter}: accepted"),
        }
    }
}
