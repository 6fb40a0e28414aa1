//! Errors: invalid configuration ([`GainError`]) and run-time faults ([`Fault`]).

use core::fmt;

/// A configuration value (gain, limit, nominal parameter) that was rejected at construction.
///
/// Names the parameter and, for per-joint parameters, the joint (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GainError {
    /// Name of the parameter, as spelled in the gains struct (e.g. `"lambda1"`).
    pub parameter: &'static str,
    /// Joint index (0-based) for per-joint parameters; `None` for scalars.
    pub joint: Option<u8>,
    /// What the parameter must satisfy.
    pub reason: &'static str,
}

impl fmt::Display for GainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.joint {
            Some(j) => write!(f, "invalid {} for joint {}: {}", self.parameter, j, self.reason),
            None => write!(f, "invalid {}: {}", self.parameter, self.reason),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for GainError {}

/// The input signal a [`Fault`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    /// Measured joint position `q` (rad).
    Position,
    /// Measured joint velocity `q̇` (rad/s).
    Velocity,
    /// Desired joint position `q_d` (rad).
    DesiredPosition,
    /// Desired joint velocity `q̇_d` (rad/s).
    DesiredVelocity,
    /// Desired joint acceleration `q̈_d` (rad/s²).
    DesiredAcceleration,
    /// The control period `dt` (s).
    Dt,
    /// The nominal model returned a non-finite torque or acceleration.
    Nominal,
    /// The tracking error `q − q_d` (rad), against the following-error limit
    /// ([`crate::Supervision::max_following_error_rad`]).
    TrackingError,
}

impl Signal {
    /// The signal's name with its symbol and unit, as used in messages.
    pub const fn name(self) -> &'static str {
        match self {
            Signal::Position => "position q (rad)",
            Signal::Velocity => "velocity qd (rad/s)",
            Signal::DesiredPosition => "desired position q_d (rad)",
            Signal::DesiredVelocity => "desired velocity qd_d (rad/s)",
            Signal::DesiredAcceleration => "desired acceleration qdd_d (rad/s^2)",
            Signal::Dt => "control period dt (s)",
            Signal::Nominal => "nominal model output",
            Signal::TrackingError => "tracking error q - q_d (rad)",
        }
    }
}

/// Why a signal was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaultKind {
    /// NaN or ±∞.
    NonFinite,
    /// Finite but outside the configured sanity bound ([`crate::Limits`], or the
    /// following-error limit for [`Signal::TrackingError`]).
    OutOfRange,
    /// The position moved further since the last accepted sample than the velocity limit
    /// allows (a spike or an encoder count jump); the sample was rejected ([`crate::Supervision`]).
    Jump,
    /// The frame repeats the previous one bit for bit while that one reported motion (stale
    /// data); the sample was rejected.
    Stale,
    /// `dt` below the supervision's window (a duplicate or early cycle); the sample was rejected.
    Early,
    /// `dt` above the supervision's window (missed cycles); the sample was used with the true
    /// elapsed time and reported.
    Late,
    /// A fault was latched by an earlier step and [`crate::Controller::reset`] has not been called.
    Latched,
}

/// A run-time fault: a rejected input. The controller latches it and outputs its safe torque
/// until reset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Fault {
    /// Which signal.
    pub signal: Signal,
    /// Which joint (0-based), when the signal is per joint.
    pub joint: Option<u8>,
    /// What was wrong with it.
    pub kind: FaultKind,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            FaultKind::NonFinite => "is not finite",
            FaultKind::OutOfRange => "is out of its sanity range",
            FaultKind::Jump => "moved further since the last accepted sample than the velocity limit allows (spike or count jump)",
            FaultKind::Stale => "repeats the previous frame while moving (stale data)",
            FaultKind::Early => "is below the supervision window (early or duplicate cycle)",
            FaultKind::Late => "is above the supervision window (missed cycles)",
            FaultKind::Latched => "fault latched earlier; call reset()",
        };
        match self.joint {
            Some(j) => write!(f, "{} of joint {} {}", self.signal.name(), j, what),
            None => write!(f, "{} {}", self.signal.name(), what),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for Fault {}
