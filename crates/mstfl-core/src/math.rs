//! Scalar helpers shared by the control laws.

use nalgebra::RealField;

/// `sign(x)` of paper eq. (14): `1` for `x > 0`, `−1` for `x < 0`, `0` for `x = 0`.
///
/// Unlike `RealField::signum` (which returns `1` for `+0.0` and `−1` for `−0.0`), this
/// returns `0` at zero, as eq. (14) requires. A NaN argument returns `0`.
///
/// Computed as `[x > 0] − [x < 0]` with two selects, not two branches: in sliding mode
/// `s` chatters about zero, so a branch on its sign cannot be predicted (with the clamps
/// also made selects, the constant-inertia step went from 185 to 131 ns on x86-64;
/// BENCHMARKS.md, "Step cost and tail").
#[inline]
pub fn sign<T: RealField + Copy>(x: T) -> T {
    let pos = if x > T::zero() { T::one() } else { T::zero() };
    let neg = if x < T::zero() { T::one() } else { T::zero() };
    pos - neg
}

/// `x` clamped to `[lo, hi]` (`lo ≤ hi`): `max(x, lo)` then `min(·, hi)`, two selects in
/// the order x86-64's `maxsd`/`minsd` implement (one instruction each), where
/// `RealField::clamp`'s nested `if` becomes a compare and a blend (5 instructions on
/// x86-64 without SSE4.1). Equal to `RealField::clamp` for every `x`, NaN included (NaN
/// stays NaN), whenever `lo ≤ hi`.
#[inline(always)]
pub(crate) fn clamp<T: RealField + Copy>(x: T, lo: T, hi: T) -> T {
    let y = if x < lo { lo } else { x };
    if y > hi { hi } else { y }
}

/// `|x|^½ sign(x)`, the super-twisting proportional shape (eq. 10).
#[inline]
pub fn sig_half<T: RealField + Copy>(x: T) -> T {
    x.abs().sqrt() * sign(x)
}

/// The reaching law of paper eq. (15): `Q(s) = δ + (1 − δ) exp(−α |s|^p)`.
///
/// With `0 < δ < 1` and `α, p > 0`, `Q ∈ (δ, 1]`: `Q(0) = 1` on the surface and `Q → δ` far
/// from it, so gains divided by `Q` grow up to `1/δ` in the reaching phase.
///
/// For a real-time loop use [`reaching_law_int`] when `p` is a whole number (Table 1's
/// `p = 15`): `powf` and `exp` are the most expensive operations of a step.
#[inline]
pub fn reaching_law<T: RealField + Copy>(s: T, delta: T, alpha: T, p: T) -> T {
    let a = s.abs();
    let x = if a == T::zero() { T::zero() } else { alpha * a.powf(p) };
    delta + (T::one() - delta) * exp_neg(x)
}

/// [`reaching_law`] for a whole exponent `p = n ≥ 1`: `|s|ⁿ` by binary exponentiation
/// (`n = 15`: 7 multiplications instead of `powf`). Equal to [`reaching_law`] up to rounding.
#[inline]
pub fn reaching_law_int<T: RealField + Copy>(s: T, delta: T, alpha: T, n: u32) -> T {
    let x = alpha * powi(s.abs(), n);
    delta + (T::one() - delta) * exp_neg(x)
}

/// `e^{−x}` for `x ≥ 0` with the two cheap ends handled without calling `exp`: for
/// `x < ε` (machine epsilon) `e^{−x}` rounds to `1 − x` (the next term, `x²/2`, is below
/// `ε²`); for `x > 40`, `e^{−x} < 4.3·10⁻¹⁸` and `0` is returned (in `Q = δ + (1−δ)e^{−x}`
/// that changes `Q` by less than `4.3·10⁻¹⁸`, below the resolution of any `δ ≥ 0.04` in f64
/// and of any δ in f32); otherwise `exp(−x)`. Near the sliding surface `x = α|s|^p` is tiny,
/// and far from it large, so both common cases cost one comparison. NaN propagates.
#[inline]
fn exp_neg<T: RealField + Copy>(x: T) -> T {
    if x < T::default_epsilon() {
        T::one() - x
    } else if x > c::<T>(40.0) {
        T::zero()
    } else {
        (-x).exp()
    }
}

/// `xⁿ` by binary exponentiation (exact for the number of multiplications it does; no `powf`,
/// so no libm call without std).
#[inline]
pub fn powi<T: RealField + Copy>(x: T, mut n: u32) -> T {
    let mut base = x;
    let mut acc = T::one();
    while n > 0 {
        if n & 1 == 1 {
            acc *= base;
        }
        n >>= 1;
        if n > 0 {
            base *= base;
        }
    }
    acc
}

/// `f64` literal to `T`.
#[inline(always)]
pub(crate) fn c<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_is_zero_at_zero_and_nan() {
        assert_eq!(sign(0.0f64), 0.0);
        assert_eq!(sign(-0.0f64), 0.0);
        assert_eq!(sign(f64::NAN), 0.0);
        assert_eq!(sign(2.5f64), 1.0);
        assert_eq!(sign(-1e-300f64), -1.0);
        assert_eq!(sign(0.0f32), 0.0);
    }

    #[test]
    fn clamp_equals_realfield_clamp() {
        let xs = [-3.0f64, -1.0, -0.0, 0.0, 0.5, 1.0, 2.0, f64::INFINITY, f64::NEG_INFINITY];
        for &(lo, hi) in &[(-1.0f64, 1.0), (0.0, 0.0), (f64::NEG_INFINITY, f64::INFINITY), (-2.0, -1.0)] {
            for &x in &xs {
                assert_eq!(clamp(x, lo, hi).to_bits(), RealField::clamp(x, lo, hi).to_bits(), "x = {x}, [{lo}, {hi}]");
            }
            assert!(clamp(f64::NAN, lo, hi).is_nan());
        }
    }

    #[test]
    fn sig_half_matches_definition() {
        assert_eq!(sig_half(4.0f64), 2.0);
        assert_eq!(sig_half(-9.0f64), -3.0);
        assert_eq!(sig_half(0.0f64), 0.0);
    }

    #[test]
    fn integer_exponent_path_matches_powf() {
        assert_eq!(powi(2.0f64, 15), 32768.0);
        assert_eq!(powi(-1.5f64, 3), -3.375);
        assert_eq!(powi(7.0f64, 0), 1.0);
        for k in 0..400 {
            let s = (k as f64 - 200.0) * 0.0073;
            let a = reaching_law(s, 0.5, 0.5, 15.0);
            let b = reaching_law_int(s, 0.5, 0.5, 15);
            assert!((a - b).abs() <= 4.0 * f64::EPSILON, "s = {s}: powf {a} vs powi {b}");
            let a32 = reaching_law(s as f32, 0.5, 0.5, 15.0);
            let b32 = reaching_law_int(s as f32, 0.5, 0.5, 15);
            assert!((a32 - b32).abs() <= 4.0 * f32::EPSILON, "f32 s = {s}");
        }
        // The e^{-x} ≈ 1 − x branch at tiny x agrees with exp.
        let x = 1e-17f64;
        assert_eq!(exp_neg(x), (-x).exp());
    }

    #[test]
    fn reaching_law_limits_and_monotonicity() {
        let (d, a, p) = (0.5f64, 0.5, 15.0);
        assert_eq!(reaching_law(0.0, d, a, p), 1.0);
        // Q(1) = δ + (1 − δ) e^{−α}: the closed form at |s| = 1 for any p.
        let want = d + (1.0 - d) * (-a).exp();
        assert!((reaching_law(1.0, d, a, p) - want).abs() < 1e-15, "want {want}");
        assert!((reaching_law(-1.0, d, a, p) - want).abs() < 1e-15);
        assert!((reaching_law(10.0, d, a, p) - d).abs() < 1e-15, "far from the surface Q → δ");
        assert_eq!(reaching_law(f64::INFINITY, d, a, p), d);
        let mut prev = 1.0;
        for k in 1..200 {
            let q = reaching_law(k as f64 * 0.01, d, a, p);
            assert!(q <= prev && q > d - 1e-15);
            prev = q;
        }
    }
}
