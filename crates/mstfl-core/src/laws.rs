//! The outer-loop laws: MSTFLTDC and the four baselines of DESIGN.md §4. Each is a
//! [`Law`]; [`Controller`] supplies the rest. Construct them through the type aliases
//! ([`Mstfltdc`], [`Stsmc`], [`Tdc`], [`Ctc`], [`Pid`]) and their `new` functions.

use crate::controller::{Command, Config, Controller, Law, LawInput, Output};
use crate::gains::{MstflGains, PdGains, PidGains, StsmcGains};
use crate::math::{clamp, sig_half, sign};
use crate::{GainError, NominalModel};
use nalgebra::{RealField, SVector};

/// Sliding surface of eq. (11), per joint: `s = ρ e + ė` (rad/s).
#[inline]
pub fn surface<T: RealField + Copy, const N: usize>(rho: &SVector<T, N>, e: &SVector<T, N>, ed: &SVector<T, N>) -> SVector<T, N> {
    rho.component_mul(e) + ed
}

/// The (modified) super-twisting outer loop shared by MSTFLTDC and STSMC, per joint `i`
/// (DESIGN.md §2, the corrected eq. 16):
///
/// ```text
/// vᵢ = q̈_dᵢ − ρ ėᵢ − ĥᵢ − (λ₁ᵢ/Qᵢ) |sᵢ|^½ sign(sᵢ) + wᵢ
/// wᵢ,k = clamp(wᵢ,k−1 − dt (λ₂ᵢ/Qᵢ) sign(sᵢ,k), ±w_max)       (forward Euler; anti-windup)
/// ```
///
/// `Q` and `1/Q` come from `reaching_law`: the MSTFLTDC gains' eq. (15)
/// ([`MstflGains::reaching_off_surface`]), or no reaching law (`None`, STSMC: `Q ≡ 1`). When
/// `Q = 1` on every joint (always for STSMC; for MSTFLTDC near the surface) the products with
/// `1/Q = 1` are skipped (`x · 1 = x` exactly: the same bits). The integral is updated with the current
/// `s_k` before it enters `v_k`. Writes all five breakdown fields (`s`, `reaching`,
/// `equivalent`, `switching`, `integral`: [`Law::FILLS_BREAKDOWN`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn super_twisting<T: RealField + Copy, const N: usize>(
    rho: &SVector<T, N>,
    lambda1: &SVector<T, N>,
    lambda2: &SVector<T, N>,
    w: &mut SVector<T, N>,
    input: &LawInput<'_, T, N>,
    out: &mut Output<T, N>,
    reaching_law: Option<&MstflGains<T, N>>,
) -> SVector<T, N> {
    let s = surface(rho, &input.e, &input.ed);
    out.s = s;
    // `Q` and `1/Q` first (a branch only off the surface, to skip `exp` near and far from
    // it); the rest as whole-vector operations without a branch (`sign` and the clamp are
    // selects), which the compiler pairs in SIMD registers. Every product keeps the order
    // of the per-joint formula above (floating-point products commute exactly).
    let dt = input.dt;
    let dt_lambda2 = lambda2.map(|l| dt * l);
    // A `match`, not a closure: rustc does not always inline a closure passed down, and the
    // reaching law must be inlined for the common case to be one branch.
    let q = match reaching_law {
        Some(g) => g.reaching_off_surface(&s),
        None => None,
    };
    let (reaching, gain2, gain1) = match q {
        None => (SVector::repeat(T::one()), dt_lambda2, -lambda1),
        Some((q, inv_q)) => (q, dt_lambda2.component_mul(&inv_q), -lambda1.component_mul(&inv_q)),
    };
    out.reaching = reaching;
    let decrement = gain2.component_mul(&s.map(sign));
    *w = (*w - decrement).zip_map(input.integral_max, |x, m| clamp(x, -m, m));
    out.equivalent = input.reference.qdd - rho.component_mul(&input.ed);
    out.switching = gain1.component_mul(&s.map(sig_half));
    out.integral = *w;
    out.equivalent - input.h_hat + out.switching + *w
}

/// MSTFLTDC: modified super-twisting with the reaching law (15), feedback linearisation
/// (6) and time-delay estimation (17) — Brahmi et al. 2021, Theorem 1, as corrected in
/// DESIGN.md §2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MstflLaw<T: RealField + Copy, const N: usize> {
    gains: MstflGains<T, N>,
    w: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> MstflLaw<T, N> {
    /// With zero integral state.
    pub fn new(gains: MstflGains<T, N>) -> Self {
        Self { gains, w: SVector::zeros() }
    }
    /// The gains.
    pub fn gains(&self) -> &MstflGains<T, N> {
        &self.gains
    }
    /// The super-twisting integral state `w`, rad/s².
    pub fn w(&self) -> &SVector<T, N> {
        &self.w
    }
}

impl<T: RealField + Copy, const N: usize> Law<T, N> for MstflLaw<T, N> {
    const NAME: &'static str = "MSTFLTDC";
    const USES_TDE: bool = true;
    const FILLS_BREAKDOWN: bool = true;
    #[inline(always)]
    fn command(&mut self, input: &LawInput<'_, T, N>, out: &mut Output<T, N>) -> Command<T, N> {
        let g = &self.gains;
        Command::Acceleration(super_twisting(g.rho(), g.lambda1(), g.lambda2(), &mut self.w, input, out, Some(g)))
    }
    fn reset(&mut self) {
        self.w = SVector::zeros();
    }
}

/// STSMC: conventional super-twisting (Derafa et al. 2012; DESIGN.md §4):
/// `v = q̈_d − ρė − λ₁|s|^½ sign(s) + w`, `ẇ = −λ₂ sign(s)`; no TDE, `Q ≡ 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StsmcLaw<T: RealField + Copy, const N: usize> {
    gains: StsmcGains<T, N>,
    w: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> StsmcLaw<T, N> {
    /// With zero integral state.
    pub fn new(gains: StsmcGains<T, N>) -> Self {
        Self { gains, w: SVector::zeros() }
    }
    /// The gains.
    pub fn gains(&self) -> &StsmcGains<T, N> {
        &self.gains
    }
}

impl<T: RealField + Copy, const N: usize> Law<T, N> for StsmcLaw<T, N> {
    const NAME: &'static str = "STSMC";
    const USES_TDE: bool = false;
    const FILLS_BREAKDOWN: bool = true;
    #[inline(always)]
    fn command(&mut self, input: &LawInput<'_, T, N>, out: &mut Output<T, N>) -> Command<T, N> {
        let g = &self.gains;
        Command::Acceleration(super_twisting(g.rho(), g.lambda1(), g.lambda2(), &mut self.w, input, out, None))
    }
    fn reset(&mut self) {
        self.w = SVector::zeros();
    }
}

/// PD outer loop `q̈_d − K_d ė − K_p e`, shared by TDC and CTC.
fn pd<T: RealField + Copy, const N: usize>(g: &PdGains<T, N>, input: &LawInput<'_, T, N>, out: &mut Output<T, N>) -> SVector<T, N> {
    out.equivalent = input.reference.qdd;
    out.switching = -(g.kd().component_mul(&input.ed) + g.kp().component_mul(&input.e));
    out.equivalent + out.switching
}

/// TDC: time-delay control with a PD outer loop, `v = q̈_d − K_d ė − K_p e − ĥ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TdcLaw<T: RealField + Copy, const N: usize> {
    gains: PdGains<T, N>,
}

impl<T: RealField + Copy, const N: usize> TdcLaw<T, N> {
    /// From PD gains.
    pub fn new(gains: PdGains<T, N>) -> Self {
        Self { gains }
    }
}

impl<T: RealField + Copy, const N: usize> Law<T, N> for TdcLaw<T, N> {
    const NAME: &'static str = "TDC";
    const USES_TDE: bool = true;
    fn command(&mut self, input: &LawInput<'_, T, N>, out: &mut Output<T, N>) -> Command<T, N> {
        Command::Acceleration(pd(&self.gains, input, out) - input.h_hat)
    }
    fn reset(&mut self) {}
}

/// CTC: computed torque with the nominal model, `v = q̈_d − K_d ė − K_p e`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CtcLaw<T: RealField + Copy, const N: usize> {
    gains: PdGains<T, N>,
}

impl<T: RealField + Copy, const N: usize> CtcLaw<T, N> {
    /// From PD gains.
    pub fn new(gains: PdGains<T, N>) -> Self {
        Self { gains }
    }
}

impl<T: RealField + Copy, const N: usize> Law<T, N> for CtcLaw<T, N> {
    const NAME: &'static str = "CTC";
    const USES_TDE: bool = false;
    fn command(&mut self, input: &LawInput<'_, T, N>, out: &mut Output<T, N>) -> Command<T, N> {
        Command::Acceleration(pd(&self.gains, input, out))
    }
    fn reset(&mut self) {}
}

/// PID: independent-joint PID with gravity feed-forward from the nominal,
/// `τ = −K_p e − K_i ∫e dt − K_d ė + G₀(q)`; `∫e` (rad·s) by forward Euler, clamped to
/// `±integral_max` (anti-windup).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidLaw<T: RealField + Copy, const N: usize> {
    gains: PidGains<T, N>,
    integral: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> PidLaw<T, N> {
    /// With zero integral state.
    pub fn new(gains: PidGains<T, N>) -> Self {
        Self { gains, integral: SVector::zeros() }
    }
}

impl<T: RealField + Copy, const N: usize> Law<T, N> for PidLaw<T, N> {
    const NAME: &'static str = "PID";
    const USES_TDE: bool = false;
    fn command(&mut self, input: &LawInput<'_, T, N>, out: &mut Output<T, N>) -> Command<T, N> {
        let g = &self.gains;
        for i in 0..N {
            let m = input.integral_max[i];
            self.integral[i] = clamp(self.integral[i] + input.dt * input.e[i], -m, m);
        }
        out.switching = -(g.kp().component_mul(&input.e) + g.kd().component_mul(&input.ed));
        out.integral = -g.ki().component_mul(&self.integral);
        Command::TorquePlusGravity(out.switching + out.integral)
    }
    fn reset(&mut self) {
        self.integral = SVector::zeros();
    }
}

/// MSTFLTDC controller.
pub type Mstfltdc<T, const N: usize, M> = Controller<T, N, MstflLaw<T, N>, M>;
/// Conventional super-twisting controller.
pub type Stsmc<T, const N: usize, M> = Controller<T, N, StsmcLaw<T, N>, M>;
/// Time-delay control with PD.
pub type Tdc<T, const N: usize, M> = Controller<T, N, TdcLaw<T, N>, M>;
/// Computed-torque control.
pub type Ctc<T, const N: usize, M> = Controller<T, N, CtcLaw<T, N>, M>;
/// PID with gravity feed-forward.
pub type Pid<T, const N: usize, M> = Controller<T, N, PidLaw<T, N>, M>;

macro_rules! constructor {
    ($law:ident, $gains:ident, $doc:literal) => {
        impl<T: RealField + Copy, const N: usize, M: NominalModel<T, N>> Controller<T, N, $law<T, N>, M> {
            #[doc = $doc]
            pub fn new(gains: $gains<T, N>, nominal: M, config: Config<T, N>) -> Result<Self, GainError> {
                Self::with_law($law::new(gains), nominal, config)
            }
        }
    };
}
constructor!(MstflLaw, MstflGains, "An MSTFLTDC controller with zero initial state.");
constructor!(StsmcLaw, StsmcGains, "An STSMC controller with zero initial state.");
constructor!(TdcLaw, PdGains, "A TDC controller with zero initial state.");
constructor!(CtcLaw, PdGains, "A CTC controller.");
constructor!(PidLaw, PidGains, "A PID controller with zero integral.");
