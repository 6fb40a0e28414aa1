//! What one closed-loop run needs: [`RunConfig`] and its parts, owned and validated here.
//!
//! [`RunConfig::validate`] checks every field (finite, in range, consistent, a bounded number
//! of recorded steps, and that the controller can be built from it) and names the offending
//! field by its path, e.g. `sensor.velocity_noise_std`, `truth.error.mass_rel`,
//! `friction.coulomb[3]`. [`crate::run`] calls it, so the CLI and the Python bindings only
//! parse and forward. Every seed of a run derives from [`RunConfig::seed`] (see
//! [`RunConfig::seeds`]); no part carries a seed or a sample period of its own.

use crate::error::{ConfigError, in_range, positive_upto};
use crate::{DisturbanceConfig, DriveConfig, Friction, HumanConfig, SensorConfig, TruthConfig};
use mstfl_core::{MstflGains, PAPER_SAMPLE_PERIOD_S, PdGains, PidGains, StsmcGains, TdeVelocity};
use nalgebra::SVector;
use serde_json::json;
use srex_model::Subject;

/// Joint count of SREx.
pub const N: usize = 7;
type V7 = SVector<f64, N>;

/// Which controller, with its gains (validated by their constructors in mstfl-core).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControllerSpec {
    /// MSTFLTDC (the paper's law).
    Mstfltdc(MstflGains<f64, N>),
    /// Conventional super-twisting.
    Stsmc(StsmcGains<f64, N>),
    /// Time-delay control + PD.
    Tdc(PdGains<f64, N>),
    /// Computed torque + PD.
    Ctc(PdGains<f64, N>),
    /// PID with gravity feed-forward.
    Pid(PidGains<f64, N>),
}

/// Natural frequency of the PD of the TDC and CTC baselines, rad/s (`K_p = ω²`, `K_d = 2ω`,
/// critically damped; hand-tuned once on the ideal plant, fixed since).
pub const BASELINE_PD_OMEGA: f64 = 20.0;
/// PID baseline gains `(K_p N·m/rad, K_i N·m/(rad·s), K_d N·m·s/rad)`, with RNEA gravity
/// feed-forward (hand-tuned once on the ideal plant, fixed since).
pub const BASELINE_PID: (f64, f64, f64) = (200.0, 100.0, 10.0);

impl ControllerSpec {
    /// The five controllers' names, in [`ControllerSpec::name`] spelling.
    pub const NAMES: [&'static str; 5] = ["MSTFLTDC", "STSMC", "TDC", "CTC", "PID"];

    /// "MSTFLTDC", "STSMC", "TDC", "CTC" or "PID".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Mstfltdc(_) => "MSTFLTDC",
            Self::Stsmc(_) => "STSMC",
            Self::Tdc(_) => "TDC",
            Self::Ctc(_) => "CTC",
            Self::Pid(_) => "PID",
        }
    }

    /// MSTFLTDC with Table 1's gains.
    pub fn mstfltdc_paper() -> Self {
        Self::Mstfltdc(MstflGains::paper())
    }

    /// STSMC with Table 1's `ρ, λ₁, λ₂`.
    pub fn stsmc_paper() -> Self {
        Self::Stsmc(StsmcGains::paper())
    }

    /// The PD of the TDC/CTC baselines ([`BASELINE_PD_OMEGA`]).
    pub fn baseline_pd() -> PdGains<f64, N> {
        match PdGains::critically_damped(BASELINE_PD_OMEGA) {
            Ok(g) => g,
            Err(_) => unreachable!("BASELINE_PD_OMEGA is a positive constant"),
        }
    }

    /// The PID baseline ([`BASELINE_PID`]).
    pub fn baseline_pid() -> PidGains<f64, N> {
        let (kp, ki, kd) = BASELINE_PID;
        match PidGains::new(V7::repeat(kp), V7::repeat(ki), V7::repeat(kd)) {
            Ok(g) => g,
            Err(_) => unreachable!("BASELINE_PID are positive constants"),
        }
    }

    /// The default of each controller by name (case-insensitive): Table 1 for MSTFLTDC and
    /// STSMC, the baselines' fixed gains for TDC, CTC and PID. `None` for an unknown name.
    pub fn default_for(name: &str) -> Option<Self> {
        Some(match name.to_ascii_uppercase().as_str() {
            "MSTFLTDC" => Self::mstfltdc_paper(),
            "STSMC" => Self::stsmc_paper(),
            "TDC" => Self::Tdc(Self::baseline_pd()),
            "CTC" => Self::Ctc(Self::baseline_pd()),
            "PID" => Self::Pid(Self::baseline_pid()),
            _ => return None,
        })
    }

    /// The gains as JSON (joint 0's value where all joints are equal, else the array).
    pub fn gains_json(&self) -> serde_json::Value {
        fn v(x: &V7) -> serde_json::Value {
            if x.iter().all(|e| *e == x[0]) { json!(x[0]) } else { json!(x.as_slice()) }
        }
        match self {
            Self::Mstfltdc(g) => json!({"rho": v(g.rho()), "lambda1": v(g.lambda1()), "lambda2": v(g.lambda2()), "delta": v(g.delta()), "alpha": v(g.alpha()), "p": v(g.p())}),
            Self::Stsmc(g) => json!({"rho": v(g.rho()), "lambda1": v(g.lambda1()), "lambda2": v(g.lambda2())}),
            Self::Tdc(g) | Self::Ctc(g) => json!({"kp": v(g.kp()), "kd": v(g.kd())}),
            Self::Pid(g) => json!({"kp": v(g.kp()), "ki": v(g.ki()), "kd": v(g.kd())}),
        }
    }
}

/// The nominal model the controller feedback-linearises with (eq. 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NominalSpec {
    /// Model-free (the paper's case): `M̄ = scale · diag M₀(q_home)` of the exoskeleton's
    /// nominal model, `C₀ = G₀ = 0` ([`srex_model::model_free_m_bar`] at [`srex_model::srex_home`]).
    ModelFree {
        /// Scale on the diagonal of the nominal mass matrix at the home pose, in
        /// `(0, `[`NominalSpec::MAX_SCALE`]`]`.
        scale: f64,
    },
    /// Recursive Newton–Euler on the exoskeleton's nominal model (no human arm, no
    /// parameter error): `τ = RNEA₀(q, q̇, v)`.
    Rnea,
}

impl NominalSpec {
    /// Largest accepted model-free scale.
    pub const MAX_SCALE: f64 = 100.0;

    /// The paper's nominal for `controller`: model-free with [`DEFAULT_M_BAR_SCALE`] for
    /// MSTFLTDC, STSMC and TDC; RNEA for CTC and PID (they need a model: with the model-free
    /// nominal CTC is a plain PD and PID has no gravity feed-forward).
    pub fn paper(controller: &ControllerSpec) -> Self {
        match controller {
            ControllerSpec::Ctc(_) | ControllerSpec::Pid(_) => Self::Rnea,
            _ => Self::ModelFree { scale: DEFAULT_M_BAR_SCALE },
        }
    }

    /// "model_free" or "rnea".
    pub fn name(&self) -> &'static str {
        match self {
            Self::ModelFree { .. } => "model_free",
            Self::Rnea => "rnea",
        }
    }

    /// Checks the scale (finite, in `(0, MAX_SCALE]`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Self::ModelFree { scale } => positive_upto("scale", *scale, Self::MAX_SCALE),
            Self::Rnea => Ok(()),
        }
    }
}

/// Default `M̄` scale of the model-free nominal (the paper's choice: the full diagonal). The
/// armature `J_m n²` dominates SREx's diagonal inertia, so without delay the TDE loop's worst
/// spectral radius over the sampled workspace is 0.923 at this scale (below 1, with a margin
/// of only 0.077: `mstfl check-gains --delay-samples 0 --json`, `tde.worst_radius`). With one
/// control period of actuation delay (the `srex` profile's timing) it is 1.135 and the
/// condition fails (`--delay-samples 1`; recommended scale there: `tde.recommended_scale`):
/// use the `recommended` nominal under delay, not this default.
pub const DEFAULT_M_BAR_SCALE: f64 = 1.0;

/// The controller side of a run: gains, nominal model and the `ĥ` low-pass — what a
/// controller sweep varies and a tuned baseline fixes (the plant side stays the profile's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSetup {
    /// Controller and gains.
    pub controller: ControllerSpec,
    /// Nominal model.
    pub nominal: NominalSpec,
    /// Low-pass cut-off on `ĥ`, Hz (0 = off).
    pub tde_cutoff_hz: f64,
    /// Actuation delay the TDE compensates, samples ([`RunConfig::tde_delay_samples`]).
    pub tde_delay_samples: usize,
    /// Velocity estimator the TDE pairs with ([`RunConfig::tde_velocity`]).
    pub tde_velocity: TdeVelocity,
}

impl ControllerSetup {
    /// `controller` with [`NominalSpec::paper`], no `ĥ` filter and eq. (17) as printed (the
    /// paper's setting).
    pub fn paper(controller: ControllerSpec) -> Self {
        Self { controller, nominal: NominalSpec::paper(&controller), tde_cutoff_hz: 0.0, tde_delay_samples: 0, tde_velocity: TdeVelocity::Sampled }
    }

    /// `controller` with `nominal` and the paper's TDE (no filter, no delay compensation).
    pub fn with_nominal(controller: ControllerSpec, nominal: NominalSpec) -> Self {
        Self { nominal, ..Self::paper(controller) }
    }

    /// The setup of `cfg`.
    pub fn of(cfg: &RunConfig) -> Self {
        Self { controller: cfg.controller, nominal: cfg.nominal, tde_cutoff_hz: cfg.tde_cutoff_hz, tde_delay_samples: cfg.tde_delay_samples, tde_velocity: cfg.tde_velocity }
    }

    /// `cfg` with this controller side.
    pub fn apply(&self, mut cfg: RunConfig) -> RunConfig {
        cfg.controller = self.controller;
        cfg.nominal = self.nominal;
        cfg.tde_cutoff_hz = self.tde_cutoff_hz;
        cfg.tde_delay_samples = self.tde_delay_samples;
        cfg.tde_velocity = self.tde_velocity;
        cfg
    }

    /// A short label, e.g. `"TDC ω=20 model-free×0.2 LP100Hz"`.
    pub fn label(&self) -> String {
        let g = self.controller.gains_json();
        let f = |k: &str| g.get(k).map_or(String::new(), |v| v.to_string());
        let gains = match self.controller {
            ControllerSpec::Mstfltdc(_) | ControllerSpec::Stsmc(_) => format!("ρ={} λ₁={} λ₂={}", f("rho"), f("lambda1"), f("lambda2")),
            ControllerSpec::Tdc(_) | ControllerSpec::Ctc(_) => format!("Kp={} Kd={}", f("kp"), f("kd")),
            ControllerSpec::Pid(_) => format!("Kp={} Ki={} Kd={}", f("kp"), f("ki"), f("kd")),
        };
        let nominal = match self.nominal {
            NominalSpec::ModelFree { scale } => format!("M̄×{scale}"),
            NominalSpec::Rnea => "RNEA".into(),
        };
        let lp = if self.tde_cutoff_hz > 0.0 { format!(" LP{}Hz", self.tde_cutoff_hz) } else { String::new() };
        let aligned = if self.tde_delay_samples > 0 || self.tde_velocity != TdeVelocity::Sampled {
            format!(" TDE-aligned(d={}, {})", self.tde_delay_samples, if self.tde_velocity == TdeVelocity::Sampled { "sampled q̇" } else { "q̇ by difference" })
        } else {
            String::new()
        };
        format!("{} {gains} {nominal}{lp}{aligned}", self.controller.name())
    }
}

/// Which physics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantKind {
    /// rapier3d-f64 multibody (the reference plant of the reproduction).
    Rapier,
    /// srex-model ABA integrated by RK4.
    Analytic,
}

impl PlantKind {
    /// "rapier" or "analytic".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rapier => "rapier",
            Self::Analytic => "analytic",
        }
    }

    /// The plant of a name ("rapier" or "analytic", case-insensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "rapier" => Some(Self::Rapier),
            "analytic" => Some(Self::Analytic),
            _ => None,
        }
    }
}

/// Loop timing of the real-time controller (`docs/srex-as-built.md` §1).
///
/// The torque computed from the sample at `t_k` takes effect `actuation_delay_samples`
/// periods later and is held until the next one takes effect (zero-order hold; zero torque
/// before the first). The plant's sample instants are `t_k = k t_s + j_k` with
/// `j_k ~ U(−jitter_s, jitter_s)` drawn from the timing seed (`j_0 = 0`); the controller still
/// steps with its nominal `t_s`, so its backward differences are not exact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Actuation delay `d`, whole control periods, `0 ..= MAX_ACTUATION_DELAY_SAMPLES`.
    /// Ideal 0; `srex` 1 (sheet §1: read, compute, write at the next tick).
    pub actuation_delay_samples: usize,
    /// Half-width of the uniform sample-instant jitter, s, in `[0, t_s/4]`. Ideal 0; `srex`
    /// 10 µs (sheet §1, NOT SOURCED, range 1–50 µs).
    pub jitter_s: f64,
}

/// Largest actuation delay a run accepts, control periods.
pub const MAX_ACTUATION_DELAY_SAMPLES: usize = 8;

impl Timing {
    /// No delay, no jitter (the ideal plant).
    pub fn ideal() -> Self {
        Self { actuation_delay_samples: 0, jitter_s: 0.0 }
    }

    /// The SREx's loop (sheet §1): one period of actuation delay, ±10 µs jitter.
    pub fn srex() -> Self {
        Self { actuation_delay_samples: 1, jitter_s: 10e-6 }
    }

    /// Checks the fields against the control period `sample_period_s`.
    pub fn validate(&self, sample_period_s: f64) -> Result<(), ConfigError> {
        if self.actuation_delay_samples > MAX_ACTUATION_DELAY_SAMPLES {
            return Err(ConfigError::new("actuation_delay_samples", format!("must be at most {MAX_ACTUATION_DELAY_SAMPLES} (got {})", self.actuation_delay_samples)));
        }
        in_range("jitter_s", self.jitter_s, 0.0, 0.25 * sample_period_s)
    }
}

/// A named plant profile: which effects of the SREx as built the plant has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// Today's reproduction plant: rigid drive, fine link encoder, no delay, rigid arm,
    /// starts on the reference ([`RunConfig::paper`]).
    Ideal,
    /// The SREx as built at the values of `docs/srex-as-built.md` ([`RunConfig::srex`]).
    Srex,
}

impl Profile {
    /// Both profiles.
    pub const ALL: [Profile; 2] = [Profile::Ideal, Profile::Srex];

    /// "ideal" or "srex".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Srex => "srex",
        }
    }

    /// The profile of a name (case-insensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "ideal" => Some(Self::Ideal),
            "srex" => Some(Self::Srex),
            _ => None,
        }
    }
}

/// Default start offset of the `srex` profile, rad: the plant starts at `q_d(0) + 5°` on every
/// joint (sheet §6), so the reaching phase is exercised.
pub const SREX_INITIAL_OFFSET_RAD: f64 = 5.0 * core::f64::consts::PI / 180.0;
/// Physics substeps per control period of the `srex` profile: 25, i.e. 50 µs at 1.25 ms (the
/// FPGA's period, and ≈ 0.1 rad per substep on the wrist's fastest torsional mode; sheet §7).
pub const SREX_SUBSTEPS: usize = 25;
/// Longest physics substep accepted with a compliant drive, s (twice the `srex` profile's
/// 50 µs; the spring coupling is explicit, see [`crate::Drive`]).
pub const MAX_DRIVE_SUBSTEP_S: f64 = 1e-4;

/// The seeds of one run's random parts, derived from [`RunConfig::seed`] (SplitMix64 streams
/// 1–7), so one master seed fixes the whole run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSeeds {
    /// Parameter error of the true model ([`crate::ParameterError::apply`]).
    pub parameter_error: u64,
    /// External disturbance ([`DisturbanceConfig::build`]).
    pub disturbance: u64,
    /// Sensor noise ([`crate::Sensor::new`]).
    pub sensor: u64,
    /// Drive train: torque-constant errors, ripple and cogging phases ([`crate::Drive::new`]).
    pub drive: u64,
    /// The arm's tremor phases ([`crate::HumanArm::new`]).
    pub human: u64,
    /// Sample-instant jitter ([`Timing`]).
    pub timing: u64,
    /// Injected faults: the random schedule, velocity-noise bursts, late-cycle jitter
    /// ([`crate::FaultConfig`]).
    pub faults: u64,
}

fn derive_seed(seed: u64, stream: u64) -> u64 {
    // SplitMix64 step: decorrelates the sub-streams of one master seed.
    let mut z = seed.wrapping_add(stream.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Most samples one run may record: one hour at the paper's 1.25 ms (2 880 000 samples,
/// ≈ 1.1 kB each, ≈ 3 GB).
pub const MAX_RECORDED_STEPS: usize = 2_880_000;
/// Longest accepted control period, s.
pub const MAX_SAMPLE_PERIOD_S: f64 = 0.1;
/// Most physics substeps per control period.
pub const MAX_SUBSTEPS: usize = 1000;

/// Everything one run needs besides the task. Build it with [`RunConfig::paper`] and change
/// fields; [`RunConfig::validate`] (called by [`crate::run`]) checks it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunConfig {
    /// Controller and gains.
    pub controller: ControllerSpec,
    /// Nominal model of the controller.
    pub nominal: NominalSpec,
    /// Exoskeleton parameters, subject, parameter error (the true plant).
    pub truth: TruthConfig,
    /// Physics.
    pub plant: PlantKind,
    /// Physics substeps per control period, `1 ..= MAX_SUBSTEPS`.
    pub substeps: usize,
    /// Joint friction of the plant.
    pub friction: Friction<N>,
    /// External disturbance of the plant.
    pub disturbance: DisturbanceConfig<N>,
    /// Sensor model.
    pub sensor: SensorConfig,
    /// Drive train (motor side, current loop, compliant gear, Stribeck friction, motor-side
    /// encoder); `None` = a rigid ideal actuator (the ideal profile). With a drive, the
    /// true model's armature is its motor side and `friction` acts on the link side only.
    pub drive: Option<DriveConfig<N>>,
    /// The subject's arm as its own chain on cuffs; `None` = the arm rigidly added to the
    /// links (the ideal profile). Needs a subject in `truth.params.subject`.
    pub human: Option<HumanConfig<N>>,
    /// Loop timing: actuation delay and jitter.
    pub timing: Timing,
    /// Start offset, rad: the plant starts at `q_d(0) + initial_offset_rad` on every joint,
    /// in `[−0.5, 0.5]`. Ideal 0, `srex` [`SREX_INITIAL_OFFSET_RAD`].
    pub initial_offset_rad: f64,
    /// Low-pass cut-off on `ĥ`, Hz (0 = off), below the Nyquist frequency
    /// `1 / (2 sample_period_s)`; see [`mstfl_core::Config::tde_cutoff_hz`].
    pub tde_cutoff_hz: f64,
    /// Actuation delay the controller's TDE compensates, samples (mstfl-core's
    /// `Config::actuation_delay_samples`; TDE subtracts the command whose torque produced the
    /// measured acceleration). A controller setting, independent of the plant's
    /// [`Timing::actuation_delay_samples`]: default 0 (eq. 17 as printed).
    pub tde_delay_samples: usize,
    /// The velocity estimator the TDE pairs its command with (mstfl-core's
    /// `Config::tde_velocity`). Default [`TdeVelocity::Sampled`] (eq. 17 as printed).
    pub tde_velocity: TdeVelocity,
    /// Build the controller as for a robot (default `false`): `false` runs the control law as
    /// published ([`mstfl_core::Config::law_only`]: no torque-rate limit, no supervision over
    /// time; the paper reproduction and the `srex` table); `true` runs
    /// [`srex_model::deployment_config`] of the nominal model (torque-rate limit 1000 N·m/s from
    /// zero torque, `qd_max` 1.5× the joints' rated speed, the `dt` window at
    /// `sample_period_s`, 20 events in a row latch, 0.35 rad following-error limit,
    /// gravity-holding safe torque), with this configuration's TDE settings.
    pub deployment: bool,
    /// Control period `t_s`, s, in `(0, MAX_SAMPLE_PERIOD_S]`. Default
    /// [`PAPER_SAMPLE_PERIOD_S`] (1.25 ms). The controller steps, the sensor samples and the
    /// plant holds the torque at this period.
    pub sample_period_s: f64,
    /// Run length, s; `None` = the task's duration. At most [`MAX_RECORDED_STEPS`] samples.
    pub duration_s: Option<f64>,
    /// Master seed: parameter error, disturbance and sensor noise derive from it
    /// ([`RunConfig::seeds`]).
    pub seed: u64,
    /// Faults injected into the closed loop ([`crate::FaultConfig`]; `srex_sim::faults`
    /// module docs). Default none: the run is the fault-free one, bit for bit.
    pub faults: crate::FaultConfig,
}

impl RunConfig {
    /// The reproduction's setting for `subject` and `controller`: rapier plant with 4
    /// substeps, default parameter error, friction, disturbance and sensor, `t_s = 1.25 ms`,
    /// the nominal of [`NominalSpec::paper`].
    pub fn paper(subject: Subject, controller: ControllerSpec, seed: u64) -> Self {
        Self {
            controller,
            nominal: NominalSpec::paper(&controller),
            truth: TruthConfig::with_subject(subject),
            plant: PlantKind::Rapier,
            substeps: 4,
            friction: Friction::srex_default(),
            disturbance: DisturbanceConfig::srex_default(),
            sensor: SensorConfig::default(),
            drive: None,
            human: None,
            timing: Timing::ideal(),
            initial_offset_rad: 0.0,
            tde_cutoff_hz: 0.0,
            tde_delay_samples: 0,
            tde_velocity: TdeVelocity::Sampled,
            deployment: false,
            sample_period_s: PAPER_SAMPLE_PERIOD_S,
            duration_s: None,
            seed,
            faults: crate::FaultConfig::none(),
        }
    }

    /// The `srex` profile for `subject` and `controller` (`docs/srex-as-built.md` §7): the
    /// plant-side fields of [`RunConfig::paper`] replaced by the sheet's — drive train
    /// ([`DriveConfig::srex`]) with the sheet's armature, the arm on cuffs
    /// ([`HumanConfig::srex`]), no link-side friction (it is in the drive), a motor-side
    /// 2000-count encoder (200 000 counts per joint revolution) with backward-difference
    /// velocity, one period of actuation delay and ±10 µs jitter, 25 substeps (50 µs), a 5°
    /// start offset. Controller-side fields (gains, nominal, `tde_cutoff_hz`) stay as in
    /// [`RunConfig::paper`].
    pub fn srex(subject: Subject, controller: ControllerSpec, seed: u64) -> Self {
        let mut cfg = Self::paper(subject, controller, seed);
        cfg.apply_srex_plant();
        cfg
    }

    fn apply_srex_plant(&mut self) {
        self.truth.params.armature = DriveConfig::srex_armature();
        self.drive = Some(DriveConfig::srex());
        self.human = Some(HumanConfig::srex());
        self.friction = Friction::none();
        self.sensor = SensorConfig { counts_per_rev: 200_000, velocity: crate::VelocitySource::BackwardDifference, velocity_noise_std: 0.0, one_sample_delay: false };
        self.timing = Timing::srex();
        self.substeps = SREX_SUBSTEPS;
        self.initial_offset_rad = SREX_INITIAL_OFFSET_RAD;
    }

    /// Scales every friction of the plant by `k` (1 = as configured, 0 = none): the link-side
    /// viscous and Coulomb coefficients and, with a drive train, its breakaway, Coulomb and
    /// viscous friction. What `mstfl simulate --friction` and a sweep's
    /// `plant_levels.friction_scale` apply; `validate` checks the result.
    pub fn scale_friction(&mut self, k: f64) {
        self.friction.viscous *= k;
        self.friction.coulomb *= k;
        if let Some(d) = &mut self.drive {
            d.friction.breakaway *= k;
            d.friction.coulomb *= k;
            d.friction.viscous *= k;
        }
    }

    /// Scales the external disturbance's sine and step amplitudes by `k` (1 = as configured,
    /// 0 = none). What `mstfl simulate --disturbance` and a sweep's
    /// `plant_levels.disturbance_scale` apply.
    pub fn scale_disturbance(&mut self, k: f64) {
        self.disturbance.sine_amplitude *= k;
        self.disturbance.step_amplitude *= k;
    }

    /// [`RunConfig::paper`] or [`RunConfig::srex`].
    pub fn for_profile(profile: Profile, subject: Subject, controller: ControllerSpec, seed: u64) -> Self {
        match profile {
            Profile::Ideal => Self::paper(subject, controller, seed),
            Profile::Srex => Self::srex(subject, controller, seed),
        }
    }

    /// "ideal" or "srex" when every plant-side field (truth parameters except the subject,
    /// parameter error, plant substeps, friction, disturbance, sensor, drive, arm, timing,
    /// offset, sample period) equals that profile's, else "custom". The physics engine
    /// (rapier or analytic) does not change the profile.
    pub fn profile_name(&self) -> &'static str {
        let plant_side = |c: &RunConfig| {
            (c.truth, c.substeps, c.friction, c.disturbance, c.sensor, c.drive, c.human, c.timing, c.initial_offset_rad, c.sample_period_s)
        };
        for p in Profile::ALL {
            let mut reference = Self::paper(Subject::A, self.controller, self.seed);
            if p == Profile::Srex {
                reference.apply_srex_plant();
            }
            reference.truth.params.subject = self.truth.params.subject;
            if plant_side(&reference) == plant_side(self) {
                return p.name();
            }
        }
        "custom"
    }

    /// The seeds of the run's random parts.
    pub fn seeds(&self) -> RunSeeds {
        RunSeeds {
            parameter_error: derive_seed(self.seed, 1),
            disturbance: derive_seed(self.seed, 2),
            sensor: derive_seed(self.seed, 3),
            drive: derive_seed(self.seed, 4),
            human: derive_seed(self.seed, 5),
            timing: derive_seed(self.seed, 6),
            faults: derive_seed(self.seed, 7),
        }
    }

    /// Number of samples a run of `duration_s` records: `round(duration_s / sample_period_s)`.
    pub fn steps_for(&self, duration_s: f64) -> Result<usize, ConfigError> {
        let steps = (duration_s / self.sample_period_s).round();
        if !(steps.is_finite() && steps >= 1.0 && steps <= MAX_RECORDED_STEPS as f64) {
            return Err(ConfigError::new(
                "duration_s",
                format!("{duration_s} s at sample_period_s = {} s is {steps} samples; must be 1 ..= {MAX_RECORDED_STEPS}", self.sample_period_s),
            ));
        }
        Ok(steps as usize)
    }

    /// Checks every field (see the module docs) and that the controller can be built from it;
    /// the error names the field by its path.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_fields()?;
        crate::closed_loop::build_controller(self, &self.truth.nominal()).map(|_| ())
    }

    /// The field checks of [`RunConfig::validate`] without building the controller (the
    /// runner builds it once, with the same error mapping).
    pub(crate) fn validate_fields(&self) -> Result<(), ConfigError> {
        self.nominal.validate().map_err(|e| e.within("nominal"))?;
        self.truth.validate().map_err(|e| e.within("truth"))?;
        if !(1..=MAX_SUBSTEPS).contains(&self.substeps) {
            return Err(ConfigError::new("substeps", format!("must be in 1 ..= {MAX_SUBSTEPS} (got {})", self.substeps)));
        }
        self.friction.validate().map_err(|e| e.within("friction"))?;
        self.disturbance.validate().map_err(|e| e.within("disturbance"))?;
        self.sensor.validate().map_err(|e| e.within("sensor"))?;
        positive_upto("sample_period_s", self.sample_period_s, MAX_SAMPLE_PERIOD_S)?;
        if let Some(d) = &self.drive {
            d.validate().map_err(|e| e.within("drive"))?;
            let h = self.sample_period_s / self.substeps as f64;
            if h > MAX_DRIVE_SUBSTEP_S {
                return Err(ConfigError::new("substeps", format!("a compliant drive needs a physics substep of at most {MAX_DRIVE_SUBSTEP_S} s (sample_period_s / substeps = {h} s)")));
            }
        }
        if let Some(h) = &self.human {
            if self.truth.params.subject.is_none() {
                return Err(ConfigError::new("human", "the arm on cuffs needs a subject (truth.params.subject is None)"));
            }
            h.validate().map_err(|e| e.within("human"))?;
        }
        self.timing.validate(self.sample_period_s).map_err(|e| e.within("timing"))?;
        in_range("initial_offset_rad", self.initial_offset_rad, -0.5, 0.5)?;
        let nyquist = 0.5 / self.sample_period_s;
        if !(self.tde_cutoff_hz.is_finite() && self.tde_cutoff_hz >= 0.0 && self.tde_cutoff_hz < nyquist) {
            return Err(ConfigError::new("tde_cutoff_hz", format!("must be finite, >= 0 (0 = off) and below the Nyquist frequency {nyquist} Hz (got {})", self.tde_cutoff_hz)));
        }
        if let Some(d) = self.duration_s {
            in_range("duration_s", d, 0.0, f64::MAX)?;
            self.steps_for(d)?;
        }
        self.faults.validate(self.drive.is_some(), self.sensor.counts_per_rev).map_err(|e| e.within("faults"))?;
        Ok(())
    }
}
