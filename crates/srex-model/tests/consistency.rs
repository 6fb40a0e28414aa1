//! Self-consistency of the algorithms: RNEA = M a + nle, ABA(RNEA(a)) = a,
//! CRBA+Cholesky = ABA, Jacobian and J̇q̇ against finite differences, M SPD, energy rate,
//! gravity = −∂V/∂q, DH FK against a hand-computed product, f32 vs f64.

use nalgebra::{Isometry3, Matrix4, SMatrix, SVector, Vector3, Vector6};
use rand::{Rng, SeedableRng, rngs::StdRng};
use srex_model::*;

type V7 = SVector<f64, 7>;

fn models() -> Vec<(&'static str, Model<f64, 7>)> {
    let with = srex(&SrexParams { subject: Some(Subject::A), ..SrexParams::default() });
    let bare = srex(&SrexParams::default());
    // A model with non-z axes and a tool rotation, to exercise the internal-frame change.
    let skew = with.clone();
    let axes: [Vector3<f64>; 7] = core::array::from_fn(|i| Vector3::new(0.3 * i as f64 - 0.5, 1.0 - 0.2 * i as f64, 0.7).normalize());
    let skew = Model::new(
        *skew.placements(),
        axes,
        *skew.links(),
        *skew.armature(),
        *skew.limits(),
        Isometry3::new(Vector3::new(0.05, -0.02, 0.1), Vector3::new(0.2, -0.4, 0.9)),
    )
    .unwrap();
    vec![("srex+A", with), ("srex", bare), ("skew-axes", skew)]
}

fn rand_v(rng: &mut StdRng, s: f64) -> V7 {
    V7::from_fn(|_, _| rng.random_range(-s..s))
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let n = b.iter().map(|x| x.abs()).fold(1.0, f64::max);
    d / n
}

#[test]
fn rnea_equals_mass_matrix_times_a_plus_nle_and_aba_inverts_it() {
    let mut rng = StdRng::seed_from_u64(1);
    for (name, m) in models() {
        let mut ws = Workspace::new();
        for _ in 0..200 {
            let (q, qd, qdd) = (rand_v(&mut rng, 3.0), rand_v(&mut rng, 2.0), rand_v(&mut rng, 5.0));
            let tau = rnea(&m, &mut ws, &q, &qd, &qdd);
            let mm = crba(&m, &mut ws, &q);
            let nle = nonlinear_effects(&m, &mut ws, &q, &qd);
            let e = rel((mm * qdd + nle).as_slice(), tau.as_slice());
            assert!(e < 1e-12, "{name}: RNEA vs M a + nle: {e}, want < 1e-12");
            let a = aba(&m, &mut ws, &q, &qd, &tau);
            let e = rel(a.as_slice(), qdd.as_slice());
            assert!(e < 1e-10, "{name}: ABA(RNEA(a)) vs a: {e}");
            let a2 = forward_dynamics_crba(&m, &mut ws, &q, &qd, &tau).unwrap();
            let e = rel(a2.as_slice(), a.as_slice());
            assert!(e < 1e-10, "{name}: CRBA+Cholesky vs ABA: {e}");
            assert!((mm - mm.transpose()).amax() < 1e-14, "{name}: M not symmetric");
            assert!(mm.symmetric_eigenvalues().min() > 0.0, "{name}: M not PD");
            let g = gravity(&m, &mut ws, &q);
            let g2 = rnea(&m, &mut ws, &q, &V7::zeros(), &V7::zeros());
            assert!(rel(g.as_slice(), g2.as_slice()) < 1e-13, "{name}: gravity vs rnea(q,0,0)");
        }
    }
}

#[test]
fn armature_is_on_the_diagonal() {
    let m = srex(&SrexParams::default());
    let m0 = m.with_armature(V7::zeros());
    let mut ws = Workspace::new();
    let q = srex_home();
    let d = crba(&m, &mut ws, &q) - crba(&m0, &mut ws, &q);
    let want = SMatrix::<f64, 7, 7>::from_diagonal(m.armature());
    assert!((d - want).amax() < 1e-14, "M − M_rigid = {d}, want diag(armature)");
}

fn fd_jacobian(m: &Model<f64, 7>, q: &V7, h: f64) -> SMatrix<f64, 6, 7> {
    let mut ws = Workspace::new();
    let mut j = SMatrix::<f64, 6, 7>::zeros();
    forward_kinematics(m, &mut ws, q);
    let t0 = *ws.tool_pose();
    for i in 0..7 {
        let mut qp = *q;
        qp[i] += h;
        forward_kinematics(m, &mut ws, &qp);
        let t1 = *ws.tool_pose();
        let dp = (t1.translation.vector - t0.translation.vector) / h;
        let dr = (t1.rotation * t0.rotation.inverse()).scaled_axis() / h;
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&dp);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&dr);
    }
    j
}

#[test]
fn jacobian_and_jdot_qd_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(2);
    let h = 1e-8;
    for (name, m) in models() {
        let mut ws = Workspace::new();
        for _ in 0..50 {
            let q = rand_v(&mut rng, 3.0);
            let j = *tool_jacobian(&m, &mut ws, &q);
            let jf = fd_jacobian(&m, &q, h);
            let e = (j - jf).amax();
            assert!(e < 10.0 * h.sqrt(), "{name}: J vs FD: {e}");
            let qd = rand_v(&mut rng, 2.0);
            let jdqd = tool_jacobian_dot_qd(&m, &mut ws, &q, &qd);
            // central difference of J along q̇: J̇ q̇ ≈ (J(q + h q̇) − J(q − h q̇)) q̇ / 2h
            let hh = 1e-6;
            let jp = *tool_jacobian(&m, &mut ws, &(q + qd * hh));
            let jm = *tool_jacobian(&m, &mut ws, &(q - qd * hh));
            let fd: Vector6<f64> = (jp - jm) * qd / (2.0 * hh);
            let e = rel(jdqd.as_slice(), fd.as_slice());
            assert!(e < 1e-6, "{name}: J̇q̇ vs FD: {e}");
        }
    }
}

#[test]
fn energy_rate_equals_power_without_gravity() {
    // d/dt ½ q̇ᵀ M q̇ = q̇ᵀ τ under q̈ = ABA(q, q̇, τ), g = 0.
    let mut rng = StdRng::seed_from_u64(3);
    for (name, m) in models() {
        let m = m.with_gravity(Vector3::zeros());
        let mut ws = Workspace::new();
        for _ in 0..50 {
            let (q, qd, tau) = (rand_v(&mut rng, 3.0), rand_v(&mut rng, 2.0), rand_v(&mut rng, 10.0));
            let qdd = aba(&m, &mut ws, &q, &qd, &tau);
            let h = 1e-6;
            let ke = |ws: &mut Workspace<f64, 7>, q: &V7, qd: &V7| 0.5 * (qd.transpose() * crba(&m, ws, q) * qd)[0];
            let de = (ke(&mut ws, &(q + qd * h), &(qd + qdd * h)) - ke(&mut ws, &(q - qd * h), &(qd - qdd * h))) / (2.0 * h);
            let p = qd.dot(&tau);
            assert!((de - p).abs() < 1e-6 * p.abs().max(1.0), "{name}: dE/dt = {de}, want q̇ᵀτ = {p}");
        }
    }
}

#[test]
fn gravity_is_minus_gradient_of_potential() {
    let mut rng = StdRng::seed_from_u64(4);
    for (name, m) in models() {
        let mut ws = Workspace::new();
        let pot = |ws: &mut Workspace<f64, 7>, q: &V7| {
            forward_kinematics(&m, ws, q);
            (0..7)
                .map(|i| {
                    let l = &m.links()[i];
                    let c = ws.link_pose(i) * nalgebra::Point3::from(l.com);
                    -l.mass * m.gravity().dot(&c.coords)
                })
                .sum::<f64>()
        };
        for _ in 0..20 {
            let q = rand_v(&mut rng, 3.0);
            let g = gravity(&m, &mut ws, &q);
            for i in 0..7 {
                let h = 1e-6;
                let mut qp = q;
                qp[i] += h;
                let mut qm = q;
                qm[i] -= h;
                let dv = (pot(&mut ws, &qp) - pot(&mut ws, &qm)) / (2.0 * h);
                assert!((g[i] - dv).abs() < 1e-6, "{name}: G[{i}] = {}, want ∂V/∂q = {dv}", g[i]);
            }
        }
    }
}

fn dh_matrix(alpha: f64, a: f64, theta: f64, d: f64) -> Matrix4<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (st, ct) = theta.sin_cos();
    // Craig eq. 3.6
    Matrix4::new(ct, -st, 0.0, a, st * ca, ct * ca, -sa, -sa * d, st * sa, ct * sa, ca, ca * d, 0.0, 0.0, 0.0, 1.0)
}

#[test]
fn dh_forward_kinematics_matches_hand_product() {
    let p = SrexParams::default();
    let m = srex(&p);
    let rows = p.dh_rows();
    let mut ws = Workspace::new();
    let mut rng = StdRng::seed_from_u64(5);
    for k in 0..5 {
        let q = if k == 0 { V7::zeros() } else { rand_v(&mut rng, 3.0) };
        forward_kinematics(&m, &mut ws, &q);
        let mut t = p.base_mount.to_homogeneous();
        for i in 0..7 {
            let r = &rows[i];
            t *= dh_matrix(r.alpha, r.a, q[i] + r.theta_offset, r.d);
            let e = (ws.link_pose(i).to_homogeneous() - t).amax();
            assert!(e < 1e-13, "link {i} pose differs from Craig's product by {e}");
        }
        t *= Isometry3::translation(p.tool_offset, 0.0, 0.0).to_homogeneous();
        assert!((ws.tool_pose().to_homogeneous() - t).amax() < 1e-13);
    }
}

#[test]
fn srex_zero_pose_geometry_is_as_documented() {
    let p = SrexParams::default();
    let m = srex(&p);
    let mut ws = Workspace::new();
    forward_kinematics(&m, &mut ws, &V7::zeros());
    let pos = |i: usize| ws.link_pose(i).translation.vector;
    // Shoulder d_s below the mount, elbow d_e below, wrist d_w below: arm hanging down.
    assert!((pos(1) - Vector3::new(0.0, 0.0, -p.d_s)).norm() < 1e-12);
    assert!((pos(2) - Vector3::new(0.0, 0.0, -p.d_s - p.d_e)).norm() < 1e-12, "elbow at {}", pos(2));
    assert!((pos(4) - Vector3::new(0.0, 0.0, -p.d_s - p.d_e - p.d_w)).norm() < 1e-12, "wrist at {}", pos(4));
    // z₃ along the upper arm towards the elbow, z₅ along the forearm, x₇ continues it.
    let down = Vector3::new(0.0, 0.0, -1.0);
    assert!((ws.link_pose(2).rotation * Vector3::z() - down).norm() < 1e-12);
    assert!((ws.link_pose(4).rotation * Vector3::z() - down).norm() < 1e-12);
    assert!((ws.link_pose(6).rotation * Vector3::x() - down).norm() < 1e-12);
    // Home pose inside the limits, elbow at 90°.
    let h = srex_home();
    for i in 0..7 {
        let l = &m.limits()[i];
        assert!(h[i] >= l.q_min && h[i] <= l.q_max, "home joint {i} outside Table A1");
    }
    assert!((h[3] - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
}

#[test]
fn subject_segments_follow_winter() {
    let a = Subject::A.segment(Segment::UpperArm);
    assert!((a.length_m - 0.186 * 1.77).abs() < 1e-12);
    assert!((a.mass_kg - 0.028 * 75.0).abs() < 1e-12);
    assert!((a.com_from_proximal_m - 0.436 * a.length_m).abs() < 1e-12);
    let b = Subject::B.segment(Segment::Hand);
    assert!((b.mass_kg - 0.006 * 80.0).abs() < 1e-12);
    let bare = srex(&SrexParams::default());
    let with = srex(&SrexParams { subject: Some(Subject::A), ..SrexParams::default() });
    let added = with.total_mass() - bare.total_mass();
    assert!((added - (0.028 + 0.016 + 0.006) * 75.0).abs() < 1e-12, "added {added} kg");
    with.validate().unwrap();
}

#[test]
fn f32_agrees_with_f64() {
    let m = srex(&SrexParams { subject: Some(Subject::A), ..SrexParams::default() });
    let m32: Model<f32, 7> = m.cast();
    let mut ws = Workspace::new();
    let mut ws32 = Workspace::<f32, 7>::new();
    let mut rng = StdRng::seed_from_u64(6);
    for _ in 0..50 {
        let (q, qd, qdd) = (rand_v(&mut rng, 3.0), rand_v(&mut rng, 2.0), rand_v(&mut rng, 5.0));
        let c = |v: &V7| v.map(|x| x as f32);
        let t = rnea(&m, &mut ws, &q, &qd, &qdd);
        let t32 = rnea(&m32, &mut ws32, &c(&q), &c(&qd), &c(&qdd)).map(|x| x as f64);
        assert!(rel(t32.as_slice(), t.as_slice()) < 1e-4, "rnea f32");
        let a = aba(&m, &mut ws, &q, &qd, &t);
        let a32 = aba(&m32, &mut ws32, &c(&q), &c(&qd), &c(&t)).map(|x| x as f64);
        assert!(rel(a32.as_slice(), a.as_slice()) < 1e-3, "aba f32");
        let j = *tool_jacobian(&m, &mut ws, &q);
        let j32 = tool_jacobian(&m32, &mut ws32, &c(&q)).map(|x| x as f64);
        assert!((j - j32).amax() < 1e-5, "jacobian f32");
    }
}

#[test]
fn redundancy_reproduces_task_velocity_and_is_bounded_at_singularity() {
    let m = srex(&SrexParams::default());
    let mut ws = Workspace::new();
    let d = Damping::default();
    let q = srex_home();
    let xd = Vector3::new(0.1, -0.05, 0.08);
    let r = resolve_position_rate(&m, &mut ws, &q, &xd, &d).unwrap();
    assert!(r.sigma_min > d.sigma_threshold && r.mu_sq == 0.0, "home should be far from singular: σ = {}", r.sigma_min);
    let j = *tool_jacobian(&m, &mut ws, &q);
    let got = j.fixed_rows::<3>(0) * r.qd;
    assert!((got - xd).norm() < 1e-12, "J q̇ = {got}, want {xd}");
    let xd6 = Vector6::new(0.1, -0.05, 0.08, 0.2, -0.1, 0.3);
    let r6 = resolve_pose_rate(&m, &mut ws, &q, &xd6, &d).unwrap();
    assert!((j * r6.qd - xd6).norm() < 1e-10, "6-D task not reproduced (σ = {})", r6.sigma_min);
    // Straight arm (q = 0): position task singular along the arm.
    let r = resolve_position_rate(&m, &mut ws, &V7::zeros(), &Vector3::new(0.0, 0.0, 0.1), &d).unwrap();
    assert!(r.sigma_min < 1e-9 && r.mu_sq > 0.0);
    assert!(r.qd.norm() <= 0.1 / (2.0 * d.mu_max) + 1e-12, "‖q̇‖ = {} unbounded", r.qd.norm());
    assert!(r.qd.iter().all(|x| x.is_finite()));
}

#[test]
fn nominal_model_is_rnea_aba_gravity() {
    use mstfl_core::NominalModel;
    let m = srex(&SrexParams { subject: Some(Subject::B), ..SrexParams::default() });
    let mut nom = RneaNominal::new(m.clone());
    let mut ws = Workspace::new();
    let q = srex_home();
    let qd = V7::from_element(0.3);
    let v = V7::from_element(-0.7);
    let t = nom.torque(&q, &qd, &v);
    assert_eq!(t, rnea(&m, &mut ws, &q, &qd, &v));
    assert!((nom.acceleration(&q, &qd, &t) - v).amax() < 1e-10);
    assert_eq!(nom.gravity(&q), gravity(&m, &mut ws, &q));
}

/// `RneaNominal::acceleration` skips ABA's velocity pass when its workspace holds the pass of
/// the same `(q, q̇)` (left by `torque` or a previous `acceleration`): every result must be the
/// bits of a fresh `aba` in a fresh workspace, whatever sequence of calls came before.
#[test]
fn nominal_acceleration_reuses_the_velocity_pass_bit_for_bit() {
    use mstfl_core::NominalModel;
    let m = srex(&SrexParams { subject: Some(Subject::B), ..SrexParams::default() });
    let fresh = |q: &V7, qd: &V7, tau: &V7| aba(&m, &mut Workspace::new(), q, qd, tau);
    let bits = |x: &V7| x.map(f64::to_bits);
    let q1 = srex_home();
    let q2 = q1 + V7::from_fn(|i, _| 0.05 * (i as f64 + 1.0));
    let (qd1, qd2) = (V7::from_element(0.3), V7::from_fn(|i, _| 0.2 - 0.07 * i as f64));
    let (v, tau1, tau2) = (V7::from_element(-0.7), V7::from_element(4.0), V7::from_fn(|i, _| 1.5 * i as f64 - 3.0));
    let mut nom = RneaNominal::new(m.clone());
    // The controller's order: the torque, then the realised acceleration at the same state.
    nom.torque(&q1, &qd1, &v);
    assert_eq!(bits(&nom.acceleration(&q1, &qd1, &tau1)), bits(&fresh(&q1, &qd1, &tau1)));
    // Again at the same state (the pass is still held), with another torque.
    assert_eq!(bits(&nom.acceleration(&q1, &qd1, &tau2)), bits(&fresh(&q1, &qd1, &tau2)));
    // Another position, then another velocity, after a torque at (q1, qd1): recomputed.
    nom.torque(&q1, &qd1, &v);
    assert_eq!(bits(&nom.acceleration(&q2, &qd1, &tau1)), bits(&fresh(&q2, &qd1, &tau1)));
    nom.torque(&q1, &qd1, &v);
    assert_eq!(bits(&nom.acceleration(&q1, &qd2, &tau1)), bits(&fresh(&q1, &qd2, &tau1)));
    // The previous call's pass (q1, qd2) is reused by the next one at the same state.
    assert_eq!(bits(&nom.acceleration(&q1, &qd2, &tau2)), bits(&fresh(&q1, &qd2, &tau2)));
    // Gravity at another position overwrites the transforms in between.
    nom.torque(&q1, &qd1, &v);
    assert_eq!(nom.gravity(&q2), gravity(&m, &mut Workspace::new(), &q2));
    assert_eq!(bits(&nom.acceleration(&q1, &qd1, &tau1)), bits(&fresh(&q1, &qd1, &tau1)));
}

/// The nominal of [`RneaNominal`] without its held pass: every call a fresh workspace.
struct FreshNominal(Model<f64, 7>);

impl mstfl_core::NominalModel<f64, 7> for FreshNominal {
    fn torque(&mut self, q: &V7, qd: &V7, v: &V7) -> V7 {
        rnea(&self.0, &mut Workspace::new(), q, qd, v)
    }
    fn acceleration(&mut self, q: &V7, qd: &V7, tau: &V7) -> V7 {
        aba(&self.0, &mut Workspace::new(), q, qd, tau)
    }
    fn gravity(&mut self, q: &V7) -> V7 {
        gravity(&self.0, &mut Workspace::new(), q)
    }
}

/// Controllers on `RneaNominal` give the bits of the same controllers on a nominal that
/// recomputes every pass, in closed loop with the model itself (ABA, semi-implicit Euler at
/// 1.25 ms) on a sinusoidal reference, whose torques saturate on some steps (the rate limit
/// from zero at the start, a torque limit) and not on others: MSTFLTDC (torque, then the
/// realised acceleration at the same state) and PID (gravity, then the realised acceleration).
#[test]
fn controllers_on_rnea_nominal_match_a_fresh_nominal_bit_for_bit() {
    use mstfl_core::{Config, Control, Limits, Measurement, MstflGains, Mstfltdc, Pid, PidGains, Reference};
    let m = srex(&SrexParams { subject: Some(Subject::B), ..SrexParams::default() });
    let dt = 0.00125;
    let mut config = Config::<f64, 7>::default();
    config.limits = Limits::with_tau_max(V7::from_fn(|i, _| if i < 4 { 40.0 } else { 10.0 }));
    let home = srex_home();
    let reference = |k: usize| {
        let t = k as f64 * dt;
        let arg = |i: usize| 2.0 * t + 0.4 * i as f64;
        Reference { q: home + V7::from_fn(|i, _| 0.3 * arg(i).sin()), qd: V7::from_fn(|i, _| 0.6 * arg(i).cos()), qdd: V7::from_fn(|i, _| -1.2 * arg(i).sin()) }
    };
    let bits = |x: &V7| x.map(f64::to_bits);
    // Runs the pair in closed loop; returns how many steps saturated.
    fn replay<A: Control<f64, 7>, B: Control<f64, 7>>(name: &str, m: &Model<f64, 7>, a: &mut A, b: &mut B, reference: impl Fn(usize) -> Reference<f64, 7>, bits: impl Fn(&V7) -> SVector<u64, 7>) -> usize {
        let dt = 0.00125;
        let (mut q, mut qd) = (srex_home(), V7::zeros());
        let mut saturated = 0;
        for k in 0..2000 {
            let (meas, r) = (Measurement { q, qd }, reference(k));
            let (oa, ob) = (a.step(&meas, &r, dt).unwrap(), b.step(&meas, &r, dt).unwrap());
            assert_eq!((bits(&oa.tau), bits(&oa.v)), (bits(&ob.tau), bits(&ob.v)), "{name}, step {k}");
            saturated += usize::from(oa.tau != oa.tau_unsat);
            qd += aba(m, &mut Workspace::new(), &q, &qd, &oa.tau) * dt;
            q += qd * dt;
        }
        saturated
    }
    let mut mst = (Mstfltdc::new(MstflGains::paper(), RneaNominal::new(m.clone()), config).unwrap(), Mstfltdc::new(MstflGains::paper(), FreshNominal(m.clone()), config).unwrap());
    let sat = replay("MSTFLTDC", &m, &mut mst.0, &mut mst.1, reference, bits);
    assert!(sat > 10 && sat < 1990, "MSTFLTDC saturated {sat} of 2000 steps");
    let pid_gains = PidGains::new(V7::repeat(200.0), V7::repeat(20.0), V7::repeat(10.0)).unwrap();
    let mut pid = (Pid::new(pid_gains, RneaNominal::new(m.clone()), config).unwrap(), Pid::new(pid_gains, FreshNominal(m.clone()), config).unwrap());
    let sat = replay("PID", &m, &mut pid.0, &mut pid.1, reference, bits);
    assert!(sat > 10 && sat < 1990, "PID saturated {sat} of 2000 steps");
}
