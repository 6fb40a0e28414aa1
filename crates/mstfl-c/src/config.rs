//! The C view of the configuration: gains of each law, limits, supervision, nominal model.
//! Per-joint values are fixed arrays of [`MSTFL_MAX_JOINTS`] entries, of which a controller
//! with `n` joints reads the first `n` (the rest are ignored). Every value is validated where
//! mstfl-core owns it (the gains' and `Config`'s constructors); this module only converts.

use crate::MSTFL_MAX_JOINTS;
use mstfl_core::{
    Config, ConstantInertia, GainError, Limits, MstflGains, PdGains, PidGains, SafeTorque, StsmcGains, Supervision, TdeVelocity,
};
use nalgebra::{RealField, SVector};

/// The scalar types of the ABI (`float`, `double`).
pub trait Real: RealField + Copy {
    /// Tag stored at the start of a live controller of this scalar type.
    const MAGIC: u32;
}
impl Real for f32 {
    const MAGIC: u32 = 0x4D53_4633; // "MSF3"
}
impl Real for f64 {
    const MAGIC: u32 = 0x4D53_4636; // "MSF6"
}

/// Gains of MSTFLTDC, per joint (paper eqs. 11, 15, 16; Table 1; mstfl-core `MstflGains`).
/// Every entry finite; `rho, lambda1, lambda2, alpha, p > 0`; `0 < delta < 1`.
/// `mstfl_f32_mstfltdc_gains_paper` / `mstfl_f64_mstfltdc_gains_paper` fill Table 1.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflMstfltdcGains<T> {
    /// ρ, surface slope in `s = ρe + ė` (eq. 11), 1/s; Table 1: 3.2.
    pub rho: [T; MSTFL_MAX_JOINTS],
    /// λ₁, proportional super-twisting gain, rad^½/s^{3/2}; Table 1: 10.
    pub lambda1: [T; MSTFL_MAX_JOINTS],
    /// λ₂, integral super-twisting gain, rad/s³; Table 1: 2.
    pub lambda2: [T; MSTFL_MAX_JOINTS],
    /// δ ∈ (0, 1), floor of the reaching law `Q` (eq. 15), –; Table 1: 0.5.
    pub delta: [T; MSTFL_MAX_JOINTS],
    /// α > 0, reaching-law rate, (s/rad)^p; Table 1: 0.5.
    pub alpha: [T; MSTFL_MAX_JOINTS],
    /// p > 0, reaching-law exponent, –; Table 1: 15.
    pub p: [T; MSTFL_MAX_JOINTS],
}

/// Gains of the conventional super-twisting controller STSMC (mstfl-core `StsmcGains`):
/// every entry finite and `> 0`. `mstfl_f*_stsmc_gains_paper` fills Table 1's values.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflStsmcGains<T> {
    /// ρ, 1/s; default 3.2.
    pub rho: [T; MSTFL_MAX_JOINTS],
    /// λ₁, rad^½/s^{3/2}; default 10.
    pub lambda1: [T; MSTFL_MAX_JOINTS],
    /// λ₂, rad/s³; default 2.
    pub lambda2: [T; MSTFL_MAX_JOINTS],
}

/// PD gains on the acceleration level for TDC and CTC, `v = q̈_d − K_d ė − K_p e`
/// (mstfl-core `PdGains`): finite and `> 0`. `mstfl_f*_pd_gains_default` fills the default
/// (critically damped at ω = 10 rad/s).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflPdGains<T> {
    /// `K_p`, 1/s²; default 100.
    pub kp: [T; MSTFL_MAX_JOINTS],
    /// `K_d`, 1/s; default 20.
    pub kd: [T; MSTFL_MAX_JOINTS],
}

/// Independent-joint PID gains on the torque level with gravity feed-forward,
/// `τ = −K_p e − K_i ∫e dt − K_d ė + G₀(q)` (mstfl-core `PidGains`): `kp, kd` finite and
/// `> 0`, `ki` finite and `≥ 0`. No default: they depend on the arm.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflPidGains<T> {
    /// `K_p`, N·m/rad.
    pub kp: [T; MSTFL_MAX_JOINTS],
    /// `K_i`, N·m/(rad·s).
    pub ki: [T; MSTFL_MAX_JOINTS],
    /// `K_d`, N·m·s/rad.
    pub kd: [T; MSTFL_MAX_JOINTS],
}

/// Actuator limits, anti-windup bound and input sanity bounds (mstfl-core `Limits`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflLimits<T> {
    /// Torque saturation `|τᵢ| ≤ tau_maxᵢ`, N·m; `> 0`; default `+∞` (off).
    pub tau_max: [T; MSTFL_MAX_JOINTS],
    /// Torque-rate limit, N·m/s; `> 0`; default 1000; `+∞` disables.
    pub tau_rate_max: [T; MSTFL_MAX_JOINTS],
    /// Anti-windup clamp of the integral state (`w` in rad/s²; PID's `∫e` in rad·s); `> 0`; default 100.
    pub integral_max: [T; MSTFL_MAX_JOINTS],
    /// Lower sanity bound of measured and desired positions, rad; finite; default −4π.
    pub q_min: [T; MSTFL_MAX_JOINTS],
    /// Upper sanity bound of positions, rad; finite, `> q_min`; default 4π.
    pub q_max: [T; MSTFL_MAX_JOINTS],
    /// Sanity bound of |velocity| (measured and desired), rad/s; `> 0`; default 100.
    pub qd_max: [T; MSTFL_MAX_JOINTS],
    /// Sanity bound of |desired acceleration|, rad/s²; `> 0`; default 10⁴.
    pub qdd_max: [T; MSTFL_MAX_JOINTS],
    /// Longest accepted control period (`0 < dt ≤ dt_max`), s; finite, `> 0`; default 1.
    pub dt_max: T,
}

/// Supervision of the inputs over time (mstfl-core `Supervision`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflSupervision<T> {
    /// Nominal control period `P`, s; default 1.25e-3.
    pub period_s: T,
    /// Accepted `dt` relative to `P`, `[lo, hi]`, –; default `[0.5, 2.0]`; `[0, +∞]` disables.
    pub dt_window: [T; 2],
    /// Position change allowed on top of `q̇_max·Δt`, rad; default 0.01; `+∞` disables.
    pub jump_margin_rad: T,
    /// A repeated frame is stale when the previous one moved faster than this, rad/s; default 1e-3; `+∞` disables.
    pub stale_velocity_rad_s: T,
    /// Largest `|q − q_d|` before latching, rad; default `+∞` (off).
    pub max_following_error_rad: T,
    /// Events in a row before latching, `1..=65535`; default 20.
    pub max_consecutive_events: u32,
}

/// `MstflConfig::tde_velocity`: the velocity is sampled (default).
pub const MSTFL_TDE_VELOCITY_SAMPLED: u32 = 0;
/// `MstflConfig::tde_velocity`: the velocity is the backward difference of sampled positions.
pub const MSTFL_TDE_VELOCITY_POSITION_DIFFERENCE: u32 = 1;
/// `MstflConfig::safe_torque`: zero torque while a fault is latched (default).
pub const MSTFL_SAFE_TORQUE_ZERO: u32 = 0;
/// `MstflConfig::safe_torque`: the nominal gravity torque at the last valid position, saturated.
pub const MSTFL_SAFE_TORQUE_HOLD_GRAVITY: u32 = 1;

/// Configuration shared by every controller (mstfl-core `Config`).
/// `mstfl_f*_config_default` fills mstfl-core's defaults; `mstfl_f*_config_law_only` the
/// law as published (no rate limit, no supervision over time).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflConfig<T> {
    /// Limits and sanity bounds.
    pub limits: MstflLimits<T>,
    /// Cut-off of the optional low-pass on `ĥ`, Hz; `≥ 0`; default 0 (off).
    pub tde_cutoff_hz: T,
    /// Actuation delay `d` of the drive, control periods; `0..=8`; default 0.
    pub actuation_delay_samples: u32,
    /// How the measured velocity is obtained: `MSTFL_TDE_VELOCITY_*`; default sampled.
    pub tde_velocity: u32,
    /// Output while a fault is latched: `MSTFL_SAFE_TORQUE_*`; default zero.
    pub safe_torque: u32,
    /// Supervision over time.
    pub supervision: MstflSupervision<T>,
}

/// `MstflNominal::kind`: the model-free nominal `M₀ = diag(m_bar)`, `C₀ = G₀ = 0`.
pub const MSTFL_NOMINAL_CONSTANT_INERTIA: u32 = 0;
/// `MstflNominal::kind`: the SREx arm's recursive Newton–Euler model (srex-model, default
/// SREx parameters, computed in the controller's scalar type). Needs 7 joints and a library
/// built with the `rnea` feature.
pub const MSTFL_NOMINAL_SREX_RNEA: u32 = 1;

/// The nominal model `M₀, C₀, G₀` of eq. (6).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflNominal<T> {
    /// `MSTFL_NOMINAL_*`.
    pub kind: u32,
    /// With `MSTFL_NOMINAL_CONSTANT_INERTIA`: the diagonal `m̄ᵢ`, kg·m², finite and `> 0`.
    /// Ignored for the RNEA nominal.
    pub m_bar: [T; MSTFL_MAX_JOINTS],
}

pub(crate) fn vec<T: Real, const N: usize>(a: &[T; MSTFL_MAX_JOINTS]) -> SVector<T, N> {
    SVector::from_fn(|i, _| a[i])
}

fn full<T: Real>(v: &SVector<T, MSTFL_MAX_JOINTS>) -> [T; MSTFL_MAX_JOINTS] {
    core::array::from_fn(|i| v[i])
}

fn bad(parameter: &'static str, reason: &'static str) -> GainError {
    GainError { parameter, joint: None, reason }
}

impl<T: Real> MstflConfig<T> {
    pub(crate) fn from_core(c: &Config<T, MSTFL_MAX_JOINTS>) -> Self {
        let l = &c.limits;
        let s = &c.supervision;
        Self {
            limits: MstflLimits {
                tau_max: full(&l.tau_max),
                tau_rate_max: full(&l.tau_rate_max),
                integral_max: full(&l.integral_max),
                q_min: full(&l.q_min),
                q_max: full(&l.q_max),
                qd_max: full(&l.qd_max),
                qdd_max: full(&l.qdd_max),
                dt_max: l.dt_max,
            },
            tde_cutoff_hz: c.tde_cutoff_hz,
            actuation_delay_samples: c.actuation_delay_samples.min(u32::MAX as usize) as u32,
            tde_velocity: match c.tde_velocity {
                TdeVelocity::Sampled => MSTFL_TDE_VELOCITY_SAMPLED,
                TdeVelocity::PositionDifference => MSTFL_TDE_VELOCITY_POSITION_DIFFERENCE,
            },
            safe_torque: match c.safe_torque {
                SafeTorque::Zero => MSTFL_SAFE_TORQUE_ZERO,
                SafeTorque::HoldGravity => MSTFL_SAFE_TORQUE_HOLD_GRAVITY,
            },
            supervision: MstflSupervision {
                period_s: s.period_s,
                dt_window: s.dt_window,
                jump_margin_rad: s.jump_margin_rad,
                stale_velocity_rad_s: s.stale_velocity_rad_s,
                max_following_error_rad: s.max_following_error_rad,
                max_consecutive_events: u32::from(s.max_consecutive_events),
            },
        }
    }

    /// The core configuration for `N` joints (validated by the controller's constructor).
    pub(crate) fn parse<const N: usize>(&self) -> Result<Config<T, N>, GainError> {
        let l = &self.limits;
        let s = &self.supervision;
        let tde_velocity = tde_velocity(self.tde_velocity, "tde_velocity")?;
        let safe_torque = match self.safe_torque {
            MSTFL_SAFE_TORQUE_ZERO => SafeTorque::Zero,
            MSTFL_SAFE_TORQUE_HOLD_GRAVITY => SafeTorque::HoldGravity,
            _ => return Err(bad("safe_torque", "must be MSTFL_SAFE_TORQUE_ZERO (0) or MSTFL_SAFE_TORQUE_HOLD_GRAVITY (1)")),
        };
        let max_consecutive_events = u16::try_from(s.max_consecutive_events)
            .map_err(|_| bad("supervision.max_consecutive_events", "must be <= 65535"))?;
        Ok(Config {
            limits: Limits {
                tau_max: vec(&l.tau_max),
                tau_rate_max: vec(&l.tau_rate_max),
                integral_max: vec(&l.integral_max),
                q_min: vec(&l.q_min),
                q_max: vec(&l.q_max),
                qd_max: vec(&l.qd_max),
                qdd_max: vec(&l.qdd_max),
                dt_max: l.dt_max,
            },
            tde_cutoff_hz: self.tde_cutoff_hz,
            actuation_delay_samples: self.actuation_delay_samples as usize,
            tde_velocity,
            safe_torque,
            supervision: Supervision {
                period_s: s.period_s,
                dt_window: s.dt_window,
                jump_margin_rad: s.jump_margin_rad,
                stale_velocity_rad_s: s.stale_velocity_rad_s,
                max_following_error_rad: s.max_following_error_rad,
                max_consecutive_events,
            },
        })
    }
}

pub(crate) fn tde_velocity(code: u32, parameter: &'static str) -> Result<TdeVelocity, GainError> {
    match code {
        MSTFL_TDE_VELOCITY_SAMPLED => Ok(TdeVelocity::Sampled),
        MSTFL_TDE_VELOCITY_POSITION_DIFFERENCE => Ok(TdeVelocity::PositionDifference),
        _ => Err(bad(parameter, "must be MSTFL_TDE_VELOCITY_SAMPLED (0) or MSTFL_TDE_VELOCITY_POSITION_DIFFERENCE (1)")),
    }
}

impl<T: Real> MstflMstfltdcGains<T> {
    #[cfg_attr(not(feature = "mstfltdc"), allow(dead_code))]
    pub(crate) fn parse<const N: usize>(&self) -> Result<MstflGains<T, N>, GainError> {
        MstflGains::new(vec(&self.rho), vec(&self.lambda1), vec(&self.lambda2), vec(&self.delta), vec(&self.alpha), vec(&self.p))
    }
}
impl<T: Real> MstflStsmcGains<T> {
    #[cfg_attr(not(feature = "stsmc"), allow(dead_code))]
    pub(crate) fn parse<const N: usize>(&self) -> Result<StsmcGains<T, N>, GainError> {
        StsmcGains::new(vec(&self.rho), vec(&self.lambda1), vec(&self.lambda2))
    }
}
impl<T: Real> MstflPdGains<T> {
    #[cfg_attr(not(any(feature = "tdc", feature = "ctc")), allow(dead_code))]
    pub(crate) fn parse<const N: usize>(&self) -> Result<PdGains<T, N>, GainError> {
        PdGains::new(vec(&self.kp), vec(&self.kd))
    }
}
impl<T: Real> MstflPidGains<T> {
    #[cfg_attr(not(feature = "pid"), allow(dead_code))]
    pub(crate) fn parse<const N: usize>(&self) -> Result<PidGains<T, N>, GainError> {
        PidGains::new(vec(&self.kp), vec(&self.ki), vec(&self.kd))
    }
}

impl<T: Real> MstflNominal<T> {
    #[cfg_attr(not(any(feature = "joints-1", feature = "joints-2", feature = "joints-3", feature = "joints-4", feature = "joints-5", feature = "joints-6", feature = "joints-7", feature = "joints-8", feature = "joints-9", feature = "joints-10", feature = "joints-11", feature = "joints-12", feature = "joints-13", feature = "joints-14", feature = "joints-15", feature = "joints-16")), allow(dead_code))] // an RNEA-only build
    pub(crate) fn constant<const N: usize>(&self) -> Result<ConstantInertia<T, N>, GainError> {
        ConstantInertia::new(vec(&self.m_bar))
    }
}

// ---------------------------------------------------------------- defaults for C

pub(crate) fn paper_mstfltdc<T: Real>() -> MstflMstfltdcGains<T> {
    let g = MstflGains::<T, MSTFL_MAX_JOINTS>::paper();
    MstflMstfltdcGains {
        rho: full(g.rho()),
        lambda1: full(g.lambda1()),
        lambda2: full(g.lambda2()),
        delta: full(g.delta()),
        alpha: full(g.alpha()),
        p: full(g.p()),
    }
}

pub(crate) fn paper_stsmc<T: Real>() -> MstflStsmcGains<T> {
    let g = StsmcGains::<T, MSTFL_MAX_JOINTS>::paper();
    MstflStsmcGains { rho: full(g.rho()), lambda1: full(g.lambda1()), lambda2: full(g.lambda2()) }
}

pub(crate) fn default_pd<T: Real>() -> MstflPdGains<T> {
    let g = PdGains::<T, MSTFL_MAX_JOINTS>::default();
    MstflPdGains { kp: full(g.kp()), kd: full(g.kd()) }
}

/// Writes `value` to `out` if it is non-NULL and aligned; the status says which.
pub(crate) unsafe fn fill<V>(out: *mut V, value: impl FnOnce() -> V) -> crate::MstflStatus {
    if out.is_null() {
        return crate::MSTFL_STATUS_NULL_POINTER;
    }
    if !out.is_aligned() {
        return crate::MSTFL_STATUS_MISALIGNED;
    }
    // SAFETY: non-null and aligned; the caller promises it points at a writable `V`.
    unsafe { out.write(value()) };
    crate::MSTFL_STATUS_OK
}
