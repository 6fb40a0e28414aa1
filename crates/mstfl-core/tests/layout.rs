//! The documented memory layout of the step's inputs (`#[repr(C)]`, no padding): callers
//! (the Python bindings' `step_packed`, a C caller) lay out their buffers to match it.

use core::mem::{align_of, offset_of, size_of};
use mstfl_core::{Measurement, Reference};

fn check<T: nalgebra::RealField + Copy, const N: usize>() {
    let t = size_of::<T>();
    assert_eq!(size_of::<Measurement<T, N>>(), 2 * N * t);
    assert_eq!(offset_of!(Measurement<T, N>, q), 0);
    assert_eq!(offset_of!(Measurement<T, N>, qd), N * t);
    assert_eq!(align_of::<Measurement<T, N>>(), align_of::<T>());
    assert_eq!(size_of::<Reference<T, N>>(), 3 * N * t);
    assert_eq!(offset_of!(Reference<T, N>, q), 0);
    assert_eq!(offset_of!(Reference<T, N>, qd), N * t);
    assert_eq!(offset_of!(Reference<T, N>, qdd), 2 * N * t);
    assert_eq!(align_of::<Reference<T, N>>(), align_of::<T>());
}

#[test]
fn measurement_and_reference_are_their_rows_in_order_without_padding() {
    check::<f64, 1>();
    check::<f64, 7>();
    check::<f64, 16>();
    check::<f32, 3>();
    check::<f32, 7>();
}

#[test]
fn a_measurement_read_from_rows_is_the_rows() {
    // Rows q, qd of a (2, 7) buffer read as one Measurement: the same values as built field by
    // field (what `step_packed` relies on).
    let rows: [[f64; 7]; 2] = core::array::from_fn(|r| core::array::from_fn(|i| (10 * r + i) as f64 + 0.5));
    // SAFETY: `[[f64; 7]; 2]` and `Measurement<f64, 7>` have the same size and alignment (checked
    // above) and every bit pattern is a valid f64.
    let m: Measurement<f64, 7> = unsafe { core::mem::transmute(rows) };
    assert_eq!(m.q.as_slice(), &rows[0]);
    assert_eq!(m.qd.as_slice(), &rows[1]);
}
