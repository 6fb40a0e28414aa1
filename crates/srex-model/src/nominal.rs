//! The RNEA-based nominal model for mstfl-core's controllers.

use crate::aba::aba_after_velocity_pass;
use crate::rnea::velocity_pass;
use crate::{Model, Workspace, gravity, rnea};
use mstfl_core::NominalModel;
use nalgebra::{RealField, SVector};

/// Model-based nominal `τ = RNEA(q, q̇, v) = M₀(q) v + C₀(q, q̇) q̇ + G₀(q)` (paper eq. 6)
/// for MSTFLTDC: owns a [`Model`] and its [`Workspace`], so calls never allocate.
///
/// `torque` = [`rnea`], `acceleration` = [`aba`](crate::aba), `gravity` = [`gravity`] (crate
/// functions), bit for bit.
///
/// RNEA and ABA begin with the same velocity pass (the joint transforms, `sin`/`cos` of
/// every `qᵢ`, and the link velocities at `(q, q̇)`). The controller calls `acceleration`
/// right after `torque` at the same `(q, q̇)` whenever the torque saturates (the realised
/// acceleration for TDE, DESIGN.md §3 step 5), so the nominal remembers the `(q, q̇)` whose
/// pass its workspace holds and, when `acceleration` is called at that same `(q, q̇)` (every
/// entry equal, with the same sign: the same bits), skips the pass. The result is the same
/// bits as a fresh [`aba`](crate::aba): the skipped pass would recompute exactly what is held.
#[derive(Clone, Debug)]
pub struct RneaNominal<T: RealField + Copy, const N: usize> {
    model: Model<T, N>,
    ws: Workspace<T, N>,
    /// The `(q, q̇)` of the velocity pass held in `ws`, if it holds one.
    pass: Option<(SVector<T, N>, SVector<T, N>)>,
}

impl<T: RealField + Copy, const N: usize> RneaNominal<T, N> {
    /// Wrap a model (typically a perturbed copy of the plant's, see [`Model::map_inertials`]).
    pub fn new(model: Model<T, N>) -> Self {
        Self { model, ws: Workspace::new(), pass: None }
    }
    /// The model.
    pub fn model(&self) -> &Model<T, N> {
        &self.model
    }
    /// Give the model back.
    pub fn into_model(self) -> Model<T, N> {
        self.model
    }
}

/// Whether `a` and `b` hold the same bits: every entry equal (NaN equals nothing, so a NaN
/// never matches) and of the same sign (`−0` is not `+0`: `sin(−0) = −0`). On SREx no
/// output of ABA was seen to depend on the sign of a zero in `(q, q̇)`; the sign test keeps
/// "the same bits" exact without relying on that.
#[inline(always)]
fn same_bits<T: RealField + Copy, const N: usize>(a: &SVector<T, N>, b: &SVector<T, N>) -> bool {
    let mut same = true;
    for i in 0..N {
        same &= a[i] == b[i] && a[i].is_sign_negative() == b[i].is_sign_negative();
    }
    same
}

impl<T: RealField + Copy, const N: usize> NominalModel<T, N> for RneaNominal<T, N> {
    fn torque(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>, v: &SVector<T, N>) -> SVector<T, N> {
        let tau = rnea(&self.model, &mut self.ws, q, qd, v);
        self.pass = Some((*q, *qd));
        tau
    }
    // Not inlined into the caller's step: it runs only on saturated steps, and inlined (the
    // whole ABA body) it enlarged the step's stack frame. Cortex-M4F, RNEA step (stack per
    // step; instructions of the fastest step): 1 064 B, 16 995 before the nominal held its
    // pass; 1 608 B, 17 230 with this inlined; 1 148 B, 17 180 as it is.
    #[inline(never)]
    fn acceleration(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>, tau: &SVector<T, N>) -> SVector<T, N> {
        // `aba` is `velocity_pass` then `aba_after_velocity_pass`; the pass only when the
        // workspace does not hold it already (one copy of the rest in the code, not two).
        let held = matches!(&self.pass, Some((pq, pqd)) if same_bits(pq, q) && same_bits(pqd, qd));
        if !held {
            velocity_pass(&self.model, &mut self.ws, q, qd);
            self.pass = Some((*q, *qd));
        }
        aba_after_velocity_pass(&self.model, &mut self.ws, tau)
    }
    fn gravity(&mut self, q: &SVector<T, N>) -> SVector<T, N> {
        // Gravity's pass overwrites the transforms (at `q`, without velocities).
        self.pass = None;
        gravity(&self.model, &mut self.ws, q)
    }
}
