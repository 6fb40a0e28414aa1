//! The expected output of `examples/c-host` for its f64 part, from the Rust API (mstfl-core
//! directly, not the C ABI): replays the firmware's recorded trajectory
//! (`examples/firmware-cortex-m/vectors/vectors.bin`, f32 inputs widened to f64) through
//! every law in f64 with the model-free nominal, with the set-up of `examples/c-common/demo.h`
//! and the firmware's policy (on a fault: apply the safe torque, reset), and prints one line
//! per step: `f64-<LAW> <k> ok|fault:<Signal>:<joint|->:<Kind> <16 hex digits per torque>`.
//!
//! `cargo run --release -p mstfl-c --example expected_f64 -- VECTORS > expected_f64.txt`

use mstfl_core::{Config, ConstantInertia, Control, Ctc, Limits, Measurement, MstflGains, Mstfltdc, PdGains, Pid, PidGains, Reference, Stsmc, StsmcGains, Tdc};
use nalgebra::SVector;
use std::fmt::Write as _;
use std::io::Write as _;

const N: usize = 7;
// The set-up of examples/c-common/demo.h (the Rust firmware's fw-common constants), as f32
// values widened to f64, as the C side does.
const M_BAR: [f32; N] = [0.96, 0.8, 0.64, 0.4, 0.24, 0.16, 0.08];
const TAU_MAX: [f32; N] = [14.0, 10.0, 7.0, 5.0, 3.0, 2.0, 1.0];
const TAU_RATE_MAX: [f32; N] = [4000.0, 4000.0, 3000.0, 2000.0, 1500.0, 1000.0, 600.0];

fn widen(a: [f32; N]) -> SVector<f64, N> {
    SVector::from_fn(|i, _| a[i] as f64)
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: expected_f64 VECTORS");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert!(bytes.len() >= 20 && &bytes[..4] == b"MSTV" && u32_at(&bytes, 4) == 1 && u32_at(&bytes, 12) == N as u32, "{path}: not a version-1, 7-joint vector file");
    let steps = u32_at(&bytes, 8) as usize;
    let dt = f32::from_bits(u32_at(&bytes, 16)) as f64;
    let body = &bytes[20..];
    assert_eq!(body.len(), steps * 5 * N * 4, "{path}: length does not match the step count");
    let get = |k: usize, j: usize| SVector::<f64, N>::from_fn(|i, _| f32::from_bits(u32_at(body, ((k * 5 + j) * N + i) * 4)) as f64);

    let config = Config::<f64, N> {
        limits: Limits { tau_max: widen(TAU_MAX), tau_rate_max: widen(TAU_RATE_MAX), ..Limits::default() },
        ..Config::default()
    };
    let nominal = ConstantInertia::new(widen(M_BAR)).unwrap();
    let pid = PidGains::new(SVector::repeat(60.0), SVector::repeat(5.0), SVector::repeat(4.0)).unwrap();
    let mut laws: Vec<(&str, Box<dyn Control<f64, N>>)> = vec![
        ("MSTFLTDC", Box::new(Mstfltdc::new(MstflGains::paper(), nominal, config).unwrap())),
        ("STSMC", Box::new(Stsmc::new(StsmcGains::paper(), nominal, config).unwrap())),
        ("TDC", Box::new(Tdc::new(PdGains::default(), nominal, config).unwrap())),
        ("CTC", Box::new(Ctc::new(PdGains::default(), nominal, config).unwrap())),
        ("PID", Box::new(Pid::new(pid, nominal, config).unwrap())),
    ];
    let mut out = String::new();
    for (name, ctl) in &mut laws {
        for k in 0..steps {
            let meas = Measurement { q: get(k, 0), qd: get(k, 1) };
            let reference = Reference { q: get(k, 2), qd: get(k, 3), qdd: get(k, 4) };
            let (status, tau) = match ctl.step(&meas, &reference, dt) {
                Ok(o) => ("ok".to_string(), o.tau),
                Err(e) => {
                    ctl.reset();
                    let j = e.fault.joint.map_or("-".to_string(), |j| j.to_string());
                    (format!("fault:{:?}:{j}:{:?}", e.fault.signal, e.fault.kind), e.tau)
                }
            };
            write!(out, "f64-{name} {k} {status}").unwrap();
            for t in tau.iter() {
                write!(out, " {:016x}", t.to_bits()).unwrap();
            }
            out.push('\n');
        }
    }
    std::io::stdout().write_all(out.as_bytes()).unwrap();
}
