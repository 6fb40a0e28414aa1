//! Parameter codes of [`crate::MstflGainError`] (generated once from the parameter names the
//! core's validators use; `tests/abi.rs` checks that every name in the core sources has a code).



/// A parameter named by a [`crate::MstflGainError`]: one of the `MSTFL_PARAM_*` codes.
pub type MstflParameter = i32;

/// Not a known parameter (a parameter name this ABI does not list; the error's `reason` still says what was wrong).
pub const MSTFL_PARAM_UNKNOWN: MstflParameter = 0;
/// `rho`: MSTFLTDC/STSMC surface slope ρ, 1/s.
pub const MSTFL_PARAM_RHO: MstflParameter = 1;
/// `lambda1`: λ₁ (law gain or gain-check input).
pub const MSTFL_PARAM_LAMBDA1: MstflParameter = 2;
/// `lambda2`: λ₂ (law gain or gain-check input).
pub const MSTFL_PARAM_LAMBDA2: MstflParameter = 3;
/// `delta`: δ, reaching-law floor.
pub const MSTFL_PARAM_DELTA: MstflParameter = 4;
/// `alpha`: α, reaching-law rate.
pub const MSTFL_PARAM_ALPHA: MstflParameter = 5;
/// `p`: p, reaching-law exponent.
pub const MSTFL_PARAM_P: MstflParameter = 6;
/// `kp`: K_p (TDC/CTC, 1/s²; PID, N·m/rad).
pub const MSTFL_PARAM_KP: MstflParameter = 7;
/// `ki`: K_i (PID), N·m/(rad·s).
pub const MSTFL_PARAM_KI: MstflParameter = 8;
/// `kd`: K_d (TDC/CTC, 1/s; PID, N·m·s/rad).
pub const MSTFL_PARAM_KD: MstflParameter = 9;
/// `m_bar`: constant nominal inertia M̄, kg·m².
pub const MSTFL_PARAM_M_BAR: MstflParameter = 10;
/// `tau_max`: torque saturation, N·m.
pub const MSTFL_PARAM_TAU_MAX: MstflParameter = 11;
/// `tau_rate_max`: torque-rate limit, N·m/s.
pub const MSTFL_PARAM_TAU_RATE_MAX: MstflParameter = 12;
/// `integral_max`: anti-windup clamp.
pub const MSTFL_PARAM_INTEGRAL_MAX: MstflParameter = 13;
/// `q_min`: lower position sanity bound, rad.
pub const MSTFL_PARAM_Q_MIN: MstflParameter = 14;
/// `q_max`: upper position sanity bound, rad.
pub const MSTFL_PARAM_Q_MAX: MstflParameter = 15;
/// `qd_max`: velocity sanity bound, rad/s.
pub const MSTFL_PARAM_QD_MAX: MstflParameter = 16;
/// `qdd_max`: desired-acceleration sanity bound, rad/s².
pub const MSTFL_PARAM_QDD_MAX: MstflParameter = 17;
/// `dt_max`: longest accepted period, s.
pub const MSTFL_PARAM_DT_MAX: MstflParameter = 18;
/// `tde_cutoff_hz`: TDE low-pass cut-off, Hz.
pub const MSTFL_PARAM_TDE_CUTOFF_HZ: MstflParameter = 19;
/// `actuation_delay_samples`: actuation delay, samples.
pub const MSTFL_PARAM_ACTUATION_DELAY_SAMPLES: MstflParameter = 20;
/// `tde_velocity`: the `tde_velocity` code of the configuration.
pub const MSTFL_PARAM_TDE_VELOCITY: MstflParameter = 21;
/// `safe_torque`: the `safe_torque` code of the configuration.
pub const MSTFL_PARAM_SAFE_TORQUE: MstflParameter = 22;
/// `supervision.period_s`: supervision: nominal period, s.
pub const MSTFL_PARAM_SUPERVISION_PERIOD_S: MstflParameter = 23;
/// `supervision.dt_window`: supervision: accepted dt window.
pub const MSTFL_PARAM_SUPERVISION_DT_WINDOW: MstflParameter = 24;
/// `supervision.jump_margin_rad`: supervision: jump margin, rad.
pub const MSTFL_PARAM_SUPERVISION_JUMP_MARGIN_RAD: MstflParameter = 25;
/// `supervision.stale_velocity_rad_s`: supervision: stale-frame velocity, rad/s.
pub const MSTFL_PARAM_SUPERVISION_STALE_VELOCITY_RAD_S: MstflParameter = 26;
/// `supervision.max_following_error_rad`: supervision: following-error limit, rad.
pub const MSTFL_PARAM_SUPERVISION_MAX_FOLLOWING_ERROR_RAD: MstflParameter = 27;
/// `supervision.max_consecutive_events`: supervision: events in a row before latching.
pub const MSTFL_PARAM_SUPERVISION_MAX_CONSECUTIVE_EVENTS: MstflParameter = 28;
/// `nominal.kind`: the nominal-model kind code.
pub const MSTFL_PARAM_NOMINAL_KIND: MstflParameter = 29;
/// `sample_period_s`: gain check: sample period t_s, s.
pub const MSTFL_PARAM_SAMPLE_PERIOD_S: MstflParameter = 30;
/// `sigma`: gain check: σ.
pub const MSTFL_PARAM_SIGMA: MstflParameter = 31;
/// `s0`: gain check: initial surface s₀, rad/s.
pub const MSTFL_PARAM_S0: MstflParameter = 32;
/// `w0`: gain check: initial integral w₀, rad/s².
pub const MSTFL_PARAM_W0: MstflParameter = 33;
/// `delta1`: gain check: perturbation bound δ₁.
pub const MSTFL_PARAM_DELTA1: MstflParameter = 34;
/// `delta2`: gain check: perturbation bound δ₂.
pub const MSTFL_PARAM_DELTA2: MstflParameter = 35;
/// `mu_min`: gain check (TDE): μ_min.
pub const MSTFL_PARAM_MU_MIN: MstflParameter = 36;
/// `mu_max`: gain check (TDE): μ_max.
pub const MSTFL_PARAM_MU_MAX: MstflParameter = 37;
/// `scale`: gain check (TDE): M̄ scale.
pub const MSTFL_PARAM_SCALE: MstflParameter = 38;
/// `margin`: gain check (TDE): radius margin.
pub const MSTFL_PARAM_MARGIN: MstflParameter = 39;
/// `filter_gain`: gain check (TDE): ĥ filter gain.
pub const MSTFL_PARAM_FILTER_GAIN: MstflParameter = 40;
/// `velocity`: gain check (TDE): the `velocity` code.
pub const MSTFL_PARAM_VELOCITY: MstflParameter = 41;
/// `paired_velocity`: gain check (TDE): the `paired_velocity` code.
pub const MSTFL_PARAM_PAIRED_VELOCITY: MstflParameter = 42;
/// `n_joints`: the joint count (a count left out of this build, see the `joints-N` cargo features).
pub const MSTFL_PARAM_N_JOINTS: MstflParameter = 43;
/// `law`: the control law (a law left out of this build, see the law cargo features).
pub const MSTFL_PARAM_LAW: MstflParameter = 44;

/// Number of parameter codes (`MSTFL_PARAM_UNKNOWN` included).
pub const MSTFL_PARAM_COUNT: i32 = 45;

/// The parameter names, indexed by code (NUL-terminated, as the core spells them).
pub(crate) const PARAMETER_NAMES: [&core::ffi::CStr; MSTFL_PARAM_COUNT as usize] = [
    c"unknown",
    c"rho",
    c"lambda1",
    c"lambda2",
    c"delta",
    c"alpha",
    c"p",
    c"kp",
    c"ki",
    c"kd",
    c"m_bar",
    c"tau_max",
    c"tau_rate_max",
    c"integral_max",
    c"q_min",
    c"q_max",
    c"qd_max",
    c"qdd_max",
    c"dt_max",
    c"tde_cutoff_hz",
    c"actuation_delay_samples",
    c"tde_velocity",
    c"safe_torque",
    c"supervision.period_s",
    c"supervision.dt_window",
    c"supervision.jump_margin_rad",
    c"supervision.stale_velocity_rad_s",
    c"supervision.max_following_error_rad",
    c"supervision.max_consecutive_events",
    c"nominal.kind",
    c"sample_period_s",
    c"sigma",
    c"s0",
    c"w0",
    c"delta1",
    c"delta2",
    c"mu_min",
    c"mu_max",
    c"scale",
    c"margin",
    c"filter_gain",
    c"velocity",
    c"paired_velocity",
    c"n_joints",
    c"law",
];
