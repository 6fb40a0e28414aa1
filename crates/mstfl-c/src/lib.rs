#![doc = include_str!("../README.md")]
#![no_std]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

#[cfg(feature = "std")]
extern crate std;

#[cfg(not(any(feature = "mstfltdc", feature = "stsmc", feature = "tdc", feature = "ctc", feature = "pid")))]
compile_error!("mstfl-c needs at least one law: enable `mstfltdc`, `stsmc`, `tdc`, `ctc` or `pid` (the default `all-laws` enables all five)");

#[cfg(not(any(feature = "rnea", feature = "joints-1", feature = "joints-2", feature = "joints-3", feature = "joints-4", feature = "joints-5", feature = "joints-6", feature = "joints-7", feature = "joints-8", feature = "joints-9", feature = "joints-10", feature = "joints-11", feature = "joints-12", feature = "joints-13", feature = "joints-14", feature = "joints-15", feature = "joints-16")))]
compile_error!("mstfl-c needs at least one controller kind: enable `rnea` or a `joints-N` feature (the default `all-joints` enables all sixteen)");

mod check;
mod config;
mod controller;
#[cfg(feature = "f32")]
mod ffi_f32;
#[cfg(feature = "f64")]
mod ffi_f64;
mod params;
mod status;

pub use check::{MstflCondition, MstflGainCheckInput, MstflGainReport, MstflLyapunov, MstflTdeCheckInput, MstflTdeReport};
pub use config::{
    MstflConfig, MstflLimits, MstflMstfltdcGains, MstflNominal, MstflPdGains, MstflPidGains, Real, MstflStsmcGains, MstflSupervision, MSTFL_NOMINAL_CONSTANT_INERTIA,
    MSTFL_NOMINAL_SREX_RNEA, MSTFL_SAFE_TORQUE_HOLD_GRAVITY, MSTFL_SAFE_TORQUE_ZERO, MSTFL_TDE_VELOCITY_POSITION_DIFFERENCE,
    MSTFL_TDE_VELOCITY_SAMPLED,
};
pub use controller::*;
#[cfg(feature = "f32")]
pub use ffi_f32::*;
#[cfg(feature = "f64")]
pub use ffi_f64::*;
pub use params::*;
pub use status::*;

/// Largest joint count a controller can have. mstfl-core is generic over the joint count
/// `N` at compile time; the ABI instantiates `N = 1..=16` and picks one at run time, and the
/// caller's storage must hold the largest. 16 covers every arm in sight (SREx 7, a
/// bimanual 2×7 pair in one controller) while keeping the storage (`MSTFL_CONTROLLER_*_SIZE`)
/// and the code size (every law is instantiated per `N`) bounded.
pub const MSTFL_MAX_JOINTS: usize = 16;

/// Version of this ABI (structure layouts and function signatures); bumped on any change.
pub const MSTFL_ABI_VERSION: u32 = 1;

/// The ABI version the library was built with (`MSTFL_ABI_VERSION`); compare it with the
/// header's to detect a header/library mismatch.
#[unsafe(no_mangle)]
pub extern "C" fn mstfl_abi_version() -> u32 {
    MSTFL_ABI_VERSION
}

/// Runs `f`, turning a panic into `MSTFL_STATUS_PANIC` (std builds; without std a panic
/// goes to the panic handler). Panics are meant to be unreachable: this is the last line of
/// defence, not error handling.
#[inline(always)]
fn guard<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    #[cfg(feature = "std")]
    {
        std::panic::catch_unwind(core::panic::AssertUnwindSafe(f)).unwrap_or(on_panic)
    }
    #[cfg(not(feature = "std"))]
    {
        let _ = on_panic;
        f()
    }
}

/// The panic handler of no_std builds with the `panic-handler` feature (a C firmware linking
/// the staticlib). Panics are unreachable by construction (every argument is checked before
/// use); should one happen anyway, a permanently undefined instruction raises a HardFault on
/// Cortex-M, which the firmware's fault handler and watchdog deal with.
#[cfg(all(feature = "panic-handler", not(feature = "std"), not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        #[cfg(target_arch = "arm")]
        // SAFETY: `udf` only raises the undefined-instruction fault.
        unsafe {
            core::arch::asm!("udf #0", options(nomem, nostack))
        };
        core::hint::spin_loop();
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::guard;
    use crate::{MSTFL_STATUS_OK, MSTFL_STATUS_PANIC, MstflStatus};

    /// The last line of defence works in the profile the host libraries are built with
    /// (unwinding, not `panic = "abort"`): a panic inside a guarded entry point becomes
    /// `MSTFL_STATUS_PANIC` instead of unwinding into C (undefined behaviour) or aborting.
    #[test]
    fn a_panic_inside_an_entry_point_becomes_the_panic_status() {
        let hook = std::panic::take_hook();
        std::panic::set_hook(std::boxed::Box::new(|_| {})); // keep the expected panic's message out of the test log
        let caught = guard(MSTFL_STATUS_PANIC, || -> MstflStatus { panic!("injected") });
        let indexed = guard(MSTFL_STATUS_PANIC, || -> MstflStatus {
            let v: [i32; 2] = [MSTFL_STATUS_OK, MSTFL_STATUS_OK];
            v[std::hint::black_box(5)] // an out-of-bounds index: the panic a bug would cause
        });
        std::panic::set_hook(hook);
        assert_eq!(caught, MSTFL_STATUS_PANIC);
        assert_eq!(indexed, MSTFL_STATUS_PANIC);
        assert_eq!(guard(MSTFL_STATUS_PANIC, || MSTFL_STATUS_OK), MSTFL_STATUS_OK, "a normal return passes through");
    }
}
