//! `urdf_import` (arbitrary bytes) and `urdf_mutate` (structure-aware mutations of real
//! URDFs) through `Model::from_urdf_str`.
//!
//! Invariants, for every text, base and tip link and joint count `N`:
//! - no panic, hang or absurd allocation (libFuzzer's `-timeout` and `-malloc_limit_mb`);
//! - `Err(e)`: `e` is never the unnamed `UrdfError::Model` (the URDF layer must catch what
//!   the model would refuse, naming the element), and a joint or link it names is in the text;
//! - `Ok(model)`: the model validates; RNEA at the zero state, gravity and ABA at the default
//!   configuration, CRBA's Cholesky factor and the tool pose are finite; the model exported
//!   with `to_urdf_string` imports again with the same mass matrix and gravity torque.

use crate::Num;
use arbitrary::Arbitrary;
use nalgebra::SVector;
use quick_xml::events::Event;
use srex_model::{Model, UrdfError, Workspace, aba, crba, forward_kinematics, gravity, rnea};

/// The real URDFs the structure-aware target starts from and the byte target is seeded
/// with: `(text, base link, tip link, moving joints)`.
pub fn seeds() -> Vec<(String, &'static str, &'static str, usize)> {
    use srex_model::{SrexParams, Subject, srex};
    let mut v = vec![
        (srex(&SrexParams::default()).to_urdf_string("srex"), "base_link", "tool", 7),
        (srex(&SrexParams { subject: Some(Subject::A), ..SrexParams::default() }).to_urdf_string("srex_a"), "base_link", "tool", 7),
    ];
    for (x, b, t, n) in SMALL {
        v.push((x.to_string(), b, t, n));
    }
    v
}

/// Small hand-written URDFs covering what the importer handles: the 2-DOF arm of the
/// crate's tests, a locked prismatic finger, a fixed tool, a continuous joint, a massless
/// frame link, a point mass, and a 3-DOF arm with a flange and two fingers.
pub const SMALL: [(&str, &str, &str, usize); 3] = [
    (
        r#"<robot name="t"><link name="base"/><link name="l1"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link><link name="l2"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link><joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint><joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint></robot>"#,
        "base",
        "l2",
        2,
    ),
    (
        r#"<robot name="b"><link name="base"/><link name="l1"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link><link name="l2"><inertial><origin xyz="0 0.05 0" rpy="0.1 0.2 0.3"/><mass value="0.5"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link><link name="finger"><inertial><mass value="0.5"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link><link name="tcp"/><joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/></joint><joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="0 1.5707963267948966 0"/><axis xyz="0.6 0.8 0"/><limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint><joint name="f" type="prismatic"><parent link="l2"/><child link="finger"/><origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint><joint name="t" type="fixed"><parent link="l2"/><child link="tcp"/><origin xyz="0 0 0.3"/></joint></robot>"#,
        "base",
        "tcp",
        2,
    ),
    (
        r#"<robot name="arm3"><link name="world"/><link name="base"><inertial><mass value="4"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link><link name="a"><inertial><origin xyz="0 0 0.15"/><mass value="2"/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial></link><link name="b"><inertial><origin xyz="0.2 0 0"/><mass value="1.5"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.015"/></inertial></link><link name="c"><inertial><origin xyz="0.05 0 0"/><mass value="0.8"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link><link name="flange"/><link name="hand"><inertial><origin xyz="0 0 0.04"/><mass value="0.6"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial></link><link name="left"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link><link name="right"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link><link name="tcp"/><joint name="fix" type="fixed"><parent link="world"/><child link="base"/></joint><joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.175"/><dynamics damping="0.1" friction="0.2"/></joint><joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-1.76" upper="1.76" effort="87" velocity="2.175"/></joint><joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.4 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 -1"/><limit lower="-2.9" upper="2.9" effort="12" velocity="2.61"/><safety_controller k_velocity="10"/></joint><joint name="flange_joint" type="fixed"><parent link="c"/><child link="flange"/><origin xyz="0.1 0 0"/></joint><joint name="hand_joint" type="fixed"><parent link="flange"/><child link="hand"/><origin rpy="0 0 -0.785398163397"/></joint><joint name="fl" type="prismatic"><parent link="hand"/><child link="left"/><origin xyz="0 0 0.06"/><axis xyz="0 1 0"/><limit effort="20" lower="0" upper="0.04" velocity="0.2"/></joint><joint name="fr" type="prismatic"><parent link="hand"/><child link="right"/><origin xyz="0 0 0.06"/><axis xyz="0 -1 0"/><limit effort="20" lower="0" upper="0.04" velocity="0.2"/><mimic joint="fl"/></joint><joint name="tcp_joint" type="fixed"><parent link="hand"/><child link="tcp"/><origin xyz="0 0 0.1"/></joint></robot>"#,
        "world",
        "tcp",
        3,
    ),
];

/// Imports `xml` from `base` to `tip` as an `n`-joint model (the joint counts the targets
/// use) and asserts the invariants.
pub fn check(xml: &str, base: &str, tip: &str, n: usize) {
    match n {
        1 => check_n::<1>(xml, base, tip),
        2 => check_n::<2>(xml, base, tip),
        3 => check_n::<3>(xml, base, tip),
        4 => check_n::<4>(xml, base, tip),
        6 => check_n::<6>(xml, base, tip),
        8 => check_n::<8>(xml, base, tip),
        _ => check_n::<7>(xml, base, tip),
    }
}

/// Whether `name` can be looked for in `xml` literally (no entity or character references,
/// which urdf-rs decodes).
fn literal(xml: &str) -> bool {
    !xml.contains('&')
}

fn check_n<const N: usize>(xml: &str, base: &str, tip: &str) {
    match Model::<f64, N>::from_urdf_str(xml, base, tip) {
        Ok(m) => check_model(&m),
        Err(e) => check_error(&e, xml, base, tip),
    }
}

fn check_error(e: &UrdfError, xml: &str, base: &str, tip: &str) {
    assert!(!e.to_string().is_empty());
    let named = match e {
        UrdfError::Model(m) => panic!("unnamed model error from the URDF importer: {m:?} ({e})"),
        UrdfError::DuplicateJoint { joint } | UrdfError::UnsupportedJoint { joint, .. } | UrdfError::MissingLimit { joint } | UrdfError::MissingAttribute { joint, .. } => {
            Some(joint.as_str())
        }
        UrdfError::BadJoint { joint, .. } | UrdfError::SingularInertia { joint } => Some(joint.as_str()),
        UrdfError::DuplicateLink { link } | UrdfError::NotATree { link } | UrdfError::Cycle { link } | UrdfError::BadMass { link, .. } | UrdfError::BadInertia { link } => {
            Some(link.as_str())
        }
        UrdfError::UnknownLink(l) => Some(l.as_str()),
        UrdfError::NotConnected { base: b, tip: t } => {
            assert_eq!((b.as_str(), t.as_str()), (base, tip), "NotConnected names other links");
            None
        }
        _ => None,
    };
    if let Some(name) = named {
        let in_args = name == base || name == tip;
        assert!(in_args || !literal(xml) || xml.contains(name), "error names `{name}`, which is not in the text: {e:?}");
    }
}

fn finite<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> bool {
    m.iter().all(|x| x.is_finite())
}

/// The model-level invariants of an imported model.
pub fn check_model<const N: usize>(m: &Model<f64, N>) {
    assert_eq!(m.validate(), Ok(()), "an imported model fails validate()");
    let mut ws = Workspace::new();
    let z = SVector::<f64, N>::zeros();
    let tau0 = rnea(m, &mut ws, &z, &z, &z);
    assert!(finite(&tau0), "RNEA at the zero state is not finite: {tau0:?}");
    let q0 = m.default_configuration();
    assert!(finite(&q0), "default configuration not finite");
    let g = gravity(m, &mut ws, &q0);
    assert!(finite(&g), "gravity at the default configuration is not finite: {g:?}");
    let a = aba(m, &mut ws, &q0, &z, &z);
    assert!(finite(&a), "ABA at the default configuration is not finite: {a:?}");
    let mm = crba(m, &mut ws, &q0);
    assert!(finite(&mm), "CRBA not finite");
    forward_kinematics(m, &mut ws, &q0);
    assert!(finite(&ws.tool_pose().to_homogeneous()), "tool pose not finite");

    // Export → import gives the same dynamics (same mass matrix and gravity torque up to
    // rounding; the exported "unlimited" limits are ±1e9, so compare where both are defined).
    let xml = m.to_urdf_string("fuzz");
    let back = match Model::<f64, N>::from_urdf_str(&xml, "base_link", "tool") {
        Ok(b) => b.with_armature(*m.armature()),
        Err(e) => panic!("an imported model's export does not import: {e}\n{xml}"),
    };
    let mut ws2 = Workspace::new();
    let q = back.default_configuration();
    let (m1, m2) = (crba(m, &mut ws, &q), crba(&back, &mut ws2, &q));
    let tol = 1e-9 * (1.0 + m1.amax());
    assert!((m1 - m2).amax() <= tol, "mass matrix changes on export → import: {} (scale {})", (m1 - m2).amax(), m1.amax());
    let (g1, g2) = (gravity(m, &mut ws, &q), gravity(&back, &mut ws2, &q));
    let tol = 1e-9 * (1.0 + g1.amax() + gravity_scale(m));
    assert!((g1 - g2).amax() <= tol, "gravity torque changes on export → import: {} (scale {})", (g1 - g2).amax(), g1.amax());
}

/// `Σ mᵢ |g| (Σ|placement| + |comᵢ|)`: the size of the terms a gravity torque sums (so
/// cancellation does not make the round-trip tolerance too tight).
fn gravity_scale<const N: usize>(m: &Model<f64, N>) -> f64 {
    let reach: f64 = m.placements().iter().map(|p| p.translation.vector.norm()).sum::<f64>() + m.tool().translation.vector.norm();
    m.links().iter().map(|l| l.mass * m.gravity().norm() * (reach + l.com.norm())).sum()
}

// ---------------------------------------------------------------------------------------
// The structure-aware target.

/// An XML element of a URDF (text and comments dropped; URDF has none that matter).
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// Tag name.
    pub name: String,
    /// Attributes in document order.
    pub attrs: Vec<(String, String)>,
    /// Child elements.
    pub children: Vec<Element>,
}

/// Parses the seeds (well-formed; `None` otherwise).
pub fn parse(xml: &str) -> Option<Element> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut stack: Vec<Element> = Vec::new();
    let elem = |e: &quick_xml::events::BytesStart<'_>| Element {
        name: String::from_utf8_lossy(e.name().as_ref()).into_owned(),
        attrs: e
            .attributes()
            .filter_map(Result::ok)
            .map(|a| (String::from_utf8_lossy(a.key.as_ref()).into_owned(), String::from_utf8_lossy(&a.value).into_owned()))
            .collect(),
        children: Vec::new(),
    };
    loop {
        match reader.read_event().ok()? {
            Event::Start(e) => stack.push(elem(&e)),
            Event::Empty(e) => {
                let el = elem(&e);
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => return Some(el),
                }
            }
            Event::End(_) => {
                let el = stack.pop()?;
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => return Some(el),
                }
            }
            Event::Eof => return None,
            _ => {}
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('"', "&quot;")
}

/// Writes the element back as XML.
pub fn write(e: &Element, out: &mut String) {
    out.push('<');
    out.push_str(&e.name);
    for (k, v) in &e.attrs {
        out.push(' ');
        out.push_str(k);
        out.push_str("=\"");
        out.push_str(&escape(v));
        out.push('"');
    }
    if e.children.is_empty() {
        out.push_str("/>");
    } else {
        out.push('>');
        for c in &e.children {
            write(c, out);
        }
        out.push_str("</");
        out.push_str(&e.name);
        out.push('>');
    }
}

/// Attribute names the mutations set (URDF's, plus one it does not know).
const ATTRS: [&str; 16] = ["name", "type", "xyz", "rpy", "value", "link", "lower", "upper", "effort", "velocity", "ixx", "ixy", "izz", "iyy", "joint", "bogus"];
/// Elements the mutations insert.
const ELEMS: [&str; 14] = ["origin", "axis", "limit", "inertial", "mass", "inertia", "parent", "child", "link", "joint", "dynamics", "mimic", "visual", "robot"];
/// Joint types the mutations set (URDF's seven, and two it does not have).
const JOINT_TYPES: [&str; 9] = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical", "", "Revolute"];

/// A value for an attribute.
#[derive(Arbitrary, Clone, Debug)]
pub enum Value {
    /// One number.
    One(Num),
    /// Three numbers (xyz, rpy).
    Three(Num, Num, Num),
    /// A joint type from the list.
    JointType(u8),
    /// The name of the k-th link of the file (or of a new one).
    LinkName(u8),
    /// Any text.
    Text(String),
}

/// One edit of the document.
#[derive(Arbitrary, Clone, Debug)]
pub enum Mutation {
    /// Replace the `comp`-th number of attribute `attr` of element `elem` (pre-order index).
    SetNumber { elem: u16, attr: u8, comp: u8, value: Num },
    /// Set (add or replace) an attribute.
    SetAttr { elem: u16, attr: u8, value: Value },
    /// Remove an attribute.
    RemoveAttr { elem: u16, attr: u8 },
    /// Remove an element (not the root).
    Remove { elem: u16 },
    /// Duplicate an element next to itself.
    Duplicate { elem: u16 },
    /// Move a child of the root to another position (element order).
    Reorder { from: u16, to: u16 },
    /// Insert a new empty element as the last child of `elem`.
    Insert { elem: u16, kind: u8, value: Value },
    /// Set the type of the `joint`-th joint.
    JointType { joint: u8, kind: u8 },
    /// Set the axis of the `joint`-th joint (adds `<axis>` if absent).
    Axis { joint: u8, xyz: [Num; 3] },
    /// Point the parent (or child) of the `joint`-th joint at the `link`-th link.
    Relink { joint: u8, link: u8, child: bool },
    /// Wrap element `elem` in `depth` levels of `<visual>` (deep nesting).
    Nest { elem: u16, depth: u16 },
}

/// A structure-aware case: a seed, its edits, the links the chain is taken between and the
/// joint count asked for.
#[derive(Arbitrary, Clone, Debug)]
pub struct Case {
    /// Which seed ([`seeds`]).
    pub seed: u8,
    /// The edits, in order.
    pub mutations: Vec<Mutation>,
    /// Base link: the seed's (`None`) or the k-th link's name.
    pub base: Option<u8>,
    /// Tip link: the seed's (`None`) or the k-th link's name.
    pub tip: Option<u8>,
    /// Joint count: the seed's (`None`) or one of 1, 2, 3, 4, 6, 7, 8.
    pub n: Option<u8>,
}

fn count(e: &Element) -> usize {
    1 + e.children.iter().map(count).sum::<usize>()
}

/// The `k`-th element in pre-order.
fn nth(e: &mut Element, k: usize) -> Option<&mut Element> {
    if k == 0 {
        return Some(e);
    }
    let mut k = k - 1;
    for c in e.children.iter_mut() {
        let n = count(c);
        if k < n {
            return nth(c, k);
        }
        k -= n;
    }
    None
}

/// The parent of the `k`-th element (k ≥ 1) and the element's index among its children.
fn parent_of(e: &mut Element, k: usize) -> Option<(&mut Element, usize)> {
    let mut j = k.checked_sub(1)?;
    for i in 0..e.children.len() {
        let n = count(&e.children[i]);
        if j == 0 {
            return Some((e, i));
        }
        if j < n {
            return parent_of(&mut e.children[i], j);
        }
        j -= n;
    }
    None
}

fn set_attr(e: &mut Element, k: &str, v: String) {
    match e.attrs.iter_mut().find(|(a, _)| a == k) {
        Some(slot) => slot.1 = v,
        None => e.attrs.push((k.to_string(), v)),
    }
}

fn link_names(root: &Element) -> Vec<String> {
    root.children.iter().filter(|c| c.name == "link").filter_map(|c| c.attrs.iter().find(|(k, _)| k == "name").map(|(_, v)| v.clone())).collect()
}

fn value_text(v: &Value, links: &[String]) -> String {
    match v {
        Value::One(x) => x.get().to_string(),
        Value::Three(a, b, c) => format!("{} {} {}", a.get(), b.get(), c.get()),
        Value::JointType(k) => JOINT_TYPES[usize::from(*k) % JOINT_TYPES.len()].to_string(),
        Value::LinkName(k) => pick(links, *k).unwrap_or_else(|| format!("new{k}")),
        Value::Text(s) => s.clone(),
    }
}

fn pick(names: &[String], k: u8) -> Option<String> {
    if names.is_empty() { None } else { Some(names[usize::from(k) % names.len()].clone()) }
}

fn joints(root: &mut Element) -> Vec<&mut Element> {
    root.children.iter_mut().filter(|c| c.name == "joint").collect()
}

/// Applies one edit (edits that do not apply, e.g. to a missing joint, do nothing).
pub fn apply(root: &mut Element, m: &Mutation) {
    let links = link_names(root);
    let total = count(root);
    let at = |k: u16| usize::from(k) % total;
    match m {
        Mutation::SetNumber { elem, attr, comp, value } => {
            if let Some(e) = nth(root, at(*elem)) {
                if e.attrs.is_empty() {
                    return;
                }
                let i = usize::from(*attr) % e.attrs.len();
                let mut parts: Vec<String> = e.attrs[i].1.split_whitespace().map(str::to_string).collect();
                if parts.is_empty() {
                    parts.push(String::new());
                }
                let j = usize::from(*comp) % parts.len();
                parts[j] = value.get().to_string();
                e.attrs[i].1 = parts.join(" ");
            }
        }
        Mutation::SetAttr { elem, attr, value } => {
            let v = value_text(value, &links);
            if let Some(e) = nth(root, at(*elem)) {
                set_attr(e, ATTRS[usize::from(*attr) % ATTRS.len()], v);
            }
        }
        Mutation::RemoveAttr { elem, attr } => {
            if let Some(e) = nth(root, at(*elem)) {
                if !e.attrs.is_empty() {
                    let i = usize::from(*attr) % e.attrs.len();
                    e.attrs.remove(i);
                }
            }
        }
        Mutation::Remove { elem } => {
            if let Some((p, i)) = parent_of(root, at(*elem)) {
                p.children.remove(i);
            }
        }
        Mutation::Duplicate { elem } => {
            if let Some((p, i)) = parent_of(root, at(*elem)) {
                let c = p.children[i].clone();
                p.children.insert(i, c);
            }
        }
        Mutation::Reorder { from, to } => {
            let n = root.children.len();
            if n > 1 {
                let c = root.children.remove(usize::from(*from) % n);
                root.children.insert(usize::from(*to) % n, c);
            }
        }
        Mutation::Insert { elem, kind, value } => {
            let name = ELEMS[usize::from(*kind) % ELEMS.len()];
            let v = value_text(value, &links);
            let attr = match name {
                "origin" | "axis" => "xyz",
                "mass" => "value",
                "parent" | "child" => "link",
                "limit" => "effort",
                "inertia" => "ixx",
                "mimic" => "joint",
                _ => "name",
            };
            if let Some(e) = nth(root, at(*elem)) {
                e.children.push(Element { name: name.to_string(), attrs: vec![(attr.to_string(), v)], children: Vec::new() });
            }
        }
        Mutation::JointType { joint, kind } => {
            let mut js = joints(root);
            if !js.is_empty() {
                let n = js.len();
                set_attr(js[usize::from(*joint) % n], "type", JOINT_TYPES[usize::from(*kind) % JOINT_TYPES.len()].to_string());
            }
        }
        Mutation::Axis { joint, xyz } => {
            let mut js = joints(root);
            if !js.is_empty() {
                let n = js.len();
                let j = &mut js[usize::from(*joint) % n];
                let v = format!("{} {} {}", xyz[0].get(), xyz[1].get(), xyz[2].get());
                match j.children.iter_mut().find(|c| c.name == "axis") {
                    Some(a) => set_attr(a, "xyz", v),
                    None => j.children.push(Element { name: "axis".into(), attrs: vec![("xyz".into(), v)], children: Vec::new() }),
                }
            }
        }
        Mutation::Relink { joint, link, child } => {
            let name = pick(&links, *link).unwrap_or_else(|| "nowhere".into());
            let mut js = joints(root);
            if !js.is_empty() {
                let n = js.len();
                let tag = if *child { "child" } else { "parent" };
                if let Some(c) = js[usize::from(*joint) % n].children.iter_mut().find(|c| c.name == tag) {
                    set_attr(c, "link", name);
                }
            }
        }
        Mutation::Nest { elem, depth } => {
            if let Some((p, i)) = parent_of(root, at(*elem)) {
                let mut e = p.children[i].clone();
                for _ in 0..usize::from(*depth) % 400 {
                    e = Element { name: "visual".into(), attrs: Vec::new(), children: vec![e] };
                }
                p.children[i] = e;
            }
        }
    }
}

/// Runs a structure-aware case.
pub fn check_case(case: &Case, seeds: &[(String, &'static str, &'static str, usize)], parsed: &[Element]) {
    let k = usize::from(case.seed) % seeds.len();
    let (_, base0, tip0, n0) = &seeds[k];
    let mut root = parsed[k].clone();
    for m in case.mutations.iter().take(64) {
        apply(&mut root, m);
    }
    let links = link_names(&root);
    let base = case.base.and_then(|b| pick(&links, b)).unwrap_or_else(|| base0.to_string());
    let tip = case.tip.and_then(|t| pick(&links, t)).unwrap_or_else(|| tip0.to_string());
    let n = case.n.map_or(*n0, |n| [1, 2, 3, 4, 6, 7, 8][usize::from(n) % 7]);
    let mut xml = String::new();
    write(&root, &mut xml);
    check(&xml, &base, &tip, n);
}
