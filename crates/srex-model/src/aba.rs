//! Articulated body algorithm (forward dynamics).

use crate::model::JointKind;
use crate::rnea::{momentum, velocity_pass};
use crate::{Model, Workspace};
use nalgebra::{Matrix3, RealField, SVector, Vector3};

#[inline(always)]
fn skew<T: RealField + Copy>(p: &Vector3<T>) -> Matrix3<T> {
    Matrix3::new(T::zero(), -p[2], p[1], p[2], T::zero(), -p[0], -p[1], p[0], T::zero())
}

/// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` by the articulated body algorithm
/// (Featherstone 2008, Table 7.1), `O(N)`, with the armature added to each joint's
/// articulated inertia `Dᵢ = Sᵢᵀ Iᴬᵢ Sᵢ + armatureᵢ` (as Pinocchio's `aba`).
///
/// `q` in rad (m for prismatic joints), `q̇` in rad/s (m/s), `τ` in N·m (N), result in
/// rad/s² (m/s²). Allocation-free. Models built by [`Model::new`] or loaded from URDF have a
/// non-singular `M` ([`Model::validate`]); should `Dᵢ` still be `≤ 0` at some configuration
/// (a configuration-dependent singularity, or a model from [`Model::map_inertials`]), that
/// joint's `1/Dᵢ` is taken as 0 (its acceleration is then 0 and the result finite, not NaN).
pub fn aba<T: RealField + Copy, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> SVector<T, N> {
    // Pass 1: velocities and bias accelerations (shared with RNEA), then the rest.
    velocity_pass(model, ws, q, qd);
    aba_after_velocity_pass(model, ws, tau)
}

/// [`aba`] after its velocity pass: rigid inertias and bias forces, the articulated pass and
/// the accelerations, from the joint transforms and velocities already in `ws` (`ws.r`,
/// `ws.p`, `ws.w`, `ws.v`, `ws.cw`, `ws.cl`, as the velocity pass at `(q, q̇)` left them; RNEA
/// leaves them too, and this does not change them). The same operations in the same order as
/// [`aba`] from there on, so the result is bit for bit `aba(q, q̇, τ)`.
#[inline(always)]
pub(crate) fn aba_after_velocity_pass<T: RealField + Copy, const N: usize>(model: &Model<T, N>, ws: &mut Workspace<T, N>, tau: &SVector<T, N>) -> SVector<T, N> {
    for i in 0..N {
        let k = &model.kin[i];
        let (w, v) = (ws.w[i], ws.v[i]);
        ws.ia_a[i] = k.io;
        ws.ia_b[i] = skew(&k.h);
        ws.ia_d[i] = Matrix3::from_diagonal_element(k.m);
        let (pl, ang) = momentum(k, &w, &v);
        ws.fn_[i] = w.cross(&ang) + v.cross(&pl);
        ws.ff[i] = w.cross(&pl);
    }
    articulated_pass(model, ws, tau);
    // Pass 3: accelerations, root to leaf.
    let mut qdd = SVector::<T, N>::zeros();
    let mut aw_p = Vector3::zeros();
    let mut al_p = -model.gravity();
    for i in 0..N {
        let r = &ws.r[i];
        let p = &ws.p[i];
        let mut aw = r.tr_mul(&aw_p) + ws.cw[i];
        let mut al = r.tr_mul(&(al_p + aw_p.cross(p))) + ws.cl[i];
        let qi = (ws.u[i] - ws.ua[i].dot(&aw) - ws.ul[i].dot(&al)) * ws.dinv[i];
        qdd[i] = qi;
        match model.kinds()[i] {
            JointKind::Revolute => aw[2] += qi,
            JointKind::Prismatic => al[2] += qi,
        }
        aw_p = aw;
        al_p = al;
    }
    qdd
}

/// Pass 2 of ABA, leaf to root: articulated inertias `Iᴬᵢ = [[A, B], [Bᵀ, D]]` (moment =
/// `A ω + B v`, force = `Bᵀ ω + D v`), `Uᵢ = Iᴬᵢ Sᵢ` (`ws.ua`, `ws.ul`),
/// `1/Dᵢ` (`ws.dinv`), `uᵢ = τᵢ − Sᵢᵀ pᴬᵢ` (`ws.u`). Needs `ws.r`, `ws.p`, `ws.cw`, `ws.cl`,
/// the rigid inertias in `ws.ia_*` and the bias forces in `ws.fn_`, `ws.ff`. Writes the pivots
/// `Dᵢ` to `ws.pivot`; a pivot `≤ 0` gets `1/Dᵢ = 0` (see [`first_singular_joint`]).
#[inline(always)]
fn articulated_pass<T: RealField + Copy, const N: usize>(model: &Model<T, N>, ws: &mut Workspace<T, N>, tau: &SVector<T, N>) {
    for i in (0..N).rev() {
        let a = ws.ia_a[i];
        let b = ws.ia_b[i];
        let d = ws.ia_d[i];
        let (ua, ul, s_p): (Vector3<T>, Vector3<T>, T) = match model.kinds()[i] {
            JointKind::Revolute => (a.column(2).into_owned(), b.row(2).transpose(), ws.fn_[i][2]),
            JointKind::Prismatic => (b.column(2).into_owned(), d.column(2).into_owned(), ws.ff[i][2]),
        };
        let s_u = match model.kinds()[i] {
            JointKind::Revolute => ua[2],
            JointKind::Prismatic => ul[2],
        };
        let di = s_u + model.armature()[i];
        let dinv = if di > T::zero() { T::one() / di } else { T::zero() };
        let u = tau[i] - s_p;
        ws.ua[i] = ua;
        ws.ul[i] = ul;
        ws.dinv[i] = dinv;
        ws.u[i] = u;
        ws.pivot[i] = di;
        if i > 0 {
            let uad = ua * dinv;
            let uld = ul * dinv;
            let a2 = a - uad * ua.transpose();
            let b2 = b - uad * ul.transpose();
            let d2 = d - uld * ul.transpose();
            let (cw, cl) = (ws.cw[i], ws.cl[i]);
            let pn = ws.fn_[i] + a2 * cw + b2 * cl + uad * u;
            let pf = ws.ff[i] + b2.tr_mul(&cw) + d2 * cl + uld * u;
            let r = &ws.r[i];
            let p = &ws.p[i];
            let a1 = r * a2 * r.transpose();
            let b1 = r * b2 * r.transpose();
            let d1 = r * d2 * r.transpose();
            let rx = skew(p);
            let b1rx = b1 * rx;
            ws.ia_a[i - 1] += a1 - b1rx - b1rx.transpose() - rx * d1 * rx;
            ws.ia_b[i - 1] += b1 + rx * d1;
            ws.ia_d[i - 1] += d1;
            let f = r * pf;
            ws.ff[i - 1] += f;
            ws.fn_[i - 1] += r * pn + p.cross(&f);
        }
    }
}

/// The first joint (counting from the tip) whose articulated inertia
/// `Dᵢ = Sᵢᵀ Iᴬᵢ Sᵢ + armatureᵢ` at `q` is not above `1e-12 · max(1e-300, maxⱼ Dⱼ)` or is not
/// finite, i.e. where `M(q)` is (numerically) singular. `Dᵢ` are the pivots of `M(q)` in
/// the articulated-body factorisation, so `M(q) ≻ 0` iff every `Dᵢ > 0`.
pub(crate) fn first_singular_joint<T: RealField + Copy, const N: usize>(model: &Model<T, N>, q: &SVector<T, N>) -> Option<usize> {
    let mut ws = Workspace::<T, N>::new();
    let zero = SVector::<T, N>::zeros();
    velocity_pass(model, &mut ws, q, &zero);
    for i in 0..N {
        let k = &model.kin[i];
        ws.ia_a[i] = k.io;
        ws.ia_b[i] = skew(&k.h);
        ws.ia_d[i] = Matrix3::from_diagonal_element(k.m);
        ws.fn_[i] = Vector3::zeros();
        ws.ff[i] = Vector3::zeros();
    }
    articulated_pass(model, &mut ws, &zero);
    let dmax = ws.pivot.iter().fold(nalgebra::convert::<f64, T>(1e-300), |m, &d| if d > m { d } else { m });
    let tol = dmax * nalgebra::convert::<f64, T>(1e-12);
    (0..N).rev().find(|&i| !(ws.pivot[i].is_finite() && ws.pivot[i] > tol))
}
