//! The gain checker (mstfl-core `check_gains`) in C structs: the paper's Lyapunov conditions
//! near and far from the surface, the Moreno–Osorio robustness conditions and the
//! time-delay-estimation condition with an actuation delay. Optional parts are flagged
//! `has_*` (input: non-zero means present; output: `true` when computed).

use crate::config::{tde_velocity, Real};
use crate::status::{text, MstflGainError, MstflStatus, MSTFL_STATUS_INVALID_PARAMETER, MSTFL_STATUS_MISALIGNED, MSTFL_STATUS_NULL_POINTER, MSTFL_STATUS_OK, MSTFL_TEXT_LEN};
use core::ffi::c_char;
use mstfl_core::check::{Condition, LyapunovAnalysis, PerturbationBound, TdeReport};
use mstfl_core::{check_gains, GainCheckInput, GainError, GainReport, TdeCheckInput, TdeLoop};

/// The time-delay-estimation condition's inputs (mstfl-core `TdeCheckInput` and `TdeLoop`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflTdeCheckInput<T> {
    /// Smallest eigenvalue `μ_min > 0` of `M(q)⁻¹M̄` over the sampled configurations (scale 1), –.
    pub mu_min: T,
    /// Largest eigenvalue `μ_max ≥ μ_min`, –.
    pub mu_max: T,
    /// The `M̄` scale `k > 0` the controller uses, –.
    pub scale: T,
    /// Required margin on the spectral radius, `radius < 1 − margin`, `0 ≤ margin < 1`.
    pub margin: T,
    /// Plant actuation delay `d`, samples (`≤ 8`).
    pub delay_samples: u32,
    /// Delay the TDE compensates (the controller's `actuation_delay_samples`), samples (`≤ 8`).
    pub compensated_delay_samples: u32,
    /// The plant's velocity estimator, `MSTFL_TDE_VELOCITY_*`.
    pub velocity: u32,
    /// The pairing the TDE uses (the controller's `tde_velocity`), `MSTFL_TDE_VELOCITY_*`.
    pub paired_velocity: u32,
    /// Gain `a ∈ (0, 1]` of the `ĥ` low-pass; 1 = none.
    pub filter_gain: T,
}

/// Inputs of the gain check (mstfl-core `GainCheckInput`); `mstfl_f*_gain_check_input_paper`
/// fills Table 1's gains, `t_s = 1.25 ms`, `σ = 1`, `δ = 0.5`, `s₀ = 1`, `w₀ = 0`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflGainCheckInput<T> {
    /// λ₁ > 0, rad^½/s^{3/2}.
    pub lambda1: T,
    /// λ₂ > 0, rad/s³.
    pub lambda2: T,
    /// Control period `t_s > 0`, s.
    pub sample_period_s: T,
    /// Lipschitz constant σ of (18), in `[0, 1]` (1 is the worst case).
    pub sigma: T,
    /// Non-zero: run the far-from-surface analysis (Remark A1) with `delta`.
    pub has_delta: u32,
    /// Reaching-law floor δ ∈ (0, 1).
    pub delta: T,
    /// Initial surface value `s₀`, rad/s, for the bound (35).
    pub s0: T,
    /// Initial integral state `w₀`, rad/s², for the bound (35).
    pub w0: T,
    /// Non-zero: check the Moreno–Osorio conditions with `delta1`, `delta2`.
    pub has_perturbation: u32,
    /// `δ₁ ≥ 0`, rad^½/s^{3/2}.
    pub delta1: T,
    /// `δ₂ ≥ 0`, rad/s³.
    pub delta2: T,
    /// Non-zero: check the TDE condition with `tde`.
    pub has_tde: u32,
    /// The TDE condition's inputs.
    pub tde: MstflTdeCheckInput<T>,
}

/// One inequality `lhs > rhs` with its margin `lhs − rhs`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflCondition<T> {
    /// What the inequality says (e.g. `"lambda1 > 2 sigma ts"`), NUL-terminated.
    pub name: [c_char; MSTFL_TEXT_LEN],
    /// Left-hand side.
    pub lhs: T,
    /// Right-hand side (`+∞` when it cannot be met).
    pub rhs: T,
    /// `lhs − rhs`; the condition holds when it is `> 0`.
    pub margin: T,
    /// Whether `lhs > rhs`.
    pub holds: bool,
}

/// The Lyapunov analysis of one gain pair (paper Section 2.4).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflLyapunov<T> {
    /// λ₁ used.
    pub lambda1: T,
    /// λ₂ used.
    pub lambda2: T,
    /// `λ₁ > 2σt_s`.
    pub c1: MstflCondition<T>,
    /// `λ₂ > σ²t_s²λ₁/(8λ₁ − 16σt_s)`.
    pub c2: MstflCondition<T>,
    /// `R` of (21), row-major.
    pub r: [[T; 2]; 2],
    /// `D` of (31), row-major.
    pub d: [[T; 2]; 2],
    /// Eigenvalues of `R`, ascending.
    pub eig_r: [T; 2],
    /// Eigenvalues of `D`, ascending.
    pub eig_d: [T; 2],
    /// `det D`.
    pub det_d: T,
    /// `V(γ₀)`.
    pub v0: T,
    /// Whether `D ≻ 0`, so that `time_bound` is set.
    pub has_time_bound: bool,
    /// The finite-time bound (35), s (0 when `has_time_bound` is false).
    pub time_bound: T,
    /// Both conditions hold.
    pub holds: bool,
}

/// The TDE condition's result (mstfl-core `TdeReport`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflTdeReport<T> {
    /// Whether `stable_mu` is set.
    pub has_stable_mu: bool,
    /// The `μ` interval over which the loop is stable with the margin.
    pub stable_mu: [T; 2],
    /// Whether `stable_scale` is set.
    pub has_stable_scale: bool,
    /// The `M̄` scales for which the loop is stable at every observed `μ`.
    pub stable_scale: [T; 2],
    /// Whether `recommended` is set.
    pub has_recommended: bool,
    /// The recommended scale and its worst radius.
    pub recommended: [T; 2],
    /// The worst spectral radius at the used scale over `[μ_min, μ_max]`.
    pub worst_radius: T,
    /// `1 − margin > worst_radius`.
    pub condition: MstflCondition<T>,
}

/// The checker's report (mstfl-core `GainReport`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflGainReport<T> {
    /// Near the surface (`Q = 1`), with `(λ₁, λ₂)`.
    pub near: MstflLyapunov<T>,
    /// Whether `far` is set (the input had `has_delta`).
    pub has_far: bool,
    /// Far from the surface (`Q → δ`), with `(λ₁/δ, λ₂/δ)`.
    pub far: MstflLyapunov<T>,
    /// Whether `robust_near` is set (the input had `has_perturbation`).
    pub has_robust_near: bool,
    /// Moreno–Osorio conditions with `(λ₁, λ₂)`.
    pub robust_near: [MstflCondition<T>; 2],
    /// Whether `robust_far` is set (`has_perturbation` and `has_delta`).
    pub has_robust_far: bool,
    /// Moreno–Osorio conditions with `(λ₁/δ, λ₂/δ)`.
    pub robust_far: [MstflCondition<T>; 2],
    /// Whether `tde` is set (the input had `has_tde`).
    pub has_tde: bool,
    /// The TDE condition.
    pub tde: MstflTdeReport<T>,
    /// Every computed condition holds.
    pub all_hold: bool,
}

fn cond<T: Real>(c: &Condition<T>) -> MstflCondition<T> {
    MstflCondition { name: text(c.name), lhs: c.lhs, rhs: c.rhs, margin: c.margin, holds: c.holds }
}

fn empty_cond<T: Real>() -> MstflCondition<T> {
    MstflCondition { name: [0; MSTFL_TEXT_LEN], lhs: T::zero(), rhs: T::zero(), margin: T::zero(), holds: false }
}

fn mat<T: Real>(m: &nalgebra::Matrix2<T>) -> [[T; 2]; 2] {
    [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]]
}

fn lyap<T: Real>(a: &LyapunovAnalysis<T>) -> MstflLyapunov<T> {
    MstflLyapunov {
        lambda1: a.lambda1,
        lambda2: a.lambda2,
        c1: cond(&a.c1),
        c2: cond(&a.c2),
        r: mat(&a.r),
        d: mat(&a.d),
        eig_r: a.eig_r,
        eig_d: a.eig_d,
        det_d: a.det_d,
        v0: a.v0,
        has_time_bound: a.time_bound.is_some(),
        time_bound: a.time_bound.unwrap_or(T::zero()),
        holds: a.holds(),
    }
}

fn empty_lyap<T: Real>() -> MstflLyapunov<T> {
    let z = T::zero();
    MstflLyapunov {
        lambda1: z,
        lambda2: z,
        c1: empty_cond(),
        c2: empty_cond(),
        r: [[z; 2]; 2],
        d: [[z; 2]; 2],
        eig_r: [z; 2],
        eig_d: [z; 2],
        det_d: z,
        v0: z,
        has_time_bound: false,
        time_bound: z,
        holds: false,
    }
}

fn pair<T: Real>(p: Option<(T, T)>) -> (bool, [T; 2]) {
    p.map_or((false, [T::zero(); 2]), |(a, b)| (true, [a, b]))
}

fn tde_report<T: Real>(t: &TdeReport<T>) -> MstflTdeReport<T> {
    let (has_stable_mu, stable_mu) = pair(t.stable_mu);
    let (has_stable_scale, stable_scale) = pair(t.stable_scale);
    let (has_recommended, recommended) = pair(t.recommended);
    MstflTdeReport { has_stable_mu, stable_mu, has_stable_scale, stable_scale, has_recommended, recommended, worst_radius: t.worst_radius, condition: cond(&t.condition) }
}

fn report<T: Real>(r: &GainReport<T>) -> MstflGainReport<T> {
    let conds = |c: &Option<[Condition<T>; 2]>| c.map_or((false, [empty_cond(), empty_cond()]), |[a, b]| (true, [cond(&a), cond(&b)]));
    let (has_robust_near, robust_near) = conds(&r.robust_near);
    let (has_robust_far, robust_far) = conds(&r.robust_far);
    let z = T::zero();
    MstflGainReport {
        near: lyap(&r.near),
        has_far: r.far.is_some(),
        far: r.far.as_ref().map_or_else(empty_lyap, lyap),
        has_robust_near,
        robust_near,
        has_robust_far,
        robust_far,
        has_tde: r.tde.is_some(),
        tde: r.tde.as_ref().map_or(
            MstflTdeReport { has_stable_mu: false, stable_mu: [z; 2], has_stable_scale: false, stable_scale: [z; 2], has_recommended: false, recommended: [z; 2], worst_radius: z, condition: empty_cond() },
            tde_report,
        ),
        all_hold: r.all_hold(),
    }
}

impl<T: Real> MstflGainCheckInput<T> {
    pub(crate) fn parse(&self) -> Result<GainCheckInput<T>, GainError> {
        let tde = if self.has_tde != 0 {
            let t = &self.tde;
            let tde_loop = TdeLoop {
                delay_samples: t.delay_samples as usize,
                compensated_delay_samples: t.compensated_delay_samples as usize,
                velocity: tde_velocity(t.velocity, "velocity")?,
                paired_velocity: tde_velocity(t.paired_velocity, "paired_velocity")?,
                filter_gain: t.filter_gain,
            };
            Some(TdeCheckInput { mu_min: t.mu_min, mu_max: t.mu_max, scale: t.scale, margin: t.margin, tde_loop })
        } else {
            None
        };
        Ok(GainCheckInput {
            lambda1: self.lambda1,
            lambda2: self.lambda2,
            sample_period_s: self.sample_period_s,
            sigma: self.sigma,
            delta: (self.has_delta != 0).then_some(self.delta),
            s0: self.s0,
            w0: self.w0,
            perturbation: (self.has_perturbation != 0).then_some(PerturbationBound { delta1: self.delta1, delta2: self.delta2 }),
            tde,
        })
    }

    pub(crate) fn paper() -> Self {
        let p = GainCheckInput::<T>::paper();
        let z = T::zero();
        Self {
            lambda1: p.lambda1,
            lambda2: p.lambda2,
            sample_period_s: p.sample_period_s,
            sigma: p.sigma,
            has_delta: u32::from(p.delta.is_some()),
            delta: p.delta.unwrap_or(z),
            s0: p.s0,
            w0: p.w0,
            has_perturbation: 0,
            delta1: z,
            delta2: z,
            has_tde: 0,
            tde: MstflTdeCheckInput { mu_min: z, mu_max: z, scale: T::one(), margin: z, delay_samples: 0, compensated_delay_samples: 0, velocity: 0, paired_velocity: 0, filter_gain: T::one() },
        }
    }
}

/// Runs the checker.
///
/// # Safety
/// See the exported `mstfl_f*_check_gains`.
pub(crate) unsafe fn check<T: Real>(input: *const MstflGainCheckInput<T>, out: *mut MstflGainReport<T>, err: *mut MstflGainError) -> MstflStatus {
    if input.is_null() || out.is_null() {
        return MSTFL_STATUS_NULL_POINTER;
    }
    if !input.is_aligned() || !out.is_aligned() || (!err.is_null() && !err.is_aligned()) {
        return MSTFL_STATUS_MISALIGNED;
    }
    // SAFETY: non-null, aligned; the caller promises a valid object.
    let input = unsafe { &*input };
    match input.parse().and_then(|i| check_gains(&i)) {
        Ok(r) => {
            // SAFETY: non-null, aligned, writable by contract.
            unsafe { out.write(report(&r)) };
            MSTFL_STATUS_OK
        }
        Err(e) => {
            if !err.is_null() {
                // SAFETY: non-null, aligned, writable by contract.
                unsafe { err.write(MstflGainError::from_core(&e)) };
            }
            MSTFL_STATUS_INVALID_PARAMETER
        }
    }
}
