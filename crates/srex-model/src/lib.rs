//! # srex-model
//!
//! Kinematics and dynamics of the SREx 7-DOF upper-limb exoskeleton — and of any serial chain
//! of `N` revolute or prismatic joints, with any unit axes — built from **modified DH** rows or a **URDF**, following
//! Pinocchio's model/workspace split: an immutable [`Model`], a preallocated [`Workspace`],
//! and algorithms as free functions over them. `#![no_std]`, generic over `f32`/`f64`,
//! statically sized, allocation-free in every algorithm. URDF import/export needs the default
//! `std` feature.
//!
//! | algorithm | function | result |
//! |---|---|---|
//! | forward kinematics | [`forward_kinematics`] | link and tool poses in the base frame |
//! | tool Jacobian (`LOCAL_WORLD_ALIGNED`, linear rows first) | [`tool_jacobian`] | `6 × N` |
//! | `J̇q̇` | [`tool_jacobian_dot_qd`] | 6-vector |
//! | inverse dynamics (RNEA) | [`rnea`], [`gravity`], [`nonlinear_effects`] | N·m |
//! | mass matrix (CRBA) | [`crba`] | kg·m² |
//! | forward dynamics | [`aba`], [`forward_dynamics_crba`] | rad/s² |
//! | redundancy resolution, eq. (36) | [`resolve_position_rate`], [`resolve_pose_rate`] | rad/s |
//! | model-free nominal inertia `M̄` (TDE) | [`model_free_m_bar`], [`recommended_m_bar`], [`recommended_m_bar_delayed`] (actuation delay) | kg·m² |
//!
//! Units above are for revolute joints; a prismatic joint's coordinate is in m, its force in
//! N, its mass-matrix entries in kg (kg·m for mixed entries).
//!
//! The armature (reflected rotor inertia) is part of the dynamics everywhere, as Pinocchio's
//! `model.armature`: `M(q) = M_rigid(q) + diag(armature)`.
//!
//! ```
//! use srex_model::{srex, srex_home, SrexParams, Subject, Workspace, rnea, aba, crba};
//! use nalgebra::SVector;
//!
//! let model = srex(&SrexParams { subject: Some(Subject::A), ..SrexParams::default() });
//! let mut ws = Workspace::new();
//! let q = srex_home();
//! let qd = SVector::<f64, 7>::zeros();
//! let qdd = SVector::<f64, 7>::from_element(0.5);
//! let tau = rnea(&model, &mut ws, &q, &qd, &qdd);
//! let back = aba(&model, &mut ws, &q, &qd, &tau);
//! assert!((back - qdd).amax() < 1e-9);
//! let m = crba(&model, &mut ws, &q);
//! assert!(m.cholesky().is_some());
//! ```
//!
//! Validated against Pinocchio (`tests/pinocchio/test_vs_pinocchio.py` at the workspace root)
//! on the exported SREx URDF, on seeded random chains of 1–16 joints (near-axis axes,
//! prismatic joints, fixed joints, locked branches, massless links, point masses) and on
//! every serial arm of `example-robot-data`, from the base to each tool frame.
#![no_std]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![deny(missing_docs)]

#[cfg(feature = "std")]
extern crate std;

mod aba;
mod crba;
mod deployment;
mod kinematics;
mod m_bar;
mod model;
mod nominal;
mod redundancy;
mod rnea;
mod srex;
#[cfg(feature = "std")]
pub mod urdf;
mod workspace;

pub use aba::aba;
pub use crba::{crba, forward_dynamics_crba};
pub use deployment::{VELOCITY_SANITY_FACTOR, deployment_config};
pub use kinematics::{forward_kinematics, tool_jacobian, tool_jacobian_dot_qd};
pub use m_bar::{RecommendedMBar, RecommendedMBarDelayed, model_free_m_bar, recommended_m_bar, recommended_m_bar_delayed, sampled_tde_condition};
pub use model::{DhRow, Inertial, JointKind, JointLimits, Model, ModelError, NAME_CAPACITY, Name, default_gravity};
pub use nominal::RneaNominal;
pub use redundancy::{Damping, Resolved, resolve_pose_rate, resolve_position_rate};
pub use rnea::{gravity, nonlinear_effects, rnea};
pub use srex::{AXIAL_GYRATION_FRACTION, Segment, SegmentParams, SrexParams, Subject, srex, srex_home};
#[cfg(feature = "std")]
pub use urdf::{BASE_LINK, ExtraFrame, FrameError, TOOL_JOINT, TOOL_LINK, UrdfError, frame_joint_name, joint_name, link_name};
pub use workspace::Workspace;

/// The README's example, compiled and run as a doctest so it cannot drift.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctest;
