//! Subjects drawn from anthropometric percentiles: stature normal by sex, body-mass index
//! log-normal by sex, body mass `m = BMI · h²`. The arm segments then follow from height and
//! mass by Winter's table, as for every subject (`srex_model::Subject::link_inertials`).
//!
//! # Model and sources
//!
//! For a sampled stature percentile `p_h` and BMI percentile `p_b` (both in `(0, 100)`):
//!
//! ```text
//! h   = μ_h + σ_h Φ⁻¹(p_h / 100)                 m
//! BMI = BMI_50 · GSD^{Φ⁻¹(p_b / 100)}            kg/m²
//! m   = BMI · h²                                 kg
//! ```
//!
//! Defaults ([`Anthropometry::female`], [`Anthropometry::male`]): adults aged 20 and over,
//! United States, NHANES 2015–2018 (C. D. Fryar, M. D. Carroll, Q. Gu, J. Afful, C. L. Ogden,
//! "Anthropometric reference data for children and adults: United States, 2015–2018",
//! *Vital Health Stat* 3(46), 2021): mean stature 161.3 cm (women) and 175.3 cm (men), mean
//! body mass 77.5 kg and 90.6 kg. The spreads are rounded from the same report's 5th–95th
//! percentile range (about ±1.645 σ): σ_h 7.0 cm (women), 7.5 cm (men); the BMI median is
//! the mean mass over the mean stature squared less about one unit (the BMI distribution is
//! right-skewed), 28.5 (women) and 28.4 (men), with a geometric SD of 1.25 and 1.20. These
//! spreads were not checked against the report's tables on the machine that wrote this file:
//! a study that quotes its population should set its own values in the specification
//! (`[population.female]`, `[population.male]`).
//!
//! Bounds: the result must lie in srex-sim's accepted subject range (height 1.0–2.5 m, mass
//! 20–200 kg); [`crate::SweepSpec::validate`] checks every run, so extreme percentiles with
//! extreme parameters are reported before any run starts.

use serde::{Deserialize, Serialize};

/// The stature and BMI distribution of one sex (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Anthropometry {
    /// Mean stature `μ_h`, m.
    pub height_mean_m: f64,
    /// Standard deviation of stature `σ_h`, m.
    pub height_sd_m: f64,
    /// Median body-mass index `BMI_50`, kg/m².
    pub bmi_median: f64,
    /// Geometric standard deviation of the BMI (–), `> 1`.
    pub bmi_gsd: f64,
}

impl Anthropometry {
    /// Adult women, NHANES 2015–2018 (module docs).
    pub fn female() -> Self {
        Self { height_mean_m: 1.613, height_sd_m: 0.070, bmi_median: 28.5, bmi_gsd: 1.25 }
    }

    /// Adult men, NHANES 2015–2018 (module docs).
    pub fn male() -> Self {
        Self { height_mean_m: 1.753, height_sd_m: 0.075, bmi_median: 28.4, bmi_gsd: 1.20 }
    }

    /// Checks the fields (finite; mean stature in `[1, 2.5]` m, SD in `[0, 0.5]` m, BMI median
    /// in `[10, 60]`, GSD in `[1, 3]`); the error names the field.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let check = |name: &str, x: f64, lo: f64, hi: f64| {
            if x.is_finite() && (lo..=hi).contains(&x) { Ok(()) } else { Err((name.to_string(), format!("must be finite and in [{lo}, {hi}] (got {x})"))) }
        };
        check("height_mean_m", self.height_mean_m, 1.0, 2.5)?;
        check("height_sd_m", self.height_sd_m, 0.0, 0.5)?;
        check("bmi_median", self.bmi_median, 10.0, 60.0)?;
        check("bmi_gsd", self.bmi_gsd, 1.0, 3.0)
    }

    /// `(height_m, mass_kg)` at stature percentile `p_h` and BMI percentile `p_b`, both in
    /// `(0, 100)` (module docs).
    pub fn subject(&self, p_h: f64, p_b: f64) -> (f64, f64) {
        let h = self.height_mean_m + self.height_sd_m * normal_quantile(p_h / 100.0);
        let bmi = self.bmi_median * self.bmi_gsd.powf(normal_quantile(p_b / 100.0));
        (h, bmi * h * h)
    }
}

/// The standard normal quantile `Φ⁻¹(p)` for `p ∈ (0, 1)` (NaN outside): P. J. Acklam's
/// rational approximation (relative error below 1.2e-9), refined by one Halley step on
/// `Φ(x) − p` with `Φ` from [`normal_cdf`], which brings it to about 1e-15 in the body.
pub fn normal_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    const A: [f64; 6] = [-3.969683028665376e1, 2.209460984245205e2, -2.759285104469687e2, 1.383577518672690e2, -3.066479806614716e1, 2.506628277459239];
    const B: [f64; 5] = [-5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1];
    const C: [f64; 6] = [-7.784894002430293e-3, -3.223964580411365e-1, -2.400758277161838, -2.549732539343734, 4.374664141464968, 2.938163982698783];
    const D: [f64; 4] = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let p_low = 0.02425;
    let tail = |q: f64| (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5]) / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0);
    let x = if p < p_low {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - p_low {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    };
    // One Halley step: e = Φ(x) − p, u = e √(2π) e^{x²/2}.
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * core::f64::consts::PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

/// The standard normal distribution function `Φ(x) = ½ erfc(−x/√2)`, with `erfc` from W. J.
/// Cody's rational Chebyshev approximations (relative error about 1e-15).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / core::f64::consts::SQRT_2)
}

/// Complementary error function (W. J. Cody, "Rational Chebyshev approximations for the error
/// function", Math. Comp. 23, 1969; the three ranges of his algorithm).
fn erfc(x: f64) -> f64 {
    let ax = x.abs();
    let r = if ax < 0.5 {
        const P: [f64; 5] = [3.209377589138469472562e3, 3.774852376853020208137e2, 1.138641541510501556495e2, 3.161123743870565596947e0, 1.857777061846031526730e-1];
        const Q: [f64; 5] = [2.844236833439170622273e3, 1.282616526077372275645e3, 2.440246379344441733056e2, 2.360129095234412093499e1, 1.0];
        let z = x * x;
        let num = (((P[4] * z + P[3]) * z + P[2]) * z + P[1]) * z + P[0];
        let den = (((Q[4] * z + Q[3]) * z + Q[2]) * z + Q[1]) * z + Q[0];
        return 1.0 - x * num / den;
    } else if ax < 4.0 {
        const P: [f64; 9] = [
            1.23033935479799725272e3, 2.05107837782607146532e3, 1.71204761263407058314e3, 8.81952221241769090411e2, 2.98635138197400131132e2, 6.61191906371416294775e1,
            8.88314979438837594118e0, 5.64188496988670089180e-1, 2.15311535474403846343e-8,
        ];
        const Q: [f64; 9] = [
            1.23033935480374942043e3, 3.43936767414372163696e3, 4.36261909014324715820e3, 3.29079923573345962678e3, 1.62138957456669018874e3, 5.37181101862009857509e2,
            1.17693950891312499305e2, 1.57449261107098347253e1, 1.0,
        ];
        let mut num = P[8];
        let mut den = Q[8];
        for i in (0..8).rev() {
            num = num * ax + P[i];
            den = den * ax + Q[i];
        }
        (-ax * ax).exp() * num / den
    } else {
        const P: [f64; 6] = [-6.58749161529837803157e-4, -1.60837851487422766278e-2, -1.25781726111229246204e-1, -3.60344899949804439429e-1, -3.05326634961232344035e-1, -1.63153871373020978498e-2];
        const Q: [f64; 6] = [2.33520497626869185443e-3, 6.05183413124413191178e-2, 5.27905102951428412248e-1, 1.87295284992346725209e0, 2.56852019228982242072e0, 1.0];
        let z = 1.0 / (ax * ax);
        let mut num = P[5];
        let mut den = Q[5];
        for i in (0..5).rev() {
            num = num * z + P[i];
            den = den * z + Q[i];
        }
        let frac_1_sqrt_pi = 0.564189583547756286948;
        (-ax * ax).exp() / ax * (frac_1_sqrt_pi + z * num / den)
    };
    if x < 0.0 { 2.0 - r } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quantiles against published values of the standard normal table, and Φ(Φ⁻¹(p)) = p.
    #[test]
    fn normal_quantile_matches_tables() {
        for (p, z) in [(0.5, 0.0), (0.95, 1.6448536269514722), (0.975, 1.959963984540054), (0.05, -1.6448536269514722), (0.999, 3.090232306167813), (1e-6, -4.753424308822899)] {
            assert!((normal_quantile(p) - z).abs() < 1e-12 * (1.0 + z.abs()), "p = {p}: {} vs {z}", normal_quantile(p));
        }
        for i in 1..1000 {
            let p = i as f64 / 1000.0;
            assert!((normal_cdf(normal_quantile(p)) - p).abs() < 1e-14, "p = {p}");
        }
        // Φ(1) = 0.8413447460685429 (tables).
        assert!((normal_cdf(1.0) - 0.8413447460685429).abs() < 1e-15);
        assert!(normal_quantile(0.0).is_nan() && normal_quantile(1.0).is_nan() && normal_quantile(f64::NAN).is_nan());
    }

    /// The median subject is the mean stature at the median BMI; percentiles order heights.
    #[test]
    fn subjects_follow_percentiles() {
        let m = Anthropometry::male();
        let (h, mass) = m.subject(50.0, 50.0);
        assert!((h - 1.753).abs() < 1e-12 && (mass - 28.4 * 1.753 * 1.753).abs() < 1e-9);
        let (h5, _) = m.subject(5.0, 50.0);
        let (h95, _) = m.subject(95.0, 50.0);
        assert!((h95 - h5 - 2.0 * 1.6448536269514722 * 0.075).abs() < 1e-9);
        let (_, m5) = Anthropometry::female().subject(50.0, 5.0);
        let (_, m95) = Anthropometry::female().subject(50.0, 95.0);
        assert!(m5 < m95 && m5 > 40.0 && m95 < 130.0, "{m5} {m95}");
    }
}
