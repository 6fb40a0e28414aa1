//! Shared pieces of the fuzz targets: numbers that reach the interesting values (NaN, ±∞,
//! huge, tiny, negative, ordinary), per-joint vectors, and the harnesses with their
//! invariants (one module per target). A failed invariant is a panic, which libFuzzer reports
//! as a crash with the input that caused it.

pub mod controller;
pub mod run_config;
pub mod urdf;

use arbitrary::Arbitrary;
use nalgebra::{RealField, SVector};

/// Values every numeric field is tried with: the IEEE specials, the extremes, and the
/// magnitudes the crates' bounds sit at.
pub const SPECIALS: [f64; 28] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    f64::EPSILON,
    1e-300,
    1e300,
    1e-12,
    1e-9,
    1e-6,
    1e6,
    1e9,
    1e12,
    core::f64::consts::PI,
    4.0 * core::f64::consts::PI,
    1.25e-3,
    100.0,
    1e4,
    0.999_999_999_999_999_9,
];

/// A number drawn so that both ordinary and pathological values are likely.
#[derive(Arbitrary, Clone, Copy, Debug, PartialEq)]
pub enum Num {
    /// `k / 4`: small ordinary values in `[−32, 31.75]`.
    Small(i8),
    /// `m · 10^(e mod 41 − 20)`: any magnitude a physical parameter plausibly has.
    Decimal(i16, i8),
    /// One of [`SPECIALS`].
    Special(u8),
    /// Any bit pattern.
    Bits(u64),
}

impl Num {
    /// The value.
    pub fn get(self) -> f64 {
        match self {
            Num::Small(k) => f64::from(k) / 4.0,
            Num::Decimal(m, e) => f64::from(m) * 10f64.powi(i32::from(e).rem_euclid(41) - 20),
            Num::Special(k) => SPECIALS[usize::from(k) % SPECIALS.len()],
            Num::Bits(b) => f64::from_bits(b),
        }
    }

    /// The value in `T` (f32 rounds; out-of-range values become ±∞).
    pub fn to<T: RealField + Copy>(self) -> T {
        nalgebra::convert(self.get())
    }
}

/// A per-joint vector: the entries are repeated to the joint count (empty: the default).
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub struct Vect(pub Vec<Num>);

impl Vect {
    /// The vector of `N` entries, `default` where the input gave none.
    pub fn get<T: RealField + Copy, const N: usize>(&self, default: T) -> SVector<T, N> {
        SVector::from_fn(|i, _| if self.0.is_empty() { default } else { self.0[i % self.0.len()].to() })
    }
}

/// Whether every entry is finite.
pub fn all_finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}
