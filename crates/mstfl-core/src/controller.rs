//! The shared controller shell: input checks, time-delay estimation, the nominal-model
//! torque, saturation, rate limiting and fault latching. The control laws
//! ([`crate::laws`]) only compute the outer loop.
//!
//! One step at sample `k` (DESIGN.md §3):
//!
//! 1. check `dt`, `q, q̇` and the reference `q_d, q̇_d, q̈_d` (finite, within [`Limits`]);
//! 2. `e = q − q_d`, `ė = q̇ − q̇_d`;
//! 3. time-delay estimation (eq. 17): `q̈_{k−1} ≈ (q̇_k − q̇_{k−1}) / dt`,
//!    `ĥ_k = q̈_{k−1} − v_{k−1−d}` with `d` = [`Config::actuation_delay_samples`] (the
//!    command whose torque acted over the interval `[t_{k−1}, t_k]`; `d = 0` is eq. 17 as
//!    printed) — or `(v_{k−1−d} + v_{k−2−d})/2` when the velocity is a position
//!    difference ([`TdeVelocity`]) — optionally low-passed; `ĥ = 0` at the first sample;
//! 4. the law's outer loop gives `v_k` (or a feedback torque, for PID);
//! 5. `τ = M₀(q)v + C₀(q,q̇)q̇ + G₀(q)` (eq. 6) through the [`NominalModel`], then per-joint
//!    saturation and the optional rate limit;
//! 6. the stored `v_k` is the one *realised* by the saturated torque,
//!    `v = M₀⁻¹(τ_sat − C₀q̇ − G₀)`: TDE must not read the saturation shortfall as plant
//!    uncertainty (without this, ĥ winds up during saturation and the loop bangs between
//!    limits after it). When nothing saturates, the commanded `v` is stored unchanged.

use crate::math::{c, clamp};
use crate::supervision::{Monitor, Verdict};
use crate::{Fault, FaultKind, GainError, Limits, NominalModel, Signal, Supervision};
use nalgebra::{RealField, SVector};

/// Measured joint state at one sample.
///
/// `#[repr(C)]`: the `2N` values `q₁…q_N, q̇₁…q̇_N` in this order, without padding (an
/// `SVector<T, N>` is `[T; N]`), so a caller may lay out its buffers to match: the Python
/// bindings read `step_packed`'s `(5, N)` array in place, rows 0–1 as a `Measurement`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Measurement<T: RealField + Copy, const N: usize> {
    /// Joint positions `q`, rad.
    pub q: SVector<T, N>,
    /// Joint velocities `q̇`, rad/s.
    pub qd: SVector<T, N>,
}

/// Desired joint trajectory at one sample.
///
/// `#[repr(C)]`: the `3N` values `q_d, q̇_d, q̈_d` in this order, without padding (see
/// [`Measurement`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Reference<T: RealField + Copy, const N: usize> {
    /// Desired positions `q_d`, rad.
    pub q: SVector<T, N>,
    /// Desired velocities `q̇_d`, rad/s.
    pub qd: SVector<T, N>,
    /// Desired accelerations `q̈_d`, rad/s².
    pub qdd: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> Reference<T, N> {
    /// A constant set-point `q_d` (zero velocity and acceleration).
    pub fn hold(q: SVector<T, N>) -> Self {
        Self { q, qd: SVector::zeros(), qdd: SVector::zeros() }
    }
}

/// What one step computed, term by term, so a log shows what each part contributed.
/// Every entry is finite. Units per joint in brackets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output<T: RealField + Copy, const N: usize> {
    /// Sliding surface `s = ρe + ė` (eq. 11) [rad/s]; `0` for laws without a surface.
    pub s: SVector<T, N>,
    /// Reaching law `Q(s)` (eq. 15) [–]; `1` for laws without it.
    pub reaching: SVector<T, N>,
    /// Time-delay estimate `ĥ` (eq. 17) [rad/s²]; `0` for laws without TDE.
    pub h_hat: SVector<T, N>,
    /// Equivalent (feed-forward) part of `v`: `q̈_d − ρė` for the sliding laws, `q̈_d` for
    /// the PD laws [rad/s²]; `0` for PID.
    pub equivalent: SVector<T, N>,
    /// Switching part: `−(λ₁/Q)|s|^½ sign(s)` for the super-twisting laws [rad/s²]; the PD
    /// feedback `−K_d ė − K_p e` for TDC/CTC [rad/s²]; the PD torque `−K_p e − K_d ė` for PID [N·m].
    pub switching: SVector<T, N>,
    /// Integral state: super-twisting `w` [rad/s²]; PID's `−K_i ∫e dt` [N·m]; else `0`.
    pub integral: SVector<T, N>,
    /// Outer-loop acceleration command `v` fed to the nominal model (eq. 16) [rad/s²]; for
    /// PID, the acceleration realised through the nominal by its torque.
    pub v: SVector<T, N>,
    /// Torque before saturation and rate limiting [N·m].
    pub tau_unsat: SVector<T, N>,
    /// Commanded torque after saturation and rate limiting [N·m].
    pub tau: SVector<T, N>,
    /// What the supervision reported about this sample ([`Supervision`]), `None` normally.
    /// [`FaultKind::Early`], [`FaultKind::Jump`], [`FaultKind::Stale`]: the sample was
    /// rejected, `tau` is the previous torque held and every other field is zero (`reaching`
    /// one). [`FaultKind::Late`]: the sample was used with the true elapsed time.
    pub event: Option<Fault>,
}

impl<T: RealField + Copy, const N: usize> Default for Output<T, N> {
    /// The breakdown of a step that computed nothing: every term `0`, `reaching = 1`.
    fn default() -> Self {
        Self::zeros()
    }
}

impl<T: RealField + Copy, const N: usize> Output<T, N> {
    /// Names of the per-term fields, in [`Output::terms`] order (`tau` is not a term: it is
    /// the result). Logs, CSV headers, MCAP channels and the Python bindings use these names.
    pub const TERM_NAMES: [&'static str; 8] = ["s", "reaching", "h_hat", "equivalent", "switching", "integral", "v", "tau_unsat"];

    /// The per-term fields as an array, in [`Output::TERM_NAMES`] order.
    pub fn terms(&self) -> [SVector<T, N>; 8] {
        [self.s, self.reaching, self.h_hat, self.equivalent, self.switching, self.integral, self.v, self.tau_unsat]
    }

    /// Every term `0`, `reaching = 1` (what a law without a surface or a reaching law reports).
    pub fn zeros() -> Self {
        let z = SVector::zeros();
        Self { s: z, reaching: SVector::repeat(T::one()), h_hat: z, equivalent: z, switching: z, integral: z, v: z, tau_unsat: z, tau: z, event: None }
    }
}

/// A rejected step: the fault and the safe torque to apply instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepError<T: RealField + Copy, const N: usize> {
    /// What was wrong (signal, joint, kind).
    pub fault: Fault,
    /// The safe torque the controller outputs while the fault is latched [N·m]; finite.
    pub tau: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> core::fmt::Display for StepError<T, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Display::fmt(&self.fault, f)
    }
}

#[cfg(feature = "std")]
impl<T: RealField + Copy, const N: usize> std::error::Error for StepError<T, N> {}

/// The torque output while a fault is latched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SafeTorque {
    /// Zero torque (drives off). The default: it is the only choice that does not trust any
    /// signal. On an exoskeleton the arm then sinks under gravity, so pair it with brakes.
    #[default]
    Zero,
    /// The nominal gravity torque `G₀(q)` at the last position that passed the checks,
    /// saturated: holds the arm against gravity when the nominal knows it. Falls back to
    /// zero if no valid position was ever seen or if `G₀` is not finite. With the
    /// model-free nominal, `G₀ = 0`, so this equals [`SafeTorque::Zero`].
    HoldGravity,
}

/// Largest supported [`Config::actuation_delay_samples`]: the controller keeps the last
/// `MAX_ACTUATION_DELAY + 1` realised accelerations in a fixed array (`(MAX + 1)·N` scalars),
/// so the delay is bounded at compile time. 8 periods is 10 ms at the paper's 1.25 ms.
pub const MAX_ACTUATION_DELAY: usize = 8;

/// Length of the realised-acceleration history (`v_{k−1} … v_{k−2−d}`).
const V_RING: usize = MAX_ACTUATION_DELAY + 2;

/// How the velocity fed to the controller is obtained: it decides which past commands
/// produced the backward-difference acceleration that TDE reads ([`Config::tde_velocity`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TdeVelocity {
    /// `q̇_k` sampled (a tachometer, an observer without lag, a simulator's true velocity).
    /// The acceleration over `[t_{k−1}, t_k]` is that of the command `v_{k−1−d}` alone.
    #[default]
    Sampled,
    /// `q̇_k = (q_k − q_{k−1})/t_s`, the backward difference of sampled positions (what a
    /// drive computes from its encoder). Then `(q̇_k − q̇_{k−1})/t_s` is the second
    /// difference of position, which under a zero-order-hold torque is exactly
    /// `(α_{k−1} + α_{k−2})/2`, the mean of the accelerations of the last two periods: the
    /// commands that produced it are `v_{k−1−d}` and `v_{k−2−d}`, with weight ½ each.
    PositionDifference,
}

/// Configuration shared by every controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config<T: RealField + Copy, const N: usize> {
    /// Limits and sanity bounds; see [`Limits`].
    pub limits: Limits<T, N>,
    /// Cut-off of the optional first-order low-pass on `ĥ`, Hz; `0` (default) disables it.
    /// `ĥ_k ← ĥ_{k−1} + a (ĥ_raw − ĥ_{k−1})`, `a = dt / (dt + 1/(2π f_c))`. It reduces noise
    /// amplified by the `1/dt` of the acceleration estimate at the price of lag inside the
    /// TDE loop (DESIGN.md §3: a 30 Hz cut-off quadrupled the RMS error in a prototype).
    pub tde_cutoff_hz: T,
    /// Actuation (transport) delay `d` of the drive, in control periods (samples); default
    /// `0`, at most [`MAX_ACTUATION_DELAY`].
    ///
    /// The torque computed from sample `k` acts on the plant from `t_{k+d}` on (zero-order
    /// hold), so the acceleration measured over `[t_{k−1}, t_k]`,
    /// `q̈_{k−1} ≈ (q̇_k − q̇_{k−1})/dt` (rad/s²), was produced by the command `v_{k−1−d}`.
    /// Time-delay estimation pairs them: `ĥ_k = q̈_{k−1} − v_{k−1−d}` (rad/s²). With `d = 0`
    /// this is eq. (17) and the step is bit for bit the undelayed controller. Set it to the
    /// drive's real delay (SREx: one period, DESIGN.md §7); the stability of the loop with a
    /// given `d`, aligned or not, is computed by [`crate::check::TdeLoop`].
    pub actuation_delay_samples: usize,
    /// How the velocity in [`Measurement::qd`] is obtained, which fixes the command TDE
    /// subtracts: [`TdeVelocity::Sampled`] (default) `v_{k−1−d}`;
    /// [`TdeVelocity::PositionDifference`] `(v_{k−1−d} + v_{k−2−d})/2`. Pairing an
    /// encoder-differentiated velocity with `v_{k−1−d}` alone leaves an undamped
    /// alternating mode (`z = −1`) for odd `d` ([`crate::check::TdeLoop`]); the
    /// mean pairing is stable at least for `0 < μ < 2` at every `d` (3 at `d = 0`, 2.24 at `d = 1`).
    pub tde_velocity: TdeVelocity,
    /// Output while a fault is latched.
    pub safe_torque: SafeTorque,
    /// Supervision of the inputs over time: the `dt` window around the nominal period, jumps,
    /// stale frames, following error ([`Supervision`]; defaults for the paper's 1.25 ms loop).
    pub supervision: Supervision<T>,
}

impl<T: RealField + Copy, const N: usize> Default for Config<T, N> {
    fn default() -> Self {
        Self {
            limits: Limits::default(),
            tde_cutoff_hz: T::zero(),
            actuation_delay_samples: 0,
            tde_velocity: TdeVelocity::Sampled,
            safe_torque: SafeTorque::Zero,
            supervision: Supervision::default(),
        }
    }
}

impl<T: RealField + Copy, const N: usize> Config<T, N> {
    /// The control law as published, for studying it (tests, the paper reproduction), never
    /// for a robot: the defaults without a torque-rate limit (`+∞`) and without the
    /// supervision over time (`dt` window `[0, +∞]`, jump and stale checks off, no
    /// following-error limit). The single-sample checks (finite, sanity ranges, `0 < dt ≤
    /// dt_max`) and the fault latch stay.
    pub fn law_only() -> Self {
        let inf = c::<T>(f64::INFINITY);
        Self {
            limits: Limits { tau_rate_max: SVector::repeat(inf), ..Limits::default() },
            supervision: Supervision { dt_window: [T::zero(), inf], jump_margin_rad: inf, stale_velocity_rad_s: inf, ..Supervision::default() },
            ..Self::default()
        }
    }

    /// A configuration for running a robot: the defaults (torque-rate limit 1000 N·m/s,
    /// the `dt` window at `period_s`) with finite torque limits `tau_max` (N·m; required: an
    /// infinite or non-positive entry is an error on `"tau_max"` naming the joint), a 0.35 rad
    /// (20°) following-error limit and the gravity-holding safe torque. Validated as by
    /// [`Config::validate_deployment`].
    pub fn deployment(period_s: T, tau_max: SVector<T, N>) -> Result<Self, GainError> {
        let config = Self {
            limits: Limits::with_tau_max(tau_max),
            safe_torque: SafeTorque::HoldGravity,
            supervision: Supervision { max_following_error_rad: c(0.35), ..Supervision::at_period(period_s) },
            ..Self::default()
        };
        config.validate_deployment()?;
        Ok(config)
    }

    /// [`Config::validate`], and every safety limit finite: `tau_max` and `tau_rate_max`
    /// per joint, the `dt` window's upper bound.
    pub fn validate_deployment(&self) -> Result<(), GainError> {
        self.validate()?;
        for i in 0..N {
            if !self.limits.tau_max[i].is_finite() {
                return Err(GainError { parameter: "tau_max", joint: Some(i as u8), reason: "must be finite for a deployment configuration (e.g. the URDF effort)" });
            }
            if !self.limits.tau_rate_max[i].is_finite() {
                return Err(GainError { parameter: "tau_rate_max", joint: Some(i as u8), reason: "must be finite for a deployment configuration" });
            }
        }
        if !self.supervision.dt_window[1].is_finite() {
            return Err(GainError { parameter: "supervision.dt_window", joint: None, reason: "upper bound must be finite for a deployment configuration" });
        }
        Ok(())
    }

    /// Validates the limits, the cut-off (`f_c ≥ 0`, finite), the actuation delay
    /// (`d ≤ MAX_ACTUATION_DELAY`, error on `"actuation_delay_samples"`) and the supervision.
    pub fn validate(&self) -> Result<(), GainError> {
        self.limits.validate()?;
        self.supervision.validate()?;
        if !(self.tde_cutoff_hz.is_finite() && self.tde_cutoff_hz >= T::zero()) {
            return Err(GainError { parameter: "tde_cutoff_hz", joint: None, reason: "must be finite and >= 0" });
        }
        if self.actuation_delay_samples > MAX_ACTUATION_DELAY {
            return Err(GainError { parameter: "actuation_delay_samples", joint: None, reason: "must be <= MAX_ACTUATION_DELAY (8)" });
        }
        Ok(())
    }
}

/// Inputs of an outer-loop law at one sample (all checked finite).
#[derive(Clone, Copy, Debug)]
pub struct LawInput<'a, T: RealField + Copy, const N: usize> {
    /// Measurement.
    pub meas: &'a Measurement<T, N>,
    /// Reference.
    pub reference: &'a Reference<T, N>,
    /// Position error `e = q − q_d`, rad.
    pub e: SVector<T, N>,
    /// Velocity error `ė = q̇ − q̇_d`, rad/s.
    pub ed: SVector<T, N>,
    /// Time-delay estimate `ĥ`, rad/s² (zero for laws that do not use TDE).
    pub h_hat: SVector<T, N>,
    /// Control period, s.
    pub dt: T,
    /// Anti-windup clamp of the integral state.
    pub integral_max: &'a SVector<T, N>,
}

/// What an outer-loop law asks the shell for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command<T: RealField + Copy, const N: usize> {
    /// An acceleration command `v` (rad/s²) to turn into torque through the nominal (eq. 6).
    Acceleration(SVector<T, N>),
    /// A feedback torque (N·m) to which the nominal gravity `G₀(q)` is added (PID).
    TorquePlusGravity(SVector<T, N>),
}

/// An outer-loop control law. Implementations: [`crate::laws`].
///
/// `command` must not allocate or panic for finite inputs, and must fill the breakdown
/// fields it owns (`s`, `reaching`, `equivalent`, `switching`, `integral`).
pub trait Law<T: RealField + Copy, const N: usize> {
    /// Display name ("MSTFLTDC", "STSMC", ...).
    const NAME: &'static str;
    /// Whether the shell must run time-delay estimation and pass `ĥ`.
    const USES_TDE: bool;
    /// Whether `command` writes all five breakdown fields (`s`, `reaching`, `equivalent`,
    /// `switching`, `integral`) at every call. Then [`Controller::step_into`] does not clear
    /// the caller's `Output` first (a 504-byte store for `f64, N = 7`). Default `false`: the
    /// shell clears it to [`Output::zeros`], and a law writes only the fields it has.
    const FILLS_BREAKDOWN: bool = false;
    /// The outer loop at one sample.
    fn command(&mut self, input: &LawInput<'_, T, N>, out: &mut Output<T, N>) -> Command<T, N>;
    /// Clears the law's internal state (integrals).
    fn reset(&mut self);
}

/// A controller: an outer-loop law `L`, a nominal model `M`, the shared configuration and
/// the explicit state (TDE history, rate-limit memory, fault latch).
#[derive(Clone, Debug)]
pub struct Controller<T: RealField + Copy, const N: usize, L: Law<T, N>, M: NominalModel<T, N>> {
    law: L,
    nominal: M,
    config: Config<T, N>,
    // --- state (cleared by reset) ---
    /// `q̇` of the last accepted sample (rad/s): the backward difference of time-delay
    /// estimation, and the supervision's memory of that frame's velocity (its position is the
    /// monitor's `accepted_q`) for the stale-frame check.
    prev_qd: Option<SVector<T, N>>,
    /// Realised accelerations `v_{k−1}, …, v_{k−2−d}` (rad/s²), a ring over the first
    /// `d + 2` slots: `v_ring[v_head]` is `v_{k−1}`, `v_ring[(v_head + span − j) % span]`
    /// is `v_{k−1−j}` (`span = d + 2`). Zero before the first step (no torque acted before
    /// the start).
    v_ring: [SVector<T, N>; V_RING],
    v_head: usize,
    /// `d + 2`, the ring's span (`d` = [`Config::actuation_delay_samples`], fixed at
    /// construction), so the step does not recompute it.
    span: usize,
    h_hat: SVector<T, N>,
    prev_tau: SVector<T, N>,
    fault: Option<Fault>,
    safe_tau: SVector<T, N>,
    monitor: Monitor<T, N>,
    // --- derived from the configuration at construction ---
    /// The bounds of the fast input check, derived from [`Config::limits`]: positions
    /// (measured and desired) in `[q_min, q_max]`; velocities (measured and desired) and the
    /// desired acceleration by magnitude, `|q̇ᵢ| ≤ qd_hiᵢ` and `|q̈_dᵢ| ≤ qdd_hiᵢ`, where `qd_hi`,
    /// `qdd_hi` are `qd_max`, `qdd_max` with `+∞` replaced by the largest finite value, so that
    /// the check alone rejects NaN and ±∞. `|x| ≤ h` is exactly `−h ≤ x ≤ h` for every `x`
    /// and `h` (NaN included: both false), with one compare instead of two.
    q_lo: SVector<T, N>,
    /// See `q_lo`.
    q_hi: SVector<T, N>,
    /// See `q_lo`.
    qd_hi: SVector<T, N>,
    /// See `q_lo`.
    qdd_hi: SVector<T, N>,
    /// `tau_max` with `+∞` replaced by the largest finite value, the saturation's bound: the
    /// same torque for every finite command (none exceeds it), and a finite torque for every
    /// command that is not NaN, so that a torque equal to its command is finite (the step's
    /// fast path tests only that equality).
    tau_hi: SVector<T, N>,
    /// Whether [`Supervision::max_following_error_rad`] is finite (the check is on).
    follow_check: bool,
}

impl<T: RealField + Copy, const N: usize, L: Law<T, N>, M: NominalModel<T, N>> Controller<T, N, L, M> {
    /// Builds a controller from a law, a nominal and a validated configuration.
    pub fn with_law(law: L, nominal: M, config: Config<T, N>) -> Result<Self, GainError> {
        config.validate()?;
        let finite_cap = |v: &SVector<T, N>| match T::max_value() {
            Some(big) => v.map(|x| if x > big { big } else { x }),
            None => *v,
        };
        Ok(Self {
            q_lo: config.limits.q_min,
            q_hi: config.limits.q_max,
            qd_hi: finite_cap(&config.limits.qd_max),
            qdd_hi: finite_cap(&config.limits.qdd_max),
            tau_hi: finite_cap(&config.limits.tau_max),
            follow_check: config.supervision.max_following_error_rad.is_finite(),
            law,
            nominal,
            config,
            prev_qd: None,
            v_ring: [SVector::zeros(); V_RING],
            v_head: 0,
            span: config.actuation_delay_samples.min(MAX_ACTUATION_DELAY) + 2,
            h_hat: SVector::zeros(),
            prev_tau: SVector::zeros(),
            fault: None,
            safe_tau: SVector::zeros(),
            monitor: Monitor::new(),
        })
    }

    /// The law (gains and integral state).
    pub fn law(&self) -> &L {
        &self.law
    }
    /// The nominal model.
    pub fn nominal(&self) -> &M {
        &self.nominal
    }
    /// Mutable access to the nominal model (e.g. to update a payload).
    pub fn nominal_mut(&mut self) -> &mut M {
        &mut self.nominal
    }
    /// The configuration.
    pub fn config(&self) -> &Config<T, N> {
        &self.config
    }
    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }
    /// Law name.
    pub fn name(&self) -> &'static str {
        L::NAME
    }

    /// Clears all state: TDE history (`ĥ = 0` at the next sample, the realised-acceleration
    /// history zero), the law's integrals,
    /// the rate-limit memory (the next torque is rate-limited from zero) and the fault latch.
    pub fn reset(&mut self) {
        self.law.reset();
        self.prev_qd = None;
        self.v_ring = [SVector::zeros(); V_RING];
        self.v_head = 0;
        self.h_hat = SVector::zeros();
        self.prev_tau = SVector::zeros();
        self.fault = None;
        self.safe_tau = SVector::zeros();
        self.monitor = Monitor::new();
    }

    /// One control step at period `dt` (s). Never panics, never allocates; every torque it
    /// returns, `Ok` or `Err`, is finite.
    ///
    /// On a rejected input the fault is latched and `Err` carries the safe torque
    /// ([`SafeTorque`]); every later call returns `Err` with [`FaultKind::Latched`] and the
    /// same safe torque until [`Controller::reset`].
    ///
    /// Returns the breakdown by value (`9·N` scalars: 504 bytes for `f64, N = 7`); a
    /// real-time loop that keeps one [`Output`] and lets the step fill it in place, without
    /// that copy, calls [`Controller::step_into`] — the same computation, bit for bit.
    pub fn step(&mut self, meas: &Measurement<T, N>, reference: &Reference<T, N>, dt: T) -> Result<Output<T, N>, StepError<T, N>> {
        let mut out = Output::zeros();
        self.step_fresh(meas, reference, dt, &mut out)?;
        Ok(out)
    }

    /// [`Controller::step`] writing the breakdown into caller-owned storage `out` instead of
    /// returning it (no 504-byte copy per step for `f64, N = 7`). Every field of `out` is
    /// overwritten on `Ok`; on `Err` its content is unspecified (partly this step's terms)
    /// and the torque to apply is the safe torque in the error.
    pub fn step_into(&mut self, meas: &Measurement<T, N>, reference: &Reference<T, N>, dt: T, out: &mut Output<T, N>) -> Result<(), StepError<T, N>> {
        if L::FILLS_BREAKDOWN {
            out.event = None;
        } else {
            *out = Output::zeros();
        }
        self.step_fresh(meas, reference, dt, out)
    }

    /// The step, into an `out` whose `event` is `None` and whose breakdown fields hold
    /// [`Output::zeros`] unless the law fills them all ([`Law::FILLS_BREAKDOWN`]); the shell
    /// writes `h_hat`, `v`, `tau_unsat` and `tau` itself. Inlined into both entry points so
    /// each clears `out` at most once.
    #[inline(always)]
    fn step_fresh(&mut self, meas: &Measurement<T, N>, reference: &Reference<T, N>, dt: T, out: &mut Output<T, N>) -> Result<(), StepError<T, N>> {
        if let Some(f) = self.fault {
            return Err(StepError { fault: Fault { kind: FaultKind::Latched, ..f }, tau: self.safe_tau });
        }
        if let Err(fault) = self.check_inputs(meas, reference, dt) {
            return Err(self.latch(fault));
        }
        // Supervision over time (module `supervision`): a rejected sample holds the previous
        // torque; too many events in a row latch.
        let sup = self.config.supervision;
        let late = match self.monitor.judge(&sup, &meas.q, &meas.qd, dt, &self.qd_hi, self.prev_qd.as_ref()) {
            Verdict::Reject(f) => {
                if self.count_event() {
                    return Err(self.latch(f));
                }
                if L::FILLS_BREAKDOWN {
                    *out = Output::zeros();
                }
                out.tau = self.prev_tau;
                out.event = Some(f);
                return Ok(());
            }
            Verdict::Accept { late } => late,
        };
        if late {
            let f = Fault { signal: Signal::Dt, joint: None, kind: FaultKind::Late };
            if self.count_event() {
                return Err(self.latch(f));
            }
            out.event = Some(f);
        } else {
            self.monitor.events = 0;
        }
        let e = meas.q - reference.q;
        let fe_max = sup.max_following_error_rad;
        // `e` is finite (both positions passed the range check), so the check can only fail
        // for a finite limit: with the default `+∞` it is skipped.
        let mut fe_ok = true;
        if self.follow_check {
            for i in 0..N {
                fe_ok &= e[i].abs() <= fe_max;
            }
        }
        if !fe_ok {
            let j = (0..N).find(|&i| !(e[i].abs() <= fe_max)).unwrap_or(0);
            return Err(self.latch(Fault { signal: Signal::TrackingError, joint: Some(j as u8), kind: FaultKind::OutOfRange }));
        }
        // The time since the last accepted sample: `dt` itself unless samples were rejected.
        // TDE and the law's integrals span it; the rate limit does not: the held torque was
        // commanded at every rejected sample, so this command's change is over `dt` alone.
        let dt_command = dt;
        let dt = self.monitor.accept(&meas.q, dt);

        // Time-delay estimation, eq. (17), with the backward-difference acceleration, paired
        // with the command whose torque produced it (`v_{k−1−d}`).
        let span = self.span;
        // `ĥ` in a local, stored to the state and the breakdown once each, and handed to the
        // law from registers rather than re-read from `out`.
        let h_hat = if L::USES_TDE {
            if let Some(prev_qd) = self.prev_qd {
                // v_{k−1−d} and v_{k−2−d}.
                let v_d = self.v_ring[ring_add(self.v_head, 2, span)];
                let v_acting = match self.config.tde_velocity {
                    TdeVelocity::Sampled => v_d,
                    TdeVelocity::PositionDifference => (v_d + self.v_ring[ring_add(self.v_head, 1, span)]) * c::<T>(0.5),
                };
                let raw = (meas.qd - prev_qd) * (T::one() / dt) - v_acting;
                self.h_hat = if self.config.tde_cutoff_hz > T::zero() {
                    let tau_f = T::one() / (c::<T>(2.0) * T::pi() * self.config.tde_cutoff_hz);
                    let a = dt / (dt + tau_f);
                    self.h_hat + (raw - self.h_hat) * a
                } else {
                    raw
                };
            }
            self.h_hat
        } else {
            SVector::zeros()
        };
        if L::USES_TDE || L::FILLS_BREAKDOWN {
            out.h_hat = h_hat;
        }
        let input = LawInput {
            meas,
            reference,
            e,
            ed: meas.qd - reference.qd,
            h_hat,
            dt,
            integral_max: &self.config.limits.integral_max,
        };
        let command = self.law.command(&input, out);
        let (tau_unsat, v_cmd) = match command {
            Command::Acceleration(v) => (self.nominal.torque(&meas.q, &meas.qd, &v), Some(v)),
            Command::TorquePlusGravity(tau_fb) => (tau_fb + self.nominal.gravity(&meas.q), None),
        };
        let tau = self.saturate(&tau_unsat, dt_command);
        // The acceleration realised by the applied torque (step 6 above).
        // When nothing saturated, `v` is the command itself, and the command's torque is finite:
        // the saturated torque is finite for every command but NaN (its bound `tau_hi` is), and
        // NaN equals nothing; so the finiteness check of the command's torque and of the
        // realised acceleration (whose fallback would be the command too) are both on the other
        // path. There a realised acceleration that is not finite falls back to the command (or
        // zero, for a torque law).
        let v = match v_cmd {
            Some(v) if all_equal(&tau, &tau_unsat) => v,
            _ => {
                if let Some(j) = first_non_finite(&tau_unsat) {
                    return Err(self.latch(Fault { signal: Signal::Nominal, joint: Some(j), kind: FaultKind::NonFinite }));
                }
                let realised = self.nominal.acceleration(&meas.q, &meas.qd, &tau);
                if first_non_finite(&realised).is_some() { v_cmd.unwrap_or_else(SVector::zeros) } else { realised }
            }
        };
        self.prev_qd = Some(meas.qd);
        self.v_head = ring_add(self.v_head, 1, span);
        self.v_ring[self.v_head] = v;
        self.prev_tau = tau;
        out.v = v;
        out.tau_unsat = tau_unsat;
        out.tau = tau;
        Ok(())
    }

    /// Counts an event; true when it is one too many ([`Supervision::max_consecutive_events`]).
    fn count_event(&mut self) -> bool {
        self.monitor.events = self.monitor.events.saturating_add(1);
        self.monitor.events >= self.config.supervision.max_consecutive_events
    }

    #[inline(always)]
    fn saturate(&self, tau: &SVector<T, N>, dt: T) -> SVector<T, N> {
        let lim = &self.config.limits;
        // No branch on a disabled rate limit: `tau_rate_max = +∞` makes `step = +∞` and the
        // window `[p − ∞, p + ∞]`, which leaves `t` as it is (`p` is finite: a torque this
        // step returned; `dt` is finite and > 0, so `step` is never NaN). Whole-vector
        // selects: no branch per joint. The bound is `tau_hi` (`tau_max` capped finite), so the
        // result is finite unless `tau` has a NaN, which stays NaN.
        let limited = tau.zip_map(&self.tau_hi, |t, max| clamp(t, -max, max));
        let step = lim.tau_rate_max * dt;
        limited.zip_zip_map(&self.prev_tau, &step, |t, p, step| clamp(t, p - step, p + step))
    }

    /// The input checks. The common case (everything valid) is one branch-free pass per
    /// signal ([`all_in`] for positions, [`all_abs_within`] for the symmetric bounds), the
    /// signals joined by `&&`: the only branches leave on a bad input, so they are taken only
    /// then. Only when a check fails does the per-signal, per-joint pass below run to name the
    /// first offending signal and joint.
    #[inline(always)]
    fn check_inputs(&self, meas: &Measurement<T, N>, r: &Reference<T, N>, dt: T) -> Result<(), Fault> {
        let lim = &self.config.limits;
        // Every bound is finite (`q_min`, `q_max`, `dt_max` by validation, the others capped
        // at construction), so `lo ≤ x ≤ hi` and `|x| ≤ hi` are false for NaN and ±∞ too.
        let ok = (dt > T::zero())
            && (dt <= lim.dt_max)
            && all_in(&meas.q, &self.q_lo, &self.q_hi)
            && all_abs_within(&meas.qd, &self.qd_hi)
            && all_in(&r.q, &self.q_lo, &self.q_hi)
            && all_abs_within(&r.qd, &self.qd_hi)
            && all_abs_within(&r.qdd, &self.qdd_hi);
        if ok {
            return Ok(());
        }
        self.find_bad_input(meas, r, dt)
    }

    #[cold]
    #[inline(never)]
    fn find_bad_input(&self, meas: &Measurement<T, N>, r: &Reference<T, N>, dt: T) -> Result<(), Fault> {
        let lim = &self.config.limits;
        if !dt.is_finite() {
            return Err(Fault { signal: Signal::Dt, joint: None, kind: FaultKind::NonFinite });
        }
        if !(dt > T::zero() && dt <= lim.dt_max) {
            return Err(Fault { signal: Signal::Dt, joint: None, kind: FaultKind::OutOfRange });
        }
        let range = |v: &SVector<T, N>, signal, lo: &SVector<T, N>, hi: &SVector<T, N>| -> Result<(), Fault> {
            for i in 0..N {
                let x = v[i];
                let kind = if !x.is_finite() {
                    FaultKind::NonFinite
                } else if x < lo[i] || x > hi[i] {
                    FaultKind::OutOfRange
                } else {
                    continue;
                };
                return Err(Fault { signal, joint: Some(i as u8), kind });
            }
            Ok(())
        };
        let (qd_lo, qdd_lo) = (-lim.qd_max, -lim.qdd_max);
        range(&meas.q, Signal::Position, &lim.q_min, &lim.q_max)?;
        range(&meas.qd, Signal::Velocity, &qd_lo, &lim.qd_max)?;
        range(&r.q, Signal::DesiredPosition, &lim.q_min, &lim.q_max)?;
        range(&r.qd, Signal::DesiredVelocity, &qd_lo, &lim.qd_max)?;
        range(&r.qdd, Signal::DesiredAcceleration, &qdd_lo, &lim.qdd_max)?;
        Ok(())
    }

    fn latch(&mut self, fault: Fault) -> StepError<T, N> {
        self.fault = Some(fault);
        let mut tau = SVector::zeros();
        if let (SafeTorque::HoldGravity, Some(&q)) = (self.config.safe_torque, self.monitor.accepted_q()) {
            let g = self.nominal.gravity(&q);
            if first_non_finite(&g).is_none() {
                let lim = &self.config.limits;
                for i in 0..N {
                    tau[i] = clamp(g[i], -lim.tau_max[i], lim.tau_max[i]);
                }
            }
        }
        self.safe_tau = tau;
        StepError { fault, tau }
    }
}

/// Whether every `|vᵢ| ≤ hiᵢ` (false for NaN; for ±∞ when the bounds are finite): exactly
/// `−hiᵢ ≤ vᵢ ≤ hiᵢ` with one compare per entry; non-short-circuiting, as [`all_in`].
#[inline(always)]
fn all_abs_within<T: RealField + Copy, const N: usize>(v: &SVector<T, N>, hi: &SVector<T, N>) -> bool {
    let mut ok = true;
    for i in 0..N {
        ok &= v[i].abs() <= hi[i];
    }
    ok
}

/// `a == b` entry by entry (IEEE equality: `−0 = 0`, NaN equal to nothing), as one
/// non-short-circuiting pass rather than the iterator's early exits.
#[inline(always)]
fn all_equal<T: RealField + Copy, const N: usize>(a: &SVector<T, N>, b: &SVector<T, N>) -> bool {
    let mut same = true;
    for i in 0..N {
        same &= a[i] == b[i];
    }
    same
}

/// Whether every `vᵢ` is in `[loᵢ, hiᵢ]` (false for NaN; for ±∞ when the bounds are
/// finite): non-short-circuiting `&` over all joints, so the compiler emits straight-line
/// compares, not one branch each.
#[inline(always)]
fn all_in<T: RealField + Copy, const N: usize>(v: &SVector<T, N>, lo: &SVector<T, N>, hi: &SVector<T, N>) -> bool {
    let mut ok = true;
    for i in 0..N {
        ok &= (v[i] >= lo[i]) & (v[i] <= hi[i]);
    }
    ok
}

/// `(i + k) mod span` for `i < span` and `k ≤ span` (the ring index `v_head` plus 1 or 2, with
/// `2 ≤ span = d + 2 ≤ V_RING`): one compare-and-subtract instead of an integer division,
/// which costs 10–40 cycles and sits on the path from the TDE history to the torque. The
/// result is capped at `V_RING − 1` (a compare and a conditional move; the cap never binds
/// under the invariants above) so that an index is never out of bounds and the ring accesses
/// need no bounds-check branch.
#[inline(always)]
fn ring_add(i: usize, k: usize, span: usize) -> usize {
    let j = i + k;
    let j = if j >= span { j - span } else { j };
    j.min(V_RING - 1)
}

/// The first non-finite entry; the all-finite case is one branch-free pass.
///
/// The pass tests `x − x == 0`, true exactly for finite `x` (`∞ − ∞` and `NaN − NaN` are
/// NaN; the compiler may not fold `x − x` without fast-math), so it compiles to a vector
/// subtract and compare where `is_finite` (a bit test on the integer representation) moves
/// each entry to an integer register first.
#[inline(always)]
#[allow(clippy::eq_op)] // `x − x` on purpose: the finiteness test above
fn first_non_finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> Option<u8> {
    let mut all = true;
    for i in 0..N {
        all &= v[i] - v[i] == T::zero();
    }
    if all { None } else { (0..N).find(|&i| !v[i].is_finite()).map(|i| i as u8) }
}

/// Object-safe view of any controller, for code that picks the law at run time (the
/// simulator, the bindings).
pub trait Control<T: RealField + Copy, const N: usize> {
    /// See [`Controller::step`].
    fn step(&mut self, meas: &Measurement<T, N>, reference: &Reference<T, N>, dt: T) -> Result<Output<T, N>, StepError<T, N>>;
    /// See [`Controller::step_into`].
    fn step_into(&mut self, meas: &Measurement<T, N>, reference: &Reference<T, N>, dt: T, out: &mut Output<T, N>) -> Result<(), StepError<T, N>> {
        *out = self.step(meas, reference, dt)?;
        Ok(())
    }
    /// See [`Controller::reset`].
    fn reset(&mut self);
    /// Law name.
    fn name(&self) -> &'static str;
    /// The latched fault, if any.
    fn fault(&self) -> Option<Fault>;
}

impl<T: RealField + Copy, const N: usize, L: Law<T, N>, M: NominalModel<T, N>> Control<T, N> for Controller<T, N, L, M> {
    fn step(&mut self, meas: &Measurement<T, N>, reference: &Reference<T, N>, dt: T) -> Result<Output<T, N>, StepError<T, N>> {
        Controller::step(self, meas, reference, dt)
    }
    fn step_into(&mut self, meas: &Measurement<T, N>, reference: &Reference<T, N>, dt: T, out: &mut Output<T, N>) -> Result<(), StepError<T, N>> {
        Controller::step_into(self, meas, reference, dt, out)
    }
    fn reset(&mut self) {
        Controller::reset(self)
    }
    fn name(&self) -> &'static str {
        L::NAME
    }
    fn fault(&self) -> Option<Fault> {
        self.fault
    }
}
