//! Composite rigid body algorithm (joint-space mass matrix) and the CRBA + Cholesky forward
//! dynamics used as a cross-check of ABA.

use crate::model::JointKind;
use crate::rnea::local_transform;
use crate::{Model, Workspace, nonlinear_effects};
use nalgebra::{RealField, SMatrix, SVector, Vector3};

/// Joint-space mass matrix `M(q)` (kg·m², symmetric positive definite) by the composite
/// rigid body algorithm (Featherstone 2008, Table 6.2), including the armature on the
/// diagonal (`Mᵢᵢ += armatureᵢ`, as Pinocchio). `q` in rad (m for prismatic joints);
/// entries in kg·m², kg·m or kg by the joint kinds. Allocation-free.
///
/// Column `i`: `Fᵢ = Iᶜᵢ Sᵢ` is carried to every ancestor `j` and `M_{ji} = Sⱼᵀ Fⱼ`; with
/// `Iᶜ = (m, h, I_o)`, a revolute `S = (z, 0)` gives `F = (I_o z, z × h)`, a prismatic
/// `S = (0, z)` gives `F = (h × z, m z)`.
///
/// One pass, tip to base. At joint `i` the composite inertia `Iᶜᵢ` (carried from the child,
/// not stored) gives column `i`; then every live column `k ≥ i` moves through joint `i`
/// together (the force set of Featherstone's Table 6.2, as Pinocchio), so their dependency
/// chains overlap; into frame 0 only `S₀ᵀ F` is formed, and joint 0's transform is never
/// needed (`M` does not depend on `q₀`). Same floating-point operations per entry as the
/// column-by-column form, so the result is bit for bit the same (`tests/bit_identity.rs` on
/// SREx; the unit test below against that form on random chains).
pub fn crba<T: RealField + Copy, const N: usize>(model: &Model<T, N>, ws: &mut Workspace<T, N>, q: &SVector<T, N>) -> SMatrix<T, N, N> {
    let mut m = SMatrix::<T, N, N>::zeros();
    if N == 0 {
        return m;
    }
    let kinds = model.kinds();
    let two = T::one() + T::one();
    // m / 2 as m · ½: the same value exactly (a power-of-two scaling), without a division.
    let half = T::one() / two;
    let s_f = |kind: JointKind, n: &Vector3<T>, f: &Vector3<T>| match kind {
        JointKind::Revolute => n[2],
        JointKind::Prismatic => f[2],
    };
    // The composite inertia of links i..N−1 about origin i, frame i: on a serial chain it is
    // carried from child to parent in locals (no workspace arrays), `Iᶜᵢ₋₁ = Iᵢ₋₁ + ⁱ⁻¹Xᵢ Iᶜᵢ`.
    let tip = &model.kin[N - 1];
    let (mut cm, mut ch, mut ci) = (tip.m, tip.h, tip.io);
    for i in (0..N).rev() {
        // F = I^c_i S_i, S = (z, 0): moment = column 2 of I_o, force = z × h.
        let (n, f): (Vector3<T>, Vector3<T>) = match kinds[i] {
            JointKind::Revolute => (ci.column(2).into_owned(), Vector3::new(-ch[1], ch[0], T::zero())),
            JointKind::Prismatic => (Vector3::new(ch[1], -ch[0], T::zero()), Vector3::new(T::zero(), T::zero(), cm)),
        };
        m[(i, i)] = s_f(kinds[i], &n, &f) + model.armature()[i];
        if i == 0 {
            break;
        }
        ws.fn_[i] = n;
        ws.ff[i] = f;
        let (r, p) = local_transform(&model.kin[i], kinds[i], q[i]);
        if i >= 2 {
            // Every live column k ≥ i, `Fₖ ← ⁱ⁻¹Xᵢ* Fₖ`, then `M_{i−1,k} = Sᵢ₋₁ᵀ Fₖ`: the
            // columns are independent, so their chains overlap.
            for k in i..N {
                let f2 = r * ws.ff[k];
                let n2 = r * ws.fn_[k] + p.cross(&f2);
                ws.fn_[k] = n2;
                ws.ff[k] = f2;
                let e = s_f(kinds[i - 1], &n2, &f2);
                m[(i - 1, k)] = e;
                m[(k, i - 1)] = e;
            }
        } else {
            // Into frame 0, where only S₀ᵀ F is needed: the z row of `R n + p × R f`
            // (revolute) or of `R f` (prismatic), each sum in the order of the full product.
            let row = |a: usize, v: &Vector3<T>| r[(a, 0)] * v[0] + r[(a, 1)] * v[1] + r[(a, 2)] * v[2];
            for k in 1..N {
                let (n, f) = (&ws.fn_[k], &ws.ff[k]);
                let e = match kinds[0] {
                    JointKind::Revolute => row(2, n) + (p[0] * row(1, f) - p[1] * row(0, f)),
                    JointKind::Prismatic => row(2, f),
                };
                m[(0, k)] = e;
                m[(k, 0)] = e;
            }
        }

        // Composite inertia of i expressed about the parent origin, parent axes.
        let hr = r * ch;
        // R I Rᵀ, symmetric: six entries of (R I) Rᵀ.
        let t = r * ci;
        // Parallel-axis shift to the parent origin, with u = h_R + m p / 2:
        // (2 p·h_R + m p·p) 1 − (h_R pᵀ + p h_Rᵀ + m p pᵀ) = 2 (p·u) 1 − (u pᵀ + p uᵀ).
        let u = hr + p * (cm * half);
        let d = two * p.dot(&u);
        let parent = &model.kin[i - 1];
        let mut next = parent.io;
        for a in 0..3 {
            for b in a..3 {
                let rir = t[(a, 0)] * r[(b, 0)] + t[(a, 1)] * r[(b, 1)] + t[(a, 2)] * r[(b, 2)];
                let mut e = rir - (u[a] * p[b] + p[a] * u[b]);
                if a == b {
                    e += d;
                }
                next[(a, b)] += e;
                if a != b {
                    next[(b, a)] += e;
                }
            }
        }
        ci = next;
        ch = parent.h + (hr + p * cm);
        cm = parent.m + cm;
    }
    m
}

/// Forward dynamics by `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` with [`crba`],
/// [`nonlinear_effects`] and a Cholesky solve, rad/s². `None` if `M` is not positive definite
/// (e.g. non-finite input). Slower than [`crate::aba`]; kept as its cross-check.
pub fn forward_dynamics_crba<T: RealField + Copy, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> Option<SVector<T, N>> {
    let m = crba(model, ws, q);
    let b = nonlinear_effects(model, ws, q, qd);
    m.cholesky().map(|c| c.solve(&(tau - b)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Inertial, JointLimits};
    use nalgebra::{Isometry3, Matrix3, Rotation3};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    /// The previous, column-by-column form (one forward pass for every joint transform, the
    /// composites accumulated in arrays, each column carried alone to the base): the
    /// reference for "the same operations per entry".
    fn crba_by_columns<const N: usize>(model: &Model<f64, N>, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let mut m = SMatrix::<f64, N, N>::zeros();
        let mut r = [Matrix3::zeros(); N];
        let mut p = [Vector3::zeros(); N];
        let (mut cm, mut ch, mut ci) = ([0.0; N], [Vector3::zeros(); N], [Matrix3::zeros(); N]);
        for i in 0..N {
            let k = &model.kin[i];
            (r[i], p[i]) = local_transform(k, model.kinds()[i], q[i]);
            (cm[i], ch[i], ci[i]) = (k.m, k.h, k.io);
        }
        let s_f = |kind: JointKind, n: &Vector3<f64>, f: &Vector3<f64>| match kind {
            JointKind::Revolute => n[2],
            JointKind::Prismatic => f[2],
        };
        for i in (0..N).rev() {
            let h = ch[i];
            let (mut n, mut f) = match model.kinds()[i] {
                JointKind::Revolute => (ci[i].column(2).into_owned(), Vector3::new(-h[1], h[0], 0.0)),
                JointKind::Prismatic => (Vector3::new(h[1], -h[0], 0.0), Vector3::new(0.0, 0.0, cm[i])),
            };
            m[(i, i)] = s_f(model.kinds()[i], &n, &f) + model.armature()[i];
            for j in (1..=i).rev() {
                let f2 = r[j] * f;
                n = r[j] * n + p[j].cross(&f2);
                f = f2;
                let e = s_f(model.kinds()[j - 1], &n, &f);
                m[(j - 1, i)] = e;
                m[(i, j - 1)] = e;
            }
            if i > 0 {
                let (rr, pp, mass) = (r[i], p[i], cm[i]);
                let hr = rr * h;
                let t = rr * ci[i];
                let u = hr + pp * (mass / 2.0);
                let d = 2.0 * pp.dot(&u);
                for a in 0..3 {
                    for b in a..3 {
                        let rir = t[(a, 0)] * rr[(b, 0)] + t[(a, 1)] * rr[(b, 1)] + t[(a, 2)] * rr[(b, 2)];
                        let mut e = rir - (u[a] * pp[b] + pp[a] * u[b]);
                        if a == b {
                            e += d;
                        }
                        ci[i - 1][(a, b)] += e;
                        if a != b {
                            ci[i - 1][(b, a)] += e;
                        }
                    }
                }
                cm[i - 1] += mass;
                ch[i - 1] += hr + pp * mass;
            }
        }
        m
    }

    fn chain<const N: usize>(rng: &mut StdRng) -> Model<f64, N> {
        let kinds = core::array::from_fn(|_| if rng.random_bool(0.3) { JointKind::Prismatic } else { JointKind::Revolute });
        let placements = core::array::from_fn(|_| Isometry3::new(Vector3::from_fn(|_, _| rng.random_range(-0.3..0.3)), Vector3::from_fn(|_, _| rng.random_range(-3.0..3.0))));
        let axes = core::array::from_fn(|_| Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0)));
        let links = core::array::from_fn(|_| {
            let rot = Rotation3::new(Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0)));
            let body = Inertial::diagonal(rng.random_range(0.5..3.0), Vector3::from_fn(|_, _| rng.random_range(-0.1..0.1)), 0.05, 0.06, 0.07);
            Inertial { inertia: rot.matrix() * body.inertia * rot.matrix().transpose(), ..body }
        });
        let limits = [JointLimits { q_min: -2.0, q_max: 2.0, qd_max: 5.0, tau_max: 100.0 }; N];
        match Model::new_with_kinds(kinds, placements, axes, links, SVector::from_element(0.01), limits, Isometry3::identity()) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        }
    }

    fn same_bits<const N: usize>(seed: u64) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut ws = Workspace::new();
        for _ in 0..20 {
            let model = chain::<N>(&mut rng);
            let q = SVector::<f64, N>::from_fn(|_, _| rng.random_range(-2.0..2.0));
            let (a, b) = (crba(&model, &mut ws, &q), crba_by_columns(&model, &q));
            assert!(a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits()), "N = {N}:\n{a}\n{b}");
        }
    }

    #[test]
    fn force_set_pass_is_the_column_by_column_form_bit_for_bit() {
        same_bits::<1>(1);
        same_bits::<2>(2);
        same_bits::<3>(3);
        same_bits::<7>(7);
        same_bits::<12>(12);
        same_bits::<16>(16);
    }
}
