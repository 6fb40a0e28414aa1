//! Gain-condition checker: the paper's Lyapunov conditions (Section 2.4, Appendix A.2),
//! the finite-time bound (35), a standard super-twisting robustness condition, and the
//! time-delay-estimation condition on a constant `M̄` (DESIGN.md §5).
//!
//! For one joint of the reduced closed loop (19), with `γ = [|s|^½ sign(s), w]ᵀ` and
//! `V = γᵀRγ` (21):
//!
//! ```text
//! R   = [[λ₁²/2 + 2λ₂, −λ₁/2], [−λ₁/2, 1]]
//! A_s = [[−λ₁/2, 1/2], [−λ₂, 0]]                                  (26)
//! M   = [[λ₁²/2 + 2λ₂, −λ₁/4], [−λ₁/4, 0]]                          (29)
//! D   = −(A_sᵀR + R A_s + σ t_s M)                                  (31)
//!     = (λ₁/2) [[λ₁² + 2λ₂ − σt_s(λ₁ + 4λ₂/λ₁), σt_s/2 − λ₁], [σt_s/2 − λ₁, 1]]
//! ```
//!
//! `D ≻ 0` exactly when `λ₁ > 2σt_s` and `λ₂ > σ²t_s²λ₁ / (8λ₁ − 16σt_s)` (the paper's
//! conditions, after (31)); then `s` reaches 0 within (35)
//! `T = 2 √λ_max(R) V^½(γ₀) / λ_min(D)`.

use crate::math::{c, sig_half};
use crate::GainError;
pub use crate::tde_loop::{polynomial_radius, schur_stable, schur_stable_within, TdeLoop, TdeVelocity, TDE_POLY_LEN};
use core::fmt;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, DimDiff, DimSub, Matrix2, RealField, SMatrix, SVector, U1};

/// One inequality `lhs > rhs`, with its margin `lhs − rhs`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition<T> {
    /// What the inequality says, e.g. `"lambda1 > 2 sigma ts"`.
    pub name: &'static str,
    /// Left-hand side.
    pub lhs: T,
    /// Right-hand side (`+∞` when the inequality cannot be met, e.g. a zero denominator).
    pub rhs: T,
    /// `lhs − rhs`; the condition holds when it is `> 0`.
    pub margin: T,
    /// Whether `lhs > rhs`.
    pub holds: bool,
}

impl<T: RealField + Copy> Condition<T> {
    fn new(name: &'static str, lhs: T, rhs: T) -> Self {
        Self { name, lhs, rhs, margin: lhs - rhs, holds: lhs > rhs }
    }
}

/// Eigenvalues of a symmetric 2×2 matrix in ascending order (closed form).
pub fn sym2_eigenvalues<T: RealField + Copy>(m: &Matrix2<T>) -> [T; 2] {
    let half = c::<T>(0.5);
    let mean = (m[(0, 0)] + m[(1, 1)]) * half;
    let diff = (m[(0, 0)] - m[(1, 1)]) * half;
    let off = (m[(0, 1)] + m[(1, 0)]) * half;
    let r = (diff * diff + off * off).sqrt();
    [mean - r, mean + r]
}

/// The Lyapunov analysis for one pair of gains `(λ₁, λ₂)` (Section 2.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LyapunovAnalysis<T: RealField + Copy> {
    /// λ₁ used.
    pub lambda1: T,
    /// λ₂ used.
    pub lambda2: T,
    /// `λ₁ > 2σt_s`.
    pub c1: Condition<T>,
    /// `λ₂ > σ²t_s²λ₁/(8λ₁ − 16σt_s)`.
    pub c2: Condition<T>,
    /// `R` of (21).
    pub r: Matrix2<T>,
    /// `D` of (31), computed as `−(A_sᵀR + R A_s + σt_s M)`.
    pub d: Matrix2<T>,
    /// Eigenvalues of `R`, ascending.
    pub eig_r: [T; 2],
    /// Eigenvalues of `D`, ascending.
    pub eig_d: [T; 2],
    /// `det D`.
    pub det_d: T,
    /// `V(γ₀) = γ₀ᵀRγ₀`.
    pub v0: T,
    /// The finite-time bound (35), s; `None` when `D` is not positive definite.
    pub time_bound: Option<T>,
}

impl<T: RealField + Copy> LyapunovAnalysis<T> {
    /// Analyses `(λ₁, λ₂)` with `σ t_s` and the initial state `(s₀, w₀)`.
    pub fn new(lambda1: T, lambda2: T, sigma: T, ts: T, s0: T, w0: T) -> Self {
        let (two, half, quarter) = (c::<T>(2.0), c::<T>(0.5), c::<T>(0.25));
        let st = sigma * ts;
        let r11 = lambda1 * lambda1 * half + two * lambda2;
        let r = Matrix2::new(r11, -lambda1 * half, -lambda1 * half, T::one());
        let a_s = Matrix2::new(-lambda1 * half, half, -lambda2, T::zero());
        let m = Matrix2::new(r11, -lambda1 * quarter, -lambda1 * quarter, T::zero());
        let d = -(a_s.transpose() * r + r * a_s + m * st);
        let c1 = Condition::new("lambda1 > 2 sigma ts", lambda1, two * st);
        let den = c::<T>(8.0) * lambda1 - c::<T>(16.0) * st;
        let rhs2 = if den > T::zero() { st * st * lambda1 / den } else { c(f64::INFINITY) };
        let c2 = Condition::new("lambda2 > sigma^2 ts^2 lambda1 / (8 lambda1 - 16 sigma ts)", lambda2, rhs2);
        let eig_r = sym2_eigenvalues(&r);
        let eig_d = sym2_eigenvalues(&d);
        let det_d = d[(0, 0)] * d[(1, 1)] - d[(0, 1)] * d[(1, 0)];
        let g = nalgebra::Vector2::new(sig_half(s0), w0);
        let v0 = (g.transpose() * r * g)[(0, 0)];
        let time_bound = (eig_d[0] > T::zero()).then(|| two * eig_r[1].sqrt() * v0.sqrt() / eig_d[0]);
        Self { lambda1, lambda2, c1, c2, r, d, eig_r, eig_d, det_d, v0, time_bound }
    }

    /// Both paper conditions hold (equivalently `D ≻ 0`).
    pub fn holds(&self) -> bool {
        self.c1.holds && self.c2.holds
    }
}

/// Bounds on the perturbation of the reduced loop for the Moreno–Osorio condition.
///
/// Writing (19) as the perturbed super-twisting algorithm
/// `ẋ₁ = −k₁|x₁|^½ sign(x₁) + x₂ + ρ₁`, `ẋ₂ = −k₂ sign(x₁) + ρ₂` with `x₁ = s`:
/// `δ₁` bounds the state-dependent part `|ρ₁| ≤ δ₁|s|^½` (the paper's `ϱ` of eq. 20), and
/// `δ₂ = L` bounds the rate of the TDE error, `|Δḣ| ≤ L` (rad/s³), which enters as `ρ₂`
/// once `x₂ = w + Δh`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerturbationBound<T> {
    /// `δ₁ ≥ 0` (rad^½/s^{3/2}).
    pub delta1: T,
    /// `δ₂ = L ≥ 0` (rad/s³).
    pub delta2: T,
}

/// The sufficient condition of Moreno & Osorio (2012), "Strict Lyapunov functions for the
/// super-twisting algorithm", *IEEE Trans. Automatic Control* 57(4), 1035–1040:
/// the perturbed super-twisting algorithm converges in finite time, robustly, if
///
/// ```text
/// k₁ > 2δ₁,    k₂ > k₁ (5δ₁k₁ + 6δ₂ + 4(δ₁ + δ₂/k₁)²) / (2(k₁ − 2δ₁))
/// ```
///
/// (with `δ₁ = 0` this is `k₂ > 3δ₂ + 2δ₂²/k₁²`).
pub fn moreno_osorio<T: RealField + Copy>(k1: T, k2: T, bound: &PerturbationBound<T>) -> [Condition<T>; 2] {
    let (d1, d2) = (bound.delta1, bound.delta2);
    let two = c::<T>(2.0);
    let c1 = Condition::new("k1 > 2 delta1", k1, two * d1);
    let rhs = if k1 > two * d1 {
        let t = d1 + d2 / k1;
        k1 * (c::<T>(5.0) * d1 * k1 + c::<T>(6.0) * d2 + c::<T>(4.0) * t * t) / (two * (k1 - two * d1))
    } else {
        c(f64::INFINITY)
    };
    [c1, Condition::new("k2 > k1 (5 d1 k1 + 6 d2 + 4 (d1 + d2/k1)^2) / (2 (k1 - 2 d1))", k2, rhs)]
}

/// Inputs of [`check_gains`], validated by [`GainCheckInput::validate`].
///
/// | field | symbol, unit | valid range | why |
/// |---|---|---|---|
/// | `lambda1` | λ₁, rad^½/s^{3/2} | finite, `> 0` | gain of (16); `R ≻ 0` needs `λ₁ ≠ 0`, and the conditions divide by it |
/// | `lambda2` | λ₂, rad/s³ | finite, `> 0` | gain of (16) |
/// | `sample_period_s` | t_s, s | finite, `> 0` | the sampling period (paper: [`crate::PAPER_SAMPLE_PERIOD_S`] = 1.25 ms) |
/// | `sigma` | σ of (18), – | `0 ≤ σ ≤ 1` | (A2) `σ = 1/(1 + 1/t)²` lies in `[0, 1)` for `t ≥ 0` (Appendix A.1: "`0 ≤ σ ≤ 1`"); `1` is its limit and the worst case |
/// | `delta` | δ of (15), – | `None`, or `0 < δ < 1` | the reaching-law floor, as in [`crate::MstflGains`] |
/// | `s0` | s₀, rad/s | finite | initial state of the bound (35) |
/// | `w0` | w₀, rad/s² | finite | initial state of the bound (35) |
/// | `perturbation` | δ₁, δ₂ | `None`, or both finite and `≥ 0` | bounds of absolute values |
/// | `tde` | [`TdeCheckInput`] | `None`, or see [`TdeCheckInput::validate`] | the TDE condition with an actuation delay |
///
/// Consistency: every number the analysis derives must be finite — `λ₁²`, `λ₂` and their
/// `λ/δ` versions in `R` (21), `σ t_s R₁₁` in `D` (31), and `V(γ₀)` — so gains or initial
/// states so large that these overflow are rejected too (naming `lambda1`, `lambda2`,
/// `delta`, `sample_period_s`, `s0` or `w0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainCheckInput<T> {
    /// λ₁ > 0.
    pub lambda1: T,
    /// λ₂ > 0.
    pub lambda2: T,
    /// Control period t_s > 0, s (paper: [`crate::PAPER_SAMPLE_PERIOD_S`]).
    pub sample_period_s: T,
    /// Lipschitz constant σ of (18), in `[0, 1]`; the paper's `σ = 1/(1 + 1/t)²` lies in `[0, 1)`, so `σ = 1` is the worst case.
    pub sigma: T,
    /// Reaching-law floor δ ∈ (0, 1) for the Remark A1 analysis with `λ/δ`; `None` skips it.
    pub delta: Option<T>,
    /// Initial surface value `s₀` (rad/s) for the bound (35).
    pub s0: T,
    /// Initial integral state `w₀` (rad/s²) for the bound (35).
    pub w0: T,
    /// Perturbation bounds for the Moreno–Osorio condition; `None` skips it.
    pub perturbation: Option<PerturbationBound<T>>,
    /// The time-delay-estimation condition with an actuation delay ([`TdeCheckInput`],
    /// built by [`TdeCondition::check_input`]); `None` skips it.
    pub tde: Option<TdeCheckInput<T>>,
}

impl<T: RealField + Copy> GainCheckInput<T> {
    /// Table 1 gains (`λ₁ = 10, λ₂ = 2, δ = 0.5`), `t_s = 1.25 ms`, `σ = 1`, `s₀ = 1`, `w₀ = 0`.
    pub fn paper() -> Self {
        Self {
            lambda1: c(10.0),
            lambda2: c(2.0),
            sample_period_s: c(crate::PAPER_SAMPLE_PERIOD_S),
            sigma: T::one(),
            delta: Some(c(0.5)),
            s0: T::one(),
            w0: T::zero(),
            perturbation: None,
            tde: None,
        }
    }

    /// Checks every field against the table above; the error names the first bad field
    /// (`joint` is always `None`: the checker is per joint already).
    pub fn validate(&self) -> Result<(), GainError> {
        let (zero, one) = (T::zero(), T::one());
        let err = |parameter, reason| Err(GainError { parameter, joint: None, reason });
        let positive = |x: T| x.is_finite() && x > zero;
        if !positive(self.lambda1) {
            return err("lambda1", "must be finite and > 0");
        }
        if !positive(self.lambda2) {
            return err("lambda2", "must be finite and > 0");
        }
        if !positive(self.sample_period_s) {
            return err("sample_period_s", "must be finite and > 0");
        }
        if !(self.sigma >= zero && self.sigma <= one) {
            return err("sigma", "must lie in [0, 1]");
        }
        if let Some(d) = self.delta {
            if !(d > zero && d < one) {
                return err("delta", "must lie in (0, 1)");
            }
        }
        if !self.s0.is_finite() {
            return err("s0", "must be finite");
        }
        if !self.w0.is_finite() {
            return err("w0", "must be finite");
        }
        if let Some(p) = self.perturbation {
            if !(p.delta1.is_finite() && p.delta1 >= zero) {
                return err("delta1", "must be finite and >= 0");
            }
            if !(p.delta2.is_finite() && p.delta2 >= zero) {
                return err("delta2", "must be finite and >= 0");
            }
        }
        if let Some(t) = &self.tde {
            t.validate()?;
        }
        // Consistency: the largest matrices the analysis builds must be finite. The far
        // analysis (λ/δ) is the larger one; blame δ only when the near one is fine.
        let (two, half) = (c::<T>(2.0), c::<T>(0.5));
        let r11 = |l1: T, l2: T| l1 * l1 * half + two * l2;
        if !(self.lambda1 * self.lambda1).is_finite() {
            return err("lambda1", "too large: lambda1^2 overflows");
        }
        if !r11(self.lambda1, self.lambda2).is_finite() {
            return err("lambda2", "too large: lambda1^2/2 + 2 lambda2 overflows");
        }
        let d = self.delta.unwrap_or(one);
        let r11_far = r11(self.lambda1 / d, self.lambda2 / d);
        if !r11_far.is_finite() {
            return err("delta", "too small for these gains: lambda/delta overflows");
        }
        if !(self.sigma * self.sample_period_s * r11_far).is_finite() {
            return err("sample_period_s", "too large: sigma ts (lambda1^2/2 + 2 lambda2) overflows");
        }
        if !(self.w0 * self.w0).is_finite() {
            return err("w0", "too large: w0^2 overflows");
        }
        let (l1_far, g0) = (self.lambda1 / d, sig_half(self.s0));
        let v0 = r11_far * self.s0.abs() - l1_far * g0 * self.w0 + self.w0 * self.w0;
        if !v0.is_finite() {
            return err("s0", "too large: V(gamma0) overflows");
        }
        Ok(())
    }
}

/// The checker's report: readable with `Display`, inspectable field by field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainReport<T: RealField + Copy> {
    /// What was checked.
    pub input: GainCheckInput<T>,
    /// Near the surface (`Q = 1`): the analysis of Section 2.4 with `(λ₁, λ₂)`.
    pub near: LyapunovAnalysis<T>,
    /// Far from the surface (`Q → δ`, Remark A1): the same with `(λ₁/δ, λ₂/δ)`.
    pub far: Option<LyapunovAnalysis<T>>,
    /// Moreno–Osorio conditions with `(λ₁, λ₂)`.
    pub robust_near: Option<[Condition<T>; 2]>,
    /// Moreno–Osorio conditions with `(λ₁/δ, λ₂/δ)`.
    pub robust_far: Option<[Condition<T>; 2]>,
    /// The TDE condition with the actuation delay ([`TdeReport`]), when `input.tde` is set.
    pub tde: Option<TdeReport<T>>,
}

impl<T: RealField + Copy> GainReport<T> {
    /// Every computed condition holds (the TDE condition included, when checked).
    pub fn all_hold(&self) -> bool {
        let robust = |r: &Option<[Condition<T>; 2]>| r.is_none_or(|c| c.iter().all(|c| c.holds));
        self.near.holds()
            && self.far.is_none_or(|f| f.holds())
            && robust(&self.robust_near)
            && robust(&self.robust_far)
            && self.tde.is_none_or(|t| t.condition.holds)
    }
}

/// Validates `input` ([`GainCheckInput::validate`]) and runs every check of DESIGN.md §5
/// on it. An invalid input is a [`GainError`] naming the field; a valid one whose gains fail
/// a condition is an `Ok` report with `all_hold() == false`.
pub fn check_gains<T: RealField + Copy>(input: &GainCheckInput<T>) -> Result<GainReport<T>, GainError> {
    input.validate()?;
    let i = input;
    let near = LyapunovAnalysis::new(i.lambda1, i.lambda2, i.sigma, i.sample_period_s, i.s0, i.w0);
    let far = i.delta.map(|d| LyapunovAnalysis::new(i.lambda1 / d, i.lambda2 / d, i.sigma, i.sample_period_s, i.s0, i.w0));
    let robust_near = i.perturbation.map(|p| moreno_osorio(i.lambda1, i.lambda2, &p));
    let robust_far = match (i.perturbation, i.delta) {
        (Some(p), Some(d)) => Some(moreno_osorio(i.lambda1 / d, i.lambda2 / d, &p)),
        _ => None,
    };
    let tde = i.tde.map(|t| t.report());
    Ok(GainReport { input: *i, near, far, robust_near, robust_far, tde })
}

fn fmt_cond<T: RealField + Copy + fmt::Display + fmt::LowerExp>(f: &mut fmt::Formatter<'_>, c: &Condition<T>) -> fmt::Result {
    writeln!(
        f,
        "    [{}] {}: {:.6e} > {:.6e} (margin {:.6e})",
        if c.holds { "ok" } else { "FAIL" },
        c.name,
        c.lhs,
        c.rhs,
        c.margin
    )
}

fn fmt_analysis<T: RealField + Copy + fmt::Display + fmt::LowerExp>(f: &mut fmt::Formatter<'_>, title: &str, a: &LyapunovAnalysis<T>) -> fmt::Result {
    writeln!(f, "  {title}: lambda1 = {}, lambda2 = {}", a.lambda1, a.lambda2)?;
    fmt_cond(f, &a.c1)?;
    fmt_cond(f, &a.c2)?;
    writeln!(f, "    R = [[{:.6e}, {:.6e}], [{:.6e}, {:.6e}]], eig(R) = [{:.6e}, {:.6e}]", a.r[(0, 0)], a.r[(0, 1)], a.r[(1, 0)], a.r[(1, 1)], a.eig_r[0], a.eig_r[1])?;
    writeln!(f, "    D = [[{:.6e}, {:.6e}], [{:.6e}, {:.6e}]], eig(D) = [{:.6e}, {:.6e}], det D = {:.6e}", a.d[(0, 0)], a.d[(0, 1)], a.d[(1, 0)], a.d[(1, 1)], a.eig_d[0], a.eig_d[1], a.det_d)?;
    match a.time_bound {
        Some(t) => writeln!(f, "    V(gamma0) = {:.6e}; finite-time bound (35): T = {:.6e} s", a.v0, t),
        None => writeln!(f, "    D is not positive definite: no finite-time bound"),
    }
}

fn fmt_tde<T: RealField + Copy + fmt::Display + fmt::LowerExp>(f: &mut fmt::Formatter<'_>, t: &TdeReport<T>) -> fmt::Result {
    let i = &t.input;
    let l = &i.tde_loop;
    let name = |v: TdeVelocity| match v {
        TdeVelocity::Sampled => "sampled",
        TdeVelocity::PositionDifference => "position difference",
    };
    let vel = format_args!("velocity {}, paired as {}", name(l.velocity), name(l.paired_velocity));
    writeln!(
        f,
        "  time-delay estimation, constant M-bar: actuation delay d = {} samples, TDE compensates {} ({}), {}, h-hat filter gain a = {}",
        l.delay_samples,
        l.compensated_delay_samples,
        if l.aligned() { "aligned" } else { "NOT aligned" },
        vel,
        l.filter_gain
    )?;
    writeln!(f, "    mu = eig(M(q)^-1 M-bar) at scale 1: [{:.6e}, {:.6e}]; M-bar scale checked: {}", i.mu_min, i.mu_max, i.scale)?;
    match t.stable_mu {
        Some((lo, hi)) => writeln!(f, "    loop radius < 1 - margin ({}) for mu in ({:.6e}, {:.6e})", i.margin, lo, hi)?,
        None => writeln!(f, "    no mu gives a loop radius < 1 - margin ({})", i.margin)?,
    }
    match t.stable_scale {
        Some((lo, hi)) => writeln!(f, "    stable M-bar scale range: ({:.6e}, {:.6e})", lo, hi)?,
        None => writeln!(f, "    stable M-bar scale range: none (mu_max/mu_min too wide for this delay)")?,
    }
    match t.recommended {
        Some((k, r)) => writeln!(f, "    recommended M-bar scale: {:.6e} (worst loop radius {:.6e})", k, r)?,
        None => writeln!(f, "    recommended M-bar scale: none")?,
    }
    fmt_cond(f, &t.condition)
}

impl<T: RealField + Copy + fmt::Display + fmt::LowerExp> fmt::Display for GainReport<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let i = &self.input;
        writeln!(f, "Gain-condition check (Brahmi et al. 2021, Section 2.4 and Appendix A.2)")?;
        writeln!(f, "  sample_period_s = {} s, sigma = {}, s0 = {} rad/s, w0 = {} rad/s^2", i.sample_period_s, i.sigma, i.s0, i.w0)?;
        fmt_analysis(f, "near the surface (Q = 1)", &self.near)?;
        if let Some(far) = &self.far {
            fmt_analysis(f, "far from the surface (Q -> delta, Remark A1)", far)?;
        }
        if let Some(p) = &i.perturbation {
            writeln!(f, "  Moreno & Osorio (2012) robust condition, delta1 = {}, delta2 = L = {} rad/s^3:", p.delta1, p.delta2)?;
            for c in self.robust_near.iter().flatten() {
                fmt_cond(f, c)?;
            }
            if let Some(r) = &self.robust_far {
                writeln!(f, "   with lambda/delta:")?;
                for c in r {
                    fmt_cond(f, c)?;
                }
            }
        }
        if let Some(t) = &self.tde {
            fmt_tde(f, t)?;
        }
        writeln!(f, "  overall: {}", if self.all_hold() { "all conditions hold" } else { "SOME CONDITION FAILS" })
    }
}

/// The time-delay-estimation condition for a constant nominal inertia `M̄ = diag(m̄)`:
/// TDE converges when the spectral radius of `I − M(q)⁻¹M̄` is below 1 over the workspace
/// (DESIGN.md §2, §5).
///
/// Since `M(q) ≻ 0` and `M̄ ≻ 0` is diagonal, `M⁻¹M̄` is similar to the symmetric
/// `M̄^½ M⁻¹ M̄^½`, so its eigenvalues `μ` are real and positive and the radius is
/// `max |1 − μ|`. Feed it the true mass matrices at sampled configurations (and sampled
/// mass errors) with [`TdeCondition::observe`]; the accumulator keeps the extreme `μ`, so
/// the radius of any scaled `k·M̄` follows without re-sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TdeCondition<T: RealField + Copy, const N: usize> {
    m_bar: SVector<T, N>,
    mu_min: T,
    mu_max: T,
    samples: usize,
}

impl<T: RealField + Copy, const N: usize> TdeCondition<T, N> {
    /// For `M̄ = diag(m_bar)` (kg·m², every entry `> 0`).
    pub fn new(m_bar: SVector<T, N>) -> Self {
        Self { m_bar, mu_min: c(f64::INFINITY), mu_max: c(f64::NEG_INFINITY), samples: 0 }
    }

    /// Adds one mass matrix `M(q)` (symmetric positive definite). Returns `false` (and
    /// ignores it) if it is not positive definite or not finite.
    pub fn observe(&mut self, mass: &SMatrix<T, N, N>) -> bool
    where
        Const<N>: DimSub<U1>,
        DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>,
    {
        let Some(chol) = mass.cholesky() else { return false };
        let minv = chol.inverse();
        let sq = self.m_bar.map(|m| m.sqrt());
        let mut s = minv;
        for i in 0..N {
            for j in 0..N {
                s[(i, j)] *= sq[i] * sq[j];
            }
        }
        let eig = s.symmetric_eigenvalues();
        if eig.iter().any(|e| !e.is_finite()) {
            return false;
        }
        for &mu in eig.iter() {
            self.mu_min = self.mu_min.min(mu);
            self.mu_max = self.mu_max.max(mu);
        }
        self.samples += 1;
        true
    }

    /// Number of matrices observed.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Extreme eigenvalues `(μ_min, μ_max)` of `M⁻¹M̄` seen so far.
    pub fn mu_range(&self) -> (T, T) {
        (self.mu_min, self.mu_max)
    }

    /// Largest spectral radius of `I − M⁻¹(k M̄)` over the observed matrices:
    /// `max(|1 − k μ_min|, |1 − k μ_max|)`.
    pub fn radius(&self, scale: T) -> T {
        (T::one() - scale * self.mu_min).abs().max((T::one() - scale * self.mu_max).abs())
    }

    /// Largest scale `k` with radius `≤ 1 − margin`, i.e. `k = (2 − margin)/μ_max`
    /// (requires also `k μ_min ≥ margin`, which holds for any `k ≥ margin/μ_min`);
    /// `None` if no scale satisfies both or nothing was observed.
    pub fn max_scale(&self, margin: T) -> Option<T> {
        if self.samples == 0 {
            return None;
        }
        let k_hi = (c::<T>(2.0) - margin) / self.mu_max;
        let k_lo = margin / self.mu_min;
        (k_hi >= k_lo).then_some(k_hi)
    }

    /// The scale minimising the radius, `k* = 2/(μ_min + μ_max)`, and that radius
    /// `(μ_max − μ_min)/(μ_max + μ_min)`.
    pub fn best_scale(&self) -> Option<(T, T)> {
        (self.samples > 0).then(|| {
            let k = c::<T>(2.0) / (self.mu_min + self.mu_max);
            (k, self.radius(k))
        })
    }

    /// The input of the delayed TDE condition for the observed `μ` range, the loop `lp`,
    /// the scale in use (`M̄_used = scale · M̄`) and the radius margin; `None` if nothing
    /// was observed.
    pub fn check_input(&self, lp: TdeLoop<T>, scale: T, margin: T) -> Option<TdeCheckInput<T>> {
        (self.samples > 0).then_some(TdeCheckInput { mu_min: self.mu_min, mu_max: self.mu_max, scale, margin, tde_loop: lp })
    }

    /// The `M̄` scales `(k_lo, k_hi)` for which the delayed TDE loop `lp` has radius
    /// `< 1 − margin` at every observed `μ` ([`TdeCheckInput::stable_scale_range`]).
    /// With `lp = TdeLoop::new(0, true)` this is the scale form of [`TdeCondition::max_scale`].
    /// `None` if empty or nothing was observed.
    pub fn stable_scale_range(&self, lp: TdeLoop<T>, margin: T) -> Option<(T, T)> {
        let input = self.check_input(lp, T::one(), margin)?;
        input.validate().ok()?;
        input.stable_scale_range()
    }

    /// The recommended `M̄` scale for the delayed loop `lp` and its worst radius
    /// ([`TdeCheckInput::recommended_scale`]); `None` if no scale is stable.
    pub fn recommended_scale(&self, lp: TdeLoop<T>) -> Option<(T, T)> {
        let input = self.check_input(lp, T::one(), T::zero())?;
        input.validate().ok()?;
        input.recommended_scale()
    }
}

/// Inputs of the TDE condition with an actuation delay in [`check_gains`]
/// ([`GainCheckInput::tde`]); build it from sampled mass matrices with
/// [`TdeCondition::check_input`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TdeCheckInput<T> {
    /// Smallest eigenvalue `μ_min > 0` of `M(q)⁻¹M̄` over the sampled configurations, at
    /// scale 1 (–).
    pub mu_min: T,
    /// Largest eigenvalue `μ_max ≥ μ_min` (–).
    pub mu_max: T,
    /// The `M̄` scale `k > 0` the controller uses (`M̄_used = k M̄`), –.
    pub scale: T,
    /// Required stability margin on the loop's spectral radius, `radius < 1 − margin`,
    /// `0 ≤ margin < 1`.
    pub margin: T,
    /// The loop: plant delay, compensated delay, velocity estimator, filter.
    pub tde_loop: TdeLoop<T>,
}

impl<T: RealField + Copy> TdeCheckInput<T> {
    /// Checks the fields; the error names `mu_min`, `mu_max`, `scale`, `margin`,
    /// `actuation_delay_samples` (either delay `> MAX_ACTUATION_DELAY`) or `filter_gain`.
    pub fn validate(&self) -> Result<(), GainError> {
        let err = |parameter, reason| Err(GainError { parameter, joint: None, reason });
        let zero = T::zero();
        if !(self.mu_min.is_finite() && self.mu_min > zero) {
            return err("mu_min", "must be finite and > 0");
        }
        if !(self.mu_max.is_finite() && self.mu_max >= self.mu_min) {
            return err("mu_max", "must be finite and >= mu_min");
        }
        if !(self.scale.is_finite() && self.scale > zero) {
            return err("scale", "must be finite and > 0");
        }
        if !(self.margin >= zero && self.margin < T::one()) {
            return err("margin", "must lie in [0, 1)");
        }
        let l = &self.tde_loop;
        if l.delay_samples > crate::MAX_ACTUATION_DELAY || l.compensated_delay_samples > crate::MAX_ACTUATION_DELAY {
            return err("actuation_delay_samples", "must be <= MAX_ACTUATION_DELAY (8)");
        }
        if !(l.filter_gain > zero && l.filter_gain <= T::one()) {
            return err("filter_gain", "must lie in (0, 1]");
        }
        if !(self.mu_max * self.scale).is_finite() {
            return err("scale", "too large: scale mu_max overflows");
        }
        Ok(())
    }

    /// Worst spectral radius of the loop over `μ ∈ [k μ_min, k μ_max]` at scale `k`: the
    /// maximum over both ends and 7 interior points (geometric spacing). The radius is
    /// quasi-convex in `μ` for the loops of [`TdeLoop`] (it falls then rises), so the ends
    /// decide; the interior points guard the claim.
    pub fn worst_radius(&self, scale: T) -> T {
        let (lo, hi) = (scale * self.mu_min, scale * self.mu_max);
        let ratio = hi / lo;
        let mut worst = T::zero();
        for j in 0..=8 {
            let mu = if j == 8 { hi } else { lo * ratio.powf(c::<T>(j as f64 / 8.0)) };
            worst = worst.max(self.tde_loop.spectral_radius(mu));
        }
        worst
    }

    /// The scale interval `(k_lo, k_hi)` for which every `μ ∈ [k μ_min, k μ_max]` gives a
    /// radius `< 1 − margin`: `k_lo = μ_lo/μ_min`, `k_hi = μ_hi/μ_max` with `(μ_lo, μ_hi)`
    /// = [`TdeLoop::stable_mu_range`]; `None` if empty.
    pub fn stable_scale_range(&self) -> Option<(T, T)> {
        let (lo, hi) = self.tde_loop.stable_mu_range(self.margin)?;
        let (k_lo, k_hi) = (lo / self.mu_min, hi / self.mu_max);
        (k_lo < k_hi).then_some((k_lo, k_hi))
    }

    /// The recommended scale and its worst radius: the `k` in the stable range (margin 0)
    /// minimising [`TdeCheckInput::worst_radius`] — the fastest worst-case decay of the TDE
    /// error, and so the farthest from both stability edges in the loop's own measure. A
    /// 32-point scan of the range, then golden-section search around the best point
    /// (the worst radius is quasi-convex in `k`: the maximum of two quasi-convex ends).
    /// For `d = 0` aligned with sampled velocity it is `2/(μ_min + μ_max)`
    /// ([`TdeCondition::best_scale`]). `None` if no scale is stable.
    pub fn recommended_scale(&self) -> Option<(T, T)> {
        let (k_lo, k_hi) = TdeCheckInput { margin: T::zero(), ..*self }.stable_scale_range()?;
        const SCAN: usize = 32;
        let at = |i: usize| k_lo + (k_hi - k_lo) * c::<T>(i as f64 / SCAN as f64);
        let mut best = 1;
        let mut best_r = self.worst_radius(at(1));
        for i in 2..SCAN {
            let r = self.worst_radius(at(i));
            if r < best_r {
                best = i;
                best_r = r;
            }
        }
        let (mut a, mut b) = (at(best - 1), at(best + 1));
        let g = c::<T>(0.618_033_988_749_894_8);
        let (mut x1, mut x2) = (b - (b - a) * g, a + (b - a) * g);
        let (mut f1, mut f2) = (self.worst_radius(x1), self.worst_radius(x2));
        for _ in 0..60 {
            if f1 <= f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - (b - a) * g;
                f1 = self.worst_radius(x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + (b - a) * g;
                f2 = self.worst_radius(x2);
            }
        }
        let (k, r) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
        Some(if r <= best_r { (k, r) } else { (at(best), best_r) })
    }

    /// The report: stable `μ` and scale ranges, the recommendation, and the condition
    /// `1 − margin > worst radius at input.scale`.
    pub fn report(&self) -> TdeReport<T> {
        let worst = self.worst_radius(self.scale);
        TdeReport {
            input: *self,
            stable_mu: self.tde_loop.stable_mu_range(self.margin),
            stable_scale: self.stable_scale_range(),
            recommended: self.recommended_scale(),
            worst_radius: worst,
            condition: Condition::new("1 - margin > worst TDE loop radius over mu in [k mu_min, k mu_max]", T::one() - self.margin, worst),
        }
    }
}

/// The TDE condition's results ([`GainReport::tde`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TdeReport<T> {
    /// What was checked.
    pub input: TdeCheckInput<T>,
    /// `(μ_lo, μ_hi)`: ratios with loop radius `< 1 − margin` ([`TdeLoop::stable_mu_range`]).
    pub stable_mu: Option<(T, T)>,
    /// `(k_lo, k_hi)`: `M̄` scales keeping the whole sampled `μ` range inside it.
    pub stable_scale: Option<(T, T)>,
    /// `(k, radius)`: the recommended scale ([`TdeCheckInput::recommended_scale`]).
    pub recommended: Option<(T, T)>,
    /// Worst loop radius at `input.scale`.
    pub worst_radius: T,
    /// `1 − margin > worst_radius`.
    pub condition: Condition<T>,
}
