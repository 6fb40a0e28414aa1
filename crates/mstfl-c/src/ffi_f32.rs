//! The `float` entry points (`mstfl_f32_*`). Every function checks every pointer for NULL and
//! alignment and every length before use and returns a status instead of panicking; see the
//! README for the memory model and the thread-safety rules.

use crate::check::{check, MstflGainCheckInput, MstflGainReport};
use crate::config::{default_pd, fill, paper_mstfltdc, paper_stsmc, MstflConfig, MstflMstfltdcGains, MstflNominal, MstflPdGains, MstflPidGains, MstflStsmcGains};
use crate::controller::{create, destroy, info, latched, reset, step, LawGains, MstflControllerF32, MstflOutput};
use crate::status::{MstflFault, MstflGainError, MstflStatus, MSTFL_STATUS_NULL_POINTER, MSTFL_STATUS_PANIC};
use crate::{guard, MSTFL_MAX_JOINTS};
use core::ffi::c_void;
use mstfl_core::Config;

/// MSTFLTDC gains in `float`.
pub type MstflMstfltdcGainsF32 = MstflMstfltdcGains<f32>;
/// STSMC gains in `float`.
pub type MstflStsmcGainsF32 = MstflStsmcGains<f32>;
/// TDC/CTC gains in `float`.
pub type MstflPdGainsF32 = MstflPdGains<f32>;
/// PID gains in `float`.
pub type MstflPidGainsF32 = MstflPidGains<f32>;
/// Controller configuration in `float`.
pub type MstflConfigF32 = MstflConfig<f32>;
/// Nominal model in `float`.
pub type MstflNominalF32 = MstflNominal<f32>;
/// Per-term output in `float`.
pub type MstflOutputF32 = MstflOutput<f32>;
/// Gain-check input in `float`.
pub type MstflGainCheckInputF32 = MstflGainCheckInput<f32>;
/// Gain-check report in `float`.
pub type MstflGainReportF32 = MstflGainReport<f32>;

/// Creates an MSTFLTDC controller (modified super-twisting + reaching law + feedback
/// linearisation + time-delay estimation; paper eqs. 11, 15–17) with `n_joints` joints in
/// `storage`, and sets `*out` to it (the same address).
///
/// `storage`: at least `MSTFL_CONTROLLER_F32_SIZE` bytes (`storage_size`), aligned to
/// `MSTFL_CONTROLLER_F32_ALIGN`, owned by the caller for the controller's life; its previous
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
pub unsafe extern "C" fn mstfl_f32_create_mstfltdc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflMstfltdcGainsF32,
    config: *const MstflConfigF32,
    nominal: *const MstflNominalF32,
    out: *mut *mut MstflControllerF32,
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
/// `mstfl_f32_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f32_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_create_stsmc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflStsmcGainsF32,
    config: *const MstflConfigF32,
    nominal: *const MstflNominalF32,
    out: *mut *mut MstflControllerF32,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f32_create_mstfltdc.
        unsafe { create(storage, storage_size, n_joints, LawGains::Stsmc(&*gains), config, nominal, out, err) }
    })
}

/// Creates a TDC controller (time-delay control with a PD outer loop); otherwise as
/// `mstfl_f32_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f32_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_create_tdc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflPdGainsF32,
    config: *const MstflConfigF32,
    nominal: *const MstflNominalF32,
    out: *mut *mut MstflControllerF32,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f32_create_mstfltdc.
        unsafe { create(storage, storage_size, n_joints, LawGains::Tdc(&*gains), config, nominal, out, err) }
    })
}

/// Creates a CTC controller (computed torque with the nominal model and a PD outer loop);
/// otherwise as `mstfl_f32_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f32_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_create_ctc(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflPdGainsF32,
    config: *const MstflConfigF32,
    nominal: *const MstflNominalF32,
    out: *mut *mut MstflControllerF32,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f32_create_mstfltdc.
        unsafe { create(storage, storage_size, n_joints, LawGains::Ctc(&*gains), config, nominal, out, err) }
    })
}

/// Creates a PID controller (independent-joint PID with gravity feed-forward from the
/// nominal); otherwise as `mstfl_f32_create_mstfltdc`.
///
/// # Safety
/// As `mstfl_f32_create_mstfltdc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_create_pid(
    storage: *mut c_void,
    storage_size: usize,
    n_joints: usize,
    gains: *const MstflPidGainsF32,
    config: *const MstflConfigF32,
    nominal: *const MstflNominalF32,
    out: *mut *mut MstflControllerF32,
    err: *mut MstflGainError,
) -> MstflStatus {
    guard(MSTFL_STATUS_PANIC, || {
        if gains.is_null() {
            return MSTFL_STATUS_NULL_POINTER;
        }
        if !gains.is_aligned() {
            return crate::MSTFL_STATUS_MISALIGNED;
        }
        // SAFETY: as in mstfl_f32_create_mstfltdc.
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
/// `mstfl_f32_reset`), or a negative status (an argument was refused; nothing was
/// written: apply your own safe output). `n` must equal the joint count; the input arrays
/// may overlap each other and `tau`.
///
/// # Safety
/// `ctl` is NULL or the storage of a controller created by an `mstfl_f32_create_*` function,
/// not used concurrently by another thread; every non-NULL array holds `n` values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_step(
    ctl: *mut MstflControllerF32,
    n: usize,
    q: *const f32,
    qd: *const f32,
    q_d: *const f32,
    qd_d: *const f32,
    qdd_d: *const f32,
    dt: f32,
    tau: *mut f32,
    fault: *mut MstflFault,
    terms: *mut MstflOutputF32,
) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { step(ctl, n, q, qd, q_d, qd_d, qdd_d, dt, tau, fault, terms) })
}

/// Clears all state: the TDE history, the law's integrals, the rate-limit memory (the next
/// torque ramps from zero) and the fault latch.
///
/// # Safety
/// As `mstfl_f32_step` for `ctl`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_reset(ctl: *mut MstflControllerF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { reset(ctl) })
}

/// The latched fault: returns `MSTFL_STATUS_FAULT` and fills `fault` (optional) when one is
/// latched, `MSTFL_STATUS_OK` when none is.
///
/// # Safety
/// As `mstfl_f32_step` for `ctl`; `fault` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_fault(ctl: *mut MstflControllerF32, fault: *mut MstflFault) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { latched(ctl, fault) })
}

/// Ends a controller's life. The storage can then be reused or freed by the caller; later
/// calls with this handle return `MSTFL_STATUS_NOT_A_CONTROLLER`. (A controller owns no
/// resources: this only clears its tag.)
///
/// # Safety
/// As `mstfl_f32_step` for `ctl`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_destroy(ctl: *mut MstflControllerF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { destroy(ctl) })
}

/// The controller's joint count, or 0 if `ctl` is not a live `float` controller.
///
/// # Safety
/// `ctl` is NULL or points at `MSTFL_CONTROLLER_F32_SIZE` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_joint_count(ctl: *const MstflControllerF32) -> usize {
    // SAFETY: forwarded contract.
    guard(0, || unsafe { info(ctl) }.map_or(0, |(n, _, _)| n as usize))
}

/// The controller's law (`MSTFL_LAW_*`), or −1 if `ctl` is not a live `float` controller.
///
/// # Safety
/// As `mstfl_f32_joint_count`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_law(ctl: *const MstflControllerF32) -> i32 {
    // SAFETY: forwarded contract.
    guard(-1, || unsafe { info(ctl) }.map_or(-1, |(_, law, _)| law as i32))
}

/// The controller's nominal kind (`MSTFL_NOMINAL_*`), or −1 if `ctl` is not a live
/// `float` controller.
///
/// # Safety
/// As `mstfl_f32_joint_count`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_nominal_kind(ctl: *const MstflControllerF32) -> i32 {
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
pub unsafe extern "C" fn mstfl_f32_config_default(out: *mut MstflConfigF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, || MstflConfig::from_core(&Config::<f32, MSTFL_MAX_JOINTS>::default())) })
}

/// Fills `out` with mstfl-core's `Config::law_only()`: the law as published, for studying it,
/// never for a robot (the defaults without the torque-rate limit and without the supervision
/// over time).
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_config_law_only(out: *mut MstflConfigF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, || MstflConfig::from_core(&Config::<f32, MSTFL_MAX_JOINTS>::law_only())) })
}

/// Fills `out` with the paper's Table 1 MSTFLTDC gains on every joint: ρ = 3.2, λ₁ = 10,
/// λ₂ = 2, δ = 0.5, α = 0.5, p = 15.
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_mstfltdc_gains_paper(out: *mut MstflMstfltdcGainsF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, paper_mstfltdc::<f32>) })
}

/// Fills `out` with mstfl-core's `StsmcGains::paper()` on every joint: ρ = 3.2, λ₁ = 10, λ₂ = 2.
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_stsmc_gains_paper(out: *mut MstflStsmcGainsF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, paper_stsmc::<f32>) })
}

/// Fills `out` with mstfl-core's default PD gains on every joint: `K_p = 100` 1/s²,
/// `K_d = 20` 1/s (critically damped at ω = 10 rad/s).
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_pd_gains_default(out: *mut MstflPdGainsF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, default_pd::<f32>) })
}

/// Fills `out` with mstfl-core's `GainCheckInput::paper()`: λ₁ = 10, λ₂ = 2, t_s = 1.25 ms,
/// σ = 1, δ = 0.5, s₀ = 1, w₀ = 0, no perturbation bound, no TDE condition.
///
/// # Safety
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_gain_check_input_paper(out: *mut MstflGainCheckInputF32) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { fill(out, MstflGainCheckInput::<f32>::paper) })
}

/// Runs mstfl-core's gain checker (`check_gains`) on `input` and writes the report to `out`.
/// Returns `MSTFL_STATUS_OK` (the report says whether every condition holds: `all_hold`) or
/// `MSTFL_STATUS_INVALID_PARAMETER` with `err` (optional) naming the bad input field.
///
/// # Safety
/// `input` is NULL or valid; `out`, `err` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mstfl_f32_check_gains(input: *const MstflGainCheckInputF32, out: *mut MstflGainReportF32, err: *mut MstflGainError) -> MstflStatus {
    // SAFETY: forwarded contract.
    guard(MSTFL_STATUS_PANIC, || unsafe { check(input, out, err) })
}
