//! `run_config`: a `RunConfig` from its public constructors (`paper`, `srex`) with arbitrary
//! fields overwritten by arbitrary values, through `RunConfig::validate`, `recommended_setup`
//! and, when valid, a very short `srex_sim::run`.
//!
//! Invariants:
//! - no panic, hang or absurd allocation;
//! - an error names a field (a path under one of `RunConfig`'s fields) and a reason;
//! - `validate` and `run` agree: a configuration that validates runs (`Ok`);
//! - an `Ok` run has finite commanded torques;
//! - a recommended setup of a valid configuration is itself valid.

use crate::Num;
use crate::controller::LawIn;
use arbitrary::Arbitrary;
use mstfl_core::{MstflGains, PdGains, PidGains, StsmcGains, TdeVelocity};
use srex_model::Subject;
use srex_sim::{ConfigError, ControllerSpec, DriveConfig, HumanConfig, NominalSpec, PlantKind, RunConfig, Spasticity, Trajectory, Tremor, VelocitySource};

/// The top-level fields of `RunConfig`: every error's path starts with one of them.
pub const FIELDS: [&str; 19] = [
    "controller",
    "nominal",
    "truth",
    "plant",
    "substeps",
    "friction",
    "disturbance",
    "sensor",
    "drive",
    "human",
    "timing",
    "initial_offset_rad",
    "tde_cutoff_hz",
    "tde_delay_samples",
    "tde_velocity",
    "sample_period_s",
    "duration_s",
    "seed",
    "deployment",
];

/// A scalar `f64` field of `RunConfig` (per-joint ones take the joint from [`Set::F64`]).
#[derive(Arbitrary, Clone, Copy, Debug)]
pub enum F {
    // truth.params
    DS,
    DE,
    DW,
    ToolOffset,
    BaseMountX,
    ExoMass,
    ExoComX,
    ExoComZ,
    ExoIxx,
    ExoIxy,
    ExoIzz,
    Armature,
    QMin,
    QMax,
    QdMax,
    TauMax,
    GravityZ,
    GravityX,
    SubjectHeight,
    SubjectMass,
    // truth.error
    MassRel,
    ComAbs,
    InertiaRel,
    ArmatureRel,
    // friction
    Viscous,
    Coulomb,
    Epsilon,
    // disturbance
    SineAmplitude,
    FreqLo,
    FreqHi,
    StepAmplitude,
    StepInterval,
    StepRise,
    Horizon,
    // sensor
    VelocityNoise,
    // drive
    GearRatio,
    TorqueConstant,
    TorqueConstantError,
    BackEmf,
    Resistance,
    CurrentLag,
    CurrentPeak,
    VoltageMax,
    Ripple,
    RipplePerRev,
    Cogging,
    K1,
    K2,
    K3,
    T1,
    T2,
    LostMotion,
    DampingRatio,
    Breakaway,
    DriveCoulomb,
    StribeckVelocity,
    DriveViscous,
    // human
    CuffStiffness,
    CuffDamping,
    PassiveStiffness,
    PassiveDamping,
    TremorFreq,
    TremorAmplitude,
    TremorDepth,
    TremorModHz,
    SpasticitySign,
    SpasticityDelay,
    SpasticityThreshold,
    SpasticityGain,
    SpasticityActivation,
    SpasticityTorque,
    // timing and the rest
    Jitter,
    InitialOffset,
    TdeCutoff,
    SamplePeriod,
    Duration,
    NominalScale,
}

/// One edit of the configuration.
#[derive(Arbitrary, Clone, Debug)]
pub enum Set {
    /// A numeric field (joint `j mod 7` for per-joint fields).
    F64(F, u8, Num),
    /// `substeps`.
    Substeps(u16),
    /// `sensor.counts_per_rev`.
    Counts(u64),
    /// `timing.actuation_delay_samples`.
    ActuationDelay(u8),
    /// `tde_delay_samples`.
    TdeDelay(u8),
    /// `human.spasticity.joint`.
    SpasticityJoint(u8),
    /// `seed`.
    Seed(u64),
    /// `plant`: analytic (true) or rapier.
    Analytic(bool),
    /// `sensor.velocity`: backward difference (true) or true velocity.
    BackwardDifference(bool),
    /// `sensor.one_sample_delay`.
    OneSampleDelay(bool),
    /// `tde_velocity`: position difference (true) or sampled.
    PositionDifference(bool),
    /// `drive.encoder_on_motor`.
    EncoderOnMotor(bool),
    /// `drive`: the SREx drive or none.
    Drive(bool),
    /// `human`: the SREx arm on cuffs or none.
    Human(bool),
    /// `human.tremor`: pathological or none.
    Tremor(bool),
    /// `human.spasticity`: the elbow catch or none.
    Spasticity(bool),
    /// `truth.params.subject`: A or none.
    Subject(bool),
    /// `nominal`: RNEA (true) or model-free at its current scale.
    Rnea(bool),
    /// `deployment`: the controller's deployment configuration (true) or the law as published.
    Deployment(bool),
    /// `duration_s = None` (the task's duration; the harness caps it).
    NoDuration,
    /// The controller and gains (kept unchanged when the gains constructor refuses them).
    Controller(LawIn),
}

/// One fuzz case.
#[derive(Arbitrary, Clone, Debug)]
pub struct Case {
    /// `RunConfig::srex` (true) or `RunConfig::paper`.
    pub srex: bool,
    /// The edits.
    pub sets: Vec<Set>,
    /// Also ask for `recommended_setup`.
    pub recommend: bool,
}

fn field(cfg: &mut RunConfig, f: F, j: u8) -> Option<&mut f64> {
    let j = usize::from(j) % 7;
    let p = &mut cfg.truth.params;
    Some(match f {
        F::DS => &mut p.d_s,
        F::DE => &mut p.d_e,
        F::DW => &mut p.d_w,
        F::ToolOffset => &mut p.tool_offset,
        F::BaseMountX => &mut p.base_mount.translation.vector[0],
        F::ExoMass => &mut p.exo_links[j].mass,
        F::ExoComX => &mut p.exo_links[j].com[0],
        F::ExoComZ => &mut p.exo_links[j].com[2],
        F::ExoIxx => &mut p.exo_links[j].inertia[(0, 0)],
        F::ExoIxy => &mut p.exo_links[j].inertia[(0, 1)],
        F::ExoIzz => &mut p.exo_links[j].inertia[(2, 2)],
        F::Armature => &mut p.armature[j],
        F::QMin => &mut p.limits[j].q_min,
        F::QMax => &mut p.limits[j].q_max,
        F::QdMax => &mut p.limits[j].qd_max,
        F::TauMax => &mut p.limits[j].tau_max,
        F::GravityZ => &mut p.gravity[2],
        F::GravityX => &mut p.gravity[0],
        F::SubjectHeight => &mut p.subject.as_mut()?.height_m,
        F::SubjectMass => &mut p.subject.as_mut()?.mass_kg,
        F::MassRel => &mut cfg.truth.error.mass_rel,
        F::ComAbs => &mut cfg.truth.error.com_abs_m,
        F::InertiaRel => &mut cfg.truth.error.inertia_rel,
        F::ArmatureRel => &mut cfg.truth.error.armature_rel,
        F::Viscous => &mut cfg.friction.viscous[j],
        F::Coulomb => &mut cfg.friction.coulomb[j],
        F::Epsilon => &mut cfg.friction.epsilon,
        F::SineAmplitude => &mut cfg.disturbance.sine_amplitude[j],
        F::FreqLo => &mut cfg.disturbance.freq_hz[0],
        F::FreqHi => &mut cfg.disturbance.freq_hz[1],
        F::StepAmplitude => &mut cfg.disturbance.step_amplitude[j],
        F::StepInterval => &mut cfg.disturbance.step_interval_s,
        F::StepRise => &mut cfg.disturbance.step_rise_s,
        F::Horizon => &mut cfg.disturbance.horizon_s,
        F::VelocityNoise => &mut cfg.sensor.velocity_noise_std,
        F::GearRatio => &mut cfg.drive.as_mut()?.gear_ratio[j],
        F::TorqueConstant => &mut cfg.drive.as_mut()?.torque_constant[j],
        F::TorqueConstantError => &mut cfg.drive.as_mut()?.torque_constant_error,
        F::BackEmf => &mut cfg.drive.as_mut()?.back_emf_constant[j],
        F::Resistance => &mut cfg.drive.as_mut()?.resistance_ohm[j],
        F::CurrentLag => &mut cfg.drive.as_mut()?.current_lag_s,
        F::CurrentPeak => &mut cfg.drive.as_mut()?.current_peak_a[j],
        F::VoltageMax => &mut cfg.drive.as_mut()?.voltage_max_v,
        F::Ripple => &mut cfg.drive.as_mut()?.ripple,
        F::RipplePerRev => &mut cfg.drive.as_mut()?.ripple_per_motor_rev,
        F::Cogging => &mut cfg.drive.as_mut()?.cogging_motor_nm[j],
        F::K1 => &mut cfg.drive.as_mut()?.stiffness.k1[j],
        F::K2 => &mut cfg.drive.as_mut()?.stiffness.k2[j],
        F::K3 => &mut cfg.drive.as_mut()?.stiffness.k3[j],
        F::T1 => &mut cfg.drive.as_mut()?.stiffness.t1[j],
        F::T2 => &mut cfg.drive.as_mut()?.stiffness.t2[j],
        F::LostMotion => &mut cfg.drive.as_mut()?.lost_motion_rad,
        F::DampingRatio => &mut cfg.drive.as_mut()?.damping_ratio,
        F::Breakaway => &mut cfg.drive.as_mut()?.friction.breakaway[j],
        F::DriveCoulomb => &mut cfg.drive.as_mut()?.friction.coulomb[j],
        F::StribeckVelocity => &mut cfg.drive.as_mut()?.friction.stribeck_velocity,
        F::DriveViscous => &mut cfg.drive.as_mut()?.friction.viscous[j],
        F::CuffStiffness => &mut cfg.human.as_mut()?.cuff_stiffness[j],
        F::CuffDamping => &mut cfg.human.as_mut()?.cuff_damping_ratio,
        F::PassiveStiffness => &mut cfg.human.as_mut()?.passive_stiffness[j],
        F::PassiveDamping => &mut cfg.human.as_mut()?.passive_damping[j],
        F::TremorFreq => &mut cfg.human.as_mut()?.tremor.as_mut()?.freq_hz,
        F::TremorAmplitude => &mut cfg.human.as_mut()?.tremor.as_mut()?.amplitude[j],
        F::TremorDepth => &mut cfg.human.as_mut()?.tremor.as_mut()?.modulation_depth,
        F::TremorModHz => &mut cfg.human.as_mut()?.tremor.as_mut()?.modulation_hz,
        F::SpasticitySign => &mut cfg.human.as_mut()?.spasticity.as_mut()?.stretch_sign,
        F::SpasticityDelay => &mut cfg.human.as_mut()?.spasticity.as_mut()?.delay_s,
        F::SpasticityThreshold => &mut cfg.human.as_mut()?.spasticity.as_mut()?.threshold_rad_s,
        F::SpasticityGain => &mut cfg.human.as_mut()?.spasticity.as_mut()?.gain,
        F::SpasticityActivation => &mut cfg.human.as_mut()?.spasticity.as_mut()?.activation_s,
        F::SpasticityTorque => &mut cfg.human.as_mut()?.spasticity.as_mut()?.torque_max,
        F::Jitter => &mut cfg.timing.jitter_s,
        F::InitialOffset => &mut cfg.initial_offset_rad,
        F::TdeCutoff => &mut cfg.tde_cutoff_hz,
        F::SamplePeriod => &mut cfg.sample_period_s,
        F::Duration => cfg.duration_s.get_or_insert(0.01),
        F::NominalScale => match &mut cfg.nominal {
            NominalSpec::ModelFree { scale } => scale,
            NominalSpec::Rnea => return None,
        },
    })
}

/// The gains of `law` on 7 joints, if their constructor accepts them (a refusal must name
/// its parameter).
pub fn controller_spec(law: &LawIn) -> Option<ControllerSpec> {
    let r = match law {
        LawIn::Mstfltdc(rho, l1, l2, d, a, p) => {
            MstflGains::new(rho.get::<f64, 7>(3.2), l1.get(10.0), l2.get(2.0), d.get(0.5), a.get(0.5), p.get(15.0)).map(ControllerSpec::Mstfltdc)
        }
        LawIn::Stsmc(rho, l1, l2) => StsmcGains::new(rho.get::<f64, 7>(3.2), l1.get(10.0), l2.get(2.0)).map(ControllerSpec::Stsmc),
        LawIn::Tdc(kp, kd) => PdGains::new(kp.get::<f64, 7>(400.0), kd.get(40.0)).map(ControllerSpec::Tdc),
        LawIn::Ctc(kp, kd) => PdGains::new(kp.get::<f64, 7>(400.0), kd.get(40.0)).map(ControllerSpec::Ctc),
        LawIn::Pid(kp, ki, kd) => PidGains::new(kp.get::<f64, 7>(200.0), ki.get(100.0), kd.get(10.0)).map(ControllerSpec::Pid),
    };
    match r {
        Ok(s) => Some(s),
        Err(e) => {
            assert!(!e.parameter.is_empty() && !e.reason.is_empty(), "unnamed GainError {e:?}");
            None
        }
    }
}

/// Applies one edit.
pub fn apply(cfg: &mut RunConfig, s: &Set) {
    match s {
        Set::F64(f, j, v) => {
            if let Some(x) = field(cfg, *f, *j) {
                *x = v.get();
            }
        }
        Set::Substeps(n) => cfg.substeps = usize::from(*n),
        Set::Counts(c) => cfg.sensor.counts_per_rev = *c,
        Set::ActuationDelay(d) => cfg.timing.actuation_delay_samples = usize::from(*d),
        Set::TdeDelay(d) => cfg.tde_delay_samples = usize::from(*d),
        Set::SpasticityJoint(j) => {
            if let Some(s) = cfg.human.as_mut().and_then(|h| h.spasticity.as_mut()) {
                s.joint = usize::from(*j);
            }
        }
        Set::Seed(s) => cfg.seed = *s,
        Set::Analytic(a) => cfg.plant = if *a { PlantKind::Analytic } else { PlantKind::Rapier },
        Set::BackwardDifference(b) => cfg.sensor.velocity = if *b { VelocitySource::BackwardDifference } else { VelocitySource::True },
        Set::OneSampleDelay(b) => cfg.sensor.one_sample_delay = *b,
        Set::PositionDifference(b) => cfg.tde_velocity = if *b { TdeVelocity::PositionDifference } else { TdeVelocity::Sampled },
        Set::EncoderOnMotor(b) => {
            if let Some(d) = cfg.drive.as_mut() {
                d.encoder_on_motor = *b;
            }
        }
        Set::Drive(b) => cfg.drive = b.then(DriveConfig::srex),
        Set::Human(b) => cfg.human = b.then(HumanConfig::srex),
        Set::Tremor(b) => {
            if let Some(h) = cfg.human.as_mut() {
                h.tremor = b.then(Tremor::pathological);
            }
        }
        Set::Spasticity(b) => {
            if let Some(h) = cfg.human.as_mut() {
                h.spasticity = b.then(Spasticity::elbow);
            }
        }
        Set::Subject(b) => cfg.truth.params.subject = b.then_some(Subject::A),
        Set::Rnea(b) => {
            cfg.nominal = if *b {
                NominalSpec::Rnea
            } else {
                match cfg.nominal {
                    NominalSpec::Rnea => NominalSpec::ModelFree { scale: srex_sim::DEFAULT_M_BAR_SCALE },
                    m => m,
                }
            }
        }
        Set::Deployment(b) => cfg.deployment = *b,
        Set::NoDuration => cfg.duration_s = None,
        Set::Controller(law) => {
            if let Some(c) = controller_spec(law) {
                cfg.controller = c;
            }
        }
    }
}

/// Most control periods a fuzzed run simulates, and most physics substeps over the run: a
/// run stays below about 20 ms of wall time.
pub const MAX_RUN_STEPS: usize = 8;
/// See [`MAX_RUN_STEPS`].
pub const MAX_RUN_SUBSTEPS: usize = 400;

fn check_error(e: &ConfigError, what: &str) {
    let top = e.field.split(['.', '[']).next().unwrap_or("");
    assert!(FIELDS.contains(&top), "{what}: error names no RunConfig field: {e:?}");
    assert!(!e.reason.is_empty(), "{what}: error without a reason: {e:?}");
}

/// Runs one case and asserts the invariants. `task` is the trajectory of the short runs.
pub fn check(case: &Case, task: &dyn Trajectory<7>) {
    let base = if case.srex { RunConfig::srex } else { RunConfig::paper };
    let mut cfg = base(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
    for s in case.sets.iter().take(64) {
        apply(&mut cfg, s);
    }
    if let Err(e) = cfg.validate() {
        check_error(&e, "validate");
        // `run` refuses it too, naming the same field (its own duration cap aside).
        if let Err(e2) = srex_sim::run(&RunConfig { duration_s: Some(cfg.sample_period_s), ..cfg }, task) {
            check_error(&e2, "run");
        } else if e.field != "duration_s" {
            panic!("validate refuses ({e}) but run accepts the configuration");
        }
        return;
    }
    if case.recommend {
        match srex_sim::recommended_setup(&cfg) {
            Ok(setup) => {
                let rec = setup.apply(cfg);
                if let Err(e) = rec.validate() {
                    panic!("the recommended setup of a valid configuration is invalid: {e} ({setup:?})");
                }
            }
            Err(e) => check_error(&e, "recommended_setup"),
        }
    }
    // A short run: at most MAX_RUN_STEPS periods and MAX_RUN_SUBSTEPS substeps in all.
    let steps = (MAX_RUN_SUBSTEPS / cfg.substeps.max(1)).clamp(1, MAX_RUN_STEPS);
    let requested = cfg.duration_s.map_or(steps, |d| cfg.steps_for(d).unwrap_or(steps));
    let short = RunConfig { duration_s: Some(requested.min(steps) as f64 * cfg.sample_period_s), ..cfg };
    match srex_sim::run(&short, task) {
        Ok(r) => {
            for (k, tau) in r.recording.tau.iter().enumerate() {
                assert!(tau.iter().all(|x| x.is_finite()), "sample {k}: non-finite commanded torque {tau:?}");
            }
        }
        Err(e) => panic!("a configuration that validates does not run: {e}"),
    }
}
