//! Supervision of the control loop's inputs over time: the checks a single sample cannot
//! make on its own (timing, jumps, stale frames, following error) and what the controller does
//! about each ([`Supervision`]; the shell in [`crate::Controller`] applies them).
//!
//! | event | detected when (per sample `k`, period `P`, `Δt` since the last accepted sample) | reaction | recovery |
//! |---|---|---|---|
//! | early sample ([`FaultKind::Early`]) | `dt < dt_window[0]·P` | rejected, previous torque held | automatic: next sample in the window |
//! | late sample ([`FaultKind::Late`]) | `dt > dt_window[1]·P` (missed cycles) | computed normally with the true elapsed `Δt` (TDE, integrals and rate limit over `Δt`), reported | automatic |
//! | position jump ([`FaultKind::Jump`]) | `|q_k − q_acc| > q̇_max·Δt + jump_margin_rad` on a joint (a spike or an encoder count jump: impossible at the velocity limit) | rejected, previous torque held | automatic when the position is back within reach of the last accepted one |
//! | stale frame ([`FaultKind::Stale`]) | `(q_k, q̇_k)` bit-identical to the previous frame while that frame reported motion, `max|q̇| > stale_velocity_rad_s` | rejected, previous torque held | automatic: next fresh frame |
//! | persistent events | `max_consecutive_events` events (any of the four) in a row | latched: safe torque ([`crate::SafeTorque`]) | explicit [`crate::Controller::reset`] |
//! | following error ([`Signal::TrackingError`]) | `|q_k − q_d,k| > max_following_error_rad` on a joint (a stuck encoder, a dead drive, a runaway) | latched | explicit reset |
//!
//! A rejected sample does not touch the controller's state except the supervision's own
//! (its `dt` is added to the next accepted sample's `Δt`, so the TDE acceleration and the
//! integrals span the real time since the last sample they used; the torque-rate limit
//! applies over the current `dt` alone, since the held torque was the command of every
//! rejected sample). The held torque is the last
//! torque returned (already saturated and rate-limited), as a drive's zero-order hold would
//! keep it. `max_consecutive_events = 20` follows libfranka, which stops the robot after 20
//! lost packets (`franka::Robot` "communication_constraints_violation"; at 1 kHz, 20 ms; here
//! 25 ms at the paper's 1.25 ms).
//!
//! The defaults are safe for the paper's 1.25 ms loop; a loop at another rate must set
//! [`Supervision::period_s`] (a 1 kHz loop is inside the default window, a 10 kHz one is not:
//! its samples would be rejected as early).

use crate::math::c;
use crate::{Fault, FaultKind, GainError, Signal};
use nalgebra::{RealField, SVector};

/// Settings of the input supervision (module docs). Units with each field; defaults in the table
/// of [`Supervision::default`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Supervision<T: RealField + Copy> {
    /// Nominal control period `P`, s; default [`crate::PAPER_SAMPLE_PERIOD_S`] (1.25 ms).
    pub period_s: T,
    /// Accepted `dt` relative to `P`, `[lo, hi]` [–]; default `[0.5, 2.0]`: one missed cycle
    /// (`dt = 2P`) is still in the window, two are not. `[0, +∞]` disables the window.
    pub dt_window: [T; 2],
    /// Position change allowed on top of `q̇_max·Δt` between accepted samples, rad; default
    /// 0.01 rad (0.57°: above an encoder quantum and noise, below a count jump of interest).
    /// `+∞` disables the jump check.
    pub jump_margin_rad: T,
    /// A frame bit-identical to the previous one is stale when the previous one reported a
    /// speed above this [rad/s]; default 1e-3 rad/s. At rest a repeated frame is legitimate
    /// (and harmless). `+∞` disables the check.
    pub stale_velocity_rad_s: T,
    /// Largest tracking error `|q − q_d|` per joint before the controller latches, rad;
    /// default `+∞` (off: the library does not know the task); [`crate::Config::deployment`]
    /// sets 0.35 rad (20°).
    pub max_following_error_rad: T,
    /// Events (early, late, jump, stale) in a row after which the controller latches [–];
    /// default 20; at least 1.
    pub max_consecutive_events: u16,
}

impl<T: RealField + Copy> Default for Supervision<T> {
    /// | field | default |
    /// |---|---|
    /// | `period_s` | 1.25e-3 s |
    /// | `dt_window` | `[0.5, 2.0]` |
    /// | `jump_margin_rad` | 0.01 rad |
    /// | `stale_velocity_rad_s` | 1e-3 rad/s |
    /// | `max_following_error_rad` | `+∞` |
    /// | `max_consecutive_events` | 20 |
    fn default() -> Self {
        Self {
            period_s: c(crate::PAPER_SAMPLE_PERIOD_S),
            dt_window: [c(0.5), c(2.0)],
            jump_margin_rad: c(0.01),
            stale_velocity_rad_s: c(1e-3),
            max_following_error_rad: c(f64::INFINITY),
            max_consecutive_events: 20,
        }
    }
}

impl<T: RealField + Copy> Supervision<T> {
    /// The default supervision at control period `period_s` (s).
    pub fn at_period(period_s: T) -> Self {
        Self { period_s, ..Self::default() }
    }

    /// Checks every field, naming it on error (`"supervision.<field>"`): `0 < period_s < ∞`;
    /// `0 ≤ dt_window[0] ≤ 1 ≤ dt_window[1]` (`dt_window[1]` may be `+∞`); `jump_margin_rad`,
    /// `stale_velocity_rad_s`, `max_following_error_rad` `≥ 0` (`+∞` disables);
    /// `max_consecutive_events ≥ 1`.
    pub fn validate(&self) -> Result<(), GainError> {
        let err = |parameter, reason| Err(GainError { parameter, joint: None, reason });
        if !(self.period_s.is_finite() && self.period_s > T::zero()) {
            return err("supervision.period_s", "must be finite and > 0");
        }
        let [lo, hi] = self.dt_window;
        if !(lo.is_finite() && lo >= T::zero() && lo <= T::one()) {
            return err("supervision.dt_window", "lower bound must be in [0, 1] (relative to period_s)");
        }
        if !(hi >= T::one()) {
            return err("supervision.dt_window", "upper bound must be >= 1 (relative to period_s; +inf disables)");
        }
        if !(self.jump_margin_rad >= T::zero()) {
            return err("supervision.jump_margin_rad", "must be >= 0 (+inf disables)");
        }
        if !(self.stale_velocity_rad_s >= T::zero()) {
            return err("supervision.stale_velocity_rad_s", "must be >= 0 (+inf disables)");
        }
        if !(self.max_following_error_rad > T::zero()) {
            return err("supervision.max_following_error_rad", "must be > 0 (+inf disables)");
        }
        if self.max_consecutive_events == 0 {
            return err("supervision.max_consecutive_events", "must be >= 1");
        }
        Ok(())
    }
}

/// What the supervision decided about one sample that passed the single-sample checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Verdict {
    /// Use it; `late` when its `dt` was above the window (an event, reported).
    Accept { late: bool },
    /// Reject it and hold the previous torque.
    Reject(Fault),
}

/// The supervision's state (cleared by the controller's reset).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Monitor<T: RealField + Copy, const N: usize> {
    /// Time since the last accepted sample, excluding the current one, s.
    pub pending_dt: T,
    /// Events in a row.
    pub events: u16,
    /// The previous frame received, `(q, q̇)`, when it was rejected (`last_rejected`). When it
    /// was accepted it is the accepted frame: `accepted_q` here and the velocity the caller
    /// keeps for time-delay estimation (passed to [`Monitor::judge`]), so an accepted frame is
    /// not stored a second time. Plain fields with a flag rather than an `Option` of the pair.
    prev_q: SVector<T, N>,
    prev_qd: SVector<T, N>,
    last_rejected: bool,
    /// Position of the last accepted sample; meaningful when `has_accepted`.
    accepted_q: SVector<T, N>,
    has_accepted: bool,
}

impl<T: RealField + Copy, const N: usize> Monitor<T, N> {
    pub fn new() -> Self {
        let z = SVector::zeros();
        Self { pending_dt: T::zero(), events: 0, prev_q: z, prev_qd: z, last_rejected: false, accepted_q: z, has_accepted: false }
    }

    /// Position of the last accepted sample (the last position that passed every check),
    /// if any since the last reset.
    pub fn accepted_q(&self) -> Option<&SVector<T, N>> {
        if self.has_accepted { Some(&self.accepted_q) } else { None }
    }

    /// Judges a sample (`q`, `q̇` finite and in range, `dt > 0` checked before) against
    /// the settings; `qd_hi` is the finite velocity bound per joint, `accepted_qd` the
    /// velocity of the last accepted sample (`None` before the first). Records the frame if it
    /// is rejected; on acceptance the caller records it, with [`Monitor::accept`] (and keeps
    /// its velocity).
    #[inline(always)]
    pub fn judge(&mut self, s: &Supervision<T>, q: &SVector<T, N>, qd: &SVector<T, N>, dt: T, qd_hi: &SVector<T, N>, accepted_qd: Option<&SVector<T, N>>) -> Verdict {
        let elapsed = self.pending_dt + dt;
        let early = dt < s.dt_window[0] * s.period_s;
        let late = dt > s.dt_window[1] * s.period_s;
        // The previous frame received: the last rejected one, else the last accepted one.
        let prev = if self.last_rejected {
            Some((&self.prev_q, &self.prev_qd))
        } else {
            match (self.has_accepted, accepted_qd) {
                (true, Some(qd_a)) => Some((&self.accepted_q, qd_a)),
                _ => None,
            }
        };
        let stale = match prev {
            Some((pq, pqd)) => pq == q && pqd == qd && pqd.amax() > s.stale_velocity_rad_s,
            None => false,
        };
        let mut jump = None;
        if self.has_accepted {
            // No term is NaN (positions in range, `qd_hi` capped, `elapsed` finite and > 0, the
            // margin ≥ 0 or `+∞`), so "no jump", `|Δq| ≤ reach` on every joint, is exactly the
            // negation of "a jump", `|Δq| > reach` on some joint.
            let qa = &self.accepted_q;
            let reach = |i: usize| qd_hi[i] * elapsed + s.jump_margin_rad;
            let mut within = true;
            for i in 0..N {
                within &= (q[i] - qa[i]).abs() <= reach(i);
            }
            if !within {
                jump = (0..N).find(|&i| (q[i] - qa[i]).abs() > reach(i));
            }
        }
        let reject = if early {
            Some(Fault { signal: Signal::Dt, joint: None, kind: FaultKind::Early })
        } else if stale {
            Some(Fault { signal: Signal::Position, joint: None, kind: FaultKind::Stale })
        } else {
            jump.map(|j| Fault { signal: Signal::Position, joint: Some(j as u8), kind: FaultKind::Jump })
        };
        match reject {
            Some(f) => {
                self.pending_dt = elapsed;
                self.prev_q = *q;
                self.prev_qd = *qd;
                self.last_rejected = true;
                Verdict::Reject(f)
            }
            None => Verdict::Accept { late },
        }
    }

    /// Records an accepted sample at `q` and returns the time since the previous accepted one.
    #[inline(always)]
    pub fn accept(&mut self, q: &SVector<T, N>, dt: T) -> T {
        let elapsed = self.pending_dt + dt;
        self.pending_dt = T::zero();
        self.accepted_q = *q;
        self.has_accepted = true;
        self.last_rejected = false;
        elapsed
    }
}
