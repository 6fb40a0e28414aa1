//! Status codes, fault records and configuration errors: the C mirror of mstfl-core's
//! [`mstfl_core::Fault`] (`Signal`, `FaultKind`) and [`mstfl_core::GainError`].

use crate::params::{MSTFL_PARAM_UNKNOWN, MstflParameter, PARAMETER_NAMES};
use core::ffi::{CStr, c_char};
use mstfl_core::{Fault, FaultKind, GainError, Signal};

/// What a call returned: `MSTFL_STATUS_OK` (0), a positive code for a step that ran but has
/// something to report, a negative code for a call that was refused (bad argument) and did
/// nothing. `mstfl_status_str` names each.
pub type MstflStatus = i32;

/// Success. For a step: the torque is the law's (saturated, rate-limited) output.
pub const MSTFL_STATUS_OK: MstflStatus = 0;
/// A step that ran and reported a supervision event (early, late, jump or stale sample) in the
/// fault record: for `EARLY`, `JUMP`, `STALE` the sample was rejected and the torque is the
/// previous one held; for `LATE` the sample was used with the true elapsed time. Not latched.
pub const MSTFL_STATUS_EVENT: MstflStatus = 1;
/// A step that was rejected: the fault is latched and named in the fault record, and the
/// torque written is the safe torque (`MstflConfig::safe_torque`). Every later step returns
/// this status with kind `MSTFL_FAULT_KIND_LATCHED` and the same safe torque until reset.
pub const MSTFL_STATUS_FAULT: MstflStatus = 2;
/// A required pointer argument was NULL. Nothing was written.
pub const MSTFL_STATUS_NULL_POINTER: MstflStatus = -1;
/// A pointer argument was not aligned for its type (the controller storage: to
/// `MSTFL_CONTROLLER_F32_ALIGN` / `MSTFL_CONTROLLER_F64_ALIGN`). Nothing was written.
pub const MSTFL_STATUS_MISALIGNED: MstflStatus = -2;
/// The storage passed to a `create` function is smaller than `MSTFL_CONTROLLER_F32_SIZE` /
/// `MSTFL_CONTROLLER_F64_SIZE`. Nothing was written.
pub const MSTFL_STATUS_STORAGE_TOO_SMALL: MstflStatus = -3;
/// An array length does not match the controller's joint count. Nothing was written.
pub const MSTFL_STATUS_BAD_LENGTH: MstflStatus = -4;
/// A joint count outside `1..=MSTFL_MAX_JOINTS`. Nothing was written.
pub const MSTFL_STATUS_BAD_JOINT_COUNT: MstflStatus = -5;
/// A gain, limit or option was rejected; the `MstflGainError` names the parameter and the
/// joint. Nothing else was written.
pub const MSTFL_STATUS_INVALID_PARAMETER: MstflStatus = -6;
/// The request is valid C but not supported by this build or this joint count (the SREx RNEA
/// nominal needs 7 joints and a library built with the `rnea` feature). Nothing was written.
pub const MSTFL_STATUS_UNSUPPORTED: MstflStatus = -7;
/// The handle does not point at a live controller of this scalar type (never created,
/// destroyed, overwritten, or an f32 controller passed to an f64 function). Nothing was written.
pub const MSTFL_STATUS_NOT_A_CONTROLLER: MstflStatus = -8;
/// A Rust panic was caught at the boundary (only in builds with the `std` feature; it is a
/// bug: every panic is meant to be unreachable). The controller may be in any state: reset it.
pub const MSTFL_STATUS_PANIC: MstflStatus = -9;

/// A human-readable name of a status code: a static NUL-terminated string, never NULL
/// (`"unknown status"` for a code that is not listed).
#[unsafe(no_mangle)]
pub extern "C" fn mstfl_status_str(status: MstflStatus) -> *const c_char {
    let s: &CStr = match status {
        MSTFL_STATUS_OK => c"ok",
        MSTFL_STATUS_EVENT => c"event: supervision event reported (sample held or late), not latched",
        MSTFL_STATUS_FAULT => c"fault: input rejected, fault latched, safe torque applied",
        MSTFL_STATUS_NULL_POINTER => c"null pointer argument",
        MSTFL_STATUS_MISALIGNED => c"misaligned pointer argument",
        MSTFL_STATUS_STORAGE_TOO_SMALL => c"controller storage too small",
        MSTFL_STATUS_BAD_LENGTH => c"array length does not match the joint count",
        MSTFL_STATUS_BAD_JOINT_COUNT => c"joint count outside 1..=MSTFL_MAX_JOINTS",
        MSTFL_STATUS_INVALID_PARAMETER => c"invalid parameter (see the MstflGainError)",
        MSTFL_STATUS_UNSUPPORTED => c"unsupported (RNEA nominal needs 7 joints and the rnea feature)",
        MSTFL_STATUS_NOT_A_CONTROLLER => c"not a live controller of this scalar type",
        MSTFL_STATUS_PANIC => c"panic caught at the boundary (a bug)",
        _ => c"unknown status",
    };
    s.as_ptr()
}

/// A [`Signal`] code: which input a fault is about.
pub type MstflSignal = u32;
/// Measured joint position `q`, rad.
pub const MSTFL_SIGNAL_POSITION: MstflSignal = 0;
/// Measured joint velocity `q̇`, rad/s.
pub const MSTFL_SIGNAL_VELOCITY: MstflSignal = 1;
/// Desired joint position `q_d`, rad.
pub const MSTFL_SIGNAL_DESIRED_POSITION: MstflSignal = 2;
/// Desired joint velocity `q̇_d`, rad/s.
pub const MSTFL_SIGNAL_DESIRED_VELOCITY: MstflSignal = 3;
/// Desired joint acceleration `q̈_d`, rad/s².
pub const MSTFL_SIGNAL_DESIRED_ACCELERATION: MstflSignal = 4;
/// The control period `dt`, s.
pub const MSTFL_SIGNAL_DT: MstflSignal = 5;
/// The nominal model returned a non-finite torque or acceleration.
pub const MSTFL_SIGNAL_NOMINAL: MstflSignal = 6;
/// The tracking error `q − q_d`, rad, against the following-error limit.
pub const MSTFL_SIGNAL_TRACKING_ERROR: MstflSignal = 7;

/// A [`FaultKind`] code: why a signal was rejected.
pub type MstflFaultKind = u32;
/// NaN or ±∞.
pub const MSTFL_FAULT_KIND_NON_FINITE: MstflFaultKind = 0;
/// Finite but outside its sanity bound (or the following-error limit).
pub const MSTFL_FAULT_KIND_OUT_OF_RANGE: MstflFaultKind = 1;
/// The position moved further than the velocity limit allows; sample rejected.
pub const MSTFL_FAULT_KIND_JUMP: MstflFaultKind = 2;
/// The frame repeats the previous one bit for bit while moving; sample rejected.
pub const MSTFL_FAULT_KIND_STALE: MstflFaultKind = 3;
/// `dt` below the supervision window; sample rejected.
pub const MSTFL_FAULT_KIND_EARLY: MstflFaultKind = 4;
/// `dt` above the supervision window; sample used with the true elapsed time.
pub const MSTFL_FAULT_KIND_LATE: MstflFaultKind = 5;
/// A fault latched by an earlier step; reset the controller.
pub const MSTFL_FAULT_KIND_LATCHED: MstflFaultKind = 6;

/// A fault or supervision event (mstfl-core's `Fault`): which signal, which joint, what kind.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MstflFault {
    /// The signal, an `MSTFL_SIGNAL_*` code.
    pub signal: MstflSignal,
    /// The joint (0-based) for per-joint signals; `-1` for `dt`.
    pub joint: i32,
    /// What was wrong, an `MSTFL_FAULT_KIND_*` code.
    pub kind: MstflFaultKind,
}

impl MstflFault {
    pub(crate) fn from_core(f: Fault) -> Self {
        let signal = match f.signal {
            Signal::Position => MSTFL_SIGNAL_POSITION,
            Signal::Velocity => MSTFL_SIGNAL_VELOCITY,
            Signal::DesiredPosition => MSTFL_SIGNAL_DESIRED_POSITION,
            Signal::DesiredVelocity => MSTFL_SIGNAL_DESIRED_VELOCITY,
            Signal::DesiredAcceleration => MSTFL_SIGNAL_DESIRED_ACCELERATION,
            Signal::Dt => MSTFL_SIGNAL_DT,
            Signal::Nominal => MSTFL_SIGNAL_NOMINAL,
            Signal::TrackingError => MSTFL_SIGNAL_TRACKING_ERROR,
        };
        let kind = match f.kind {
            FaultKind::NonFinite => MSTFL_FAULT_KIND_NON_FINITE,
            FaultKind::OutOfRange => MSTFL_FAULT_KIND_OUT_OF_RANGE,
            FaultKind::Jump => MSTFL_FAULT_KIND_JUMP,
            FaultKind::Stale => MSTFL_FAULT_KIND_STALE,
            FaultKind::Early => MSTFL_FAULT_KIND_EARLY,
            FaultKind::Late => MSTFL_FAULT_KIND_LATE,
            FaultKind::Latched => MSTFL_FAULT_KIND_LATCHED,
        };
        Self { signal, joint: f.joint.map_or(-1, i32::from), kind }
    }

    /// No fault (what is written with `MSTFL_STATUS_OK`): signal and kind `UINT32_MAX`, joint `-1`.
    pub(crate) const NONE: Self = Self { signal: u32::MAX, joint: -1, kind: u32::MAX };
}

/// The name of a signal code, as the Rust enum spells it (`"Velocity"`, `"Dt"`, ...; the
/// firmware examples print faults with these names): a static NUL-terminated string, never
/// NULL (`"unknown"` for a code that is not listed).
#[unsafe(no_mangle)]
pub extern "C" fn mstfl_signal_str(signal: MstflSignal) -> *const c_char {
    signal_cstr(signal).as_ptr()
}

pub(crate) fn signal_cstr(signal: MstflSignal) -> &'static CStr {
    match signal {
        MSTFL_SIGNAL_POSITION => c"Position",
        MSTFL_SIGNAL_VELOCITY => c"Velocity",
        MSTFL_SIGNAL_DESIRED_POSITION => c"DesiredPosition",
        MSTFL_SIGNAL_DESIRED_VELOCITY => c"DesiredVelocity",
        MSTFL_SIGNAL_DESIRED_ACCELERATION => c"DesiredAcceleration",
        MSTFL_SIGNAL_DT => c"Dt",
        MSTFL_SIGNAL_NOMINAL => c"Nominal",
        MSTFL_SIGNAL_TRACKING_ERROR => c"TrackingError",
        _ => c"unknown",
    }
}

/// The name of a fault-kind code, as the Rust enum spells it (`"NonFinite"`, `"Latched"`,
/// ...): a static NUL-terminated string, never NULL (`"unknown"` for an unlisted code).
#[unsafe(no_mangle)]
pub extern "C" fn mstfl_fault_kind_str(kind: MstflFaultKind) -> *const c_char {
    fault_kind_cstr(kind).as_ptr()
}

pub(crate) fn fault_kind_cstr(kind: MstflFaultKind) -> &'static CStr {
    match kind {
        MSTFL_FAULT_KIND_NON_FINITE => c"NonFinite",
        MSTFL_FAULT_KIND_OUT_OF_RANGE => c"OutOfRange",
        MSTFL_FAULT_KIND_JUMP => c"Jump",
        MSTFL_FAULT_KIND_STALE => c"Stale",
        MSTFL_FAULT_KIND_EARLY => c"Early",
        MSTFL_FAULT_KIND_LATE => c"Late",
        MSTFL_FAULT_KIND_LATCHED => c"Latched",
        _ => c"unknown",
    }
}

/// Capacity of [`MstflGainError::reason`] and of a condition name, bytes (NUL included);
/// longer texts are cut at a character boundary.
pub const MSTFL_TEXT_LEN: usize = 96;

/// A rejected configuration value (mstfl-core's `GainError`): which parameter, which joint,
/// and what it must satisfy. Written with `MSTFL_STATUS_INVALID_PARAMETER` and
/// `MSTFL_STATUS_UNSUPPORTED`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflGainError {
    /// The parameter, an `MSTFL_PARAM_*` code; `mstfl_parameter_name` spells it.
    pub parameter: MstflParameter,
    /// The joint (0-based) for per-joint parameters, `-1` for scalars.
    pub joint: i32,
    /// What the parameter must satisfy, NUL-terminated (e.g. `"must be finite and > 0"`).
    pub reason: [c_char; MSTFL_TEXT_LEN],
}

impl MstflGainError {
    pub(crate) fn from_core(e: &GainError) -> Self {
        let parameter = PARAMETER_NAMES
            .iter()
            .position(|n| n.to_bytes() == e.parameter.as_bytes())
            .map_or(MSTFL_PARAM_UNKNOWN, |i| i as MstflParameter);
        Self { parameter, joint: e.joint.map_or(-1, i32::from), reason: text(e.reason) }
    }
}

/// `s` as a NUL-terminated C string in a fixed buffer, cut at a UTF-8 character boundary.
pub(crate) fn text(s: &str) -> [c_char; MSTFL_TEXT_LEN] {
    let mut out = [0 as c_char; MSTFL_TEXT_LEN];
    let mut len = s.len().min(MSTFL_TEXT_LEN - 1);
    while !s.is_char_boundary(len) {
        len -= 1;
    }
    for (o, b) in out.iter_mut().zip(&s.as_bytes()[..len]) {
        *o = *b as c_char;
    }
    out
}

/// The name of a parameter code as the core spells it (`"lambda1"`,
/// `"supervision.period_s"`, ...): a static NUL-terminated string, never NULL (`"unknown"`
/// for `MSTFL_PARAM_UNKNOWN` and codes out of range).
#[unsafe(no_mangle)]
pub extern "C" fn mstfl_parameter_name(parameter: MstflParameter) -> *const c_char {
    let i = usize::try_from(parameter).ok().filter(|&i| i < PARAMETER_NAMES.len()).unwrap_or(0);
    PARAMETER_NAMES.get(i).map_or(c"unknown", |n| *n).as_ptr()
}
