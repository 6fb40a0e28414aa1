//! The subject's arm as its own chain, coupled to the exoskeleton through the cuffs, with
//! passive joint stiffness and damping and optional involuntary torques (tremor, a spastic
//! catch). Values: `docs/srex-as-built.md` §5 (sheet), fixed before any controller comparison.
//!
//! The arm has the exoskeleton's joint axes (the subject's joints are assumed aligned with
//! the robot's, as the SREx is fitted) and only Winter's segments as inertia
//! ([`srex_model::Subject::link_inertials`]: upper arm, forearm, hand), no armature. It is
//! tied to the exoskeleton **per joint** (the sheet's simplification of §5.1: the nearest
//! distal cuff, `k_perp r² + k_rot`; it underestimates the proximal coupling, see the sheet):
//!
//! ```text
//! τ_cuff   = K_c (q_h − q) + C_c (q̇_h − q̇)                 on the exoskeleton joints (+),
//!                                                          on the arm (−)
//! C_c,i    = 2 ζ_c √(K_c,i M_h,ii(q_start))                 (cuff damping ratio ζ_c)
//! τ_pass   = −K_p (q_h − q_n) − C_p q̇_h                     (relaxed muscles, §5.2)
//! M_h(q_h) q̈_h + C_h q̇_h + G_h = −τ_cuff + τ_pass + τ_tremor + τ_spastic
//! ```
//!
//! integrated at every physics substep `h` by a **linearly implicit** Euler step on the
//! springs and dampers (the arm's massless proximal links make `M_h` singular where joint
//! axes align, e.g. shoulder joints 1 and 3 at `q₂ = 0`; an explicit step would then blow up):
//!
//! ```text
//! (M_h + h (C_c + C_p) + h² (K_c + K_p)) Δq̇_h = h (τ − C_h q̇_h − G_h)      (τ: the right-hand side above at the step's start)
//! q̇_h ← q̇_h + Δq̇_h,   q_h ← q_h + h q̇_h
//! ```
//!
//! which is positive definite whenever `K_c > 0`.
//!
//! Tremor (§5.3): `τ_i = A_i (1 + m sin(2π f_m t + ψ)) sin(2π f t + φ_i)`, phases from the
//! seed. Spastic catch (§5.4) on one joint: stretch velocity `s = max(0, σ q̇_h(t − d) − ω_th)`
//! (`σ = −1`: extension, `q̇ < 0`, stretches the flexors), activation
//! `ȧ = (min(1, K_r s / τ_max) − a)/τ_a`, torque `−σ τ_max a` (resisting the stretch).

use crate::error::{ConfigError, each_in_range, in_range, positive_upto};
use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use srex_model::{Model, Workspace, crba, gravity, nonlinear_effects};
use std::collections::VecDeque;

/// Physiological or pathological tremor at the arm's joints (sheet §5.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tremor<const N: usize> {
    /// Frequency `f`, Hz (4–12 Hz band).
    pub freq_hz: f64,
    /// Amplitude `A_i` per joint, N·m.
    pub amplitude: SVector<f64, N>,
    /// Amplitude modulation depth `m` in `[0, 1]`.
    pub modulation_depth: f64,
    /// Modulation frequency `f_m`, Hz.
    pub modulation_hz: f64,
}

impl Tremor<7> {
    /// The sheet's pathological tremor (essential / parkinsonian class): 6 Hz,
    /// `A = [0, 0, 0, 0.5, 0.2, 0.3, 0.3]` N·m, ±30 % modulation at 0.2 Hz [amplitudes NOT SOURCED].
    pub fn pathological() -> Self {
        Self { freq_hz: 6.0, amplitude: SVector::from([0.0, 0.0, 0.0, 0.5, 0.2, 0.3, 0.3]), modulation_depth: 0.3, modulation_hz: 0.2 }
    }

    /// The sheet's physiological tremor: 8 Hz, 0.003 N·m at the wrist joints, no modulation.
    pub fn physiological() -> Self {
        Self { freq_hz: 8.0, amplitude: SVector::from([0.0, 0.0, 0.0, 0.0, 0.0, 0.003, 0.003]), modulation_depth: 0.0, modulation_hz: 0.2 }
    }
}

/// A velocity-dependent stretch reflex on one joint (sheet §5.4; values NOT SOURCED).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spasticity {
    /// Joint index (0-based). Sheet: the elbow, 3.
    pub joint: usize,
    /// Direction of stretch `σ`: `−1` when a negative joint velocity stretches the muscle.
    pub stretch_sign: f64,
    /// Reflex delay `d`, s. Sheet: 0.040.
    pub delay_s: f64,
    /// Velocity threshold `ω_th`, rad/s. Sheet: 0.52 (30 °/s).
    pub threshold_rad_s: f64,
    /// Reflex gain `K_r`, N·m per rad/s. Sheet: 2.
    pub gain: f64,
    /// Activation time constant `τ_a`, s. Sheet: 0.040.
    pub activation_s: f64,
    /// Saturation `τ_max`, N·m. Sheet: 5.
    pub torque_max: f64,
}

impl Spasticity {
    /// The sheet's elbow catch.
    pub fn elbow() -> Self {
        Self { joint: 3, stretch_sign: -1.0, delay_s: 0.040, threshold_rad_s: 0.52, gain: 2.0, activation_s: 0.040, torque_max: 5.0 }
    }
}

/// The arm's coupling and passive and involuntary torques (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HumanConfig<const N: usize> {
    /// Per-joint cuff stiffness `K_c`, N·m/rad. Sheet §5.1 (Schiebl et al. 2025, per-joint
    /// simplification): `[99, 99, 2.0, 69, 2.0, 28, 28]`.
    pub cuff_stiffness: SVector<f64, N>,
    /// Cuff damping ratio `ζ_c`. Sheet §5.1: 0.3 [NOT SOURCED, 0.1–0.7].
    pub cuff_damping_ratio: f64,
    /// Passive joint stiffness `K_p`, N·m/rad. Sheet §5.2: `[5, 5, 5, 1.0, 1.0, 2.0, 1.0]`.
    pub passive_stiffness: SVector<f64, N>,
    /// Passive joint damping `C_p`, N·m·s/rad. Sheet §5.2: `[0.5, 0.5, 0.5, 0.2, 0.03, 0.03, 0.03]`.
    pub passive_damping: SVector<f64, N>,
    /// Tremor, off by default.
    pub tremor: Option<Tremor<N>>,
    /// Spastic catch, off by default.
    pub spasticity: Option<Spasticity>,
}

impl HumanConfig<7> {
    /// The sheet's healthy, relaxed subject (the paper's experiments): cuffs and passive
    /// joints, no tremor, no spasticity. The neutral posture `q_n` is the task's start pose
    /// (the sheet's 73° elbow neutral is not used: its angle convention is unchecked).
    pub fn srex() -> Self {
        Self {
            cuff_stiffness: SVector::from([99.0, 99.0, 2.0, 69.0, 2.0, 28.0, 28.0]),
            cuff_damping_ratio: 0.3,
            passive_stiffness: SVector::from([5.0, 5.0, 5.0, 1.0, 1.0, 2.0, 1.0]),
            passive_damping: SVector::from([0.5, 0.5, 0.5, 0.2, 0.03, 0.03, 0.03]),
            tremor: None,
            spasticity: None,
        }
    }
}

impl<const N: usize> HumanConfig<N> {
    /// Checks every field; errors name it (`cuff_stiffness[2]`, `spasticity.delay_s`, …).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for i in 0..N {
            positive_upto(&format!("cuff_stiffness[{i}]"), self.cuff_stiffness[i], 1e6)?;
        }
        in_range("cuff_damping_ratio", self.cuff_damping_ratio, 0.0, 5.0)?;
        each_in_range("passive_stiffness", &self.passive_stiffness, 0.0, 1e4)?;
        each_in_range("passive_damping", &self.passive_damping, 0.0, 1e3)?;
        if let Some(t) = &self.tremor {
            in_range("tremor.freq_hz", t.freq_hz, 0.0, 100.0)?;
            each_in_range("tremor.amplitude", &t.amplitude, 0.0, 100.0)?;
            in_range("tremor.modulation_depth", t.modulation_depth, 0.0, 1.0)?;
            in_range("tremor.modulation_hz", t.modulation_hz, 0.0, 100.0)?;
        }
        if let Some(s) = &self.spasticity {
            if s.joint >= N {
                return Err(ConfigError::new("spasticity.joint", format!("must be a joint index < {N} (got {})", s.joint)));
            }
            if !(s.stretch_sign == 1.0 || s.stretch_sign == -1.0) {
                return Err(ConfigError::new("spasticity.stretch_sign", format!("must be 1 or -1 (got {})", s.stretch_sign)));
            }
            in_range("spasticity.delay_s", s.delay_s, 0.0, 1.0)?;
            in_range("spasticity.threshold_rad_s", s.threshold_rad_s, 0.0, 100.0)?;
            in_range("spasticity.gain", s.gain, 0.0, 1e3)?;
            positive_upto("spasticity.activation_s", s.activation_s, 10.0)?;
            in_range("spasticity.torque_max", s.torque_max, 0.0, 1e3)?;
        }
        Ok(())
    }
}

/// The arm's state and its coupling (see the module docs).
#[derive(Clone, Debug)]
pub struct HumanArm<const N: usize> {
    cfg: HumanConfig<N>,
    model: Model<f64, N>,
    ws: Workspace<f64, N>,
    neutral: SVector<f64, N>,
    cuff_damping: SVector<f64, N>,
    tremor_phase: SVector<f64, N>,
    tremor_mod_phase: f64,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    activation: f64,
    history: VecDeque<f64>,
    last_cuff: SVector<f64, N>,
    last_involuntary: SVector<f64, N>,
}

impl<const N: usize> HumanArm<N> {
    /// The arm of `model` (the arm's segments only, no armature: build it with
    /// [`crate::TruthConfig::human_model`]), neutral posture `neutral` (rad), its random
    /// parts (tremor phases) drawn from `seed`.
    pub fn new(cfg: HumanConfig<N>, model: Model<f64, N>, neutral: SVector<f64, N>, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let tremor_phase = SVector::from_fn(|_, _| rng.random_range(0.0..core::f64::consts::TAU));
        let tremor_mod_phase = rng.random_range(0.0..core::f64::consts::TAU);
        let mut ws = Workspace::new();
        let m = crba(&model, &mut ws, &neutral);
        let cuff_damping = SVector::from_fn(|i, _| 2.0 * cfg.cuff_damping_ratio * (cfg.cuff_stiffness[i] * m[(i, i)].max(0.0)).sqrt());
        let z = SVector::zeros();
        Self { cfg, model, ws, neutral, cuff_damping, tremor_phase, tremor_mod_phase, q: neutral, qd: z, activation: 0.0, history: VecDeque::new(), last_cuff: z, last_involuntary: z }
    }

    /// The arm's joint state `(q_h, q̇_h)`.
    pub fn state(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        (self.q, self.qd)
    }

    /// Cuff damping `C_c`, N·m·s/rad.
    pub fn cuff_damping(&self) -> &SVector<f64, N> {
        &self.cuff_damping
    }

    /// Cuff torque on the exoskeleton and the involuntary torque of the last substep, N·m.
    pub fn last_torques(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        (self.last_cuff, self.last_involuntary)
    }

    /// Put the arm at rest in static equilibrium with the exoskeleton at `q_exo` (the cuffs
    /// carry its weight: `K_c (q_exo − q_h) − K_p (q_h − q_n) = G_h(q_h)`, solved by a relaxed
    /// fixed-point iteration; if it does not converge in 200 iterations the arm starts at
    /// `q_exo`, which only lengthens the start transient).
    pub fn reset(&mut self, q_exo: &SVector<f64, N>) {
        self.qd = SVector::zeros();
        self.activation = 0.0;
        self.history.clear();
        self.last_cuff = SVector::zeros();
        self.last_involuntary = SVector::zeros();
        let k = self.cfg.cuff_stiffness + self.cfg.passive_stiffness;
        let mut qh = *q_exo;
        let mut converged = false;
        for _ in 0..200 {
            let g = gravity(&self.model, &mut self.ws, &qh);
            let target = SVector::from_fn(|i, _| (self.cfg.cuff_stiffness[i] * q_exo[i] + self.cfg.passive_stiffness[i] * self.neutral[i] - g[i]) / k[i]);
            let step = target - qh;
            qh += step * 0.5;
            if !qh.iter().all(|x| x.is_finite()) {
                break;
            }
            if step.amax() < 1e-12 {
                converged = true;
                break;
            }
        }
        self.q = if converged { qh } else { *q_exo };
    }

    /// Advance the arm by `h` seconds at plant time `t` against the exoskeleton's joint state
    /// `(q, q̇)`; returns the cuff torque on the exoskeleton, N·m (evaluated at the start of
    /// the substep, the torque the exoskeleton receives over it).
    pub fn advance(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>, t: f64, h: f64) -> SVector<f64, N> {
        let cuff = SVector::from_fn(|i, _| self.cfg.cuff_stiffness[i] * (self.q[i] - q[i]) + self.cuff_damping[i] * (self.qd[i] - qd[i]));
        let mut tau = -cuff;
        for i in 0..N {
            tau[i] += -self.cfg.passive_stiffness[i] * (self.q[i] - self.neutral[i]) - self.cfg.passive_damping[i] * self.qd[i];
        }
        let mut invol = SVector::<f64, N>::zeros();
        if let Some(tr) = &self.cfg.tremor {
            let w = core::f64::consts::TAU;
            let m = 1.0 + tr.modulation_depth * (w * tr.modulation_hz * t + self.tremor_mod_phase).sin();
            for i in 0..N {
                invol[i] += tr.amplitude[i] * m * (w * tr.freq_hz * t + self.tremor_phase[i]).sin();
            }
        }
        if let Some(sp) = self.cfg.spasticity {
            let j = sp.joint;
            let delay_steps = (sp.delay_s / h).round() as usize;
            self.history.push_back(self.qd[j]);
            let delayed = if self.history.len() > delay_steps { self.history.pop_front().unwrap_or(0.0) } else { 0.0 };
            let stretch = (sp.stretch_sign * delayed - sp.threshold_rad_s).max(0.0);
            let u = if sp.torque_max > 0.0 { (sp.gain * stretch / sp.torque_max).min(1.0) } else { 0.0 };
            self.activation += (u - self.activation) * (1.0 - (-h / sp.activation_s).exp());
            invol[j] += -sp.stretch_sign * sp.torque_max * self.activation;
        }
        tau += invol;
        let bias = nonlinear_effects(&self.model, &mut self.ws, &self.q, &self.qd);
        let mut a = crba(&self.model, &mut self.ws, &self.q);
        for i in 0..N {
            a[(i, i)] += h * (self.cuff_damping[i] + self.cfg.passive_damping[i]) + h * h * (self.cfg.cuff_stiffness[i] + self.cfg.passive_stiffness[i]);
        }
        if let Some(chol) = a.cholesky() {
            let dv = chol.solve(&((tau - bias) * h));
            if dv.iter().all(|x| x.is_finite()) {
                self.qd += dv;
                self.q += self.qd * h;
            }
        }
        self.last_cuff = cuff;
        self.last_involuntary = invol;
        cuff
    }
}
