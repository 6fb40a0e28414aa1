//! The plant trait between the closed loop and the physics (a trait with two real
//! implementations, [`crate::RapierPlant`] and [`crate::AnalyticPlant`]).

use crate::loads::AppliedTorques;
use nalgebra::SVector;

/// A simulated arm of `N` revolute joints, advanced under a zero-order-hold torque.
///
/// Units: `q` rad, `q̇` rad/s, `q̈` rad/s², `τ` N·m, time s. Everything is deterministic: the
/// same construction, `reset` and sequence of `step` calls give bit-identical states.
pub trait Plant<const N: usize> {
    /// Put the arm at `q0`, `q̇0` and the plant clock at `t = 0`.
    fn reset(&mut self, q0: &SVector<f64, N>, qd0: &SVector<f64, N>);

    /// True joint state `(q, q̇)` (no sensor model).
    fn state(&self) -> (SVector<f64, N>, SVector<f64, N>);

    /// What the joint encoders see `(q, q̇)`: the link for a rigid drive (the default), the
    /// motor shaft over the gear ratio for a two-mass joint ([`crate::AsBuiltPlant`]).
    fn encoder_state(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        self.state()
    }

    /// Physics substeps per [`Plant::step`] (`>= 1`).
    fn substeps(&self) -> usize;

    /// Advance the physics by one substep of `h` seconds under the commanded torque `tau`;
    /// torque limits, friction and the disturbance are evaluated by the plant's
    /// [`crate::JointLoads`] at the substep's state and time.
    fn substep(&mut self, tau: &SVector<f64, N>, h: f64);

    /// Hold the commanded torque `tau` constant (zero-order hold) for `dt` seconds, split into
    /// [`Plant::substeps`] equal substeps (the one substep loop of both plants).
    fn step(&mut self, tau: &SVector<f64, N>, dt: f64) {
        let n = self.substeps().max(1);
        let h = dt / n as f64;
        for _ in 0..n {
            self.substep(tau, h);
        }
    }

    /// Torques applied at the last substep (for logging).
    fn applied(&self) -> AppliedTorques<N>;

    /// The subject's arm joint state `(q_h, q̇_h)` (rad, rad/s; the exoskeleton's joint
    /// coordinates) when the plant has an arm on cuffs ([`crate::AsBuiltPlant`] with a
    /// [`crate::HumanArm`]); `None` (the default) otherwise. Read only for the recording.
    fn arm_state(&self) -> Option<(SVector<f64, N>, SVector<f64, N>)> {
        None
    }
}
