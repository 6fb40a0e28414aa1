//! Fault injection in the closed loop: what can go wrong between the plant and the controller,
//! where each fault acts, the seeded schedule of a run ([`FaultConfig`], the field
//! [`crate::RunConfig::faults`]) and what the run reports about the controller's supervision
//! ([`SupervisionLog`], [`crate::RunResult::supervision`]).
//!
//! # Where each fault acts
//!
//! One control period `k` of [`crate::run_with`] (see `closed_loop.rs`) with the injection
//! points marked:
//!
//! ```text
//! plant (q, q̇) ─ encoder ─[stuck, count jump]─ sensor (quantise, q̇ by difference)
//!      ─[spike, dropout, q̇ noise]─ measurement ─[missed, late cycles: dt]─ controller τ_k
//!      ─ actuation delay ─[comm delay spike]─ amplifier ─[saturation, power loss]─ drive
//!      ─ link ─[spasm, payload]─ plant step over the period
//! ```
//!
//! | fault ([`Injection`]) | site | what the simulation does |
//! |---|---|---|
//! | `missed_cycles` | timing | the controller is not called for `cycles` periods; the drive holds the last torque; the next call gets the real elapsed `dt = (cycles + 1) t_s` |
//! | `late_cycles` | timing | the sample instants jitter by `U(−f t_s/2, f t_s/2)`, so `dt = t_s + j_{k+1} − j_k` spans `t_s (1 ± f)`; the controller receives the measured `dt` |
//! | `position_spike` | sensor | `q_meas[j] += amplitude` for one sample (a corrupted frame; the velocity is not touched) |
//! | `dropout` | sensor | the whole frame `(q_meas, q̇_meas)` of the sample before the window is delivered again, bit for bit, for `samples` samples (stale data) |
//! | `stuck_encoder` | encoder | joint `j`'s encoder reading freezes at its value at the window's first sample; the sensor's backward difference then reads `q̇ = 0` on it |
//! | `count_jump` | encoder | a permanent offset of `counts` encoder counts (`counts · 2π / counts_per_rev` rad) on joint `j` from the onset on; the backward difference sees it once |
//! | `velocity_noise` | sensor | white Gaussian noise of `std_rad_s` on every joint's `q̇_meas` over the window |
//! | `amplifier_saturation` | actuation | the applied command is clamped at `fraction · τ_max,i` (the controller's torque limits) over the window: a reduced amplifier current limit (the drive's current reference is the command over `k_t N`, so clamping the command is clamping the current) |
//! | `power_loss` | actuation | the drive receives a zero command over the window (its current loop then decays the current) |
//! | `comm_delay` | actuation | the drive receives the command of `samples` periods earlier, on top of the profile's actuation delay, over the window; at its end it jumps to the current one (the stale frames are dropped) |
//! | `spasm` | plant | a torque `torque_nm` from the subject on joint `j` over the window, applied at the exoskeleton link (the cuff taken as rigid for this torque) |
//! | `payload` | plant | from the onset on, a point mass `mass_kg` at the tool (the hand grip of link 7); a later `payload` replaces it (0 removes it) |
//!
//! The payload is physical: at every physics substep the link plant receives the extra torque
//! `τ_p = RNEA(q, q̇, q̈′) − τ_net`, where `q̈′ = ABA′(q, q̇, τ_net)` is the forward dynamics of
//! the link model with the mass added to link 7 and `τ_net` the generalised force the link
//! plant would apply without it. On the analytic plant with the drive train (semi-implicit
//! Euler: the acceleration is evaluated once, at the substep's start) the link then moves
//! exactly as the plant with the heavier link 7 would, to rounding; on rapier it is first order
//! (the torque is held over the substep). The spasm and the payload need the drive train
//! (`RunConfig::drive`): the link plant then has no torque limit of its own, so the injected
//! torque is not clipped with the actuator's (validation names `faults.scheduled[i].kind`).
//!
//! # Timing of a fault
//!
//! A fault starts at the sample nearest `start_s` (`k₀ = round(start_s / t_s)`); a window of
//! `duration_s` covers `n = max(1, round(duration_s / t_s))` samples `k₀ .. k₀ + n` (the
//! periods that follow those samples for actuation and plant faults). `count_jump` and
//! `payload` are step changes: their window is the onset instant (its end is `k₀`). The
//! window's end is what recovery is measured from ([`ScheduledFault::end_s`]).
//!
//! # Detection, reaction, recovery
//!
//! Detection and reaction are the controller's (mstfl-core's supervision): a sample rejected
//! and the previous torque held, or reported late (`Output::event`), or a latched fault
//! (`Err`, the safe torque). The controller recovers by itself from rejected and late samples;
//! a latched fault needs an explicit `reset()`. The runner plays the operator when
//! [`FaultConfig::operator`] is set ([`Operator`]): it calls `reset()` once the controller is
//! latched, no injected fault is active, and `reset_delay_s` has passed since the last injected
//! fault ended and since the latch; then, as an operator re-enabling a robot, it brings the
//! reference back to the task from where the arm is: for `reentry_s` after the reset the
//! controller tracks the minimum-jerk blend
//!
//! ```text
//! r'(t) = q_r + σ(τ) (r(t) − q_r),   τ = (t − t_r) / reentry_s,   σ = 10τ³ − 15τ⁴ + 6τ⁵
//! ```
//!
//! (velocity and acceleration by the product rule) from the position `q_r` measured at the
//! reset (time `t_r`), so the following-error limit does not latch again at once when the arm
//! sagged under the safe torque. (`None`: a latched controller stays latched, as without faults.)
//!
//! # Clock
//!
//! With [`ControllerClock::Measured`] (required when faults are injected) the controller
//! receives the measured time since its previous call, including the profile's jitter, and the
//! sensor's backward difference divides by the measured interval between its samples (a
//! timestamped sensor, [`crate::Sensor::measure_after`]; the sensor samples every period, also
//! during missed cycles); with [`ControllerClock::Nominal`] (the default, the reproduction)
//! both use `t_s`.
//!
//! # Random faults
//!
//! [`RandomFaults`] draws one fault after another from [`standard_faults`] (seeded, the fault
//! stream of [`crate::RunSeeds`]): the next starts `U(0.5, 1.5) · mean_interval_s` after the
//! previous one ended; the joint of a joint fault is drawn uniformly; a spike's and a spasm's
//! sign is drawn; a count jump undoes the joint's offset when it has one (so offsets do not
//! accumulate over a soak) and a payload alternates between [`standard_faults`]' mass and none.
//! Nothing is stored per fault beyond the live ones: the schedule is drawn as the run goes.

use crate::error::{ConfigError, in_range, positive_upto};
use crate::loads::JointLoads;
use crate::plant::Plant;
use mstfl_core::{Fault, FaultKind, Measurement, Reference};
use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use srex_model::{Inertial, Model, Workspace, aba, rnea};
use std::cell::Cell;
use std::rc::Rc;

const N: usize = crate::config::N;
type V7 = SVector<f64, N>;

/// Most scheduled faults one [`FaultConfig`] holds.
pub const MAX_SCHEDULED_FAULTS: usize = 16;
/// Largest extra actuation delay of a `comm_delay` fault, control periods.
pub const MAX_COMM_DELAY_SAMPLES: usize = 64;
/// Longest fault window, s.
pub const MAX_FAULT_DURATION_S: f64 = 3600.0;
/// Default reset delay of the [`Operator`], s.
pub const DEFAULT_RESET_DELAY_S: f64 = 0.1;
/// Default re-entry time of the [`Operator`], s.
pub const DEFAULT_REENTRY_S: f64 = 1.0;
/// Most entries a [`SupervisionLog`] keeps ([`SupervisionLog::entries`]); later ones are counted
/// in [`SupervisionLog::entries_dropped`], so a soak's memory stays flat.
pub const MAX_LOG_ENTRIES: usize = 10_000;

/// One fault to inject (module docs: where each acts). Joints are 0-based (`3` = the elbow).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Injection {
    /// The controller is not called for `cycles` consecutive periods (`1 ..= 100 000`).
    MissedCycles {
        /// Consecutive missed calls.
        cycles: u32,
    },
    /// Sample instants jittered by `U(−f t_s/2, f t_s/2)` over the window: `dt ∈ t_s (1 ± f)`.
    LateCycles {
        /// Jitter fraction `f` of the period, in `(0, 0.9]` (the issue's ±50 %: 0.5).
        jitter_fraction: f64,
        /// Window, s, in `(0, MAX_FAULT_DURATION_S]`.
        duration_s: f64,
    },
    /// `q_meas[joint] += amplitude_rad` for one sample.
    PositionSpike {
        /// Joint, `0 ..= 6`.
        joint: usize,
        /// Spike, rad, finite, `0 < |a| <= 10`.
        amplitude_rad: f64,
    },
    /// The previous frame repeated for `samples` samples (`1 ..= 1 000 000`).
    Dropout {
        /// Stale samples.
        samples: u32,
    },
    /// Joint `joint`'s encoder reading frozen over the window.
    StuckEncoder {
        /// Joint, `0 ..= 6`.
        joint: usize,
        /// Window, s.
        duration_s: f64,
    },
    /// A permanent offset of `counts` encoder counts on joint `joint` (needs
    /// `sensor.counts_per_rev > 0`).
    CountJump {
        /// Joint, `0 ..= 6`.
        joint: usize,
        /// Counts, `0 < |counts| <= 10⁹`.
        counts: i64,
    },
    /// Gaussian noise on every joint's measured velocity over the window.
    VelocityNoise {
        /// Standard deviation, rad/s, in `(0, 100]`.
        std_rad_s: f64,
        /// Window, s.
        duration_s: f64,
    },
    /// Applied command clamped at `fraction · τ_max,i` over the window.
    AmplifierSaturation {
        /// Remaining fraction of the torque limit, in `[0, 1)`.
        fraction: f64,
        /// Window, s.
        duration_s: f64,
    },
    /// Zero command at the drive over the window.
    PowerLoss {
        /// Window, s.
        duration_s: f64,
    },
    /// Extra actuation delay over the window.
    CommDelay {
        /// Extra delay, periods, `1 ..= MAX_COMM_DELAY_SAMPLES`.
        samples: usize,
        /// Window, s.
        duration_s: f64,
    },
    /// A torque from the subject on one joint over the window (needs the drive train).
    Spasm {
        /// Joint, `0 ..= 6`.
        joint: usize,
        /// Torque, N·m, finite, `0 < |τ| <= 1000`.
        torque_nm: f64,
        /// Window, s.
        duration_s: f64,
    },
    /// A point mass at the tool from the onset on (needs the drive train).
    Payload {
        /// Mass, kg, in `[0, 50]` (0 removes an earlier payload).
        mass_kg: f64,
    },
}

/// The twelve kinds of [`Injection`], in documentation order (the bit of
/// [`StepStatus::injected`] is the index here).
pub const INJECTION_KINDS: [&str; 12] = [
    "missed_cycles",
    "late_cycles",
    "position_spike",
    "dropout",
    "stuck_encoder",
    "count_jump",
    "velocity_noise",
    "amplifier_saturation",
    "power_loss",
    "comm_delay",
    "spasm",
    "payload",
];

fn window_samples(duration_s: f64, period: f64) -> u64 {
    ((duration_s / period).round() as u64).max(1)
}

impl Injection {
    /// The kind's name ([`INJECTION_KINDS`]; the serde tag).
    pub fn kind(&self) -> &'static str {
        INJECTION_KINDS[self.kind_index()]
    }

    /// The kind's index in [`INJECTION_KINDS`].
    pub fn kind_index(&self) -> usize {
        match self {
            Self::MissedCycles { .. } => 0,
            Self::LateCycles { .. } => 1,
            Self::PositionSpike { .. } => 2,
            Self::Dropout { .. } => 3,
            Self::StuckEncoder { .. } => 4,
            Self::CountJump { .. } => 5,
            Self::VelocityNoise { .. } => 6,
            Self::AmplifierSaturation { .. } => 7,
            Self::PowerLoss { .. } => 8,
            Self::CommDelay { .. } => 9,
            Self::Spasm { .. } => 10,
            Self::Payload { .. } => 11,
        }
    }

    /// A short label with the parameters and units, e.g. `"missed cycles ×3"`,
    /// `"spasm 5 N·m on joint 3, 0.3 s"`.
    pub fn label(&self) -> String {
        match *self {
            Self::MissedCycles { cycles } => format!("missed cycles ×{cycles}"),
            Self::LateCycles { jitter_fraction, duration_s } => format!("late cycles, dt jitter ±{:.0} %, {duration_s} s", 100.0 * jitter_fraction),
            Self::PositionSpike { joint, amplitude_rad } => format!("position spike {amplitude_rad} rad on joint {joint}, 1 sample"),
            Self::Dropout { samples } => format!("dropout (stale frame) ×{samples} samples"),
            Self::StuckEncoder { joint, duration_s } => format!("stuck encoder on joint {joint}, {duration_s} s"),
            Self::CountJump { joint, counts } => format!("count jump {counts} counts on joint {joint}"),
            Self::VelocityNoise { std_rad_s, duration_s } => format!("velocity noise σ = {std_rad_s} rad/s, {duration_s} s"),
            Self::AmplifierSaturation { fraction, duration_s } => format!("amplifier limit {:.0} % of τ_max, {duration_s} s", 100.0 * fraction),
            Self::PowerLoss { duration_s } => format!("power loss, {duration_s} s"),
            Self::CommDelay { samples, duration_s } => format!("comm delay +{samples} samples, {duration_s} s"),
            Self::Spasm { joint, torque_nm, duration_s } => format!("spasm {torque_nm} N·m on joint {joint}, {duration_s} s"),
            Self::Payload { mass_kg } => format!("payload {mass_kg} kg at the tool"),
        }
    }

    /// Samples the fault is active for at control period `period` (s; module docs); `0` for
    /// the step changes `count_jump` and `payload`.
    pub fn window_samples(&self, period: f64) -> u64 {
        match *self {
            Self::MissedCycles { cycles } => cycles as u64,
            Self::PositionSpike { .. } => 1,
            Self::Dropout { samples } => samples as u64,
            Self::CountJump { .. } | Self::Payload { .. } => 0,
            Self::LateCycles { duration_s, .. }
            | Self::StuckEncoder { duration_s, .. }
            | Self::VelocityNoise { duration_s, .. }
            | Self::AmplifierSaturation { duration_s, .. }
            | Self::PowerLoss { duration_s }
            | Self::CommDelay { duration_s, .. }
            | Self::Spasm { duration_s, .. } => window_samples(duration_s, period),
        }
    }

    /// Whether the fault acts on the link plant (`spasm`, `payload`: they need the drive train).
    pub fn acts_on_plant(&self) -> bool {
        matches!(self, Self::Spasm { .. } | Self::Payload { .. })
    }

    /// Checks the parameters (ranges in the variants' docs); errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let joint = |j: usize| if j < N { Ok(()) } else { Err(ConfigError::new("joint", format!("must be in 0 ..= {} (got {j})", N - 1))) };
        let duration = |d: f64| positive_upto("duration_s", d, MAX_FAULT_DURATION_S);
        let nonzero = |field: &str, x: f64, hi: f64| {
            if x.is_finite() && x != 0.0 && x.abs() <= hi { Ok(()) } else { Err(ConfigError::new(field, format!("must be finite, non-zero and at most {hi} in magnitude (got {x})"))) }
        };
        match *self {
            Self::MissedCycles { cycles } => {
                if !(1..=100_000).contains(&cycles) {
                    return Err(ConfigError::new("cycles", format!("must be in 1 ..= 100000 (got {cycles})")));
                }
                Ok(())
            }
            Self::LateCycles { jitter_fraction, duration_s } => {
                positive_upto("jitter_fraction", jitter_fraction, 0.9)?;
                duration(duration_s)
            }
            Self::PositionSpike { joint: j, amplitude_rad } => {
                joint(j)?;
                nonzero("amplitude_rad", amplitude_rad, 10.0)
            }
            Self::Dropout { samples } => {
                if !(1..=1_000_000).contains(&samples) {
                    return Err(ConfigError::new("samples", format!("must be in 1 ..= 1000000 (got {samples})")));
                }
                Ok(())
            }
            Self::StuckEncoder { joint: j, duration_s } => {
                joint(j)?;
                duration(duration_s)
            }
            Self::CountJump { joint: j, counts } => {
                joint(j)?;
                if counts == 0 || counts.unsigned_abs() > 1_000_000_000 {
                    return Err(ConfigError::new("counts", format!("must be non-zero and at most 1e9 in magnitude (got {counts})")));
                }
                Ok(())
            }
            Self::VelocityNoise { std_rad_s, duration_s } => {
                positive_upto("std_rad_s", std_rad_s, 100.0)?;
                duration(duration_s)
            }
            Self::AmplifierSaturation { fraction, duration_s } => {
                crate::error::fraction("fraction", fraction)?;
                duration(duration_s)
            }
            Self::PowerLoss { duration_s } => duration(duration_s),
            Self::CommDelay { samples, duration_s } => {
                if !(1..=MAX_COMM_DELAY_SAMPLES).contains(&samples) {
                    return Err(ConfigError::new("samples", format!("must be in 1 ..= {MAX_COMM_DELAY_SAMPLES} (got {samples})")));
                }
                duration(duration_s)
            }
            Self::Spasm { joint: j, torque_nm, duration_s } => {
                joint(j)?;
                nonzero("torque_nm", torque_nm, 1000.0)?;
                duration(duration_s)
            }
            Self::Payload { mass_kg } => in_range("mass_kg", mass_kg, 0.0, 50.0),
        }
    }
}

/// The representative fault of each kind on the SREx (the `mstfl faults` campaign and
/// [`RandomFaults`]), joint faults on the elbow (joint 3). Severities, with the SREx's numbers
/// (`t_s` = 1.25 ms, 200 000 encoder counts per joint revolution, the deployment configuration's
/// `q̇_max` = 1.5 × 2 rad/s = 3 rad/s and jump margin 0.01 rad,
/// `τ_max` = 40/40/20/20/5/5/5 N·m):
///
/// | fault | severity | why |
/// |---|---|---|
/// | missed cycles | 3 (`dt` = 5 ms), 40 (51 ms) | inside and far outside a 20-packet budget |
/// | late cycles | ±50 % for 1 s | the issue's jitter |
/// | position spike | 0.1 rad, one sample | 7× the jump threshold `q̇_max t_s + 0.01 rad` = 0.014 rad |
/// | dropout | 10 and 40 samples | below and above 20 events in a row |
/// | stuck encoder | 0.2 s | |
/// | count jump | 1000 counts (0.031 rad, 1.8°) | 2.3× the jump threshold |
/// | velocity noise | σ = 0.2 rad/s for 0.5 s | 8× the velocity quantum `2π/(200 000 t_s)` = 0.025 rad/s |
/// | amplifier saturation | 25 % of `τ_max` for 0.5 s | below the shoulder's gravity load |
/// | power loss | 0.1 s | |
/// | comm delay | +8 samples (10 ms) for 0.2 s | |
/// | spasm | 5 N·m on the elbow for 0.3 s | the sheet's spastic catch saturates at 5 N·m (§5.4) |
/// | payload | 1 kg at the tool | an object in the hand |
pub fn standard_faults() -> [Injection; 14] {
    const ELBOW: usize = 3;
    [
        Injection::MissedCycles { cycles: 3 },
        Injection::MissedCycles { cycles: 40 },
        Injection::LateCycles { jitter_fraction: 0.5, duration_s: 1.0 },
        Injection::PositionSpike { joint: ELBOW, amplitude_rad: 0.1 },
        Injection::Dropout { samples: 10 },
        Injection::Dropout { samples: 40 },
        Injection::StuckEncoder { joint: ELBOW, duration_s: 0.2 },
        Injection::CountJump { joint: ELBOW, counts: 1000 },
        Injection::VelocityNoise { std_rad_s: 0.2, duration_s: 0.5 },
        Injection::AmplifierSaturation { fraction: 0.25, duration_s: 0.5 },
        Injection::PowerLoss { duration_s: 0.1 },
        Injection::CommDelay { samples: 8, duration_s: 0.2 },
        Injection::Spasm { joint: ELBOW, torque_nm: 5.0, duration_s: 0.3 },
        Injection::Payload { mass_kg: 1.0 },
    ]
}

/// A fault at a time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScheduledFault {
    /// Onset, s, in `[0, 10⁵]` (module docs: the nearest sample).
    pub start_s: f64,
    /// What (its `kind` and parameters are flattened into this object in JSON).
    #[serde(flatten)]
    pub injection: Injection,
}

impl ScheduledFault {
    /// `injection` at `start_s`.
    pub fn new(start_s: f64, injection: Injection) -> Self {
        Self { start_s, injection }
    }

    /// The onset sample `round(start_s / period)`.
    pub fn start_sample(&self, period: f64) -> u64 {
        (self.start_s / period).round() as u64
    }

    /// The end of the window, s: `(k₀ + n) · period` (module docs; the onset for step changes).
    pub fn end_s(&self, period: f64) -> f64 {
        (self.start_sample(period) + self.injection.window_samples(period)) as f64 * period
    }

    /// The onset as sampled, `k₀ · period`, s.
    pub fn onset_s(&self, period: f64) -> f64 {
        self.start_sample(period) as f64 * period
    }
}

/// Up to [`MAX_SCHEDULED_FAULTS`] scheduled faults, in a fixed-size array so [`crate::RunConfig`]
/// stays `Copy`; serialised as a JSON list.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FaultList {
    items: [Option<ScheduledFault>; MAX_SCHEDULED_FAULTS],
}

impl FaultList {
    /// The list of `faults`; an error on `scheduled` when there are more than
    /// [`MAX_SCHEDULED_FAULTS`].
    pub fn new(faults: &[ScheduledFault]) -> Result<Self, ConfigError> {
        if faults.len() > MAX_SCHEDULED_FAULTS {
            return Err(ConfigError::new("scheduled", format!("holds at most {MAX_SCHEDULED_FAULTS} faults (got {})", faults.len())));
        }
        let mut items = [None; MAX_SCHEDULED_FAULTS];
        for (slot, f) in items.iter_mut().zip(faults) {
            *slot = Some(*f);
        }
        Ok(Self { items })
    }

    /// The faults, in order.
    pub fn iter(&self) -> impl Iterator<Item = &ScheduledFault> {
        self.items.iter().flatten()
    }

    /// Number of faults.
    pub fn len(&self) -> usize {
        self.iter().count()
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.items.iter().all(Option::is_none)
    }
}

impl Serialize for FaultList {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

impl<'de> Deserialize<'de> for FaultList {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<ScheduledFault>::deserialize(d)?;
        Self::new(&v).map_err(serde::de::Error::custom)
    }
}

/// What `dt` the controller receives (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerClock {
    /// The nominal period `t_s` (the reproduction; existing runs are bit-for-bit unchanged).
    #[default]
    Nominal,
    /// The measured time since the previous controller call (required with faults).
    Measured,
}

/// Faults drawn at random over the run (module docs: [`standard_faults`], one after another).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RandomFaults {
    /// Mean gap between the end of one fault and the onset of the next, s, in `[0.01, 10⁴]`.
    pub mean_interval_s: f64,
    /// Onset of the first fault at the earliest, s, in `[0, 10⁵]`.
    pub start_s: f64,
}

/// The faults of a run: [`crate::RunConfig::faults`]. Default: none, nominal clock, no
/// operator (existing runs are unchanged bit for bit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultConfig {
    /// The controller's `dt`; must be [`ControllerClock::Measured`] when faults are injected.
    pub clock: ControllerClock,
    /// Faults at given times.
    pub scheduled: FaultList,
    /// Faults at random times.
    pub random: Option<RandomFaults>,
    /// The operator the runner plays (module docs); `None`: a latched controller stays latched.
    pub operator: Option<Operator>,
}

/// The operator who resets a latched controller and brings the reference back to the task
/// (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Operator {
    /// Wait after the last injected fault ended and after the latch, s, in `[0, 3600]`.
    /// Default [`DEFAULT_RESET_DELAY_S`].
    pub reset_delay_s: f64,
    /// Re-entry blend after the reset, s, in `[0, 60]` (`0`: the task at once). Default
    /// [`DEFAULT_REENTRY_S`].
    pub reentry_s: f64,
}

impl Default for Operator {
    fn default() -> Self {
        Self { reset_delay_s: DEFAULT_RESET_DELAY_S, reentry_s: DEFAULT_REENTRY_S }
    }
}

impl Operator {
    /// The reference the controller tracks `since_s` after a reset at measured position
    /// `q_r`, for the task's reference `r` (module docs); `r` itself once the blend is over.
    pub fn reentry(&self, r: &Reference<f64, N>, q_r: &V7, since_s: f64) -> Reference<f64, N> {
        if !(since_s < self.reentry_s) {
            return *r;
        }
        let t = self.reentry_s;
        let x = (since_s / t).max(0.0);
        let (x2, x3) = (x * x, x * x * x);
        let s = x3 * (10.0 - 15.0 * x + 6.0 * x2);
        let ds = 30.0 * x2 * (1.0 - 2.0 * x + x2) / t;
        let dds = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x2) / (t * t);
        let d = r.q - q_r;
        Reference { q: q_r + d * s, qd: d * ds + r.qd * s, qdd: d * dds + r.qd * (2.0 * ds) + r.qdd * s }
    }
}

impl FaultConfig {
    /// No faults (the default).
    pub fn none() -> Self {
        Self::default()
    }

    /// `faults` with the measured clock and the default [`Operator`].
    pub fn injecting(faults: &[ScheduledFault]) -> Result<Self, ConfigError> {
        Ok(Self { clock: ControllerClock::Measured, scheduled: FaultList::new(faults)?, random: None, operator: Some(Operator::default()) })
    }

    /// True when a fault is scheduled or drawn.
    pub fn injects(&self) -> bool {
        !self.scheduled.is_empty() || self.random.is_some()
    }

    /// True when a spasm or payload may be injected.
    pub fn acts_on_plant(&self) -> bool {
        self.random.is_some() || self.scheduled.iter().any(|f| f.injection.acts_on_plant())
    }

    /// Checks every field against the run: `has_drive` (the spasm and the payload need it),
    /// `counts_per_rev` (a count jump needs an encoder). Errors name the field, e.g.
    /// `scheduled[2].duration_s`, `clock`.
    pub fn validate(&self, has_drive: bool, counts_per_rev: u64) -> Result<(), ConfigError> {
        for (i, f) in self.scheduled.iter().enumerate() {
            let at = format!("scheduled[{i}]");
            in_range("start_s", f.start_s, 0.0, 1e5).map_err(|e| e.within(&at))?;
            f.injection.validate().map_err(|e| e.within(&at))?;
            if f.injection.acts_on_plant() && !has_drive {
                return Err(ConfigError::new(format!("{at}.kind"), format!("{} needs the drive train (drive is None: the link plant would clip the injected torque with the actuator's)", f.injection.kind())));
            }
            if matches!(f.injection, Injection::CountJump { .. }) && counts_per_rev == 0 {
                return Err(ConfigError::new(format!("{at}.kind"), "count_jump needs an encoder (sensor.counts_per_rev is 0)"));
            }
        }
        if let Some(r) = &self.random {
            in_range("random.mean_interval_s", r.mean_interval_s, 0.01, 1e4)?;
            in_range("random.start_s", r.start_s, 0.0, 1e5)?;
            if !has_drive || counts_per_rev == 0 {
                return Err(ConfigError::new("random", "random faults draw spasms, payloads and count jumps: they need the drive train and an encoder (counts_per_rev > 0)"));
            }
        }
        if let Some(o) = &self.operator {
            in_range("operator.reset_delay_s", o.reset_delay_s, 0.0, 3600.0)?;
            in_range("operator.reentry_s", o.reentry_s, 0.0, 60.0)?;
        }
        if self.injects() && self.clock != ControllerClock::Measured {
            return Err(ConfigError::new("clock", "must be measured when faults are injected (the controller receives the elapsed time, not the nominal one)"));
        }
        Ok(())
    }
}

// ------------------------------------------------------------------------------------------
// What a run reports.

/// What happened at one sample (kept per sample in [`SupervisionLog::steps`] when the run
/// records with the measured clock: every fault run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepStatus {
    /// The real sample instant `k t_s + j_k`, s (jitter included).
    pub t_real_s: f64,
    /// The `dt` the controller received (the measured time since its previous call, or `t_s`
    /// with the nominal clock), s; for a missed cycle the time since the previous call so far.
    pub dt_s: f64,
    /// Whether the controller was called (false: a missed cycle, the drive holds the torque).
    pub called: bool,
    /// The supervision's event (`Output::event`): rejected-and-held or late.
    pub event: Option<Fault>,
    /// The step's error when the controller is latched (`Err`): the fault it reported.
    pub latched: Option<Fault>,
    /// The runner (as the operator) reset the controller after this sample.
    pub reset: bool,
    /// The command the drive received for the period after this sample (after the actuation
    /// delay, a comm-delay spike, the amplifier's saturation or a power loss), N·m.
    pub drive_command: V7,
    /// Bit `i` set when an injected fault of kind [`INJECTION_KINDS`]`[i]` is active at this sample.
    pub injected: u16,
}

/// Running counts of a run's supervision (bounded memory).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct SupervisionCounts {
    /// Controller calls.
    pub calls: u64,
    /// Missed calls (injected).
    pub missed_calls: u64,
    /// Samples rejected as early (`FaultKind::Early`).
    pub early: u64,
    /// Samples reported late (`FaultKind::Late`).
    pub late: u64,
    /// Samples rejected as a position jump (`FaultKind::Jump`).
    pub jump: u64,
    /// Samples rejected as stale (`FaultKind::Stale`).
    pub stale: u64,
    /// Latch episodes (a step returned `Err` after one that did not).
    pub latches: u64,
    /// Steps that returned `Err`.
    pub latched_steps: u64,
    /// Operator resets.
    pub resets: u64,
    /// Injected faults that started.
    pub injected: u64,
}

/// What one entry of [`SupervisionLog::entries`] records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LogWhat {
    /// An injected fault started.
    Injected(Injection),
    /// A supervision event.
    Event(Fault),
    /// The controller latched (the first `Err` of an episode).
    Latched(Fault),
    /// The operator reset the controller.
    Reset,
}

/// One timed entry of [`SupervisionLog::entries`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogEntry {
    /// Sample time `k t_s`, s.
    pub t_s: f64,
    /// What.
    pub what: LogWhat,
}

/// The supervision of a run ([`crate::RunResult::supervision`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SupervisionLog {
    /// One status per sample when the run records ([`crate::RunOptions::record`]) with the
    /// measured clock ([`FaultConfig::clock`]); empty otherwise.
    pub steps: Vec<StepStatus>,
    /// Counts over the whole run.
    pub counts: SupervisionCounts,
    /// The first [`MAX_LOG_ENTRIES`] injections, events, latches and resets, in time order.
    pub entries: Vec<LogEntry>,
    /// Entries not kept.
    pub entries_dropped: u64,
}

impl SupervisionLog {
    pub(crate) fn log(&mut self, t_s: f64, what: LogWhat) {
        if self.entries.len() < MAX_LOG_ENTRIES {
            self.entries.push(LogEntry { t_s, what });
        } else {
            self.entries_dropped += 1;
        }
    }

    pub(crate) fn count_event(&mut self, f: &Fault) {
        match f.kind {
            FaultKind::Early => self.counts.early += 1,
            FaultKind::Late => self.counts.late += 1,
            FaultKind::Jump => self.counts.jump += 1,
            FaultKind::Stale => self.counts.stale += 1,
            _ => {}
        }
    }
}

// ------------------------------------------------------------------------------------------
// The runtime of a run's faults (used by the runner).

/// What the link plant receives on top of the drive's torque over one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LinkInjection {
    /// Subject torque (spasms), N·m.
    pub torque: V7,
    /// Payload at the tool, kg.
    pub payload_kg: f64,
}

impl LinkInjection {
    fn none() -> Self {
        Self { torque: V7::zeros(), payload_kg: 0.0 }
    }
}

#[derive(Clone, Copy, Debug)]
enum Held {
    Nothing,
    Position(f64),
    Frame(Measurement<f64, N>),
}

#[derive(Clone, Copy, Debug)]
struct Window {
    start_k: u64,
    /// Exclusive; `start_k` for step changes.
    end_k: u64,
    injection: Injection,
    started: bool,
    held: Held,
}

impl Window {
    fn new(f: &ScheduledFault, period: f64) -> Self {
        let start_k = f.start_sample(period);
        Self { start_k, end_k: start_k + f.injection.window_samples(period), injection: f.injection, started: false, held: Held::Nothing }
    }

    fn active(&self, k: u64) -> bool {
        self.started && k >= self.start_k && k < self.end_k
    }
}

/// The live faults of a run and their random state.
pub(crate) struct FaultRuntime {
    period: f64,
    resolution_rad: f64,
    windows: Vec<Window>,
    random: Option<(RandomFaults, ChaCha8Rng, Window)>,
    noise_rng: ChaCha8Rng,
    jitter_rng: ChaCha8Rng,
    offsets: V7,
    payload_kg: f64,
    last_delivered: Option<Measurement<f64, N>>,
    /// Sample at which the last window ended (exclusive end), for the operator.
    last_end_k: Option<u64>,
    reset_delay_samples: Option<u64>,
}

impl FaultRuntime {
    /// The runtime of `cfg` (validated), or `None` when it injects nothing (the runner then
    /// takes the exact path of a run without faults). `seed`: the fault stream.
    pub fn new(cfg: &FaultConfig, period: f64, resolution_rad: f64, seed: u64) -> Option<Self> {
        if !cfg.injects() {
            return None;
        }
        let mut windows: Vec<Window> = cfg.scheduled.iter().map(|f| Window::new(f, period)).collect();
        windows.sort_by_key(|w| w.start_k);
        let mut schedule_rng = ChaCha8Rng::seed_from_u64(seed);
        let noise_rng = ChaCha8Rng::seed_from_u64(schedule_rng.random());
        let jitter_rng = ChaCha8Rng::seed_from_u64(schedule_rng.random());
        let mut rt = Self {
            period,
            resolution_rad,
            windows,
            random: None,
            noise_rng,
            jitter_rng,
            offsets: V7::zeros(),
            payload_kg: 0.0,
            last_delivered: None,
            last_end_k: None,
            reset_delay_samples: cfg.operator.map(|o| (o.reset_delay_s / period).round() as u64),
        };
        if let Some(r) = cfg.random {
            let first_k = (r.start_s / period).round() as u64;
            let w = rt.draw_random(&mut schedule_rng, &r, first_k);
            rt.random = Some((r, schedule_rng, w));
        }
        Some(rt)
    }

    fn draw_random(&self, rng: &mut ChaCha8Rng, r: &RandomFaults, after_k: u64) -> Window {
        let menu = standard_faults();
        let gap_s = rng.random_range(0.5..=1.5) * r.mean_interval_s;
        let start_k = after_k + (gap_s / self.period).round() as u64;
        let joint = rng.random_range(0..N);
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        let injection = match menu[rng.random_range(0..menu.len())] {
            Injection::PositionSpike { amplitude_rad, .. } => Injection::PositionSpike { joint, amplitude_rad: sign * amplitude_rad },
            Injection::StuckEncoder { duration_s, .. } => Injection::StuckEncoder { joint, duration_s },
            Injection::CountJump { counts, .. } => {
                let have = (self.offsets[joint] / self.resolution_rad).round() as i64;
                Injection::CountJump { joint, counts: if have != 0 { -have } else if sign > 0.0 { counts } else { -counts } }
            }
            Injection::Spasm { torque_nm, duration_s, .. } => Injection::Spasm { joint, torque_nm: sign * torque_nm, duration_s },
            Injection::Payload { mass_kg } => Injection::Payload { mass_kg: if self.payload_kg > 0.0 { 0.0 } else { mass_kg } },
            other => other,
        };
        let start_s = start_k as f64 * self.period;
        Window::new(&ScheduledFault { start_s, injection }, self.period)
    }

    /// Starts the faults whose onset is sample `k`; returns those that started (to log). A
    /// random fault joins the live ones one sample before its onset (its first late-cycle
    /// instant is drawn then); the next one is drawn once it started.
    pub fn begin(&mut self, k: u64) -> Vec<Injection> {
        let mut drawn = None;
        if let Some((r, rng, w)) = self.random.take() {
            if w.start_k <= k + 1 {
                self.windows.push(w);
                drawn = Some((r, rng, w));
            } else {
                self.random = Some((r, rng, w));
            }
        }
        let mut started = Vec::new();
        for w in self.windows.iter_mut().filter(|w| !w.started && w.start_k <= k) {
            w.started = true;
            match w.injection {
                Injection::CountJump { joint, counts } => self.offsets[joint] += counts as f64 * self.resolution_rad,
                Injection::Payload { mass_kg } => self.payload_kg = mass_kg,
                Injection::Dropout { .. } => {
                    if let Some(f) = self.last_delivered {
                        w.held = Held::Frame(f);
                    }
                }
                _ => {}
            }
            started.push(w.injection);
        }
        if let Some((r, mut rng, w)) = drawn {
            // Drawn after the previous one started, so a count jump or payload sees its effect.
            let next = self.draw_random(&mut rng, &r, w.end_k.max(w.start_k + 1));
            self.random = Some((r, rng, next));
        }
        started
    }

    /// The encoder reading at sample `k`: count-jump offsets, stuck joints.
    pub fn encoder(&mut self, k: u64, q: &V7) -> V7 {
        let mut out = *q;
        if self.offsets != V7::zeros() {
            out += self.offsets;
        }
        for w in self.windows.iter_mut().filter(|w| w.active(k)) {
            if let Injection::StuckEncoder { joint, .. } = w.injection {
                match w.held {
                    Held::Position(v) => out[joint] = v,
                    _ => w.held = Held::Position(out[joint]),
                }
            }
        }
        out
    }

    /// The frame the controller receives at sample `k`: spikes, velocity noise, dropouts.
    pub fn measurement(&mut self, k: u64, m: Measurement<f64, N>) -> Measurement<f64, N> {
        let mut out = m;
        let mut stale = None;
        for w in self.windows.iter_mut().filter(|w| w.active(k)) {
            match w.injection {
                Injection::PositionSpike { joint, amplitude_rad } => out.q[joint] += amplitude_rad,
                Injection::VelocityNoise { std_rad_s, .. } => {
                    for i in 0..N {
                        let n: f64 = StandardNormal.sample(&mut self.noise_rng);
                        out.qd[i] += std_rad_s * n;
                    }
                }
                Injection::Dropout { .. } => {
                    if let Held::Nothing = w.held {
                        w.held = Held::Frame(m);
                    }
                    if let Held::Frame(f) = w.held {
                        stale = Some(f);
                    }
                }
                _ => {}
            }
        }
        if let Some(f) = stale {
            out = f;
        }
        self.last_delivered = Some(out);
        out
    }

    /// False when sample `k` is a missed cycle.
    pub fn controller_called(&self, k: u64) -> bool {
        !self.windows.iter().any(|w| w.active(k) && matches!(w.injection, Injection::MissedCycles { .. }))
    }

    /// The late-cycle offset `j_k` of sample instant `k`, s (0 outside a window; drawn once
    /// per sample, in order).
    pub fn instant_offset(&mut self, k: u64) -> f64 {
        let f = self
            .windows
            .iter()
            .filter(|w| k >= w.start_k && k < w.end_k)
            .filter_map(|w| if let Injection::LateCycles { jitter_fraction, .. } = w.injection { Some(jitter_fraction) } else { None })
            .fold(0.0, f64::max);
        if f > 0.0 {
            let h = 0.5 * f * self.period;
            self.jitter_rng.random_range(-h..=h)
        } else {
            0.0
        }
    }

    /// Extra actuation delay over period `k`, periods.
    pub fn extra_delay(&self, k: u64) -> usize {
        self.windows
            .iter()
            .filter(|w| w.active(k))
            .filter_map(|w| if let Injection::CommDelay { samples, .. } = w.injection { Some(samples) } else { None })
            .max()
            .unwrap_or(0)
    }

    /// The command at the drive over period `k` (saturation, power loss), from the command
    /// the drive received and the controller's limits `tau_max` (N·m).
    pub fn amplifier(&self, k: u64, tau: &V7, tau_max: &V7) -> V7 {
        let mut out = *tau;
        for w in self.windows.iter().filter(|w| w.active(k)) {
            match w.injection {
                Injection::AmplifierSaturation { fraction, .. } => {
                    out = V7::from_fn(|i, _| out[i].clamp(-fraction * tau_max[i], fraction * tau_max[i]));
                }
                Injection::PowerLoss { .. } => out = V7::zeros(),
                _ => {}
            }
        }
        out
    }

    /// What the link plant receives over period `k`.
    pub fn link(&self, k: u64) -> LinkInjection {
        let mut inj = LinkInjection { torque: V7::zeros(), payload_kg: self.payload_kg };
        for w in self.windows.iter().filter(|w| w.active(k)) {
            if let Injection::Spasm { joint, torque_nm, .. } = w.injection {
                inj.torque[joint] += torque_nm;
            }
        }
        inj
    }

    /// The kinds active at sample `k`, as bits of [`INJECTION_KINDS`].
    pub fn active_mask(&self, k: u64) -> u16 {
        self.windows.iter().filter(|w| w.active(k)).fold(0, |m, w| m | (1 << w.injection.kind_index()))
    }

    /// Retires the windows that have ended after sample `k`.
    pub fn end(&mut self, k: u64) {
        let next = k + 1;
        let mut last = self.last_end_k;
        self.windows.retain(|w| {
            let done = w.started && w.end_k <= next;
            if done {
                last = Some(last.map_or(w.end_k, |l: u64| l.max(w.end_k)));
            }
            !done
        });
        self.last_end_k = last;
    }

    /// Whether the operator resets a controller latched since sample `latched_k`, after
    /// sample `k` (module docs).
    pub fn reset_due(&self, k: u64, latched_k: u64) -> bool {
        let Some(d) = self.reset_delay_samples else { return false };
        let none_active = !self.windows.iter().any(|w| w.started && w.end_k > k);
        let quiet = self.last_end_k.is_none_or(|e| k >= e + d);
        none_active && quiet && k >= latched_k + d
    }
}

// ------------------------------------------------------------------------------------------
// The link plant with the subject's torques and the payload.

/// The link plant with the injected subject torque and payload added at every substep
/// (module docs: the payload's exact torque).
pub(crate) struct InjectedLink {
    inner: Box<dyn Plant<N>>,
    model: Model<f64, N>,
    loads: JointLoads<N>,
    ws: Workspace<f64, N>,
    payload: Option<(f64, Model<f64, N>)>,
    cell: Rc<Cell<LinkInjection>>,
    t: f64,
}

impl InjectedLink {
    /// Wraps `inner`, a plant of `model` with `loads` (the same the plant evaluates); `cell`
    /// carries the injection of the current period.
    pub fn new(inner: Box<dyn Plant<N>>, model: Model<f64, N>, loads: JointLoads<N>, cell: Rc<Cell<LinkInjection>>) -> Self {
        Self { inner, model, loads, ws: Workspace::new(), payload: None, cell, t: 0.0 }
    }

    /// The shared cell of a new wrapper, empty.
    pub fn cell() -> Rc<Cell<LinkInjection>> {
        Rc::new(Cell::new(LinkInjection::none()))
    }

    fn ensure_payload(&mut self, mass_kg: f64) {
        if !matches!(&self.payload, Some((m, _)) if *m == mass_kg) {
            let tool = self.model.tool().translation.vector;
            let heavier = self.model.map_inertials(|i, l| if i == N - 1 { l.combined(&Inertial::point(mass_kg, tool)) } else { *l });
            self.payload = Some((mass_kg, heavier));
        }
    }
}

impl Plant<N> for InjectedLink {
    fn reset(&mut self, q0: &V7, qd0: &V7) {
        self.inner.reset(q0, qd0);
        self.t = 0.0;
    }

    fn state(&self) -> (V7, V7) {
        self.inner.state()
    }

    fn encoder_state(&self) -> (V7, V7) {
        self.inner.encoder_state()
    }

    fn substeps(&self) -> usize {
        self.inner.substeps()
    }

    fn substep(&mut self, tau: &V7, h: f64) {
        let inj = self.cell.get();
        if inj == LinkInjection::none() {
            self.inner.substep(tau, h);
        } else {
            let mut total = tau + inj.torque;
            if inj.payload_kg > 0.0 {
                self.ensure_payload(inj.payload_kg);
                if let Some((_, heavier)) = &self.payload {
                    let (q, qd) = self.inner.state();
                    let net = self.loads.evaluate(&total, &qd, self.t).net();
                    let qdd = aba(heavier, &mut self.ws, &q, &qd, &net);
                    total += rnea(&self.model, &mut self.ws, &q, &qd, &qdd) - net;
                }
            }
            self.inner.substep(&total, h);
        }
        self.t += h;
    }

    fn applied(&self) -> crate::AppliedTorques<N> {
        self.inner.applied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AnalyticOptions, AnalyticPlant, DisturbanceConfig, Friction, Integrator, TruthConfig, loads_from_model};
    use srex_model::{Subject, gravity, srex_home};

    fn link_model() -> Model<f64, N> {
        TruthConfig::with_subject(Subject::A).exo_true_model(7).with_armature(V7::zeros())
    }

    fn loads(model: &Model<f64, N>) -> JointLoads<N> {
        let mut l = loads_from_model(model, Friction::none(), &DisturbanceConfig::srex_default(), 5);
        l.tau_max = V7::repeat(f64::INFINITY);
        l
    }

    fn plant(model: Model<f64, N>) -> AnalyticPlant<N> {
        AnalyticPlant::new(model.clone(), loads(&model), AnalyticOptions { substeps: 25, integrator: Integrator::SemiImplicitEuler })
    }

    /// The payload torque makes the link plant move as the plant of the heavier model does
    /// (built here independently: link 7 with a point mass at the tool), under the same
    /// commanded torque and disturbance, to rounding; without it the two differ.
    #[test]
    fn a_payload_moves_the_link_plant_as_a_heavier_last_link() {
        let model = link_model();
        let m = 1.5;
        let tool = model.tool().translation.vector;
        let heavier_model = model.map_inertials(|i, l| if i == N - 1 { l.combined(&Inertial::point(m, tool)) } else { *l });
        let cell = InjectedLink::cell();
        let mut injected = InjectedLink::new(Box::new(plant(model.clone())), model.clone(), loads(&model), cell.clone());
        let mut heavier = plant(heavier_model);
        let mut plain = plant(model.clone());
        let q0 = srex_home();
        for p in [&mut injected as &mut dyn Plant<N>, &mut heavier, &mut plain] {
            p.reset(&q0, &V7::zeros());
        }
        cell.set(LinkInjection { torque: V7::zeros(), payload_kg: m });
        // Hold the unloaded arm's gravity torque at the start: the payload makes it sag.
        let tau = gravity(&model, &mut Workspace::new(), &q0);
        for _ in 0..400 {
            for p in [&mut injected as &mut dyn Plant<N>, &mut heavier, &mut plain] {
                p.step(&tau, 1.25e-3);
            }
        }
        let (qi, _) = injected.state();
        let (qh, _) = heavier.state();
        let (qp, _) = plain.state();
        assert!((qi - qh).amax() < 1e-9, "injected vs heavier model: {:e} rad (want < 1e-9)", (qi - qh).amax());
        assert!((qp - qh).amax() > 1e-3, "the payload must matter: {:e} rad", (qp - qh).amax());
    }

    /// A spasm adds its torque to the link's, bit for bit; no injection passes through.
    #[test]
    fn a_spasm_adds_its_torque_and_nothing_passes_through() {
        let model = link_model();
        let cell = InjectedLink::cell();
        let mut injected = InjectedLink::new(Box::new(plant(model.clone())), model.clone(), loads(&model), cell.clone());
        let mut reference = plant(model.clone());
        let q0 = srex_home();
        injected.reset(&q0, &V7::zeros());
        reference.reset(&q0, &V7::zeros());
        let tau = gravity(&model, &mut Workspace::new(), &q0);
        let mut spasm = V7::zeros();
        spasm[3] = 5.0;
        for k in 0..200 {
            let on = (50..120).contains(&k);
            cell.set(LinkInjection { torque: if on { spasm } else { V7::zeros() }, payload_kg: 0.0 });
            injected.step(&tau, 1.25e-3);
            reference.step(&(if on { tau + spasm } else { tau }), 1.25e-3);
            assert_eq!(injected.state(), reference.state(), "step {k}");
        }
    }

    /// The random schedule is seeded, keeps its faults apart and undoes count jumps.
    #[test]
    fn random_faults_are_seeded_and_count_jumps_do_not_accumulate() {
        let cfg = FaultConfig { clock: ControllerClock::Measured, random: Some(RandomFaults { mean_interval_s: 0.5, start_s: 0.0 }), ..FaultConfig::none() };
        assert!(cfg.operator.is_none());
        let draw = |seed| {
            let mut rt = FaultRuntime::new(&cfg, 1.25e-3, 1e-4, seed).unwrap();
            let mut started = Vec::new();
            let mut max_offset: f64 = 0.0;
            for k in 0..200_000u64 {
                started.extend(rt.begin(k).into_iter().map(|f| (k, f)));
                max_offset = max_offset.max(rt.offsets.amax());
                rt.end(k);
            }
            (started, max_offset)
        };
        let (a, off) = draw(1);
        let (b, _) = draw(1);
        let (c, _) = draw(2);
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.len() > 100, "{} faults in 250 s", a.len());
        for kind in INJECTION_KINDS {
            assert!(a.iter().any(|(_, f)| f.kind() == kind), "{kind} never drawn");
        }
        // One count jump of 1000 counts at most is outstanding on a joint.
        assert!(off <= 1000.0 * 1e-4 + 1e-12, "offset {off}");
    }
}
