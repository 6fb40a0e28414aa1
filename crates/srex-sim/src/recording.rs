//! Everything a closed-loop run produces, one sample per control step.

use mstfl_core::{Measurement, Reference};
use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Run metadata, written to the `/metadata` MCAP topic and kept with the recording.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunMetadata {
    /// Controller name, e.g. `"MSTFLTDC"`, `"STSMC"`.
    pub controller: String,
    /// Gains as free-form JSON (e.g. `{"rho": 3.2, "lambda1": 10.0}`).
    pub gains: serde_json::Value,
    /// Subject label, e.g. `"A"`.
    pub subject: String,
    /// Plant label, e.g. `"rapier"` or `"analytic"`.
    pub plant: String,
    /// Task label, e.g. `"triangle"`.
    pub task: String,
    /// Master seed of the run.
    pub seed: u64,
    /// Control period `t_s`, s.
    pub sample_period_s: f64,
    /// Anything else (plant options, sensor settings, software version, …).
    pub extra: BTreeMap<String, serde_json::Value>,
}

/// The per-joint signals of a [`Recording`], in CSV/MCAP order: `(name, unit, meaning)`. These
/// names are the one vocabulary of the project: [`Recording`]'s fields, CSV column groups
/// (`<name>_<joint>`), MCAP message fields and the Python `RunResult` attributes. Desired
/// signals carry the suffix `_d`, measured ones `_meas`.
pub const JOINT_SIGNALS: [(&str, &str, &str); 9] = [
    ("q", "rad", "true joint position"),
    ("qd", "rad/s", "true joint velocity"),
    ("q_meas", "rad", "measured joint position (what the controller saw)"),
    ("qd_meas", "rad/s", "measured joint velocity"),
    ("q_d", "rad", "desired joint position"),
    ("qd_d", "rad/s", "desired joint velocity"),
    ("qdd_d", "rad/s^2", "desired joint acceleration"),
    ("tau", "N m", "commanded torque (controller output after its saturation)"),
    ("tau_ex", "N m", "external disturbance applied by the plant"),
];

/// The signals of the subject's arm on compliant cuffs (`srex` profile with a subject,
/// [`crate::HumanArm`]), per joint in the exoskeleton's joint coordinates: `(name, unit,
/// meaning)`. Recorded only when the plant has such an arm ([`Recording::has_arm`]); a run
/// without one stores nothing for them (empty `Vec`s), writes no CSV columns and no MCAP
/// topic for them, and Python gives `None`.
pub const ARM_SIGNALS: [(&str, &str, &str); 2] = [("q_h", "rad", "subject's arm joint position (the compliant arm on the cuffs)"), ("qd_h", "rad/s", "subject's arm joint velocity")];

/// The Cartesian signals of a [`Recording`] (3-vectors, base frame): `(name, unit, meaning)`.
pub const CARTESIAN_SIGNALS: [(&str, &str, &str); 2] = [("x_d", "m", "desired tool position"), ("x", "m", "actual tool position (FK of the true q)")];

/// One control step's worth of signals, pushed by the runner with [`Recording::push`].
/// Units: rad, rad/s, rad/s², N·m, m, s.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a, const N: usize> {
    /// Time of the sample, s.
    pub t: f64,
    /// True joint position, rad.
    pub q: SVector<f64, N>,
    /// True joint velocity, rad/s.
    pub qd: SVector<f64, N>,
    /// What the controller measured (`q_meas`, `qd_meas`).
    pub meas: Measurement<f64, N>,
    /// What the controller was asked to track (`q_d`, `qd_d`, `qdd_d`).
    pub reference: Reference<f64, N>,
    /// Commanded torque (controller output, after its own saturation), N·m.
    pub tau: SVector<f64, N>,
    /// External disturbance applied by the plant, N·m.
    pub tau_ex: SVector<f64, N>,
    /// Desired tool position (base frame), m.
    pub x_d: Vector3<f64>,
    /// Actual tool position, FK of the true `q` (base frame), m.
    pub x: Vector3<f64>,
    /// The subject's arm `(q_h, q̇_h)` (rad, rad/s; [`ARM_SIGNALS`]) when the plant has an
    /// arm on cuffs ([`crate::Plant::arm_state`]), else `None`.
    pub arm: Option<(SVector<f64, N>, SVector<f64, N>)>,
    /// Controller terms, one per entry of [`Recording::term_names`], in that order (units as
    /// the controller defines them). Must have exactly that length.
    pub terms: &'a [SVector<f64, N>],
}

/// All signals of a run, as parallel arrays indexed by sample `k` (struct-of-arrays, so the
/// metrics and plots read contiguous slices and a push is a few `Vec::push`es).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording<const N: usize> {
    /// Run metadata.
    pub metadata: RunMetadata,
    /// Time, s.
    pub t: Vec<f64>,
    /// True position, rad.
    pub q: Vec<SVector<f64, N>>,
    /// True velocity, rad/s.
    pub qd: Vec<SVector<f64, N>>,
    /// Measured position, rad.
    pub q_meas: Vec<SVector<f64, N>>,
    /// Measured velocity, rad/s.
    pub qd_meas: Vec<SVector<f64, N>>,
    /// Desired position, rad.
    pub q_d: Vec<SVector<f64, N>>,
    /// Desired velocity, rad/s.
    pub qd_d: Vec<SVector<f64, N>>,
    /// Desired acceleration, rad/s².
    pub qdd_d: Vec<SVector<f64, N>>,
    /// Commanded torque, N·m.
    pub tau: Vec<SVector<f64, N>>,
    /// Disturbance torque, N·m.
    pub tau_ex: Vec<SVector<f64, N>>,
    /// Desired tool position, m.
    pub x_d: Vec<Vector3<f64>>,
    /// Actual tool position, m.
    pub x: Vec<Vector3<f64>>,
    /// The subject's arm joint position `q_h`, rad ([`ARM_SIGNALS`]): one per sample when the
    /// run has an arm on cuffs ([`Recording::has_arm`]), empty otherwise (no memory paid).
    pub q_h: Vec<SVector<f64, N>>,
    /// The subject's arm joint velocity `q̇_h`, rad/s; as [`Recording::q_h`].
    pub qd_h: Vec<SVector<f64, N>>,
    term_names: Vec<String>,
    /// Flattened terms: sample `k`, term `j` at `k · n_terms + j`.
    terms: Vec<SVector<f64, N>>,
}

impl<const N: usize> Recording<N> {
    /// An empty recording with the controller's term names (e.g. `["s", "Q", "h_hat", …]`)
    /// and room for `capacity` samples.
    pub fn new(metadata: RunMetadata, term_names: &[&str], capacity: usize) -> Self {
        Self {
            metadata,
            t: Vec::with_capacity(capacity),
            q: Vec::with_capacity(capacity),
            qd: Vec::with_capacity(capacity),
            q_meas: Vec::with_capacity(capacity),
            qd_meas: Vec::with_capacity(capacity),
            q_d: Vec::with_capacity(capacity),
            qd_d: Vec::with_capacity(capacity),
            qdd_d: Vec::with_capacity(capacity),
            tau: Vec::with_capacity(capacity),
            tau_ex: Vec::with_capacity(capacity),
            x_d: Vec::with_capacity(capacity),
            x: Vec::with_capacity(capacity),
            // Allocated by the first sample that carries an arm.
            q_h: Vec::new(),
            qd_h: Vec::new(),
            term_names: term_names.iter().map(|s| s.to_string()).collect(),
            terms: Vec::with_capacity(capacity * term_names.len()),
        }
    }

    /// The per-joint signal `name` (one of [`JOINT_SIGNALS`]), or `None`.
    pub fn joint_signal(&self, name: &str) -> Option<&[SVector<f64, N>]> {
        Some(match name {
            "q" => &self.q,
            "qd" => &self.qd,
            "q_meas" => &self.q_meas,
            "qd_meas" => &self.qd_meas,
            "q_d" => &self.q_d,
            "qd_d" => &self.qd_d,
            "qdd_d" => &self.qdd_d,
            "tau" => &self.tau,
            "tau_ex" => &self.tau_ex,
            _ => return None,
        })
    }

    /// The arm signal `name` (one of [`ARM_SIGNALS`]), or `None`; empty without an arm.
    pub fn arm_signal(&self, name: &str) -> Option<&[SVector<f64, N>]> {
        Some(match name {
            "q_h" => &self.q_h,
            "qd_h" => &self.qd_h,
            _ => return None,
        })
    }

    /// True if the run recorded the subject's arm ([`Recording::q_h`], [`Recording::qd_h`]
    /// hold one entry per sample).
    pub fn has_arm(&self) -> bool {
        !self.q_h.is_empty()
    }

    /// Append one sample. `sample.terms` holds one vector per [`Recording::term_names`]
    /// entry; missing terms are recorded as zero and extra ones dropped, so the arrays stay
    /// aligned. The arm: nothing is stored while no sample carried one; from the first that
    /// does, `q_h`/`qd_h` hold one entry per sample, NaN for samples without it (so they stay
    /// aligned with `t`).
    pub fn push(&mut self, s: &Sample<'_, N>) {
        match (&s.arm, self.q_h.is_empty()) {
            (Some((q_h, qd_h)), _) => {
                let nan = SVector::repeat(f64::NAN);
                if self.q_h.capacity() == 0 {
                    // The recording's capacity, as for the other signals.
                    self.q_h.reserve_exact(self.t.capacity().saturating_sub(self.q_h.len()));
                    self.qd_h.reserve_exact(self.t.capacity().saturating_sub(self.qd_h.len()));
                }
                self.q_h.resize(self.t.len(), nan);
                self.qd_h.resize(self.t.len(), nan);
                self.q_h.push(*q_h);
                self.qd_h.push(*qd_h);
            }
            (None, false) => {
                self.q_h.push(SVector::repeat(f64::NAN));
                self.qd_h.push(SVector::repeat(f64::NAN));
            }
            (None, true) => {}
        }
        self.t.push(s.t);
        self.q.push(s.q);
        self.qd.push(s.qd);
        self.q_meas.push(s.meas.q);
        self.qd_meas.push(s.meas.qd);
        self.q_d.push(s.reference.q);
        self.qd_d.push(s.reference.qd);
        self.qdd_d.push(s.reference.qdd);
        self.tau.push(s.tau);
        self.tau_ex.push(s.tau_ex);
        self.x_d.push(s.x_d);
        self.x.push(s.x);
        let n = self.term_names.len();
        for j in 0..n {
            self.terms.push(s.terms.get(j).copied().unwrap_or_else(SVector::zeros));
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if no sample was pushed.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Names of the controller-term channels.
    pub fn term_names(&self) -> &[String] {
        &self.term_names
    }

    /// Controller term `j` at sample `k`.
    pub fn term(&self, k: usize, j: usize) -> &SVector<f64, N> {
        &self.terms[k * self.term_names.len() + j]
    }

    /// All terms of sample `k`, in [`Recording::term_names`] order.
    pub fn terms_at(&self, k: usize) -> &[SVector<f64, N>] {
        let n = self.term_names.len();
        &self.terms[k * n..(k + 1) * n]
    }

    /// Sample `k` as the runner pushed it (`None` when `k ≥ len()`), e.g. to replay a
    /// recording into a streaming log.
    pub fn sample(&self, k: usize) -> Option<Sample<'_, N>> {
        let n = self.term_names.len();
        Some(Sample {
            t: *self.t.get(k)?,
            q: *self.q.get(k)?,
            qd: *self.qd.get(k)?,
            meas: Measurement { q: *self.q_meas.get(k)?, qd: *self.qd_meas.get(k)? },
            reference: Reference { q: *self.q_d.get(k)?, qd: *self.qd_d.get(k)?, qdd: *self.qdd_d.get(k)? },
            tau: *self.tau.get(k)?,
            tau_ex: *self.tau_ex.get(k)?,
            x_d: *self.x_d.get(k)?,
            x: *self.x.get(k)?,
            arm: match (self.q_h.get(k), self.qd_h.get(k)) {
                (Some(q), Some(qd)) => Some((*q, *qd)),
                _ => None,
            },
            terms: self.terms.get(k * n..(k + 1) * n)?,
        })
    }

    /// Joint tracking error `e_k = q_k − q_d,k`, rad.
    pub fn joint_error(&self) -> Vec<SVector<f64, N>> {
        self.q.iter().zip(&self.q_d).map(|(q, qd)| q - qd).collect()
    }

    /// Cartesian error `x_k − x_d,k`, m.
    pub fn cartesian_error(&self) -> Vec<Vector3<f64>> {
        self.x.iter().zip(&self.x_d).map(|(x, xd)| x - xd).collect()
    }
}
