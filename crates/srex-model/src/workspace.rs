//! Preallocated buffers for every algorithm (Pinocchio's `Data`).

use nalgebra::{Isometry3, Matrix3, RealField, SMatrix, Vector3};

/// Every buffer the algorithms need, allocated once (on the stack or inside the owner).
///
/// Build it with [`Workspace::new`] (or `Default`) for a model with the same `N`, then pass it
/// `&mut` to the algorithms. Results of [`crate::forward_kinematics`] are read back with
/// [`Workspace::link_pose`] and [`Workspace::tool_pose`]; the Jacobian with
/// [`Workspace::tool_jacobian`]. Nothing in it is meaningful before the first call, and each
/// algorithm overwrites what it uses.
#[derive(Clone, Debug)]
pub struct Workspace<T: RealField + Copy, const N: usize> {
    /// `ⁱ⁻¹Rᵢ(qᵢ)`, internal frames.
    pub(crate) r: [Matrix3<T>; N],
    /// Child internal origin in the parent internal frame at `qᵢ`, m.
    pub(crate) p: [Vector3<T>; N],
    /// Spatial velocity (angular, linear at the origin), internal frames.
    pub(crate) w: [Vector3<T>; N],
    pub(crate) v: [Vector3<T>; N],
    // Spatial force (moment about the origin, force): RNEA per link, CRBA per column.
    pub(crate) fn_: [Vector3<T>; N],
    pub(crate) ff: [Vector3<T>; N],
    // ABA articulated inertia blocks [[A, B], [Bᵀ, D]], bias terms.
    pub(crate) ia_a: [Matrix3<T>; N],
    pub(crate) ia_b: [Matrix3<T>; N],
    pub(crate) ia_d: [Matrix3<T>; N],
    pub(crate) ua: [Vector3<T>; N],
    pub(crate) ul: [Vector3<T>; N],
    pub(crate) dinv: [T; N],
    pub(crate) pivot: [T; N],
    pub(crate) u: [T; N],
    pub(crate) cw: [Vector3<T>; N],
    pub(crate) cl: [Vector3<T>; N],
    // Forward kinematics.
    pub(crate) o_int: [Isometry3<T>; N],
    pub(crate) o_user: [Isometry3<T>; N],
    pub(crate) tool: Isometry3<T>,
    pub(crate) jac: SMatrix<T, 6, N>,
}

impl<T: RealField + Copy, const N: usize> Workspace<T, N> {
    /// A zeroed workspace.
    pub fn new() -> Self {
        let z3 = Vector3::zeros();
        let m3 = Matrix3::zeros();
        Self {
            r: [m3; N],
            p: [z3; N],
            w: [z3; N],
            v: [z3; N],
            fn_: [z3; N],
            ff: [z3; N],
            ia_a: [m3; N],
            ia_b: [m3; N],
            ia_d: [m3; N],
            ua: [z3; N],
            ul: [z3; N],
            dinv: [T::zero(); N],
            pivot: [T::zero(); N],
            u: [T::zero(); N],
            cw: [z3; N],
            cl: [z3; N],
            o_int: [Isometry3::identity(); N],
            o_user: [Isometry3::identity(); N],
            tool: Isometry3::identity(),
            jac: SMatrix::zeros(),
        }
    }

    /// Pose of link `i` (0-based; link `i` moves with joint `i`) in the base frame, `⁰Tᵢ`,
    /// from the last [`crate::forward_kinematics`] (or Jacobian) call. Panics if `i ≥ N`
    /// (use [`Workspace::link_poses`] to avoid indexing).
    pub fn link_pose(&self, i: usize) -> &Isometry3<T> {
        &self.o_user[i]
    }

    /// All link poses in the base frame (see [`Workspace::link_pose`]).
    pub fn link_poses(&self) -> &[Isometry3<T>; N] {
        &self.o_user
    }

    /// Tool pose in the base frame, `⁰T_tool`, from the last kinematics call.
    pub fn tool_pose(&self) -> &Isometry3<T> {
        &self.tool
    }

    /// The tool Jacobian from the last [`crate::tool_jacobian`] call (see there for the frame).
    pub fn tool_jacobian(&self) -> &SMatrix<T, 6, N> {
        &self.jac
    }
}

impl<T: RealField + Copy, const N: usize> Default for Workspace<T, N> {
    fn default() -> Self {
        Self::new()
    }
}
