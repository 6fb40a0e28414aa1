//! The plant as built: a rigid-body plant (rapier or analytic) for the link side, with the
//! drive train ([`crate::Drive`]: motor side, current loop, gear compliance, friction) and the
//! subject's arm on cuffs ([`crate::HumanArm`]) around it. Both rigid-body plants get the same
//! wrapper, so the cross-check of the two plants covers the `srex` profile too.
//!
//! One substep of `h` at plant time `t` (link state `q, q̇` at its start):
//!
//! 1. spring torque `τ_s` of the drive from `(θ − q, ω − q̇)` (or, without a drive, the
//!    commanded torque itself, through the link plant's limits and friction as in the ideal
//!    plant);
//! 2. cuff torque `τ_c` from the arm, which advances against `(q, q̇)`;
//! 3. the link plant advances one substep under `τ_s + τ_c` (plus its own disturbance);
//! 4. the drive advances its current loop and motor side under the command against `τ_s`.
//!
//! The joint encoder sees the motor side `θ, ω` when the drive has the encoder on the motor
//! ([`crate::DriveConfig::encoder_on_motor`]), otherwise the link.

use crate::drive::Drive;
use crate::human::HumanArm;
use crate::loads::AppliedTorques;
use crate::plant::Plant;
use nalgebra::SVector;

/// The link plant with an optional drive train and an optional cuff-coupled arm.
pub struct AsBuiltPlant<const N: usize> {
    link: Box<dyn Plant<N>>,
    drive: Option<Drive<N>>,
    human: Option<HumanArm<N>>,
    t: f64,
}

impl<const N: usize> AsBuiltPlant<N> {
    /// Wraps `link` (whose joint loads must not saturate or add friction the drive already
    /// models: the runner builds it with unlimited torque when a drive is present).
    pub fn new(link: Box<dyn Plant<N>>, drive: Option<Drive<N>>, human: Option<HumanArm<N>>) -> Self {
        Self { link, drive, human, t: 0.0 }
    }

    /// The drive, if any.
    pub fn drive(&self) -> Option<&Drive<N>> {
        self.drive.as_ref()
    }

    /// The arm, if any.
    pub fn human(&self) -> Option<&HumanArm<N>> {
        self.human.as_ref()
    }
}

impl<const N: usize> Plant<N> for AsBuiltPlant<N> {
    fn reset(&mut self, q0: &SVector<f64, N>, qd0: &SVector<f64, N>) {
        self.link.reset(q0, qd0);
        if let Some(d) = &mut self.drive {
            d.reset(q0);
        }
        if let Some(h) = &mut self.human {
            h.reset(q0);
        }
        self.t = 0.0;
    }

    fn state(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        self.link.state()
    }

    fn encoder_state(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        match &self.drive {
            Some(d) if d.config().encoder_on_motor => d.motor_state(),
            _ => self.link.state(),
        }
    }

    fn substeps(&self) -> usize {
        self.link.substeps()
    }

    fn substep(&mut self, tau: &SVector<f64, N>, h: f64) {
        let (q, qd) = self.link.state();
        let mut link_tau = match &mut self.drive {
            Some(d) => d.spring_torque(&q, &qd),
            None => *tau,
        };
        if let Some(arm) = &mut self.human {
            link_tau += arm.advance(&q, &qd, self.t, h);
        }
        self.link.substep(&link_tau, h);
        if let Some(d) = &mut self.drive {
            let ts = d.signals().spring_torque;
            d.advance(tau, &ts, h);
        }
        self.t += h;
    }

    fn applied(&self) -> AppliedTorques<N> {
        self.link.applied()
    }

    fn arm_state(&self) -> Option<(SVector<f64, N>, SVector<f64, N>)> {
        self.human.as_ref().map(HumanArm::state)
    }
}
