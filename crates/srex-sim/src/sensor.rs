//! Joint sensors: encoder quantisation, velocity estimation, velocity noise and an optional
//! one-sample delay (DESIGN.md §7). Seeded and deterministic.

use crate::error::{ConfigError, in_range};
use mstfl_core::Measurement;
use nalgebra::SVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Where the measured velocity comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocitySource {
    /// Backward difference of the *quantised* position over the sample period,
    /// `q̇_m,k = (q_m,k − q_m,k−1) / t_s` (what a drive computes from its encoder). On the first
    /// call after [`Sensor::reset`] there is no previous sample and the true velocity is used.
    BackwardDifference,
    /// The true joint velocity (an ideal tachometer); combine with
    /// [`SensorConfig::velocity_noise_std`] for a noisy one.
    True,
}

/// Sensor parameters. All defaults are those of [`SensorConfig::default`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorConfig {
    /// Encoder counts per joint revolution (after the gearbox), `> 0`; `0` disables
    /// quantisation. Quantisation step `Δ = 2π / counts_per_rev`, `q_m = Δ · round(q / Δ)`.
    /// Default `2¹⁷ · 100 = 13 107 200`: a motor-side 17-bit encoder behind a 100:1 harmonic
    /// drive, `Δ = 4.8·10⁻⁷` rad.
    pub counts_per_rev: u64,
    /// Velocity source. Default [`VelocitySource::BackwardDifference`].
    pub velocity: VelocitySource,
    /// Standard deviation of white Gaussian noise added to the measured velocity, rad/s.
    /// Default `0`.
    pub velocity_noise_std: f64,
    /// If true, [`Sensor::measure`] returns the previous sample's measurement (the first call
    /// returns the current one). Default `false`.
    pub one_sample_delay: bool,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            counts_per_rev: (1u64 << 17) * 100,
            velocity: VelocitySource::BackwardDifference,
            velocity_noise_std: 0.0,
            one_sample_delay: false,
        }
    }
}

impl SensorConfig {
    /// A perfect sensor: no quantisation, true velocity, no noise, no delay.
    pub fn ideal() -> Self {
        Self { counts_per_rev: 0, velocity: VelocitySource::True, ..Self::default() }
    }

    /// Largest accepted `counts_per_rev` (10¹², a step of 6·10⁻¹² rad).
    pub const MAX_COUNTS_PER_REV: u64 = 1_000_000_000_000;

    /// Checks every field: `counts_per_rev <=` [`Self::MAX_COUNTS_PER_REV`],
    /// `velocity_noise_std` in `[0, 100]` rad/s.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.counts_per_rev > Self::MAX_COUNTS_PER_REV {
            return Err(ConfigError::new("counts_per_rev", format!("must be at most {} (got {})", Self::MAX_COUNTS_PER_REV, self.counts_per_rev)));
        }
        in_range("velocity_noise_std", self.velocity_noise_std, 0.0, 100.0)
    }

    /// Quantisation step `Δ = 2π / counts_per_rev` in rad (`0` when quantisation is off).
    pub fn resolution_rad(&self) -> f64 {
        if self.counts_per_rev == 0 { 0.0 } else { core::f64::consts::TAU / self.counts_per_rev as f64 }
    }
}

/// A stateful sensor for `N` joints; call [`Sensor::measure`] once per control sample.
#[derive(Clone, Debug)]
pub struct Sensor<const N: usize> {
    cfg: SensorConfig,
    sample_period_s: f64,
    seed: u64,
    rng: ChaCha8Rng,
    prev_q: Option<SVector<f64, N>>,
    delayed: Option<(SVector<f64, N>, SVector<f64, N>)>,
}

impl<const N: usize> Sensor<N> {
    /// A sensor in its reset state, sampled every `sample_period_s` (s, the backward
    /// difference's `t_s`; `> 0`), its noise drawn from `seed` (ChaCha8).
    pub fn new(cfg: SensorConfig, sample_period_s: f64, seed: u64) -> Self {
        Self { cfg, sample_period_s, seed, rng: ChaCha8Rng::seed_from_u64(seed), prev_q: None, delayed: None }
    }

    /// The sample period `t_s`, s.
    pub fn sample_period_s(&self) -> f64 {
        self.sample_period_s
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.cfg
    }

    /// Forget the history and reseed the noise.
    pub fn reset(&mut self) {
        *self = Self::new(self.cfg, self.sample_period_s, self.seed);
    }

    /// Quantise a joint position vector (rad).
    pub fn quantise(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let d = self.cfg.resolution_rad();
        if d == 0.0 { *q } else { q.map(|x| (x / d).round() * d) }
    }

    /// Measure the true state `(q, q̇)`; returns the core's [`Measurement`] `(q_m, q̇_m)` in
    /// rad and rad/s (what the controller steps on).
    pub fn measure(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Measurement<f64, N> {
        let (q, qd) = self.measure_pair(q, qd, self.sample_period_s);
        Measurement { q, qd }
    }

    /// [`Sensor::measure`] for a sample taken `interval_s` (s, `> 0`) after the previous one:
    /// the backward difference divides by the measured interval instead of `t_s` (a sensor
    /// that timestamps its samples; the closed loop's measured clock, `srex_sim::faults`).
    pub fn measure_after(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>, interval_s: f64) -> Measurement<f64, N> {
        let (q, qd) = self.measure_pair(q, qd, interval_s);
        Measurement { q, qd }
    }

    fn measure_pair(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>, interval_s: f64) -> (SVector<f64, N>, SVector<f64, N>) {
        let qm = self.quantise(q);
        let mut vm = match (self.cfg.velocity, self.prev_q) {
            (VelocitySource::BackwardDifference, Some(prev)) => (qm - prev) / interval_s,
            _ => *qd,
        };
        self.prev_q = Some(qm);
        if self.cfg.velocity_noise_std > 0.0 {
            for i in 0..N {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                vm[i] += self.cfg.velocity_noise_std * n;
            }
        }
        if self.cfg.one_sample_delay {
            let out = self.delayed.unwrap_or((qm, vm));
            self.delayed = Some((qm, vm));
            out
        } else {
            (qm, vm)
        }
    }
}
