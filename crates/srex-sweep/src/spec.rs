//! The sweep specification: what varies, how it is sampled, which controllers run.
//!
//! One structure, read from TOML by the CLI ([`SweepSpec::from_toml`]) and from the same
//! structure as JSON by Python ([`SweepSpec::from_json`], a `dict` there). Unknown keys are
//! errors (a typo never silently becomes a default). A complete example, every key with its
//! default where it has one:
//!
//! ```toml
//! name = "population"        # a label, stored with the results
//! seed = 1                   # master seed: sampling and every run's noise derive from it
//! sampling = "halton"        # "grid" | "random" | "halton" (low-discrepancy)
//! samples = 64               # plant samples for "random" / "halton" (grid: the product)
//! profile = "srex"           # plant profile: "ideal" | "srex"
//! plant = "analytic"         # physics: "analytic" | "rapier"
//! speed = 1                  # triangle task speed, × the paper's 15 s lap (1 ..= 3)
//! duration_s = 20.0          # run length, s (default: the task's)
//!
//! [population]               # subjects (crate::population)
//! sex = { values = ["female", "male"] }
//! height_percentile = { range = [5.0, 95.0] }
//! bmi_percentile = { range = [5.0, 95.0] }
//! # [population.female] / [population.male]: override the anthropometry of one sex
//!
//! [parameter_error]          # srex_sim::ParameterError bounds; default its defaults
//! mass_rel = 0.2
//! com_abs_m = 0.01
//! inertia_rel = 0.2
//! armature_rel = 0.0
//!
//! [plant_levels]             # default: the profile's own value (scales 1, payload 0)
//! friction_scale = 1.0       # × the profile's friction (drive friction on srex)
//! disturbance_scale = { values = [0.0, 1.0, 2.0] }   # × the profile's disturbance
//! velocity_noise_std = 0.0   # rad/s, white noise on the measured velocity
//! delay_samples = { values = [0, 1, 2] }             # plant actuation delay, periods
//! encoder_counts_per_rev = 200000                    # joint encoder resolution
//! payload_kg = 0.0           # point mass at the tool from t = 0 (needs the srex drive)
//!
//! [[controllers]]            # every plant sample runs every controller
//! name = "MSTFLTDC recommended"
//! preset = "recommended"     # Table 1 + srex_sim::recommended_setup on the profile
//!
//! [[controllers]]
//! name = "TDC tuned"
//! preset = "tuned"           # srex_report::as_built::tuned_setup(family)
//! family = "TDC"
//!
//! [[controllers]]
//! name = "STSMC rho=10"
//! preset = "custom"          # law + gains (uniform over joints) + controller side
//! law = "STSMC"
//! gains = { rho = 10.0, lambda1 = 40.0, lambda2 = 1000.0 }
//! nominal = "model_free"     # "model_free" | "rnea"
//! m_bar_scale = 0.3
//! tde_cutoff_hz = 0.0
//! tde_delay_samples = 0
//! tde_velocity = "sampled"   # "sampled" | "position_difference"
//!
//! [output]
//! mcap_runs = [0, 17]        # runs whose full log is written as MCAP (default none)
//! rows_per_part = 64         # rows per Parquet part file of a local sweep
//! ```
//!
//! A varying level is `{ range = [lo, hi] }` (continuous; a grid needs `points = n`, the
//! values `lo + (hi − lo) i / (n − 1)`) or `{ values = [...] }` (discrete); a bare value is
//! fixed. Every run's [`srex_sim::RunConfig`] is validated before any run starts
//! ([`SweepSpec::validate`]).

use crate::population::Anthropometry;
use serde::{Deserialize, Serialize};
use srex_sim::{PlantKind, Profile};

/// An error in a specification, naming the key by its path (e.g. `plant_levels.delay_samples`,
/// `controllers[2].gains.rho`, `run 41: truth.params.subject.mass_kg`).
#[derive(Clone, Debug, PartialEq)]
pub struct SpecError {
    /// Path of the offending key.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

impl SpecError {
    /// An error at `field`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { field: field.into(), reason: reason.into() }
    }
}

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.field.is_empty() { write!(f, "sweep specification: {}", self.reason) } else { write!(f, "sweep specification: {}: {}", self.field, self.reason) }
    }
}

impl std::error::Error for SpecError {}

/// One level of the sweep: fixed, a continuous range, or a list of values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Level<T> {
    /// Every run uses this value.
    Fixed(T),
    /// Uniform over `[lo, hi]` (random, halton) or `points` evenly spaced values (grid).
    Range {
        /// `[lo, hi]`.
        range: [f64; 2],
        /// Grid points (grid sampling only; at least 2).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        points: Option<usize>,
    },
    /// One of these values (random, halton: each equally likely; grid: each once).
    Values {
        /// The values.
        values: Vec<T>,
    },
}

/// How plant samples are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// The Cartesian product of every varying level (ranges need `points`).
    Grid,
    /// Independent uniform draws, ChaCha8 seeded per sample from the master seed.
    Random,
    /// The Halton sequence (bases 2, 3, 5, … one per level), with a Cranley–Patterson
    /// rotation drawn from the master seed.
    Halton,
}

/// The subjects of [`SweepSpec::population`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSpec {
    /// "female" or "male". Default both.
    #[serde(default = "default_sex")]
    pub sex: Level<String>,
    /// Stature percentile, in `(0, 100)`. Default `range = [5, 95]`.
    #[serde(default = "default_percentile")]
    pub height_percentile: Level<f64>,
    /// BMI percentile, in `(0, 100)`. Default `range = [5, 95]`.
    #[serde(default = "default_percentile")]
    pub bmi_percentile: Level<f64>,
    /// Women's anthropometry. Default [`Anthropometry::female`].
    #[serde(default = "Anthropometry::female")]
    pub female: Anthropometry,
    /// Men's anthropometry. Default [`Anthropometry::male`].
    #[serde(default = "Anthropometry::male")]
    pub male: Anthropometry,
}

fn default_sex() -> Level<String> {
    Level::Values { values: vec!["female".into(), "male".into()] }
}
fn default_percentile() -> Level<f64> {
    Level::Range { range: [5.0, 95.0], points: None }
}

impl Default for PopulationSpec {
    fn default() -> Self {
        Self { sex: default_sex(), height_percentile: default_percentile(), bmi_percentile: default_percentile(), female: Anthropometry::female(), male: Anthropometry::male() }
    }
}

/// Parameter-error bounds ([`srex_sim::ParameterError`]); each may vary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterErrorSpec {
    /// Relative mass error bound, `[0, 1)`. Default 0.2.
    #[serde(default = "d_mass_rel")]
    pub mass_rel: Level<f64>,
    /// COM offset bound per axis, m, `[0, 0.1]`. Default 0.01.
    #[serde(default = "d_com")]
    pub com_abs_m: Level<f64>,
    /// Relative inertia error bound, `[0, 1)`. Default 0.2.
    #[serde(default = "d_inertia_rel")]
    pub inertia_rel: Level<f64>,
    /// Relative armature error bound, `[0, 1)`. Default 0.
    #[serde(default = "d_zero")]
    pub armature_rel: Level<f64>,
}

fn d_mass_rel() -> Level<f64> {
    Level::Fixed(srex_sim::ParameterError::default().mass_rel)
}
fn d_com() -> Level<f64> {
    Level::Fixed(srex_sim::ParameterError::default().com_abs_m)
}
fn d_inertia_rel() -> Level<f64> {
    Level::Fixed(srex_sim::ParameterError::default().inertia_rel)
}
fn d_zero() -> Level<f64> {
    Level::Fixed(0.0)
}
fn d_one() -> Level<f64> {
    Level::Fixed(1.0)
}

impl Default for ParameterErrorSpec {
    fn default() -> Self {
        Self { mass_rel: d_mass_rel(), com_abs_m: d_com(), inertia_rel: d_inertia_rel(), armature_rel: d_zero() }
    }
}

/// Plant levels; a level left out keeps the profile's value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantLevels {
    /// Scale on the profile's friction (the drive's Stribeck friction on `srex`, the link
    /// friction on `ideal`), `[0, 10]`. Default 1.
    #[serde(default = "d_one")]
    pub friction_scale: Level<f64>,
    /// Scale on the profile's disturbance amplitudes (sine and steps), `[0, 100]`. Default 1.
    #[serde(default = "d_one")]
    pub disturbance_scale: Level<f64>,
    /// White noise on the measured velocity, rad/s (the sensor's `velocity_noise_std`).
    /// Default the profile's.
    #[serde(default)]
    pub velocity_noise_std: Option<Level<f64>>,
    /// Plant actuation delay, control periods, `0 ..= 8`. Default the profile's.
    #[serde(default)]
    pub delay_samples: Option<Level<u64>>,
    /// Joint encoder counts per revolution. Default the profile's.
    #[serde(default)]
    pub encoder_counts_per_rev: Option<Level<u64>>,
    /// Point mass at the tool from `t = 0`, kg, `[0, 50]` (srex_sim's `payload` fault; needs
    /// the drive train of `srex`). Default 0.
    #[serde(default = "d_zero")]
    pub payload_kg: Level<f64>,
}

impl Default for PlantLevels {
    fn default() -> Self {
        Self { friction_scale: d_one(), disturbance_scale: d_one(), velocity_noise_std: None, delay_samples: None, encoder_counts_per_rev: None, payload_kg: d_zero() }
    }
}

/// How a controller entry is configured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// MSTFLTDC with Table 1's gains in the library's recommended configuration for the
    /// profile (`srex_sim::recommended_setup` of the profile at subject A and the sweep seed;
    /// fixed over the sweep: the gains are what is tested, not re-tuned per subject).
    Recommended,
    /// The paper's setting of `law` (Table 1 / the fixed baselines, the paper's nominal).
    Paper,
    /// The tuned baseline `family` of the srex reproduction (`srex_report::as_built::tuned_setup`).
    Tuned,
    /// `law` with `gains` and the controller-side keys.
    Custom,
}

/// Uniform gains of a custom controller (only the law's own keys are accepted).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// Surface slope ρ, 1/s (MSTFLTDC, STSMC).
    pub rho: Option<f64>,
    /// λ₁ (MSTFLTDC, STSMC).
    pub lambda1: Option<f64>,
    /// λ₂ (MSTFLTDC, STSMC).
    pub lambda2: Option<f64>,
    /// Reaching-law δ (MSTFLTDC); default Table 1's.
    pub delta: Option<f64>,
    /// Reaching-law α (MSTFLTDC); default Table 1's.
    pub alpha: Option<f64>,
    /// Reaching-law p (MSTFLTDC); default Table 1's.
    pub p: Option<f64>,
    /// PD natural frequency ω, rad/s (TDC, CTC: `K_p = ω²`, `K_d = 2ω`).
    pub omega: Option<f64>,
    /// K_p (PID).
    pub kp: Option<f64>,
    /// K_i (PID).
    pub ki: Option<f64>,
    /// K_d (PID).
    pub kd: Option<f64>,
}

/// One controller of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerEntry {
    /// Label in the results (unique within the sweep).
    pub name: String,
    /// How it is configured.
    pub preset: Preset,
    /// The law (`paper`, `custom`): MSTFLTDC, STSMC, TDC, CTC, PID.
    #[serde(default)]
    pub law: Option<String>,
    /// The tuned family (`tuned`): a name of `srex_report::as_built::FAMILIES`.
    #[serde(default)]
    pub family: Option<String>,
    /// Gains (`custom`).
    #[serde(default)]
    pub gains: Option<GainsSpec>,
    /// "model_free" or "rnea" (`custom`; default the paper's nominal of the law).
    #[serde(default)]
    pub nominal: Option<String>,
    /// Model-free M̄ scale (`custom`, model-free). Default 1.
    #[serde(default)]
    pub m_bar_scale: Option<f64>,
    /// ĥ low-pass, Hz (`custom`). Default 0 (off).
    #[serde(default)]
    pub tde_cutoff_hz: Option<f64>,
    /// Actuation delay the TDE compensates, samples (`custom`). Default 0.
    #[serde(default)]
    pub tde_delay_samples: Option<u64>,
    /// "sampled" or "position_difference" (`custom`). Default "sampled".
    #[serde(default)]
    pub tde_velocity: Option<String>,
}

/// Output options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Runs whose full log is written to `mcap/run-NNNNNN.mcap`.
    #[serde(default)]
    pub mcap_runs: Vec<u64>,
    /// Rows per Parquet part of a local sweep (also flushed every 10 s). Default 64.
    #[serde(default = "d_rows_per_part")]
    pub rows_per_part: usize,
}

fn d_rows_per_part() -> usize {
    64
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { mcap_runs: Vec::new(), rows_per_part: d_rows_per_part() }
    }
}

/// A sweep specification (module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// A label.
    #[serde(default)]
    pub name: String,
    /// Master seed.
    pub seed: u64,
    /// Sampling method.
    pub sampling: Sampling,
    /// Plant samples (random, halton); ignored by grid.
    #[serde(default)]
    pub samples: Option<usize>,
    /// "ideal" or "srex".
    pub profile: String,
    /// "analytic" or "rapier". Default "analytic".
    #[serde(default = "d_plant")]
    pub plant: String,
    /// Triangle speed. Default 1.
    #[serde(default = "d_speed")]
    pub speed: usize,
    /// Run length, s. Default the task's.
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Subjects.
    #[serde(default)]
    pub population: PopulationSpec,
    /// Parameter error.
    #[serde(default)]
    pub parameter_error: ParameterErrorSpec,
    /// Plant levels.
    #[serde(default)]
    pub plant_levels: PlantLevels,
    /// Controllers (at least one).
    pub controllers: Vec<ControllerEntry>,
    /// Output options.
    #[serde(default)]
    pub output: OutputSpec,
}

fn d_plant() -> String {
    "analytic".into()
}
fn d_speed() -> usize {
    1
}

/// Largest number of runs one specification may hold.
pub const MAX_RUNS: usize = 10_000_000;

impl SweepSpec {
    /// Reads a TOML specification (module docs). Errors name the key (or the line).
    pub fn from_toml(text: &str) -> Result<Self, SpecError> {
        toml::from_str(text).map_err(|e| SpecError::new(e.span().map_or(String::new(), |s| locate(text, s.start)), e.message().to_string()))
    }

    /// Reads the same structure as JSON (what Python's `dict` becomes).
    pub fn from_json(text: &str) -> Result<Self, SpecError> {
        serde_json::from_str(text).map_err(|e| SpecError::new(format!("line {} column {}", e.line(), e.column()), e.to_string()))
    }

    /// The specification as JSON with every default filled in (stored with the results; its
    /// SHA-256 is [`SweepSpec::fingerprint`]).
    pub fn canonical_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// SHA-256 (hex) of [`SweepSpec::canonical_json`]: a results directory belongs to exactly
    /// one specification.
    pub fn fingerprint(&self) -> String {
        use sha2::Digest;
        let d = sha2::Sha256::digest(self.canonical_json().as_bytes());
        d.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The plant profile.
    pub fn profile_kind(&self) -> Result<Profile, SpecError> {
        Profile::from_name(&self.profile).ok_or_else(|| SpecError::new("profile", format!("must be \"ideal\" or \"srex\" (got {:?})", self.profile)))
    }

    /// The physics engine.
    pub fn plant_kind(&self) -> Result<PlantKind, SpecError> {
        PlantKind::from_name(&self.plant).ok_or_else(|| SpecError::new("plant", format!("must be \"analytic\" or \"rapier\" (got {:?})", self.plant)))
    }
}

fn locate(text: &str, offset: usize) -> String {
    let line = text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1;
    format!("line {line}")
}
