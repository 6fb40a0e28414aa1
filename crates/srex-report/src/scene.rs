//! The 3-D scene of a run for Foxglove's 3-D panel: the exoskeleton's and the subject's
//! frames, their poses per sample as `foxglove.FrameTransforms`, primitives drawing the links
//! as a `foxglove.SceneUpdate`, and the URDF whose link names the frames carry.
//!
//! # Frames
//!
//! The frame names are the link names that `srex_model` owns ([`srex_model::BASE_LINK`],
//! [`srex_model::link_name`], [`srex_model::TOOL_LINK`]); [`Scene::urdf`] is
//! [`Model::to_urdf_string_with_frames`] with the strap frames, so a URDF layer fed with it and
//! the transforms agree. A frame that is a fixed joint of the URDF has a constant transform in
//! `/tf`, equal to the joint's origin; a frame that moves in `/tf` is either a revolute joint
//! of the URDF (the links) or not in the URDF at all (the segments), so the two never give a
//! frame two poses:
//!
//! | frame | parent | pose in the parent, `ᵖT_c` | in the URDF |
//! |---|---|---|---|
//! | `base_link` | (root, fixed) | the model's base frame (`z` up for the SREx) | root link |
//! | `link{i}`, `i = 1..N` | `base_link` for `i = 1`, else `link{i−1}` | `⁰Tᵢ₋₁(q)⁻¹ · ⁰Tᵢ(q)` | revolute `joint{i}` |
//! | `tool` | `link{N}` | the model's tool placement (constant) | fixed `tool_joint` |
//! | `<segment>_strap` ([`strap_frame`]) | the segment's strap link `l` | its strap offset `ˡT_s` (constant): where the cuff holds it | fixed `<segment>_strap_joint` |
//! | a subject segment ([`SegmentFrame`]) | `base_link` | `⁰Tₗ(q_h) · ˡT_s` with the arm's recorded `q_h`; `⁰Tₗ(q) · ˡT_s` without one | no |
//!
//! `⁰Tᵢ(q)` is [`srex_model::forward_kinematics`] of the sample's true `q` (rad):
//! `⁰Tᵢ = ⁰Tᵢ₋₁ · placementᵢ · Rot(zᵢ, qᵢ)`, so composing the transforms along the tree from
//! `base_link` gives every link's FK pose back (up to rounding, about 1e-16 m). Translations
//! are in m, rotations unit quaternions `(x, y, z, w)`.
//!
//! The subject's segments (SREx with a subject: [`Scene::srex`]) are strapped to links
//! ([`srex_model::Segment`]): `upper_arm` to `link3` at the shoulder (`z₃ = −d_e`, the
//! segment along `+z₃` to the elbow), `forearm` to `link5` at the elbow (`z₅ = −d_w`, along
//! `+z₅`), `hand` to `link7` at the wrist (along `+x₇`). In the `srex` profile the arm is its
//! own chain on compliant cuffs (`srex_sim::HumanArm`, the exoskeleton's joint axes) and the
//! run records its joint position `q_h` (`srex_sim::ARM_SIGNALS`; in the MCAP `/arm_state`):
//! the segment frames are then the FK of `q_h` (the scene's model: the same kinematics as
//! the arm's) composed with the strap offsets, and the strap frames show where the cuffs
//! hold them — the gap between a segment and its strap frame is the cuff's deflection. A
//! run without an arm on cuffs (the ideal profile, where the arm is rigidly part of the
//! exoskeleton) draws each segment on its strap frame (`⁰Tₗ(q) · ˡT_s`), so both profiles
//! have the same frame tree. The segments hang from `base_link` rather than from their
//! links because they are not on the exoskeleton's chain; they are not in the URDF because
//! a fixed URDF joint would pin them to the link (Foxglove would draw two poses).
//!
//! # Primitives
//!
//! One `SceneEntity` per frame, `frame_locked` (it moves with its frame), lifetime 0
//! (forever), published once at `t = 0`:
//! - each link: a sphere of diameter [`JOINT_DIAMETER_M`] at its origin (the joint) and, when
//!   the next joint (or the tool) is offset from it, a cylinder of diameter
//!   [`LINK_DIAMETER_M`] from the origin to that joint's origin (`placementᵢ₊₁`'s
//!   translation; the tool placement's for the last link);
//! - `base_link`: a flat cube [`BASE_SIZE_M`] (the mount); `tool`: a sphere of diameter
//!   [`TOOL_DIAMETER_M`];
//! - each subject segment: a cylinder of its length `L` (Winter's table,
//!   [`srex_model::Subject::segment`]) and radius `√2 · 0.1 · L` (the cylinder whose axial
//!   radius of gyration is [`srex_model::AXIAL_GYRATION_FRACTION`] `· L`, as the segment
//!   inertia assumes).
//!
//! Foxglove schema fields used (Foxglove's published message schemas): `FrameTransform`
//! `{timestamp {sec, nsec}, parent_frame_id, child_frame_id, translation {x, y, z}, rotation
//! {x, y, z, w}}`; `SceneUpdate {deletions, entities}`; `SceneEntity {timestamp, frame_id, id,
//! lifetime {sec, nsec}, frame_locked, metadata, arrows, cubes, spheres, cylinders, lines,
//! triangles, texts, models}`; `CubePrimitive` and `SpherePrimitive {pose {position,
//! orientation}, size {x, y, z}, color {r, g, b, a}}`; `CylinderPrimitive` (the same plus
//! `bottom_scale`, `top_scale`; the cylinder's axis is its local `z`, centred on `pose`).
//!
//! # Non-finite poses
//!
//! A diverged run has non-finite `q`. A sample whose transforms are not all finite has no
//! `/tf` message ([`Scene::transforms`] returns `None`): a non-finite pose cannot be drawn,
//! and Foxglove reads JSON numbers only. The 3-D view stays at the last finite pose; the
//! joint values themselves are in `/joint_state` with the crate's NaN convention.

use crate::log::LogError;
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;
use serde_json::{Value, json};
use srex_model::urdf::MAX_ORIGIN_M;
use srex_model::{AXIAL_GYRATION_FRACTION, BASE_LINK, ExtraFrame, FrameError, Model, Segment, SrexParams, Subject, TOOL_LINK, Workspace, forward_kinematics, link_name, srex};
use srex_sim::RunMetadata;

/// Diameter of the sphere drawn at each joint, m (drawing only).
pub const JOINT_DIAMETER_M: f64 = 0.06;
/// Diameter of the cylinder drawn along each exoskeleton link, m (drawing only).
pub const LINK_DIAMETER_M: f64 = 0.035;
/// Diameter of the sphere drawn at the tool point, m (drawing only).
pub const TOOL_DIAMETER_M: f64 = 0.03;
/// Size of the cube drawn at the base (the mount), m (drawing only).
pub const BASE_SIZE_M: [f64; 3] = [0.16, 0.16, 0.02];
/// Name of the root frame: the URDF's base link, [`srex_model::BASE_LINK`].
pub const BASE_FRAME: &str = BASE_LINK;
/// Name of the tool frame: the URDF's tool link, [`srex_model::TOOL_LINK`].
pub const TOOL_FRAME: &str = TOOL_LINK;

/// Name of the strap frame of the segment frame `segment` (module docs): `<segment>_strap`,
/// a fixed frame of the URDF on the segment's link.
pub fn strap_frame(segment: &str) -> String {
    format!("{segment}_strap")
}
/// Robot name of the URDF of [`Scene::srex`].
pub const SREX_ROBOT_NAME: &str = "srex";

/// A subject's arm segment strapped to a link, drawn as a cylinder: its strap frame
/// ([`strap_frame`]) is fixed to the link at `offset` (in the URDF), the segment frame itself
/// is at `⁰Tₗ(q_h) · offset` under `base_link` (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentFrame {
    /// Frame name (also its URDF link name), e.g. `"upper_arm"`.
    pub name: String,
    /// Index of the link it is fixed to (0-based: link `i + 1`).
    pub link: usize,
    /// Pose of the frame in the link's frame, the strap offset (m, unit quaternion).
    pub offset: Isometry3<f64>,
    /// Direction of the segment in its own frame (unit vector); the segment runs from the
    /// frame's origin `length_m` along it.
    pub axis: Vector3<f64>,
    /// Segment length, m.
    pub length_m: f64,
    /// Cylinder radius, m.
    pub radius_m: f64,
    /// Colour `[r, g, b, a]` in `[0, 1]`.
    pub color: [f64; 4],
}

/// The 3-D scene of runs of one model (module docs): frames, URDF, primitives. Build it once
/// per run and give it to [`crate::McapLog::new`] / [`crate::write_mcap`].
#[derive(Clone, Debug)]
pub struct Scene<const N: usize> {
    model: Model<f64, N>,
    robot_name: String,
    links: [String; N],
    segments: Vec<SegmentFrame>,
    /// `strap_frame(&segments[j].name)`, stored so that [`Scene::frames`] can lend them.
    strap_names: Vec<String>,
    urdf: String,
}

fn finite_iso(p: &Isometry3<f64>) -> bool {
    p.translation.vector.iter().chain(p.rotation.coords.iter()).all(|x| x.is_finite())
}


impl<const N: usize> Scene<N> {
    /// The scene of `model` (the model the run simulates; its kinematics place the frames)
    /// with the extra frames `segments`, the URDF named `robot_name`. Errors name the field:
    /// a segment on a link `≥ N`, a duplicate or reserved frame name, a non-finite offset,
    /// axis, length or radius.
    pub fn new(model: Model<f64, N>, robot_name: &str, segments: Vec<SegmentFrame>) -> Result<Self, LogError> {
        let links: [String; N] = core::array::from_fn(|i| link_name(i + 1));
        let mut names: Vec<String> = links.iter().cloned().chain([BASE_LINK.to_string(), TOOL_LINK.to_string()]).collect();
        for (j, s) in segments.iter().enumerate() {
            let field = |f: &str| format!("segments[{j}].{f}");
            if s.link >= N {
                return Err(LogError::Option(format!("{}: link index {} is not below {N}", field("link"), s.link)));
            }
            if s.name.is_empty() || names.contains(&s.name) || names.contains(&strap_frame(&s.name)) || !s.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(LogError::Option(format!("{}: {:?} is empty, not [A-Za-z0-9_], or it or its strap frame is already a frame", field("name"), s.name)));
            }
            names.extend([s.name.clone(), strap_frame(&s.name)]);
            if !finite_iso(&s.offset) || s.offset.translation.vector.iter().any(|x| x.abs() > MAX_ORIGIN_M) {
                return Err(LogError::Option(format!("{}: not finite, or its translation beyond ±{MAX_ORIGIN_M} m", field("offset"))));
            }
            if !s.axis.iter().all(|x| x.is_finite()) || (s.axis.norm() - 1.0).abs() > 1e-9 {
                return Err(LogError::Option(format!("{}: not a unit vector", field("axis"))));
            }
            if !(s.length_m.is_finite() && s.length_m > 0.0 && s.radius_m.is_finite() && s.radius_m > 0.0) {
                return Err(LogError::Option(format!("{}: length and radius must be finite and > 0", field("length_m"))));
            }
        }
        // The model's URDF plus each segment's strap frame, fixed to its link (module docs);
        // the segment frames themselves move in `/tf` only.
        let straps: Vec<ExtraFrame> = segments.iter().map(|s| ExtraFrame { name: strap_frame(&s.name), parent_link: links[s.link].clone(), offset: s.offset }).collect();
        // Everything the exporter checks is checked above, field by field (strap and joint names
        // end in `_strap` / `_strap_joint`, which no link, joint or other strap has), so this
        // error is not expected; it is still reported, on the segment whose strap frame it names.
        let urdf = model.to_urdf_string_with_frames(robot_name, &straps).map_err(|e: FrameError| match straps.iter().position(|f| f.name == e.frame()) {
            Some(j) => LogError::Option(format!("segments[{j}].name: its strap frame: {e}")),
            None => LogError::Option(format!("segments: {e}")),
        })?;
        let strap_names = straps.into_iter().map(|f| f.name).collect();
        Ok(Self { model, robot_name: robot_name.to_string(), links, segments, strap_names, urdf })
    }

    /// The model whose kinematics place the frames.
    pub fn model(&self) -> &Model<f64, N> {
        &self.model
    }

    /// The URDF text (the MCAP attachment `<robot name>.urdf` and `/robot_description`).
    pub fn urdf(&self) -> &str {
        &self.urdf
    }

    /// The URDF's robot name.
    pub fn robot_name(&self) -> &str {
        &self.robot_name
    }

    /// The extra (subject) frames.
    pub fn segments(&self) -> &[SegmentFrame] {
        &self.segments
    }

    /// Every frame as `(parent, child)`, in the order of [`Scene::transforms`]: the links,
    /// the tool, the segments' strap frames (fixed to their links, in the URDF), the
    /// segments (children of [`BASE_LINK`], not in the URDF).
    pub fn frames(&self) -> Vec<(&str, &str)> {
        let mut out = Vec::with_capacity(N + 1 + 2 * self.segments.len());
        for i in 0..N {
            out.push((if i == 0 { BASE_LINK } else { self.links[i - 1].as_str() }, self.links[i].as_str()));
        }
        out.push((if N == 0 { BASE_LINK } else { self.links[N - 1].as_str() }, TOOL_LINK));
        self.strap_names.iter().zip(&self.segments).for_each(|(n, s)| out.push((self.links[s.link].as_str(), n.as_str())));
        for s in &self.segments {
            out.push((BASE_LINK, s.name.as_str()));
        }
        out
    }

    /// The transform of every frame at joint position `q` (rad), parent-relative (module
    /// docs), in [`Scene::frames`] order, the segments on the exoskeleton (where their straps
    /// hold them); `None` when any is not finite. `ws` is scratch.
    pub fn transforms(&self, ws: &mut Workspace<f64, N>, q: &SVector<f64, N>) -> Option<Vec<Isometry3<f64>>> {
        self.transforms_with_arm(ws, q, None)
    }

    /// [`Scene::transforms`] with the subject's arm at `q_h` (rad, the arm's own chain on
    /// the cuffs, [`srex_sim::ARM_SIGNALS`]): each segment at `⁰Tₗ(q_h) · offset`, its link's
    /// FK pose at `q_h` times its strap offset; without `q_h` at `⁰Tₗ(q) · offset`. `None`
    /// when any transform is not finite.
    pub fn transforms_with_arm(&self, ws: &mut Workspace<f64, N>, q: &SVector<f64, N>, q_h: Option<&SVector<f64, N>>) -> Option<Vec<Isometry3<f64>>> {
        if !q.iter().chain(q_h.into_iter().flatten()).all(|x| x.is_finite()) {
            return None;
        }
        forward_kinematics(&self.model, ws, q);
        let poses = ws.link_poses();
        let mut out = Vec::with_capacity(N + 1 + 2 * self.segments.len());
        for i in 0..N {
            out.push(if i == 0 { poses[0] } else { poses[i - 1].inverse() * poses[i] });
        }
        out.push(*self.model.tool());
        for s in &self.segments {
            out.push(s.offset);
        }
        if let Some(q_h) = q_h {
            forward_kinematics(&self.model, ws, q_h);
        }
        let poses = ws.link_poses();
        for s in &self.segments {
            out.push(poses[s.link] * s.offset);
        }
        out.iter().all(finite_iso).then_some(out)
    }

    /// The `foxglove.SceneUpdate` message drawing the links and segments (module docs),
    /// stamped `t = 0`.
    pub fn scene_update(&self) -> Value {
        let exo = [0.55, 0.62, 0.72, 1.0];
        let joint = [0.2, 0.22, 0.28, 1.0];
        let mut entities = Vec::new();
        entities.push(entity(BASE_FRAME, vec![json!({"pose": pose_json(&Isometry3::identity()), "size": xyz(&BASE_SIZE_M), "color": rgba(&[0.3, 0.3, 0.3, 1.0])})], vec![], vec![]));
        for i in 0..N {
            let next = if i + 1 < N { self.model.placements()[i + 1].translation.vector } else { self.model.tool().translation.vector };
            let spheres = vec![json!({"pose": pose_json(&Isometry3::identity()), "size": xyz(&[JOINT_DIAMETER_M; 3]), "color": rgba(&joint)})];
            let cylinders = cylinder(&next, LINK_DIAMETER_M / 2.0, &exo).into_iter().collect();
            entities.push(entity(&self.links[i], vec![], spheres, cylinders));
        }
        entities.push(entity(TOOL_FRAME, vec![], vec![json!({"pose": pose_json(&Isometry3::identity()), "size": xyz(&[TOOL_DIAMETER_M; 3]), "color": rgba(&[0.85, 0.15, 0.15, 1.0])})], vec![]));
        for s in &self.segments {
            entities.push(entity(&s.name, vec![], vec![], cylinder(&(s.axis * s.length_m), s.radius_m, &s.color).into_iter().collect()));
        }
        json!({"deletions": [], "entities": entities})
    }
}

fn xyz(v: &[f64; 3]) -> Value {
    json!({"x": v[0], "y": v[1], "z": v[2]})
}

fn rgba(c: &[f64; 4]) -> Value {
    json!({"r": c[0], "g": c[1], "b": c[2], "a": c[3]})
}

fn pose_json(p: &Isometry3<f64>) -> Value {
    let t = p.translation.vector;
    let r = p.rotation.coords;
    json!({"position": {"x": t.x, "y": t.y, "z": t.z}, "orientation": {"x": r.x, "y": r.y, "z": r.z, "w": r.w}})
}

/// A cylinder from the frame's origin to `tip` (frame coordinates, m) of radius `r`; `None`
/// for a tip at the origin.
fn cylinder(tip: &Vector3<f64>, r: f64, color: &[f64; 4]) -> Option<Value> {
    let len = tip.norm();
    if len.is_nan() || len <= 1e-9 {
        return None;
    }
    let rot = UnitQuaternion::rotation_between(&Vector3::z(), tip).unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), core::f64::consts::PI));
    let pose = Isometry3::from_parts(Translation3::from(tip * 0.5), rot);
    Some(json!({"pose": pose_json(&pose), "size": {"x": 2.0 * r, "y": 2.0 * r, "z": len}, "bottom_scale": 1.0, "top_scale": 1.0, "color": rgba(color)}))
}

fn entity(frame: &str, cubes: Vec<Value>, spheres: Vec<Value>, cylinders: Vec<Value>) -> Value {
    json!({"timestamp": {"sec": 0, "nsec": 0}, "frame_id": frame, "id": frame, "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": true,
           "metadata": [], "arrows": [], "cubes": cubes, "spheres": spheres, "cylinders": cylinders, "lines": [], "triangles": [], "texts": [], "models": []})
}

impl Scene<7> {
    /// The SREx of `params` (`srex(params)`: the exoskeleton with the subject's inertia when
    /// `params.subject` is set) and, with a subject, its three segments (module docs).
    pub fn srex(params: &SrexParams) -> Self {
        let mut segments = Vec::new();
        if let Some(subject) = params.subject {
            let colors = [[0.96, 0.76, 0.6, 0.75], [0.88, 0.62, 0.46, 0.75], [0.76, 0.5, 0.36, 0.75]];
            let parts = [
                ("upper_arm", Segment::UpperArm, 2, Vector3::new(0.0, 0.0, -params.d_e), Vector3::z()),
                ("forearm", Segment::Forearm, 4, Vector3::new(0.0, 0.0, -params.d_w), Vector3::z()),
                ("hand", Segment::Hand, 6, Vector3::zeros(), Vector3::x()),
            ];
            for (j, (name, seg, link, origin, axis)) in parts.into_iter().enumerate() {
                let l = subject.segment(seg).length_m;
                segments.push(SegmentFrame {
                    name: name.into(),
                    link,
                    offset: Isometry3::from_parts(Translation3::from(origin), UnitQuaternion::identity()),
                    axis,
                    length_m: l,
                    radius_m: core::f64::consts::SQRT_2 * AXIAL_GYRATION_FRACTION * l,
                    color: colors[j],
                });
            }
        }
        // The segments are well-formed by construction; an error cannot arise, but fall back
        // to the exoskeleton alone rather than panic.
        let model = srex(params);
        Self::new(model.clone(), SREX_ROBOT_NAME, segments).unwrap_or_else(|_| Self {
            urdf: model.to_urdf_string(SREX_ROBOT_NAME),
            model,
            robot_name: SREX_ROBOT_NAME.into(),
            links: core::array::from_fn(|i| link_name(i + 1)),
            segments: Vec::new(),
            strap_names: Vec::new(),
        })
    }

    /// The SREx scene of a run from its metadata: the default SREx lengths (no run
    /// configuration changes them) with the subject of `metadata.subject` as the simulator
    /// labels it: `"A"`, `"B"`, `"<height> m, <mass> kg"`, or `"none"`. Another label is an
    /// error naming `metadata.subject`.
    pub fn of_run(metadata: &RunMetadata) -> Result<Self, LogError> {
        let subject = parse_subject(&metadata.subject).ok_or_else(|| LogError::Option(format!("metadata.subject: {:?} is not \"A\", \"B\", \"<height> m, <mass> kg\" or \"none\"", metadata.subject)))?;
        Ok(Self::srex(&SrexParams { subject, ..SrexParams::default() }))
    }
}

fn parse_subject(label: &str) -> Option<Option<Subject>> {
    match label {
        "A" => return Some(Some(Subject::A)),
        "B" => return Some(Some(Subject::B)),
        "none" => return Some(None),
        _ => {}
    }
    let (h, m) = label.split_once(" m, ")?;
    let height_m: f64 = h.parse().ok()?;
    let mass_kg: f64 = m.strip_suffix(" kg")?.parse().ok()?;
    (height_m.is_finite() && mass_kg.is_finite() && height_m > 0.0 && mass_kg > 0.0).then_some(Some(Subject { height_m, mass_kg }))
}

/// Time as Foxglove's `{sec, nsec}` from ns.
#[derive(Serialize)]
pub(crate) struct Stamp {
    pub(crate) sec: u64,
    pub(crate) nsec: u64,
}

impl Stamp {
    pub(crate) fn of_ns(ns: u64) -> Self {
        Stamp { sec: ns / 1_000_000_000, nsec: ns % 1_000_000_000 }
    }
}

fn obj(title: &str, props: Value) -> Value {
    let required: Vec<String> = props.as_object().map(|m| m.keys().cloned().collect()).unwrap_or_default();
    json!({"title": title, "type": "object", "properties": props, "required": required})
}

fn num(desc: &str) -> Value {
    json!({"type": "number", "description": desc})
}

fn time_schema() -> Value {
    obj("time", json!({"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}}))
}

fn vector3_schema(unit: &str) -> Value {
    obj("foxglove.Vector3", json!({"x": num(unit), "y": num(unit), "z": num(unit)}))
}

fn quaternion_schema() -> Value {
    obj("foxglove.Quaternion", json!({"x": num("-"), "y": num("-"), "z": num("-"), "w": num("-")}))
}

fn pose_schema() -> Value {
    obj("foxglove.Pose", json!({"position": vector3_schema("m"), "orientation": quaternion_schema()}))
}

fn color_schema() -> Value {
    obj("foxglove.Color", json!({"r": num("0-1"), "g": num("0-1"), "b": num("0-1"), "a": num("0-1")}))
}

/// JSON schema of `foxglove.FrameTransforms` (the fields of Foxglove's published schema).
pub(crate) fn frame_transforms_schema() -> Value {
    let ft = obj(
        "foxglove.FrameTransform",
        json!({"timestamp": time_schema(), "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
               "translation": vector3_schema("m, in the parent frame"), "rotation": quaternion_schema()}),
    );
    let mut s = obj("foxglove.FrameTransforms", json!({"transforms": {"type": "array", "items": ft}}));
    s["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    s["description"] = json!("Poses of the exoskeleton's and the subject's frames, each in its parent's frame (srex-report scene docs).");
    s
}

/// JSON schema of `foxglove.SceneUpdate` with the primitives this crate writes (cubes,
/// spheres, cylinders); the other primitive arrays of Foxglove's schema are written empty.
pub(crate) fn scene_update_schema() -> Value {
    let prim = |title: &str, extra: &[(&str, Value)]| {
        let mut p = json!({"pose": pose_schema(), "size": vector3_schema("m"), "color": color_schema()});
        for (k, v) in extra {
            p[*k] = v.clone();
        }
        obj(title, p)
    };
    let any_array = || json!({"type": "array", "items": {"type": "object"}});
    let entity = obj(
        "foxglove.SceneEntity",
        json!({"timestamp": time_schema(), "frame_id": {"type": "string"}, "id": {"type": "string"}, "lifetime": time_schema(),
               "frame_locked": {"type": "boolean"}, "metadata": any_array(), "arrows": any_array(),
               "cubes": {"type": "array", "items": prim("foxglove.CubePrimitive", &[])},
               "spheres": {"type": "array", "items": prim("foxglove.SpherePrimitive", &[])},
               "cylinders": {"type": "array", "items": prim("foxglove.CylinderPrimitive", &[("bottom_scale", num("-")), ("top_scale", num("-"))])},
               "lines": any_array(), "triangles": any_array(), "texts": any_array(), "models": any_array()}),
    );
    let mut s = obj("foxglove.SceneUpdate", json!({"deletions": any_array(), "entities": {"type": "array", "items": entity}}));
    s["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    s
}

/// JSON schema of the URDF message `{"data": <URDF text>}`.
pub(crate) fn string_schema() -> Value {
    let mut s = obj("std_msgs/String", json!({"data": {"type": "string", "description": "URDF (XML)"}}));
    s["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    s
}
