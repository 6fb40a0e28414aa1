//! Shared test helpers: a computed-torque PD loop (test-only stand-in for the controllers).
#![allow(dead_code)]

use nalgebra::SVector;
use srex_model::{Model, Workspace, forward_kinematics, rnea};
use srex_sim::*;

pub const TS: f64 = srex_sim::PAPER_SAMPLE_PERIOD_S;

/// Computed torque on `nominal` with PD gains `kp` (1/s²), `kd` (1/s); records every step.
pub fn run_ctc<P: Plant<7>, T: Trajectory<7>>(
    plant: &mut P,
    nominal: &Model<f64, 7>,
    task: &T,
    sensor: SensorConfig,
    sensor_seed: u64,
    duration: f64,
    kp: f64,
    kd: f64,
) -> Recording<7> {
    let mut ws = Workspace::new();
    let mut sensor = Sensor::<7>::new(sensor, TS, sensor_seed);
    let r0 = task.reference(0.0);
    plant.reset(&r0.q, &r0.qd);
    let steps = (duration / TS).round() as usize;
    let meta = RunMetadata { controller: "CTC-test".into(), subject: "A".into(), plant: "test".into(), task: "test".into(), seed: 1, sample_period_s: TS, ..Default::default() };
    let mut rec = Recording::new(meta, &["v", "e"], steps);
    for k in 0..steps {
        let t = k as f64 * TS;
        let (q, qd) = plant.state();
        let meas = sensor.measure(&q, &qd);
        let (qm, qdm) = (meas.q, meas.qd);
        let r = task.reference(t);
        let e = qm - r.q;
        let v = r.qdd - e * kp - (qdm - r.qd) * kd;
        let tau = rnea(nominal, &mut ws, &qm, &qdm, &v);
        forward_kinematics(nominal, &mut ws, &q);
        let x = ws.tool_pose().translation.vector;
        let x_d = task.cartesian(t).unwrap_or(x);
        let tau_ex = plant.applied().disturbance;
        rec.push(&Sample { t, q, qd, meas, reference: r, tau, tau_ex, x_d, x, arm: None, terms: &[v, e] });
        plant.step(&tau, TS);
    }
    rec
}

pub fn zeros() -> SVector<f64, 7> {
    SVector::zeros()
}
