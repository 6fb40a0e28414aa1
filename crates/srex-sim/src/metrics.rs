//! Run metrics and the stability verdict (DESIGN.md §8). Definitions are fixed; every function
//! takes recorded arrays indexed by sample `k = 0 … K−1` (joints `i = 0 … N−1`), over the
//! samples with `t_k ≥ t_from` ([`Metrics::of_recording`]). "After the transient" means
//! `t_k ≥ t_from + `[`TRANSIENT_S`].
//!
//! | metric (JSON key) | formula | unit |
//! |---|---|---|
//! | joint RMS error norm (`rms_error_rad`) | `‖e‖_RMS = sqrt( (1/K) Σ_k ‖e_k‖² )`, `e_k = q_k − q_d,k`, `‖·‖` Euclidean over joints | rad |
//! | Cartesian RMS error (`rms_error_cartesian_m`) | `sqrt( (1/K) Σ_k ‖x_k − x_d,k‖² )` | m |
//! | max joint error (`max_error_rad`) | `max_{k,i} |e_k,i|` | rad |
//! | RMS torque norm (`rms_torque_nm`) | `‖τ‖_RMS = sqrt( (1/K) Σ_k ‖τ_k‖² )` | N·m |
//! | chattering index (`chattering`) | `sqrt( Σ_k ‖τ_k − τ̄_k‖² ) / sqrt( Σ_k ‖τ_k‖² )`, `τ̄ = LP(τ)` | 1 |
//! | torque total variation rate (`torque_tv_per_s`) | `Σ_{k≥1} Σ_i |τ_k,i − τ_k−1,i| / (t_K−1 − t_0)` | N·m/s |
//! | per-joint chattering (`chattering_per_joint_nm[i]`) | `sqrt( (1/K) Σ_k (τ_k,i − τ̄_k,i)² )` | N·m |
//! | per-joint chattering, relative (`chattering_per_joint_rel[i]`) | `chattering_per_joint_nm[i] / τ_max,i` (`0` for an unlimited joint) | 1 |
//! | worst-joint chattering (`chattering_max_nm`, `chattering_max_rel`) | `max_i` of the two above | N·m, 1 |
//! | per-joint total variation rate (`torque_tv_per_joint_per_s[i]`) | `Σ_{k≥1} |τ_k,i − τ_k−1,i| / (t_K−1 − t_0)` | N·m/s |
//! | torque saturation fraction (`saturation_fraction`) | share of samples with `∃i: |τ_k,i| ≥ (1 − 10⁻⁹) τ_max,i` | 1 |
//! | per-joint saturation fraction (`saturation_fraction_per_joint[i]`) | share of samples with `|τ_k,i| ≥ (1 − 10⁻⁹) τ_max,i` | 1 |
//! | reaching-law activity (`reaching_active_fraction`) | share of samples with `∃i: |Q_k,i − 1| > 10⁻¹²` (controller term `reaching`; NaN if not recorded) | 1 |
//! | settling time (`settling_time_s`) | `t_k* − t_0`, `k*` the first sample after which `max_i |e_j,i| ≤ `[`SETTLING_BAND_RAD`] for every `j ≥ k*`; NaN if the last sample is outside the band | s |
//! | after the transient (`rms_error_steady_rad`, `max_error_steady_rad`, `saturation_fraction_steady`) | the same three definitions over `t_k ≥ t_from + `[`TRANSIENT_S`] (NaN if no sample) | rad, rad, 1 |
//! | oscillation amplitude (`oscillation_amplitude_rad[i]`) | limit-cycle detector, below: `min_s √2 · RMS_s(ẽ_i)` | rad |
//! | oscillation periodicity (`oscillation_periodicity[i]`) | limit-cycle detector: peak normalised autocorrelation of `ẽ_i` | 1 |
//! | oscillation period (`oscillation_period_s[i]`) | lag of that peak | s |
//!
//! `LP` is a **zero-phase** low-pass: a second-order Butterworth section with cutoff
//! [`CHATTER_CUTOFF_HZ`] = 15 Hz (bilinear transform, prewarped), run forward then backward
//! over each joint's torque (`filtfilt`; the effective response is fourth order with |H|² of
//! the Butterworth, −6 dB at 15 Hz, no lag), with odd-reflection padding at both ends and each
//! pass started in steady state, so that the ends produce almost no transient. The sample
//! rate is taken from the mean spacing of `t`. The index is `0` for a torque that is entirely below the cutoff and
//! approaches `1` for pure high-frequency switching; an all-zero torque gives `0`. The pooled
//! index divides by the RMS torque, which on SREx is mostly gravity and hides a chattering
//! wrist; the per-joint values in N·m and relative to `τ_max,i` do not.
//!
//! Saturation is judged from the commanded torque and the limits (not from the controller's
//! `tau_unsat` term, which is zero on a faulted step): a sample counts when some joint's
//! command is within a relative `10⁻⁹` of its limit.
//!
//! ## Limit-cycle detector
//!
//! Per joint, over the samples after the transient (at least [`LIMIT_CYCLE_MIN_WINDOW_S`],
//! otherwise the detector returns NaN amplitude, periodicity and period: too short to tell,
//! and the run is not judged stable, [`Instability::TooShort`]):
//!
//! 1. `ẽ_i = e_i − LP₁(e_i)`, `LP₁` the same zero-phase Butterworth as above with cutoff
//!    [`LIMIT_CYCLE_HIGHPASS_HZ`] = 1 Hz: removes the slow tracking error and drift (the
//!    triangle's segments last seconds), keeps oscillations of 2 Hz and above;
//! 2. amplitude persistence: the window is cut into [`LIMIT_CYCLE_SEGMENTS`] equal segments
//!    and the amplitude is `min_s √2 · RMS_s(ẽ_i)` (a sinusoid `A sin ωt` gives `A`); a decaying
//!    oscillation has a small last segment;
//! 3. periodicity: `r(L) = Σ ẽ_k ẽ_{k+L} / sqrt(Σ ẽ_k² · Σ ẽ_{k+L}²)` over the overlap, for lags
//!    from 1 sample to `fs / 2 Hz` (periods up to 0.5 s); the periodicity is `max r(L)` over
//!    the lags after `r` first drops below `0` (so the lag-0 lobe is not counted), the period
//!    the first local maximum of `r` within 10 % of it (multiples of the period tie). A sinusoid gives `≈ 1`, white noise `≈ 0` (`O(1/√K)`).
//!
//! A joint has a sustained oscillation when amplitude `≥` [`LIMIT_CYCLE_MIN_AMPLITUDE_RAD`]
//! **and** periodicity `≥` [`LIMIT_CYCLE_MIN_PERIODICITY`]. Broadband noise (encoder
//! quantisation, velocity noise) fails the periodicity test and, at encoder level, the
//! amplitude test too.
//!
//! ## Stability
//!
//! [`Stability::assess`] collects every failed condition ([`Instability`]): a controller fault;
//! a non-finite value; after the transient, RMS error norm `>` [`RMS_ERROR_BOUND_RAD`], max
//! joint error `>` [`MAX_ERROR_BOUND_RAD`], saturation fraction `>`
//! [`SATURATION_FRACTION_BOUND`]; a sustained oscillation on some joint; a run too short to
//! judge (fewer than [`LIMIT_CYCLE_MIN_WINDOW_S`] of samples after the transient, so a run
//! shorter than `TRANSIENT_S + LIMIT_CYCLE_MIN_WINDOW_S` = 2 s: the error bounds and the
//! limit-cycle detector would see nothing, and calling such a run stable would call an
//! unobserved limit cycle stable). A run is stable when the list is empty.
//!
//! Definition history: until this version "stable" meant no fault and a finite RMS error and
//! torque only.
//!
//! ## Limitations
//!
//! Oscillations slower than 2 Hz are not seen by the detector (they pass as tracking error and
//! are caught by the error bounds if large). Amplitude-modulated or chaotic oscillations with a
//! periodicity below 0.5 are not called limit cycles; they are caught by the error and
//! saturation bounds when large.

use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::recording::Recording;

/// Cutoff of the chattering low-pass, Hz (fixed; well above the task's bandwidth, a triangle
/// lap of 10–20 s, and below the 400 Hz Nyquist rate of `t_s = 1.25 ms`).
pub const CHATTER_CUTOFF_HZ: f64 = 15.0;

/// Length of the initial transient excluded from the stability checks, s (from `t_from`).
/// The runs start on the reference; 1 s is several time constants of the error dynamics
/// (`ρ = 3.2 s⁻¹` surface, PD at 20 rad/s) and leaves 2 s of a 3 s short run to judge.
pub const TRANSIENT_S: f64 = 1.0;

/// Bound on the max absolute joint error after the transient, rad: 3° (0.0524 rad), the
/// clinical target of the reproduction's checks.
pub const MAX_ERROR_BOUND_RAD: f64 = 3.0 * core::f64::consts::PI / 180.0;

/// Bound on the joint RMS error norm after the transient, rad: 1.5° (0.0262 rad), half the
/// max-error bound (a run whose RMS error is more than half its allowed peak is not tracking).
pub const RMS_ERROR_BOUND_RAD: f64 = 1.5 * core::f64::consts::PI / 180.0;

/// Largest accepted share of samples after the transient with some joint at its torque limit:
/// 5 % (brief hits on a fast segment are tolerated; a loop that lives on the limit is not).
pub const SATURATION_FRACTION_BOUND: f64 = 0.05;

/// Relative tolerance of the saturation test: `|τ_i| ≥ (1 − SATURATION_REL_TOL) τ_max,i`.
pub const SATURATION_REL_TOL: f64 = 1e-9;

/// Band of the settling time, rad: 0.5° (8.7·10⁻³ rad), a sixth of the max-error bound.
pub const SETTLING_BAND_RAD: f64 = 0.5 * core::f64::consts::PI / 180.0;

/// High-pass cutoff of the limit-cycle detector, Hz (removes the tracking error's slow part).
pub const LIMIT_CYCLE_HIGHPASS_HZ: f64 = 1.0;

/// Slowest oscillation the detector looks for, Hz (longest lag `fs / 2 Hz`).
pub const LIMIT_CYCLE_MIN_FREQUENCY_HZ: f64 = 2.0;

/// Number of equal segments the post-transient window is cut into for amplitude persistence.
pub const LIMIT_CYCLE_SEGMENTS: usize = 4;

/// Smallest oscillation amplitude called a limit cycle, rad: 0.1° (1.75·10⁻³ rad), 1/30 of the
/// max-error bound, ≈ 3 600 quanta of the default encoder (4.8·10⁻⁷ rad) and 4× the peak error
/// of the default MSTFLTDC run.
pub const LIMIT_CYCLE_MIN_AMPLITUDE_RAD: f64 = 0.1 * core::f64::consts::PI / 180.0;

/// Smallest peak normalised autocorrelation called periodic (a sinusoid gives ≈ 1, white noise ≈ 0).
pub const LIMIT_CYCLE_MIN_PERIODICITY: f64 = 0.5;

/// Shortest post-transient window the limit-cycle detector judges, s.
pub const LIMIT_CYCLE_MIN_WINDOW_S: f64 = 1.0;

/// The metrics of one run (see the module docs for the definitions). Per-joint arrays have one
/// entry per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Joint RMS error norm, rad.
    pub rms_error_rad: f64,
    /// Cartesian RMS error, m.
    pub rms_error_cartesian_m: f64,
    /// Max absolute joint error, rad.
    pub max_error_rad: f64,
    /// RMS torque norm, N·m.
    pub rms_torque_nm: f64,
    /// Chattering index (dimensionless).
    pub chattering: f64,
    /// Torque total variation per second, N·m/s.
    pub torque_tv_per_s: f64,
    /// Per joint: RMS of the torque minus its 15 Hz zero-phase low-pass, N·m.
    pub chattering_per_joint_nm: Vec<f64>,
    /// Per joint: `chattering_per_joint_nm / τ_max` (dimensionless; 0 for an unlimited joint).
    pub chattering_per_joint_rel: Vec<f64>,
    /// Worst joint's `chattering_per_joint_nm`, N·m.
    pub chattering_max_nm: f64,
    /// Worst joint's `chattering_per_joint_rel`.
    pub chattering_max_rel: f64,
    /// Per joint: torque total variation per second, N·m/s.
    pub torque_tv_per_joint_per_s: Vec<f64>,
    /// Share of samples with some joint's torque at its limit.
    pub saturation_fraction: f64,
    /// Per joint: share of samples with that joint's torque at its limit.
    pub saturation_fraction_per_joint: Vec<f64>,
    /// Share of samples with the reaching law active (`Q ≠ 1` on some joint); NaN when the
    /// recording has no `reaching` term.
    pub reaching_active_fraction: f64,
    /// Time from the first sample until the max joint error stays within
    /// [`SETTLING_BAND_RAD`], s; NaN if it never settles.
    pub settling_time_s: f64,
    /// Joint RMS error norm after the transient ([`TRANSIENT_S`]), rad.
    pub rms_error_steady_rad: f64,
    /// Max absolute joint error after the transient, rad.
    pub max_error_steady_rad: f64,
    /// Saturation fraction after the transient.
    pub saturation_fraction_steady: f64,
    /// Per joint: limit-cycle detector amplitude (min over segments of `√2 · RMS` of the
    /// high-passed error), rad.
    pub oscillation_amplitude_rad: Vec<f64>,
    /// Per joint: limit-cycle detector periodicity (peak normalised autocorrelation).
    pub oscillation_periodicity: Vec<f64>,
    /// Per joint: period at that peak, s (NaN when there is none).
    pub oscillation_period_s: Vec<f64>,
}

impl Metrics {
    /// All metrics of a recording over samples with `t ≥ t_from` (s); pass `f64::NEG_INFINITY`
    /// (or `0`) to use the whole run. `tau_max` are the joints' torque limits, N·m (the
    /// controller's: the nominal model's `limits()[i].tau_max`). An empty selection gives NaN.
    pub fn of_recording<const N: usize>(rec: &Recording<N>, tau_max: &[f64; N], t_from: f64) -> Self {
        let k0 = rec.t.partition_point(|&t| t < t_from);
        let e: Vec<SVector<f64, N>> = rec.q[k0..].iter().zip(&rec.q_d[k0..]).map(|(q, qd)| q - qd).collect();
        let ex: Vec<Vector3<f64>> = rec.x[k0..].iter().zip(&rec.x_d[k0..]).map(|(x, xd)| x - xd).collect();
        let t = &rec.t[k0..];
        let tau = &rec.tau[k0..];
        let chat_nm = chattering_per_joint(t, tau);
        let chat_rel: Vec<f64> = chat_nm.iter().zip(tau_max).map(|(c, m)| if m.is_finite() && *m > 0.0 { c / m } else { 0.0 }).collect();
        let ks = t.first().map_or(0, |&t0| t.partition_point(|&t| t < t0 + TRANSIENT_S));
        let reaching = rec.term_names().iter().position(|n| n == "reaching").map(|j| (k0..rec.len()).map(|k| *rec.term(k, j)).collect::<Vec<_>>());
        let (amp, per, period) = limit_cycle_per_joint(&t[ks..], &e[ks..]);
        Self {
            rms_error_rad: rms_norm(&e),
            rms_error_cartesian_m: rms_norm(&ex),
            max_error_rad: max_abs(&e),
            rms_torque_nm: rms_norm(tau),
            chattering: chattering_index(t, tau),
            torque_tv_per_s: total_variation_rate(t, tau),
            chattering_max_nm: max_or_nan(&chat_nm),
            chattering_max_rel: max_or_nan(&chat_rel),
            chattering_per_joint_nm: chat_nm,
            chattering_per_joint_rel: chat_rel,
            torque_tv_per_joint_per_s: total_variation_rate_per_joint(t, tau),
            saturation_fraction: saturation_fraction(tau, tau_max),
            saturation_fraction_per_joint: saturation_fraction_per_joint(tau, tau_max),
            reaching_active_fraction: reaching.map_or(f64::NAN, |q| reaching_active_fraction(&q)),
            settling_time_s: settling_time(t, &e, SETTLING_BAND_RAD),
            rms_error_steady_rad: rms_norm(&e[ks..]),
            max_error_steady_rad: max_abs(&e[ks..]),
            saturation_fraction_steady: saturation_fraction(&tau[ks..], tau_max),
            oscillation_amplitude_rad: amp,
            oscillation_periodicity: per,
            oscillation_period_s: period,
        }
    }
}

impl Metrics {
    /// Every metric NaN, with `joints` entries per joint: the row of a run that could not run
    /// (a sweep's failed run), so that a table of runs keeps one shape.
    pub fn nan(joints: usize) -> Self {
        let per_joint = vec![f64::NAN; joints];
        Self {
            rms_error_rad: f64::NAN,
            rms_error_cartesian_m: f64::NAN,
            max_error_rad: f64::NAN,
            rms_torque_nm: f64::NAN,
            chattering: f64::NAN,
            torque_tv_per_s: f64::NAN,
            chattering_per_joint_nm: per_joint.clone(),
            chattering_per_joint_rel: per_joint.clone(),
            chattering_max_nm: f64::NAN,
            chattering_max_rel: f64::NAN,
            torque_tv_per_joint_per_s: per_joint.clone(),
            saturation_fraction: f64::NAN,
            saturation_fraction_per_joint: per_joint.clone(),
            reaching_active_fraction: f64::NAN,
            settling_time_s: f64::NAN,
            rms_error_steady_rad: f64::NAN,
            max_error_steady_rad: f64::NAN,
            saturation_fraction_steady: f64::NAN,
            oscillation_amplitude_rad: per_joint.clone(),
            oscillation_periodicity: per_joint.clone(),
            oscillation_period_s: per_joint,
        }
    }
}

fn max_or_nan(v: &[f64]) -> f64 {
    if v.is_empty() || v.iter().any(|x| x.is_nan()) { f64::NAN } else { v.iter().copied().fold(f64::NEG_INFINITY, f64::max) }
}

/// One reason a run is not stable (module docs, "Stability").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Instability {
    /// The controller faulted (its message).
    Fault {
        /// The fault, as the runner recorded it.
        message: String,
    },
    /// A metric is not finite (a signal went NaN or infinite); names the metric.
    NonFinite {
        /// The JSON key of the metric.
        metric: String,
    },
    /// RMS error norm after the transient above [`RMS_ERROR_BOUND_RAD`].
    RmsError {
        /// The value, rad.
        value_rad: f64,
        /// The bound, rad.
        bound_rad: f64,
    },
    /// Max joint error after the transient above [`MAX_ERROR_BOUND_RAD`].
    MaxError {
        /// The value, rad.
        value_rad: f64,
        /// The bound, rad.
        bound_rad: f64,
    },
    /// Saturation fraction after the transient above [`SATURATION_FRACTION_BOUND`].
    Saturation {
        /// The fraction.
        fraction: f64,
        /// The bound.
        bound: f64,
    },
    /// A sustained oscillation (limit cycle) on a joint.
    LimitCycle {
        /// Joint index (0-based).
        joint: usize,
        /// Detector amplitude, rad.
        amplitude_rad: f64,
        /// Period, s.
        period_s: f64,
        /// Detector periodicity.
        periodicity: f64,
    },
    /// Fewer than [`LIMIT_CYCLE_MIN_WINDOW_S`] of samples after the transient: the run is too
    /// short to judge (not reported when a non-finite value already failed it).
    TooShort {
        /// The transient that is not judged, s ([`TRANSIENT_S`]).
        transient_s: f64,
        /// The window the checks need after it, s ([`LIMIT_CYCLE_MIN_WINDOW_S`]).
        needed_s: f64,
    },
}

impl std::fmt::Display for Instability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Fault { message } => write!(f, "controller fault: {message}"),
            Self::NonFinite { metric } => write!(f, "non-finite {metric}"),
            Self::RmsError { value_rad, bound_rad } => write!(f, "RMS error {value_rad:.4} rad > {bound_rad:.4} rad after the transient"),
            Self::MaxError { value_rad, bound_rad } => write!(f, "max error {:.2}° > {:.2}° after the transient", value_rad.to_degrees(), bound_rad.to_degrees()),
            Self::Saturation { fraction, bound } => write!(f, "torque saturated {:.1} % of samples > {:.1} % after the transient", 100.0 * fraction, 100.0 * bound),
            Self::LimitCycle { joint, amplitude_rad, period_s, periodicity } => write!(
                f,
                "limit cycle on joint {}: amplitude {:.3}°, period {:.1} ms ({:.1} Hz), periodicity {periodicity:.2}",
                joint + 1,
                amplitude_rad.to_degrees(),
                1e3 * period_s,
                1.0 / period_s
            ),
            Self::TooShort { transient_s, needed_s } => {
                write!(f, "not judged: fewer than {needed_s} s of samples after the {transient_s} s transient (the run needs at least {} s)", transient_s + needed_s)
            }
        }
    }
}

/// The stability verdict of a run: every condition it failed (empty = stable).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stability {
    /// The failed conditions, in the order fault, non-finite, RMS error, max error, saturation,
    /// too short, limit cycles by joint.
    pub reasons: Vec<Instability>,
}

impl Stability {
    /// Judges a run from its controller fault (if any) and its metrics over the whole run
    /// (module docs, "Stability").
    pub fn assess(fault: Option<&str>, m: &Metrics) -> Self {
        let mut reasons = Vec::new();
        if let Some(message) = fault {
            reasons.push(Instability::Fault { message: message.to_string() });
        }
        let scalars = [
            ("rms_error_rad", m.rms_error_rad),
            ("max_error_rad", m.max_error_rad),
            ("rms_torque_nm", m.rms_torque_nm),
            ("chattering", m.chattering),
            ("torque_tv_per_s", m.torque_tv_per_s),
        ];
        for (name, v) in scalars {
            if !v.is_finite() {
                reasons.push(Instability::NonFinite { metric: name.into() });
            }
        }
        // NaN compares false: a NaN here was already reported as non-finite above (or the
        // window after the transient is empty, in which case nothing is judged).
        if m.rms_error_steady_rad > RMS_ERROR_BOUND_RAD {
            reasons.push(Instability::RmsError { value_rad: m.rms_error_steady_rad, bound_rad: RMS_ERROR_BOUND_RAD });
        }
        if m.max_error_steady_rad > MAX_ERROR_BOUND_RAD {
            reasons.push(Instability::MaxError { value_rad: m.max_error_steady_rad, bound_rad: MAX_ERROR_BOUND_RAD });
        }
        if m.saturation_fraction_steady > SATURATION_FRACTION_BOUND {
            reasons.push(Instability::Saturation { fraction: m.saturation_fraction_steady, bound: SATURATION_FRACTION_BOUND });
        }
        let non_finite = reasons.iter().any(|r| matches!(r, Instability::NonFinite { .. }));
        if !non_finite && (!m.rms_error_steady_rad.is_finite() || m.oscillation_amplitude_rad.iter().any(|a| a.is_nan())) {
            reasons.push(Instability::TooShort { transient_s: TRANSIENT_S, needed_s: LIMIT_CYCLE_MIN_WINDOW_S });
        }
        for (joint, ((&a, &p), &period)) in m.oscillation_amplitude_rad.iter().zip(&m.oscillation_periodicity).zip(&m.oscillation_period_s).enumerate() {
            if is_limit_cycle(a, p) {
                reasons.push(Instability::LimitCycle { joint, amplitude_rad: a, period_s: period, periodicity: p });
            }
        }
        Self { reasons }
    }

    /// No failed condition.
    pub fn is_stable(&self) -> bool {
        self.reasons.is_empty()
    }

    /// The reasons as sentences (e.g. for a report's "why unstable" column).
    pub fn describe(&self) -> Vec<String> {
        self.reasons.iter().map(|r| r.to_string()).collect()
    }
}

/// The joint RMS error norm ([`Metrics::rms_error_rad`], same samples `k = 0 … K−1`) of a run
/// that does nothing but slide on the surface `sᵢ = ρᵢ eᵢ + ėᵢ = 0` from a start offset
/// `e₀` on every joint, with no other tracking error: `eᵢ,ₖ = e₀ exp(−ρᵢ k t_s)`, so
///
/// ```text
/// ‖e‖_RMS² = (e₀² / K) Σᵢ Σₖ rᵢᵏ = (e₀² / K) Σᵢ (1 − rᵢᴷ) / (1 − rᵢ),   rᵢ = exp(−2 ρᵢ t_s).
/// ```
///
/// The *sliding floor* of a surface slope: the reaching phase (`s` going from `ρ e₀` to 0)
/// only adds to it unless `s` overshoots to the other sign, and so does any steady error.
/// It is what a lap's RMS error owes to the start offset alone (rad; `offset_rad` in rad,
/// `rho` in 1/s, one entry per joint, `sample_period_s` in s, `samples = K`). `NaN` for
/// `samples == 0`, a non-positive or non-finite `ρᵢ` or `t_s`.
pub fn sliding_floor_rms_error_rad(offset_rad: f64, rho: &[f64], sample_period_s: f64, samples: usize) -> f64 {
    if samples == 0 || !(sample_period_s.is_finite() && sample_period_s > 0.0) || rho.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
        return f64::NAN;
    }
    let k = samples as f64;
    let sum: f64 = rho
        .iter()
        .map(|r| {
            let x = -2.0 * r * sample_period_s;
            // (1 − r^K) / (1 − r) with r = eˣ, written with expm1 so small ρ t_s keeps its digits.
            (x * k).exp_m1() / x.exp_m1()
        })
        .sum();
    offset_rad.abs() * (sum / k).sqrt()
}

/// The detector's decision for one joint: amplitude `≥` [`LIMIT_CYCLE_MIN_AMPLITUDE_RAD`] and
/// periodicity `≥` [`LIMIT_CYCLE_MIN_PERIODICITY`].
pub fn is_limit_cycle(amplitude_rad: f64, periodicity: f64) -> bool {
    amplitude_rad >= LIMIT_CYCLE_MIN_AMPLITUDE_RAD && periodicity >= LIMIT_CYCLE_MIN_PERIODICITY
}

/// The limit-cycle detector on one signal `x` sampled at `fs` Hz (module docs): returns
/// `(amplitude, periodicity, period_s)`. A window shorter than [`LIMIT_CYCLE_MIN_WINDOW_S`]
/// (or a non-finite sample) is not judged and gives `(NaN, NaN, NaN)`.
pub fn limit_cycle(x: &[f64], fs: f64) -> (f64, f64, f64) {
    let n = x.len();
    if !(fs.is_finite() && fs > 0.0) || (n as f64) < LIMIT_CYCLE_MIN_WINDOW_S * fs || n < 4 * LIMIT_CYCLE_SEGMENTS || x.iter().any(|v| !v.is_finite()) {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let lp = lowpass_zero_phase(x, LIMIT_CYCLE_HIGHPASS_HZ, fs);
    let hp: Vec<f64> = x.iter().zip(&lp).map(|(a, b)| a - b).collect();
    let seg = n / LIMIT_CYCLE_SEGMENTS;
    let amplitude = (0..LIMIT_CYCLE_SEGMENTS)
        .map(|s| {
            let w = &hp[s * seg..if s + 1 == LIMIT_CYCLE_SEGMENTS { n } else { (s + 1) * seg }];
            (2.0 * w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64).sqrt()
        })
        .fold(f64::INFINITY, f64::min);
    let max_lag = ((fs / LIMIT_CYCLE_MIN_FREQUENCY_HZ).round() as usize).min(n / 2);
    let r: Vec<f64> = (0..=max_lag)
        .map(|lag| {
            let (a, b) = (&hp[..n - lag], &hp[lag..]);
            let num: f64 = a.iter().zip(b).map(|(u, v)| u * v).sum();
            let den = (a.iter().map(|u| u * u).sum::<f64>() * b.iter().map(|v| v * v).sum::<f64>()).sqrt();
            if den > 0.0 { num / den } else { 0.0 }
        })
        .collect();
    // Lags after the lag-0 lobe (r first below 0); the periodicity is the largest r there and
    // the period the first local maximum within 10 % of it (multiples of the period tie).
    let Some(first) = r.iter().position(|&v| v < 0.0) else { return (amplitude, 0.0, f64::NAN) };
    let best = r[first..].iter().copied().fold(0.0, f64::max);
    let best_lag = (first..=max_lag).find(|&l| r[l] > 0.0 && r[l] >= 0.9 * best && r[l] >= r[l - 1] && r.get(l + 1).is_none_or(|&nx| r[l] >= nx));
    (amplitude, best, best_lag.map_or(f64::NAN, |l| l as f64 / fs))
}

fn sample_rate(t: &[f64]) -> f64 {
    if t.len() < 2 { f64::NAN } else { (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]) }
}

/// [`limit_cycle`] on each joint of `e` (sampled at times `t`): `(amplitudes, periodicities, periods)`.
pub fn limit_cycle_per_joint<const D: usize>(t: &[f64], e: &[SVector<f64, D>]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let fs = sample_rate(t);
    let mut out = (Vec::with_capacity(D), Vec::with_capacity(D), Vec::with_capacity(D));
    for i in 0..D {
        let x: Vec<f64> = e.iter().map(|v| v[i]).collect();
        let (a, p, l) = if t.len() == e.len() { limit_cycle(&x, fs) } else { (f64::NAN, f64::NAN, f64::NAN) };
        out.0.push(a);
        out.1.push(p);
        out.2.push(l);
    }
    out
}

/// Share of samples with `∃i: |τ_k,i| ≥ (1 − `[`SATURATION_REL_TOL`]`) τ_max,i` (NaN for an
/// empty slice; an infinite limit never saturates).
pub fn saturation_fraction<const D: usize>(tau: &[SVector<f64, D>], tau_max: &[f64; D]) -> f64 {
    if tau.is_empty() {
        return f64::NAN;
    }
    let sat = tau.iter().filter(|v| v.iter().zip(tau_max).any(|(x, m)| m.is_finite() && x.abs() >= (1.0 - SATURATION_REL_TOL) * m)).count();
    sat as f64 / tau.len() as f64
}

/// Per joint `i`: share of samples with `|τ_k,i| ≥ (1 − `[`SATURATION_REL_TOL`]`) τ_max,i` (NaN for an empty slice).
pub fn saturation_fraction_per_joint<const D: usize>(tau: &[SVector<f64, D>], tau_max: &[f64; D]) -> Vec<f64> {
    (0..D)
        .map(|i| {
            let m = tau_max[i];
            if tau.is_empty() {
                f64::NAN
            } else {
                tau.iter().filter(|v| m.is_finite() && v[i].abs() >= (1.0 - SATURATION_REL_TOL) * m).count() as f64 / tau.len() as f64
            }
        })
        .collect()
}

/// Share of samples where the reaching factor `Q` differs from 1 on some joint
/// (`|Q_k,i − 1| > 10⁻¹²`); NaN for an empty slice.
pub fn reaching_active_fraction<const D: usize>(q: &[SVector<f64, D>]) -> f64 {
    if q.is_empty() {
        return f64::NAN;
    }
    q.iter().filter(|v| v.iter().any(|x| x.is_nan() || (x - 1.0).abs() > 1e-12)).count() as f64 / q.len() as f64
}

/// `t_k* − t_0` for the first `k*` after which `max_i |e_j,i| ≤ band` for all `j ≥ k*`
/// (0 if always inside; NaN if the last sample is outside or the slice is empty).
pub fn settling_time<const D: usize>(t: &[f64], e: &[SVector<f64, D>], band: f64) -> f64 {
    if e.is_empty() || t.len() != e.len() {
        return f64::NAN;
    }
    match e.iter().rposition(|v| v.iter().any(|x| x.is_nan()) || v.amax() > band) {
        None => 0.0,
        Some(k) if k + 1 == e.len() => f64::NAN,
        Some(k) => t[k + 1] - t[0],
    }
}

/// Per joint `i`: RMS of `τ_i − LP(τ_i)` with the [`CHATTER_CUTOFF_HZ`] zero-phase low-pass,
/// N·m (NaN for fewer than 2 samples).
pub fn chattering_per_joint<const D: usize>(t: &[f64], tau: &[SVector<f64, D>]) -> Vec<f64> {
    if tau.len() < 2 || t.len() != tau.len() {
        return vec![f64::NAN; D];
    }
    let fs = sample_rate(t);
    (0..D)
        .map(|i| {
            let x: Vec<f64> = tau.iter().map(|v| v[i]).collect();
            let lp = lowpass_zero_phase(&x, CHATTER_CUTOFF_HZ, fs);
            (x.iter().zip(&lp).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / x.len() as f64).sqrt()
        })
        .collect()
}

/// Per joint `i`: `Σ_{k≥1} |τ_k,i − τ_k−1,i| / (t_last − t_first)`, N·m/s (NaN for fewer than 2 samples).
pub fn total_variation_rate_per_joint<const D: usize>(t: &[f64], tau: &[SVector<f64, D>]) -> Vec<f64> {
    if tau.len() < 2 || t.len() != tau.len() {
        return vec![f64::NAN; D];
    }
    let dt = t[t.len() - 1] - t[0];
    (0..D).map(|i| tau.windows(2).map(|w| (w[1][i] - w[0][i]).abs()).sum::<f64>() / dt).collect()
}

/// `sqrt( (1/K) Σ_k ‖v_k‖² )` (NaN for an empty slice).
pub fn rms_norm<const D: usize>(v: &[SVector<f64, D>]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    (v.iter().map(|x| x.norm_squared()).sum::<f64>() / v.len() as f64).sqrt()
}

/// `max_{k,i} |v_k,i|` (NaN for an empty slice).
pub fn max_abs<const D: usize>(v: &[SVector<f64, D>]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.iter().map(|x| x.amax()).fold(0.0, f64::max)
}

/// `Σ_{k≥1} Σ_i |τ_k,i − τ_k−1,i| / (t_last − t_first)`, N·m/s (NaN for fewer than 2 samples).
pub fn total_variation_rate<const D: usize>(t: &[f64], tau: &[SVector<f64, D>]) -> f64 {
    if tau.len() < 2 || t.len() != tau.len() {
        return f64::NAN;
    }
    let tv: f64 = tau.windows(2).map(|w| (w[1] - w[0]).abs().sum()).sum();
    tv / (t[t.len() - 1] - t[0])
}

/// Second-order Butterworth low-pass coefficients `(b0, b1, b2, a1, a2)` for cutoff `fc` and
/// sample rate `fs` (Hz), bilinear transform with prewarping;
/// `y_k = b0 x_k + b1 x_k−1 + b2 x_k−2 − a1 y_k−1 − a2 y_k−2`.
pub fn butterworth2(fc: f64, fs: f64) -> [f64; 5] {
    let k = (core::f64::consts::PI * fc / fs).tan();
    let s2 = core::f64::consts::SQRT_2;
    let norm = 1.0 / (1.0 + s2 * k + k * k);
    let b0 = k * k * norm;
    [b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - s2 * k + k * k) * norm]
}

fn biquad_pass(c: &[f64; 5], x: &mut [f64]) {
    let [b0, b1, b2, a1, a2] = *c;
    let Some(&x0) = x.first() else { return };
    // Steady state for a constant input x0 (unit DC gain): every delayed sample equals x0.
    let (mut x1, mut x2, mut y1, mut y2) = (x0, x0, x0, x0);
    for v in x.iter_mut() {
        let xin = *v;
        let y = b0 * xin + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
        x2 = x1;
        x1 = xin;
        y2 = y1;
        y1 = y;
        *v = y;
    }
}

/// Zero-phase low-pass of one signal sampled at `fs` Hz with cutoff `fc` Hz: the
/// [`butterworth2`] section forward, then backward, over the signal extended at both ends
/// by its odd reflection (`2 x₀ − x_j`, as `scipy.signal.filtfilt`'s default, over
/// `3 ⌈fs/fc⌉` samples or the signal's length − 1), each pass starting in steady state.
pub fn lowpass_zero_phase(x: &[f64], fc: f64, fs: f64) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let c = butterworth2(fc, fs);
    let pad = ((3.0 * (fs / fc).ceil()) as usize).min(n - 1);
    let mut y = Vec::with_capacity(n + 2 * pad);
    y.extend((1..=pad).rev().map(|j| 2.0 * x[0] - x[j]));
    y.extend_from_slice(x);
    y.extend((1..=pad).map(|j| 2.0 * x[n - 1] - x[n - 1 - j]));
    biquad_pass(&c, &mut y);
    y.reverse();
    biquad_pass(&c, &mut y);
    y.reverse();
    y[pad..pad + n].to_vec()
}

/// Chattering index `sqrt(Σ_k ‖τ_k − LP(τ)_k‖²) / sqrt(Σ_k ‖τ_k‖²)` with the fixed
/// [`CHATTER_CUTOFF_HZ`] zero-phase low-pass (module docs). `0` for an all-zero torque, NaN for
/// fewer than 2 samples.
pub fn chattering_index<const D: usize>(t: &[f64], tau: &[SVector<f64, D>]) -> f64 {
    if tau.len() < 2 || t.len() != tau.len() {
        return f64::NAN;
    }
    let fs = (tau.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
    let mut hf = 0.0;
    let mut total = 0.0;
    for i in 0..D {
        let x: Vec<f64> = tau.iter().map(|v| v[i]).collect();
        let lp = lowpass_zero_phase(&x, CHATTER_CUTOFF_HZ, fs);
        hf += x.iter().zip(&lp).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
        total += x.iter().map(|a| a * a).sum::<f64>();
    }
    if total == 0.0 { 0.0 } else { (hf / total).sqrt() }
}
