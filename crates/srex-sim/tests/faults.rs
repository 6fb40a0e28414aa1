//! Fault injection in the closed loop (`srex_sim::faults`): each fault acts where and when its
//! documentation says, the controller's supervision sees what it should, the operator resets a
//! latched controller on its schedule, an inactive schedule changes nothing, and the
//! configuration is validated and serialised like the rest of `RunConfig`.

use mstfl_core::{FaultKind, Signal};
use srex_model::Subject;
use srex_sim::faults::{ControllerClock, DEFAULT_RESET_DELAY_S, FaultConfig, Injection, Operator, RandomFaults, ScheduledFault, StepStatus};
use srex_sim::*;

const P: f64 = PAPER_SAMPLE_PERIOD_S;
const ONSET_S: f64 = 0.4;
const K0: usize = 320; // ONSET_S / P

/// The srex profile, subject A, the recommended MSTFLTDC, deployment configuration, analytic
/// plant, 1 s.
fn srex() -> (RunConfig, TriangleTask<7>) {
    let c = RunConfig::srex(Subject::A, ControllerSpec::mstfltdc_paper(), 4);
    let mut c = recommended_setup(&c).unwrap().apply(c);
    c.plant = PlantKind::Analytic;
    c.deployment = true;
    c.duration_s = Some(1.0);
    let task = TriangleTask::new(&c.truth.nominal(), TriangleTaskConfig::srex_default());
    (c, task)
}

fn with(mut c: RunConfig, faults: &[Injection]) -> RunConfig {
    let list: Vec<_> = faults.iter().map(|f| ScheduledFault::new(ONSET_S, *f)).collect();
    c.faults = FaultConfig::injecting(&list).unwrap();
    c
}

fn measured(mut c: RunConfig) -> RunConfig {
    c.faults = FaultConfig { clock: ControllerClock::Measured, ..FaultConfig::none() };
    c
}

fn events(steps: &[StepStatus]) -> Vec<(usize, FaultKind)> {
    steps.iter().enumerate().filter_map(|(k, s)| s.event.map(|e| (k, e.kind))).collect()
}

#[test]
fn the_onset_sample_is_where_the_constant_says() {
    assert_eq!(ScheduledFault::new(ONSET_S, Injection::PowerLoss { duration_s: 0.1 }).start_sample(P), K0 as u64);
}

/// With no jitter, the measured clock equals the nominal one; then a run without faults, one
/// with the measured clock and one whose faults start after its end (the fault runtime and
/// the link wrapper in place but idle) are the same run, bit for bit.
#[test]
fn an_inactive_fault_schedule_is_transparent() {
    let (mut c, task) = srex();
    c.timing.jitter_s = 0.0;
    let plain = run(&c, &task).unwrap();
    let clock = run(&measured(c), &task).unwrap();
    let mut late = c;
    late.faults = FaultConfig::injecting(&[
        ScheduledFault::new(50.0, Injection::Spasm { joint: 3, torque_nm: 5.0, duration_s: 0.1 }),
        ScheduledFault::new(50.0, Injection::PowerLoss { duration_s: 0.1 }),
    ])
    .unwrap();
    let late = run(&late, &task).unwrap();
    for r in [&clock, &late] {
        assert_eq!(r.recording.q, plain.recording.q);
        assert_eq!(r.recording.q_meas, plain.recording.q_meas);
        assert_eq!(r.recording.qd_meas, plain.recording.qd_meas);
        assert_eq!(r.recording.tau, plain.recording.tau);
        for k in 0..plain.recording.len() {
            assert_eq!(r.recording.terms_at(k), plain.recording.terms_at(k), "terms at {k}");
        }
    }
    assert!(plain.supervision.steps.is_empty(), "a run without faults keeps no per-sample status");
    assert_eq!(late.supervision.steps.len(), late.recording.len());
    assert_eq!(late.supervision.counts.injected, 0);
}

#[test]
fn missed_cycles_hold_the_torque_and_the_next_call_gets_the_elapsed_time() {
    let (c, task) = srex();
    let r = run(&with(c, &[Injection::MissedCycles { cycles: 3 }]), &task).unwrap();
    let s = &r.supervision.steps;
    let tau = &r.recording.tau;
    for k in K0..K0 + 3 {
        assert!(!s[k].called, "sample {k} must be missed");
        assert_eq!(tau[k], tau[K0 - 1], "the drive holds the last command at {k}");
    }
    assert!(s[K0 - 1].called && s[K0 + 3].called);
    // The next call gets the four periods since the previous one (± the profile's jitter).
    let j = 2.0 * c.timing.jitter_s;
    assert!((s[K0 + 3].dt_s - 4.0 * P).abs() <= j + 1e-12, "dt = {} s, want 4 t_s = {} s", s[K0 + 3].dt_s, 4.0 * P);
    assert_eq!(events(s), vec![(K0 + 3, FaultKind::Late)], "one late sample, at the first call after the miss");
    assert_eq!((r.supervision.counts.missed_calls, r.supervision.counts.late), (3, 1));
    assert_eq!(r.fault, None);
}

#[test]
fn late_cycles_jitter_the_sample_instants_without_drift() {
    let (c, task) = srex();
    let dur = 0.5;
    let r = run(&with(c, &[Injection::LateCycles { jitter_fraction: 0.5, duration_s: dur }]), &task).unwrap();
    let s = &r.supervision.steps;
    let n = (dur / P).round() as usize;
    let dts: Vec<f64> = s[K0 + 1..K0 + n].iter().map(|x| x.dt_s).collect();
    let (lo, hi) = dts.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let j = 2.0 * c.timing.jitter_s + 1e-12;
    assert!(lo >= 0.5 * P - j && hi <= 1.5 * P + j, "dt in [{lo}, {hi}] s, want within t_s (1 ± 0.5)");
    assert!(lo < 0.6 * P && hi > 1.4 * P, "dt must span the ±50 % (got [{lo}, {hi}] s)");
    // The instants jitter about k t_s: no drift.
    assert!((s[K0 + n].t_real_s - (K0 + n) as f64 * P).abs() <= c.timing.jitter_s + 1e-12);
    assert!(events(s).is_empty(), "±50 % is inside the dt window [0.5, 2] t_s: no event");
}

#[test]
fn a_position_spike_is_rejected_and_the_torque_held() {
    let (c, task) = srex();
    let base = run(&measured(c), &task).unwrap();
    let r = run(&with(c, &[Injection::PositionSpike { joint: 3, amplitude_rad: 0.1 }]), &task).unwrap();
    assert!((r.recording.q_meas[K0][3] - base.recording.q_meas[K0][3] - 0.1).abs() < 1e-12);
    assert_eq!(r.recording.q_meas[K0 + 1][3], base.recording.q_meas[K0 + 1][3], "one sample only; the plant has not moved differently yet");
    assert_eq!(events(&r.supervision.steps), vec![(K0, FaultKind::Jump)]);
    let e = r.supervision.steps[K0].event.unwrap();
    assert_eq!((e.signal, e.joint), (Signal::Position, Some(3)));
    assert_eq!(r.recording.tau[K0], r.recording.tau[K0 - 1]);
}

#[test]
fn a_dropout_repeats_the_frame_and_a_long_one_latches_until_the_operator_resets() {
    let (c, task) = srex();
    let r = run(&with(c, &[Injection::Dropout { samples: 10 }]), &task).unwrap();
    let rec = &r.recording;
    for k in K0..K0 + 10 {
        assert_eq!((rec.q_meas[k], rec.qd_meas[k]), (rec.q_meas[K0 - 1], rec.qd_meas[K0 - 1]), "stale frame at {k}");
        assert_eq!(rec.tau[k], rec.tau[K0 - 1]);
    }
    assert_eq!(events(&r.supervision.steps), (K0..K0 + 10).map(|k| (k, FaultKind::Stale)).collect::<Vec<_>>());
    assert_eq!(r.supervision.counts.latches, 0);

    let mut long = with(c, &[Injection::Dropout { samples: 40 }]);
    long.duration_s = Some(2.0);
    let r = run(&long, &task).unwrap();
    let s = &r.supervision.steps;
    // 19 events, the 20th latches; the operator resets 0.1 s after the window ends.
    assert_eq!(r.supervision.counts.stale, 19);
    let first_latch = s.iter().position(|x| x.latched.is_some()).unwrap();
    assert_eq!(first_latch, K0 + 19);
    assert_eq!(s[first_latch].latched.unwrap().kind, FaultKind::Stale);
    let resets: Vec<usize> = s.iter().enumerate().filter(|(_, x)| x.reset).map(|(k, _)| k).collect();
    let delay = (DEFAULT_RESET_DELAY_S / P).round() as usize;
    assert_eq!(resets, vec![K0 + 40 + delay]);
    assert!(s[K0 + 19..=K0 + 40 + delay].iter().all(|x| x.latched.is_some()), "latched until the reset");
    assert!(s[K0 + 41 + delay].latched.is_none(), "the controller runs again after the reset");
    // The operator brings the reference back from where the arm was at the reset.
    let rec = &r.recording;
    let after = K0 + 41 + delay;
    assert!((rec.q_d[after] - rec.q_meas[after - 1]).amax() < 1e-6, "re-entry starts at the measured position");
    let task_q = task.reference(rec.t[after]).q;
    assert!((task_q - rec.q_meas[after - 1]).amax() > 1e-3, "the arm sagged away from the task while latched");
    let done = after + (Operator::default().reentry_s / P).round() as usize + 1;
    assert_eq!(rec.q_d[done], task.reference(rec.t[done]).q, "the task again after the re-entry");
    assert_eq!((r.supervision.counts.latches, r.supervision.counts.resets), (1, 1));
}

#[test]
fn a_stuck_encoder_freezes_one_joint_and_its_differenced_velocity() {
    let (c, task) = srex();
    let n = (0.2 / P).round() as usize;
    let r = run(&with(c, &[Injection::StuckEncoder { joint: 3, duration_s: 0.2 }]), &task).unwrap();
    let rec = &r.recording;
    for k in K0 + 1..K0 + n {
        assert_eq!(rec.q_meas[k][3], rec.q_meas[K0][3]);
        assert_eq!(rec.qd_meas[k][3], 0.0);
    }
    assert!(rec.q[K0 + n - 1][3] != rec.q[K0][3], "the joint itself moved");
    assert_ne!(rec.q_meas[K0 + n][3], rec.q_meas[K0][3], "it reads again after the window");
}

#[test]
fn a_count_jump_offsets_the_encoder_by_its_counts_and_its_velocity_spike_latches() {
    let (c, task) = srex();
    let base = run(&measured(c), &task).unwrap();
    let r = run(&with(c, &[Injection::CountJump { joint: 3, counts: 1000 }]), &task).unwrap();
    let step = c.sensor.resolution_rad();
    assert_eq!(r.recording.q_meas[..K0], base.recording.q_meas[..K0]);
    let d = r.recording.q_meas[K0][3] - base.recording.q_meas[K0][3];
    assert!((d - 1000.0 * step).abs() < 1e-12, "offset {d} rad, want {}", 1000.0 * step);
    // The backward difference sees 1000 counts in one period, 25 rad/s > q̇_max: latched.
    let l = r.supervision.steps[K0].latched.unwrap();
    assert_eq!((l.signal, l.joint, l.kind), (Signal::Velocity, Some(3), FaultKind::OutOfRange));
}

#[test]
fn velocity_noise_is_gaussian_with_its_standard_deviation_only_over_the_window() {
    let (c, task) = srex();
    let n = (0.5 / P).round() as usize;
    let r = run(&with(c, &[Injection::VelocityNoise { std_rad_s: 0.2, duration_s: 0.5 }]), &task).unwrap();
    let (rec, s) = (&r.recording, &r.supervision.steps);
    // The noise is what the velocity adds to the measured positions' backward difference.
    let noise = |k: usize| rec.qd_meas[k] - (rec.q_meas[k] - rec.q_meas[k - 1]) / (s[k].t_real_s - s[k - 1].t_real_s);
    let inside: Vec<f64> = (K0..K0 + n).flat_map(|k| noise(k).iter().copied().collect::<Vec<_>>()).collect();
    let mean = inside.iter().sum::<f64>() / inside.len() as f64;
    let std = (inside.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / inside.len() as f64).sqrt();
    assert!((std - 0.2).abs() < 0.01 && mean.abs() < 0.01, "std {std}, mean {mean} over {} draws (want 0.2, 0)", inside.len());
    for k in (1..K0).chain(K0 + n..rec.len()) {
        assert!(noise(k).amax() < 1e-6, "no noise at {k}: {}", noise(k).amax());
    }
}

#[test]
fn actuation_faults_change_what_the_drive_receives_over_their_window() {
    let (c, task) = srex();
    let tau_max = [40.0, 40.0, 20.0, 20.0, 5.0, 5.0, 5.0];
    let n = (0.2 / P).round() as usize;
    let d = c.timing.actuation_delay_samples;
    // Amplifier at 25 %: clamped, and the clamp is reached.
    let r = run(&with(c, &[Injection::AmplifierSaturation { fraction: 0.25, duration_s: 0.2 }]), &task).unwrap();
    let s = &r.supervision.steps;
    let mut clamped = false;
    for k in K0..K0 + n {
        for i in 0..7 {
            assert!(s[k].drive_command[i].abs() <= 0.25 * tau_max[i] + 1e-12);
            clamped |= s[k].drive_command[i].abs() == 0.25 * tau_max[i];
        }
    }
    assert!(clamped, "the reduced limit must bind somewhere");
    assert_eq!(s[K0 - 1].drive_command, r.recording.tau[K0 - 1 - d]);
    // Power loss: nothing reaches the drive.
    let r = run(&with(c, &[Injection::PowerLoss { duration_s: 0.2 }]), &task).unwrap();
    let s = &r.supervision.steps;
    assert!((K0..K0 + n).all(|k| s[k].drive_command == nalgebra::SVector::<f64, 7>::zeros()));
    assert_eq!(s[K0 + n].drive_command, r.recording.tau[K0 + n - d]);
    // Comm delay: the command of 8 more periods ago, then back to the profile's delay.
    let r = run(&with(c, &[Injection::CommDelay { samples: 8, duration_s: 0.2 }]), &task).unwrap();
    let s = &r.supervision.steps;
    for k in K0..K0 + n {
        assert_eq!(s[k].drive_command, r.recording.tau[k - d - 8], "at {k}");
    }
    assert_eq!(s[K0 + n].drive_command, r.recording.tau[K0 + n - d]);
}

#[test]
fn plant_faults_change_the_motion_from_their_onset_only() {
    let (c, task) = srex();
    let base = run(&measured(c), &task).unwrap();
    for f in [Injection::Spasm { joint: 3, torque_nm: 5.0, duration_s: 0.3 }, Injection::Payload { mass_kg: 1.0 }] {
        let r = run(&with(c, &[f]), &task).unwrap();
        assert_eq!(r.recording.q[..=K0], base.recording.q[..=K0], "{f:?}");
        let dq = (r.recording.q[K0 + 40] - base.recording.q[K0 + 40]).amax();
        assert!(dq > 1e-5, "{f:?} moved the arm by only {dq} rad in 50 ms");
    }
}

#[test]
fn random_faults_are_seeded_and_keep_everything_finite() {
    let (mut c, task) = srex();
    c.duration_s = Some(4.0);
    c.faults = FaultConfig { clock: ControllerClock::Measured, random: Some(RandomFaults { mean_interval_s: 0.1, start_s: 0.3 }), operator: Some(Operator::default()), ..FaultConfig::none() };
    let a = run(&c, &task).unwrap();
    let b = run(&c, &task).unwrap();
    assert_eq!(a.recording.q, b.recording.q);
    assert_eq!(a.supervision.counts, b.supervision.counts);
    let mut other = c;
    other.seed += 1;
    let o = run(&other, &task).unwrap();
    assert_ne!(a.supervision.counts, o.supervision.counts);
    assert!(a.supervision.counts.injected >= 8, "{:?}", a.supervision.counts);
    for k in 0..a.recording.len() {
        assert!(a.recording.q[k].iter().chain(a.recording.tau[k].iter()).chain(a.recording.qd_meas[k].iter()).all(|x| x.is_finite()), "non-finite at {k}");
    }
}

#[test]
fn the_configuration_is_validated_naming_the_field() {
    let (c, _) = srex();
    let field = |f: Injection| run_err(with(c, &[f]));
    fn run_err(c: RunConfig) -> String {
        c.validate().unwrap_err().field
    }
    assert_eq!(field(Injection::Spasm { joint: 7, torque_nm: 1.0, duration_s: 0.1 }), "faults.scheduled[0].joint");
    assert_eq!(field(Injection::Spasm { joint: 3, torque_nm: 1.0, duration_s: f64::NAN }), "faults.scheduled[0].duration_s");
    assert_eq!(field(Injection::LateCycles { jitter_fraction: 0.95, duration_s: 0.1 }), "faults.scheduled[0].jitter_fraction");
    assert_eq!(field(Injection::MissedCycles { cycles: 0 }), "faults.scheduled[0].cycles");
    assert_eq!(field(Injection::CommDelay { samples: 65, duration_s: 0.1 }), "faults.scheduled[0].samples");
    assert_eq!(field(Injection::Payload { mass_kg: -1.0 }), "faults.scheduled[0].mass_kg");
    assert_eq!(field(Injection::CountJump { joint: 0, counts: 0 }), "faults.scheduled[0].counts");
    let mut start = with(c, &[Injection::PowerLoss { duration_s: 0.1 }]);
    start.faults = FaultConfig::injecting(&[ScheduledFault::new(-1.0, Injection::PowerLoss { duration_s: 0.1 })]).unwrap();
    assert_eq!(run_err(start), "faults.scheduled[0].start_s");
    let mut nominal = with(c, &[Injection::PowerLoss { duration_s: 0.1 }]);
    nominal.faults.clock = ControllerClock::Nominal;
    assert_eq!(run_err(nominal), "faults.clock");
    let mut reset = with(c, &[Injection::PowerLoss { duration_s: 0.1 }]);
    reset.faults.operator = Some(Operator { reset_delay_s: f64::INFINITY, ..Operator::default() });
    assert_eq!(run_err(reset), "faults.operator.reset_delay_s");
    reset.faults.operator = Some(Operator { reentry_s: -1.0, ..Operator::default() });
    assert_eq!(run_err(reset), "faults.operator.reentry_s");
    // The spasm and the payload need the drive train; a count jump needs an encoder.
    let ideal = RunConfig::paper(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
    assert_eq!(run_err(with(ideal, &[Injection::Payload { mass_kg: 1.0 }])), "faults.scheduled[0].kind");
    let mut no_encoder = with(c, &[Injection::CountJump { joint: 1, counts: 5 }]);
    no_encoder.sensor.counts_per_rev = 0;
    assert_eq!(run_err(no_encoder), "faults.scheduled[0].kind");
    assert_eq!(faults::FaultList::new(&[ScheduledFault::new(1.0, Injection::PowerLoss { duration_s: 0.1 }); 17]).unwrap_err().field, "scheduled");
    assert!(with(c, &faults::standard_faults()[..]).validate().is_ok());
}

#[test]
fn the_configuration_round_trips_through_json() {
    let cfg = FaultConfig {
        random: Some(RandomFaults { mean_interval_s: 5.0, start_s: 2.0 }),
        ..FaultConfig::injecting(&[ScheduledFault::new(3.0, Injection::Spasm { joint: 3, torque_nm: 5.0, duration_s: 0.3 }), ScheduledFault::new(4.0, Injection::MissedCycles { cycles: 3 })]).unwrap()
    };
    let json = serde_json::to_value(cfg).unwrap();
    assert_eq!(json["clock"], "measured");
    assert_eq!(json["scheduled"][0], serde_json::json!({"start_s": 3.0, "kind": "spasm", "joint": 3, "torque_nm": 5.0, "duration_s": 0.3}));
    assert_eq!(json["scheduled"].as_array().unwrap().len(), 2);
    let back: FaultConfig = serde_json::from_value(json).unwrap();
    assert_eq!(back, cfg);
    let too_many = serde_json::json!({"clock": "measured", "scheduled": vec![serde_json::json!({"start_s": 1.0, "kind": "power_loss", "duration_s": 0.1}); 17], "random": null, "operator": null});
    assert!(serde_json::from_value::<FaultConfig>(too_many).is_err());
}

/// The re-entry blend starts at the held position at rest, ends on the task, and its
/// velocity and acceleration are the derivatives of its position (central differences).
#[test]
fn the_operators_reentry_blend_is_smooth_and_ends_on_the_task() {
    let (_, task) = srex();
    let op = Operator { reset_delay_s: 0.1, reentry_s: 0.8 };
    let q_r = task.reference(0.0).q + nalgebra::SVector::<f64, 7>::repeat(0.2);
    let t_r = 2.0;
    let at = |t: f64| op.reentry(&task.reference(t), &q_r, t - t_r);
    let start = at(t_r);
    assert_eq!((start.q, start.qd), (q_r, nalgebra::SVector::zeros()));
    assert_eq!(at(t_r + 0.81), task.reference(t_r + 0.81));
    let h = 1e-5;
    for t in [2.1, 2.4, 2.7] {
        let (a, b, m) = (at(t - h), at(t + h), at(t));
        assert!(((b.q - a.q) / (2.0 * h) - m.qd).amax() < 1e-6, "q̇ at {t}");
        assert!(((b.qd - a.qd) / (2.0 * h) - m.qdd).amax() < 1e-4, "q̈ at {t}");
    }
}
