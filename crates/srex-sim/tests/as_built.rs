//! The `srex` profile (the SREx as built): rapier vs analytic cross-check, the actuation delay
//! against an independent plant, the motor-side encoder's quantum, jitter, the arm's static
//! equilibrium, the profile names and the validation of the new fields.

use nalgebra::SVector;
use srex_model::{Subject, Workspace, gravity, srex_home};
use srex_sim::*;

type V7 = SVector<f64, 7>;

fn task() -> TriangleTask<7> {
    TriangleTask::new(&TruthConfig::with_subject(Subject::A).nominal(), TriangleTaskConfig::srex_default())
}

fn tdc(scale: f64) -> (ControllerSpec, NominalSpec) {
    (ControllerSpec::Tdc(ControllerSpec::baseline_pd()), NominalSpec::ModelFree { scale })
}

fn srex_cfg(plant: PlantKind, duration: f64) -> RunConfig {
    let (c, n) = tdc(0.2);
    let mut cfg = RunConfig::srex(Subject::A, c, 1);
    cfg.nominal = n;
    cfg.plant = plant;
    cfg.duration_s = Some(duration);
    cfg
}

/// Both physics engines under the same drive, arm and timing: the closed loops agree.
#[test]
fn rapier_and_analytic_agree_on_the_srex_profile() {
    let t = task();
    let a = run(&srex_cfg(PlantKind::Analytic, 3.0), &t).unwrap();
    let r = run(&srex_cfg(PlantKind::Rapier, 3.0), &t).unwrap();
    let (ma, mr) = (a.metrics, r.metrics);
    assert!(a.fault.is_none() && r.fault.is_none());
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-12);
    assert!(rel(ma.rms_error_rad, mr.rms_error_rad) < 0.05, "RMS error analytic {} vs rapier {}", ma.rms_error_rad, mr.rms_error_rad);
    assert!(rel(ma.rms_torque_nm, mr.rms_torque_nm) < 0.05, "RMS torque analytic {} vs rapier {}", ma.rms_torque_nm, mr.rms_torque_nm);
    // The joint trajectories stay within a small fraction of the 5° start offset.
    let worst = a.recording.q.iter().zip(&r.recording.q).map(|(x, y)| (x - y).amax()).fold(0.0, f64::max);
    assert!(worst < 0.1 * SREX_INITIAL_OFFSET_RAD, "max |q_analytic − q_rapier| = {worst} rad");
}

/// With a one-period actuation delay the first period runs at zero torque: the plant's state
/// after it equals an independent plant stepped once with zero torque.
#[test]
fn actuation_delay_holds_zero_torque_for_the_first_period() {
    let t = task();
    let mut cfg = RunConfig::paper(Subject::A, ControllerSpec::Pid(ControllerSpec::baseline_pid()), 1);
    cfg.plant = PlantKind::Analytic;
    cfg.sensor = SensorConfig::ideal();
    cfg.timing.actuation_delay_samples = 1;
    cfg.duration_s = Some(3.0 * cfg.sample_period_s);
    let r = run(&cfg, &t).unwrap();
    assert!(r.recording.tau[0].amax() > 1.0, "PID commands a gravity torque at once");
    let seeds = cfg.seeds();
    let model = cfg.truth.true_model(seeds.parameter_error);
    let loads = loads_from_model(&model, cfg.friction, &cfg.disturbance, seeds.disturbance);
    let mut p = AnalyticPlant::new(model, loads, AnalyticOptions { substeps: cfg.substeps, ..Default::default() });
    let r0 = t.reference(0.0);
    p.reset(&r0.q, &r0.qd);
    p.step(&V7::zeros(), cfg.sample_period_s);
    assert_eq!(p.state().0, r.recording.q[1], "after one period the delayed plant saw no torque");
    // And with no delay the same command moves it differently.
    let mut cfg0 = cfg;
    cfg0.timing.actuation_delay_samples = 0;
    let r0run = run(&cfg0, &t).unwrap();
    assert_ne!(r0run.recording.q[1], r.recording.q[1]);
}

/// The `srex` encoder is on the motor shaft: the controller sees multiples of
/// `2π / 200 000` rad that differ from the link angle by the gear's torsion.
#[test]
fn srex_measures_the_motor_side_with_its_quantum() {
    let r = run(&srex_cfg(PlantKind::Analytic, 1.0), &task()).unwrap();
    let quantum = core::f64::consts::TAU / 200_000.0;
    for qm in r.recording.q_meas.iter().step_by(97) {
        for &x in qm.iter() {
            let k = x / quantum;
            assert!((k - k.round()).abs() < 1e-6, "{x} is not a multiple of the quantum");
        }
    }
    // The link lags the motor under gravity load (shoulder joint 2 carries ≈ 15 N·m): the
    // torsion is far above one count.
    let last = r.recording.q.len() - 1;
    let torsion = (r.recording.q_meas[last][1] - r.recording.q[last][1]).abs();
    assert!(torsion > 10.0 * quantum, "torsion {torsion} rad");
}

/// The arm, reset against a fixed exoskeleton, is in static equilibrium: it stays put.
#[test]
fn arm_starts_in_static_equilibrium() {
    let truth = TruthConfig::with_subject(Subject::A);
    let model = truth.human_model().unwrap();
    let q = srex_home() + V7::repeat(0.05);
    let mut arm = HumanArm::new(HumanConfig::srex(), model.clone(), srex_home(), 1);
    arm.reset(&q);
    let (qh0, _) = arm.state();
    // Equilibrium residual: K_c (q − q_h) − K_p (q_h − q_n) − G_h(q_h) = 0.
    let c = HumanConfig::srex();
    let g = gravity(&model, &mut Workspace::new(), &qh0);
    for i in 0..7 {
        let res = c.cuff_stiffness[i] * (q[i] - qh0[i]) - c.passive_stiffness[i] * (qh0[i] - srex_home()[i]) - g[i];
        assert!(res.abs() < 1e-8, "joint {i}: residual {res} N·m");
    }
    for _ in 0..20_000 {
        arm.advance(&q, &V7::zeros(), 0.0, 50e-6);
    }
    let (qh, qdh) = arm.state();
    assert!((qh - qh0).amax() < 1e-6 && qdh.amax() < 1e-5, "drifted by {} rad", (qh - qh0).amax());
    // The cuffs carry the arm's weight: they sag under it (upper arm and forearm, several mrad).
    assert!((q - qh0).amax() > 1e-3);
}

/// Jitter moves the sample instants but not the clock: the periods sum to the nominal time
/// within the last jitter (the run's plant time is Σ periods).
#[test]
fn jitter_changes_the_run_but_not_its_length() {
    let t = task();
    let mut cfg = srex_cfg(PlantKind::Analytic, 0.5);
    let a = run(&cfg, &t).unwrap();
    cfg.timing.jitter_s = 0.0;
    let b = run(&cfg, &t).unwrap();
    assert_eq!(a.recording.len(), b.recording.len());
    assert_ne!(a.recording.q, b.recording.q, "±10 µs jitter must change the trajectory");
    let diff = a.recording.q.iter().zip(&b.recording.q).map(|(x, y)| (x - y).amax()).fold(0.0, f64::max);
    assert!(diff < 1e-2, "jitter of 1 % of a period changed q by {diff} rad");
}

#[test]
fn profile_names_follow_the_plant_side_fields() {
    let c = ControllerSpec::mstfltdc_paper();
    assert_eq!(RunConfig::paper(Subject::A, c, 1).profile_name(), "ideal");
    assert_eq!(RunConfig::srex(Subject::B, c, 9).profile_name(), "srex");
    let mut s = RunConfig::srex(Subject::A, c, 1);
    s.plant = PlantKind::Rapier;
    s.nominal = NominalSpec::ModelFree { scale: 0.2 };
    s.tde_cutoff_hz = 50.0;
    assert_eq!(s.profile_name(), "srex", "controller-side fields and the engine do not change the profile");
    s.timing.actuation_delay_samples = 2;
    assert_eq!(s.profile_name(), "custom");
    assert_eq!(Profile::from_name("SREX"), Some(Profile::Srex));
    assert_eq!(Profile::from_name("x"), None);
}

#[test]
fn srex_fields_are_validated_by_name() {
    let base = RunConfig::srex(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
    let check = |f: &dyn Fn(&mut RunConfig), field: &str| {
        let mut c = base;
        f(&mut c);
        let e = c.validate().expect_err(field);
        assert_eq!(e.field, field, "{e}");
    };
    check(&|c| c.timing.actuation_delay_samples = 99, "timing.actuation_delay_samples");
    check(&|c| c.timing.jitter_s = 1.0, "timing.jitter_s");
    check(&|c| c.initial_offset_rad = f64::NAN, "initial_offset_rad");
    check(&|c| c.substeps = 4, "substeps");
    check(&|c| c.drive.as_mut().unwrap().stiffness.k1[3] = -1.0, "drive.stiffness.k1[3]");
    check(&|c| c.drive.as_mut().unwrap().friction.stribeck_velocity = 0.0, "drive.friction.stribeck_velocity");
    check(&|c| c.human.as_mut().unwrap().cuff_stiffness[2] = 0.0, "human.cuff_stiffness[2]");
    check(&|c| c.human.as_mut().unwrap().spasticity = Some(Spasticity { delay_s: -1.0, ..Spasticity::elbow() }), "human.spasticity.delay_s");
    check(&|c| c.truth.params.subject = None, "human");
    assert!(base.validate().is_ok());
}

/// Tremor and a spastic catch act on the arm and reach the exoskeleton through the cuffs.
#[test]
fn involuntary_torques_reach_the_exoskeleton() {
    let t = task();
    let mut quiet = srex_cfg(PlantKind::Analytic, 2.0);
    quiet.timing.jitter_s = 0.0;
    let mut tremor = quiet;
    tremor.human.as_mut().unwrap().tremor = Some(Tremor::pathological());
    let a = run(&quiet, &t).unwrap();
    let b = run(&tremor, &t).unwrap();
    // The wrist's error carries the 6 Hz tremor.
    let err = |r: &RunResult| r.recording.q.iter().zip(&r.recording.q_d).skip(800).map(|(q, d)| (q[6] - d[6]).powi(2)).sum::<f64>();
    assert!(err(&b) > 1.2 * err(&a), "tremor must increase the wrist error ({} vs {})", err(&b), err(&a));
}

/// Against a fixed exoskeleton the arm's wrist follows the tremor quasi-statically:
/// amplitude ≈ A (1 ± m) / (K_c + K_p) (hand inertia negligible at 6 Hz), and the spastic
/// catch resists a fast extension of the elbow with up to `τ_max`.
#[test]
fn tremor_and_spasticity_have_their_analytic_size() {
    let truth = TruthConfig::with_subject(Subject::A);
    let model = truth.human_model().unwrap();
    let mut cfg = HumanConfig::srex();
    cfg.tremor = Some(Tremor::pathological());
    let q = srex_home();
    let mut arm = HumanArm::new(cfg, model.clone(), q, 3);
    arm.reset(&q);
    let q0 = arm.state().0;
    let h = 50e-6;
    let mut peak: f64 = 0.0;
    for k in 0..40_000 {
        arm.advance(&q, &V7::zeros(), k as f64 * h, h);
        if k > 4000 {
            peak = peak.max((arm.state().0[6] - q0[6]).abs());
        }
    }
    let (a, m, k) = (0.3, 0.3, cfg.cuff_stiffness[6] + cfg.passive_stiffness[6]);
    assert!(peak > a * (1.0 - m) / k * 0.8 && peak < a * (1.0 + m) / k * 1.3, "wrist tremor amplitude {peak} rad, quasi-static {} … {}", a * (1.0 - m) / k, a * (1.0 + m) / k);

    let mut cfg = HumanConfig::srex();
    cfg.spasticity = Some(Spasticity::elbow());
    let mut arm = HumanArm::new(cfg, model, q, 3);
    arm.reset(&q);
    // Extend the elbow (joint 4) at 1.5 rad/s, well above the 0.52 rad/s threshold.
    let mut qe = q;
    let mut max_resist: f64 = 0.0;
    for k in 0..8000 {
        qe[3] -= 1.5 * h;
        let mut v = V7::zeros();
        v[3] = -1.5;
        arm.advance(&qe, &v, k as f64 * h, h);
        max_resist = max_resist.max(arm.last_torques().1[3]);
    }
    // s = 1.5 − 0.52 ≈ 0.98 rad/s, K_r s = 1.96 N·m < τ_max: activation → K_r s / τ_max.
    let expect = 2.0 * (1.5 - 0.52);
    assert!(max_resist > 0.7 * expect && max_resist <= 5.0, "spastic torque {max_resist} N·m, expected ≈ {expect}");
}

/// The arm's state is recorded with the `srex` profile (one per sample, the arm's own chain:
/// the cuffs deflect, so `q_h ≠ q`), not without an arm; recording it changes no signal.
#[test]
fn the_arm_on_cuffs_is_recorded_and_only_then() {
    let t = task();
    let cfg = srex_cfg(PlantKind::Analytic, 0.3);
    let r = run(&cfg, &t).unwrap();
    let rec = &r.recording;
    assert!(rec.has_arm());
    assert_eq!((rec.q_h.len(), rec.qd_h.len()), (rec.len(), rec.len()));
    assert_eq!(ARM_SIGNALS.map(|s| s.0), ["q_h", "qd_h"]);
    assert_eq!(rec.arm_signal("q_h").unwrap(), &rec.q_h[..]);
    let deflection = rec.q_h.iter().zip(&rec.q).map(|(h, q)| (h - q).amax()).fold(0.0, f64::max);
    assert!(deflection > 1e-3 && deflection < 0.2, "cuff deflection {deflection} rad");
    assert!(rec.q_h.iter().chain(&rec.qd_h).all(|v| v.iter().all(|x| x.is_finite())));
    // The first sample is the arm after `reset`, in static equilibrium against the start pose.
    let mut arm = HumanArm::new(HumanConfig::srex(), TruthConfig::with_subject(Subject::A).human_model().unwrap(), t.reference(0.0).q, cfg.seeds().human);
    arm.reset(&rec.q[0]);
    assert_eq!(rec.q_h[0], arm.state().0);
    // Sample k carries it and replays it.
    let s = rec.sample(5).unwrap();
    assert_eq!(s.arm, Some((rec.q_h[5], rec.qd_h[5])));
    // Without an arm: nothing stored, no arm in the samples.
    let mut ideal = cfg.clone();
    ideal.human = None;
    let r2 = run(&ideal, &t).unwrap();
    assert!(!r2.recording.has_arm() && r2.recording.q_h.capacity() == 0 && r2.recording.qd_h.capacity() == 0);
    assert_eq!(r2.recording.sample(0).unwrap().arm, None);
}

/// A recording's arm arrays stay aligned with `t` when samples with and without an arm mix.
#[test]
fn arm_arrays_stay_aligned() {
    let z = V7::zeros();
    let mut rec = Recording::<7>::new(RunMetadata::default(), &[], 4);
    let s = |k: usize, arm| Sample { t: k as f64, q: z, qd: z, meas: mstfl_core::Measurement { q: z, qd: z }, reference: mstfl_core::Reference { q: z, qd: z, qdd: z }, tau: z, tau_ex: z, x_d: nalgebra::Vector3::zeros(), x: nalgebra::Vector3::zeros(), arm, terms: &[] };
    rec.push(&s(0, None));
    assert!(!rec.has_arm());
    rec.push(&s(1, Some((V7::repeat(1.0), V7::repeat(2.0)))));
    rec.push(&s(2, None));
    assert_eq!(rec.q_h.len(), 3);
    assert!(rec.q_h[0].iter().all(|x| x.is_nan()) && rec.q_h[1] == V7::repeat(1.0) && rec.qd_h[1] == V7::repeat(2.0) && rec.q_h[2].iter().all(|x| x.is_nan()));
}
