//! MCAP logging and CSV export of a [`Recording`], or of a run as it runs ([`McapLog`]).
//!
//! # MCAP layout (Foxglove-compatible)
//!
//! Every channel uses message encoding `json` with a `jsonschema` schema; log and publish
//! times are the sample time in **nanoseconds** (`round(t · 10⁹)`, `t ≥ 0`). Vectors are JSON
//! arrays indexed by joint (0-based). Topics:
//!
//! | topic | schema | fields |
//! |---|---|---|
//! | `/metadata` | `srex_sim.RunMetadata` | one message at `t = 0`: [`srex_sim::RunMetadata`] plus `joints`, `term_names`, `samples` (the samples the run records; a stopped run has fewer) |
//! | `/joint_state` | `srex_sim.JointState` | `t` s; `q`, `qd` (true, rad, rad/s); `q_meas`, `qd_meas` (measured) |
//! | `/reference` | `srex_sim.Reference` | `t`; `q_d`, `qd_d`, `qdd_d` (rad, rad/s, rad/s²) |
//! | `/torque` | `srex_sim.Torque` | `t`; `tau` (commanded, N·m), `tau_ex` (disturbance, N·m) |
//! | `/controller_terms` | `srex_sim.ControllerTerms` | `t`; `terms`: an object with one array per term name (mstfl-core `Output::TERM_NAMES`) |
//! | `/cartesian` | `srex_sim.Cartesian` | `t`; `x_d`, `x`, `cartesian_error` (`x − x_d`): objects `{x, y, z}` in m, base frame |
//! | `/arm_state` ([`ARM_TOPIC`]) | `srex_sim.ArmState` | only for a run with the subject's arm on cuffs (`srex` profile, [`srex_sim::ARM_SIGNALS`]): `t`; `q_h`, `qd_h` (rad, rad/s, the exoskeleton's joint coordinates). Registered with the first sample that carries the arm, written right after its `/joint_state`; a run without an arm has no such channel |
//!
//! With a [`Scene`] (every run the project writes: `mstfl simulate`, the reproductions, the
//! sweep, Python's `RunResult.save_mcap`) the log also carries the 3-D scene for Foxglove's
//! 3-D panel ([`SCENE_TOPICS`]; frames, equations and primitives in [`crate::scene`]):
//!
//! | topic | schema | fields |
//! |---|---|---|
//! | `/robot_description` | `std_msgs/String` | one message at `t = 0`: `data`, the URDF text (link names = frame names) |
//! | `/scene` | `foxglove.SceneUpdate` | one message at `t = 0`: `entities`, one per frame, `frame_locked`, lifetime 0 (forever): spheres at the joints, cylinders along the links and the subject's segments, m |
//! | `/tf` | `foxglove.FrameTransforms` | `transforms`: `{timestamp {sec, nsec}, parent_frame_id, child_frame_id, translation {x, y, z} m, rotation {x, y, z, w}}` for every frame, from the FK of the sample's true `q` (the subject's segments: of its `q_h` when it carries the arm, [`crate::scene`]) |
//!
//! and the URDF as the attachment `<robot>.urdf` (`srex.urdf`, media type `application/xml`,
//! log time 0), written right after the first chunk. `/tf` is not written for every sample:
//! at 800 Hz that is 13 times what a 3-D view redraws. It is written for the first logged
//! sample, then for the first logged sample of each later bin `⌊t · rate⌋` of
//! `1 / `[`McapOptions::scene_rate_hz`] s of simulated time (default [`SCENE_RATE_HZ`] = 60
//! Hz: one message per 1/60 s bin, at the paper's 1.25 ms every 13th or 14th sample), and
//! for the last sample pushed (even one `decimate` left out). A sample whose poses are not
//! finite has none ([`crate::scene`]: a diverged run's view stops at its last finite pose);
//! the next finite sample takes its place. `/tf`, `/scene` and `/robot_description` follow
//! the same chunks and flushes as the other topics.
//!
//! Field names are the simulator's signal names ([`srex_sim::JOINT_SIGNALS`],
//! [`srex_sim::CARTESIAN_SIGNALS`]), the same as the CSV columns and the Python attributes.
//!
//! # NaN and ±∞
//!
//! A diverging run has non-finite signals, and a log must show them. Numbers follow the
//! crate's JSON convention ([`crate::json`]): NaN, +∞ and −∞ are the strings `"NaN"`,
//! `"Infinity"` and `"-Infinity"`, and every number's schema is `oneOf: [number, enum ["NaN",
//! "Infinity", "-Infinity"]]`. JSON was kept over a binary encoding (ROS 2 `.msg` + CDR, which
//! keeps IEEE floats as they are): the topics, field names and schemas stay as they were,
//! Foxglove and every JSON tool read the messages without a schema compiler, and Python reads
//! a value with `float(x)` (numbers and the three strings alike) with the plain `mcap`
//! package, no `mcap-ros2-support`. The cost is that a tool reading plain JSON sees a string
//! where a number was non-finite, which is the point: the old encoding wrote `null`, which a
//! reader cannot tell from a missing value. The CSV writes Rust's `NaN`, `inf`, `-inf`, which
//! Python's `float`, numpy and pandas parse.
//!
//! # Chunks and what a crash loses
//!
//! Messages go into zstd-compressed chunks (the only records that hold messages), built in
//! memory and written whole. A chunk is closed and written to the file (to the operating
//! system: `write(2)`) after the metadata, then after the first logged sample at or past
//! each multiple of [`McapOptions::flush_interval_s`] of simulated time (default
//! [`FLUSH_INTERVAL_S`] = 0.25 s), and whenever it reaches [`CHUNK_SIZE_BYTES`] (1 MiB)
//! uncompressed. A process killed at any instant (`SIGKILL`, a crash) therefore leaves a file
//! whose complete chunks hold every message up to the last flush; what is lost is the open
//! chunk: at most one flush interval of samples (0.25 s, 200 samples of 5 messages at the
//! paper's 1.25 ms period, and with a scene the interval's `/tf` messages, 15 at 60 Hz; fewer when the 1 MiB limit closes chunks first, e.g. at
//! `sample_period_s` below about 0.5 ms). A file cut inside a chunk (a kill during the chunk's
//! write) loses that chunk instead; the earlier ones are intact. Read such a file with a
//! streaming reader (Rust [`read_mcap_prefix`]; Python
//! `mcap.reader.NonSeekingReader(f).iter_messages(log_time_order=False)`, stopping at the
//! first error: with the default `log_time_order=True` it reads the whole file first) — it has
//! no summary section, so indexed readers (`make_reader` on a seekable file, `mcap info`)
//! reject it. The flushes reach the operating system, not the disk: after a power cut the
//! operating system's write-back delay (Linux: up to about 30 s by default) applies; the
//! file is `fsync`ed when it is closed ([`crate::atomic`]).

use crate::atomic::{FileError, write_atomic};
use crate::json::{self, number_schema};
use crate::scene::{Scene, Stamp};
use mcap::records::MessageHeader;
use mcap::write::NoSeek;
use mcap::{Compression, McapError, WriteOptions};
use serde::Serialize;
use serde_json::{Value, json};
use srex_model::Workspace;
use srex_sim::{Recording, RunMetadata, Sample};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;

/// Error of a logging or export call.
#[derive(Debug)]
pub enum LogError {
    /// Stream error.
    Io(std::io::Error),
    /// MCAP encoding or decoding error.
    Mcap(McapError),
    /// JSON encoding or decoding error.
    Json(serde_json::Error),
    /// A file could not be written (names the file and the operation).
    File(FileError),
    /// An invalid option (names it).
    Option(String),
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LogError::Io(e) | LogError::Mcap(McapError::Io(e)) => write!(f, "{e}"),
            LogError::Mcap(e) => write!(f, "MCAP error: {e}"),
            LogError::Json(e) if e.is_io() => write!(f, "{e}"),
            LogError::Json(e) => write!(f, "JSON error: {e}"),
            LogError::File(e) => write!(f, "{e}"),
            LogError::Option(m) => write!(f, "invalid option: {m}"),
        }
    }
}
impl std::error::Error for LogError {}
impl From<std::io::Error> for LogError {
    fn from(e: std::io::Error) -> Self {
        LogError::Io(e)
    }
}
impl From<McapError> for LogError {
    fn from(e: McapError) -> Self {
        LogError::Mcap(e)
    }
}
impl From<serde_json::Error> for LogError {
    fn from(e: serde_json::Error) -> Self {
        LogError::Json(e)
    }
}
impl From<FileError> for LogError {
    fn from(e: FileError) -> Self {
        LogError::File(e)
    }
}

/// Default [`McapOptions::flush_interval_s`]: 0.25 s of simulated time.
pub const FLUSH_INTERVAL_S: f64 = 0.25;
/// Uncompressed size at which a chunk is closed whatever the interval, bytes (1 MiB, the
/// `mcap` crate's default).
pub const CHUNK_SIZE_BYTES: u64 = 1 << 20;

/// Default [`McapOptions::scene_rate_hz`]: at most 60 `/tf` messages per second of
/// simulated time.
pub const SCENE_RATE_HZ: f64 = 60.0;

/// Options of [`write_mcap`] and [`McapLog`].
#[derive(Clone, Copy, Debug)]
pub struct McapOptions {
    /// Chunk compression. Default zstd.
    pub compression: Option<Compression>,
    /// Write every `decimate`-th sample (`1` = all, the default; `0` is treated as `1`).
    pub decimate: usize,
    /// Close the chunk and write it to the file every this much simulated time, s (default
    /// [`FLUSH_INTERVAL_S`]; must be `> 0`; `+∞` closes chunks at [`CHUNK_SIZE_BYTES`] only).
    /// The worst-case loss of a killed run (module docs).
    pub flush_interval_s: f64,
    /// Highest rate of the `/tf` messages, Hz of simulated time (default [`SCENE_RATE_HZ`];
    /// must be `> 0`; `+∞` publishes every logged sample). Module docs: which samples.
    pub scene_rate_hz: f64,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self { compression: Some(Compression::Zstd), decimate: 1, flush_interval_s: FLUSH_INTERVAL_S, scene_rate_hz: SCENE_RATE_HZ }
    }
}

/// Topic names of every log, in the order they are registered.
pub const TOPICS: [&str; 6] = ["/metadata", "/joint_state", "/reference", "/torque", "/controller_terms", "/cartesian"];

/// Topic of the subject's arm on cuffs (module docs), present only in a log of a run with one.
pub const ARM_TOPIC: &str = "/arm_state";

/// Topic names of the 3-D scene, registered after [`TOPICS`] when the log has a [`Scene`].
pub const SCENE_TOPICS: [&str; 3] = ["/tf", "/scene", "/robot_description"];

/// Schema names of [`SCENE_TOPICS`] (Foxglove's well-known `foxglove.*` schemas; the URDF as
/// ROS's `std_msgs/String`, a single `data` string).
pub const SCENE_SCHEMAS: [&str; 3] = ["foxglove.FrameTransforms", "foxglove.SceneUpdate", "std_msgs/String"];

fn arr(n: usize, desc: &str) -> Value {
    json!({"type": "array", "items": number_schema("NaN, Infinity and -Infinity as strings"), "minItems": n, "maxItems": n, "description": desc})
}

fn xyz(desc: &str) -> Value {
    json!({"type": "object", "description": desc, "properties": {
        "x": number_schema("m"), "y": number_schema("m"), "z": number_schema("m")}, "required": ["x", "y", "z"]})
}

fn schema(title: &str, props: Value) -> Value {
    let required: Vec<String> = props.as_object().map(|m| m.keys().cloned().collect()).unwrap_or_default();
    json!({"$schema": "https://json-schema.org/draft/2020-12/schema", "title": title, "type": "object",
           "description": "Numbers: NaN, +inf and -inf are the strings \"NaN\", \"Infinity\", \"-Infinity\".",
           "properties": props, "required": required})
}

fn ns(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

#[derive(Serialize)]
struct JointStateMsg<'a> {
    t: f64,
    q: &'a [f64],
    qd: &'a [f64],
    q_meas: &'a [f64],
    qd_meas: &'a [f64],
}
#[derive(Serialize)]
struct ArmStateMsg<'a> {
    t: f64,
    q_h: &'a [f64],
    qd_h: &'a [f64],
}
#[derive(Serialize)]
struct ReferenceMsg<'a> {
    t: f64,
    q_d: &'a [f64],
    qd_d: &'a [f64],
    qdd_d: &'a [f64],
}
#[derive(Serialize)]
struct TorqueMsg<'a> {
    t: f64,
    tau: &'a [f64],
    tau_ex: &'a [f64],
}
#[derive(Serialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}
impl From<&nalgebra::Vector3<f64>> for Xyz {
    fn from(v: &nalgebra::Vector3<f64>) -> Self {
        Xyz { x: v.x, y: v.y, z: v.z }
    }
}
#[derive(Serialize)]
struct CartesianMsg {
    t: f64,
    x_d: Xyz,
    x: Xyz,
    cartesian_error: Xyz,
}
#[derive(Serialize)]
struct TermsMsg<'a> {
    t: f64,
    terms: BTreeMap<&'a str, &'a [f64]>,
}
#[derive(Serialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}
#[derive(Serialize)]
struct FrameTransformMsg<'a> {
    timestamp: Stamp,
    parent_frame_id: &'a str,
    child_frame_id: &'a str,
    translation: Xyz,
    rotation: Quat,
}
#[derive(Serialize)]
struct FrameTransformsMsg<'a> {
    transforms: Vec<FrameTransformMsg<'a>>,
}

/// The scene of a log and its `/tf` schedule.
struct SceneLog<const N: usize> {
    scene: Scene<N>,
    ws: Workspace<f64, N>,
    frames: Vec<(String, String)>,
    rate: f64,
    /// Bin `floor(t · rate)` of the last `/tf` (the next is due in a later bin).
    last_bin: f64,
    /// The last sample pushed (logged or not), and whether its `/tf` was written.
    last: Option<(f64, nalgebra::SVector<f64, N>, Option<nalgebra::SVector<f64, N>>, bool)>,
}

/// An MCAP log written sample by sample while a run runs (e.g. from the observer of
/// [`srex_sim::run_with`]), with chunks flushed at [`McapOptions::flush_interval_s`] (module
/// docs). [`McapLog::finish`] writes the summary section and hands the writer back.
pub struct McapLog<W: Write, const N: usize> {
    mw: mcap::Writer<NoSeek<W>>,
    ch: [u16; 10],
    seq: [u32; 10],
    scene: Option<Box<SceneLog<N>>>,
    names: Vec<String>,
    /// Whether the `/arm_state` channel (`ch[9]`) is registered.
    arm: bool,
    buf: Vec<u8>,
    count: u64,
    seen: usize,
    decimate: usize,
    interval: f64,
    next_flush_t: f64,
    chunks: u64,
}

impl<W: Write, const N: usize> McapLog<W, N> {
    /// Starts a log on `w`: header, schemas, channels and the `/metadata` message
    /// (`metadata` plus `joints = N`, `term_names`, `samples`); with a `scene`, also the
    /// `/robot_description` and `/scene` messages and, after them, the URDF attachment. All
    /// of it is flushed at once so that even a run killed before its first interval leaves
    /// them readable.
    pub fn new(w: W, metadata: &RunMetadata, term_names: &[String], samples: usize, scene: Option<&Scene<N>>, opts: &McapOptions) -> Result<Self, LogError> {
        if opts.flush_interval_s.is_nan() || opts.flush_interval_s <= 0.0 {
            return Err(LogError::Option(format!("flush_interval_s must be > 0 (got {})", opts.flush_interval_s)));
        }
        if opts.scene_rate_hz.is_nan() || opts.scene_rate_hz <= 0.0 {
            return Err(LogError::Option(format!("scene_rate_hz must be > 0 (got {})", opts.scene_rate_hz)));
        }
        let mut mw = WriteOptions::new()
            .compression(opts.compression)
            .chunk_size(Some(CHUNK_SIZE_BYTES))
            .disable_seeking(true)
            .profile("")
            .library(concat!("srex-report ", env!("CARGO_PKG_VERSION")))
            .create(NoSeek::new(w))?;
        let names: Vec<&str> = term_names.iter().map(|s| s.as_str()).collect();
        let joint = |d: &str| arr(N, d);
        let term_props: serde_json::Map<String, Value> = names.iter().map(|n| (n.to_string(), joint(n))).collect();
        let t_prop = || number_schema("s");
        let schemas = [
            ("srex_sim.RunMetadata", json!({"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "srex_sim.RunMetadata",
                "type": "object", "properties": {
                    "controller": {"type": "string"}, "gains": {}, "subject": {"type": "string"}, "plant": {"type": "string"},
                    "task": {"type": "string"}, "seed": {"type": "integer"}, "sample_period_s": number_schema("s"),
                    "extra": {"type": "object"}, "joints": {"type": "integer"},
                    "term_names": {"type": "array", "items": {"type": "string"}}, "samples": {"type": "integer"}}})),
            ("srex_sim.JointState", schema("srex_sim.JointState", json!({"t": t_prop(),
                "q": joint("true q, rad"), "qd": joint("true qd, rad/s"),
                "q_meas": joint("measured q, rad"), "qd_meas": joint("measured qd, rad/s")}))),
            ("srex_sim.Reference", schema("srex_sim.Reference", json!({"t": t_prop(),
                "q_d": joint("desired q, rad"), "qd_d": joint("desired qd, rad/s"), "qdd_d": joint("desired qdd, rad/s^2")}))),
            ("srex_sim.Torque", schema("srex_sim.Torque", json!({"t": t_prop(),
                "tau": joint("commanded torque, N m"), "tau_ex": joint("external disturbance, N m")}))),
            ("srex_sim.ControllerTerms", schema("srex_sim.ControllerTerms", json!({"t": t_prop(),
                "terms": {"type": "object", "properties": Value::Object(term_props), "required": names}}))),
            ("srex_sim.Cartesian", schema("srex_sim.Cartesian", json!({"t": t_prop(),
                "x_d": xyz("desired tool position, m"), "x": xyz("actual tool position, m"), "cartesian_error": xyz("x - x_d, m")}))),
        ];
        let mut ch = [0u16; 10];
        for (j, (name, s)) in schemas.iter().enumerate() {
            let sid = mw.add_schema(name, "jsonschema", &serde_json::to_vec(s)?)?;
            ch[j] = mw.add_channel(sid, TOPICS[j], "json", &BTreeMap::new())?;
        }
        if scene.is_some() {
            let schemas = [crate::scene::frame_transforms_schema(), crate::scene::scene_update_schema(), crate::scene::string_schema()];
            for (j, s) in schemas.iter().enumerate() {
                let sid = mw.add_schema(SCENE_SCHEMAS[j], "jsonschema", &serde_json::to_vec(s)?)?;
                ch[6 + j] = mw.add_channel(sid, SCENE_TOPICS[j], "json", &BTreeMap::new())?;
            }
        }
        let mut log = Self {
            mw,
            ch,
            seq: [0; 10],
            scene: scene.map(|sc| {
                Box::new(SceneLog {
                    scene: sc.clone(),
                    ws: Workspace::new(),
                    frames: sc.frames().into_iter().map(|(p, c)| (p.to_string(), c.to_string())).collect(),
                    rate: opts.scene_rate_hz,
                    last_bin: f64::NEG_INFINITY,
                    last: None,
                })
            }),
            names: term_names.to_vec(),
            arm: false,
            buf: Vec::with_capacity(2048),
            count: 0,
            seen: 0,
            decimate: opts.decimate.max(1),
            interval: opts.flush_interval_s,
            next_flush_t: opts.flush_interval_s,
            chunks: 0,
        };
        let mut meta = json::to_value(metadata)?;
        if let Value::Object(m) = &mut meta {
            m.insert("joints".into(), json!(N));
            m.insert("term_names".into(), json!(term_names));
            m.insert("samples".into(), json!(samples));
        }
        let bytes = serde_json::to_vec(&json::NonFinite(&meta))?;
        log.put(0, 0.0, &bytes)?;
        if let Some(sc) = scene {
            log.put_msg(8, 0.0, &json!({"data": sc.urdf()}))?;
            log.put_msg(7, 0.0, &sc.scene_update())?;
        }
        log.flush()?;
        if let Some(sc) = scene {
            let att = mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: format!("{}.urdf", sc.robot_name()),
                media_type: "application/xml".into(),
                data: Cow::Borrowed(sc.urdf().as_bytes()),
            };
            log.mw.attach(&att)?;
            log.mw.flush()?;
        }
        Ok(log)
    }

    /// Writes the `/tf` message of `q` (and the arm's `q_h`, if any) at `t` unless a
    /// transform is not finite; true if written.
    fn put_tf(&mut self, t: f64, q: &nalgebra::SVector<f64, N>, q_h: Option<&nalgebra::SVector<f64, N>>) -> Result<bool, LogError> {
        let Some(sl) = self.scene.as_mut() else { return Ok(false) };
        let Some(poses) = sl.scene.transforms_with_arm(&mut sl.ws, q, q_h) else { return Ok(false) };
        let sl = &**sl;
        let transforms = sl
            .frames
            .iter()
            .zip(&poses)
            .map(|((p, c), iso)| {
                let r = iso.rotation.coords;
                FrameTransformMsg {
                    timestamp: Stamp::of_ns(ns(t)),
                    parent_frame_id: p,
                    child_frame_id: c,
                    translation: (&iso.translation.vector).into(),
                    rotation: Quat { x: r.x, y: r.y, z: r.z, w: r.w },
                }
            })
            .collect();
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let r = json::to_writer(&mut buf, &FrameTransformsMsg { transforms });
        let r = r.map_err(LogError::from).and_then(|_| self.put(6, t, &buf));
        self.buf = buf;
        r.map(|_| true)
    }

    fn put(&mut self, j: usize, t: f64, data: &[u8]) -> Result<(), LogError> {
        let hdr = MessageHeader { channel_id: self.ch[j], sequence: self.seq[j], log_time: ns(t), publish_time: ns(t) };
        self.seq[j] = self.seq[j].wrapping_add(1);
        self.count += 1;
        self.mw.write_to_known_channel(&hdr, data)?;
        Ok(())
    }

    fn put_msg(&mut self, j: usize, t: f64, msg: &impl Serialize) -> Result<(), LogError> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let r = json::to_writer(&mut buf, msg).map_err(LogError::from).and_then(|_| self.put(j, t, &buf));
        self.buf = buf;
        r
    }

    /// Closes the open chunk and writes it and everything before it to `W` (then flushes `W`).
    pub fn flush(&mut self) -> Result<(), LogError> {
        self.mw.flush()?;
        self.chunks += 1;
        Ok(())
    }

    /// Logs one sample (its five messages, six with the arm, and `/tf` when due; every `decimate`-th sample only) and flushes when
    /// the sample is at or past the next multiple of the flush interval.
    pub fn push(&mut self, s: &Sample<'_, N>) -> Result<(), LogError> {
        let k = self.seen;
        self.seen += 1;
        if let Some(sl) = self.scene.as_mut() {
            sl.last = Some((s.t, s.q, s.arm.map(|a| a.0), false));
        }
        if k % self.decimate != 0 {
            return Ok(());
        }
        let t = s.t;
        self.put_msg(1, t, &JointStateMsg { t, q: s.q.as_slice(), qd: s.qd.as_slice(), q_meas: s.meas.q.as_slice(), qd_meas: s.meas.qd.as_slice() })?;
        if let Some((q_h, qd_h)) = &s.arm {
            if !self.arm {
                let sch = schema("srex_sim.ArmState", json!({"t": number_schema("s"), "q_h": arr(N, "subject's arm joint position, rad"), "qd_h": arr(N, "subject's arm joint velocity, rad/s")}));
                let sid = self.mw.add_schema("srex_sim.ArmState", "jsonschema", &serde_json::to_vec(&sch)?)?;
                self.ch[9] = self.mw.add_channel(sid, ARM_TOPIC, "json", &BTreeMap::new())?;
                self.arm = true;
            }
            self.put_msg(9, t, &ArmStateMsg { t, q_h: q_h.as_slice(), qd_h: qd_h.as_slice() })?;
        }
        self.put_msg(2, t, &ReferenceMsg { t, q_d: s.reference.q.as_slice(), qd_d: s.reference.qd.as_slice(), qdd_d: s.reference.qdd.as_slice() })?;
        self.put_msg(3, t, &TorqueMsg { t, tau: s.tau.as_slice(), tau_ex: s.tau_ex.as_slice() })?;
        let zero = nalgebra::SVector::<f64, N>::zeros();
        let names = std::mem::take(&mut self.names);
        let terms: BTreeMap<&str, &[f64]> = names.iter().enumerate().map(|(j, n)| (n.as_str(), s.terms.get(j).unwrap_or(&zero).as_slice())).collect();
        let r = self.put_msg(4, t, &TermsMsg { t, terms });
        self.names = names;
        r?;
        self.put_msg(5, t, &CartesianMsg { t, x_d: (&s.x_d).into(), x: (&s.x).into(), cartesian_error: (&(s.x - s.x_d)).into() })?;
        // Due in a later 1/rate bin than the last /tf (an unlimited rate: every logged sample).
        let bin = |sl: &SceneLog<N>| if sl.rate.is_finite() { (t * sl.rate).floor() } else { k as f64 };
        let q_h = s.arm.map(|a| a.0);
        if self.scene.as_ref().is_some_and(|sl| bin(sl) > sl.last_bin) && self.put_tf(t, &s.q, q_h.as_ref())? {
            if let Some(sl) = self.scene.as_mut() {
                sl.last_bin = bin(sl);
                sl.last = Some((t, s.q, q_h, true));
            }
        }
        if t >= self.next_flush_t {
            self.flush()?;
            self.next_flush_t = ((t / self.interval).floor() + 1.0) * self.interval;
        }
        Ok(())
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.count
    }

    /// Chunks flushed so far by the interval (and the one after the metadata).
    pub fn flushes(&self) -> u64 {
        self.chunks
    }

    /// Writes the last chunk and the summary section (indexes, statistics), flushes, and
    /// returns the number of messages and the writer.
    pub fn finish(mut self) -> Result<(u64, W), LogError> {
        if let Some((t, q, q_h, false)) = self.scene.as_ref().and_then(|sl| sl.last) {
            self.put_tf(t, &q, q_h.as_ref())?;
        }
        self.mw.finish()?;
        let count = self.count;
        let mut w = self.mw.into_inner().into_inner();
        w.flush()?;
        Ok((count, w))
    }
}

/// Write `rec` as MCAP to `w` (see the module docs for topics, schemas and chunks). Returns
/// the number of messages written.
pub fn write_mcap<const N: usize, W: Write>(rec: &Recording<N>, scene: Option<&Scene<N>>, w: W, opts: &McapOptions) -> Result<u64, LogError> {
    let mut log = McapLog::<W, N>::new(w, &rec.metadata, rec.term_names(), rec.len(), scene, opts)?;
    for s in (0..rec.len()).map_while(|k| rec.sample(k)) {
        log.push(&s)?;
    }
    Ok(log.finish()?.0)
}

/// Write `rec` as MCAP to the file `path` atomically ([`crate::atomic`]: a hidden temporary,
/// `fsync`, rename; the error names the file).
pub fn write_mcap_file<const N: usize>(rec: &Recording<N>, scene: Option<&Scene<N>>, path: &std::path::Path, opts: &McapOptions) -> Result<u64, LogError> {
    Ok(write_atomic(path, |f| write_mcap(rec, scene, f, opts))?)
}

/// One decoded MCAP message (for tests and tools).
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedMessage {
    /// Channel topic.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Log time, ns.
    pub log_time_ns: u64,
    /// Decoded JSON payload (non-finite numbers as the strings of [`crate::json`]).
    pub data: Value,
}

fn logged(m: mcap::Message<'_>) -> Result<LoggedMessage, LogError> {
    Ok(LoggedMessage {
        topic: m.channel.topic.clone(),
        schema: m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default(),
        log_time_ns: m.log_time,
        data: serde_json::from_slice(&m.data)?,
    })
}

/// Read every message of an MCAP file held in `bytes` (any channel with `json` encoding),
/// in file order. Numbers follow [`crate::json`]'s convention: read them with
/// [`crate::json::number`]. A file that is not a complete MCAP is an error.
pub fn read_mcap(bytes: &[u8]) -> Result<Vec<LoggedMessage>, LogError> {
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(bytes)? {
        out.push(logged(m?)?);
    }
    Ok(out)
}

/// One attachment of an MCAP file.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedAttachment {
    /// Attachment name, e.g. `srex.urdf`.
    pub name: String,
    /// Media type, e.g. `application/xml`.
    pub media_type: String,
    /// Log time, ns.
    pub log_time_ns: u64,
    /// The bytes.
    pub data: Vec<u8>,
}

/// Read every attachment of an MCAP file held in `bytes`, in file order. A file that is not
/// a complete MCAP is an error.
pub fn read_mcap_attachments(bytes: &[u8]) -> Result<Vec<LoggedAttachment>, LogError> {
    let mut out = Vec::new();
    for r in mcap::read::LinearReader::new(bytes)? {
        if let mcap::records::Record::Attachment { header, data, .. } = r? {
            out.push(LoggedAttachment { name: header.name, media_type: header.media_type, log_time_ns: header.log_time, data: data.into_owned() });
        }
    }
    Ok(out)
}

/// Read the messages of the complete chunks of a possibly cut MCAP file (a log left by a
/// killed process, module docs), in file order, with the error that ended the read (`None`
/// for a complete file). A chunk whose CRC does not match ends the read too.
pub fn read_mcap_prefix(bytes: &[u8]) -> (Vec<LoggedMessage>, Option<LogError>) {
    let mut out = Vec::new();
    let stream = match mcap::MessageStream::new(bytes) {
        Ok(s) => s,
        Err(e) => return (out, Some(e.into())),
    };
    for m in stream {
        match m.map_err(LogError::from).and_then(logged) {
            Ok(m) => out.push(m),
            Err(e) => return (out, Some(e)),
        }
    }
    (out, None)
}

/// Write `rec` as CSV: one header line, then one line per sample. Columns: `t`, then for each
/// joint `i` the groups `q_i, qd_i, q_meas_i, qd_meas_i, q_d_i, qd_d_i, qdd_d_i, tau_i,
/// tau_ex_i` (group by group), for a run with the subject's arm on cuffs only
/// ([`Recording::has_arm`]) the groups `q_h_i, qd_h_i` ([`srex_sim::ARM_SIGNALS`]; a run
/// without one has no such columns), `x_d_{x,y,z}`, `x_{x,y,z}`, then every controller term as
/// `<name>_i`. Numbers in shortest round-trip form (non-finite: `NaN`, `inf`, `-inf`). Units
/// as in [`Recording`].
pub fn write_csv<const N: usize, W: Write>(rec: &Recording<N>, mut w: W) -> Result<(), LogError> {
    let groups = srex_sim::JOINT_SIGNALS.map(|s| s.0);
    let mut header = vec!["t".to_string()];
    let arm_groups: &[&str] = if rec.has_arm() { &["q_h", "qd_h"] } else { &[] };
    for g in groups.iter().chain(arm_groups) {
        header.extend((0..N).map(|i| format!("{g}_{i}")));
    }
    for g in ["x_d", "x"] {
        header.extend(["x", "y", "z"].iter().map(|a| format!("{g}_{a}")));
    }
    for n in rec.term_names() {
        header.extend((0..N).map(|i| format!("{n}_{i}")));
    }
    writeln!(w, "{}", header.join(","))?;
    let mut line = String::with_capacity(header.len() * 20);
    for k in 0..rec.len() {
        use std::fmt::Write as _;
        line.clear();
        let _ = write!(line, "{}", rec.t[k]);
        for g in groups {
            for x in rec.joint_signal(g).map_or(&[][..], |s| s[k].as_slice()) {
                let _ = write!(line, ",{x}");
            }
        }
        for g in arm_groups {
            for x in rec.arm_signal(g).and_then(|s| s.get(k)).map_or(&[][..], |v| v.as_slice()) {
                let _ = write!(line, ",{x}");
            }
        }
        for v in [&rec.x_d[k], &rec.x[k]] {
            for x in v.iter() {
                let _ = write!(line, ",{x}");
            }
        }
        for v in rec.terms_at(k) {
            for x in v.iter() {
                let _ = write!(line, ",{x}");
            }
        }
        writeln!(w, "{line}")?;
    }
    w.flush()?;
    Ok(())
}

/// [`write_csv`] to the file `path`, atomically ([`crate::atomic`]; the error names the file).
pub fn write_csv_file<const N: usize>(rec: &Recording<N>, path: &std::path::Path) -> Result<(), LogError> {
    Ok(write_atomic(path, |f| write_csv(rec, f))?)
}
