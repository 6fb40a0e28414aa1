//! The constant nominal inertia `M̄` of model-free time-delay estimation (TDE): the diagonal
//! of the robot's own mass matrix, and the scale that best satisfies the TDE condition.
//!
//! TDE with a constant `M̄` converges when the spectral radius
//! `ρ(I − M(q)⁻¹ M̄) < 1` over the workspace (Hsia & Gao 1990; Jin et al. 2009, eq. 17).
//! With `M̄ = k · diag(M(q₀))` and `μ` the eigenvalues of `M(q)⁻¹ diag(M(q₀))` over the
//! sampled `q` (real and positive, [`mstfl_core::TdeCondition`]), the radius is
//! `max(|1 − k μ_min|, |1 − k μ_max|)`, minimised by `k* = 2/(μ_min + μ_max)` at
//! `ρ* = (μ_max − μ_min)/(μ_max + μ_min) < 1`.

use crate::model::JointKind;
use crate::{Model, Workspace, crba};
use mstfl_core::{TdeCheckInput, TdeCondition, TdeLoop};
use nalgebra::{Const, DefaultAllocator, DimDiff, DimSub, RealField, SVector, U1, allocator::Allocator};

/// `diag(M(q)) · scale`, kg·m² (kg for prismatic joints): the model-free nominal inertia at
/// configuration `q` (rad / m). Use [`Model::default_configuration`] for the robot's own
/// middle-of-limits pose, or [`recommended_m_bar`] for the best scale.
pub fn model_free_m_bar<T: RealField + Copy, const N: usize>(model: &Model<T, N>, q: &SVector<T, N>, scale: T) -> SVector<T, N> {
    let mut ws = Workspace::new();
    crba(model, &mut ws, q).diagonal() * scale
}

/// Result of [`recommended_m_bar`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecommendedMBar<T: RealField + Copy, const N: usize> {
    /// The recommended `M̄ = k* · diag(M(q₀))`, kg·m² (kg for prismatic joints).
    pub m_bar: SVector<T, N>,
    /// `diag(M(q₀))`, the unscaled diagonal at the evaluation configuration.
    pub diagonal: SVector<T, N>,
    /// The best scale `k* = 2/(μ_min + μ_max)`.
    pub scale: T,
    /// The TDE spectral radius `ρ(I − M⁻¹ M̄)` at `k*`, worst over the samples (`< 1` means
    /// the condition holds on every sampled configuration).
    pub radius: T,
    /// The radius at scale 1, for comparison.
    pub radius_at_unit_scale: T,
    /// Configurations observed (the evaluation one included).
    pub samples: usize,
}

/// The TDE-optimal constant nominal inertia: `M̄ = k* · diag(M(q₀))` with `q₀` = `q`
/// (or [`Model::default_configuration`] if `None`), and `k*` minimising the worst TDE radius
/// `ρ(I − M(q)⁻¹ M̄)` over `q₀` and `samples` configurations drawn uniformly within the joint
/// limits (±π rad, ±0.5 m where unlimited) from a SplitMix64 generator seeded with `seed`
/// (deterministic). See the module docs for the math. `None` if no mass matrix was positive
/// definite.
pub fn recommended_m_bar<T: RealField + Copy, const N: usize>(
    model: &Model<T, N>,
    q: Option<&SVector<T, N>>,
    samples: usize,
    seed: u64,
) -> Option<RecommendedMBar<T, N>>
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>,
{
    let (diagonal, cond) = sampled_tde_condition(model, q, samples, seed);
    let (scale, radius) = cond.best_scale()?;
    Some(RecommendedMBar { m_bar: diagonal * scale, diagonal, scale, radius, radius_at_unit_scale: cond.radius(T::one()), samples: cond.samples() })
}

/// The TDE condition of the model-free nominal `M̄ = diag(M(q₀))` (scale 1) observed on
/// `M(q₀)` and `samples` configurations drawn as in [`recommended_m_bar`] (same `q₀`
/// default, same generator and order): `(diag(M(q₀)), condition)`. The condition's
/// `mu_range` is the `[μ_min, μ_max]` of `M(q)⁻¹ diag(M(q₀))`.
pub fn sampled_tde_condition<T: RealField + Copy, const N: usize>(
    model: &Model<T, N>,
    q: Option<&SVector<T, N>>,
    samples: usize,
    seed: u64,
) -> (SVector<T, N>, TdeCondition<T, N>)
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>,
{
    let q0 = q.copied().unwrap_or_else(|| model.default_configuration());
    let mut ws = Workspace::new();
    let m0 = crba(model, &mut ws, &q0);
    let diagonal = m0.diagonal();
    let mut cond = TdeCondition::new(diagonal);
    cond.observe(&m0);
    let mut rng = SplitMix64::new(seed);
    for _ in 0..samples {
        let qs = sample_configuration(model, &mut rng);
        cond.observe(&crba(model, &mut ws, &qs));
    }
    (diagonal, cond)
}

/// Result of [`recommended_m_bar_delayed`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecommendedMBarDelayed<T: RealField + Copy, const N: usize> {
    /// The recommended `M̄ = k · diag(M(q₀))`, kg·m² (kg for prismatic joints).
    pub m_bar: SVector<T, N>,
    /// `diag(M(q₀))`, the unscaled diagonal at the evaluation configuration.
    pub diagonal: SVector<T, N>,
    /// The recommended scale `k` ([`TdeCheckInput::recommended_scale`]: the stable scale
    /// minimising the worst spectral radius of the delayed TDE loop over the sampled `μ`).
    pub scale: T,
    /// The worst loop radius at `k` (`< 1`).
    pub radius: T,
    /// The scales `(k_lo, k_hi)` for which the delayed loop is stable at every sample.
    pub stable_scale_range: (T, T),
    /// The worst loop radius at scale 1 (the plain model-free `M̄`), for comparison;
    /// `≥ 1` means `diag(M(q₀))` itself is unstable with this delay.
    pub radius_at_unit_scale: T,
    /// `(μ_min, μ_max)` of `M(q)⁻¹ diag(M(q₀))` over the samples.
    pub mu_range: (T, T),
    /// The loop analysed (delay, alignment, velocity estimator, filter).
    pub tde_loop: TdeLoop<T>,
    /// Configurations observed (the evaluation one included).
    pub samples: usize,
}

/// [`recommended_m_bar`] for a drive with an actuation delay: the scale of
/// `M̄ = k · diag(M(q₀))` is chosen for the delayed TDE loop `tde_loop`
/// ([`mstfl_core::TdeLoop`]: delay `d`, aligned or not, velocity estimator, `ĥ` filter)
/// instead of the undelayed `ρ(I − M⁻¹M̄)`: the stable scale minimising the worst loop
/// radius over the sampled configurations (same sampling as [`recommended_m_bar`]).
/// [`recommended_m_bar`] itself is unchanged. `None` if no mass matrix was positive
/// definite, the loop is invalid, or no scale is stable.
///
/// For `TdeLoop::new(0, true)` the scale equals [`recommended_m_bar`]'s `2/(μ_min + μ_max)`
/// to the search's precision (not bit for bit: it is found numerically).
pub fn recommended_m_bar_delayed<T: RealField + Copy, const N: usize>(
    model: &Model<T, N>,
    q: Option<&SVector<T, N>>,
    samples: usize,
    seed: u64,
    tde_loop: TdeLoop<T>,
) -> Option<RecommendedMBarDelayed<T, N>>
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>,
{
    let (diagonal, cond) = sampled_tde_condition(model, q, samples, seed);
    let input: TdeCheckInput<T> = cond.check_input(tde_loop, T::one(), T::zero())?;
    input.validate().ok()?;
    let stable_scale_range = input.stable_scale_range()?;
    let (scale, radius) = input.recommended_scale()?;
    Some(RecommendedMBarDelayed {
        m_bar: diagonal * scale,
        diagonal,
        scale,
        radius,
        stable_scale_range,
        radius_at_unit_scale: input.worst_radius(T::one()),
        mu_range: cond.mu_range(),
        tde_loop,
        samples: cond.samples(),
    })
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny deterministic generator for sampling.
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A configuration uniform within the limits, clamped to ±π rad (revolute) or ±0.5 m
/// (prismatic).
pub(crate) fn sample_configuration<T: RealField + Copy, const N: usize>(model: &Model<T, N>, rng: &mut SplitMix64) -> SVector<T, N> {
    SVector::from_fn(|i, _| {
        let l = &model.limits()[i];
        let span = match model.kinds()[i] {
            JointKind::Revolute => core::f64::consts::PI,
            JointKind::Prismatic => 0.5,
        };
        let lo = nalgebra::convert_unchecked::<T, f64>(l.q_min).max(-span);
        let hi = nalgebra::convert_unchecked::<T, f64>(l.q_max).min(span);
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (nalgebra::convert_unchecked::<T, f64>(l.q_min), nalgebra::convert_unchecked::<T, f64>(l.q_max)) };
        let u = rng.unit();
        nalgebra::convert::<f64, T>(lo + (hi - lo) * u)
    })
}
