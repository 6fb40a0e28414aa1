//! The *true* plant model: the controller's nominal with a seeded parameter error, plus the
//! subject's arm, which the nominal does not know (DESIGN.md §7).

use crate::error::{ConfigError, fraction, in_range};
use crate::loads::{DisturbanceConfig, Friction, JointLoads};
use nalgebra::{SVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use srex_model::{Inertial, Model, SrexParams, Subject, srex};

/// Parameter error of the true model relative to the nominal, drawn per link from the seed
/// given to [`ParameterError::apply`] (the runner derives it from the run's master seed; ChaCha8; for link `i = 0 … N−1` in order: `u_m`, then `u_c` (3 draws), then `u_I`, then
/// `u_a`, each `U(−1, 1)`):
///
/// ```text
/// m' = m (1 + mass_rel · u_m)
/// c' = c + com_abs_m · u_c                 (each axis, link frame, m)
/// I' = I (1 + inertia_rel · u_I)           (inertia about the COM, stays positive definite)
/// a' = a (1 + armature_rel · u_a)          (joint armature, kg·m²)
/// ```
///
/// Defaults ([`ParameterError::default`]): masses ±20 %, COMs ±1 cm per axis, inertias ±20 %,
/// armature exact (the reflected rotor inertia comes from data sheets). Relative errors must
/// be in `[0, 1)`, the COM bound in `[0, 0.1]` m ([`ParameterError::validate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterError {
    /// Relative mass error bound. Default 0.2.
    pub mass_rel: f64,
    /// COM offset bound per axis, m. Default 0.01.
    pub com_abs_m: f64,
    /// Relative inertia error bound. Default 0.2.
    pub inertia_rel: f64,
    /// Relative armature error bound. Default 0.
    pub armature_rel: f64,
}

impl Default for ParameterError {
    fn default() -> Self {
        Self { mass_rel: 0.2, com_abs_m: 0.01, inertia_rel: 0.2, armature_rel: 0.0 }
    }
}

impl ParameterError {
    /// No error (the true model equals the nominal plus the human arm).
    pub fn none() -> Self {
        Self { mass_rel: 0.0, com_abs_m: 0.0, inertia_rel: 0.0, armature_rel: 0.0 }
    }

    /// Checks every field: `mass_rel`, `inertia_rel`, `armature_rel` in `[0, 1)` (so masses,
    /// inertias and armatures stay positive), `com_abs_m` in `[0, 0.1]` m.
    pub fn validate(&self) -> Result<(), ConfigError> {
        fraction("mass_rel", self.mass_rel)?;
        in_range("com_abs_m", self.com_abs_m, 0.0, 0.1)?;
        fraction("inertia_rel", self.inertia_rel)?;
        fraction("armature_rel", self.armature_rel)
    }

    /// The nominal model with this error applied, drawn from `seed` (see the type docs).
    pub fn apply<const N: usize>(&self, nominal: &Model<f64, N>, seed: u64) -> Model<f64, N> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draws = [[0.0; 6]; N];
        for d in draws.iter_mut() {
            for x in d.iter_mut() {
                *x = rng.random_range(-1.0..=1.0);
            }
        }
        let m = nominal.map_inertials(|i, l| {
            let d = &draws[i];
            Inertial {
                mass: l.mass * (1.0 + self.mass_rel * d[0]),
                com: l.com + Vector3::new(d[1], d[2], d[3]) * self.com_abs_m,
                inertia: l.inertia * (1.0 + self.inertia_rel * d[4]),
            }
        });
        let arm = SVector::from_fn(|i, _| nominal.armature()[i] * (1.0 + self.armature_rel * draws[i][5]));
        m.with_armature(arm)
    }
}

/// The true model: `err` applied to `nominal` (drawn from `seed`), then `human[i]` rigidly
/// added to link `i` ([`Inertial::combined`]; the human is not perturbed, its parameters come
/// from Winter's table, DESIGN.md §6).
pub fn true_model<const N: usize>(nominal: &Model<f64, N>, human: &[Inertial<f64>; N], err: &ParameterError, seed: u64) -> Model<f64, N> {
    err.apply(nominal, seed).map_inertials(|i, l| l.combined(&human[i]))
}

/// Subject height range accepted by [`TruthConfig::validate`], m (Winter's table is for adults).
pub const SUBJECT_HEIGHT_RANGE_M: (f64, f64) = (1.0, 2.5);
/// Subject body-mass range accepted by [`TruthConfig::validate`], kg.
pub const SUBJECT_MASS_RANGE_KG: (f64, f64) = (20.0, 200.0);

/// Configuration of the SREx truth. The subject has one owner, `params.subject`: the
/// controller's nominal is `srex(params)` **without** it (the exoskeleton alone, no error),
/// the plant is the nominal with `error` applied plus the subject's arm from
/// [`Subject::link_inertials`] (`None` = the exoskeleton alone).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthConfig {
    /// Exoskeleton parameters shared by nominal and plant, and the subject strapped in.
    pub params: SrexParams,
    /// Parameter error of the exoskeleton links.
    pub error: ParameterError,
}

impl TruthConfig {
    /// Default exoskeleton with `subject` strapped in and the default parameter error.
    pub fn with_subject(subject: Subject) -> Self {
        Self { params: SrexParams { subject: Some(subject), ..SrexParams::default() }, error: ParameterError::default() }
    }

    /// The subject strapped in, if any.
    pub fn subject(&self) -> Option<Subject> {
        self.params.subject
    }

    /// Checks every field: the subject's height in [`SUBJECT_HEIGHT_RANGE_M`] and mass in
    /// [`SUBJECT_MASS_RANGE_KG`]; the exoskeleton parameters give a valid model
    /// ([`Model::validate`]: finite, positive masses and inertias, ordered limits); the
    /// parameter error ([`ParameterError::validate`]). Field paths start at `params`/`error`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(s) = self.params.subject {
            let (h0, h1) = SUBJECT_HEIGHT_RANGE_M;
            let (m0, m1) = SUBJECT_MASS_RANGE_KG;
            in_range("params.subject.height_m", s.height_m, h0, h1)?;
            in_range("params.subject.mass_kg", s.mass_kg, m0, m1)?;
        }
        for (name, x) in [("d_s", self.params.d_s), ("d_e", self.params.d_e), ("d_w", self.params.d_w), ("tool_offset", self.params.tool_offset)] {
            in_range(&format!("params.{name}"), x, 0.0, 2.0)?;
        }
        self.error.validate().map_err(|e| e.within("error"))?;
        srex(&self.params).validate().map_err(|e| ConfigError::new("params", format!("not a valid SREx model: {e}")))
    }

    /// The controller's nominal model (exoskeleton only, no error).
    pub fn nominal(&self) -> Model<f64, 7> {
        srex(&SrexParams { subject: None, ..self.params })
    }

    /// The true exoskeleton alone (its parameter error drawn from `seed`, no arm): the link
    /// side of a plant whose arm is its own chain ([`crate::HumanArm`]).
    pub fn exo_true_model(&self, seed: u64) -> Model<f64, 7> {
        self.error.apply(&self.nominal(), seed)
    }

    /// The subject's arm as a chain with the exoskeleton's joints: Winter's segments
    /// ([`Subject::link_inertials`]) on massless links, no armature (`None` without a subject).
    pub fn human_model(&self) -> Option<Model<f64, 7>> {
        let s = self.params.subject?;
        let human = s.link_inertials(&self.params);
        Some(self.nominal().map_inertials(|i, _| human[i]).with_armature(SVector::zeros()))
    }

    /// The true plant model, its parameter error drawn from `seed`.
    pub fn true_model(&self, seed: u64) -> Model<f64, 7> {
        let human = self.params.subject.map_or([Inertial::zero(); 7], |s| s.link_inertials(&self.params));
        true_model(&self.nominal(), &human, &self.error, seed)
    }
}

/// Joint loads with the torque limits of `model` (`τ_max` from [`Model::limits`]), the given
/// friction and the disturbance drawn from `disturbance` with `seed`.
pub fn loads_from_model<const N: usize>(model: &Model<f64, N>, friction: Friction<N>, disturbance: &DisturbanceConfig<N>, seed: u64) -> JointLoads<N> {
    JointLoads { tau_max: SVector::from_fn(|i, _| model.limits()[i].tau_max), friction, disturbance: disturbance.build(seed) }
}
