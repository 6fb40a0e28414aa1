//! `controller_step`: every controller of mstfl-core built from arbitrary gains, limits and
//! configuration, then stepped on arbitrary measurements, references and periods.
//!
//! Invariants:
//! - construction returns `Ok` or a `GainError` that names a parameter;
//! - `step` never panics;
//! - every torque it returns, `Ok` or `Err`, is finite and within `±tau_max` (every entry
//!   of an `Ok` breakdown is finite, as `Output` documents);
//! - after an `Err` every later step is `Err` with `FaultKind::Latched` and the same safe
//!   torque, and `fault()` reports it, until `reset()`.

use crate::{Num, Vect, all_finite};
use arbitrary::Arbitrary;
use mstfl_core::{
    Config, ConstantInertia, Controller, Ctc, FaultKind, Law, Limits, Measurement, MstflGains, Mstfltdc, NominalModel, PdGains, Pid, PidGains, Reference, SafeTorque, Stsmc,
    StsmcGains, Supervision, Tdc, TdeVelocity,
};
use nalgebra::{RealField, SVector};

/// Which law, with its gains (each field a per-joint vector; empty = Table 1's / the default).
#[derive(Arbitrary, Clone, Debug)]
pub enum LawIn {
    /// MSTFLTDC: ρ, λ₁, λ₂, δ, α, p.
    Mstfltdc(Vect, Vect, Vect, Vect, Vect, Vect),
    /// STSMC: ρ, λ₁, λ₂.
    Stsmc(Vect, Vect, Vect),
    /// TDC: K_p, K_d.
    Tdc(Vect, Vect),
    /// CTC: K_p, K_d.
    Ctc(Vect, Vect),
    /// PID: K_p, K_i, K_d.
    Pid(Vect, Vect, Vect),
}

/// The nominal model.
#[derive(Arbitrary, Clone, Debug)]
pub enum NominalIn {
    /// Model-free `M̄ = diag(m_bar)` (empty = 1).
    ConstantInertia(Vect),
    /// RNEA on the SREx model (7 joints, f64 only; otherwise the model-free nominal with
    /// `M̄ = 1`), with or without subject A strapped in.
    Rnea(bool),
}

/// Limits; `None` keeps the field's default.
#[derive(Arbitrary, Clone, Debug, Default)]
pub struct LimitsIn {
    /// `tau_max`, N·m.
    pub tau_max: Option<Vect>,
    /// `tau_rate_max`, N·m/s.
    pub tau_rate_max: Option<Vect>,
    /// `integral_max`.
    pub integral_max: Option<Vect>,
    /// `q_min`, rad.
    pub q_min: Option<Vect>,
    /// `q_max`, rad.
    pub q_max: Option<Vect>,
    /// `qd_max`, rad/s.
    pub qd_max: Option<Vect>,
    /// `qdd_max`, rad/s².
    pub qdd_max: Option<Vect>,
    /// `dt_max`, s.
    pub dt_max: Option<Num>,
}

/// The configuration the fuzzed fields start from.
#[derive(Arbitrary, Clone, Debug)]
pub enum BaseIn {
    /// `Config::default()` (rate limit and supervision on).
    Default,
    /// `Config::law_only()` (the law as published).
    LawOnly,
    /// `Config::deployment(period_s, tau_max)` (falls back to the default when refused).
    Deployment(Num, Vect),
}

/// Supervision settings; `None` keeps the base configuration's.
#[derive(Arbitrary, Clone, Debug, Default)]
pub struct SupervisionIn {
    /// `period_s`, s.
    pub period_s: Option<Num>,
    /// `dt_window`, relative to the period.
    pub dt_window: Option<(Num, Num)>,
    /// `jump_margin_rad`, rad.
    pub jump_margin_rad: Option<Num>,
    /// `stale_velocity_rad_s`, rad/s.
    pub stale_velocity_rad_s: Option<Num>,
    /// `max_following_error_rad`, rad.
    pub max_following_error_rad: Option<Num>,
    /// `max_consecutive_events`.
    pub max_consecutive_events: Option<u16>,
}

/// One call on the controller.
#[derive(Arbitrary, Clone, Debug)]
pub enum StepIn {
    /// A step on a new measurement and reference: q, q̇, q_d, q̇_d, q̈_d, dt.
    Fresh(Vect, Vect, Vect, Vect, Vect, Num),
    /// The previous measurement moved by `dq` (and q̇ by `dqd`) on every joint, at `dt`
    /// (keeps a sequence of plausible, continuous samples).
    Nudge(Num, Num, Num),
    /// The previous measurement and reference again, at `dt`.
    Repeat(Num),
    /// `reset()`.
    Reset,
}

/// Scalar type and joint count.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub enum Shape {
    /// f64, 7 joints (SREx).
    F64x7,
    /// f32, 3 joints (the firmware's precision).
    F32x3,
    /// f64, 1 joint.
    F64x1,
}

/// One fuzz case.
#[derive(Arbitrary, Clone, Debug)]
pub struct Case {
    /// Scalar type and joint count.
    pub shape: Shape,
    /// Law and gains.
    pub law: LawIn,
    /// Nominal model.
    pub nominal: NominalIn,
    /// The configuration the fields below overwrite.
    pub base: BaseIn,
    /// Limits.
    pub limits: LimitsIn,
    /// Supervision.
    pub supervision: SupervisionIn,
    /// `tde_cutoff_hz` (`None` = 0).
    pub tde_cutoff_hz: Option<Num>,
    /// `actuation_delay_samples` (any `u8`, so values above the maximum are tried).
    pub actuation_delay_samples: u8,
    /// `TdeVelocity::PositionDifference` instead of `Sampled`.
    pub position_difference: bool,
    /// `SafeTorque::HoldGravity` instead of `Zero`.
    pub hold_gravity: bool,
    /// The calls.
    pub steps: Vec<StepIn>,
}

/// Runs one case and asserts the invariants (panics on a violation).
pub fn check(case: &Case) {
    match (case.shape, &case.nominal) {
        (Shape::F64x7, NominalIn::Rnea(subject)) => {
            let p = srex_model::SrexParams { subject: subject.then_some(srex_model::Subject::A), ..Default::default() };
            with_law::<f64, 7, _>(case, config(case), srex_model::RneaNominal::new(srex_model::srex(&p)));
        }
        (Shape::F64x7, _) => check_shape::<f64, 7>(case),
        (Shape::F32x3, _) => check_shape::<f32, 3>(case),
        (Shape::F64x1, _) => check_shape::<f64, 1>(case),
    }
}

fn config<T: RealField + Copy, const N: usize>(case: &Case) -> Config<T, N> {
    let base = match &case.base {
        BaseIn::Default => Config::default(),
        BaseIn::LawOnly => Config::law_only(),
        BaseIn::Deployment(p, tau) => match Config::deployment(p.to(), tau.get(nalgebra::convert(10.0))) {
            Ok(c) => c,
            Err(e) => {
                assert!(!e.parameter.is_empty() && !e.reason.is_empty(), "unnamed GainError {e:?}");
                Config::default()
            }
        },
    };
    let d = base.limits;
    let l = &case.limits;
    let v = |x: &Option<Vect>, def: SVector<T, N>| x.as_ref().map_or(def, |x| x.get(def[0]));
    let limits = Limits {
        tau_max: v(&l.tau_max, d.tau_max),
        tau_rate_max: v(&l.tau_rate_max, d.tau_rate_max),
        integral_max: v(&l.integral_max, d.integral_max),
        q_min: v(&l.q_min, d.q_min),
        q_max: v(&l.q_max, d.q_max),
        qd_max: v(&l.qd_max, d.qd_max),
        qdd_max: v(&l.qdd_max, d.qdd_max),
        dt_max: l.dt_max.map_or(d.dt_max, Num::to),
        ..d
    };
    let (s, b) = (&case.supervision, base.supervision);
    let supervision = Supervision {
        period_s: s.period_s.map_or(b.period_s, Num::to),
        dt_window: s.dt_window.map_or(b.dt_window, |(lo, hi)| [lo.to(), hi.to()]),
        jump_margin_rad: s.jump_margin_rad.map_or(b.jump_margin_rad, Num::to),
        stale_velocity_rad_s: s.stale_velocity_rad_s.map_or(b.stale_velocity_rad_s, Num::to),
        max_following_error_rad: s.max_following_error_rad.map_or(b.max_following_error_rad, Num::to),
        max_consecutive_events: s.max_consecutive_events.unwrap_or(b.max_consecutive_events),
        ..b
    };
    Config {
        limits,
        supervision,
        tde_cutoff_hz: case.tde_cutoff_hz.map_or(base.tde_cutoff_hz, Num::to),
        actuation_delay_samples: usize::from(case.actuation_delay_samples),
        tde_velocity: if case.position_difference { TdeVelocity::PositionDifference } else { TdeVelocity::Sampled },
        safe_torque: if case.hold_gravity { SafeTorque::HoldGravity } else { base.safe_torque },
        ..base
    }
}

/// The model-free nominal (`RNEA` is only available for f64 × 7; elsewhere `M̄ = 1`).
fn check_shape<T: RealField + Copy, const N: usize>(case: &Case) {
    let m_bar = match &case.nominal {
        NominalIn::ConstantInertia(m) => m.get::<T, N>(T::one()),
        NominalIn::Rnea(_) => SVector::repeat(T::one()),
    };
    match ConstantInertia::new(m_bar) {
        Ok(nom) => with_law::<T, N, _>(case, config(case), nom),
        Err(e) => assert!(!e.parameter.is_empty() && e.joint.is_some_and(|j| usize::from(j) < N), "m_bar error names no joint: {e:?}"),
    }
}

fn with_law<T: RealField + Copy, const N: usize, M: NominalModel<T, N>>(case: &Case, cfg: Config<T, N>, nom: M) {
    let c = |x: f64| nalgebra::convert::<f64, T>(x);
    let built = match &case.law {
        LawIn::Mstfltdc(rho, l1, l2, delta, alpha, p) => {
            MstflGains::new(rho.get(c(3.2)), l1.get(c(10.0)), l2.get(c(2.0)), delta.get(c(0.5)), alpha.get(c(0.5)), p.get(c(15.0))).and_then(|g| Mstfltdc::new(g, nom, cfg).map(|k| drive(case, k)))
        }
        LawIn::Stsmc(rho, l1, l2) => StsmcGains::new(rho.get(c(3.2)), l1.get(c(10.0)), l2.get(c(2.0))).and_then(|g| Stsmc::new(g, nom, cfg).map(|k| drive(case, k))),
        LawIn::Tdc(kp, kd) => PdGains::new(kp.get(c(100.0)), kd.get(c(20.0))).and_then(|g| Tdc::new(g, nom, cfg).map(|k| drive(case, k))),
        LawIn::Ctc(kp, kd) => PdGains::new(kp.get(c(100.0)), kd.get(c(20.0))).and_then(|g| Ctc::new(g, nom, cfg).map(|k| drive(case, k))),
        LawIn::Pid(kp, ki, kd) => PidGains::new(kp.get(c(200.0)), ki.get(c(100.0)), kd.get(c(10.0))).and_then(|g| Pid::new(g, nom, cfg).map(|k| drive(case, k))),
    };
    if let Err(e) = built {
        // A refused configuration names its parameter (and a valid joint, if any).
        assert!(!e.parameter.is_empty() && !e.reason.is_empty(), "unnamed GainError {e:?}");
        assert!(e.joint.is_none_or(|j| usize::from(j) < N), "GainError names joint {:?} of {N}", e.joint);
    }
}

/// Outcome counts over every `drive` call in this process (`[Ok without event, Ok with an
/// event, Err]`), for checking what a corpus exercises.
pub static OUTCOMES: [std::sync::atomic::AtomicU64; 3] = [const { std::sync::atomic::AtomicU64::new(0) }; 3];

fn count(i: usize) {
    OUTCOMES[i].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

/// Steps the controller through the case's calls, asserting the invariants.
pub fn drive<T: RealField + Copy, const N: usize, L: Law<T, N>, M: NominalModel<T, N>>(case: &Case, mut ctl: Controller<T, N, L, M>) {
    let tau_max = ctl.config().limits.tau_max;
    let max_events = ctl.config().supervision.max_consecutive_events;
    // The last torque returned (what a held sample repeats) and the events in a row.
    let mut last_tau = SVector::<T, N>::zeros();
    let mut events_in_a_row = 0u32;
    let zero = SVector::<T, N>::zeros();
    let mut meas = Measurement { q: zero, qd: zero };
    let mut reference = Reference { q: zero, qd: zero, qdd: zero };
    // The safe torque of the latched fault, if one is latched.
    let mut latched: Option<SVector<T, N>> = None;
    for (k, s) in case.steps.iter().enumerate() {
        let dt = match s {
            StepIn::Reset => {
                ctl.reset();
                assert!(ctl.fault().is_none(), "step {k}: fault survives reset()");
                latched = None;
                last_tau = SVector::zeros();
                events_in_a_row = 0;
                continue;
            }
            StepIn::Fresh(q, qd, rq, rqd, rqdd, dt) => {
                meas = Measurement { q: q.get(T::zero()), qd: qd.get(T::zero()) };
                reference = Reference { q: rq.get(T::zero()), qd: rqd.get(T::zero()), qdd: rqdd.get(T::zero()) };
                dt.to::<T>()
            }
            StepIn::Nudge(dq, dqd, dt) => {
                meas.q.add_scalar_mut(dq.to());
                meas.qd.add_scalar_mut(dqd.to());
                dt.to::<T>()
            }
            StepIn::Repeat(dt) => dt.to::<T>(),
        };
        let within = |tau: &SVector<T, N>| (0..N).all(|i| !tau_max[i].is_finite() || tau[i].abs() <= tau_max[i]);
        match ctl.step(&meas, &reference, dt) {
            Ok(out) => {
                count(usize::from(out.event.is_some()));
                assert!(latched.is_none(), "step {k}: Ok after an Err without reset()");
                assert!(ctl.fault().is_none(), "step {k}: Ok with a latched fault");
                assert!(all_finite(&out.tau), "step {k}: non-finite torque {:?}", out.tau);
                assert!(within(&out.tau), "step {k}: torque {:?} beyond tau_max {:?}", out.tau, tau_max);
                for (name, term) in mstfl_core::Output::<T, N>::TERM_NAMES.iter().zip(out.terms()) {
                    assert!(all_finite(&term), "step {k}: Ok output term {name} not finite: {term:?}");
                }
                match out.event {
                    Some(f) => {
                        events_in_a_row += 1;
                        assert!(events_in_a_row < u32::from(max_events), "step {k}: {events_in_a_row} events in a row without latching (max {max_events})");
                        match f.kind {
                            // Computed normally with the elapsed time.
                            FaultKind::Late => {}
                            // Rejected: the previous torque is held.
                            FaultKind::Early | FaultKind::Jump | FaultKind::Stale => assert_eq!(out.tau, last_tau, "step {k}: a rejected sample ({f}) does not hold the torque"),
                            other => panic!("step {k}: Ok with event kind {other:?}"),
                        }
                    }
                    None => events_in_a_row = 0,
                }
                last_tau = out.tau;
            }
            Err(e) => {
                count(2);
                assert!(all_finite(&e.tau), "step {k}: non-finite safe torque {:?} ({})", e.tau, e.fault);
                assert!(within(&e.tau), "step {k}: safe torque {:?} beyond tau_max {:?}", e.tau, tau_max);
                assert!(e.fault.joint.is_none_or(|j| usize::from(j) < N), "step {k}: fault names joint {:?} of {N}", e.fault.joint);
                assert_eq!(ctl.fault().map(|f| (f.signal, f.joint)), Some((e.fault.signal, e.fault.joint)), "step {k}: fault() disagrees with the Err");
                match latched {
                    Some(tau) => {
                        assert_eq!(e.fault.kind, FaultKind::Latched, "step {k}: second Err not Latched");
                        assert_eq!(e.tau, tau, "step {k}: the latched safe torque changed");
                    }
                    None => {
                        assert_ne!(e.fault.kind, FaultKind::Latched, "step {k}: Latched without an earlier fault");
                        latched = Some(e.tau);
                    }
                }
            }
        }
    }
}
