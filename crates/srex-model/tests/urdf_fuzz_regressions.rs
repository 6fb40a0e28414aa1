//! Inputs the URDF fuzz targets (`fuzz/`, `urdf_import` and `urdf_mutate`) found, replayed
//! through the same entry point, `Model::from_urdf_str`, with the same invariants: an error
//! names the URDF element; an imported model has finite dynamics and survives
//! export → import unchanged.

use nalgebra::SVector;
use srex_model::*;

/// The 2-DOF arm the fuzz seeds start from, with `j1`'s axis and `j2`'s origin replaced.
fn arm(axis1: &str, rpy2: &str) -> String {
    let inertial = r#"<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    format!(
        r#"<robot name="t"><link name="base"/><link name="l1">{inertial}</link><link name="l2">{inertial}</link><joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="{axis1}"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint><joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="{rpy2}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint></robot>"#
    )
}

fn load2(xml: &str) -> Model<f64, 2> {
    match Model::<f64, 2>::from_urdf_str(xml, "base", "l2") {
        Ok(m) => m,
        Err(e) => panic!("should load: {e}"),
    }
}

/// `urdf_mutate` crash 8e226011: an axis whose components are finite but whose length
/// overflows (`-f64::MAX 0 0`) passed the importer's check and was refused by the model as
/// `UrdfError::Model(NonFinite { joint: Some(0), what: "axis" })`, which names no URDF joint.
#[test]
fn an_axis_of_infinite_length_is_refused_naming_the_joint() {
    for axis in ["-1.7976931348623157e308 0 0", "1e200 1e200 0", "1e155 1e155 1e155"] {
        match Model::<f64, 2>::from_urdf_str(&arm(axis, "0 0 0"), "base", "l2") {
            Err(UrdfError::BadJoint { joint, reason }) => {
                assert_eq!(joint, "j1", "{axis}");
                assert!(reason.contains("axis"), "{reason}");
            }
            other => panic!("axis {axis}: {other:?}"),
        }
    }
    // A long but representable axis is only a direction: it loads as the unit axis.
    let m = load2(&arm("1e150 0 0", "0 0 0"));
    assert_eq!(m.axes()[0].into_inner(), nalgebra::Vector3::x());
}

/// `urdf_mutate` crash 24ef8482: a joint origin near pitch = π/2 (`rpy="1.5 1.5707963267948966 0"`,
/// where the rotation matrix's `R₂₀` rounds to just above −1) was exported with nalgebra's
/// `asin`-based Euler angles, off by ~1e-8 rad: the re-imported model's gravity torque
/// differed by 7.8e-8 N·m (relative 2.7e-8).
/// The edited file of crash 24ef8482 itself (the branched seed: a continuous joint, a
/// prismatic joint with `rpy="1.5 1.5707963267948966 0"`, a massless `l2`, a locked finger,
/// a fixed tool).
const CRASH_24EF8482: &str = r#"<robot name="0"><link name="base"/><link name="l1"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link><link name="l2"/><link name="finger"><inertial><mass value="0.5"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link><link name="tcp"/><joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/></joint><joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="1.5 1.5707963267948966 0"/><axis xyz="0.6 0.8 0"/><limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint><joint name="f" type="prismatic"><parent link="l2"/><child link="finger"/><origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint><joint name="t" type="fixed"><parent link="l2"/><child link="tcp"/><origin xyz="0 0 0.3"/></joint></robot>"#;

#[test]
fn the_crash_file_round_trips() {
    let m = match Model::<f64, 2>::from_urdf_str(CRASH_24EF8482, "base", "tcp") {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let back = match Model::<f64, 2>::from_urdf_str(&m.to_urdf_string("fuzz"), "base_link", "tool") {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    };
    let (mut w1, mut w2) = (Workspace::new(), Workspace::new());
    let q = back.default_configuration();
    let (g1, g2) = (gravity(&m, &mut w1, &q), gravity(&back, &mut w2, &q));
    assert!((g1 - g2).amax() < 1e-13, "gravity {g1:?} vs {g2:?} (was off by 7.8e-8)");
    assert!((crba(&m, &mut w1, &q) - crba(&back, &mut w2, &q)).amax() < 1e-14);
    forward_kinematics(&m, &mut w1, &q);
    forward_kinematics(&back, &mut w2, &q);
    let e = (w1.tool_pose().to_homogeneous() - w2.tool_pose().to_homogeneous()).amax();
    assert!(e < 1e-14, "tool pose differs by {e}");
}

#[test]
fn export_near_gimbal_lock_round_trips_to_rounding() {
    for rpy in ["1.5 1.5707963267948966 0", "0.3 -1.5707963267948966 2", "-2 1.5707963 0.7", "1 1.5707963267948966 1", "0 1.5707963267948966 0", "0.2 1.4 -0.1"] {
        let m = load2(&arm("0 1 0", rpy));
        let back = match Model::<f64, 2>::from_urdf_str(&m.to_urdf_string("t"), "base_link", "tool") {
            Ok(b) => b,
            Err(e) => panic!("{rpy}: {e}"),
        };
        // The placement's rotation itself comes back to rounding.
        let angle = m.placements()[1].rotation.angle_to(&back.placements()[1].rotation);
        assert!(angle < 1e-14, "rpy {rpy}: the exported frame is off by {angle} rad");
        let (mut w1, mut w2) = (Workspace::new(), Workspace::new());
        for q in [SVector::<f64, 2>::new(0.0, 0.0), SVector::<f64, 2>::new(0.7, -0.4)] {
            let (g1, g2) = (gravity(&m, &mut w1, &q), gravity(&back, &mut w2, &q));
            assert!((g1 - g2).amax() < 1e-13, "rpy {rpy}: gravity {g1:?} vs {g2:?}");
            let e = (crba(&m, &mut w1, &q) - crba(&back, &mut w2, &q)).amax();
            assert!(e < 1e-14, "rpy {rpy}: mass matrix differs by {e}");
        }
    }
}
