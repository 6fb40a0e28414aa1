//! Reference trajectories: the Cartesian triangle of the paper's Section 3 mapped to joint
//! space by eq. (36), and plain joint-space tasks.

use nalgebra::{SMatrix, SVector, Vector3};
use srex_model::{Damping, Model, Workspace, forward_kinematics, tool_jacobian};

/// Desired joint trajectory at one instant: the core's [`Reference`] `(q_d, q̇_d, q̈_d)` in rad,
/// rad/s, rad/s² (the controller steps on exactly what the task yields).
pub type Reference<const N: usize> = mstfl_core::Reference<f64, N>;

/// A joint-space reference `t ↦ (q_d, q̇_d, q̈_d)`, defined for every `t` (held constant
/// outside `[0, duration]`).
pub trait Trajectory<const N: usize> {
    /// The reference at time `t` (s).
    fn reference(&self, t: f64) -> Reference<N>;
    /// Length of the task, s.
    fn duration(&self) -> f64;
    /// Desired tool position (base frame, m) at `t`, for Cartesian tasks; `None` otherwise.
    fn cartesian(&self, t: f64) -> Option<Vector3<f64>> {
        let _ = t;
        None
    }
}

/// A minimum-jerk segment from `p0` to `p1` (m) in `duration` seconds (Flash & Hogan 1985):
///
/// ```text
/// p(t) = p0 + (p1 − p0) s(τ),  τ = t / T,  s = 10τ³ − 15τ⁴ + 6τ⁵
/// ```
///
/// Rest to rest, with zero acceleration at both ends; peak speed `1.875 ‖p1 − p0‖ / T`, peak
/// acceleration `5.774 ‖p1 − p0‖ / T²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinJerk {
    /// Start point, m.
    pub p0: Vector3<f64>,
    /// End point, m.
    pub p1: Vector3<f64>,
    /// Duration `T`, s (`> 0`).
    pub duration: f64,
}

impl MinJerk {
    /// Position (m), velocity (m/s) and acceleration (m/s²) at `t` (clamped to `[0, T]`).
    pub fn sample(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let tt = self.duration;
        let x = (t / tt).clamp(0.0, 1.0);
        let (x2, x3) = (x * x, x * x * x);
        let s = x3 * (10.0 - 15.0 * x + 6.0 * x2);
        let ds = 30.0 * x2 * (1.0 - 2.0 * x + x2) / tt;
        let dds = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x2) / (tt * tt);
        let d = self.p1 - self.p0;
        (self.p0 + d * s, d * ds, d * dds)
    }
}

/// The triangle therapy task (paper Section 3; DESIGN.md §8). Defaults
/// ([`TriangleTaskConfig::srex_default`]):
///
/// - **start**: the tool at the home pose [`srex_model::srex_home`] (elbow at 90°);
/// - **shape**: an equilateral triangle of side **0.18 m** with the start as first vertex,
///   `v₀ = p_home`, `v₁ = v₀ + a u`, `v₂ = v₀ + a (½ u + (√3/2) w)`;
/// - **plane**: spanned by `u` and `w` (base frame); the SREx default is the plane in front of
///   the subject described in [`TriangleTaskConfig::srex_default`];
/// - **timing**: a lap `v₀ → v₁ → v₂ → v₀` of **15 s**, each edge a [`MinJerk`] segment of
///   5 s (rest at each vertex, so `q̈_d` is continuous and bounded); laps repeat `laps` times,
///   then the reference holds at `v₀`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleTaskConfig<const N: usize> {
    /// Start configuration (rad); the first vertex is the tool position there.
    pub q_start: SVector<f64, N>,
    /// Triangle side `a`, m.
    pub side_m: f64,
    /// First in-plane direction `u` (base frame, normalised internally).
    pub u: Vector3<f64>,
    /// Second in-plane direction `w` (base frame; its component along `u` is removed).
    pub w: Vector3<f64>,
    /// Lap time, s (three equal edges).
    pub lap_s: f64,
    /// Number of laps.
    pub laps: usize,
    /// CLIK position gain `K`, 1/s (see [`TriangleTask`]). Default 30.
    pub clik_gain: f64,
    /// Null-space posture gain `k₀`, 1/s. Default 2.
    pub null_gain: f64,
    /// Damping of the pseudo-inverse (srex-model's rule). Default `Damping::default()`.
    pub damping: Damping<f64>,
    /// Grid step of the precomputed joint trajectory, s. Default `1e-3`.
    pub grid_dt: f64,
}

impl<const N: usize> TriangleTaskConfig<N> {
    /// A configuration with the documented defaults, starting at `q_start`, triangle in the
    /// plane spanned by `u`, `w`.
    pub fn new(q_start: SVector<f64, N>, u: Vector3<f64>, w: Vector3<f64>) -> Self {
        Self { q_start, side_m: 0.18, u, w, lap_s: 15.0, laps: 1, clik_gain: 30.0, null_gain: 2.0, damping: Damping::default(), grid_dt: 1e-3 }
    }
}

impl TriangleTaskConfig<7> {
    /// The SREx default: start at [`srex_model::srex_home`] (tool at ≈ (0.40, 0.23, −0.20) m
    /// in the base frame, in front of the shoulder), triangle in the **vertical plane**
    /// spanned by `u = (0, −1, 0)` (sideways, base `−y`) and `w = (0, 0, 1)` (up): the hand
    /// moves sideways and up in front of the body. Of the six axis-aligned orientations tried
    /// (`±y/±z`, `x/y`, `−y/x`), this one keeps the position Jacobian best conditioned
    /// (`σ_min ≥ 0.2` m/rad along the lap) with the smallest joint excursion (≤ 0.25 rad) and
    /// `|q̈_d| ≤ 0.1` rad/s² on the placeholder SREx.
    pub fn srex_default() -> Self {
        Self::new(srex_model::srex_home(), -Vector3::y(), Vector3::z())
    }

    /// Largest task speed factor [`TriangleTaskConfig::srex_at_speed`] accepts.
    pub const MAX_SPEED: usize = 10;

    /// The SREx default at `speed` × the paper's pace: a lap of `15 s / speed`, repeated
    /// `speed` times, so every speed lasts 15 s (sheet §6: 1×, 2×, 3×). `speed` in
    /// `1 ..= MAX_SPEED`; the error names the field `speed`.
    pub fn srex_at_speed(speed: usize) -> Result<Self, crate::ConfigError> {
        if !(1..=Self::MAX_SPEED).contains(&speed) {
            return Err(crate::ConfigError::new("speed", format!("must be in 1 ..= {} (got {speed})", Self::MAX_SPEED)));
        }
        let mut c = Self::srex_default();
        c.lap_s /= speed as f64;
        c.laps = speed;
        Ok(c)
    }
}

/// The triangle task mapped to joint space, precomputed on a fine grid.
///
/// # Mapping (eq. 36 with closed-loop correction)
///
/// `q_d(t)` integrates (RK4, step `grid_dt`) the closed-loop inverse kinematics (CLIK)
///
/// ```text
/// q̇ = J⁺ (ṗ_d + K (p_d − p(q))) + (I − J⁺ J) (−k₀ (q − q_start))
/// J⁺ = Jᵀ (J Jᵀ + μ² I₃)⁻¹                                  (eq. 36, damped)
/// ```
///
/// with `J` the 3 × N position rows of the tool Jacobian, `μ²` from srex-model's
/// [`Damping`] rule (zero away from singularities: the exact minimum-norm inverse), `K` the
/// CLIK gain (removes the drift of open-loop integration) and `k₀` a null-space pull to the
/// start posture (keeps the redundant joints from wandering, so laps repeat). At each grid
/// node, `q̇_d` is this law evaluated at `(t, q_d)` and `q̈_d` its derivative along the
/// trajectory, by a central directional difference
/// `q̈ ≈ [f(t+δ, q+δq̇) − f(t−δ, q−δq̇)] / 2δ`, `δ = 10⁻⁵` s (second order, consistent with
/// `q̇_d`). Between nodes `q_d` and `q̇_d` are cubic Hermite interpolants (of `q̇_d`, resp.
/// `q̈_d`) and `q̈_d` is linear.
#[derive(Clone, Debug)]
pub struct TriangleTask<const N: usize> {
    cfg: TriangleTaskConfig<N>,
    vertices: [Vector3<f64>; 3],
    q: Vec<SVector<f64, N>>,
    qd: Vec<SVector<f64, N>>,
    qdd: Vec<SVector<f64, N>>,
}

struct Clik<'a, const N: usize> {
    model: &'a Model<f64, N>,
    ws: Workspace<f64, N>,
    task: &'a TriangleTaskGeometry<N>,
}

struct TriangleTaskGeometry<const N: usize> {
    cfg: TriangleTaskConfig<N>,
    vertices: [Vector3<f64>; 3],
}

impl<const N: usize> TriangleTaskGeometry<N> {
    fn cartesian(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let total = self.cfg.lap_s * self.cfg.laps as f64;
        let v = &self.vertices;
        if t <= 0.0 || t >= total {
            return (v[0], Vector3::zeros(), Vector3::zeros());
        }
        let edge_t = self.cfg.lap_s / 3.0;
        let in_lap = t % self.cfg.lap_s;
        let e = ((in_lap / edge_t).floor() as usize).min(2);
        MinJerk { p0: v[e], p1: v[(e + 1) % 3], duration: edge_t }.sample(in_lap - e as f64 * edge_t)
    }
}

impl<const N: usize> Clik<'_, N> {
    fn rate(&mut self, t: f64, q: &SVector<f64, N>) -> SVector<f64, N> {
        let (pd, vd, _) = self.task.cartesian(t);
        let j6 = *tool_jacobian(self.model, &mut self.ws, q);
        let p = self.ws.tool_pose().translation.vector;
        let j: SMatrix<f64, 3, N> = j6.fixed_rows::<3>(0).into_owned();
        let jjt = j * j.transpose();
        // λ_min ≥ det / λ_max² ≥ det / tr²: skip the eigen-decomposition when that bound
        // already clears the damping threshold (the usual case).
        let (det, tr) = (jjt.determinant(), jjt.trace());
        let eps = self.task.cfg.damping.sigma_threshold;
        let mu_sq = if tr > 0.0 && det / (tr * tr) >= eps * eps {
            0.0
        } else {
            self.task.cfg.damping.mu_sq(jjt.symmetric_eigenvalues().min().max(0.0).sqrt())
        };
        let a = jjt + nalgebra::Matrix3::identity() * mu_sq;
        let Some(chol) = a.cholesky() else { return SVector::zeros() };
        let xdot = vd + (pd - p) * self.task.cfg.clik_gain;
        let z = (self.task.cfg.q_start - q) * self.task.cfg.null_gain;
        // (I − J⁺J) z = z − J⁺ (J z)
        let null = z - j.transpose() * chol.solve(&(j * z));
        j.transpose() * chol.solve(&xdot) + null
    }
}

impl<const N: usize> TriangleTask<N> {
    /// Precompute the joint trajectory of `cfg` on `model` (the controller's nominal or any
    /// model with the same kinematics).
    pub fn new(model: &Model<f64, N>, cfg: TriangleTaskConfig<N>) -> Self {
        let mut ws = Workspace::new();
        forward_kinematics(model, &mut ws, &cfg.q_start);
        let p0 = ws.tool_pose().translation.vector;
        let u = cfg.u.normalize();
        let w = (cfg.w - u * u.dot(&cfg.w)).normalize();
        let a = cfg.side_m;
        let vertices = [p0, p0 + u * a, p0 + (u * 0.5 + w * (0.75f64).sqrt()) * a];
        let geo = TriangleTaskGeometry { cfg, vertices };
        let mut clik = Clik { model, ws, task: &geo };
        let total = cfg.lap_s * cfg.laps as f64;
        let n = (total / cfg.grid_dt).ceil() as usize + 1;
        let h = cfg.grid_dt;
        let mut q = Vec::with_capacity(n);
        let mut qd = Vec::with_capacity(n);
        let mut qdd = Vec::with_capacity(n);
        let mut x = cfg.q_start;
        let delta = 1e-5;
        for k in 0..n {
            let t = k as f64 * h;
            let v = clik.rate(t, &x);
            let ap = clik.rate(t + delta, &(x + v * delta));
            let am = clik.rate(t - delta, &(x - v * delta));
            q.push(x);
            qd.push(v);
            qdd.push((ap - am) / (2.0 * delta));
            let k1 = v;
            let k2 = clik.rate(t + 0.5 * h, &(x + k1 * (0.5 * h)));
            let k3 = clik.rate(t + 0.5 * h, &(x + k2 * (0.5 * h)));
            let k4 = clik.rate(t + h, &(x + k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        Self { cfg, vertices, q, qd, qdd }
    }

    /// The configuration.
    pub fn config(&self) -> &TriangleTaskConfig<N> {
        &self.cfg
    }

    /// The three vertices (base frame, m); the first is the start.
    pub fn vertices(&self) -> &[Vector3<f64>; 3] {
        &self.vertices
    }

    /// Desired tool position, velocity and acceleration (m, m/s, m/s²) at `t`.
    pub fn cartesian_state(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        TriangleTaskGeometry { cfg: self.cfg, vertices: self.vertices }.cartesian(t)
    }

    /// Grid nodes of `q_d` (rad, step `grid_dt`, from `t = 0`).
    pub fn grid_q(&self) -> &[SVector<f64, N>] {
        &self.q
    }

    /// Grid nodes of `q̇_d` (rad/s).
    pub fn grid_qd(&self) -> &[SVector<f64, N>] {
        &self.qd
    }

    /// Grid nodes of `q̈_d` (rad/s²).
    pub fn grid_qdd(&self) -> &[SVector<f64, N>] {
        &self.qdd
    }
}

fn hermite<const N: usize>(y0: &SVector<f64, N>, d0: &SVector<f64, N>, y1: &SVector<f64, N>, d1: &SVector<f64, N>, h: f64, s: f64) -> SVector<f64, N> {
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    y0 * h00 + d0 * (h10 * h) + y1 * h01 + d1 * (h11 * h)
}

impl<const N: usize> Trajectory<N> for TriangleTask<N> {
    fn reference(&self, t: f64) -> Reference<N> {
        let h = self.cfg.grid_dt;
        let last = self.q.len() - 1;
        let x = (t / h).max(0.0);
        let k = (x.floor() as usize).min(last);
        if k >= last {
            return Reference { q: self.q[last], qd: SVector::zeros(), qdd: SVector::zeros() };
        }
        let s = x - k as f64;
        Reference {
            q: hermite(&self.q[k], &self.qd[k], &self.q[k + 1], &self.qd[k + 1], h, s),
            qd: hermite(&self.qd[k], &self.qdd[k], &self.qd[k + 1], &self.qdd[k + 1], h, s),
            qdd: self.qdd[k] * (1.0 - s) + self.qdd[k + 1] * s,
        }
    }

    fn duration(&self) -> f64 {
        self.cfg.lap_s * self.cfg.laps as f64
    }

    fn cartesian(&self, t: f64) -> Option<Vector3<f64>> {
        Some(self.cartesian_state(t).0)
    }
}

/// A joint-space task for tests, e.g. elbow flexion–extension:
///
/// ```text
/// q_d,i(t) = q0,i + A_i (1 − cos 2πf t) / 2     (0 ≤ t ≤ duration, then held)
/// ```
///
/// Starts at rest at `q0`; swings to `q0 + A` and back every `1/f` s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSineTask<const N: usize> {
    /// Start (and mean − A/2) configuration, rad.
    pub q0: SVector<f64, N>,
    /// Peak-to-peak amplitude `A_i` per joint, rad.
    pub amplitude: SVector<f64, N>,
    /// Frequency `f`, Hz.
    pub freq_hz: f64,
    /// Duration, s.
    pub duration_s: f64,
}

impl JointSineTask<7> {
    /// Elbow (joint 4) flexion–extension from [`srex_model::srex_home`]: amplitude −60°
    /// (extension from 90° to 30° and back), 0.25 Hz, 8 s.
    pub fn elbow_flexion() -> Self {
        let mut amplitude = SVector::zeros();
        amplitude[3] = -60f64.to_radians();
        Self { q0: srex_model::srex_home(), amplitude, freq_hz: 0.25, duration_s: 8.0 }
    }
}

impl<const N: usize> Trajectory<N> for JointSineTask<N> {
    fn reference(&self, t: f64) -> Reference<N> {
        let t = t.clamp(0.0, self.duration_s);
        let w = core::f64::consts::TAU * self.freq_hz;
        let (s, c) = (w * t).sin_cos();
        Reference { q: self.q0 + self.amplitude * (0.5 * (1.0 - c)), qd: self.amplitude * (0.5 * w * s), qdd: self.amplitude * (0.5 * w * w * c) }
    }

    fn duration(&self) -> f64 {
        self.duration_s
    }
}
