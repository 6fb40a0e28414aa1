//! URDF import and export (feature `std`), through `urdf-rs`.
//!
//! # Export
//!
//! [`Model::to_urdf_string`] writes a fixed `base_link`, one revolute (or prismatic) joint
//! `joint{i}` and link `link{i}` per joint (i = 1..N; joint origin = the model's placement as
//! `xyz` + `rpy`, axis, `<limit>` from [`crate::JointLimits`], link `<inertial>` at the COM
//! with the full inertia), and the tool as a fixed joint `tool_joint` to a massless link
//! `tool`. The SREx model exported with a subject carries the human segments in the link
//! inertials. These names are this module's: [`BASE_LINK`], [`link_name`], [`joint_name`],
//! [`TOOL_LINK`], [`TOOL_JOINT`]; other crates (the 3-D scene of `srex-report`) take them
//! from here. [`Model::to_urdf_string_with_frames`] adds massless frames on fixed joints
//! ([`ExtraFrame`], e.g. the cuffs' strap frames), validated ([`FrameError`]) and written
//! with the same `rpy` conversion as the joints.
//!
//! # Import
//!
//! [`Model::from_urdf_str`] / [`Model::from_urdf_file`] take the serial chain from `base_link`
//! to `tip_link`: it must contain exactly `N` revolute, continuous or prismatic joints and
//! otherwise only fixed joints. Fixed joints are merged into their parent link (the tip's
//! pose in the last moving link becomes the model's tool frame). Subtrees hanging off the
//! chain (a gripper's fingers, say) are locked at their zero position, whatever their joint
//! type, and their inertia is merged into the chain link they hang from — as Pinocchio's
//! `buildReducedModel` with the locked joints at 0.
//!
//! As in the URDF specification (and Pinocchio), a link without `<inertial>` is massless and
//! a point mass (zero rotational inertia) is valid. Only a chain whose joint-space inertia is
//! singular is refused ([`UrdfError::SingularInertia`], naming the joint).
//!
//! Refused before or while parsing, each with its element named: text above
//! [`MAX_URDF_BYTES`] or nested deeper than [`MAX_URDF_DEPTH`]; duplicate joint or link
//! names; cycles anywhere in the file; a moving chain joint without `<limit>` (continuous
//! joints excepted) or whose `<limit>` has no `effort`; non-finite origins or origins beyond
//! ±[`MAX_ORIGIN_M`]; negative masses; inertias that are not positive semidefinite or break
//! the triangle inequality.
//!
//! # Limitations
//!
//! Ignored: `<visual>`, `<collision>`, `<material>`, `<transmission>`, `<gazebo>`,
//! `<calibration>`, `<safety_controller>`, `<dynamics>` (damping/friction), `<mimic>` (a
//! mimic joint on the chain is treated as independent; off the chain it is locked at 0),
//! `acceleration`/`jerk` limits, and everything above `base_link` or not descending from it
//! (the base is fixed, so its own inertia does not matter). URDF has no armature or gravity:
//! import gives zero armature and `(0, 0, −9.81)` gravity (use [`Model::with_armature`]).
//! Continuous joints get infinite position limits. Names longer than
//! [`crate::NAME_CAPACITY`] bytes are cut.

use crate::model::{InertialProblem, check_inertial};
use crate::{Inertial, JointKind, JointLimits, Model, ModelError};
use nalgebra::{Isometry3, Matrix3, SVector, Translation3, UnitQuaternion, Vector3};
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

/// Largest accepted URDF text, bytes (64 MiB).
pub const MAX_URDF_BYTES: usize = 64 << 20;
/// Deepest accepted element nesting (`<robot>` is depth 1). URDF needs about 6; urdf-rs's
/// recursive parser overflows the stack near 20 000, so deeper files are refused before it
/// runs.
pub const MAX_URDF_DEPTH: usize = 256;
/// Largest accepted `|x|`, `|y|`, `|z|` of a joint or inertial `<origin>`, m.
pub const MAX_ORIGIN_M: f64 = 1e6;

/// Why a URDF could not be loaded as a [`Model`]. Every variant names the file element.
#[derive(Clone, Debug, PartialEq)]
pub enum UrdfError {
    /// The file could not be read.
    Io {
        /// The path.
        path: String,
        /// The OS error.
        message: String,
    },
    /// Not well-formed XML, or not a URDF urdf-rs can read.
    Parse(String),
    /// The text is longer than [`MAX_URDF_BYTES`].
    TooLarge {
        /// Its length, bytes.
        bytes: usize,
    },
    /// Elements nest deeper than [`MAX_URDF_DEPTH`].
    TooDeep {
        /// The name of the element that went too deep.
        element: String,
    },
    /// Two `<joint>` elements with the same name.
    DuplicateJoint {
        /// The name.
        joint: String,
    },
    /// Two `<link>` elements with the same name.
    DuplicateLink {
        /// The name.
        link: String,
    },
    /// No `<link name=…>` with this name (base or tip).
    UnknownLink(String),
    /// A link is the child of more than one joint (a graph, not a tree).
    NotATree {
        /// The link.
        link: String,
    },
    /// Joints form a cycle (parent of parent … of this link is the link itself), anywhere in
    /// the file, connected to the base or not.
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// `tip_link` does not descend from `base_link`.
    NotConnected {
        /// Base link name.
        base: String,
        /// Tip link name.
        tip: String,
    },
    /// A joint on the chain is neither revolute, continuous, prismatic nor fixed.
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// Its `type`.
        kind: String,
    },
    /// A revolute or prismatic joint without `<limit>` (urdf-rs would silently read 0/0).
    MissingLimit {
        /// Joint name.
        joint: String,
    },
    /// A required attribute is absent (urdf-rs would silently read 0), e.g. `effort` of a
    /// chain joint's `<limit>`.
    MissingAttribute {
        /// Joint name.
        joint: String,
        /// The element (`limit`).
        element: &'static str,
        /// The attribute (`effort`).
        attribute: &'static str,
    },
    /// Mass negative or not finite.
    BadMass {
        /// Link name.
        link: String,
        /// The value read.
        mass: f64,
    },
    /// Inertia or its origin not finite (or beyond [`MAX_ORIGIN_M`]), not positive
    /// semidefinite, or principal moments violating the triangle inequality.
    BadInertia {
        /// Link name.
        link: String,
    },
    /// A non-finite or absurd (beyond [`MAX_ORIGIN_M`]) origin, a non-finite or zero axis, or
    /// bad limits.
    BadJoint {
        /// Joint name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// The chain has a different number of moving joints than the model's `N`.
    WrongDof {
        /// `N`.
        expected: usize,
        /// Revolute/continuous/prismatic joints found between base and tip.
        found: usize,
    },
    /// The joint-space inertia is singular: this chain joint moves no mass or inertia about
    /// its axis (e.g. only massless links follow it) and has no armature.
    SingularInertia {
        /// Joint name.
        joint: String,
    },
    /// The assembled model failed [`Model::validate`].
    Model(ModelError),
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UrdfError::Io { path, message } => write!(f, "cannot read URDF file `{path}`: {message}"),
            UrdfError::Parse(m) => write!(f, "malformed URDF: {m}"),
            UrdfError::TooLarge { bytes } => write!(f, "URDF text of {bytes} bytes is larger than the {MAX_URDF_BYTES} accepted"),
            UrdfError::TooDeep { element } => write!(f, "<{element}> nests deeper than {MAX_URDF_DEPTH} elements"),
            UrdfError::DuplicateJoint { joint } => write!(f, "two <joint name=\"{joint}\"> elements"),
            UrdfError::DuplicateLink { link } => write!(f, "two <link name=\"{link}\"> elements"),
            UrdfError::UnknownLink(l) => write!(f, "no <link name=\"{l}\"> in the URDF"),
            UrdfError::NotATree { link } => write!(f, "<link name=\"{link}\"> is the child of more than one joint: not a tree"),
            UrdfError::Cycle { link } => write!(f, "<link name=\"{link}\"> is its own ancestor: the joints form a cycle"),
            UrdfError::NotConnected { base, tip } => write!(f, "tip link `{tip}` does not descend from base link `{base}`"),
            UrdfError::UnsupportedJoint { joint, kind } => {
                write!(f, "<joint name=\"{joint}\" type=\"{kind}\"> on the chain: only revolute, continuous, prismatic and fixed are supported")
            }
            UrdfError::MissingLimit { joint } => write!(f, "<joint name=\"{joint}\"> has no <limit>"),
            UrdfError::MissingAttribute { joint, element, attribute } => write!(f, "<joint name=\"{joint}\">: <{element}> has no `{attribute}`"),
            UrdfError::BadMass { link, mass } => write!(f, "<link name=\"{link}\">: mass {mass} must be finite and >= 0"),
            UrdfError::BadInertia { link } => write!(
                f,
                "<link name=\"{link}\">: inertia must be finite, positive semidefinite and satisfy the triangle inequality (origin within {MAX_ORIGIN_M} m)"
            ),
            UrdfError::BadJoint { joint, reason } => write!(f, "<joint name=\"{joint}\">: {reason}"),
            UrdfError::WrongDof { expected, found } => write!(f, "the chain has {found} moving joints, the model needs {expected}"),
            UrdfError::SingularInertia { joint } => {
                write!(f, "<joint name=\"{joint}\"> moves no inertia about its axis (massless links) and has no armature: singular joint-space inertia")
            }
            UrdfError::Model(e) => write!(f, "invalid model: {e}"),
        }
    }
}

impl std::error::Error for UrdfError {}

/// Raw-XML facts urdf-rs hides: which top-level joints have `<limit>`, and which of those
/// limits have an `effort` attribute; and the names in document order (for duplicates).
struct RawFacts {
    joints_with_limit: HashSet<String>,
    joints_with_effort: HashSet<String>,
}

/// Step 1a: caps on size and nesting depth (before urdf-rs's recursive parser runs), and the
/// raw facts. Iterative, so any depth is safe here.
fn scan_raw(xml: &str) -> Result<RawFacts, UrdfError> {
    use quick_xml::events::Event;
    if xml.len() > MAX_URDF_BYTES {
        return Err(UrdfError::TooLarge { bytes: xml.len() });
    }
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut depth = 0usize;
    // (element kind at depth 1, its name)
    let mut current: Option<(Vec<u8>, String)> = None;
    let mut facts = RawFacts { joints_with_limit: HashSet::new(), joints_with_effort: HashSet::new() };
    let mut saw_robot = false;
    loop {
        let ev = reader.read_event().map_err(|e| UrdfError::Parse(format!("at byte {}: {e}", reader.buffer_position())))?;
        let (start, empty) = match &ev {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if depth <= 1 {
                    current = None;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        if let Some(e) = start {
            let name = e.name().as_ref().to_vec();
            if depth + 1 > MAX_URDF_DEPTH {
                return Err(UrdfError::TooDeep { element: String::from_utf8_lossy(&name).into_owned() });
            }
            if depth == 0 && name == b"robot" {
                saw_robot = true;
            }
            if depth == 1 && (name == b"link" || name == b"joint") {
                let n = e
                    .try_get_attribute("name")
                    .ok()
                    .flatten()
                    .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                    .unwrap_or_default();
                current = if empty { None } else { Some((name.clone(), n)) };
            } else if depth == 2 {
                if let Some((kind, n)) = &current {
                    if kind == b"joint" && name == b"limit" {
                        facts.joints_with_limit.insert(n.clone());
                        if e.try_get_attribute("effort").ok().flatten().is_some() {
                            facts.joints_with_effort.insert(n.clone());
                        }
                    }
                }
            }
            if !empty {
                depth += 1;
            }
        }
    }
    if depth != 0 {
        return Err(UrdfError::Parse("unexpected end of document (unclosed element)".to_string()));
    }
    if !saw_robot {
        return Err(UrdfError::Parse("no <robot> root element".to_string()));
    }
    Ok(facts)
}

/// URDF's `rpy` of a rotation (`R = Rz(yaw) Ry(pitch) Rx(roll)`), accurate to rounding at
/// every pitch. Near pitch = ±π/2 (`0.99 ≤ |R₂₀| < 1`) nalgebra's `euler_angles` (pitch from
/// `asin(−R₂₀)`, then roll and yaw divided by its cosine) is inaccurate: its angles give back
/// the rotation only to 0.07 rad at `rpy = 1.5 π/2 0` (where `R₂₀` rounds to `−1 + 2e-16`),
/// to 7e-9 rad at a pitch of 1.5707963, so an export → import round trip moved such frames.
/// There the pitch is `atan2(−R₂₀, hypot(R₀₀, R₁₀))`, the yaw `atan2(R₁₀, R₀₀)`, and the roll
/// the one that completes `Rz(yaw) Ry(pitch)` to `R` (the yaw's error near the lock is a
/// rotation about the roll axis, which the roll absorbs). Elsewhere, and at the exact lock
/// `|R₂₀| = 1` (nalgebra's own exact branch), nalgebra's angles are kept, so those exports
/// are unchanged bit for bit.
fn rpy(rot: &UnitQuaternion<f64>) -> [f64; 3] {
    let m = rot.to_rotation_matrix().into_inner();
    if m[(2, 0)].abs() < 0.99 || m[(2, 0)].abs() >= 1.0 {
        let (r, p, y) = rot.euler_angles();
        return [r, p, y];
    }
    let pitch = (-m[(2, 0)]).atan2(m[(0, 0)].hypot(m[(1, 0)]));
    let yaw = m[(1, 0)].atan2(m[(0, 0)]);
    let rest = (UnitQuaternion::from_euler_angles(0.0, pitch, yaw).inverse() * rot).to_rotation_matrix().into_inner();
    [rest[(2, 1)].atan2(rest[(2, 2)]), pitch, yaw]
}

fn pose_iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let r = UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]);
    Isometry3::from_parts(Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]), r)
}

/// Finite, and the translation within ±[`MAX_ORIGIN_M`].
fn sane_pose(p: &urdf_rs::Pose) -> bool {
    p.xyz.iter().all(|x| x.is_finite() && x.abs() <= MAX_ORIGIN_M) && p.rpy.iter().all(|x| x.is_finite())
}

fn check_origin(j: &urdf_rs::Joint) -> Result<(), UrdfError> {
    if sane_pose(&j.origin) {
        Ok(())
    } else {
        Err(UrdfError::BadJoint { joint: j.name.clone(), reason: format!("<origin> must be finite, with |xyz| <= {MAX_ORIGIN_M} m") })
    }
}

/// A link's inertial in its own frame; a link without `<inertial>` is massless (URDF spec).
fn link_inertial(l: &urdf_rs::Link) -> Result<Inertial<f64>, UrdfError> {
    let i = &l.inertial;
    let m = i.mass.value;
    if !m.is_finite() || m < 0.0 {
        return Err(UrdfError::BadMass { link: l.name.clone(), mass: m });
    }
    if !sane_pose(&i.origin) {
        return Err(UrdfError::BadInertia { link: l.name.clone() });
    }
    let t = &i.inertia;
    let local = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    let body = Inertial { mass: m, com: Vector3::zeros(), inertia: local };
    check_inertial(&body).map_err(|e| match e {
        InertialProblem::Mass => UrdfError::BadMass { link: l.name.clone(), mass: m },
        InertialProblem::Inertia => UrdfError::BadInertia { link: l.name.clone() },
    })?;
    Ok(body.transformed(&pose_iso(&i.origin)))
}

fn kind_name(k: &urdf_rs::JointType) -> &'static str {
    use urdf_rs::JointType::*;
    match k {
        Revolute => "revolute",
        Continuous => "continuous",
        Prismatic => "prismatic",
        Fixed => "fixed",
        Floating => "floating",
        Planar => "planar",
        Spherical => "spherical",
    }
}

/// The kinematic tree of a parsed URDF: links by name, each link's parent joint, each link's
/// child joints (document order).
struct Tree<'r> {
    links: HashMap<&'r str, &'r urdf_rs::Link>,
    parent_joint: HashMap<&'r str, &'r urdf_rs::Joint>,
    children: HashMap<&'r str, Vec<&'r urdf_rs::Joint>>,
}

impl<'r> Tree<'r> {
    /// Step 2a: unique names, known links, one parent per link, no cycle anywhere.
    fn build(robot: &'r urdf_rs::Robot) -> Result<Self, UrdfError> {
        let mut links = HashMap::new();
        for l in &robot.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(UrdfError::DuplicateLink { link: l.name.clone() });
            }
        }
        let mut names = HashSet::new();
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            if !names.insert(j.name.as_str()) {
                return Err(UrdfError::DuplicateJoint { joint: j.name.clone() });
            }
            for l in [&j.parent.link, &j.child.link] {
                if !links.contains_key(l.as_str()) {
                    return Err(UrdfError::UnknownLink(l.clone()));
                }
            }
            if parent_joint.insert(j.child.link.as_str(), j).is_some() {
                return Err(UrdfError::NotATree { link: j.child.link.clone() });
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        // Every link's ancestry must end at a root within #joints steps; memoise finished links.
        let mut done: HashSet<&str> = HashSet::new();
        for l in &robot.links {
            let mut walk: Vec<&str> = Vec::new();
            let mut cur = l.name.as_str();
            while !done.contains(cur) {
                let Some(j) = parent_joint.get(cur) else { break };
                if walk.len() > robot.joints.len() {
                    return Err(UrdfError::Cycle { link: cur.to_string() });
                }
                walk.push(cur);
                cur = j.parent.link.as_str();
            }
            done.extend(walk);
            done.insert(l.name.as_str());
        }
        Ok(Self { links, parent_joint, children })
    }

    /// Step 2b: the joints from `base` to `tip`, in order.
    fn chain(&self, base: &str, tip: &str) -> Result<Vec<&'r urdf_rs::Joint>, UrdfError> {
        for name in [base, tip] {
            if !self.links.contains_key(name) {
                return Err(UrdfError::UnknownLink(name.to_string()));
            }
        }
        let mut path = Vec::new();
        let mut cur = tip;
        while cur != base {
            let Some(j) = self.parent_joint.get(cur) else {
                return Err(UrdfError::NotConnected { base: base.to_string(), tip: tip.to_string() });
            };
            path.push(*j);
            cur = j.parent.link.as_str();
        }
        path.reverse();
        Ok(path)
    }
}

/// The moving joints of the chain, in the model's terms.
struct ChainModel<'r, const N: usize> {
    kinds: [JointKind; N],
    placements: [Isometry3<f64>; N],
    axes: [Vector3<f64>; N],
    limits: [JointLimits<f64>; N],
    tool: Isometry3<f64>,
    joints: [&'r str; N],
    links: [&'r str; N],
    /// For every link placed so far: its segment (moving link index, `None` = base) and its
    /// pose in that segment's frame.
    seg_of: HashMap<&'r str, (Option<usize>, Isometry3<f64>)>,
}

/// Limits of a moving chain joint: `<limit>` required (except continuous), with `effort`.
fn chain_limits(j: &urdf_rs::Joint, facts: &RawFacts) -> Result<JointLimits<f64>, UrdfError> {
    let has = facts.joints_with_limit.contains(&j.name);
    let continuous = j.joint_type == urdf_rs::JointType::Continuous;
    if !has && !continuous {
        return Err(UrdfError::MissingLimit { joint: j.name.clone() });
    }
    if has && !facts.joints_with_effort.contains(&j.name) {
        return Err(UrdfError::MissingAttribute { joint: j.name.clone(), element: "limit", attribute: "effort" });
    }
    let l = &j.limit;
    let inf = f64::INFINITY;
    let lim = if continuous {
        JointLimits { q_min: -inf, q_max: inf, qd_max: if has { l.velocity } else { inf }, tau_max: if has { l.effort } else { inf } }
    } else {
        JointLimits { q_min: l.lower, q_max: l.upper, qd_max: l.velocity, tau_max: l.effort }
    };
    if [lim.q_min, lim.q_max, lim.qd_max, lim.tau_max].iter().any(|x| x.is_nan()) || lim.q_min > lim.q_max || lim.qd_max < 0.0 || lim.tau_max < 0.0 {
        return Err(UrdfError::BadJoint { joint: j.name.clone(), reason: "<limit> must satisfy lower <= upper, velocity >= 0, effort >= 0".to_string() });
    }
    Ok(lim)
}

/// Step 2c: check the chain's joints and fold fixed joints into placements and the tool.
fn chain_model<'r, const N: usize>(path: &[&'r urdf_rs::Joint], base: &'r str, facts: &RawFacts) -> Result<ChainModel<'r, N>, UrdfError> {
    use urdf_rs::JointType;
    let mut found = 0;
    for j in path {
        check_origin(j)?;
        match j.joint_type {
            JointType::Revolute | JointType::Continuous | JointType::Prismatic => found += 1,
            JointType::Fixed => {}
            ref k => return Err(UrdfError::UnsupportedJoint { joint: j.name.clone(), kind: kind_name(k).to_string() }),
        }
    }
    if found != N {
        return Err(UrdfError::WrongDof { expected: N, found });
    }
    let mut c = ChainModel {
        kinds: [JointKind::Revolute; N],
        placements: [Isometry3::identity(); N],
        axes: [Vector3::z(); N],
        limits: [JointLimits::unlimited(); N],
        tool: Isometry3::identity(),
        joints: [""; N],
        links: [""; N],
        seg_of: HashMap::new(),
    };
    c.seg_of.insert(base, (None, Isometry3::identity()));
    let mut seg: Option<usize> = None;
    let mut t = Isometry3::identity();
    for j in path {
        let o = pose_iso(&j.origin);
        if j.joint_type == JointType::Fixed {
            t *= o;
        } else {
            let k = seg.map_or(0, |s| s + 1);
            c.placements[k] = t * o;
            let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
            // The length too must be finite (components near f64::MAX overflow it), or the
            // model refuses the axis without naming the joint.
            let n = a.norm();
            if !a.iter().all(|x| x.is_finite()) || !n.is_finite() || n < 1e-12 {
                return Err(UrdfError::BadJoint { joint: j.name.clone(), reason: "<axis> must be finite, non-zero and of finite length".to_string() });
            }
            c.axes[k] = a;
            c.kinds[k] = if j.joint_type == JointType::Prismatic { JointKind::Prismatic } else { JointKind::Revolute };
            c.limits[k] = chain_limits(j, facts)?;
            c.joints[k] = j.name.as_str();
            c.links[k] = j.child.link.as_str();
            seg = Some(k);
            t = Isometry3::identity();
        }
        c.seg_of.insert(j.child.link.as_str(), (seg, t));
    }
    c.tool = t;
    Ok(c)
}

/// Step 3: attach every link descending from the base to a segment; subtrees off the chain
/// are locked at their zero position (whatever their joint type).
fn lock_branches<'r, const N: usize>(tree: &Tree<'r>, path: &[&'r urdf_rs::Joint], base: &'r str, c: &mut ChainModel<'r, N>) -> Result<(), UrdfError> {
    let on_path: HashSet<&str> = path.iter().map(|j| j.name.as_str()).collect();
    let mut stack: Vec<&str> = path.iter().map(|j| j.child.link.as_str()).collect();
    stack.push(base);
    let mut visited: HashSet<&str> = HashSet::new();
    while let Some(l) = stack.pop() {
        if !visited.insert(l) {
            continue;
        }
        let Some(&(s, pose)) = c.seg_of.get(l) else { continue };
        for j in tree.children.get(l).map(|v| v.as_slice()).unwrap_or(&[]) {
            if on_path.contains(j.name.as_str()) {
                continue;
            }
            check_origin(j)?;
            let child = j.child.link.as_str();
            if c.seg_of.contains_key(child) {
                return Err(UrdfError::NotATree { link: child.to_string() });
            }
            c.seg_of.insert(child, (s, pose * pose_iso(&j.origin)));
            stack.push(child);
        }
    }
    Ok(())
}

/// Step 3b: the merged inertial of every segment (URDF link order, so deterministic).
fn merge_inertials<const N: usize>(robot: &urdf_rs::Robot, c: &ChainModel<'_, N>) -> Result<[Inertial<f64>; N], UrdfError> {
    let mut inertials = [Inertial::zero(); N];
    for l in &robot.links {
        let Some(&(Some(k), pose)) = c.seg_of.get(l.name.as_str()) else { continue };
        let body = link_inertial(l)?;
        inertials[k] = inertials[k].combined(&body.transformed(&pose));
    }
    // Symmetrise (parallel-axis sums are symmetric up to rounding).
    for b in inertials.iter_mut() {
        b.inertia = (b.inertia + b.inertia.transpose()) * 0.5;
    }
    Ok(inertials)
}

/// Steps 4–5: assemble, validate, name the URDF element of any model error.
fn build_model<const N: usize>(c: ChainModel<'_, N>, inertials: [Inertial<f64>; N]) -> Result<Model<f64, N>, UrdfError> {
    let link_name = |i: usize| c.links.get(i).map(|s| s.to_string());
    let joint_name = |i: usize| c.joints.get(i).map(|s| s.to_string());
    let m = Model::new_with_kinds(c.kinds, c.placements, c.axes, inertials, SVector::zeros(), c.limits, c.tool).map_err(|e| match e {
        ModelError::BadInertia { link } | ModelError::BadMass { link } => link_name(link).map_or(UrdfError::Model(e), |link| UrdfError::BadInertia { link }),
        ModelError::SingularInertia { joint } => joint_name(joint).map_or(UrdfError::Model(e), |joint| UrdfError::SingularInertia { joint }),
        e => UrdfError::Model(e),
    })?;
    Ok(m.with_names(&c.joints, &c.links))
}

impl<const N: usize> Model<f64, N> {
    /// Load the serial chain `base_link → tip_link` of a URDF file. See the module docs
    /// ([`crate::urdf`]) for what is merged, locked and ignored.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>, base_link: &str, tip_link: &str) -> Result<Self, UrdfError> {
        let p = path.as_ref();
        let xml = std::fs::read_to_string(p).map_err(|e| UrdfError::Io { path: p.display().to_string(), message: e.to_string() })?;
        Self::from_urdf_str(&xml, base_link, tip_link)
    }

    /// Load the serial chain `base_link → tip_link` from URDF text. Never panics; every
    /// problem is a [`UrdfError`]. The tool frame is `tip_link`'s frame; joint and link names
    /// are the URDF's ([`Model::joint_names`], [`Model::link_names`]).
    ///
    /// Steps: size/depth caps and raw facts → parse → tree (unique names, no cycle) → chain
    /// (joint checks, fixed joints folded) → branch locking → inertial merging → model build
    /// and validation (a singular joint-space inertia names its joint).
    pub fn from_urdf_str(xml: &str, base_link: &str, tip_link: &str) -> Result<Self, UrdfError> {
        let facts = scan_raw(xml)?;
        let robot = urdf_rs::read_from_string(xml).map_err(|e| UrdfError::Parse(e.to_string()))?;
        let tree = Tree::build(&robot)?;
        let path = tree.chain(base_link, tip_link)?;
        let base = tree.links.get_key_value(base_link).map(|(k, _)| *k).unwrap_or(base_link);
        let mut chain = chain_model::<N>(&path, base, &facts)?;
        lock_branches(&tree, &path, base, &mut chain)?;
        let inertials = merge_inertials(&robot, &chain)?;
        build_model(chain, inertials)
    }
    /// Export as URDF text (see the module docs for the layout and names). The armature and
    /// gravity are not representable in URDF and are not written. Infinite limits are
    /// written as ±1e9 (URDF readers reject `inf`).
    pub fn to_urdf_string(&self, robot_name: &str) -> String {
        write_robot(self.urdf_robot(robot_name))
    }

    /// [`Model::to_urdf_string`] plus one massless link per entry of `frames`, each on a
    /// fixed joint `<name>_joint` from its `parent_link` at its `offset` (`xyz` + `rpy`, the
    /// same conversion as the model's joints), written after the model's links and joints in
    /// the order given. A parent is [`BASE_LINK`], a [`link_name`] of the model, [`TOOL_LINK`]
    /// or an earlier frame. With no frames the text is [`Model::to_urdf_string`]'s, byte for
    /// byte. Errors ([`FrameError`]) name the frame: a name that is empty or not
    /// `[A-Za-z0-9_]`, a name (or its joint's name) that is already a link or joint of the
    /// file, an unknown parent, an offset that is not finite or beyond ±[`MAX_ORIGIN_M`]
    /// (the import would refuse it).
    pub fn to_urdf_string_with_frames(&self, robot_name: &str, frames: &[ExtraFrame]) -> Result<String, FrameError> {
        let mut robot = self.urdf_robot(robot_name);
        let mut links: HashSet<String> = robot.links.iter().map(|l| l.name.clone()).collect();
        let mut joints: HashSet<String> = robot.joints.iter().map(|j| j.name.clone()).collect();
        for f in frames {
            let name = f.name.clone();
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(FrameError::BadName { frame: name });
            }
            let joint = frame_joint_name(&name);
            if links.contains(&name) || joints.contains(&name) || links.contains(&joint) || joints.contains(&joint) {
                return Err(FrameError::Duplicate { frame: name });
            }
            if !links.contains(&f.parent_link) {
                return Err(FrameError::UnknownParent { frame: name, parent: f.parent_link.clone() });
            }
            let origin = urdf_pose(&f.offset);
            if !sane_pose(&origin) || !f.offset.rotation.coords.iter().all(|x| x.is_finite()) {
                return Err(FrameError::BadOffset { frame: name });
            }
            robot.links.push(urdf_link(name.clone(), &Inertial::zero()));
            robot.joints.push(urdf_joint(joint.clone(), urdf_rs::JointType::Fixed, f.parent_link.clone(), name.clone(), origin, [1.0, 0.0, 0.0], urdf_rs::JointLimit::default()));
            links.insert(name);
            joints.insert(joint);
        }
        Ok(write_robot(robot))
    }

    /// The exported robot ([`Model::to_urdf_string`]) before serialisation.
    fn urdf_robot(&self, robot_name: &str) -> urdf_rs::Robot {
        let big = 1e9;
        let fin = |x: f64| x.clamp(-big, big);
        let mut links = Vec::with_capacity(N + 2);
        let mut joints = Vec::with_capacity(N + 1);
        links.push(urdf_link(BASE_LINK.to_string(), &Inertial::zero()));
        for i in 0..N {
            let lname = link_name(i + 1);
            links.push(urdf_link(lname.clone(), &self.links()[i]));
            let parent = link_name(i);
            let l = &self.limits()[i];
            let a = self.axes()[i];
            let kind = match self.kinds()[i] {
                JointKind::Revolute => urdf_rs::JointType::Revolute,
                JointKind::Prismatic => urdf_rs::JointType::Prismatic,
            };
            joints.push(urdf_joint(
                joint_name(i + 1),
                kind,
                parent,
                lname,
                urdf_pose(&self.placements()[i]),
                [a[0], a[1], a[2]],
                urdf_rs::JointLimit { lower: fin(l.q_min), upper: fin(l.q_max), effort: fin(l.tau_max), velocity: fin(l.qd_max), ..Default::default() },
            ));
        }
        links.push(urdf_link(TOOL_LINK.to_string(), &Inertial::zero()));
        joints.push(urdf_joint(
            TOOL_JOINT.to_string(),
            urdf_rs::JointType::Fixed,
            link_name(N),
            TOOL_LINK.to_string(),
            urdf_pose(self.tool()),
            [1.0, 0.0, 0.0],
            urdf_rs::JointLimit::default(),
        ));
        urdf_rs::Robot { name: robot_name.to_string(), version: None, links, joints, materials: Vec::new() }
    }
}

fn write_robot(robot: urdf_rs::Robot) -> String {
    // Serialising plain structs of numbers and names cannot fail; fall back to an empty
    // robot rather than panic.
    urdf_rs::write_to_string(&robot).unwrap_or_else(|_| format!("<robot name=\"{}\"/>", robot.name))
}

/// A pose as URDF `xyz` + `rpy` (the one conversion of the exporter, [`rpy`]).
fn urdf_pose(iso: &Isometry3<f64>) -> urdf_rs::Pose {
    let [r, p, y] = rpy(&iso.rotation);
    let t = iso.translation.vector;
    urdf_rs::Pose { xyz: urdf_rs::Vec3([t[0], t[1], t[2]]), rpy: urdf_rs::Vec3([r, p, y]) }
}

/// A URDF link carrying `b` (mass, centre of mass, inertia about the centre of mass in link
/// axes); `Inertial::zero()` gives a massless frame link.
fn urdf_link(name: String, b: &Inertial<f64>) -> urdf_rs::Link {
    urdf_rs::Link {
        name,
        inertial: urdf_rs::Inertial {
            origin: urdf_rs::Pose { xyz: urdf_rs::Vec3([b.com[0], b.com[1], b.com[2]]), rpy: urdf_rs::Vec3([0.0; 3]) },
            mass: urdf_rs::Mass { value: b.mass },
            inertia: urdf_rs::Inertia {
                ixx: b.inertia[(0, 0)],
                ixy: b.inertia[(0, 1)],
                ixz: b.inertia[(0, 2)],
                iyy: b.inertia[(1, 1)],
                iyz: b.inertia[(1, 2)],
                izz: b.inertia[(2, 2)],
            },
        },
        visual: Vec::new(),
        collision: Vec::new(),
    }
}

fn urdf_joint(name: String, kind: urdf_rs::JointType, parent: String, child: String, origin: urdf_rs::Pose, axis: [f64; 3], lim: urdf_rs::JointLimit) -> urdf_rs::Joint {
    urdf_rs::Joint {
        name,
        joint_type: kind,
        origin,
        parent: urdf_rs::LinkName { link: parent },
        child: urdf_rs::LinkName { link: child },
        axis: urdf_rs::Axis { xyz: urdf_rs::Vec3(axis) },
        limit: lim,
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

/// Name of the exported base link (the fixed root; [`Model::to_urdf_string`]).
pub const BASE_LINK: &str = "base_link";
/// Name of the exported tool link (massless, on the fixed joint [`TOOL_JOINT`] from the last link).
pub const TOOL_LINK: &str = "tool";
/// Name of the exported tool's fixed joint.
pub const TOOL_JOINT: &str = "tool_joint";

/// Name of the exported link moved by joint `i` (1-based: `link1 … linkN`); `link_name(0)`
/// is [`BASE_LINK`], so `link_name(i − 1)` is always the parent of `link_name(i)`.
pub fn link_name(i: usize) -> String {
    if i == 0 { BASE_LINK.to_string() } else { format!("link{i}") }
}

/// Name of the exported joint `i` (1-based: `joint1 … jointN`), whose child is [`link_name`]`(i)`.
pub fn joint_name(i: usize) -> String {
    format!("joint{i}")
}

/// Name of the fixed joint that carries an [`ExtraFrame`] named `frame`: `<frame>_joint`.
pub fn frame_joint_name(frame: &str) -> String {
    format!("{frame}_joint")
}

/// A massless frame fixed to a link of an exported URDF ([`Model::to_urdf_string_with_frames`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ExtraFrame {
    /// Link name of the frame (`[A-Za-z0-9_]+`, unique in the file).
    pub name: String,
    /// The link it is fixed to: [`BASE_LINK`], a [`link_name`], [`TOOL_LINK`] or an earlier frame.
    pub parent_link: String,
    /// Its pose in the parent link's frame (m, rotation), `ᵖT_f`: its FK pose is `⁰T_p · ᵖT_f`.
    pub offset: Isometry3<f64>,
}

/// Why [`Model::to_urdf_string_with_frames`] refused a frame (each variant names it).
#[derive(Clone, Debug, PartialEq)]
pub enum FrameError {
    /// The name is empty or not `[A-Za-z0-9_]`.
    BadName {
        /// The frame's name.
        frame: String,
    },
    /// The name, or its joint's `<name>_joint`, is already a link or joint of the file.
    Duplicate {
        /// The frame's name.
        frame: String,
    },
    /// The parent is not a link of the file (nor an earlier frame).
    UnknownParent {
        /// The frame's name.
        frame: String,
        /// The parent link asked for.
        parent: String,
    },
    /// The offset is not finite, or its translation is beyond ±[`MAX_ORIGIN_M`].
    BadOffset {
        /// The frame's name.
        frame: String,
    },
}

impl FrameError {
    /// The name of the frame refused (every variant carries it).
    pub fn frame(&self) -> &str {
        match self {
            FrameError::BadName { frame } | FrameError::Duplicate { frame } | FrameError::UnknownParent { frame, .. } | FrameError::BadOffset { frame } => frame,
        }
    }
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameError::BadName { frame } => write!(f, "frame {frame:?}: a name must be non-empty [A-Za-z0-9_]"),
            FrameError::Duplicate { frame } => write!(f, "frame {frame:?}: it or its joint {:?} is already a link or joint of the URDF", frame_joint_name(frame)),
            FrameError::UnknownParent { frame, parent } => write!(f, "frame {frame:?}: parent link {parent:?} is not in the URDF"),
            FrameError::BadOffset { frame } => write!(f, "frame {frame:?}: offset must be finite, with |xyz| <= {MAX_ORIGIN_M} m"),
        }
    }
}

impl std::error::Error for FrameError {}
