//! Validated gains and limits. Every struct here is `Copy`, immutable once built, and
//! validated by its constructor: an invalid value is a [`GainError`] naming the parameter
//! and the joint.

use crate::math::c;
use crate::GainError;
use nalgebra::{RealField, SVector};

/// Checks every entry of a per-joint vector.
pub(crate) fn check_each<T: RealField + Copy, const N: usize>(
    v: &SVector<T, N>,
    parameter: &'static str,
    reason: &'static str,
    ok: impl Fn(T) -> bool,
) -> Result<(), GainError> {
    for i in 0..N {
        if !ok(v[i]) {
            return Err(GainError { parameter, joint: Some(i as u8), reason });
        }
    }
    Ok(())
}

fn positive<T: RealField + Copy>(x: T) -> bool {
    x.is_finite() && x > T::zero()
}

fn non_negative<T: RealField + Copy>(x: T) -> bool {
    x.is_finite() && x >= T::zero()
}

/// Gains of MSTFLTDC, per joint (paper eqs. 11, 15, 16; Table 1).
///
/// | field | symbol | unit | Table 1 |
/// |---|---|---|---|
/// | `rho` | ρ (printed φ in Table 1), surface slope in `s = ρe + ė` (eq. 11) | 1/s | 3.2 |
/// | `lambda1` | λ₁, proportional super-twisting gain | rad^½/s^{3/2} | 10 |
/// | `lambda2` | λ₂, integral super-twisting gain | rad/s³ | 2 |
/// | `delta` | δ ∈ (0, 1), floor of the reaching law `Q` (eq. 15) | – | 0.5 |
/// | `alpha` | α > 0, reaching-law rate | (s/rad)^p | 1/2 |
/// | `p` | p > 0, reaching-law exponent | – | 15 |
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MstflGains<T: RealField + Copy, const N: usize> {
    rho: SVector<T, N>,
    lambda1: SVector<T, N>,
    lambda2: SVector<T, N>,
    delta: SVector<T, N>,
    alpha: SVector<T, N>,
    p: SVector<T, N>,
    /// `pᵢ` as a whole number when it is one in `1..=64` (then the reaching law uses
    /// [`crate::math::reaching_law_int`]), else 0.
    p_int: [u32; N],
    /// Per joint, `|s|` below which `α|s|^p < ε` (then `Q = 1` to working precision).
    s_flat: SVector<T, N>,
    /// Per joint, `|s|` above which `α|s|^p > 40` (then `Q = δ` to within `4·10⁻¹⁸`).
    s_floor: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> MstflGains<T, N> {
    /// Builds and validates the gains: every entry finite, `ρ, λ₁, λ₂, α, p > 0`, `0 < δ < 1`.
    pub fn new(
        rho: SVector<T, N>,
        lambda1: SVector<T, N>,
        lambda2: SVector<T, N>,
        delta: SVector<T, N>,
        alpha: SVector<T, N>,
        p: SVector<T, N>,
    ) -> Result<Self, GainError> {
        check_each(&rho, "rho", "must be finite and > 0", positive)?;
        check_each(&lambda1, "lambda1", "must be finite and > 0", positive)?;
        check_each(&lambda2, "lambda2", "must be finite and > 0", positive)?;
        check_each(&delta, "delta", "must lie in (0, 1)", |d| d.is_finite() && d > T::zero() && d < T::one())?;
        check_each(&alpha, "alpha", "must be finite and > 0", positive)?;
        check_each(&p, "p", "must be finite and > 0", positive)?;
        let mut p_int = [0u32; N];
        for i in 0..N {
            for n in 1..=64u32 {
                if p[i] == c::<T>(n as f64) {
                    p_int[i] = n;
                }
            }
        }
        let s_flat = SVector::from_fn(|i, _| (T::default_epsilon() / alpha[i]).powf(T::one() / p[i]));
        let s_floor = SVector::from_fn(|i, _| (c::<T>(40.0) / alpha[i]).powf(T::one() / p[i]));
        Ok(Self { rho, lambda1, lambda2, delta, alpha, p, p_int, s_flat, s_floor })
    }

    /// The same scalar gains on every joint.
    pub fn uniform(rho: T, lambda1: T, lambda2: T, delta: T, alpha: T, p: T) -> Result<Self, GainError> {
        let u = SVector::<T, N>::repeat;
        Self::new(u(rho), u(lambda1), u(lambda2), u(delta), u(alpha), u(p))
    }

    /// Table 1 of the paper, every joint: `ρ = 3.2, λ₁ = 10, λ₂ = 2, δ = 0.5, α = 1/2, p = 15`.
    pub fn paper() -> Self {
        Self::uniform(c(3.2), c(10.0), c(2.0), c(0.5), c(0.5), c(15.0)).expect("Table 1 gains are valid")
    }

    /// Surface slope ρ, 1/s.
    pub fn rho(&self) -> &SVector<T, N> {
        &self.rho
    }
    /// λ₁.
    pub fn lambda1(&self) -> &SVector<T, N> {
        &self.lambda1
    }
    /// λ₂.
    pub fn lambda2(&self) -> &SVector<T, N> {
        &self.lambda2
    }
    /// δ.
    pub fn delta(&self) -> &SVector<T, N> {
        &self.delta
    }
    /// α.
    pub fn alpha(&self) -> &SVector<T, N> {
        &self.alpha
    }
    /// p.
    pub fn p(&self) -> &SVector<T, N> {
        &self.p
    }
    /// The reaching law `Q(s)` (eq. 15) of joint `i`, evaluated cheaply: `1` when
    /// `α|s|^p < ε` (near the surface, the tracking case), `δ` when `α|s|^p > 40` (far from
    /// it; the neglected `(1−δ)e^{−40}` is below `4.3·10⁻¹⁸`), else the formula with `|s|ⁿ`
    /// by binary exponentiation for a whole `p` (Table 1's 15) and `powf` otherwise. The two
    /// thresholds on `|s|` are computed once at construction.
    #[inline]
    pub fn reaching(&self, i: usize, s: T) -> T {
        let a = s.abs();
        if a < self.s_flat[i] {
            return T::one();
        }
        if a > self.s_floor[i] {
            return self.delta[i];
        }
        match self.p_int[i] {
            0 => crate::math::reaching_law(s, self.delta[i], self.alpha[i], self.p[i]),
            n => crate::math::reaching_law_int(s, self.delta[i], self.alpha[i], n),
        }
    }

    /// [`MstflGains::reaching`] on every joint, with `1/Q`: `(Q(sᵢ), 1/Q(sᵢ))`. When every
    /// `|sᵢ|` is below its `Q = 1` threshold (the tracking case) one branch-free pass over
    /// the joints decides it and both are `1`, with no per-joint branch and no division
    /// (`1/1 = 1` exactly, so the result is the same as the per-joint path's).
    #[inline]
    pub fn reaching_and_inverse(&self, s: &SVector<T, N>) -> (SVector<T, N>, SVector<T, N>) {
        let one = SVector::repeat(T::one());
        self.reaching_off_surface(s).unwrap_or((one, one))
    }

    /// [`MstflGains::reaching_and_inverse`], or `None` when every `|sᵢ|` is below its `Q = 1`
    /// threshold, so that `Q = 1/Q = 1` exactly on every joint: a law can then skip its
    /// products with `1/Q` (`x · 1 = x` exactly, so the result is the same bit for bit).
    #[inline(always)]
    pub fn reaching_off_surface(&self, s: &SVector<T, N>) -> Option<(SVector<T, N>, SVector<T, N>)> {
        let mut flat = true;
        for i in 0..N {
            flat &= s[i].abs() < self.s_flat[i];
        }
        if flat {
            return None;
        }
        let q = SVector::from_fn(|i, _| self.reaching(i, s[i]));
        Some((q, q.map(|q| T::one() / q)))
    }
}

/// Gains of the conventional super-twisting controller STSMC (Derafa et al. 2012, the
/// paper's ref. \[13\]; DESIGN.md §4): `ρ` (1/s), `λ₁`, `λ₂`, per joint. No reaching law
/// (`Q ≡ 1`) and no TDE.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StsmcGains<T: RealField + Copy, const N: usize> {
    rho: SVector<T, N>,
    lambda1: SVector<T, N>,
    lambda2: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> StsmcGains<T, N> {
    /// Builds and validates: every entry finite and `> 0`.
    pub fn new(rho: SVector<T, N>, lambda1: SVector<T, N>, lambda2: SVector<T, N>) -> Result<Self, GainError> {
        check_each(&rho, "rho", "must be finite and > 0", positive)?;
        check_each(&lambda1, "lambda1", "must be finite and > 0", positive)?;
        check_each(&lambda2, "lambda2", "must be finite and > 0", positive)?;
        Ok(Self { rho, lambda1, lambda2 })
    }
    /// The same gains on every joint.
    pub fn uniform(rho: T, lambda1: T, lambda2: T) -> Result<Self, GainError> {
        Self::new(SVector::repeat(rho), SVector::repeat(lambda1), SVector::repeat(lambda2))
    }
    /// Table 1's `ρ = 3.2, λ₁ = 10, λ₂ = 2` (the paper gives no STSMC gains; these are
    /// the MSTFLTDC ones, which STSMC needs far larger values of to track — DESIGN.md §4).
    pub fn paper() -> Self {
        Self::uniform(c(3.2), c(10.0), c(2.0)).expect("valid")
    }
    /// ρ, 1/s.
    pub fn rho(&self) -> &SVector<T, N> {
        &self.rho
    }
    /// λ₁.
    pub fn lambda1(&self) -> &SVector<T, N> {
        &self.lambda1
    }
    /// λ₂.
    pub fn lambda2(&self) -> &SVector<T, N> {
        &self.lambda2
    }
}

/// PD gains on the acceleration level, for TDC and CTC: `v = q̈_d − K_d ė − K_p e`
/// (DESIGN.md §4). `kp` in 1/s², `kd` in 1/s. Default: `K_p = 100, K_d = 20` (critically
/// damped error dynamics at ω = 10 rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdGains<T: RealField + Copy, const N: usize> {
    kp: SVector<T, N>,
    kd: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> PdGains<T, N> {
    /// Builds and validates: `K_p, K_d` finite and `> 0`.
    pub fn new(kp: SVector<T, N>, kd: SVector<T, N>) -> Result<Self, GainError> {
        check_each(&kp, "kp", "must be finite and > 0", positive)?;
        check_each(&kd, "kd", "must be finite and > 0", positive)?;
        Ok(Self { kp, kd })
    }
    /// Critically damped error dynamics `ë + 2ω ė + ω² e = 0` on every joint (ω in rad/s).
    pub fn critically_damped(omega: T) -> Result<Self, GainError> {
        Self::new(SVector::repeat(omega * omega), SVector::repeat(c::<T>(2.0) * omega))
    }
    /// `K_p`, 1/s².
    pub fn kp(&self) -> &SVector<T, N> {
        &self.kp
    }
    /// `K_d`, 1/s.
    pub fn kd(&self) -> &SVector<T, N> {
        &self.kd
    }
}

impl<T: RealField + Copy, const N: usize> Default for PdGains<T, N> {
    fn default() -> Self {
        Self::critically_damped(c(10.0)).expect("valid")
    }
}

/// Independent-joint PID gains on the torque level, with gravity feed-forward from the
/// nominal: `τ = −K_p e − K_i ∫e dt − K_d ė + G₀(q)` (DESIGN.md §4).
/// `kp` in N·m/rad, `ki` in N·m/(rad·s), `kd` in N·m·s/rad; `ki ≥ 0`, the others `> 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains<T: RealField + Copy, const N: usize> {
    kp: SVector<T, N>,
    ki: SVector<T, N>,
    kd: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> PidGains<T, N> {
    /// Builds and validates.
    pub fn new(kp: SVector<T, N>, ki: SVector<T, N>, kd: SVector<T, N>) -> Result<Self, GainError> {
        check_each(&kp, "kp", "must be finite and > 0", positive)?;
        check_each(&ki, "ki", "must be finite and >= 0", non_negative)?;
        check_each(&kd, "kd", "must be finite and > 0", positive)?;
        Ok(Self { kp, ki, kd })
    }
    /// `K_p`, N·m/rad.
    pub fn kp(&self) -> &SVector<T, N> {
        &self.kp
    }
    /// `K_i`, N·m/(rad·s).
    pub fn ki(&self) -> &SVector<T, N> {
        &self.ki
    }
    /// `K_d`, N·m·s/rad.
    pub fn kd(&self) -> &SVector<T, N> {
        &self.kd
    }
}

/// Actuator limits, anti-windup bound and input sanity bounds shared by every controller.
///
/// | field | meaning | unit | default |
/// |---|---|---|---|
/// | `tau_max` | per-joint torque saturation `|τᵢ| ≤ τ_maxᵢ` | N·m | +∞ (off; [`crate::Config::deployment`] requires it finite) |
/// | `tau_rate_max` | per-joint torque-rate limit `|τᵢ,k − τᵢ,k−1| ≤ rate·dt` | N·m/s | 1000 (libfranka's limit; +∞ disables) |
/// | `integral_max` | anti-windup clamp of the integral state (`w` of eq. 16 in rad/s²; PID's `∫e` in rad·s) | – | 100 |
/// | `q_min`, `q_max` | sanity range of measured and desired positions | rad | ∓4π |
/// | `qd_max` | sanity bound of measured and desired velocities; with the supervision's jump check, the largest plausible position change is `qd_max·Δt + margin` ([`crate::Supervision`]) | rad/s | 100 |
/// | `qdd_max` | sanity bound of the desired acceleration | rad/s² | 10⁴ |
/// | `dt_max` | longest accepted control period (`0 < dt ≤ dt_max`) | s | 1 |
///
/// The sanity bounds are not joint limits: they reject *absurd* values (a disconnected
/// encoder, a corrupted reference); a value outside them is a [`crate::FaultKind::OutOfRange`] fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<T: RealField + Copy, const N: usize> {
    /// Torque saturation, N·m; `+∞` disables it.
    pub tau_max: SVector<T, N>,
    /// Torque-rate limit, N·m/s; default 1000 N·m/s (libfranka rejects commanded torque
    /// rates above 1000 N·m/s, `kMaxTorqueRate`); `+∞` disables it. The torque starts at zero
    /// after construction and [`crate::Controller::reset`], so the limit also ramps the first
    /// torques in.
    pub tau_rate_max: SVector<T, N>,
    /// Anti-windup clamp of the integral state.
    pub integral_max: SVector<T, N>,
    /// Lower sanity bound of positions, rad.
    pub q_min: SVector<T, N>,
    /// Upper sanity bound of positions, rad.
    pub q_max: SVector<T, N>,
    /// Sanity bound of |velocity|, rad/s.
    pub qd_max: SVector<T, N>,
    /// Sanity bound of |desired acceleration|, rad/s².
    pub qdd_max: SVector<T, N>,
    /// Longest accepted control period, s.
    pub dt_max: T,
}

impl<T: RealField + Copy, const N: usize> Default for Limits<T, N> {
    fn default() -> Self {
        let four_pi = c::<T>(4.0) * T::pi();
        Self {
            tau_max: SVector::repeat(c(f64::INFINITY)),
            tau_rate_max: SVector::repeat(c(1000.0)),
            integral_max: SVector::repeat(c(100.0)),
            q_min: SVector::repeat(-four_pi),
            q_max: SVector::repeat(four_pi),
            qd_max: SVector::repeat(c(100.0)),
            qdd_max: SVector::repeat(c(1.0e4)),
            dt_max: c(1.0),
        }
    }
}

impl<T: RealField + Copy, const N: usize> Limits<T, N> {
    /// Default limits with a torque saturation (N·m per joint).
    pub fn with_tau_max(tau_max: SVector<T, N>) -> Self {
        Self { tau_max, ..Self::default() }
    }

    /// Checks every field: no NaN, `tau_max, tau_rate_max, integral_max, qd_max, qdd_max > 0`
    /// (+∞ allowed where the table says "off"), `q_min < q_max` and finite, `0 < dt_max < ∞`.
    pub fn validate(&self) -> Result<(), GainError> {
        let pos_or_inf = |x: T| x > T::zero(); // false for NaN
        check_each(&self.tau_max, "tau_max", "must be > 0 (+inf disables)", pos_or_inf)?;
        check_each(&self.tau_rate_max, "tau_rate_max", "must be > 0 (+inf disables)", pos_or_inf)?;
        check_each(&self.integral_max, "integral_max", "must be > 0 (+inf disables)", pos_or_inf)?;
        check_each(&self.qd_max, "qd_max", "must be > 0", pos_or_inf)?;
        check_each(&self.qdd_max, "qdd_max", "must be > 0", pos_or_inf)?;
        check_each(&self.q_min, "q_min", "must be finite", |x: T| x.is_finite())?;
        check_each(&self.q_max, "q_max", "must be finite", |x: T| x.is_finite())?;
        for i in 0..N {
            if !(self.q_min[i] < self.q_max[i]) {
                return Err(GainError { parameter: "q_max", joint: Some(i as u8), reason: "must be > q_min" });
            }
        }
        if !(self.dt_max.is_finite() && self.dt_max > T::zero()) {
            return Err(GainError { parameter: "dt_max", joint: None, reason: "must be finite and > 0" });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_gains_are_table_1() {
        let g = MstflGains::<f64, 7>::paper();
        for i in 0..7 {
            assert_eq!(
                (g.rho()[i], g.lambda1()[i], g.lambda2()[i], g.delta()[i], g.alpha()[i], g.p()[i]),
                (3.2, 10.0, 2.0, 0.5, 0.5, 15.0)
            );
        }
    }

    #[test]
    fn reaching_on_every_joint_is_the_per_joint_law_bit_for_bit() {
        let g = MstflGains::<f64, 3>::paper();
        // All on the surface (the one-pass path), one joint off it, all off it, zeros.
        for s in [[1e-3, -2e-2, 0.0], [1e-3, 0.7, -1e-4], [2.0, -0.9, 1.2], [0.0, -0.0, 0.0]] {
            let s = SVector::<f64, 3>::from(s);
            let (q, inv_q) = g.reaching_and_inverse(&s);
            for i in 0..3 {
                let want = g.reaching(i, s[i]);
                assert_eq!(q[i].to_bits(), want.to_bits(), "s = {s:?}, joint {i}");
                assert_eq!(inv_q[i].to_bits(), (1.0 / want).to_bits(), "s = {s:?}, joint {i}");
            }
        }
        // Off the surface the law is below 1, so the test above exercised both paths.
        assert!(g.reaching_and_inverse(&SVector::<f64, 3>::from([1e-3, 0.7, -1e-4])).0[1] < 1.0);
        // `reaching_off_surface` is `None` exactly when every joint is on the flat part, where
        // the per-joint law is exactly 1 (the laws then skip their products with 1/Q).
        assert_eq!(g.reaching_off_surface(&SVector::<f64, 3>::from([1e-3, -2e-2, 0.0])), None);
        assert_eq!(g.reaching_off_surface(&SVector::<f64, 3>::from([0.0, -0.0, 0.0])), None);
        assert!(g.reaching_off_surface(&SVector::<f64, 3>::from([1e-3, 0.7, -1e-4])).is_some());
        for k in 0..400 {
            let x = (k as f64 - 200.0) * 1e-3;
            let s = SVector::<f64, 3>::from([x, -x, 0.5 * x]);
            let flat = (0..3).all(|i| g.reaching(i, s[i]) == 1.0);
            assert_eq!(g.reaching_off_surface(&s).is_none(), flat, "s = {s:?}");
        }
    }

    #[test]
    fn fast_reaching_law_matches_eq_15() {
        let g = MstflGains::<f64, 1>::paper();
        for k in 0..2000 {
            let s = 10f64.powf(-8.0 + k as f64 * 0.005) * if k % 2 == 0 { 1.0 } else { -1.0 };
            let want = 0.5 + 0.5 * (-(0.5 * s.abs().powf(15.0))).exp();
            let got = g.reaching(0, s);
            assert!((got - want).abs() <= 4.0 * f64::EPSILON, "s = {s}: {got} vs eq. 15 {want}");
        }
        let g32 = MstflGains::<f32, 1>::paper();
        for k in 0..2000 {
            let s = 10f64.powf(-8.0 + k as f64 * 0.005);
            let want = (0.5 + 0.5 * (-(0.5 * s.powf(15.0))).exp()) as f32;
            assert!((g32.reaching(0, s as f32) - want).abs() <= 4.0 * f32::EPSILON, "f32 s = {s}");
        }
        // A non-integer p takes the powf path.
        let g = MstflGains::<f64, 1>::uniform(1.0, 1.0, 1.0, 0.3, 2.0, 1.5).unwrap();
        let want = 0.3 + 0.7 * (-(2.0 * 0.7f64.powf(1.5))).exp();
        assert!((g.reaching(0, 0.7) - want).abs() < 1e-15);
    }

    #[test]
    fn invalid_gains_name_parameter_and_joint() {
        let ok = SVector::<f64, 3>::repeat(1.0);
        let mut bad = ok;
        bad[2] = f64::NAN;
        let e = MstflGains::new(ok, bad, ok, SVector::repeat(0.5), ok, ok).unwrap_err();
        assert_eq!((e.parameter, e.joint), ("lambda1", Some(2)));
        let mut d = SVector::<f64, 3>::repeat(0.5);
        d[1] = 1.0;
        let e = MstflGains::new(ok, ok, ok, d, ok, ok).unwrap_err();
        assert_eq!((e.parameter, e.joint), ("delta", Some(1)));
        let e = MstflGains::<f64, 3>::uniform(0.0, 1.0, 1.0, 0.5, 1.0, 1.0).unwrap_err();
        assert_eq!((e.parameter, e.joint), ("rho", Some(0)));
        let e = MstflGains::<f64, 3>::uniform(1.0, 1.0, 1.0, 0.5, 1.0, -2.0).unwrap_err();
        assert_eq!(e.parameter, "p");
        let e = MstflGains::<f64, 3>::uniform(1.0, 1.0, 1.0, 0.5, 0.0, 2.0).unwrap_err();
        assert_eq!(e.parameter, "alpha");
        let e = StsmcGains::<f64, 3>::uniform(1.0, 1.0, f64::INFINITY).unwrap_err();
        assert_eq!(e.parameter, "lambda2");
        let e = PidGains::<f64, 3>::new(ok, -ok, ok).unwrap_err();
        assert_eq!(e.parameter, "ki");
    }

    #[test]
    fn limits_validation() {
        assert!(Limits::<f64, 7>::default().validate().is_ok());
        let mut l = Limits::<f64, 7>::default();
        l.tau_max[4] = -1.0;
        assert_eq!(l.validate().unwrap_err().joint, Some(4));
        let mut l = Limits::<f64, 7>::default();
        l.q_min[0] = 1.0;
        l.q_max[0] = 0.0;
        assert_eq!(l.validate().unwrap_err().parameter, "q_max");
        let l = Limits::<f64, 7> { dt_max: 0.0, ..Default::default() };
        assert_eq!(l.validate().unwrap_err().parameter, "dt_max");
    }
}
