//! From a specification to runs: sampling the levels and building each run's
//! [`RunConfig`]. Deterministic: the same specification gives the same runs, in the same
//! order, on any machine and for any number of threads or workers.
//!
//! # Numbering
//!
//! Run `r` is plant sample `s = r / C` with controller `c = r mod C` (`C` controllers):
//! every controller meets every plant sample, with the same noise (the run seed is the
//! sample's, `derive(seed, s)`), so controllers are compared paired.
//!
//! # Sampling (the levels in [`LEVELS`] order; sample `s`)
//!
//! - **grid**: the Cartesian product of the varying levels, the last varying level fastest;
//!   a range takes its `points` values `lo + (hi − lo) i / (points − 1)`, a list its values.
//! - **random**: `u_d ~ U[0, 1)` for every level `d` (varying or not, so adding a level does not
//!   move the others) from ChaCha8 seeded with `derive(seed, s)`.
//! - **halton**: `u_d = frac(φ_{b_d}(s + 1) + z_d)`, `φ_b` the radical inverse in the `d`-th
//!   prime base, `z_d ~ U[0, 1)` one rotation per level from the master seed.
//!
//! A range maps `u` to `lo + u (hi − lo)`, a list of `n` values to value `⌊u n⌋`.

use crate::population::Anthropometry;
use crate::spec::{ControllerEntry, Level, Preset, Sampling, SpecError, SweepSpec, MAX_RUNS};
use mstfl_core::{MstflGains, PdGains, PidGains, StsmcGains, TdeVelocity};
use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use srex_model::Subject;
use srex_sim::faults::{FaultList, Injection};
use srex_sim::{ControllerClock, ControllerSetup, ControllerSpec, FaultConfig, NominalSpec, RunConfig, ScheduledFault, TriangleTask};

/// The sampled levels, in sampling order (the halton dimension of each is its index).
pub const LEVELS: [&str; 13] = [
    "population.sex",
    "population.height_percentile",
    "population.bmi_percentile",
    "parameter_error.mass_rel",
    "parameter_error.com_abs_m",
    "parameter_error.inertia_rel",
    "parameter_error.armature_rel",
    "plant_levels.friction_scale",
    "plant_levels.disturbance_scale",
    "plant_levels.velocity_noise_std",
    "plant_levels.delay_samples",
    "plant_levels.encoder_counts_per_rev",
    "plant_levels.payload_kg",
];

const PRIMES: [u64; 13] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41];

/// The inputs of one plant sample (the values every column of a row's inputs comes from).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleValues {
    /// "female" or "male".
    pub sex: String,
    /// Stature percentile.
    pub height_percentile: f64,
    /// BMI percentile.
    pub bmi_percentile: f64,
    /// Stature, m.
    pub height_m: f64,
    /// Body mass, kg.
    pub mass_kg: f64,
    /// Parameter-error bounds.
    pub mass_rel: f64,
    /// COM bound, m.
    pub com_abs_m: f64,
    /// Inertia bound.
    pub inertia_rel: f64,
    /// Armature bound.
    pub armature_rel: f64,
    /// Friction scale.
    pub friction_scale: f64,
    /// Disturbance scale.
    pub disturbance_scale: f64,
    /// Velocity noise, rad/s.
    pub velocity_noise_std: f64,
    /// Plant actuation delay, periods.
    pub delay_samples: u64,
    /// Encoder counts per revolution.
    pub encoder_counts_per_rev: u64,
    /// Payload, kg.
    pub payload_kg: f64,
}

/// One run: its number, sample, controller and configuration.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Run number `r`.
    pub run: usize,
    /// Plant sample `s`.
    pub sample: usize,
    /// Controller index `c`.
    pub controller: usize,
    /// The sample's inputs.
    pub values: SampleValues,
    /// The closed-loop configuration (validated by [`Plan::new`]).
    pub config: RunConfig,
}

/// A specification resolved into runs.
pub struct Plan {
    spec: SweepSpec,
    samples: usize,
    setups: Vec<ControllerSetup>,
    grid_shape: Vec<(usize, usize)>,
    rotation: [f64; 13],
    task: TriangleTask<7>,
}

impl std::fmt::Debug for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plan").field("samples", &self.samples).field("controllers", &self.setups.len()).finish_non_exhaustive()
    }
}

fn derive(seed: u64, k: u64) -> u64 {
    // SplitMix64 of (seed, k): independent streams per sample.
    let mut z = seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(0x6A09_E667_F3BC_C909);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let inv = 1.0 / base as f64;
    let (mut f, mut x) = (inv, 0.0);
    while i > 0 {
        x += (i % base) as f64 * f;
        i /= base;
        f *= inv;
    }
    x
}

/// `(number of grid values, varying?)` of a level.
fn level_len<T>(l: &Level<T>, field: &str, grid: bool) -> Result<usize, SpecError> {
    match l {
        Level::Fixed(_) => Ok(1),
        Level::Values { values } if values.is_empty() => Err(SpecError::new(field, "values must not be empty")),
        Level::Values { values } => Ok(values.len()),
        Level::Range { range: [lo, hi], points } => {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(SpecError::new(field, format!("range must be finite with lo <= hi (got [{lo}, {hi}])")));
            }
            match (grid, points) {
                (true, None) => Err(SpecError::new(field, "a grid needs `points` on every range")),
                (true, Some(n)) if *n < 2 || *n > 100_000 => Err(SpecError::new(format!("{field}.points"), format!("must be in 2 ..= 100000 (got {n})"))),
                (true, Some(n)) => Ok(*n),
                (false, _) => Ok(1),
            }
        }
    }
}

fn pick_f64(l: &Level<f64>, u: f64, grid_index: usize) -> f64 {
    match l {
        Level::Fixed(x) => *x,
        // A grid takes every value once (the grid index); the others map `u` to a value.
        Level::Values { values } if grid_index != usize::MAX => values[grid_index.min(values.len() - 1)],
        Level::Values { values } => values[((u * values.len() as f64) as usize).min(values.len() - 1)],
        Level::Range { range: [lo, hi], points } => match points {
            Some(n) if grid_index != usize::MAX => lo + (hi - lo) * grid_index as f64 / (*n - 1) as f64,
            _ => lo + u * (hi - lo),
        },
    }
}

fn pick<T: Clone>(l: &Level<T>, u: f64, grid_index: usize, field: &str) -> Result<T, SpecError> {
    match l {
        Level::Fixed(x) => Ok(x.clone()),
        Level::Values { values } => {
            let i = if grid_index != usize::MAX { grid_index } else { ((u * values.len() as f64) as usize).min(values.len() - 1) };
            Ok(values[i].clone())
        }
        Level::Range { .. } => Err(SpecError::new(field, "takes a value or `values = [...]`, not a range")),
    }
}

impl Plan {
    /// Resolves `spec`: checks every key, builds the controllers, and validates every run's
    /// [`RunConfig`] (the error names the run and the field), so a sweep that starts runs to
    /// the end.
    pub fn new(spec: &SweepSpec) -> Result<Self, SpecError> {
        let plan = Self::new_unchecked(spec)?;
        for r in 0..plan.runs() {
            plan.run(r)?;
        }
        Ok(plan)
    }

    /// [`Plan::new`] without validating every run (a cluster worker, which validates the runs
    /// of its batch; the driver validated them all).
    pub fn new_unchecked(spec: &SweepSpec) -> Result<Self, SpecError> {
        let profile = spec.profile_kind()?;
        spec.plant_kind()?;
        if spec.controllers.is_empty() {
            return Err(SpecError::new("controllers", "at least one controller is needed"));
        }
        for (i, c) in spec.controllers.iter().enumerate() {
            if spec.controllers[..i].iter().any(|d| d.name == c.name) {
                return Err(SpecError::new(format!("controllers[{i}].name"), format!("{:?} is used twice", c.name)));
            }
        }
        for (name, a) in [("population.female", &spec.population.female), ("population.male", &spec.population.male)] {
            a.validate().map_err(|(f, r)| SpecError::new(format!("{name}.{f}"), r))?;
        }
        if spec.output.rows_per_part == 0 || spec.output.rows_per_part > 1_000_000 {
            return Err(SpecError::new("output.rows_per_part", format!("must be in 1 ..= 1000000 (got {})", spec.output.rows_per_part)));
        }
        let grid = spec.sampling == Sampling::Grid;
        let shape = Self::shape(spec, grid)?;
        let samples = match spec.sampling {
            Sampling::Grid => shape.iter().try_fold(1usize, |a, (n, _)| a.checked_mul(*n)).filter(|n| *n <= MAX_RUNS),
            _ => spec.samples.filter(|n| (1..=MAX_RUNS).contains(n)),
        };
        let samples = samples.ok_or_else(|| match spec.sampling {
            Sampling::Grid => SpecError::new("sampling", format!("the grid has more than {MAX_RUNS} samples")),
            _ => SpecError::new("samples", format!("random and halton sampling need `samples` in 1 ..= {MAX_RUNS}")),
        })?;
        if samples.checked_mul(spec.controllers.len()).is_none_or(|n| n > MAX_RUNS) {
            return Err(SpecError::new("controllers", format!("samples × controllers exceeds {MAX_RUNS} runs")));
        }
        let task = srex_report::reproduce::task_at_speed(spec.speed).map_err(|e| SpecError::new(e.field, e.reason))?;
        let setups = spec.controllers.iter().enumerate().map(|(i, c)| controller_setup(c, profile, spec.seed).map_err(|e| SpecError::new(format!("controllers[{i}].{}", e.field), e.reason))).collect::<Result<Vec<_>, _>>()?;
        let mut rng = ChaCha8Rng::seed_from_u64(derive(spec.seed, u64::MAX));
        let rotation = core::array::from_fn(|_| rng.random::<f64>());
        let grid_shape = shape.into_iter().filter(|(n, _)| *n > 1).collect();
        Ok(Self { spec: spec.clone(), samples, setups, grid_shape, rotation, task })
    }

    fn shape(spec: &SweepSpec, grid: bool) -> Result<Vec<(usize, usize)>, SpecError> {
        let p = &spec.population;
        let e = &spec.parameter_error;
        let l = &spec.plant_levels;
        let fixed_u64 = |x: &Option<Level<u64>>, f: &str| x.as_ref().map_or(Ok(1), |x| level_len(x, f, grid));
        let fixed_f64 = |x: &Option<Level<f64>>, f: &str| x.as_ref().map_or(Ok(1), |x| level_len(x, f, grid));
        let lens = [
            level_len(&p.sex, LEVELS[0], grid)?,
            level_len(&p.height_percentile, LEVELS[1], grid)?,
            level_len(&p.bmi_percentile, LEVELS[2], grid)?,
            level_len(&e.mass_rel, LEVELS[3], grid)?,
            level_len(&e.com_abs_m, LEVELS[4], grid)?,
            level_len(&e.inertia_rel, LEVELS[5], grid)?,
            level_len(&e.armature_rel, LEVELS[6], grid)?,
            level_len(&l.friction_scale, LEVELS[7], grid)?,
            level_len(&l.disturbance_scale, LEVELS[8], grid)?,
            fixed_f64(&l.velocity_noise_std, LEVELS[9])?,
            fixed_u64(&l.delay_samples, LEVELS[10])?,
            fixed_u64(&l.encoder_counts_per_rev, LEVELS[11])?,
            level_len(&l.payload_kg, LEVELS[12], grid)?,
        ];
        Ok(lens.into_iter().enumerate().map(|(d, n)| (n, d)).collect())
    }

    /// The specification.
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// Plant samples.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Total runs (samples × controllers).
    pub fn runs(&self) -> usize {
        self.samples * self.setups.len()
    }

    /// The controller setups, in specification order.
    pub fn setups(&self) -> &[ControllerSetup] {
        &self.setups
    }

    /// The task every run tracks.
    pub fn task(&self) -> &TriangleTask<7> {
        &self.task
    }

    /// `u_d` and the grid index of every level for sample `s` (grid index `usize::MAX` when
    /// not a grid).
    fn coordinates(&self, s: usize) -> ([f64; 13], [usize; 13]) {
        let mut u = [0.0; 13];
        let mut g = [usize::MAX; 13];
        match self.spec.sampling {
            Sampling::Grid => {
                let mut rest = s;
                for &(n, d) in self.grid_shape.iter().rev() {
                    g[d] = rest % n;
                    rest /= n;
                }
                for x in g.iter_mut() {
                    if *x == usize::MAX {
                        *x = 0;
                    }
                }
            }
            Sampling::Random => {
                let mut rng = ChaCha8Rng::seed_from_u64(derive(self.spec.seed, s as u64));
                for x in u.iter_mut() {
                    *x = rng.random::<f64>();
                }
            }
            Sampling::Halton => {
                for d in 0..13 {
                    let x = radical_inverse(s as u64 + 1, PRIMES[d]) + self.rotation[d];
                    u[d] = x - x.floor();
                }
            }
        }
        (u, g)
    }

    /// The inputs of plant sample `s`.
    pub fn sample_values(&self, s: usize) -> Result<SampleValues, SpecError> {
        let (u, g) = self.coordinates(s);
        let sp = &self.spec;
        let p = &sp.population;
        let e = &sp.parameter_error;
        let l = &sp.plant_levels;
        let sex = pick(&p.sex, u[0], g[0], LEVELS[0])?;
        let anthro: Anthropometry = match sex.as_str() {
            "female" => p.female,
            "male" => p.male,
            other => return Err(SpecError::new(LEVELS[0], format!("must be \"female\" or \"male\" (got {other:?})"))),
        };
        let hp = pick_f64(&p.height_percentile, u[1], g[1]);
        let bp = pick_f64(&p.bmi_percentile, u[2], g[2]);
        for (f, x) in [(LEVELS[1], hp), (LEVELS[2], bp)] {
            if !(x > 0.0 && x < 100.0) {
                return Err(SpecError::new(f, format!("percentiles must be in (0, 100) (got {x})")));
            }
        }
        let (height_m, mass_kg) = anthro.subject(hp, bp);
        let cfg0 = self.base_config(0.0, 0.0);
        let opt_f64 = |x: &Option<Level<f64>>, d: usize, default: f64| x.as_ref().map_or(default, |x| pick_f64(x, u[d], g[d]));
        let opt_u64 = |x: &Option<Level<u64>>, d: usize, default: u64| x.as_ref().map_or(Ok(default), |x| pick(x, u[d], g[d], LEVELS[d]));
        Ok(SampleValues {
            sex,
            height_percentile: hp,
            bmi_percentile: bp,
            height_m,
            mass_kg,
            mass_rel: pick_f64(&e.mass_rel, u[3], g[3]),
            com_abs_m: pick_f64(&e.com_abs_m, u[4], g[4]),
            inertia_rel: pick_f64(&e.inertia_rel, u[5], g[5]),
            armature_rel: pick_f64(&e.armature_rel, u[6], g[6]),
            friction_scale: pick_f64(&l.friction_scale, u[7], g[7]),
            disturbance_scale: pick_f64(&l.disturbance_scale, u[8], g[8]),
            velocity_noise_std: opt_f64(&l.velocity_noise_std, 9, cfg0.sensor.velocity_noise_std),
            delay_samples: opt_u64(&l.delay_samples, 10, cfg0.timing.actuation_delay_samples as u64)?,
            encoder_counts_per_rev: opt_u64(&l.encoder_counts_per_rev, 11, cfg0.sensor.counts_per_rev)?,
            payload_kg: pick_f64(&l.payload_kg, u[12], g[12]),
        })
    }

    fn base_config(&self, height_m: f64, mass_kg: f64) -> RunConfig {
        let profile = self.spec.profile_kind().unwrap_or(srex_sim::Profile::Ideal);
        RunConfig::for_profile(profile, Subject { height_m, mass_kg }, ControllerSpec::mstfltdc_paper(), self.spec.seed)
    }

    /// Whether the runs carry the payload injection (any payload level non-zero): then every
    /// run, 0 kg included, injects a payload at `t = 0` and steps the controller with the
    /// measured clock, so the payload level is the only difference between runs.
    pub fn injects_payload(&self) -> bool {
        match &self.spec.plant_levels.payload_kg {
            Level::Fixed(x) => *x != 0.0,
            _ => true,
        }
    }

    /// Run `r` (module docs, "Numbering"); the error names the run and the field.
    pub fn run(&self, r: usize) -> Result<RunSpec, SpecError> {
        if r >= self.runs() {
            return Err(SpecError::new("run", format!("must be below {} (got {r})", self.runs())));
        }
        let nc = self.setups.len();
        let (s, c) = (r / nc, r % nc);
        let v = self.sample_values(s)?;
        let mut cfg = self.base_config(v.height_m, v.mass_kg);
        cfg.seed = derive(self.spec.seed, s as u64);
        cfg.plant = self.spec.plant_kind()?;
        cfg.duration_s = self.spec.duration_s;
        cfg.truth.error = srex_sim::ParameterError { mass_rel: v.mass_rel, com_abs_m: v.com_abs_m, inertia_rel: v.inertia_rel, armature_rel: v.armature_rel };
        cfg.scale_friction(v.friction_scale);
        cfg.scale_disturbance(v.disturbance_scale);
        cfg.sensor.velocity_noise_std = v.velocity_noise_std;
        cfg.sensor.counts_per_rev = v.encoder_counts_per_rev;
        cfg.timing.actuation_delay_samples = usize::try_from(v.delay_samples).unwrap_or(usize::MAX);
        if self.injects_payload() {
            let payload = ScheduledFault::new(0.0, Injection::Payload { mass_kg: v.payload_kg });
            let scheduled = FaultList::new(&[payload]).map_err(|e| SpecError::new(LEVELS[12], e.to_string()))?;
            cfg.faults = FaultConfig { clock: ControllerClock::Measured, scheduled, random: None, operator: None };
        }
        let cfg = self.setups[c].apply(cfg);
        let bad = |e: srex_sim::ConfigError| SpecError::new(format!("run {r} (sample {s}, controller {:?}): {}", self.spec.controllers[c].name, e.field), e.reason);
        let scale_ok = |x: f64| x.is_finite() && (0.0..=100.0).contains(&x);
        if !scale_ok(v.friction_scale) {
            return Err(SpecError::new(LEVELS[7], format!("must be finite and in [0, 100] (got {})", v.friction_scale)));
        }
        if !scale_ok(v.disturbance_scale) {
            return Err(SpecError::new(LEVELS[8], format!("must be finite and in [0, 100] (got {})", v.disturbance_scale)));
        }
        cfg.validate().map_err(bad)?;
        Ok(RunSpec { run: r, sample: s, controller: c, values: v, config: cfg })
    }
}

fn law_named(law: Option<&str>, field: &str) -> Result<ControllerSpec, SpecError> {
    let law = law.ok_or_else(|| SpecError::new(field, "is required by this preset"))?;
    ControllerSpec::default_for(law).ok_or_else(|| SpecError::new(field, format!("must be one of {:?} (got {law:?})", ControllerSpec::NAMES)))
}

/// The controller side of one entry (see [`Preset`]); `profile` and `seed` fix the
/// recommended configuration.
pub fn controller_setup(c: &ControllerEntry, profile: srex_sim::Profile, seed: u64) -> Result<ControllerSetup, SpecError> {
    let only = |ok: bool, key: &str| if ok { Ok(()) } else { Err(SpecError::new(key, format!("is not used by preset {:?}", c.preset))) };
    let custom = c.preset == Preset::Custom;
    only(custom || c.gains.is_none(), "gains")?;
    only(custom || c.nominal.is_none(), "nominal")?;
    only(custom || c.m_bar_scale.is_none(), "m_bar_scale")?;
    only(custom || c.tde_cutoff_hz.is_none(), "tde_cutoff_hz")?;
    only(custom || c.tde_delay_samples.is_none(), "tde_delay_samples")?;
    only(custom || c.tde_velocity.is_none(), "tde_velocity")?;
    only(c.preset == Preset::Tuned || c.family.is_none(), "family")?;
    match c.preset {
        Preset::Recommended => {
            only(c.law.as_deref().is_none_or(|l| l.eq_ignore_ascii_case("MSTFLTDC")), "law")?;
            let cfg = RunConfig::for_profile(profile, Subject::A, ControllerSpec::mstfltdc_paper(), seed);
            srex_sim::recommended_setup(&cfg).map_err(|e| SpecError::new(e.field, e.reason))
        }
        Preset::Paper => Ok(ControllerSetup::paper(law_named(c.law.as_deref(), "law")?)),
        Preset::Tuned => {
            only(c.law.is_none(), "law")?;
            let family = c.family.as_deref().ok_or_else(|| SpecError::new("family", "is required by preset \"tuned\""))?;
            srex_report::as_built::tuned_setup(family)
                .ok_or_else(|| SpecError::new("family", format!("must be one of {:?} (got {family:?})", srex_report::as_built::FAMILIES)))
        }
        Preset::Custom => custom_setup(c),
    }
}

fn custom_setup(c: &ControllerEntry) -> Result<ControllerSetup, SpecError> {
    let law = law_named(c.law.as_deref(), "law")?;
    let g = c.gains.unwrap_or_default();
    let need = |x: Option<f64>, k: &str| x.ok_or_else(|| SpecError::new(format!("gains.{k}"), format!("is required by {}", law.name())));
    let unused = |x: Option<f64>, k: &str| if x.is_some() { Err(SpecError::new(format!("gains.{k}"), format!("is not a gain of {}", law.name()))) } else { Ok(()) };
    let gain_err = |e: mstfl_core::GainError| SpecError::new(format!("gains.{}", e.parameter), e.reason.to_string());
    let v = SVector::<f64, 7>::repeat;
    let controller = match law {
        ControllerSpec::Mstfltdc(paper) => {
            for (x, k) in [(g.omega, "omega"), (g.kp, "kp"), (g.ki, "ki"), (g.kd, "kd")] {
                unused(x, k)?;
            }
            ControllerSpec::Mstfltdc(
                MstflGains::uniform(
                    need(g.rho, "rho")?,
                    need(g.lambda1, "lambda1")?,
                    need(g.lambda2, "lambda2")?,
                    g.delta.unwrap_or(paper.delta()[0]),
                    g.alpha.unwrap_or(paper.alpha()[0]),
                    g.p.unwrap_or(paper.p()[0]),
                )
                .map_err(gain_err)?,
            )
        }
        ControllerSpec::Stsmc(_) => {
            for (x, k) in [(g.delta, "delta"), (g.alpha, "alpha"), (g.p, "p"), (g.omega, "omega"), (g.kp, "kp"), (g.ki, "ki"), (g.kd, "kd")] {
                unused(x, k)?;
            }
            ControllerSpec::Stsmc(StsmcGains::uniform(need(g.rho, "rho")?, need(g.lambda1, "lambda1")?, need(g.lambda2, "lambda2")?).map_err(gain_err)?)
        }
        ControllerSpec::Tdc(_) | ControllerSpec::Ctc(_) => {
            for (x, k) in [(g.rho, "rho"), (g.lambda1, "lambda1"), (g.lambda2, "lambda2"), (g.delta, "delta"), (g.alpha, "alpha"), (g.p, "p"), (g.kp, "kp"), (g.ki, "ki"), (g.kd, "kd")] {
                unused(x, k)?;
            }
            let pd = PdGains::critically_damped(need(g.omega, "omega")?).map_err(gain_err)?;
            if matches!(law, ControllerSpec::Tdc(_)) { ControllerSpec::Tdc(pd) } else { ControllerSpec::Ctc(pd) }
        }
        ControllerSpec::Pid(_) => {
            for (x, k) in [(g.rho, "rho"), (g.lambda1, "lambda1"), (g.lambda2, "lambda2"), (g.delta, "delta"), (g.alpha, "alpha"), (g.p, "p"), (g.omega, "omega")] {
                unused(x, k)?;
            }
            ControllerSpec::Pid(PidGains::new(v(need(g.kp, "kp")?), v(need(g.ki, "ki")?), v(need(g.kd, "kd")?)).map_err(gain_err)?)
        }
    };
    let nominal = match c.nominal.as_deref() {
        None => match NominalSpec::paper(&controller) {
            NominalSpec::ModelFree { .. } => NominalSpec::ModelFree { scale: c.m_bar_scale.unwrap_or(srex_sim::DEFAULT_M_BAR_SCALE) },
            NominalSpec::Rnea => NominalSpec::Rnea,
        },
        Some("model_free") => NominalSpec::ModelFree { scale: c.m_bar_scale.unwrap_or(srex_sim::DEFAULT_M_BAR_SCALE) },
        Some("rnea") => NominalSpec::Rnea,
        Some(other) => return Err(SpecError::new("nominal", format!("must be \"model_free\" or \"rnea\" (got {other:?})"))),
    };
    if nominal == NominalSpec::Rnea && c.m_bar_scale.is_some() {
        return Err(SpecError::new("m_bar_scale", "is not used by the RNEA nominal"));
    }
    nominal.validate().map_err(|e| SpecError::new(if e.field == "scale" { "m_bar_scale".into() } else { e.field }, e.reason))?;
    let tde_velocity = match c.tde_velocity.as_deref() {
        None | Some("sampled") => TdeVelocity::Sampled,
        Some("position_difference") => TdeVelocity::PositionDifference,
        Some(other) => return Err(SpecError::new("tde_velocity", format!("must be \"sampled\" or \"position_difference\" (got {other:?})"))),
    };
    let tde_delay_samples = usize::try_from(c.tde_delay_samples.unwrap_or(0)).unwrap_or(usize::MAX);
    Ok(ControllerSetup { controller, nominal, tde_cutoff_hz: c.tde_cutoff_hz.unwrap_or(0.0), tde_delay_samples, tde_velocity })
}
