//! The controller handle: one opaque object for any law, any joint count `1..=16` and either
//! nominal, living in storage the caller owns.
//!
//! mstfl-core's controllers are generic over the joint count `N` (a const parameter: every
//! vector is an `SVector<T, N>` on the stack, no allocation). The ABI picks `N` at run time,
//! so [`Inner`] has one variant per `N` (model-free nominal) plus one for the SREx RNEA
//! nominal (`N = 7`), and every entry point dispatches on it. The storage must hold the
//! largest variant, which is why the joint count is bounded ([`crate::MSTFL_MAX_JOINTS`]).

use crate::config::{MstflConfig, MstflNominal, MstflMstfltdcGains, MstflPdGains, MstflPidGains, Real, MstflStsmcGains, MSTFL_NOMINAL_CONSTANT_INERTIA, MSTFL_NOMINAL_SREX_RNEA};
use crate::status::*;
use crate::MSTFL_MAX_JOINTS;
use mstfl_core::{Control, GainError, Measurement, NominalModel, Output, Reference};
#[cfg(feature = "ctc")]
use mstfl_core::Ctc;
#[cfg(feature = "mstfltdc")]
use mstfl_core::Mstfltdc;
#[cfg(feature = "pid")]
use mstfl_core::Pid;
#[cfg(feature = "stsmc")]
use mstfl_core::Stsmc;
#[cfg(feature = "tdc")]
use mstfl_core::Tdc;
use nalgebra::SVector;

/// `MstflOutput` term index of the sliding surface `s = ρe + ė`, rad/s.
pub const MSTFL_TERM_S: usize = 0;
/// Term index of the reaching law `Q(s)`, –.
pub const MSTFL_TERM_REACHING: usize = 1;
/// Term index of the time-delay estimate `ĥ`, rad/s².
pub const MSTFL_TERM_H_HAT: usize = 2;
/// Term index of the equivalent (feed-forward) part of `v`, rad/s².
pub const MSTFL_TERM_EQUIVALENT: usize = 3;
/// Term index of the switching part (rad/s²; PID: N·m).
pub const MSTFL_TERM_SWITCHING: usize = 4;
/// Term index of the integral state (super-twisting `w`, rad/s²; PID `−K_i∫e`, N·m).
pub const MSTFL_TERM_INTEGRAL: usize = 5;
/// Term index of the acceleration command `v`, rad/s².
pub const MSTFL_TERM_V: usize = 6;
/// Term index of the torque before saturation and rate limiting, N·m.
pub const MSTFL_TERM_TAU_UNSAT: usize = 7;
/// Number of per-term outputs (mstfl-core `Output::TERM_NAMES`).
pub const MSTFL_TERM_COUNT: usize = 8;

const TERM_NAMES: [&core::ffi::CStr; MSTFL_TERM_COUNT] =
    [c"s", c"reaching", c"h_hat", c"equivalent", c"switching", c"integral", c"v", c"tau_unsat"];

// The C names are the core's, in its order.
const _: () = {
    let core_names = Output::<f64, 1>::TERM_NAMES;
    let mut i = 0;
    while i < MSTFL_TERM_COUNT {
        let (a, b) = (TERM_NAMES[i].to_bytes(), core_names[i].as_bytes());
        assert!(a.len() == b.len());
        let mut j = 0;
        while j < a.len() {
            assert!(a[j] == b[j]);
            j += 1;
        }
        i += 1;
    }
};

/// The name of term `index` (`"s"`, `"reaching"`, ..., `"tau_unsat"`: mstfl-core's
/// `Output::TERM_NAMES`, the names logs and the Python bindings use): a static NUL-terminated
/// string, or NULL for `index >= MSTFL_TERM_COUNT`.
#[unsafe(no_mangle)]
pub extern "C" fn mstfl_term_name(index: usize) -> *const core::ffi::c_char {
    TERM_NAMES.get(index).map_or(core::ptr::null(), |n| n.as_ptr())
}

/// What one step computed, term by term (mstfl-core `Output`), for a controller with
/// `n_joints` joints: entries `[term][0..n_joints]` are written, the rest are zero.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MstflOutput<T> {
    /// The controller's joint count.
    pub n_joints: u32,
    /// `terms[MSTFL_TERM_*][joint]`; names from `mstfl_term_name`. After a step that returned
    /// `MSTFL_STATUS_FAULT`, every term is 0 except `reaching` (1).
    pub terms: [[T; MSTFL_MAX_JOINTS]; MSTFL_TERM_COUNT],
    /// The torque written to `tau`, N·m.
    pub tau: [T; MSTFL_MAX_JOINTS],
}

/// Law codes (`mstfl_f*_law`, `mstfl_law_name`).
pub const MSTFL_LAW_MSTFLTDC: u32 = 0;
/// STSMC.
pub const MSTFL_LAW_STSMC: u32 = 1;
/// TDC.
pub const MSTFL_LAW_TDC: u32 = 2;
/// CTC.
pub const MSTFL_LAW_CTC: u32 = 3;
/// PID.
pub const MSTFL_LAW_PID: u32 = 4;

/// The name of a law code, as mstfl-core spells it (`"MSTFLTDC"`, `"STSMC"`, `"TDC"`,
/// `"CTC"`, `"PID"`): a static NUL-terminated string, or NULL for an unknown code.
#[unsafe(no_mangle)]
pub extern "C" fn mstfl_law_name(law: u32) -> *const core::ffi::c_char {
    let s: &core::ffi::CStr = match law {
        MSTFL_LAW_MSTFLTDC => c"MSTFLTDC",
        MSTFL_LAW_STSMC => c"STSMC",
        MSTFL_LAW_TDC => c"TDC",
        MSTFL_LAW_CTC => c"CTC",
        MSTFL_LAW_PID => c"PID",
        _ => return core::ptr::null(),
    };
    s.as_ptr()
}

/// The gains of one law, as passed by C.
#[derive(Clone, Copy)]
#[allow(dead_code)] // a law's gains are never read when its feature is off
pub(crate) enum LawGains<'a, T> {
    Mstfltdc(&'a MstflMstfltdcGains<T>),
    Stsmc(&'a MstflStsmcGains<T>),
    Tdc(&'a MstflPdGains<T>),
    Ctc(&'a MstflPdGains<T>),
    Pid(&'a MstflPidGains<T>),
}

impl<T> LawGains<'_, T> {
    fn code(&self) -> u32 {
        match self {
            LawGains::Mstfltdc(_) => MSTFL_LAW_MSTFLTDC,
            LawGains::Stsmc(_) => MSTFL_LAW_STSMC,
            LawGains::Tdc(_) => MSTFL_LAW_TDC,
            LawGains::Ctc(_) => MSTFL_LAW_CTC,
            LawGains::Pid(_) => MSTFL_LAW_PID,
        }
    }
}

/// One of the five controllers with `N` joints and nominal `M`.
enum Laws<T: Real, const N: usize, M: NominalModel<T, N>> {
    #[cfg(feature = "mstfltdc")]
    Mstfltdc(Mstfltdc<T, N, M>),
    #[cfg(feature = "stsmc")]
    Stsmc(Stsmc<T, N, M>),
    #[cfg(feature = "tdc")]
    Tdc(Tdc<T, N, M>),
    #[cfg(feature = "ctc")]
    Ctc(Ctc<T, N, M>),
    #[cfg(feature = "pid")]
    Pid(Pid<T, N, M>),
}

impl<T: Real, const N: usize, M: NominalModel<T, N>> Laws<T, N, M> {
    fn build(gains: LawGains<'_, T>, config: &MstflConfig<T>, nominal: M) -> Result<Self, BuildError> {
        let config = config.parse::<N>()?;
        Ok(match gains {
            #[cfg(feature = "mstfltdc")]
            LawGains::Mstfltdc(g) => Laws::Mstfltdc(Mstfltdc::new(g.parse()?, nominal, config)?),
            #[cfg(feature = "stsmc")]
            LawGains::Stsmc(g) => Laws::Stsmc(Stsmc::new(g.parse()?, nominal, config)?),
            #[cfg(feature = "tdc")]
            LawGains::Tdc(g) => Laws::Tdc(Tdc::new(g.parse()?, nominal, config)?),
            #[cfg(feature = "ctc")]
            LawGains::Ctc(g) => Laws::Ctc(Ctc::new(g.parse()?, nominal, config)?),
            #[cfg(feature = "pid")]
            LawGains::Pid(g) => Laws::Pid(Pid::new(g.parse()?, nominal, config)?),
            #[allow(unreachable_patterns)] // reachable when a law's feature is off
            _ => return Err(BuildError::Unsupported(GainError { parameter: "law", joint: None, reason: "this law was left out of this build (cargo features mstfltdc, stsmc, tdc, ctc, pid)" })),
        })
    }

    /// One step, statically dispatched to the law (so that the law's step inlines into
    /// [`step_n`], as in a Rust caller).
    ///
    /// # Safety
    /// As [`step_n`].
    unsafe fn step(&mut self, a: &StepArgs<T>) -> MstflStatus {
        // SAFETY: forwarded contract.
        unsafe {
            match self {
                #[cfg(feature = "mstfltdc")]
                Laws::Mstfltdc(c) => step_n(c, a),
                #[cfg(feature = "stsmc")]
                Laws::Stsmc(c) => step_n(c, a),
                #[cfg(feature = "tdc")]
                Laws::Tdc(c) => step_n(c, a),
                #[cfg(feature = "ctc")]
                Laws::Ctc(c) => step_n(c, a),
                #[cfg(feature = "pid")]
                Laws::Pid(c) => step_n(c, a),
            }
        }
    }

    fn control(&mut self) -> &mut dyn Control<T, N> {
        match self {
            #[cfg(feature = "mstfltdc")]
            Laws::Mstfltdc(c) => c,
            #[cfg(feature = "stsmc")]
            Laws::Stsmc(c) => c,
            #[cfg(feature = "tdc")]
            Laws::Tdc(c) => c,
            #[cfg(feature = "ctc")]
            Laws::Ctc(c) => c,
            #[cfg(feature = "pid")]
            Laws::Pid(c) => c,
        }
    }
}

/// Why a controller could not be built.
pub(crate) enum BuildError {
    Gain(GainError),
    Unsupported(GainError),
    JointCount,
}

impl From<GainError> for BuildError {
    fn from(e: GainError) -> Self {
        BuildError::Gain(e)
    }
}

/// Raw, validated (non-null, aligned, `n` long) step arguments.
pub(crate) struct StepArgs<T> {
    pub q: *const T,
    pub qd: *const T,
    pub q_d: *const T,
    pub qd_d: *const T,
    pub qdd_d: *const T,
    pub dt: T,
    pub tau: *mut T,
    pub fault: *mut MstflFault,
    pub terms: *mut MstflOutput<T>,
}

/// One step of a controller with `N` joints: reads the inputs, steps, writes the outputs.
///
/// Not inlined: each joint count gets its own stack frame (inlined into the dispatch, the
/// frame would be the largest count's whatever the controller's).
///
/// # Safety
/// Every pointer of `a` is valid for `N` elements (`fault`, `terms` for one, or NULL).
#[inline(never)]
unsafe fn step_n<T: Real, const N: usize, C: Control<T, N>>(c: &mut C, a: &StepArgs<T>) -> MstflStatus {
    // SAFETY (all reads): the caller checked the pointers for null, alignment and length `N`.
    let read = |p: *const T| SVector::<T, N>::from_fn(|i, _| unsafe { p.add(i).read() });
    let meas = Measurement { q: read(a.q), qd: read(a.qd) };
    let reference = Reference { q: read(a.q_d), qd: read(a.qd_d), qdd: read(a.qdd_d) };
    let mut out = Output::zeros();
    let (status, tau, fault) = match c.step_into(&meas, &reference, a.dt, &mut out) {
        Ok(()) => match out.event {
            None => (MSTFL_STATUS_OK, out.tau, MstflFault::NONE),
            Some(f) => (MSTFL_STATUS_EVENT, out.tau, MstflFault::from_core(f)),
        },
        Err(e) => {
            out = Output::zeros();
            out.tau = e.tau;
            (MSTFL_STATUS_FAULT, e.tau, MstflFault::from_core(e.fault))
        }
    };
    for i in 0..N {
        // SAFETY: `tau` is valid for `N` writes (checked by the caller).
        unsafe { a.tau.add(i).write(tau[i]) };
    }
    if !a.fault.is_null() {
        // SAFETY: non-null and aligned (checked by the caller).
        unsafe { a.fault.write(fault) };
    }
    if !a.terms.is_null() {
        let mut o = MstflOutput { n_joints: N as u32, terms: [[T::zero(); MSTFL_MAX_JOINTS]; MSTFL_TERM_COUNT], tau: [T::zero(); MSTFL_MAX_JOINTS] };
        for (k, term) in out.terms().iter().enumerate() {
            for i in 0..N {
                o.terms[k][i] = term[i];
            }
        }
        for i in 0..N {
            o.tau[i] = tau[i];
        }
        // SAFETY: non-null and aligned (checked by the caller).
        unsafe { a.terms.write(o) };
    }
    status
}

macro_rules! joints {
    ($($n:literal => $v:ident : $feat:literal),* $(,)?) => {
        /// A controller of any supported joint count and nominal.
        // The caller's storage holds the largest variant whatever the joint count, so boxing
        // the large ones would save nothing (and there is no heap).
        #[allow(clippy::large_enum_variant)]
        enum Inner<T: Real> {
            $(#[cfg(feature = $feat)] $v(Laws<T, $n, mstfl_core::ConstantInertia<T, $n>>),)*
            #[cfg(feature = "rnea")]
            Srex(Laws<T, 7, srex_model::RneaNominal<T, 7>>),
        }

        impl<T: Real> Inner<T> {
            fn build(n: usize, gains: LawGains<'_, T>, config: &MstflConfig<T>, nominal: &MstflNominal<T>) -> Result<Self, BuildError> {
                match nominal.kind {
                    MSTFL_NOMINAL_CONSTANT_INERTIA => match n {
                        $(#[cfg(feature = $feat)] $n => Ok(Inner::$v(Laws::build(gains, config, nominal.constant::<$n>()?)?)),)*
                        #[allow(unreachable_patterns)] // reachable when a joints-N feature is off
                        1..=MSTFL_MAX_JOINTS => Err(BuildError::Unsupported(GainError { parameter: "n_joints", joint: None, reason: "this joint count was left out of this build (cargo features joints-N)" })),
                        _ => Err(BuildError::JointCount),
                    },
                    MSTFL_NOMINAL_SREX_RNEA => Self::srex(n, gains, config),
                    _ => Err(BuildError::Gain(GainError { parameter: "nominal.kind", joint: None, reason: "must be MSTFL_NOMINAL_CONSTANT_INERTIA (0) or MSTFL_NOMINAL_SREX_RNEA (1)" })),
                }
            }

            /// Runs `f` on the controller as a `dyn Control<T, N>` for its `N`.
            fn step(&mut self, a: &StepArgs<T>) -> MstflStatus {
                // SAFETY: `a` was validated against this controller's joint count.
                match self {
                    $(#[cfg(feature = $feat)] Inner::$v(l) => unsafe { l.step(a) },)*
                    #[cfg(feature = "rnea")]
                    Inner::Srex(l) => unsafe { l.step(a) },
                }
            }

            fn reset(&mut self) {
                match self {
                    $(#[cfg(feature = $feat)] Inner::$v(l) => l.control().reset(),)*
                    #[cfg(feature = "rnea")]
                    Inner::Srex(l) => l.control().reset(),
                }
            }

            fn fault(&mut self) -> Option<mstfl_core::Fault> {
                match self {
                    $(#[cfg(feature = $feat)] Inner::$v(l) => l.control().fault(),)*
                    #[cfg(feature = "rnea")]
                    Inner::Srex(l) => l.control().fault(),
                }
            }
        }
    };
}

joints!(
    1 => J1: "joints-1",
    2 => J2: "joints-2",
    3 => J3: "joints-3",
    4 => J4: "joints-4",
    5 => J5: "joints-5",
    6 => J6: "joints-6",
    7 => J7: "joints-7",
    8 => J8: "joints-8",
    9 => J9: "joints-9",
    10 => J10: "joints-10",
    11 => J11: "joints-11",
    12 => J12: "joints-12",
    13 => J13: "joints-13",
    14 => J14: "joints-14",
    15 => J15: "joints-15",
    16 => J16: "joints-16",
);

// `joints!` must list exactly 1..=MSTFL_MAX_JOINTS.
const _: () = assert!(MSTFL_MAX_JOINTS == 16);

impl<T: Real> Inner<T> {
    #[cfg(feature = "rnea")]
    fn srex(n: usize, gains: LawGains<'_, T>, config: &MstflConfig<T>) -> Result<Self, BuildError> {
        if n != 7 {
            return Err(BuildError::Unsupported(GainError { parameter: "nominal.kind", joint: None, reason: "the SREx RNEA nominal needs 7 joints" }));
        }
        let model = srex_model::srex(&srex_model::SrexParams::default()).cast::<T>();
        Ok(Inner::Srex(Laws::build(gains, config, srex_model::RneaNominal::new(model))?))
    }

    #[cfg(not(feature = "rnea"))]
    fn srex(_n: usize, _gains: LawGains<'_, T>, _config: &MstflConfig<T>) -> Result<Self, BuildError> {
        Err(BuildError::Unsupported(GainError { parameter: "nominal.kind", joint: None, reason: "this library was built without the rnea feature" }))
    }
}

/// What lives in the caller's storage. `magic` first, at offset 0, so that a handle can be
/// recognised before anything else is read.
#[repr(C)]
pub(crate) struct Handle<T: Real> {
    magic: u32,
    n: u32,
    law: u32,
    nominal: u32,
    inner: Inner<T>,
}

/// An MSTFL controller in `float`, in caller-owned storage (`MSTFL_CONTROLLER_F32_SIZE`
/// bytes aligned to `MSTFL_CONTROLLER_F32_ALIGN`). Opaque: use it only through the
/// `mstfl_f32_*` functions.
#[allow(dead_code)] // only ever reached through a cast of the storage pointer
pub struct MstflControllerF32(Handle<f32>);
/// An MSTFL controller in `double`, in caller-owned storage (`MSTFL_CONTROLLER_F64_SIZE`
/// bytes aligned to `MSTFL_CONTROLLER_F64_ALIGN`). Opaque: use it only through the
/// `mstfl_f64_*` functions.
#[allow(dead_code)] // only ever reached through a cast of the storage pointer
pub struct MstflControllerF64(Handle<f64>);

/// Bytes of storage a `float` controller needs (any joint count, any law, either nominal, on
/// every supported target; `const`-asserted against the real size at build time).
pub const MSTFL_CONTROLLER_F32_SIZE: usize = 7168;
/// Alignment of the storage of a `float` controller, bytes.
pub const MSTFL_CONTROLLER_F32_ALIGN: usize = 16;
/// Bytes of storage a `double` controller needs (see `MSTFL_CONTROLLER_F32_SIZE`).
pub const MSTFL_CONTROLLER_F64_SIZE: usize = 12800;
/// Alignment of the storage of a `double` controller, bytes.
pub const MSTFL_CONTROLLER_F64_ALIGN: usize = 16;

const _: () = {
    assert!(core::mem::size_of::<MstflControllerF32>() <= MSTFL_CONTROLLER_F32_SIZE);
    assert!(core::mem::align_of::<MstflControllerF32>() <= MSTFL_CONTROLLER_F32_ALIGN);
    assert!(core::mem::size_of::<MstflControllerF64>() <= MSTFL_CONTROLLER_F64_SIZE);
    assert!(core::mem::align_of::<MstflControllerF64>() <= MSTFL_CONTROLLER_F64_ALIGN);
};

/// The real size of a controller on this target (tests and docs report it).
pub const fn real_size<T: Real>() -> (usize, usize) {
    (core::mem::size_of::<Handle<T>>(), core::mem::align_of::<Handle<T>>())
}

/// Maps a controller type to its scalar and declared storage size.
pub(crate) trait Ctl {
    type T: Real;
    const SIZE: usize;
    const ALIGN: usize;
}
impl Ctl for MstflControllerF32 {
    type T = f32;
    const SIZE: usize = MSTFL_CONTROLLER_F32_SIZE;
    const ALIGN: usize = MSTFL_CONTROLLER_F32_ALIGN;
}
impl Ctl for MstflControllerF64 {
    type T = f64;
    const SIZE: usize = MSTFL_CONTROLLER_F64_SIZE;
    const ALIGN: usize = MSTFL_CONTROLLER_F64_ALIGN;
}

fn err_out(err: *mut MstflGainError, e: &GainError) {
    if !err.is_null() && err.is_aligned() {
        // SAFETY: non-null and aligned; the caller promises it is writable.
        unsafe { err.write(MstflGainError::from_core(e)) };
    }
}

/// Builds a controller in `storage`.
///
/// # Safety
/// `storage` is valid for `storage_size` writable bytes; the other pointers are NULL or
/// point at valid objects of their type.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn create<C: Ctl>(
    storage: *mut core::ffi::c_void,
    storage_size: usize,
    n_joints: usize,
    gains: LawGains<'_, C::T>,
    config: *const MstflConfig<C::T>,
    nominal: *const MstflNominal<C::T>,
    out: *mut *mut C,
    err: *mut MstflGainError,
) -> MstflStatus {
    if storage.is_null() || config.is_null() || nominal.is_null() || out.is_null() {
        return MSTFL_STATUS_NULL_POINTER;
    }
    if (storage as usize) % C::ALIGN != 0 || !config.is_aligned() || !nominal.is_aligned() || !out.is_aligned() || (!err.is_null() && !err.is_aligned()) {
        return MSTFL_STATUS_MISALIGNED;
    }
    if storage_size < C::SIZE {
        return MSTFL_STATUS_STORAGE_TOO_SMALL;
    }
    if !(1..=MSTFL_MAX_JOINTS).contains(&n_joints) {
        return MSTFL_STATUS_BAD_JOINT_COUNT;
    }
    // SAFETY: non-null and aligned; the caller promises valid objects.
    let (config, nominal) = unsafe { (&*config, &*nominal) };
    let law = gains.code();
    let inner = match Inner::build(n_joints, gains, config, nominal) {
        Ok(i) => i,
        Err(BuildError::Gain(e)) => {
            err_out(err, &e);
            return MSTFL_STATUS_INVALID_PARAMETER;
        }
        Err(BuildError::Unsupported(e)) => {
            err_out(err, &e);
            return MSTFL_STATUS_UNSUPPORTED;
        }
        Err(BuildError::JointCount) => return MSTFL_STATUS_BAD_JOINT_COUNT,
    };
    let handle = Handle { magic: C::T::MAGIC, n: n_joints as u32, law, nominal: nominal.kind, inner };
    let p = storage as *mut Handle<C::T>;
    // SAFETY: `storage` is aligned to C::ALIGN ≥ align_of::<Handle>() and holds at least
    // C::SIZE ≥ size_of::<Handle>() bytes (const-asserted above). The previous content is
    // not dropped: it is plain bytes to us (a controller owns no resources).
    unsafe {
        p.write(handle);
        out.write(storage as *mut C);
    }
    MSTFL_STATUS_OK
}

/// The live handle behind `ctl`, or the status to return.
///
/// # Safety
/// `ctl` is NULL or points at `C::SIZE` readable bytes (the storage given to `create`).
pub(crate) unsafe fn handle<'a, C: Ctl>(ctl: *const C) -> Result<&'a Handle<C::T>, MstflStatus> {
    if ctl.is_null() {
        return Err(MSTFL_STATUS_NULL_POINTER);
    }
    if (ctl as usize) % C::ALIGN != 0 {
        return Err(MSTFL_STATUS_MISALIGNED);
    }
    // SAFETY: aligned and, by the contract, readable; the tag is read before anything else.
    if unsafe { (ctl as *const u32).read() } != C::T::MAGIC {
        return Err(MSTFL_STATUS_NOT_A_CONTROLLER);
    }
    // SAFETY: the tag says `create` wrote a handle of this scalar type there.
    Ok(unsafe { &*(ctl as *const Handle<C::T>) })
}

/// The mutable version of [`handle`].
///
/// # Safety
/// As [`handle`], writable, and not used concurrently from another thread.
pub(crate) unsafe fn handle_mut<'a, C: Ctl>(ctl: *mut C) -> Result<&'a mut Handle<C::T>, MstflStatus> {
    // SAFETY: forwarded contract.
    unsafe { handle::<C>(ctl)? };
    // SAFETY: as above, with exclusive access promised by the caller.
    Ok(unsafe { &mut *(ctl as *mut Handle<C::T>) })
}

fn checked<T>(p: *const T) -> Result<(), MstflStatus> {
    if p.is_null() {
        Err(MSTFL_STATUS_NULL_POINTER)
    } else if !p.is_aligned() {
        Err(MSTFL_STATUS_MISALIGNED)
    } else {
        Ok(())
    }
}

fn optional<T>(p: *const T) -> Result<(), MstflStatus> {
    if !p.is_null() && !p.is_aligned() { Err(MSTFL_STATUS_MISALIGNED) } else { Ok(()) }
}

/// One step.
///
/// # Safety
/// See the exported `mstfl_f*_step`.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn step<C: Ctl>(
    ctl: *mut C,
    n: usize,
    q: *const C::T,
    qd: *const C::T,
    q_d: *const C::T,
    qd_d: *const C::T,
    qdd_d: *const C::T,
    dt: C::T,
    tau: *mut C::T,
    fault: *mut MstflFault,
    terms: *mut MstflOutput<C::T>,
) -> MstflStatus {
    // SAFETY: forwarded contract.
    let h = match unsafe { handle_mut(ctl) } {
        Ok(h) => h,
        Err(s) => return s,
    };
    let check = || -> Result<(), MstflStatus> {
        for p in [q, qd, q_d, qd_d, qdd_d, tau as *const C::T] {
            checked(p)?;
        }
        optional(fault)?;
        optional(terms)?;
        if n != h.n as usize {
            return Err(MSTFL_STATUS_BAD_LENGTH);
        }
        Ok(())
    };
    if let Err(s) = check() {
        return s;
    }
    h.inner.step(&StepArgs { q, qd, q_d, qd_d, qdd_d, dt, tau, fault, terms })
}

/// Clears all state (TDE history, integrals, rate-limit memory, fault latch).
///
/// # Safety
/// See the exported `mstfl_f*_reset`.
pub(crate) unsafe fn reset<C: Ctl>(ctl: *mut C) -> MstflStatus {
    // SAFETY: forwarded contract.
    match unsafe { handle_mut(ctl) } {
        Ok(h) => {
            h.inner.reset();
            MSTFL_STATUS_OK
        }
        Err(s) => s,
    }
}

/// The latched fault.
///
/// # Safety
/// See the exported `mstfl_f*_fault`.
pub(crate) unsafe fn latched<C: Ctl>(ctl: *mut C, fault: *mut MstflFault) -> MstflStatus {
    // SAFETY: forwarded contract.
    let h = match unsafe { handle_mut(ctl) } {
        Ok(h) => h,
        Err(s) => return s,
    };
    if let Err(s) = optional(fault) {
        return s;
    }
    let (status, f) = match h.inner.fault() {
        None => (MSTFL_STATUS_OK, MstflFault::NONE),
        Some(f) => (MSTFL_STATUS_FAULT, MstflFault::from_core(f)),
    };
    if !fault.is_null() {
        // SAFETY: non-null, aligned, writable by contract.
        unsafe { fault.write(f) };
    }
    status
}

/// Ends the controller's life: clears the tag, so that later calls return
/// `MSTFL_STATUS_NOT_A_CONTROLLER`.
///
/// # Safety
/// See the exported `mstfl_f*_destroy`.
pub(crate) unsafe fn destroy<C: Ctl>(ctl: *mut C) -> MstflStatus {
    // SAFETY: forwarded contract.
    match unsafe { handle_mut(ctl) } {
        Ok(h) => {
            // Nothing to drop (no heap, no resources); poison the tag.
            h.magic = 0;
            MSTFL_STATUS_OK
        }
        Err(s) => s,
    }
}

/// Joint count, law and nominal codes.
pub(crate) unsafe fn info<C: Ctl>(ctl: *const C) -> Option<(u32, u32, u32)> {
    // SAFETY: forwarded contract.
    unsafe { handle(ctl) }.ok().map(|h| (h.n, h.law, h.nominal))
}
