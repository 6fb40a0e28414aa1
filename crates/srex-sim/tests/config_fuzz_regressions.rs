//! Edge configurations of the `run_config` fuzz target (`fuzz/`), replayed through the same
//! entry points (`RunConfig::validate`, `recommended_setup`, `run`) with the target's
//! invariants: a refusal names the field, and `validate` and `run` refuse the same field; a
//! configuration that validates runs, with finite commanded torques; the recommended setup of
//! a valid configuration is valid. The fuzzer found no violation; these are the corners of
//! the accepted ranges its corpus keeps.

use srex_model::Subject;
use srex_sim::{ControllerSpec, JointSineTask, PlantKind, RunConfig, SensorConfig, VelocitySource, recommended_setup, run};

fn paper() -> RunConfig {
    RunConfig::paper(Subject::A, ControllerSpec::mstfltdc_paper(), 1)
}
fn srex() -> RunConfig {
    RunConfig::srex(Subject::A, ControllerSpec::mstfltdc_paper(), 1)
}

/// `steps` control periods of `cfg`.
fn short(cfg: RunConfig, steps: usize) -> RunConfig {
    RunConfig { duration_s: Some(steps as f64 * cfg.sample_period_s), ..cfg }
}

#[test]
fn validate_and_run_refuse_the_same_field() {
    let task = JointSineTask::elbow_flexion();
    let edits: Vec<(&str, Box<dyn Fn(&mut RunConfig)>, fn() -> RunConfig)> = vec![
        ("friction.coulomb[3]", Box::new(|c| c.friction.coulomb[3] = -1e-300), paper),
        ("disturbance.freq_hz[1]", Box::new(|c| c.disturbance.freq_hz = [0.8, 0.2]), paper),
        ("sensor.counts_per_rev", Box::new(|c| c.sensor.counts_per_rev = SensorConfig::MAX_COUNTS_PER_REV + 1), paper),
        ("timing.jitter_s", Box::new(|c| c.timing.jitter_s = 0.25 * c.sample_period_s * (1.0 + 1e-15)), srex),
        ("tde_cutoff_hz", Box::new(|c| c.tde_cutoff_hz = 0.5 / c.sample_period_s), paper),
        ("sample_period_s", Box::new(|c| c.sample_period_s = f64::NAN), paper),
        ("substeps", Box::new(|c| c.substeps = 1), srex),
        ("substeps", Box::new(|c| c.substeps = 0), paper),
        ("human", Box::new(|c| c.truth.params.subject = None), srex),
        ("drive.stiffness.t2[6]", Box::new(|c| if let Some(d) = c.drive.as_mut() { d.stiffness.t2[6] = d.stiffness.t1[6] * 0.5 }), srex),
        ("human.spasticity.joint", Box::new(|c| if let Some(h) = c.human.as_mut() { h.spasticity = Some(srex_sim::Spasticity { joint: 7, ..srex_sim::Spasticity::elbow() }) }), srex),
        ("tde_delay_samples", Box::new(|c| c.tde_delay_samples = 9), paper),
        ("truth.params.subject.height_m", Box::new(|c| if let Some(s) = c.truth.params.subject.as_mut() { s.height_m = 2.5 + 1e-12 }), paper),
        ("nominal.scale", Box::new(|c| c.nominal = srex_sim::NominalSpec::ModelFree { scale: 5e-324 * 0.0 }), paper),
        ("truth.error.mass_rel", Box::new(|c| c.truth.error.mass_rel = 1.0), paper),
        ("initial_offset_rad", Box::new(|c| c.initial_offset_rad = f64::INFINITY), srex),
    ];
    for (field, edit, base) in edits {
        let mut cfg = short(base(), 2);
        edit(&mut cfg);
        let e = cfg.validate().expect_err(field);
        assert_eq!(e.field, field, "validate: {e}");
        assert!(!e.reason.is_empty());
        let e = run(&cfg, &task).expect_err(field);
        assert_eq!(e.field, field, "run: {e}");
        // recommended_setup checks the fields, not the controller (it replaces the TDE delay).
        if field != "tde_delay_samples" {
            assert_eq!(recommended_setup(&cfg).map(|_| ()).map_err(|e| e.field), Err(field.to_string()), "recommended_setup");
        }
    }
}

#[test]
fn corners_of_the_accepted_ranges_run_with_finite_torques() {
    let task = JointSineTask::elbow_flexion();
    let edits: Vec<(&str, Box<dyn Fn(&mut RunConfig)>, fn() -> RunConfig)> = vec![
        ("loads at their bounds", Box::new(|c| {
            c.friction.viscous.fill(1e3);
            c.friction.coulomb.fill(1e3);
            c.friction.epsilon = 10.0;
            c.disturbance.sine_amplitude.fill(1e4);
            c.disturbance.step_amplitude.fill(1e4);
            c.disturbance.freq_hz = [1e3, 1e3];
            c.disturbance.step_interval_s = 1e-4;
            c.disturbance.step_rise_s = 1e-4;
            c.disturbance.horizon_s = 100.0;
        }), paper),
        ("slowest loop, analytic plant, most substeps", Box::new(|c| {
            c.sample_period_s = srex_sim::MAX_SAMPLE_PERIOD_S;
            c.substeps = srex_sim::MAX_SUBSTEPS;
            c.plant = PlantKind::Analytic;
            c.tde_cutoff_hz = 0.5 / c.sample_period_s * (1.0 - 1e-12);
        }), paper),
        ("coarse noisy sensor, delayed", Box::new(|c| {
            c.sensor = SensorConfig { counts_per_rev: 1, velocity: VelocitySource::True, velocity_noise_std: 100.0, one_sample_delay: true };
            c.initial_offset_rad = 0.5;
        }), paper),
        ("srex, deployment, jitter and delay at their bounds", Box::new(|c| {
            c.deployment = true;
            c.timing.jitter_s = 0.25 * c.sample_period_s;
            c.timing.actuation_delay_samples = srex_sim::MAX_ACTUATION_DELAY_SAMPLES;
            c.tde_delay_samples = 8;
            c.initial_offset_rad = -0.5;
        }), srex),
        ("srex with tremor and spasticity at their bounds", Box::new(|c| {
            if let Some(h) = c.human.as_mut() {
                h.tremor = Some(srex_sim::Tremor { freq_hz: 100.0, amplitude: nalgebra::SVector::repeat(100.0), modulation_depth: 1.0, modulation_hz: 100.0 });
                h.spasticity = Some(srex_sim::Spasticity { delay_s: 0.0, threshold_rad_s: 0.0, gain: 1e3, activation_s: 1e-300, torque_max: 1e3, ..srex_sim::Spasticity::elbow() });
                h.cuff_stiffness.fill(1e6);
            }
        }), srex),
    ];
    for (what, edit, base) in edits {
        for controller in ["MSTFLTDC", "STSMC", "TDC", "CTC", "PID"] {
            let mut cfg = base();
            cfg.controller = ControllerSpec::default_for(controller).expect("known name");
            edit(&mut cfg);
            let cfg = short(cfg, 8);
            if let Err(e) = cfg.validate() {
                panic!("{what}, {controller}: {e}");
            }
            if let Ok(setup) = recommended_setup(&cfg) {
                assert_eq!(setup.apply(cfg).validate(), Ok(()), "{what}, {controller}: the recommended setup is invalid");
            }
            let r = match run(&cfg, &task) {
                Ok(r) => r,
                Err(e) => panic!("{what}, {controller}: validates but does not run: {e}"),
            };
            assert_eq!(r.recording.len(), 8, "{what}, {controller}");
            for tau in &r.recording.tau {
                assert!(tau.iter().all(|x| x.is_finite()), "{what}, {controller}: torque {tau:?}");
            }
        }
    }
}
