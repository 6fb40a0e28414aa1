//! The C ABI against the Rust API: argument checks (NULL, alignment, sizes, lengths, dead
//! handles), configuration errors naming the parameter, and every law at several joint
//! counts stepping bit for bit like mstfl-core's controllers, in f32 and f64.

#![allow(clippy::needless_range_loop)] // per-joint loops over parallel arrays read best indexed

use core::ffi::CStr;
use core::ptr::{null, null_mut};
use mstfl_c::*;
use mstfl_core::{
    check_gains, Config, ConstantInertia, Control, Ctc, GainCheckInput, Limits, Measurement, MstflGains, Mstfltdc, NominalModel, Output, PdGains, Pid,
    PidGains, Reference, SafeTorque, Stsmc, StsmcGains, Tdc,
};
use nalgebra::{RealField, SVector};

/// Storage as C would declare it: `_Alignas(16) unsigned char s[MSTFL_CONTROLLER_F64_SIZE]`.
#[repr(C, align(16))]
struct Storage([u8; MSTFL_CONTROLLER_F64_SIZE]);

fn storage() -> Box<Storage> {
    Box::new(Storage([0xA5; MSTFL_CONTROLLER_F64_SIZE]))
}

fn cstr(p: *const core::ffi::c_char) -> String {
    assert!(!p.is_null());
    // SAFETY: the library returns static NUL-terminated strings.
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
}

fn reason(e: &MstflGainError) -> String {
    // SAFETY: the buffer is NUL-terminated by construction.
    unsafe { CStr::from_ptr(e.reason.as_ptr()) }.to_str().unwrap().to_string()
}

/// The ABI of one scalar type, so that the tests below are written once.
trait Abi: RealField + Copy + Default + core::fmt::Debug {
    type Ctl;
    fn bits(self) -> u64;
    fn of(x: f64) -> Self;
    fn config_default(out: *mut MstflConfig<Self>) -> MstflStatus;
    #[allow(dead_code)]
    fn config_law_only(out: *mut MstflConfig<Self>) -> MstflStatus;
    fn mstfltdc_paper(out: *mut MstflMstfltdcGains<Self>) -> MstflStatus;
    #[allow(clippy::too_many_arguments)]
    fn create(law: &LawG<Self>, storage: *mut core::ffi::c_void, size: usize, n: usize, config: *const MstflConfig<Self>, nominal: *const MstflNominal<Self>, out: *mut *mut Self::Ctl, err: *mut MstflGainError) -> MstflStatus;
    #[allow(clippy::too_many_arguments)]
    fn step(ctl: *mut Self::Ctl, n: usize, q: *const Self, qd: *const Self, q_d: *const Self, qd_d: *const Self, qdd_d: *const Self, dt: Self, tau: *mut Self, fault: *mut MstflFault, terms: *mut MstflOutput<Self>) -> MstflStatus;
    fn reset(ctl: *mut Self::Ctl) -> MstflStatus;
    fn fault(ctl: *mut Self::Ctl, f: *mut MstflFault) -> MstflStatus;
    fn destroy(ctl: *mut Self::Ctl) -> MstflStatus;
    fn joint_count(ctl: *const Self::Ctl) -> usize;
    fn law(ctl: *const Self::Ctl) -> i32;
}

/// The gains of one law, C side.
enum LawG<T> {
    Mstfltdc(MstflMstfltdcGains<T>),
    Stsmc(MstflStsmcGains<T>),
    Tdc(MstflPdGains<T>),
    Ctc(MstflPdGains<T>),
    Pid(MstflPidGains<T>),
}

macro_rules! abi {
    ($t:ty, $ctl:ty, $bits:expr, $cd:ident, $clo:ident, $mp:ident, $cm:ident, $cs:ident, $ct:ident, $cc:ident, $cp:ident, $st:ident, $rs:ident, $fa:ident, $de:ident, $jc:ident, $lw:ident) => {
        impl Abi for $t {
            type Ctl = $ctl;
            fn bits(self) -> u64 {
                $bits(self)
            }
            fn of(x: f64) -> Self {
                x as $t
            }
            fn config_default(out: *mut MstflConfig<Self>) -> MstflStatus {
                unsafe { $cd(out) }
            }
            fn config_law_only(out: *mut MstflConfig<Self>) -> MstflStatus {
                unsafe { $clo(out) }
            }
            fn mstfltdc_paper(out: *mut MstflMstfltdcGains<Self>) -> MstflStatus {
                unsafe { $mp(out) }
            }
            fn create(law: &LawG<Self>, s: *mut core::ffi::c_void, size: usize, n: usize, c: *const MstflConfig<Self>, m: *const MstflNominal<Self>, out: *mut *mut Self::Ctl, err: *mut MstflGainError) -> MstflStatus {
                unsafe {
                    match law {
                        LawG::Mstfltdc(g) => $cm(s, size, n, g, c, m, out, err),
                        LawG::Stsmc(g) => $cs(s, size, n, g, c, m, out, err),
                        LawG::Tdc(g) => $ct(s, size, n, g, c, m, out, err),
                        LawG::Ctc(g) => $cc(s, size, n, g, c, m, out, err),
                        LawG::Pid(g) => $cp(s, size, n, g, c, m, out, err),
                    }
                }
            }
            fn step(ctl: *mut Self::Ctl, n: usize, q: *const Self, qd: *const Self, q_d: *const Self, qd_d: *const Self, qdd_d: *const Self, dt: Self, tau: *mut Self, fault: *mut MstflFault, terms: *mut MstflOutput<Self>) -> MstflStatus {
                unsafe { $st(ctl, n, q, qd, q_d, qd_d, qdd_d, dt, tau, fault, terms) }
            }
            fn reset(ctl: *mut Self::Ctl) -> MstflStatus {
                unsafe { $rs(ctl) }
            }
            fn fault(ctl: *mut Self::Ctl, f: *mut MstflFault) -> MstflStatus {
                unsafe { $fa(ctl, f) }
            }
            fn destroy(ctl: *mut Self::Ctl) -> MstflStatus {
                unsafe { $de(ctl) }
            }
            fn joint_count(ctl: *const Self::Ctl) -> usize {
                unsafe { $jc(ctl) }
            }
            fn law(ctl: *const Self::Ctl) -> i32 {
                unsafe { $lw(ctl) }
            }
        }
    };
}

abi!(f64, MstflControllerF64, |x: f64| x.to_bits(), mstfl_f64_config_default, mstfl_f64_config_law_only, mstfl_f64_mstfltdc_gains_paper,
    mstfl_f64_create_mstfltdc, mstfl_f64_create_stsmc, mstfl_f64_create_tdc, mstfl_f64_create_ctc, mstfl_f64_create_pid, mstfl_f64_step,
    mstfl_f64_reset, mstfl_f64_fault, mstfl_f64_destroy, mstfl_f64_joint_count, mstfl_f64_law);
abi!(f32, MstflControllerF32, |x: f32| x.to_bits() as u64, mstfl_f32_config_default, mstfl_f32_config_law_only, mstfl_f32_mstfltdc_gains_paper,
    mstfl_f32_create_mstfltdc, mstfl_f32_create_stsmc, mstfl_f32_create_tdc, mstfl_f32_create_ctc, mstfl_f32_create_pid, mstfl_f32_step,
    mstfl_f32_reset, mstfl_f32_fault, mstfl_f32_destroy, mstfl_f32_joint_count, mstfl_f32_law);

fn c<T: Abi>(x: f64) -> T {
    T::of(x)
}

/// A C configuration with finite torque limits (so that saturation and the rate limit are
/// exercised) and the gravity-holding safe torque.
fn c_config<T: Abi>() -> MstflConfig<T> {
    let mut cfg = core::mem::MaybeUninit::<MstflConfig<T>>::uninit();
    assert_eq!(T::config_default(cfg.as_mut_ptr()), MSTFL_STATUS_OK);
    // SAFETY: filled above.
    let mut cfg = unsafe { cfg.assume_init() };
    for i in 0..MSTFL_MAX_JOINTS {
        cfg.limits.tau_max[i] = c(6.0 + i as f64);
        cfg.limits.tau_rate_max[i] = c(3000.0);
    }
    cfg.safe_torque = MSTFL_SAFE_TORQUE_HOLD_GRAVITY;
    cfg
}

/// The same configuration on the Rust side.
fn rust_config<T: Abi, const N: usize>() -> Config<T, N> {
    Config {
        limits: Limits {
            tau_max: SVector::from_fn(|i, _| c(6.0 + i as f64)),
            tau_rate_max: SVector::repeat(c(3000.0)),
            ..Limits::default()
        },
        safe_torque: SafeTorque::HoldGravity,
        ..Config::default()
    }
}

fn m_bar(i: usize) -> f64 {
    0.9 - 0.05 * i as f64
}

fn nominal_constant<T: Abi>() -> MstflNominal<T> {
    MstflNominal { kind: MSTFL_NOMINAL_CONSTANT_INERTIA, m_bar: core::array::from_fn(|i| c(m_bar(i))) }
}

fn pid_gains<T: Abi>() -> MstflPidGains<T> {
    MstflPidGains { kp: [c(60.0); 16], ki: [c(5.0); 16], kd: [c(4.0); 16] }
}

fn c_gains<T: Abi>(law: u32) -> LawG<T> {
    match law {
        MSTFL_LAW_MSTFLTDC => {
            let mut g = core::mem::MaybeUninit::uninit();
            assert_eq!(T::mstfltdc_paper(g.as_mut_ptr()), MSTFL_STATUS_OK);
            // SAFETY: filled above.
            LawG::Mstfltdc(unsafe { g.assume_init() })
        }
        MSTFL_LAW_STSMC => LawG::Stsmc(MstflStsmcGains { rho: [c(3.2); 16], lambda1: [c(10.0); 16], lambda2: [c(2.0); 16] }),
        MSTFL_LAW_TDC => LawG::Tdc(MstflPdGains { kp: [c(100.0); 16], kd: [c(20.0); 16] }),
        MSTFL_LAW_CTC => LawG::Ctc(MstflPdGains { kp: [c(100.0); 16], kd: [c(20.0); 16] }),
        _ => LawG::Pid(pid_gains()),
    }
}

fn rust_controller<T: Abi, const N: usize, M: NominalModel<T, N> + 'static>(law: u32, nominal: M) -> Box<dyn Control<T, N>> {
    let cfg = rust_config::<T, N>();
    match law {
        MSTFL_LAW_MSTFLTDC => Box::new(Mstfltdc::new(MstflGains::paper(), nominal, cfg).unwrap()),
        MSTFL_LAW_STSMC => Box::new(Stsmc::new(StsmcGains::paper(), nominal, cfg).unwrap()),
        MSTFL_LAW_TDC => Box::new(Tdc::new(PdGains::default(), nominal, cfg).unwrap()),
        MSTFL_LAW_CTC => Box::new(Ctc::new(PdGains::default(), nominal, cfg).unwrap()),
        _ => Box::new(
            Pid::new(PidGains::new(SVector::repeat(c(60.0)), SVector::repeat(c(5.0)), SVector::repeat(c(4.0))).unwrap(), nominal, cfg).unwrap(),
        ),
    }
}

/// The inputs of step `k` on joint `i`: a tracking run with a reaching phase, a NaN
/// velocity at step 150 (fault, safe torque, reset), a 3 ms period at step 220 (late
/// event) and a position jump at step 260 (rejected sample).
fn inputs(k: usize, i: usize) -> ([f64; 5], f64) {
    let t = k as f64 * 1.25e-3;
    let w = 1.0 + 0.3 * i as f64;
    let q_d = 0.4 * (w * t + 0.2 * i as f64).sin();
    let qd_d = 0.4 * w * (w * t + 0.2 * i as f64).cos();
    let qdd_d = -0.4 * w * w * (w * t + 0.2 * i as f64).sin();
    let lag = 0.1 * (-t * 8.0).exp();
    let mut q = q_d + lag + 0.002 * (37.0 * t + i as f64).sin();
    let mut qd = qd_d - 0.8 * lag + 0.05 * (23.0 * t).cos();
    if k == 150 && i == 0 {
        qd = f64::NAN;
    }
    if k == 260 {
        q += 0.5;
    }
    let dt = if k == 220 { 3.0e-3 } else { 1.25e-3 };
    ([q, qd, q_d, qd_d, qdd_d], dt)
}

/// Steps the C and the Rust controller through the same inputs and requires the same
/// status, fault, torque bits and term bits at every step.
fn compare_run<T: Abi, const N: usize>(law: u32, c_nominal: &MstflNominal<T>, mut rust: Box<dyn Control<T, N>>, steps: usize) -> usize {
    let mut st = storage();
    let mut ctl: *mut T::Ctl = null_mut();
    let cfg = c_config::<T>();
    let mut err = MstflGainError { parameter: 0, joint: 0, reason: [0; MSTFL_TEXT_LEN] };
    let g = c_gains::<T>(law);
    let s = T::create(&g, st.0.as_mut_ptr().cast(), MSTFL_CONTROLLER_F64_SIZE, N, &cfg, c_nominal, &mut ctl, &mut err);
    assert_eq!(s, MSTFL_STATUS_OK, "create law {law} N {N}: {}", reason(&err));
    assert_eq!(ctl.cast::<u8>(), st.0.as_mut_ptr());
    assert_eq!(T::joint_count(ctl), N);
    assert_eq!(T::law(ctl), law as i32);
    let mut non_ok = 0;
    for k in 0..steps {
        let mut v = [[T::zero(); N]; 5];
        let mut dt = c::<T>(1.25e-3);
        for i in 0..N {
            let (x, d) = inputs(k, i);
            for j in 0..5 {
                v[j][i] = c(x[j]);
            }
            dt = c(d);
        }
        let mut tau = [T::zero(); N];
        let mut fault = MstflFault { signal: 99, joint: 99, kind: 99 };
        let mut terms = core::mem::MaybeUninit::<MstflOutput<T>>::uninit();
        let status = T::step(ctl, N, v[0].as_ptr(), v[1].as_ptr(), v[2].as_ptr(), v[3].as_ptr(), v[4].as_ptr(), dt, tau.as_mut_ptr(), &mut fault, terms.as_mut_ptr());
        // SAFETY: every status >= 0 writes the terms.
        let terms = unsafe { terms.assume_init() };
        let meas = Measurement { q: SVector::from(v[0]), qd: SVector::from(v[1]) };
        let reference = Reference { q: SVector::from(v[2]), qd: SVector::from(v[3]), qdd: SVector::from(v[4]) };
        let want = rust.step(&meas, &reference, dt);
        let (want_status, want_tau, want_fault, want_terms) = match want {
            Ok(out) => (if out.event.is_some() { MSTFL_STATUS_EVENT } else { MSTFL_STATUS_OK }, out.tau, out.event, out.terms()),
            Err(e) => {
                let mut z = Output::<T, N>::zeros();
                z.tau = e.tau;
                (MSTFL_STATUS_FAULT, e.tau, Some(e.fault), z.terms())
            }
        };
        assert_eq!(status, want_status, "law {law} N {N} step {k}");
        for i in 0..N {
            assert_eq!(tau[i].bits(), want_tau[i].bits(), "law {law} N {N} step {k} joint {i}: C {:?} Rust {:?}", tau[i], want_tau[i]);
            assert_eq!(terms.tau[i].bits(), want_tau[i].bits());
            for (t, term) in want_terms.iter().enumerate() {
                assert_eq!(terms.terms[t][i].bits(), term[i].bits(), "law {law} N {N} step {k} term {} joint {i}", cstr(mstfl_term_name(t)));
            }
        }
        assert_eq!(terms.n_joints as usize, N);
        match want_fault {
            None => assert_eq!((fault.signal, fault.joint, fault.kind), (u32::MAX, -1, u32::MAX)),
            Some(f) => {
                assert_eq!(cstr(mstfl_signal_str(fault.signal)), format!("{:?}", f.signal));
                assert_eq!(cstr(mstfl_fault_kind_str(fault.kind)), format!("{:?}", f.kind));
                assert_eq!(fault.joint, f.joint.map_or(-1, i32::from));
            }
        }
        if status == MSTFL_STATUS_FAULT {
            non_ok += 1;
            let mut latched = MstflFault { signal: 0, joint: 0, kind: 0 };
            assert_eq!(T::fault(ctl, &mut latched), MSTFL_STATUS_FAULT);
            assert_eq!(latched, fault);
            // The demo policy of the firmware: apply the safe torque and restart.
            assert_eq!(T::reset(ctl), MSTFL_STATUS_OK);
            rust.reset();
            assert_eq!(T::fault(ctl, &mut latched), MSTFL_STATUS_OK);
        } else if status == MSTFL_STATUS_EVENT {
            non_ok += 1;
        }
    }
    assert_eq!(T::destroy(ctl), MSTFL_STATUS_OK);
    non_ok
}

fn all_laws<T: Abi, const N: usize>() {
    for law in [MSTFL_LAW_MSTFLTDC, MSTFL_LAW_STSMC, MSTFL_LAW_TDC, MSTFL_LAW_CTC, MSTFL_LAW_PID] {
        let nominal = ConstantInertia::new(SVector::from_fn(|i, _| c::<T>(m_bar(i)))).unwrap();
        let events = compare_run::<T, N>(law, &nominal_constant::<T>(), rust_controller::<T, N, _>(law, nominal), 320);
        // The NaN (fault), the late sample and the jump (events) were all seen.
        assert!(events >= 3, "law {law} N {N}: {events} non-ok steps");
    }
}

#[test]
fn every_law_matches_the_rust_api_bit_for_bit_f64() {
    all_laws::<f64, 1>();
    all_laws::<f64, 2>();
    all_laws::<f64, 7>();
    all_laws::<f64, 11>();
    all_laws::<f64, 16>();
}

#[test]
fn every_law_matches_the_rust_api_bit_for_bit_f32() {
    all_laws::<f32, 1>();
    all_laws::<f32, 3>();
    all_laws::<f32, 7>();
    all_laws::<f32, 16>();
}

#[test]
fn every_joint_count_steps() {
    fn one<const N: usize>() {
        let nominal = ConstantInertia::new(SVector::from_fn(|i, _| m_bar(i))).unwrap();
        compare_run::<f64, N>(MSTFL_LAW_MSTFLTDC, &nominal_constant::<f64>(), rust_controller::<f64, N, _>(MSTFL_LAW_MSTFLTDC, nominal), 40);
    }
    one::<1>();
    one::<2>();
    one::<3>();
    one::<4>();
    one::<5>();
    one::<6>();
    one::<7>();
    one::<8>();
    one::<9>();
    one::<10>();
    one::<11>();
    one::<12>();
    one::<13>();
    one::<14>();
    one::<15>();
    one::<16>();
}

#[test]
fn rnea_nominal_matches_the_rust_api_bit_for_bit() {
    fn run<T: Abi>() {
        let model = srex_model::srex(&srex_model::SrexParams::default()).cast::<T>();
        let c_nominal = MstflNominal { kind: MSTFL_NOMINAL_SREX_RNEA, m_bar: [T::zero(); 16] };
        for law in [MSTFL_LAW_MSTFLTDC, MSTFL_LAW_STSMC, MSTFL_LAW_TDC, MSTFL_LAW_CTC, MSTFL_LAW_PID] {
            compare_run::<T, 7>(law, &c_nominal, rust_controller::<T, 7, _>(law, srex_model::RneaNominal::new(model.clone())), 320);
        }
    }
    run::<f64>();
    run::<f32>();
}

#[test]
fn null_misaligned_small_and_bad_counts_are_refused() {
    let mut st = storage();
    let s = st.0.as_mut_ptr().cast::<core::ffi::c_void>();
    let cfg = c_config::<f64>();
    let nom = nominal_constant::<f64>();
    let g = c_gains::<f64>(MSTFL_LAW_MSTFLTDC);
    let LawG::Mstfltdc(gm) = &g else { unreachable!() };
    let mut ctl: *mut MstflControllerF64 = null_mut();
    let size = MSTFL_CONTROLLER_F64_SIZE;
    unsafe {
        assert_eq!(mstfl_f64_create_mstfltdc(null_mut(), size, 7, gm, &cfg, &nom, &mut ctl, null_mut()), MSTFL_STATUS_NULL_POINTER);
        assert_eq!(mstfl_f64_create_mstfltdc(s, size, 7, null(), &cfg, &nom, &mut ctl, null_mut()), MSTFL_STATUS_NULL_POINTER);
        assert_eq!(mstfl_f64_create_mstfltdc(s, size, 7, gm, null(), &nom, &mut ctl, null_mut()), MSTFL_STATUS_NULL_POINTER);
        assert_eq!(mstfl_f64_create_mstfltdc(s, size, 7, gm, &cfg, null(), &mut ctl, null_mut()), MSTFL_STATUS_NULL_POINTER);
        assert_eq!(mstfl_f64_create_mstfltdc(s, size, 7, gm, &cfg, &nom, null_mut(), null_mut()), MSTFL_STATUS_NULL_POINTER);
        assert_eq!(mstfl_f64_create_mstfltdc(s.byte_add(8), size, 7, gm, &cfg, &nom, &mut ctl, null_mut()), MSTFL_STATUS_MISALIGNED);
        assert_eq!(mstfl_f64_create_mstfltdc(s, size - 1, 7, gm, &cfg, &nom, &mut ctl, null_mut()), MSTFL_STATUS_STORAGE_TOO_SMALL);
        assert_eq!(mstfl_f64_create_mstfltdc(s, size, 0, gm, &cfg, &nom, &mut ctl, null_mut()), MSTFL_STATUS_BAD_JOINT_COUNT);
        assert_eq!(mstfl_f64_create_mstfltdc(s, size, 17, gm, &cfg, &nom, &mut ctl, null_mut()), MSTFL_STATUS_BAD_JOINT_COUNT);
        assert!(ctl.is_null(), "no refused call may set the handle");
        // Uninitialised storage is not a controller.
        let bogus = s.cast::<MstflControllerF64>();
        assert_eq!(mstfl_f64_reset(bogus), MSTFL_STATUS_NOT_A_CONTROLLER);
        assert_eq!(mstfl_f64_joint_count(bogus), 0);
        assert_eq!(mstfl_f64_law(bogus), -1);

        assert_eq!(mstfl_f64_create_mstfltdc(s, size, 7, gm, &cfg, &nom, &mut ctl, null_mut()), MSTFL_STATUS_OK);
        let x = [0.1f64; 8];
        let mut tau = [7.0f64; 8];
        let p = x.as_ptr();
        let dt = 1.25e-3;
        let t = tau.as_mut_ptr();
        assert_eq!(mstfl_f64_step(null_mut(), 7, p, p, p, p, p, dt, t, null_mut(), null_mut()), MSTFL_STATUS_NULL_POINTER);
        for which in 0..6 {
            let ptr = |i: usize| if i == which { null() } else { p };
            let tp = if which == 5 { null_mut() } else { t };
            assert_eq!(mstfl_f64_step(ctl, 7, ptr(0), ptr(1), ptr(2), ptr(3), ptr(4), dt, tp, null_mut(), null_mut()), MSTFL_STATUS_NULL_POINTER, "argument {which}");
        }
        assert_eq!(mstfl_f64_step(ctl, 7, p.byte_add(1), p, p, p, p, dt, t, null_mut(), null_mut()), MSTFL_STATUS_MISALIGNED);
        assert_eq!(mstfl_f64_step(ctl, 7, p, p, p, p, p, dt, t.byte_add(4), null_mut(), null_mut()), MSTFL_STATUS_MISALIGNED);
        assert_eq!(mstfl_f64_step(ctl.byte_add(8), 7, p, p, p, p, p, dt, t, null_mut(), null_mut()), MSTFL_STATUS_MISALIGNED);
        let mut f = MstflFault { signal: 0, joint: 0, kind: 0 };
        assert_eq!(mstfl_f64_step(ctl, 7, p, p, p, p, p, dt, t, (&mut f as *mut MstflFault).byte_add(1), null_mut()), MSTFL_STATUS_MISALIGNED);
        assert_eq!(mstfl_f64_step(ctl, 6, p, p, p, p, p, dt, t, null_mut(), null_mut()), MSTFL_STATUS_BAD_LENGTH);
        assert_eq!(mstfl_f64_step(ctl, 8, p, p, p, p, p, dt, t, null_mut(), null_mut()), MSTFL_STATUS_BAD_LENGTH);
        assert_eq!(tau, [7.0; 8], "a refused step writes nothing");
        // An f64 controller is not an f32 one.
        let as_f32 = ctl.cast::<MstflControllerF32>();
        assert_eq!(mstfl_f32_reset(as_f32), MSTFL_STATUS_NOT_A_CONTROLLER);
        // NaN and infinite dt are faults, not crashes.
        assert_eq!(mstfl_f64_step(ctl, 7, p, p, p, p, p, f64::NAN, t, &mut f, null_mut()), MSTFL_STATUS_FAULT);
        assert_eq!((cstr(mstfl_signal_str(f.signal)), f.joint, cstr(mstfl_fault_kind_str(f.kind))), ("Dt".into(), -1, "NonFinite".into()));
        assert!(tau[..7].iter().all(|x| x.is_finite()));
        assert_eq!(tau[7], 7.0, "only n torques are written");
        assert_eq!(mstfl_f64_step(ctl, 7, p, p, p, p, p, dt, t, &mut f, null_mut()), MSTFL_STATUS_FAULT);
        assert_eq!(f.kind, MSTFL_FAULT_KIND_LATCHED);
        assert_eq!(mstfl_f64_reset(ctl), MSTFL_STATUS_OK);
        assert_eq!(mstfl_f64_step(ctl, 7, p, p, p, p, p, dt, t, &mut f, null_mut()), MSTFL_STATUS_OK);
        // Inputs and output may overlap (all read before any write).
        let mut buf = [0.1001f64; 7]; // a fresh frame (a repeated moving one would be stale)
        let b = buf.as_mut_ptr();
        assert_eq!(mstfl_f64_step(ctl, 7, b, b, b, b, b, dt, b, null_mut(), null_mut()), MSTFL_STATUS_OK);
        assert!(buf.iter().all(|x| x.is_finite() && *x != 0.1001));
        assert_eq!(mstfl_f64_destroy(ctl), MSTFL_STATUS_OK);
        assert_eq!(mstfl_f64_step(ctl, 7, p, p, p, p, p, dt, t, null_mut(), null_mut()), MSTFL_STATUS_NOT_A_CONTROLLER);
        assert_eq!(mstfl_f64_destroy(ctl), MSTFL_STATUS_NOT_A_CONTROLLER);
        // Fillers and the checker refuse NULL too.
        assert_eq!(mstfl_f64_config_default(null_mut()), MSTFL_STATUS_NULL_POINTER);
        assert_eq!(mstfl_f32_mstfltdc_gains_paper(null_mut()), MSTFL_STATUS_NULL_POINTER);
        assert_eq!(mstfl_f64_check_gains(null(), null_mut(), null_mut()), MSTFL_STATUS_NULL_POINTER);
    }
}

fn create_err<T: Abi>(law: &LawG<T>, n: usize, cfg: &MstflConfig<T>, nom: &MstflNominal<T>) -> (MstflStatus, MstflGainError) {
    let mut st = storage();
    let mut ctl: *mut T::Ctl = null_mut();
    let mut err = MstflGainError { parameter: -5, joint: -5, reason: [0; MSTFL_TEXT_LEN] };
    let s = T::create(law, st.0.as_mut_ptr().cast(), MSTFL_CONTROLLER_F64_SIZE, n, cfg, nom, &mut ctl, &mut err);
    if s != MSTFL_STATUS_OK {
        assert!(ctl.is_null());
    }
    (s, err)
}

#[test]
fn invalid_parameters_are_named() {
    fn run<T: Abi>() {
        let cfg = c_config::<T>();
        let nom = nominal_constant::<T>();
        let LawG::Mstfltdc(mut g) = c_gains::<T>(MSTFL_LAW_MSTFLTDC) else { unreachable!() };
        g.lambda1[2] = T::of(f64::NAN);
        let (s, e) = create_err(&LawG::Mstfltdc(g), 7, &cfg, &nom);
        assert_eq!((s, e.parameter, e.joint), (MSTFL_STATUS_INVALID_PARAMETER, MSTFL_PARAM_LAMBDA1, 2));
        assert_eq!(cstr(mstfl_parameter_name(e.parameter)), "lambda1");
        assert_eq!(reason(&e), "must be finite and > 0");
        assert!(cstr(mstfl_status_str(s)).contains("invalid parameter"));
        // A NaN beyond the joint count is ignored.
        let LawG::Mstfltdc(mut g) = c_gains::<T>(MSTFL_LAW_MSTFLTDC) else { unreachable!() };
        g.delta[7] = T::of(f64::NAN);
        assert_eq!(create_err(&LawG::Mstfltdc(g), 7, &cfg, &nom).0, MSTFL_STATUS_OK);
        let mut pid = pid_gains::<T>();
        pid.ki[0] = T::of(-1.0);
        let (_, e) = create_err(&LawG::Pid(pid), 3, &cfg, &nom);
        assert_eq!((e.parameter, e.joint), (MSTFL_PARAM_KI, 0));
        let mut bad_nom = nom;
        bad_nom.m_bar[4] = T::of(f64::INFINITY);
        let (_, e) = create_err(&c_gains::<T>(MSTFL_LAW_TDC), 7, &cfg, &bad_nom);
        assert_eq!((e.parameter, e.joint), (MSTFL_PARAM_M_BAR, 4));
        let mut c2 = cfg;
        c2.limits.tau_max[1] = T::of(f64::NAN);
        let (_, e) = create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &c2, &nom);
        assert_eq!((e.parameter, e.joint), (MSTFL_PARAM_TAU_MAX, 1));
        let mut c2 = cfg;
        c2.safe_torque = 7;
        let (s, e) = create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &c2, &nom);
        assert_eq!((s, e.parameter, e.joint), (MSTFL_STATUS_INVALID_PARAMETER, MSTFL_PARAM_SAFE_TORQUE, -1));
        let mut c2 = cfg;
        c2.tde_velocity = 2;
        assert_eq!(create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &c2, &nom).1.parameter, MSTFL_PARAM_TDE_VELOCITY);
        let mut c2 = cfg;
        c2.supervision.max_consecutive_events = 70_000;
        assert_eq!(create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &c2, &nom).1.parameter, MSTFL_PARAM_SUPERVISION_MAX_CONSECUTIVE_EVENTS);
        let mut c2 = cfg;
        c2.supervision.period_s = T::of(f64::NAN);
        assert_eq!(create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &c2, &nom).1.parameter, MSTFL_PARAM_SUPERVISION_PERIOD_S);
        let mut c2 = cfg;
        c2.actuation_delay_samples = 9;
        assert_eq!(create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &c2, &nom).1.parameter, MSTFL_PARAM_ACTUATION_DELAY_SAMPLES);
        let mut n2 = nom;
        n2.kind = 9;
        assert_eq!(create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &cfg, &n2).1.parameter, MSTFL_PARAM_NOMINAL_KIND);
        n2.kind = MSTFL_NOMINAL_SREX_RNEA;
        let (s, e) = create_err(&c_gains::<T>(MSTFL_LAW_CTC), 6, &cfg, &n2);
        assert_eq!((s, e.parameter), (MSTFL_STATUS_UNSUPPORTED, MSTFL_PARAM_NOMINAL_KIND));
        assert_eq!(create_err(&c_gains::<T>(MSTFL_LAW_CTC), 7, &cfg, &n2).0, MSTFL_STATUS_OK);
        // err may be NULL.
        let mut st = storage();
        let mut ctl: *mut T::Ctl = null_mut();
        let s = T::create(&LawG::Mstfltdc(g), st.0.as_mut_ptr().cast(), MSTFL_CONTROLLER_F64_SIZE, 7, &cfg, &bad_nom, &mut ctl, null_mut());
        assert_eq!(s, MSTFL_STATUS_INVALID_PARAMETER);
    }
    run::<f64>();
    run::<f32>();
}

/// Every parameter name the core's validators use (read from its sources) has a code.
#[test]
fn every_core_parameter_name_has_a_code() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../mstfl-core/src");
    let names: Vec<String> = (0..MSTFL_PARAM_COUNT).map(|i| cstr(mstfl_parameter_name(i))).collect();
    let mut seen = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        for pat in ["parameter: \"", "check_each(&", "err(\""] {
            for (at, _) in text.match_indices(pat) {
                let rest = &text[at + pat.len()..];
                let rest = if pat == "check_each(&" { rest.split_once(", \"").map_or("", |x| x.1) } else { rest };
                let Some((name, _)) = rest.split_once('"') else { continue };
                if name.is_empty() || name.contains(' ') {
                    continue;
                }
                seen += 1;
                assert!(names.iter().any(|n| n == name), "core parameter {name:?} has no MSTFL_PARAM_* code");
            }
        }
    }
    assert!(seen > 30, "found only {seen} parameter names in the core sources");
    assert_eq!(cstr(mstfl_parameter_name(-1)), "unknown");
    assert_eq!(cstr(mstfl_parameter_name(MSTFL_PARAM_COUNT)), "unknown");
}

#[test]
fn names_and_codes() {
    use mstfl_core::{FaultKind, Signal};
    let signals = [Signal::Position, Signal::Velocity, Signal::DesiredPosition, Signal::DesiredVelocity, Signal::DesiredAcceleration, Signal::Dt, Signal::Nominal, Signal::TrackingError];
    for (code, s) in signals.iter().enumerate() {
        assert_eq!(cstr(mstfl_signal_str(code as u32)), format!("{s:?}"));
    }
    let kinds = [FaultKind::NonFinite, FaultKind::OutOfRange, FaultKind::Jump, FaultKind::Stale, FaultKind::Early, FaultKind::Late, FaultKind::Latched];
    for (code, k) in kinds.iter().enumerate() {
        assert_eq!(cstr(mstfl_fault_kind_str(code as u32)), format!("{k:?}"));
    }
    assert_eq!(cstr(mstfl_signal_str(8)), "unknown");
    for (i, n) in Output::<f64, 1>::TERM_NAMES.iter().enumerate() {
        assert_eq!(cstr(mstfl_term_name(i)), *n);
    }
    assert!(mstfl_term_name(MSTFL_TERM_COUNT).is_null());
    for (code, name) in ["MSTFLTDC", "STSMC", "TDC", "CTC", "PID"].iter().enumerate() {
        assert_eq!(cstr(mstfl_law_name(code as u32)), *name);
    }
    assert!(mstfl_law_name(5).is_null());
    for s in -12..4 {
        assert!(!cstr(mstfl_status_str(s)).is_empty());
    }
    assert_eq!(mstfl_abi_version(), MSTFL_ABI_VERSION);
}

#[test]
fn defaults_are_the_cores() {
    let mut cfg = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f64_config_default(cfg.as_mut_ptr()), MSTFL_STATUS_OK) };
    let cfg: MstflConfig<f64> = unsafe { cfg.assume_init() };
    let core_cfg = Config::<f64, 16>::default();
    assert_eq!(cfg.limits.tau_rate_max[15], core_cfg.limits.tau_rate_max[15]);
    assert_eq!(cfg.limits.q_max[3], core_cfg.limits.q_max[3]);
    assert_eq!(cfg.supervision.period_s, 1.25e-3);
    assert_eq!(cfg.supervision.max_consecutive_events, 20);
    assert_eq!(cfg.safe_torque, MSTFL_SAFE_TORQUE_ZERO);
    let mut lo = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f32_config_law_only(lo.as_mut_ptr()), MSTFL_STATUS_OK) };
    let lo: MstflConfig<f32> = unsafe { lo.assume_init() };
    assert!(lo.limits.tau_rate_max[0].is_infinite());
    let mut g = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f64_pd_gains_default(g.as_mut_ptr()), MSTFL_STATUS_OK) };
    let g: MstflPdGains<f64> = unsafe { g.assume_init() };
    assert_eq!((g.kp[0], g.kd[15]), (100.0, 20.0));
    let mut g = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f32_stsmc_gains_paper(g.as_mut_ptr()), MSTFL_STATUS_OK) };
    let g: MstflStsmcGains<f32> = unsafe { g.assume_init() };
    assert_eq!((g.rho[0], g.lambda1[1], g.lambda2[2]), (3.2, 10.0, 2.0));
}

#[test]
fn gain_report_is_check_gains() {
    let mut input = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f64_gain_check_input_paper(input.as_mut_ptr()), MSTFL_STATUS_OK) };
    let mut input: MstflGainCheckInput<f64> = unsafe { input.assume_init() };
    input.has_perturbation = 1;
    input.delta1 = 0.5;
    input.delta2 = 1.0;
    input.has_tde = 1;
    input.tde = MstflTdeCheckInput { mu_min: 0.6, mu_max: 1.1, scale: 1.0, margin: 0.05, delay_samples: 1, compensated_delay_samples: 1, velocity: 0, paired_velocity: 0, filter_gain: 1.0 };
    let mut report = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f64_check_gains(&input, report.as_mut_ptr(), null_mut()), MSTFL_STATUS_OK) };
    let r: MstflGainReport<f64> = unsafe { report.assume_init() };
    let mut core_in = GainCheckInput::<f64>::paper();
    core_in.perturbation = Some(mstfl_core::check::PerturbationBound { delta1: 0.5, delta2: 1.0 });
    core_in.tde = Some(mstfl_core::TdeCheckInput { mu_min: 0.6, mu_max: 1.1, scale: 1.0, margin: 0.05, tde_loop: mstfl_core::TdeLoop::new(1, true) });
    let want = check_gains(&core_in).unwrap();
    assert_eq!(r.all_hold, want.all_hold());
    assert_eq!(r.near.c1.margin.to_bits(), want.near.c1.margin.to_bits());
    assert_eq!(r.near.c2.rhs.to_bits(), want.near.c2.rhs.to_bits());
    assert_eq!(unsafe { CStr::from_ptr(r.near.c1.name.as_ptr()) }.to_str().unwrap(), want.near.c1.name);
    assert_eq!(r.near.time_bound.to_bits(), want.near.time_bound.unwrap().to_bits());
    assert_eq!(r.near.eig_d[0].to_bits(), want.near.eig_d[0].to_bits());
    assert_eq!(r.near.d[0][1].to_bits(), want.near.d[(0, 1)].to_bits());
    assert!(r.has_far && r.has_robust_near && r.has_robust_far && r.has_tde);
    assert_eq!(r.far.lambda1.to_bits(), want.far.unwrap().lambda1.to_bits());
    let rf = want.robust_far.unwrap();
    assert_eq!(r.robust_far[1].rhs.to_bits(), rf[1].rhs.to_bits());
    assert_eq!(unsafe { CStr::from_ptr(r.robust_far[1].name.as_ptr()) }.to_str().unwrap(), rf[1].name);
    let t = want.tde.unwrap();
    assert_eq!(r.tde.worst_radius.to_bits(), t.worst_radius.to_bits());
    assert_eq!(r.tde.condition.holds, t.condition.holds);
    assert_eq!(r.tde.has_recommended, t.recommended.is_some());
    // A NaN gain names its field.
    input.lambda1 = f64::NAN;
    let mut err = MstflGainError { parameter: 0, joint: 0, reason: [0; MSTFL_TEXT_LEN] };
    let mut report = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f64_check_gains(&input, report.as_mut_ptr(), &mut err), MSTFL_STATUS_INVALID_PARAMETER) };
    assert_eq!((err.parameter, err.joint), (MSTFL_PARAM_LAMBDA1, -1));
    input.lambda1 = 10.0;
    input.tde.velocity = 5;
    unsafe { assert_eq!(mstfl_f64_check_gains(&input, report.as_mut_ptr(), &mut err), MSTFL_STATUS_INVALID_PARAMETER) };
    assert_eq!(err.parameter, MSTFL_PARAM_VELOCITY);
    // f32 too.
    let mut i32_ = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f32_gain_check_input_paper(i32_.as_mut_ptr()), MSTFL_STATUS_OK) };
    let i32_: MstflGainCheckInput<f32> = unsafe { i32_.assume_init() };
    let mut r32 = core::mem::MaybeUninit::uninit();
    unsafe { assert_eq!(mstfl_f32_check_gains(&i32_, r32.as_mut_ptr(), null_mut()), MSTFL_STATUS_OK) };
    let r32: MstflGainReport<f32> = unsafe { r32.assume_init() };
    assert_eq!(r32.all_hold, check_gains(&GainCheckInput::<f32>::paper()).unwrap().all_hold());
}

#[test]
fn declared_storage_holds_the_real_type() {
    let (s32, a32) = real_size::<f32>();
    let (s64, a64) = real_size::<f64>();
    println!("controller storage on this target: f32 {s32} B (align {a32}), f64 {s64} B (align {a64})");
    assert!(s32 <= MSTFL_CONTROLLER_F32_SIZE && a32 <= MSTFL_CONTROLLER_F32_ALIGN);
    assert!(s64 <= MSTFL_CONTROLLER_F64_SIZE && a64 <= MSTFL_CONTROLLER_F64_ALIGN);
}
