//! Bad input never panics, never yields a non-finite torque, and gives the right error
//! (signal, joint, kind), then a latched fault with the safe torque until reset.

use mstfl_core::{
    Config, ConstantInertia, Control, Ctc, FaultKind, Limits, Measurement, MstflGains, Mstfltdc, PdGains, Pid, PidGains, Reference,
    SafeTorque, Signal, Stsmc, StsmcGains, Tdc,
};
use nalgebra::SVector;
use proptest::prelude::*;

const N: usize = 4;
type V = SVector<f64, N>;

fn controllers(safe: SafeTorque) -> Vec<Box<dyn Control<f64, N>>> {
    let nominal = || ConstantInertia::new(V::repeat(0.3)).unwrap();
    let config = Config { limits: Limits::with_tau_max(V::repeat(15.0)), safe_torque: safe, ..Config::default() };
    vec![
        Box::new(Mstfltdc::new(MstflGains::paper(), nominal(), config).unwrap()),
        Box::new(Stsmc::new(StsmcGains::paper(), nominal(), config).unwrap()),
        Box::new(Tdc::new(PdGains::default(), nominal(), config).unwrap()),
        Box::new(Ctc::new(PdGains::default(), nominal(), config).unwrap()),
        Box::new(Pid::new(PidGains::new(V::repeat(10.0), V::repeat(1.0), V::repeat(1.0)).unwrap(), nominal(), config).unwrap()),
    ]
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -5.0f64..5.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => prop_oneof![Just(1e300), Just(-1e300), Just(1e9), Just(f64::MAX), Just(f64::MIN_POSITIVE), Just(0.0), Just(-0.0)],
    ]
}

fn vec() -> impl Strategy<Value = V> {
    proptest::array::uniform4(any_f64()).prop_map(V::from)
}

fn expected_fault(q: &V, qd: &V, r: &Reference<f64, N>, dt: f64) -> Option<(Signal, Option<u8>, FaultKind)> {
    let lim = Limits::<f64, N>::default();
    if !dt.is_finite() {
        return Some((Signal::Dt, None, FaultKind::NonFinite));
    }
    if !(dt > 0.0 && dt <= lim.dt_max) {
        return Some((Signal::Dt, None, FaultKind::OutOfRange));
    }
    let checks: [(&V, Signal, f64); 5] = [
        (q, Signal::Position, lim.q_max[0]),
        (qd, Signal::Velocity, lim.qd_max[0]),
        (&r.q, Signal::DesiredPosition, lim.q_max[0]),
        (&r.qd, Signal::DesiredVelocity, lim.qd_max[0]),
        (&r.qdd, Signal::DesiredAcceleration, lim.qdd_max[0]),
    ];
    for (v, sig, bound) in checks {
        for i in 0..N {
            if !v[i].is_finite() {
                return Some((sig, Some(i as u8), FaultKind::NonFinite));
            }
            if v[i].abs() > bound {
                return Some((sig, Some(i as u8), FaultKind::OutOfRange));
            }
        }
    }
    None
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]
    #[test]
    fn never_panics_never_nan(steps in proptest::collection::vec((vec(), vec(), vec(), vec(), vec(), prop_oneof![Just(mstfl_core::PAPER_SAMPLE_PERIOD_S), any_f64()]), 1..6)) {
        for mut c in controllers(SafeTorque::Zero) {
            let mut latched = None;
            for (q, qd, rq, rqd, rqdd, dt) in &steps {
                let r = Reference { q: *rq, qd: *rqd, qdd: *rqdd };
                let res = c.step(&Measurement { q: *q, qd: *qd }, &r, *dt);
                match (&res, latched) {
                    (Err(e), Some(first)) => prop_assert_eq!((e.fault.kind, e.fault.signal), (FaultKind::Latched, first)),
                    (Ok(_), Some(_)) => prop_assert!(false, "a latched fault must persist"),
                    (Err(e), None) => {
                        let want = expected_fault(q, qd, &r, *dt);
                        prop_assert_eq!(Some((e.fault.signal, e.fault.joint, e.fault.kind)), want, "{}", e);
                        prop_assert!(e.tau.iter().all(|t| *t == 0.0));
                        latched = Some(e.fault.signal);
                    }
                    (Ok(o), None) => {
                        prop_assert_eq!(expected_fault(q, qd, &r, *dt), None);
                        prop_assert!(o.tau.iter().all(|t| t.is_finite() && t.abs() <= 15.0), "{:?}", o.tau);
                        for term in [o.s, o.reaching, o.h_hat, o.equivalent, o.switching, o.integral, o.v, o.tau_unsat] {
                            prop_assert!(term.iter().all(|x| x.is_finite()));
                        }
                    }
                }
            }
            c.reset();
            prop_assert!(c.fault().is_none());
            let ok = c.step(&Measurement { q: V::zeros(), qd: V::zeros() }, &Reference::hold(V::zeros()), mstfl_core::PAPER_SAMPLE_PERIOD_S);
            prop_assert!(ok.is_ok());
        }
    }
}

#[test]
fn fault_names_signal_and_joint() {
    let mut c = Mstfltdc::new(MstflGains::paper(), ConstantInertia::new(V::repeat(0.3)).unwrap(), Config::default()).unwrap();
    let mut r = Reference::hold(V::zeros());
    r.qdd[2] = f64::NAN;
    let e = c.step(&Measurement { q: V::zeros(), qd: V::zeros() }, &r, 0.001).unwrap_err();
    assert_eq!(e.to_string(), "desired acceleration qdd_d (rad/s^2) of joint 2 is not finite");
    let e = c.step(&Measurement { q: V::zeros(), qd: V::zeros() }, &Reference::hold(V::zeros()), 0.001).unwrap_err();
    assert_eq!(e.fault.kind, FaultKind::Latched);
    assert!(e.to_string().contains("reset"));
    c.reset();
    let e = c.step(&Measurement { q: V::zeros(), qd: V::zeros() }, &Reference::hold(V::zeros()), -1.0).unwrap_err();
    assert_eq!((e.fault.signal, e.fault.joint, e.fault.kind), (Signal::Dt, None, FaultKind::OutOfRange));
}

/// A nominal with gravity, to check `SafeTorque::HoldGravity` and a nominal returning NaN.
struct Gravity(f64);
impl mstfl_core::NominalModel<f64, N> for Gravity {
    fn torque(&mut self, q: &V, _qd: &V, v: &V) -> V {
        v * 0.3 + q.map(|x| self.0 * x.cos())
    }
    fn acceleration(&mut self, q: &V, _qd: &V, tau: &V) -> V {
        (tau - q.map(|x| self.0 * x.cos())) / 0.3
    }
}

#[test]
fn hold_gravity_safe_torque_and_nominal_nan() {
    let config = Config { limits: Limits::with_tau_max(V::repeat(4.0)), safe_torque: SafeTorque::HoldGravity, ..Config::default() };
    let mut c = Mstfltdc::new(MstflGains::paper(), Gravity(5.0), config).unwrap();
    let q = V::new(0.0, 1.0, 2.0, 3.0);
    c.step(&Measurement { q, qd: V::zeros() }, &Reference::hold(q), 0.001).unwrap();
    let mut bad = q;
    bad[1] = f64::NAN;
    let e = c.step(&Measurement { q: bad, qd: V::zeros() }, &Reference::hold(q), 0.001).unwrap_err();
    let want = q.map(|x| (5.0 * x.cos()).clamp(-4.0, 4.0));
    assert!((e.tau - want).amax() < 1e-12, "safe torque {:?}, want G₀(last valid q) saturated {want:?}", e.tau);
    // A nominal that produces NaN is caught and named.
    let mut c = Mstfltdc::new(MstflGains::paper(), Gravity(f64::NAN), Config::default()).unwrap();
    let e = c.step(&Measurement { q, qd: V::zeros() }, &Reference::hold(q), 0.001).unwrap_err();
    assert_eq!((e.fault.signal, e.fault.kind), (Signal::Nominal, FaultKind::NonFinite));
    assert!(e.tau.iter().all(|t| *t == 0.0), "NaN gravity falls back to zero");
    // An infinite torque (no NaN) with neither a torque limit (`tau_max = +∞`, the default)
    // nor a rate limit is caught too: the saturation's bound is capped finite, so the
    // command does not pass as unsaturated.
    let limits = Limits { tau_rate_max: V::repeat(f64::INFINITY), ..Limits::default() };
    let mut c = Mstfltdc::new(MstflGains::paper(), Gravity(f64::INFINITY), Config { limits, ..Config::default() }).unwrap();
    let e = c.step(&Measurement { q, qd: V::zeros() }, &Reference::hold(q), 0.001).unwrap_err();
    assert_eq!((e.fault.signal, e.fault.joint, e.fault.kind), (Signal::Nominal, Some(0), FaultKind::NonFinite));
    assert!(e.tau.iter().all(|t| *t == 0.0), "a fault with SafeTorque::Zero commands zero, got {:?}", e.tau);
}

#[test]
fn saturation_and_rate_limit_and_realised_v() {
    let mut lim = Limits::with_tau_max(V::repeat(1.0));
    lim.tau_rate_max = V::repeat(100.0);
    let config = Config { limits: lim, ..Config::default() };
    let mut c = Mstfltdc::new(MstflGains::paper(), ConstantInertia::new(V::repeat(0.5)).unwrap(), config).unwrap();
    let r = Reference::hold(V::repeat(1.0));
    let dt = 0.001;
    let mut prev = V::zeros();
    for _ in 0..50 {
        let o = c.step(&Measurement { q: V::zeros(), qd: V::zeros() }, &r, dt).unwrap();
        assert!(o.tau.amax() <= 1.0 + 1e-12);
        assert!((o.tau - prev).amax() <= 100.0 * dt + 1e-12, "rate limit");
        // Stored v is the realised one: τ = M̄ v.
        assert!((o.v * 0.5 - o.tau).amax() < 1e-12);
        prev = o.tau;
    }
    assert!((prev.amax() - 1.0).abs() < 1e-12, "reaches the saturation");
}
