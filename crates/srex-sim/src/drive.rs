//! The drive train as built: current loop and amplifier, brushless motor with torque ripple
//! and cogging, harmonic drive with piecewise torsional stiffness, lost motion, structural
//! damping and Stribeck friction with true stiction, and the motor-side encoder.
//!
//! Every value of [`DriveConfig::srex`] comes from `docs/srex-as-built.md` (the parameter
//! sheet, fixed before any controller comparison); its section is named on each field. The
//! drive is a **two-mass joint**: the motor side (rotor + wave generator, reflected to the
//! joint: the armature `J = (J_m + J_wg) N²`) and the link side (the rigid-body plant) joined
//! by the gear's torsional spring. All quantities are **joint-referred** (motor angle
//! `θ = θ_motor / N`, rad; torques at the output, N·m) unless a name says `motor`.
//!
//! One physics substep of `h` seconds, joint `i` (state `θ, ω, i_a, y` = motor angle and
//! speed, armature current, play-operator output), link state `q, q̇` from the plant:
//!
//! ```text
//! current loop     i_ref = clamp(τ_cmd / (k_t,nom N), ±I_peak)
//!                  i_a  ← i_a + (i_ref − i_a)(1 − e^{−h/τ_i})          (closed PI loop as a lag, sheet §2.2)
//!                  i_a  ← clamp(i_a, (−V_max − k_e N ω)/R, (V_max − k_e N ω)/R)   (voltage / back-EMF, §2.3)
//! motor torque     τ_m  = k_t N i_a (1 + r sin(n_p N θ + φ_r)) + N c_g sin(n_p N θ + φ_c)   (§2.4)
//! hysteresis       y    ← clamp(y, δ − w/2, δ + w/2),  δ = θ − q           (play operator, §3.3)
//!                  φ    = δ + (δ − y) ∈ [δ − w/2, δ + w/2]                  (torsion with the stop operator δ − y)
//! spring           τ_s  = K(φ) + c (ω − q̇)                                 (§3.2, piecewise K1/K2/K3)
//! motor side       ω_free = (ω + h (τ_m − τ_s)/J) / (1 + h b / J)           (viscous implicit)
//!                  F = F_c + (F_s − F_c) exp(−(ω/v_s)²)                     (Stribeck level, §3.4)
//!                  ω ← 0 if |ω_free| ≤ h F / J, else ω_free − sign(ω_free) h F / J
//!                  θ ← θ + h ω
//! link side        receives τ_s (the plant integrates it)
//! ```
//!
//! The hysteresis is the catalogue's: unloading to zero torque leaves a torsion of `+w/2`
//! after a positive load and `−w/2` after a negative one, so the torque–torsion loop has
//! width `w` at zero torque and is run clockwise (loading on `K(δ + w/2)`, unloading on
//! `K(δ − w/2)`, slope `2K` across the band at a reversal): it **dissipates** energy, as
//! the flexspline's hysteresis loss does. (The play output alone, `K(y)`, would run the
//! loop anticlockwise and pump energy into the joint.)
//!
//! The friction step is an implicit (velocity-level) Coulomb law: when the net torque on the
//! motor side is below the breakaway level the motor **sticks** exactly (ω = 0), which the
//! smoothed `tanh` friction of the ideal plant cannot do; it is unconditionally stable, so
//! the sheet's smoothing velocity ε is not needed. The spring couples the two sides
//! explicitly (evaluated at the start of the substep); with the sheet's values the fastest
//! mode is the wrist's link side (`√(K1/J_link)` ≈ 2·10³ rad/s), `ω h ≈ 0.1` at the
//! 50 µs substep of the `srex` profile.

use crate::error::{ConfigError, each_in_range, in_range, positive_upto};
use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Harmonic-drive torsional stiffness, piecewise linear in the transmitted torque (Harmonic
/// Drive's "calculation of the torsion angle"; sheet §3.2):
///
/// ```text
/// φ(T) = T/K1                                   |T| ≤ T1
///      = T1/K1 + (T − T1)/K2                    T1 < |T| ≤ T2
///      = T1/K1 + (T2 − T1)/K2 + (T − T2)/K3     |T| > T2        (sign of T)
/// ```
///
/// [`Stiffness::torque`] is its inverse, the spring torque of a torsion `φ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stiffness<const N: usize> {
    /// `K1`, N·m/rad.
    pub k1: SVector<f64, N>,
    /// `K2`, N·m/rad.
    pub k2: SVector<f64, N>,
    /// `K3`, N·m/rad.
    pub k3: SVector<f64, N>,
    /// First breakpoint `T1`, N·m.
    pub t1: SVector<f64, N>,
    /// Second breakpoint `T2 ≥ T1`, N·m.
    pub t2: SVector<f64, N>,
}

impl<const N: usize> Stiffness<N> {
    /// Spring torque of joint `i` at torsion `phi` (rad), N·m.
    pub fn torque(&self, i: usize, phi: f64) -> f64 {
        let (k1, k2, k3, t1, t2) = (self.k1[i], self.k2[i], self.k3[i], self.t1[i], self.t2[i]);
        let a = phi.abs();
        let p1 = t1 / k1;
        let p2 = p1 + (t2 - t1) / k2;
        let t = if a <= p1 {
            k1 * a
        } else if a <= p2 {
            t1 + k2 * (a - p1)
        } else {
            t2 + k3 * (a - p2)
        };
        t.copysign(phi)
    }

    /// Torsion of joint `i` under a torque `t` (N·m), rad (the catalogue's `φ(T)`).
    pub fn torsion(&self, i: usize, t: f64) -> f64 {
        let (k1, k2, k3, t1, t2) = (self.k1[i], self.k2[i], self.k3[i], self.t1[i], self.t2[i]);
        let a = t.abs();
        let phi = if a <= t1 {
            a / k1
        } else if a <= t2 {
            t1 / k1 + (a - t1) / k2
        } else {
            t1 / k1 + (t2 - t1) / k2 + (a - t2) / k3
        };
        phi.copysign(t)
    }

    fn validate(&self) -> Result<(), ConfigError> {
        for (name, v) in [("k1", &self.k1), ("k2", &self.k2), ("k3", &self.k3)] {
            for (i, &x) in v.iter().enumerate() {
                positive_upto(&format!("{name}[{i}]"), x, 1e9)?;
            }
        }
        each_in_range("t1", &self.t1, 0.0, 1e5)?;
        for i in 0..N {
            in_range(&format!("t2[{i}]"), self.t2[i], self.t1[i], 1e5)?;
        }
        Ok(())
    }
}

/// Stribeck friction with stiction on the motor side, referred to the joint (sheet §3.4):
/// level `F(ω) = F_c + (F_s − F_c) exp(−(ω/v_s)²)` opposing motion, plus viscous `b ω`,
/// applied implicitly (see the module docs), so the joint sticks below `F_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StribeckFriction<const N: usize> {
    /// Breakaway (static) level `F_s`, N·m.
    pub breakaway: SVector<f64, N>,
    /// Coulomb (kinetic) level `F_c ≤ F_s`, N·m.
    pub coulomb: SVector<f64, N>,
    /// Stribeck velocity `v_s`, rad/s (joint side).
    pub stribeck_velocity: f64,
    /// Viscous coefficient `b`, N·m·s/rad.
    pub viscous: SVector<f64, N>,
}

impl<const N: usize> StribeckFriction<N> {
    /// The level `F(ω)` of joint `i`, N·m.
    pub fn level(&self, i: usize, omega: f64) -> f64 {
        let x = omega / self.stribeck_velocity;
        self.coulomb[i] + (self.breakaway[i] - self.coulomb[i]) * (-x * x).exp()
    }

    fn validate(&self) -> Result<(), ConfigError> {
        each_in_range("breakaway", &self.breakaway, 0.0, 1e3)?;
        for i in 0..N {
            in_range(&format!("coulomb[{i}]"), self.coulomb[i], 0.0, self.breakaway[i])?;
        }
        positive_upto("stribeck_velocity", self.stribeck_velocity, 10.0)?;
        each_in_range("viscous", &self.viscous, 0.0, 1e3)
    }
}

/// Parameters of the drive train of every joint. Build with [`DriveConfig::srex`]; the
/// motor-side inertia is the true model's armature (one owner: [`srex_model::SrexParams::armature`],
/// with its parameter error), the link-side plant then has none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveConfig<const N: usize> {
    /// Gear ratio `N` (motor turns per joint turn). Sheet §3.1: 100.
    pub gear_ratio: SVector<f64, N>,
    /// Nominal torque constant `k_t,nom`, N·m/A (motor side; what the controller's
    /// torque→current conversion assumes). Sheet §2.1: 0.0404 (joints 1–4), 0.0516 (5–7).
    pub torque_constant: SVector<f64, N>,
    /// Unit-to-unit torque-constant error: the true `k_t = k_t,nom (1 + u e)`, `u ~ U(−1, 1)`
    /// per joint from the drive seed. Sheet §2.1: 0.05 [NOT SOURCED, range 0.03–0.10].
    pub torque_constant_error: f64,
    /// Back-EMF constant `k_e`, V·s/rad (motor side). Sheet §2.1: = `k_t` in SI.
    pub back_emf_constant: SVector<f64, N>,
    /// Terminal resistance `R`, Ω. Sheet §2.1: 0.573 (1–4), 4.83 (5–7).
    pub resistance_ohm: SVector<f64, N>,
    /// Time constant of the closed current loop (FPGA PI at 50 µs as a first-order lag), s.
    /// Sheet §2.2: 0.2 ms (`1/ω_c`, ω_c = 5000 rad/s).
    pub current_lag_s: f64,
    /// Amplifier peak current `I_peak`, A. Sheet §2.3: 15 A (ESCON 50/5).
    pub current_peak_a: SVector<f64, N>,
    /// Largest output voltage `V_max`, V. Sheet §2.3: 0.98 · 24 V = 23.5 V.
    pub voltage_max_v: f64,
    /// Commutation torque ripple `r` (fraction of the motor torque). Sheet §2.4: 0.05.
    pub ripple: f64,
    /// Ripple and cogging cycles per motor revolution `n_p`. Sheet §2.4: 48 (6 × 8 pole pairs).
    pub ripple_per_motor_rev: f64,
    /// Cogging amplitude `c_g` at the motor shaft, N·m. Sheet §2.4: 2.0·10⁻³ (1–4),
    /// 0.83·10⁻³ (5–7) [NOT SOURCED, 0.5–3 % of nominal].
    pub cogging_motor_nm: SVector<f64, N>,
    /// Torsional stiffness of the gear. Sheet §3.2 (CSF-17-100, CSF-14-100).
    pub stiffness: Stiffness<N>,
    /// Total width `w` of the hysteresis (lost-motion) band at zero torque, rad. Sheet §3.3:
    /// 2.9·10⁻⁴ (1 arcmin) [NOT SOURCED].
    pub lost_motion_rad: f64,
    /// Structural damping ratio `ζ` of the gear's torsional mode; `c = 2 ζ √(K1 J_r)` with
    /// `J_r = J J_link / (J + J_link)` (motor side and the link-side diagonal inertia at the
    /// start pose). Sheet §3.6: 0.05 [NOT SOURCED, range 0.02–0.1].
    pub damping_ratio: f64,
    /// Gear and motor friction, joint-referred, on the motor side. Sheet §3.4.
    pub friction: StribeckFriction<N>,
    /// Whether the encoder is on the motor shaft (sheet §4: yes; the controller then sees
    /// `θ` and its backward difference) or on the link (`false`: it sees `q`).
    pub encoder_on_motor: bool,
}

impl DriveConfig<7> {
    /// The SREx as built (sheet §7): joints 1–4 maxon EC 45 flat 70 W + HD CSF-17-100,
    /// joints 5–7 EC 45 flat 30 W + CSF-14-100, ESCON 50/5-class amplifier at 24 V.
    pub fn srex() -> Self {
        let ab = |a: f64, b: f64| SVector::<f64, 7>::from([a, a, a, a, b, b, b]);
        Self {
            gear_ratio: SVector::repeat(100.0),
            torque_constant: ab(0.0404, 0.0516),
            torque_constant_error: 0.05,
            back_emf_constant: ab(0.0405, 0.0516),
            resistance_ohm: ab(0.573, 4.83),
            current_lag_s: 0.2e-3,
            current_peak_a: SVector::repeat(15.0),
            voltage_max_v: 23.5,
            ripple: 0.05,
            ripple_per_motor_rev: 48.0,
            cogging_motor_nm: ab(2.0e-3, 0.83e-3),
            stiffness: Stiffness { k1: ab(1.0e4, 0.47e4), k2: ab(1.4e4, 0.61e4), k3: ab(1.6e4, 0.71e4), t1: ab(3.9, 2.0), t2: ab(12.0, 6.9) },
            lost_motion_rad: 2.9e-4,
            damping_ratio: 0.05,
            friction: StribeckFriction { breakaway: ab(3.3, 1.8), coulomb: ab(2.3, 1.26), stribeck_velocity: 0.01, viscous: ab(1.0, 0.4) },
            encoder_on_motor: true,
        }
    }

    /// The armature `(J_m + J_wg) N²` of the sheet (§3.5), kg·m²: 0.260 (joints 1–4), 0.126 (5–7).
    pub fn srex_armature() -> [f64; 7] {
        [0.260, 0.260, 0.260, 0.260, 0.126, 0.126, 0.126]
    }
}

impl<const N: usize> DriveConfig<N> {
    /// Checks every field (finite, positive where a division needs it, in a physical range);
    /// errors name the field (`stiffness.k1[3]`, `friction.coulomb[5]`, …).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for i in 0..N {
            positive_upto(&format!("gear_ratio[{i}]"), self.gear_ratio[i], 1e4)?;
            positive_upto(&format!("torque_constant[{i}]"), self.torque_constant[i], 100.0)?;
            in_range(&format!("back_emf_constant[{i}]"), self.back_emf_constant[i], 0.0, 100.0)?;
            positive_upto(&format!("resistance_ohm[{i}]"), self.resistance_ohm[i], 1e4)?;
            positive_upto(&format!("current_peak_a[{i}]"), self.current_peak_a[i], 1e4)?;
        }
        in_range("torque_constant_error", self.torque_constant_error, 0.0, 0.5)?;
        in_range("current_lag_s", self.current_lag_s, 0.0, 0.1)?;
        positive_upto("voltage_max_v", self.voltage_max_v, 1e4)?;
        in_range("ripple", self.ripple, 0.0, 0.5)?;
        in_range("ripple_per_motor_rev", self.ripple_per_motor_rev, 0.0, 1e4)?;
        each_in_range("cogging_motor_nm", &self.cogging_motor_nm, 0.0, 100.0)?;
        self.stiffness.validate().map_err(|e| e.within("stiffness"))?;
        in_range("lost_motion_rad", self.lost_motion_rad, 0.0, 0.1)?;
        in_range("damping_ratio", self.damping_ratio, 0.0, 2.0)?;
        self.friction.validate().map_err(|e| e.within("friction"))
    }
}

/// What the drive applied at its last substep (joint-referred, for logging and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveSignals<const N: usize> {
    /// Armature current `i_a`, A.
    pub current_a: SVector<f64, N>,
    /// Motor torque at the output `τ_m`, N·m.
    pub motor_torque: SVector<f64, N>,
    /// Spring torque transmitted to the link `τ_s`, N·m.
    pub spring_torque: SVector<f64, N>,
}

/// The drive state of `N` joints (see the module docs for the equations).
#[derive(Clone, Debug)]
pub struct Drive<const N: usize> {
    cfg: DriveConfig<N>,
    /// Motor-side inertia `J` per joint (joint-referred), kg·m².
    inertia: SVector<f64, N>,
    /// True torque constant per joint.
    kt: SVector<f64, N>,
    phase_ripple: SVector<f64, N>,
    phase_cogging: SVector<f64, N>,
    /// Structural damping `c` per joint, N·m·s/rad.
    damping: SVector<f64, N>,
    theta: SVector<f64, N>,
    omega: SVector<f64, N>,
    current: SVector<f64, N>,
    play: SVector<f64, N>,
    signals: DriveSignals<N>,
}

impl<const N: usize> Drive<N> {
    /// A drive with motor-side inertia `inertia` (kg·m², `> 0`, the true armature), the
    /// link-side diagonal inertia `link_inertia` (kg·m², for the damping coefficient only),
    /// its random parts (torque-constant error, ripple and cogging phases) drawn from `seed`
    /// (ChaCha8: per joint `u_kt`, `φ_r`, `φ_c`).
    pub fn new(cfg: DriveConfig<N>, inertia: SVector<f64, N>, link_inertia: SVector<f64, N>, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut kt = cfg.torque_constant;
        let mut pr = SVector::zeros();
        let mut pc = SVector::zeros();
        for i in 0..N {
            kt[i] *= 1.0 + cfg.torque_constant_error * rng.random_range(-1.0..=1.0);
            pr[i] = rng.random_range(0.0..core::f64::consts::TAU);
            pc[i] = rng.random_range(0.0..core::f64::consts::TAU);
        }
        let damping = SVector::from_fn(|i, _| {
            let (j, jl) = (inertia[i], link_inertia[i].max(0.0));
            let jr = if jl > 0.0 { j * jl / (j + jl) } else { j };
            2.0 * cfg.damping_ratio * (cfg.stiffness.k1[i] * jr).sqrt()
        });
        let z = SVector::zeros();
        Self { cfg, inertia, kt, phase_ripple: pr, phase_cogging: pc, damping, theta: z, omega: z, current: z, play: z, signals: DriveSignals { current_a: z, motor_torque: z, spring_torque: z } }
    }

    /// The configuration.
    pub fn config(&self) -> &DriveConfig<N> {
        &self.cfg
    }

    /// The true torque constants drawn for this drive, N·m/A.
    pub fn torque_constants(&self) -> &SVector<f64, N> {
        &self.kt
    }

    /// The structural damping coefficients `c`, N·m·s/rad.
    pub fn damping(&self) -> &SVector<f64, N> {
        &self.damping
    }

    /// Motor side at `theta` (joint-referred, rad), at rest, spring unloaded, no current.
    pub fn reset(&mut self, theta: &SVector<f64, N>) {
        self.theta = *theta;
        self.omega = SVector::zeros();
        self.current = SVector::zeros();
        self.play = SVector::zeros();
        let z = SVector::zeros();
        self.signals = DriveSignals { current_a: z, motor_torque: z, spring_torque: z };
    }

    /// Motor-side state `(θ, ω)`, joint-referred (rad, rad/s).
    pub fn motor_state(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        (self.theta, self.omega)
    }

    /// Signals of the last substep.
    pub fn signals(&self) -> &DriveSignals<N> {
        &self.signals
    }

    /// The spring torque `τ_s` on the link at the current state and link state `(q, q̇)`,
    /// updating the lost-motion state; call once per substep, then [`Drive::advance`].
    pub fn spring_torque(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let half = 0.5 * self.cfg.lost_motion_rad;
        let tau = SVector::from_fn(|i, _| {
            let delta = self.theta[i] - q[i];
            self.play[i] = self.play[i].max(delta - half).min(delta + half);
            self.cfg.stiffness.torque(i, 2.0 * delta - self.play[i]) + self.damping[i] * (self.omega[i] - qd[i])
        });
        self.signals.spring_torque = tau;
        tau
    }

    /// Advance the current loop and the motor side by `h` seconds under the commanded joint
    /// torque `tau_cmd` (N·m; a non-finite command is treated as 0), against the spring torque
    /// `tau_s` of [`Drive::spring_torque`].
    pub fn advance(&mut self, tau_cmd: &SVector<f64, N>, tau_s: &SVector<f64, N>, h: f64) {
        let lag = if self.cfg.current_lag_s > 0.0 { 1.0 - (-h / self.cfg.current_lag_s).exp() } else { 1.0 };
        for i in 0..N {
            let n = self.cfg.gear_ratio[i];
            let cmd = if tau_cmd[i].is_finite() { tau_cmd[i] } else { 0.0 };
            let peak = self.cfg.current_peak_a[i];
            let i_ref = (cmd / (self.cfg.torque_constant[i] * n)).max(-peak).min(peak);
            let mut ia = self.current[i] + (i_ref - self.current[i]) * lag;
            let emf = self.cfg.back_emf_constant[i] * n * self.omega[i];
            let r = self.cfg.resistance_ohm[i];
            ia = ia.max((-self.cfg.voltage_max_v - emf) / r).min((self.cfg.voltage_max_v - emf) / r);
            self.current[i] = ia;
            let angle = self.cfg.ripple_per_motor_rev * n * self.theta[i];
            let tau_m = self.kt[i] * n * ia * (1.0 + self.cfg.ripple * (angle + self.phase_ripple[i]).sin()) + n * self.cfg.cogging_motor_nm[i] * (angle + self.phase_cogging[i]).sin();
            self.signals.motor_torque[i] = tau_m;
            let j = self.inertia[i];
            let f = &self.cfg.friction;
            let w_free = (self.omega[i] + h * (tau_m - tau_s[i]) / j) / (1.0 + h * f.viscous[i] / j);
            let stop = h * f.level(i, self.omega[i]) / j;
            self.omega[i] = if w_free.abs() <= stop { 0.0 } else { w_free - stop.copysign(w_free) };
            self.theta[i] += h * self.omega[i];
        }
        self.signals.current_a = self.current;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_inverts_the_catalogue_torsion_curve() {
        let s = DriveConfig::srex().stiffness;
        for i in [0, 6] {
            for t in [-20.0, -12.5, -5.0, -1.0, 0.0, 0.5, 3.9, 4.0, 11.0, 12.0, 30.0] {
                let phi = s.torsion(i, t);
                assert!((s.torque(i, phi) - t).abs() <= 1e-12 * (1.0 + t.abs()), "joint {i} T = {t}");
            }
        }
        // The sheet's example: 10 N·m on a CSF-17-100 twists 0.39 + 0.44 = 0.83 mrad.
        assert!((s.torsion(0, 10.0) - (3.9 / 1.0e4 + 6.1 / 1.4e4)).abs() < 1e-15);
        assert!((s.torsion(0, 10.0) - 0.83e-3).abs() < 0.01e-3);
    }

    fn lone_drive(cfg: DriveConfig<1>) -> Drive<1> {
        Drive::new(cfg, SVector::from([0.26]), SVector::from([0.0]), 1)
    }

    fn one_joint() -> DriveConfig<1> {
        let s = DriveConfig::srex();
        let v = |x: f64| SVector::<f64, 1>::from([x]);
        DriveConfig {
            gear_ratio: v(100.0),
            torque_constant: v(0.0404),
            torque_constant_error: 0.0,
            back_emf_constant: v(0.0405),
            resistance_ohm: v(0.573),
            current_lag_s: 0.2e-3,
            current_peak_a: v(15.0),
            voltage_max_v: 23.5,
            ripple: 0.0,
            ripple_per_motor_rev: 48.0,
            cogging_motor_nm: v(0.0),
            stiffness: Stiffness { k1: v(1e4), k2: v(1.4e4), k3: v(1.6e4), t1: v(3.9), t2: v(12.0) },
            lost_motion_rad: 0.0,
            damping_ratio: s.damping_ratio,
            friction: StribeckFriction { breakaway: v(3.3), coulomb: v(2.3), stribeck_velocity: 0.01, viscous: v(1.0) },
            encoder_on_motor: true,
        }
    }

    /// Motor side against a locked link: below breakaway it sticks exactly, above it moves.
    #[test]
    fn stiction_holds_below_breakaway_and_breaks_above() {
        let mut d = lone_drive(one_joint());
        d.reset(&SVector::zeros());
        for _ in 0..20_000 {
            // No spring load (a free motor side).
            d.advance(&SVector::from([3.2]), &SVector::zeros(), 50e-6);
        }
        assert_eq!(d.motor_state().1[0], 0.0, "3.2 N·m < F_s = 3.3 N·m must not move");
        let mut d = lone_drive(one_joint());
        d.reset(&SVector::zeros());
        for _ in 0..2_000 {
            d.advance(&SVector::from([3.4]), &SVector::zeros(), 50e-6);
        }
        assert!(d.motor_state().1[0] > 0.0, "3.4 N·m > F_s must break away");
    }

    /// The current loop is a first-order lag of 0.2 ms towards `τ/(k_t N)`, clamped at the peak.
    #[test]
    fn current_loop_is_a_lag_with_peak_clamp() {
        let mut cfg = one_joint();
        cfg.friction.breakaway[0] = 1e3;
        cfg.friction.coulomb[0] = 1e3;
        let mut d = lone_drive(cfg);
        d.reset(&SVector::zeros());
        let h = 10e-6;
        for _ in 0..20 {
            d.advance(&SVector::from([2.0]), &SVector::zeros(), h);
        }
        let target = 2.0 / (0.0404 * 100.0);
        let expect = target * (1.0 - (-(20.0 * h) / 0.2e-3f64).exp());
        assert!((d.signals().current_a[0] - expect).abs() < 1e-12, "{} vs {}", d.signals().current_a[0], expect);
        for _ in 0..1000 {
            d.advance(&SVector::from([1000.0]), &SVector::zeros(), h);
        }
        assert!((d.signals().current_a[0] - 15.0).abs() < 1e-9);
        assert!((d.signals().motor_torque[0] - 15.0 * 0.0404 * 100.0).abs() < 1e-9);
    }

    /// Back-EMF: at motor speed ω the current is limited to `(V − k_e ω)/R`.
    #[test]
    fn back_emf_limits_the_current() {
        let mut cfg = one_joint();
        cfg.resistance_ohm[0] = 4.83;
        cfg.friction = StribeckFriction { breakaway: SVector::from([1e3]), coulomb: SVector::from([1e3]), stribeck_velocity: 0.01, viscous: SVector::zeros() };
        let mut d = lone_drive(cfg);
        d.reset(&SVector::zeros());
        d.omega[0] = 1.0; // joint side 1 rad/s = motor 100 rad/s
        d.advance(&SVector::from([1000.0]), &SVector::zeros(), 1e-3);
        let limit = (23.5 - 0.0405 * 100.0 * 1.0) / 4.83;
        assert!((d.signals().current_a[0] - limit).abs() < 1e-12, "{} vs {limit}", d.signals().current_a[0]);
    }

    /// Hysteresis: the catalogue's loop (width `w` at zero torque, residual torsion `±w/2`
    /// after unloading) and it dissipates: the work done on the spring over a closed torsion
    /// cycle is positive (`∮ τ dδ > 0`, ≈ `2 K w A` for an amplitude `A ≫ w`).
    #[test]
    fn hysteresis_matches_the_catalogue_loop_and_dissipates() {
        let mut cfg = one_joint();
        cfg.lost_motion_rad = 2.9e-4;
        cfg.damping_ratio = 0.0;
        let mut d = lone_drive(cfg);
        d.reset(&SVector::zeros());
        let q = |x: f64| SVector::<f64, 1>::from([x]);
        // δ = θ − q = −q here (θ = 0). A cycle of amplitude 1 mrad (≫ 3w/2, so each
        // reversal crosses the band before the torque reaches zero).
        let mut work = 0.0;
        let mut prev = (0.0, d.spring_torque(&q(0.0), &q(0.0))[0]);
        let n = 4000;
        let a = 1.0e-3;
        for k in 1..=n {
            let delta = a * (core::f64::consts::TAU * k as f64 / n as f64).sin();
            let t = d.spring_torque(&q(-delta), &q(0.0))[0];
            work += 0.5 * (t + prev.1) * (delta - prev.0);
            prev = (delta, t);
        }
        assert!(work > 0.0, "the loop must dissipate, work {work}");
        // Loop width at zero torque: after the cycle, unload from +A to the zero-torque torsion.
        let mut d = lone_drive({
            let mut c = one_joint();
            c.lost_motion_rad = 2.9e-4;
            c.damping_ratio = 0.0;
            c
        });
        d.reset(&SVector::zeros());
        for k in 0..=100 {
            d.spring_torque(&q(-a * k as f64 / 100.0), &q(0.0));
        }
        let mut zero_at = f64::NAN;
        for k in (0..=3000).rev() {
            let delta = a * k as f64 / 3000.0;
            if d.spring_torque(&q(-delta), &q(0.0))[0] <= 0.0 {
                zero_at = delta;
                break;
            }
        }
        assert!((zero_at - 1.45e-4).abs() < 2e-7, "residual torsion at zero torque {zero_at}, expected w/2 = 1.45e-4");
    }

    #[test]
    fn validate_names_the_field() {
        let mut c = DriveConfig::srex();
        c.stiffness.k1[3] = 0.0;
        assert_eq!(c.validate().unwrap_err().field, "stiffness.k1[3]");
        let mut c = DriveConfig::srex();
        c.friction.coulomb[5] = 5.0;
        assert_eq!(c.validate().unwrap_err().field, "friction.coulomb[5]");
        let mut c = DriveConfig::srex();
        c.voltage_max_v = f64::NAN;
        assert_eq!(c.validate().unwrap_err().field, "voltage_max_v");
        assert!(DriveConfig::srex().validate().is_ok());
    }
}
