//! URDF export → import round trip and every import error case.

use nalgebra::{SVector, Vector3};
use srex_model::*;

type V7 = SVector<f64, 7>;

fn srex_a() -> Model<f64, 7> {
    srex(&SrexParams { subject: Some(Subject::A), ..SrexParams::default() })
}

#[test]
fn export_import_round_trip_reproduces_the_dynamics() {
    for m in [srex_a(), srex(&SrexParams::default())] {
        let xml = m.to_urdf_string("srex");
        let back = Model::<f64, 7>::from_urdf_str(&xml, "base_link", "tool").unwrap().with_armature(*m.armature());
        let mut ws = Workspace::new();
        let mut ws2 = Workspace::new();
        for k in 0..20 {
            let q = V7::from_fn(|i, _| ((i * 7 + k * 3) as f64 * 0.37).sin() * 2.0);
            let qd = V7::from_fn(|i, _| ((i + k) as f64 * 0.91).cos());
            let qdd = V7::from_fn(|i, _| ((i * 2 + k) as f64 * 0.53).sin() * 3.0);
            let t1 = rnea(&m, &mut ws, &q, &qd, &qdd);
            let t2 = rnea(&back, &mut ws2, &q, &qd, &qdd);
            assert!((t1 - t2).amax() < 1e-12 * t1.amax().max(1.0), "rnea differs by {}", (t1 - t2).amax());
            let e = (crba(&m, &mut ws, &q) - crba(&back, &mut ws2, &q)).amax();
            assert!(e < 1e-12, "crba differs by {e}");
            let j1 = *tool_jacobian(&m, &mut ws, &q);
            let j2 = *tool_jacobian(&back, &mut ws2, &q);
            assert!((j1 - j2).amax() < 1e-12);
            let e = (ws.tool_pose().to_homogeneous() - ws2.tool_pose().to_homogeneous()).amax();
            assert!(e < 1e-12, "tool pose differs by {e}");
        }
        for i in 0..7 {
            let (a, b) = (&m.limits()[i], &back.limits()[i]);
            assert_eq!((a.q_min, a.q_max, a.qd_max, a.tau_max), (b.q_min, b.q_max, b.qd_max, b.tau_max));
            assert!((m.links()[i].mass - back.links()[i].mass).abs() < 1e-15);
        }
    }
}

fn link(name: &str, body: &str) -> String {
    format!("<link name=\"{name}\">{body}</link>")
}
const INERTIAL: &str = "<inertial><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>";
fn rev(name: &str, p: &str, c: &str) -> String {
    format!("<joint name=\"{name}\" type=\"revolute\"><parent link=\"{p}\"/><child link=\"{c}\"/><origin xyz=\"0 0 0.2\" rpy=\"0 0 0\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/></joint>")
}
/// A 2-DOF arm `base → l1 → l2` plus `extra` elements.
fn arm(extra: &str) -> String {
    format!(
        "<robot name=\"t\">{}{}{}{}{}{extra}</robot>",
        link("base", ""),
        link("l1", INERTIAL),
        link("l2", INERTIAL),
        rev("j1", "base", "l1"),
        rev("j2", "l1", "l2")
    )
}

#[test]
fn small_arm_loads_and_a_branch_is_locked_and_merged() {
    let m = Model::<f64, 2>::from_urdf_str(&arm(""), "base", "l2").unwrap();
    assert_eq!(m.links()[1].mass, 1.0);
    // A finger on l2 (prismatic, off the chain): locked, its 0.5 kg merged into l2.
    let finger = format!(
        "{}<joint name=\"f\" type=\"prismatic\"><parent link=\"l2\"/><child link=\"finger\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"1 0 0\"/><limit lower=\"0\" upper=\"0.04\" effort=\"1\" velocity=\"1\"/></joint>",
        link("finger", "<inertial><mass value=\"0.5\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial>")
    );
    let m = Model::<f64, 2>::from_urdf_str(&arm(&finger), "base", "l2").unwrap();
    assert!((m.links()[1].mass - 1.5).abs() < 1e-15);
    let want = (Vector3::new(0.0, 0.0, 0.1) * 1.0 + Vector3::new(0.1, 0.0, 0.0) * 0.5) / 1.5;
    assert!((m.links()[1].com - want).norm() < 1e-15);
    // A fixed tip beyond l2 becomes the tool.
    let tip = format!(
        "{}<joint name=\"t\" type=\"fixed\"><parent link=\"l2\"/><child link=\"tcp\"/><origin xyz=\"0 0 0.3\"/></joint>",
        link("tcp", "<inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>")
    );
    let m = Model::<f64, 2>::from_urdf_str(&arm(&tip), "base", "tcp").unwrap();
    assert!((m.tool().translation.vector - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-15);
}

fn err2(xml: &str, base: &str, tip: &str) -> UrdfError {
    Model::<f64, 2>::from_urdf_str(xml, base, tip).unwrap_err()
}

#[test]
fn every_bad_urdf_gives_its_error() {
    // Missing file.
    let e = Model::<f64, 2>::from_urdf_file("/nonexistent/definitely/missing.urdf", "base", "l2").unwrap_err();
    assert!(matches!(e, UrdfError::Io { .. }), "{e}");
    assert!(e.to_string().contains("missing.urdf"));
    // Malformed XML.
    let e = err2("<robot name=\"t\"><link name=\"a\"></robot>", "a", "a");
    assert!(matches!(e, UrdfError::Parse(_)), "{e:?}");
    let e = err2("not xml at all <<<", "a", "a");
    assert!(matches!(e, UrdfError::Parse(_)), "{e:?}");
    // Unknown links.
    assert_eq!(err2(&arm(""), "base", "nope"), UrdfError::UnknownLink("nope".into()));
    // Not connected: l3 hangs off nothing reachable from base... (separate root).
    let x = arm(&link("island", INERTIAL));
    assert!(matches!(err2(&x, "base", "island"), UrdfError::NotConnected { .. }));
    // Tip above base.
    assert!(matches!(err2(&arm(""), "l2", "base"), UrdfError::NotConnected { .. }));
    // Not a tree: l2 with two parents.
    let x = arm(&rev("j3", "base", "l2"));
    assert_eq!(err2(&x, "base", "l2"), UrdfError::NotATree { link: "l2".into() });
    // Unsupported joint type on the chain.
    let x = arm("").replace("name=\"j2\" type=\"revolute\"", "name=\"j2\" type=\"planar\"");
    assert_eq!(err2(&x, "base", "l2"), UrdfError::UnsupportedJoint { joint: "j2".into(), kind: "planar".into() });
    let x = arm("").replace("name=\"j2\" type=\"revolute\"", "name=\"j2\" type=\"floating\"");
    assert!(matches!(err2(&x, "base", "l2"), UrdfError::UnsupportedJoint { .. }));
    // Revolute without <limit>.
    let x = arm("").replacen("<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>", "", 1);
    assert_eq!(err2(&x, "base", "l2"), UrdfError::MissingLimit { joint: "j1".into() });
    // A massless tip (no <inertial>) makes the joint-space inertia singular: named joint.
    let x = arm("").replace(&link("l2", INERTIAL), &link("l2", ""));
    assert_eq!(err2(&x, "base", "l2"), UrdfError::SingularInertia { joint: "j2".into() });
    // Negative and non-finite mass.
    let x = arm("").replacen("<mass value=\"1\"/>", "<mass value=\"-2\"/>", 1);
    assert!(matches!(err2(&x, "base", "l2"), UrdfError::BadMass { ref link, .. } if link == "l1"));
    let x = arm("").replacen("<mass value=\"1\"/>", "<mass value=\"NaN\"/>", 1);
    assert!(matches!(err2(&x, "base", "l2"), UrdfError::BadMass { .. }), "{:?}", err2(&x, "base", "l2"));
    let x = arm("").replacen("<mass value=\"1\"/>", "<mass value=\"inf\"/>", 1);
    assert!(matches!(err2(&x, "base", "l2"), UrdfError::BadMass { .. }));
    // Non-positive-semidefinite inertia.
    let x = arm("").replacen("ixx=\"0.01\"", "ixx=\"-0.01\"", 1);
    assert_eq!(err2(&x, "base", "l2"), UrdfError::BadInertia { link: "l1".into() });
    let x = arm("").replacen("ixy=\"0\"", "ixy=\"0.5\"", 1);
    assert_eq!(err2(&x, "base", "l2"), UrdfError::BadInertia { link: "l1".into() });
    // Wrong number of revolute joints.
    let e = Model::<f64, 3>::from_urdf_str(&arm(""), "base", "l2").unwrap_err();
    assert_eq!(e, UrdfError::WrongDof { expected: 3, found: 2 });
    // Messages name the element.
    assert!(UrdfError::MissingLimit { joint: "j1".into() }.to_string().contains("j1"));
}

// ---- Issue 11: files that used to load wrongly, or crash, or be refused. ----

fn load2(xml: &str) -> Model<f64, 2> {
    match Model::<f64, 2>::from_urdf_str(xml, "base", "l2") {
        Ok(m) => m,
        Err(e) => panic!("should load: {e}"),
    }
}

#[test]
fn duplicate_joint_names_are_refused() {
    // The duplicate used to shadow the chain joint's missing <limit> and drop a subtree's mass.
    let x = arm(&format!("{}{}", link("l3", INERTIAL), rev("j2", "l1", "l3")));
    assert_eq!(err2(&x, "base", "l2"), UrdfError::DuplicateJoint { joint: "j2".into() });
}

#[test]
fn duplicate_link_names_are_refused() {
    // Used to merge the two inertias (5.9 kg became 55.9 kg).
    let heavy = INERTIAL.replace("<mass value=\"1\"/>", "<mass value=\"50\"/>");
    let x = arm(&link("l2", &heavy));
    assert_eq!(err2(&x, "base", "l2"), UrdfError::DuplicateLink { link: "l2".into() });
}

#[test]
fn inertia_violating_the_triangle_inequality_is_refused() {
    // Positive definite, but izz > ixx + iyy: no rigid body has it.
    let x = arm("").replacen("izz=\"0.01\"", "izz=\"0.05\"", 1);
    assert_eq!(err2(&x, "base", "l2"), UrdfError::BadInertia { link: "l1".into() });
    assert!(err2(&x, "base", "l2").to_string().contains("triangle"));
}

#[test]
fn limit_without_effort_on_a_chain_joint_is_refused() {
    let x = arm("").replacen(" effort=\"10\"", "", 1);
    assert_eq!(err2(&x, "base", "l2"), UrdfError::MissingAttribute { joint: "j1".into(), element: "limit", attribute: "effort" });
}

#[test]
fn non_finite_and_absurd_origins_are_refused() {
    for bad in ["1e308", "1e7", "nan", "inf"] {
        let x = arm("").replacen("<origin xyz=\"0 0 0.2\"", &format!("<origin xyz=\"0 {bad} 0.2\""), 1);
        match Model::<f64, 2>::from_urdf_str(&x, "base", "l2") {
            Err(UrdfError::BadJoint { joint, .. }) => assert_eq!(joint, "j1"),
            Err(UrdfError::Parse(_)) if bad != "1e308" && bad != "1e7" => {}
            other => panic!("{bad}: {other:?}"),
        }
    }
    // An absurd inertial origin too.
    let x = arm("").replacen("<origin xyz=\"0 0 0.1\"", "<origin xyz=\"0 0 1e300\"", 1);
    assert_eq!(err2(&x, "base", "l2"), UrdfError::BadInertia { link: "l1".into() });
}

#[test]
fn a_cycle_disconnected_from_the_base_is_refused() {
    let x = arm(&format!("{}{}{}{}", link("a", INERTIAL), link("b", INERTIAL), rev("ja", "a", "b"), rev("jb", "b", "a")));
    assert!(matches!(err2(&x, "base", "l2"), UrdfError::Cycle { ref link } if link == "a" || link == "b"), "{:?}", err2(&x, "base", "l2"));
}

#[test]
fn deeply_nested_file_is_refused_without_crashing() {
    // ~20 000 levels used to overflow urdf-rs's recursive parser and kill the process.
    let depth = 20_000;
    let x = format!("<robot name=\"t\"><link name=\"base\">{}{}</link></robot>", "<visual>".repeat(depth), "</visual>".repeat(depth));
    assert!(matches!(err2(&x, "base", "base"), UrdfError::TooDeep { .. }));
    let big = " ".repeat(srex_model::urdf::MAX_URDF_BYTES + 1);
    assert!(matches!(err2(&big, "base", "base"), UrdfError::TooLarge { .. }));
}

#[test]
fn frame_link_without_inertial_and_point_masses_load() {
    // A massless frame link behind a fixed joint (as xArm7's end effector) and a point-mass
    // gripper hanging off the chain.
    let pm = "<inertial><origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/><mass value=\"0.5\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>";
    let x = arm(&format!(
        "{}{}<joint name=\"ee\" type=\"fixed\"><parent link=\"l2\"/><child link=\"ee_link\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/></joint><joint name=\"g\" type=\"fixed\"><parent link=\"l2\"/><child link=\"grip\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/></joint>",
        link("ee_link", ""),
        link("grip", pm)
    ));
    let m = match Model::<f64, 2>::from_urdf_str(&x, "base", "ee_link") {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    assert!((m.links()[1].mass - 1.5).abs() < 1e-15);
    // A point-mass link on the chain.
    let y = arm("").replace(&link("l2", INERTIAL), &link("l2", pm));
    let m2 = load2(&y);
    let mut ws = Workspace::new();
    let q = SVector::<f64, 2>::new(0.3, -0.7);
    let a = aba(&m2, &mut ws, &q, &SVector::<f64, 2>::zeros(), &SVector::<f64, 2>::new(1.0, 0.5));
    assert!(a.iter().all(|x| x.is_finite()));
}

#[test]
fn aba_never_returns_nan_for_a_massless_tip() {
    // Used to return all NaN (while forward_dynamics_crba gave None).
    let m = srex_a().with_armature(SVector::zeros()).map_inertials(|i, b| if i == 6 { Inertial::zero() } else { *b });
    let mut ws = Workspace::new();
    let a = aba(&m, &mut ws, &srex_home(), &V7::from_element(0.3), &V7::from_element(1.0));
    assert!(a.iter().all(|x| x.is_finite()), "{a}");
    assert_eq!(m.validate(), Err(ModelError::SingularInertia { joint: 6 }));
}

#[test]
fn prismatic_joints_load_and_round_trip() {
    let x = arm("").replace("name=\"j2\" type=\"revolute\"", "name=\"j2\" type=\"prismatic\"");
    let m = load2(&x);
    assert_eq!(m.kinds(), &[JointKind::Revolute, JointKind::Prismatic]);
    let back = match Model::<f64, 2>::from_urdf_str(&m.to_urdf_string("p"), "base_link", "tool") {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(back.kinds(), m.kinds());
    let mut w1 = Workspace::new();
    let mut w2 = Workspace::new();
    let (q, qd, qdd) = (SVector::<f64, 2>::new(0.4, 0.15), SVector::<f64, 2>::new(-0.3, 0.2), SVector::<f64, 2>::new(1.0, -2.0));
    let e = (rnea(&m, &mut w1, &q, &qd, &qdd) - rnea(&back, &mut w2, &q, &qd, &qdd)).amax();
    assert!(e < 1e-12, "{e}");
}

#[test]
fn names_come_from_the_urdf() {
    let m = load2(&arm(""));
    assert_eq!(m.joint_name(0), Some("j1"));
    assert_eq!(m.joint_name(1), Some("j2"));
    assert_eq!(m.link_name(1), Some("l2"));
    assert_eq!(m.joint_name(2), None);
    assert_eq!(m.joint_index("j2"), Some(1));
    let s = srex_a();
    assert_eq!(s.joint_names().map(|n| n.to_string()), core::array::from_fn(|i| format!("joint{}", i + 1)));
    assert_eq!(s.link_name(6), Some("link7"));
}

// ---- Issue 13: the deployment configuration comes from the URDF's efforts. ----

#[test]
fn deployment_config_takes_the_urdf_efforts_and_velocities() {
    let m = load2(&arm("").replacen("effort=\"10\" velocity=\"2\"", "effort=\"7.5\" velocity=\"1.2\"", 1));
    let c = srex_model::deployment_config(&m, 1e-3).unwrap();
    assert_eq!(c.limits.tau_max.as_slice(), &[7.5, 10.0]);
    assert_eq!(c.limits.qd_max.as_slice(), &[1.2 * srex_model::VELOCITY_SANITY_FACTOR, 2.0 * srex_model::VELOCITY_SANITY_FACTOR]);
    assert_eq!((c.supervision.period_s, c.limits.tau_rate_max[0]), (1e-3, 1000.0));
    assert!(c.validate_deployment().is_ok());
    // A joint without a torque limit cannot be deployed: the error names it.
    let mut lim = *m.limits();
    lim[1] = srex_model::JointLimits::unlimited();
    let e = srex_model::deployment_config(&m.with_limits(lim), 1e-3).unwrap_err();
    assert_eq!((e.parameter, e.joint), ("tau_max", Some(1)));
    let e = srex_model::deployment_config(&m, 0.0).unwrap_err();
    assert_eq!(e.parameter, "supervision.period_s");
}

fn frame(name: &str, parent: &str, offset: nalgebra::Isometry3<f64>) -> ExtraFrame {
    ExtraFrame { name: name.into(), parent_link: parent.into(), offset }
}

fn offset(x: f64, y: f64, z: f64, r: f64, p: f64, yaw: f64) -> nalgebra::Isometry3<f64> {
    nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(x, y, z), nalgebra::UnitQuaternion::from_euler_angles(r, p, yaw))
}

#[test]
fn the_exported_names_are_the_urdf_links_and_joints() {
    let xml = srex_a().to_urdf_string("srex");
    let robot = urdf_rs::read_from_string(&xml).unwrap();
    let links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let want: Vec<String> = (0..=7).map(link_name).chain([TOOL_LINK.to_string()]).collect();
    assert_eq!(links, want.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert_eq!(link_name(0), BASE_LINK);
    for (i, j) in robot.joints.iter().enumerate().take(7) {
        assert_eq!((j.name.clone(), j.parent.link.clone(), j.child.link.clone()), (joint_name(i + 1), link_name(i), link_name(i + 1)));
    }
    assert_eq!((robot.joints[7].name.as_str(), robot.joints[7].parent.link.as_str(), robot.joints[7].child.link.as_str()), (TOOL_JOINT, "link7", TOOL_LINK));
}

#[test]
fn extra_frames_round_trip_as_their_parent_pose_times_their_offset() {
    let m = srex_a();
    assert_eq!(m.to_urdf_string_with_frames("srex", &[]).unwrap(), m.to_urdf_string("srex"), "no frames: the plain export, byte for byte");
    let frames = [
        frame("on_base", BASE_LINK, offset(0.1, -0.2, 0.3, 0.3, -0.4, 2.0)),
        frame("on_link3", &link_name(3), offset(0.0, 0.0, -0.25, 0.0, 0.0, 0.0)),
        frame("on_link7", &link_name(7), offset(0.05, 0.01, -0.02, 1.5, 1.5707, -0.7)),
        frame("on_tool", TOOL_LINK, offset(0.02, 0.0, 0.0, -2.0, 0.5, 0.1)),
        frame("on_frame", "on_link7", offset(0.0, 0.3, 0.0, 0.0, 1.0, 0.0)),
    ];
    let xml = m.to_urdf_string_with_frames("srex", &frames).unwrap();
    // The model's own part is unchanged: the chain to `tool` loads with the same kinematics.
    let back = Model::<f64, 7>::from_urdf_str(&xml, BASE_LINK, TOOL_LINK).unwrap();
    let robot = urdf_rs::read_from_string(&xml).unwrap();
    assert_eq!(robot.links.len(), 9 + frames.len());
    for f in &frames {
        let j = robot.joints.iter().find(|j| j.name == frame_joint_name(&f.name)).unwrap();
        assert_eq!((j.parent.link.as_str(), j.child.link.as_str(), kind(&j.joint_type)), (f.parent_link.as_str(), f.name.as_str(), "fixed"));
    }
    let mut ws = Workspace::new();
    let mut ws2 = Workspace::new();
    let mut worst = 0.0f64;
    for k in 0..10 {
        let q = V7::from_fn(|i, _| ((i * 5 + k * 3) as f64 * 0.41).sin() * 1.5);
        forward_kinematics(&m, &mut ws, &q);
        forward_kinematics(&back, &mut ws2, &q);
        assert!((ws.tool_pose().to_homogeneous() - ws2.tool_pose().to_homogeneous()).amax() < 1e-12);
        let parent_pose = |p: &str| match p {
            BASE_LINK => nalgebra::Isometry3::identity(),
            TOOL_LINK => *ws.tool_pose(),
            "on_link7" => ws.link_pose(6) * frames[2].offset,
            l => *ws.link_pose(l.trim_start_matches("link").parse::<usize>().unwrap() - 1),
        };
        for f in &frames {
            let want = parent_pose(&f.parent_link) * f.offset;
            // The frame as the tip of its own chain: the importer's tool pose is its FK pose.
            let got = match f.name.as_str() {
                "on_base" => {
                    let r = robot.joints.iter().find(|j| j.name == "on_base_joint").unwrap();
                    let o = &r.origin;
                    nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]), nalgebra::UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]))
                }
                "on_link3" => {
                    let m3 = Model::<f64, 3>::from_urdf_str(&xml, BASE_LINK, &f.name).unwrap();
                    let mut w3 = Workspace::new();
                    forward_kinematics(&m3, &mut w3, &SVector::from_fn(|i, _| q[i]));
                    *w3.tool_pose()
                }
                _ => {
                    let m7 = Model::<f64, 7>::from_urdf_str(&xml, BASE_LINK, &f.name).unwrap();
                    let mut w7 = Workspace::new();
                    forward_kinematics(&m7, &mut w7, &q);
                    *w7.tool_pose()
                }
            };
            let e = (got.to_homogeneous() - want.to_homogeneous()).amax();
            worst = worst.max(e);
            assert!(e < 1e-12, "{}: FK off by {e:e}", f.name);
        }
    }
    println!("extra frames: worst FK difference {worst:e}");
}

fn kind(k: &urdf_rs::JointType) -> &'static str {
    match k {
        urdf_rs::JointType::Fixed => "fixed",
        _ => "moving",
    }
}

#[test]
fn bad_extra_frames_are_refused_by_name() {
    let m = srex_a();
    let ok = offset(0.0, 0.0, 0.1, 0.0, 0.0, 0.0);
    let cases: Vec<(Vec<ExtraFrame>, FrameError)> = vec![
        (vec![frame("", "link1", ok)], FrameError::BadName { frame: "".into() }),
        (vec![frame("a b", "link1", ok)], FrameError::BadName { frame: "a b".into() }),
        (vec![frame("link3", "link1", ok)], FrameError::Duplicate { frame: "link3".into() }),
        (vec![frame("tool", "link1", ok)], FrameError::Duplicate { frame: "tool".into() }),
        (vec![frame("joint2", "link1", ok)], FrameError::Duplicate { frame: "joint2".into() }),
        (vec![frame("tool", "link1", ok)], FrameError::Duplicate { frame: "tool".into() }),
        (vec![frame("x", "link1", ok), frame("x", "link2", ok)], FrameError::Duplicate { frame: "x".into() }),
        // `x_joint` would be the joint of `x` below.
        (vec![frame("x_joint", "link1", ok), frame("x", "link2", ok)], FrameError::Duplicate { frame: "x".into() }),
        (vec![frame("x", "link8", ok)], FrameError::UnknownParent { frame: "x".into(), parent: "link8".into() }),
        (vec![frame("x", "y", ok), frame("y", "link1", ok)], FrameError::UnknownParent { frame: "x".into(), parent: "y".into() }),
        (vec![frame("x", "link1", offset(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0))], FrameError::BadOffset { frame: "x".into() }),
        (vec![frame("x", "link1", offset(2e6, 0.0, 0.0, 0.0, 0.0, 0.0))], FrameError::BadOffset { frame: "x".into() }),
    ];
    for (frames, want) in cases {
        let got = m.to_urdf_string_with_frames("srex", &frames).unwrap_err();
        assert_eq!(got, want);
        let msg = got.to_string();
        let named = match &want {
            FrameError::BadName { frame } | FrameError::Duplicate { frame } | FrameError::UnknownParent { frame, .. } | FrameError::BadOffset { frame } => frame,
        };
        assert!(msg.contains(&format!("{named:?}")), "{msg} names {named:?}");
    }
}
