//! The `double` entry points (`mstfl_f64_*`). Every function checks every pointer for NULL and
//! alignment and every length before use and returns a status instead of panicking; see the
//! README for the memory model and the thread-safety rules.

use crate::check::{check, MstflGainCheckInput, MstflGainReport};
use crate::config::{default_pd, fill, paper_mstfltdc, paper_stsmc, MstflConfig, MstflMstfltdcGains, MstflNominal, MstflPdGains, MstflPidGains, MstflStsmcGains};
use crate::controller::{create, destroy, info, latched, reset, step, LawGains, MstflControllerF64, MstflOutput};
use crate::status::{MstflFault, MstflGainError, MstflStatus, MSTFL_STATUS_NULL_POINTER, MSTFL_STATUS_PANIC};
use crate::{guard, MSTFL_MAX_JOINTS};
use core::ffi::c_void;
use mstfl_core::Config;

/// MSTFLTDC gains in `double`.
pub type MstflMstfltdcGainsF64 = MstflMstfltdcGains<f64>;
/// STSMC gains in `double`.
pub type MstflStsmcGainsF64 = MstflStsmcGains<f64>;
/// TDC/CTC gains in `double`.
pub type MstflPdGainsF64 = MstflPdGains<f64>;
/// PID gains in `double`.
pub type MstflPidGainsF64 = MstflPidGains<f64>;
/// Controller configuration in `double`.
pub type MstflConfigF64 = MstflConfig<f64>;
/// Nominal model in `double`.
pub type MstflNominalF64 = MstflNominal<f64>;
/// Per-term output in `double`.
pub type MstflOutputF64 = MstflOutput<f64>;
/// Gain-check input in `double`.
pub type MstflGainCheckInputF64 = MstflGainCheckInput<f64>;
/// Gain-check report in `double`.
pub type MstflGainReportF64 = MstflGainReport<f64>;

/// Creates an MSTFLTDC controller (modified super-twisting + reaching law + feedback
/// linearisation + time-delay estimation; paper eqs. 11, 15–17) with `n_joints` joints in
/// `storage`, and sets `*out` to it (the same address).
///
/// `storage`: at least `MSTFL_CONTROLLER_F64_SIZE` bytes (`storage_size`), aligned to
/// `MSTFL_CONTROLLER_F64_ALIGN`, owned by the caller for the controller's life; its previous
/// content is ignored. `gains`, `config`, `nominal`: read during the call only. `err`
/// (optional, may be NULL): filled with `MSTFL_STATUS_INVALID_PARAMETER` or
/// `MSTFL_STATUS_UNSUPPORTED`.
///
/// Returns `MSTFL_STATUS_OK`, or a negative status (nothing created, `*out` unchanged).
///
/// # Safety
/// Every non-NULL pointer points at a valid object of its type (`storage` at `storage_size`
/// writable bytes).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_create_mstfltdc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflMstfltdcGainsF64,
    config: *const MstflConfigF64,
    nominal: *const MstflNominalF64,
    out: *mut *mut MstflControllerF64,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: non-null, aligned, valid by contract; forwarded contract for the rest.
        unsafe { create(storage, storage_size, n_joints, LawGains::Mstfltdc(&*gains), config, nominal, out, err) }
    })
}

/// Creates an STSMC controller (conventional super-twisting, no TDE); otherwise as
/// `mstfl_f64_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f64_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_create_stsmc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflStsmcGainsF64,
    config: *const MstflConfigF64,
    nominal: *const MstflNominalF64,
    out: *mut *mut MstflControllerF64,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f64_create_mstfltdc.
        unsafe { create(storage, storage_size, n_joints, LawGains::Stsmc(&*gains), config, nominal, out, err) }
    })
}

/// Creates a TDC controller (time-delay control with a PD outer loop); otherwise as
/// `mstfl_f64_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f64_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_create_tdc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflPdGainsF64,
    config: *const MstflConfigF64,
    nominal: *const MstflNominalF64,
    out: *mut *mut MstflControllerF64,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f64_create_mstfltdc.
        unsafe { create(storage, storage_size, n_joints, LawGains::Tdc(&*gains), config, nominal, out, err) }
    })
}

/// Creates a CTC controller (computed torque with the nominal model and a PD outer loop);
/// otherwise as `mstfl_f64_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f64_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_create_ctc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflPdGainsF64,
    config: *const MstflConfigF64,
    nominal: *const MstflNominalF64,
    out: *mut *mut MstflControllerF64,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f64_create_mstfltdc.
        unsafe { create(storage, storage_size, n_joints, LawGains::Ctc(&*gains), config, nominal, out, err) }
    })
}

/// Creates a PID controller (independent-joint PID with gravity feed-forward from the
/// nominal); otherwise as `mstfl_f64_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f64_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_create_pid(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflPidGainsF64,
    config: *const MstflConfigF64,
    nominal: *const MstflNominalF64,
    out: *mut *mut MstflControllerF64,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f64_create_mstfltdc.
        unsafe { create(storage, storage_size, n_joints, LawGains::Pid(&*gains), config, nominal, out, err) }
    })
}

/// One control step at period `dt` (s): reads the measurement `q` (rad), `qd` (rad/s) and the
/// reference `q_d` (rad), `qd_d` (rad/s), `qdd_d` (rad/s²), each `n` values, and writes `n`
/// torques (N·m) to `tau`. Never allocates; every torque written is finite.
///
/// `fault` (optional): the event or fault of this step (`MstflFault`, with
/// `MSTFL_STATUS_EVENT`/`MSTFL_STATUS_FAULT`; signal and kind `UINT32_MAX`, joint −1 with
/// `MSTFL_STATUS_OK`). `terms` (optional): the per-term breakdown.
///
/// Returns `MSTFL_STATUS_OK`, `MSTFL_STATUS_EVENT` (torque written, event in `fault`),
/// `MSTFL_STATUS_FAULT` (the safe torque written, fault latched until
/// `mstfl_f64_reset`), or a negative status (an argument was refused; nothing was
/// written: apply your own safe output). `n` must equal the joint count; the input arrays
/// may overlap each other and `tau`.
///
/// # Safety
/// `ctl` is NULL or the storage of a controller created by an `mstfl_f64_create_*` function,
/// not used concurrently by another thread; every non-NULL array holds `n` values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_step(
    ctl: *mut MstflControllerF64,
    n: usize,
    q: *const f64,
    qd: *const f64,
    q_d: *const f64,
    qd_d: *const f64,
    qdd_d: *const f64,
    dt: f64,
    tau: *mut f64,
    fault: *mut MstflFault,
    terms: *mut MstflOutputF64,
) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { step(ctl, n, q, qd, q_d, qd_d, qdd_d, dt, tau, fault, terms) })
}

/// Clears all state: the TDE history, the law's integrals, the rate-limit memory (the next
/// torque ramps from zero) and the fault latch.
///
/// # Safety
/// As `mstfl_f64_step` for `ctl`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_reset(ctl: *mut MstflControllerF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { reset(ctl) })
}

/// The latched fault: returns `MSTFL_STATUS_FAULT` and fills `fault` (optional) when one is
/// latched, `MSTFL_STATUS_OK` when none is.
///
/// # Safety
/// As `mstfl_f64_step` for `ctl`; `fault` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_fault(ctl: *mut MstflControllerF64, fault: *mut MstflFault) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { latched(ctl, fault) })
}

/// Ends a controller's life. The storage can then be reused or freed by the caller; later
/// calls with this handle return `MSTFL_STATUS_NOT_A_CONTROLLER`. (A controller owns no
/// resources: this only clears its tag.)
///
/// # Safety
/// As `mstfl_f64_step` for `ctl`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_destroy(ctl: *mut MstflControllerF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { destroy(ctl) })
}

/// The controller's joint count, or 0 if `ctl` is not a live `double` controller.
///
/// # Safety
/// `ctl` is NULL or points at `MSTFL_CONTROLLER_F64_SIZE` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_joint_count(ctl: *const MstflControllerF64) -> usize {
    // SAFETY: forwarded contract.
    guard(0, || unsafe { info(ctl) }.map_or(0, |(n, _, _)| n as usize))
}

/// The controller's law (`MSTFL_LAW_*`), or −1 if `ctl` is not a live `double` controller.
///
/// # Safety
/// As `mstfl_f64_joint_count`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_law(ctl: *const MstflControllerF64) -> i32 {
    // SAFETY: forwarded contract.
    guard(-1, || unsafe { info(ctl) }.map_or(-1, |(_, law, _)| law as i32))
}

/// The controller's nominal kind (`MSTFL_NOMINAL_*`), or −1 if `ctl` is not a live
/// `double` controller.
///
/// # Safety
/// As `mstfl_f64_joint_count`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_nominal_kind(ctl: *const MstflControllerF64) -> i32 {
    // SAFETY: forwarded contract.
    guard(-1, || unsafe { info(ctl) }.map_or(-1, |(_, _, kind)| kind as i32))
}

/// Fills `out` with mstfl-core's default configuration (`Config::default()`) on all
/// `MSTFL_MAX_JOINTS` joints: no torque saturation (+∞), rate limit 1000 N·m/s, integral
/// clamp 100, positions within ±4π rad, |q̇| ≤ 100 rad/s, |q̈_d| ≤ 10⁴ rad/s², `dt ≤ 1` s, no
/// ĥ filter, no actuation delay, sampled velocity, zero safe torque, supervision for a
/// 1.25 ms loop (window [0.5, 2], jump margin 0.01 rad, stale 1e-3 rad/s, no following-error
/// limit, 20 events).
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_config_default(out: *mut MstflConfigF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, || MstflConfig::from_core(&Config::<f64, MSTFL_MAX_JOINTS>::default())) })
}

/// Fills `out` with mstfl-core's `Config::law_only()`: the law as published, for studying it,
/// never for a robot (the defaults without the torque-rate limit and without the supervision
/// over time).
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_config_law_only(out: *mut MstflConfigF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, || MstflConfig::from_core(&Config::<f64, MSTFL_MAX_JOINTS>::law_only())) })
}

/// Fills `out` with the paper's Table 1 MSTFLTDC gains on every joint: ρ = 3.2, λ₁ = 10,
/// λ₂ = 2, δ = 0.5, α = 0.5, p = 15.
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_mstfltdc_gains_paper(out: *mut MstflMstfltdcGainsF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, paper_mstfltdc::<f64>) })
}

/// Fills `out` with mstfl-core's `StsmcGains::paper()` on every joint: ρ = 3.2, λ₁ = 10, λ₂ = 2.
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_stsmc_gains_paper(out: *mut MstflStsmcGainsF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, paper_stsmc::<f64>) })
}

/// Fills `out` with mstfl-core's default PD gains on every joint: `K_p = 100` 1/s²,
/// `K_d = 20` 1/s (critically damped at ω = 10 rad/s).
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_pd_gains_default(out: *mut MstflPdGainsF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, default_pd::<f64>) })
}

/// Fills `out` with mstfl-core's `GainCheckInput::paper()`: λ₁ = 10, λ₂ = 2, t_s = 1.25 ms,
/// σ = 1, δ = 0.5, s₀ = 1, w₀ = 0, no perturbation bound, no TDE condition.
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_gain_check_input_paper(out: *mut MstflGainCheckInputF64) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, MstflGainCheckInput::<f64>::paper) })
}

/// Runs mstfl-core's gain checker (`check_gains`) on `input` and writes the report to `out`.
/// Returns `MSTFL_STATUS_OK` (the report says whether every condition holds: `all_hold`) or
/// `MSTFL_STATUS_INVALID_PARAMETER` with `err` (optional) naming the bad input field.
///
/// # Safety
/// `input` is NULL or valid; `out`, `err` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f64_check_gains(input: *const MstflGainCheckInputF64, out: *mut MstflGainReportF64, err: *mut MstflGainError) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { check(input, out, err) })
}
