//! The discrete time-delay-estimation (TDE) loop with an actuation delay, and its stability
//! (DESIGN.md §5, "TDE with a d-sample actuation delay"). Re-exported from [`crate::check`].
//!
//! # The loop analysed
//!
//! One mode of the frozen plant `m q̈ = τ + f` (inertia `m` in kg·m², `f` a slowly varying
//! remainder) under the controller `τ_k = M̄ v_k`, `v_k = u_k − ĥ_k`, with `M̄ = μ m`. For
//! `N` joints `μ` runs over the eigenvalues of `M(q)⁻¹M̄` (real and positive,
//! [`crate::TdeCondition`]), and each eigen-direction is one such mode. What is modelled is
//! what [`crate::Controller`] and a real drive do:
//!
//! - the torque computed from sample `k` acts, held constant (zero-order hold), over
//!   `[t_{k+d}, t_{k+d+1})`: `d` = [`TdeLoop::delay_samples`], the plant's actuation delay;
//! - the velocity is either sampled exactly ([`TdeVelocity::Sampled`]) or the backward
//!   difference of sampled positions, `q̇_k = (q_k − q_{k−1})/t_s`
//!   ([`TdeVelocity::PositionDifference`]);
//! - the acceleration is the backward difference of velocity, `a_k = (q̇_k − q̇_{k−1})/t_s`.
//!   With the ZOH this is exactly `a_k = μ v_{k−1−d}` (+ `f/m`) for sampled velocity, and
//!   `a_k = μ (v_{k−1−d} + v_{k−2−d})/2` for the position difference (the exact ZOH double
//!   integrator: `q_{k+1} − 2q_k + q_{k−1} = t_s² (α_k + α_{k−1})/2`);
//! - TDE subtracts the command `v_{k−1−c}` ([`TdeLoop::paired_velocity`] `= Sampled`) or
//!   `(v_{k−1−c} + v_{k−2−c})/2` (`= PositionDifference`), `c` =
//!   [`TdeLoop::compensated_delay_samples`] (the controller's
//!   [`crate::Config::actuation_delay_samples`] and [`crate::Config::tde_velocity`]):
//!   `c = d` with the pairing matching the estimator is the *aligned* TDE, `c = 0` with
//!   sampled pairing the *unaligned* eq. (17) as printed;
//! - optionally the first-order low-pass `ĥ_k = ĥ_{k−1} + a (raw_k − ĥ_{k−1})`,
//!   `a` = [`TdeLoop::filter_gain`] (`1`: no filter).
//!
//! The outer loop `u` is left open (exogenous): its bandwidth (a few rad/s with Table 1
//! gains) is far below the sampling rate, so it does not move the fast TDE poles; `f`
//! only forces the loop. Eliminating `ĥ` (with `v = −ĥ` for the homogeneous part) gives,
//! in powers of `z⁻¹`,
//!
//! ```text
//! 1 − (1 − a) z⁻¹ + a (μ z^{−1−d} E(z) − z^{−1−c} E_c(z)) = 0,
//! E(z) = 1 (sampled velocity)  or  (1 + z⁻¹)/2 (position difference),
//! E_c(z) the same for the pairing.
//! ```
//!
//! Without the filter and with sampled velocity this is `z^{d+1} − (1 − μ) = 0` when
//! aligned — stable iff `0 < μ < 2` for every `d`, with radius `|1 − μ|^{1/(d+1)}` — and
//! `z^{d+1} − z^d + μ = 0` when unaligned — stable iff `0 < μ < 2 sin(π/(2(2d+1)))`
//! (2, 1, 0.618, 0.445 for `d = 0, 1, 2, 3`). With a position-difference velocity and
//! the mean pairing, `z^{d+2} − (1 − μ)(z + 1)/2 = 0`, stable at least for `0 < μ < 2` at every
//! `d` (for `|z| ≥ 1`, `|(1 − μ)(z + 1)/2| ≤ |1 − μ| |z| < |z|^{d+2}`); paired with
//! `v_{k−1−d}` alone it is `z^{d+2} − z + μ(z + 1)/2` for `d ≥ 1`: for odd `d` it has the
//! root `z = −1` for every `μ` (the alternating command is invisible to the averaged
//! acceleration and kept by the pairing: never asymptotically stable). The general case
//! is decided by the
//! Schur–Cohn test ([`schur_stable`]) on the polynomial above.
//!
//! # Limitations
//!
//! A frozen (constant) `M(q)` and a linear loop: saturation, the rate limit, friction and
//! the time variation of `M(q)` along a motion are not in it; current-loop dynamics and
//! drive compliance (a delay that is not a whole number of periods) are not either.

use crate::math::c;
pub use crate::TdeVelocity;
use crate::MAX_ACTUATION_DELAY;
use nalgebra::RealField;

/// Length of the coefficient arrays of the TDE loop's characteristic polynomial: its
/// degree is at most `MAX_ACTUATION_DELAY + 2` (position difference, delay `d` = max).
pub const TDE_POLY_LEN: usize = MAX_ACTUATION_DELAY + 4;

/// The discrete TDE loop of one mode (see the module docs for the equations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TdeLoop<T> {
    /// Plant actuation delay `d`, samples (`≤ MAX_ACTUATION_DELAY`).
    pub delay_samples: usize,
    /// Delay `c` the TDE compensates, samples (`≤ MAX_ACTUATION_DELAY`): the controller's
    /// [`crate::Config::actuation_delay_samples`]. `c = d` is aligned.
    pub compensated_delay_samples: usize,
    /// The velocity estimator the plant's measurements go through.
    pub velocity: TdeVelocity,
    /// The pairing the TDE uses (the controller's [`crate::Config::tde_velocity`]).
    pub paired_velocity: TdeVelocity,
    /// Gain `a ∈ (0, 1]` of the `ĥ` low-pass, `a = t_s / (t_s + 1/(2π f_c))`; `1` = none.
    pub filter_gain: T,
}

impl<T: RealField + Copy> TdeLoop<T> {
    /// Plant delay `d`, aligned (`c = d`) or unaligned (`c = 0`) TDE, sampled velocity, no
    /// filter.
    pub fn new(delay_samples: usize, aligned: bool) -> Self {
        Self::with_velocity(delay_samples, aligned, TdeVelocity::Sampled)
    }

    /// Plant delay `d` and velocity estimator; aligned: `c = d` and the matching pairing;
    /// unaligned: eq. (17) as printed (`c = 0`, pairing `v_{k−1}`). No filter.
    pub fn with_velocity(delay_samples: usize, aligned: bool, velocity: TdeVelocity) -> Self {
        let (compensated_delay_samples, paired_velocity) = if aligned { (delay_samples, velocity) } else { (0, TdeVelocity::Sampled) };
        Self { delay_samples, compensated_delay_samples, velocity, paired_velocity, filter_gain: T::one() }
    }

    /// The loop of a controller configured with `actuation_delay_samples = c`,
    /// `tde_velocity` and the low-pass cut-off `tde_cutoff_hz` (Hz, `0` = none) at period
    /// `dt` (s), on a plant with delay `d` whose velocity comes from `velocity`; the filter
    /// gain is the controller's `a = dt / (dt + 1/(2π f_c))`.
    pub fn for_controller<const N: usize>(plant_delay_samples: usize, velocity: TdeVelocity, config: &crate::Config<T, N>, dt: T) -> Self {
        let fc = config.tde_cutoff_hz;
        let filter_gain = if fc > T::zero() { dt / (dt + T::one() / (c::<T>(2.0) * T::pi() * fc)) } else { T::one() };
        Self {
            delay_samples: plant_delay_samples,
            compensated_delay_samples: config.actuation_delay_samples,
            velocity,
            paired_velocity: config.tde_velocity,
            filter_gain,
        }
    }

    /// Whether the TDE subtracts the commands that produced the measured acceleration
    /// (same delay, pairing matching the estimator).
    pub fn aligned(&self) -> bool {
        self.delay_samples == self.compensated_delay_samples && self.velocity == self.paired_velocity
    }

    /// Both delays `≤ MAX_ACTUATION_DELAY` and `0 < a ≤ 1`.
    pub fn is_valid(&self) -> bool {
        self.delay_samples <= MAX_ACTUATION_DELAY
            && self.compensated_delay_samples <= MAX_ACTUATION_DELAY
            && self.filter_gain > T::zero()
            && self.filter_gain <= T::one()
    }

    /// The characteristic polynomial for the ratio `μ` (module docs), as coefficients
    /// `p[0] zⁿ + p[1] zⁿ⁻¹ + … + p[n]` (`p[0] = 1`) and the degree `n`; `None` if the loop
    /// is not [valid](TdeLoop::is_valid). Entries past `n` are `0`.
    pub fn characteristic(&self, mu: T) -> Option<([T; TDE_POLY_LEN], usize)> {
        if !self.is_valid() {
            return None;
        }
        let (d, cd, a) = (self.delay_samples, self.compensated_delay_samples, self.filter_gain);
        let extra = |v: TdeVelocity| match v {
            TdeVelocity::Sampled => 0,
            TdeVelocity::PositionDifference => 1,
        };
        let n = (d + 1 + extra(self.velocity)).max(cd + 1 + extra(self.paired_velocity));
        let mut p = [T::zero(); TDE_POLY_LEN];
        p[0] = T::one();
        p[1 % TDE_POLY_LEN] -= T::one() - a;
        // `+ gain · z^{−1−delay} E(z)` into the coefficient array.
        let mut add = |delay: usize, v: TdeVelocity, gain: T| match v {
            TdeVelocity::Sampled => p[(1 + delay) % TDE_POLY_LEN] += gain,
            TdeVelocity::PositionDifference => {
                let half = gain * c::<T>(0.5);
                p[(1 + delay) % TDE_POLY_LEN] += half;
                p[(2 + delay) % TDE_POLY_LEN] += half;
            }
        };
        add(d, self.velocity, a * mu);
        add(cd, self.paired_velocity, -a);
        Some((p, n))
    }

    /// Whether every root of the loop with ratio `μ` lies strictly inside the circle of
    /// radius `r > 0` (`r = 1`: asymptotically stable). `false` for an invalid loop.
    pub fn stable_within(&self, mu: T, r: T) -> bool {
        match self.characteristic(mu) {
            Some((p, n)) => schur_stable_within(&p[..(n + 1).min(TDE_POLY_LEN)], r),
            None => false,
        }
    }

    /// Whether the loop with ratio `μ` is asymptotically stable: every root inside the
    /// circle of radius `1 − √ε` (ε the scalar's machine epsilon; `1.5·10⁻⁸` for `f64`), so
    /// that a root *on* the unit circle — e.g. the undamped `z = −1` of an encoder velocity
    /// paired with `v_{k−1−d}` alone for odd `d` — is not called stable by rounding.
    pub fn is_stable(&self, mu: T) -> bool {
        self.stable_within(mu, T::one() - strictness::<T>())
    }

    /// Spectral radius (largest root modulus) of the loop with ratio `μ`, by bisection on
    /// [`TdeLoop::stable_within`] to the scalar's precision; `+∞` for an invalid loop or a
    /// non-finite `μ`.
    pub fn spectral_radius(&self, mu: T) -> T {
        match self.characteristic(mu) {
            Some((p, n)) if mu.is_finite() => polynomial_radius(&p[..(n + 1).min(TDE_POLY_LEN)]),
            _ => c(f64::INFINITY),
        }
    }

    /// The interval `(μ_lo, μ_hi)` of ratios whose spectral radius is `< 1 − margin`
    /// (`0 ≤ margin < 1`; at least the `√ε` of [`TdeLoop::is_stable`]), or `None` if there
    /// is none.
    ///
    /// Computed by a scan of `(0, 4/a]` (512 points; no loop of the family above is stable
    /// beyond `2/a`) for the first run of points inside, then bisection of both edges to the
    /// scalar's precision. With `margin = 0` the lower end is `0` to rounding (at `μ = 0`
    /// the loop has a root at `z = 1`). If the stable set had several pieces only the first
    /// (smallest `μ`) would be reported; for the loops here it is one interval (tested).
    pub fn stable_mu_range(&self, margin: T) -> Option<(T, T)> {
        if !(self.is_valid() && margin >= T::zero() && margin < T::one()) {
            return None;
        }
        let r = (T::one() - margin).min(T::one() - strictness::<T>());
        let inside = |mu: T| self.stable_within(mu, r);
        const GRID: usize = 512;
        let cap = c::<T>(4.0) / self.filter_gain;
        let at = |i: usize| cap * c::<T>(i as f64 / GRID as f64);
        let first = (1..=GRID).find(|&i| inside(at(i)))?;
        let last = (first..=GRID).take_while(|&i| inside(at(i))).last().unwrap_or(first);
        let bisect = |mut good: T, mut bad: T| {
            for _ in 0..200 {
                let mid = (good + bad) * c::<T>(0.5);
                if mid == good || mid == bad {
                    break;
                }
                if inside(mid) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
            good
        };
        let lo = bisect(at(first), at(first - 1));
        let hi = if last == GRID { at(GRID) } else { bisect(at(last), at(last + 1)) };
        Some((lo, hi))
    }
}

/// `√ε`: the radius slack of [`TdeLoop::is_stable`].
fn strictness<T: RealField + Copy>() -> T {
    T::default_epsilon().sqrt()
}

/// Schur–Cohn (Jury) test: whether every root of `p[0] zⁿ + … + p[n]` lies strictly inside
/// the unit circle. `false` when `p[0] = 0`, a coefficient is not finite, or
/// `p.len() > TDE_POLY_LEN` (the test works in a fixed array, no allocation).
///
/// The reflection-coefficient recursion: `k = p[n]/p[0]`; stable iff `|k| < 1` and the
/// degree-`n−1` polynomial `(p(z) − k p*(z))/z`, `p*` the reversed polynomial, is stable.
pub fn schur_stable<T: RealField + Copy>(p: &[T]) -> bool {
    schur_stable_within(p, T::one())
}

/// [`schur_stable`] for the circle of radius `r > 0`: the test on `p(r w)`, whose
/// coefficients are `p[i] / rⁱ` (after dividing by `rⁿ`).
pub fn schur_stable_within<T: RealField + Copy>(p: &[T], r: T) -> bool {
    let len = p.len();
    if len == 0 || len > TDE_POLY_LEN || !(r > T::zero() && r.is_finite()) {
        return false;
    }
    let mut a = [T::zero(); TDE_POLY_LEN];
    let mut scale = T::one();
    for (i, (ai, &pi)) in a.iter_mut().zip(p.iter()).enumerate() {
        if i > 0 {
            scale /= r;
        }
        *ai = pi * scale;
        if !ai.is_finite() {
            return false;
        }
    }
    let mut n = len - 1;
    while n > 0 {
        let a0 = a[0];
        if a0 == T::zero() {
            return false;
        }
        let k = a[n % TDE_POLY_LEN] / a0;
        if !(k.abs() < T::one()) {
            return false;
        }
        let mut b = [T::zero(); TDE_POLY_LEN];
        for (i, bi) in b.iter_mut().enumerate().take(n) {
            *bi = a[i] - k * a[(n - i) % TDE_POLY_LEN];
        }
        a = b;
        n -= 1;
    }
    a[0] != T::zero()
}

/// Largest root modulus of `p[0] zⁿ + … + p[n]` by bisection on [`schur_stable_within`]
/// between `0` and the Cauchy bound `1 + max |p[i]/p[0]|`, to the scalar's precision
/// (at most 100 halvings);
/// `+∞` if the test cannot run (see [`schur_stable`]).
pub fn polynomial_radius<T: RealField + Copy>(p: &[T]) -> T {
    let inf = c::<T>(f64::INFINITY);
    let Some(&p0) = p.first() else { return inf };
    if p0 == T::zero() || p.len() > TDE_POLY_LEN || p.iter().any(|x| !x.is_finite()) {
        return inf;
    }
    let bound = T::one() + p.iter().skip(1).fold(T::zero(), |m, &x| m.max((x / p0).abs()));
    let (mut lo, mut hi) = (T::zero(), bound + T::one());
    if p.len() == 1 {
        return T::zero();
    }
    // 100 halvings: below the f64 resolution of any radius ≥ 1e-30 · bound.
    for _ in 0..100 {
        let mid = (lo + hi) * c::<T>(0.5);
        if mid == lo || mid == hi {
            break;
        }
        if schur_stable_within(p, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}
