//! Regression pins: the exact bit patterns (`to_bits`) of the controllers' outputs on a
//! fixed closed-loop run, recorded before the step was restructured for speed. A
//! performance change to the core must leave every bit of every law's output unchanged
//! (the paper reproduction and the firmware's f32 test vectors depend on it).
//!
//! The run is a 7-joint double integrator (true inertia ≠ nominal, a sinusoidal
//! disturbance) started far from the reference, so the reaching law visits all three of its
//! regimes (`Q = δ`, the transition, `Q = 1`); a second configuration adds torque
//! saturation, a rate limit and the TDE low-pass.

use mstfl_core::{Config, ConstantInertia, Control, Ctc, Limits, Measurement, MstflGains, Mstfltdc, Output, PdGains, Pid, PidGains, Reference, Stsmc, StsmcGains, Tdc};
use nalgebra::{RealField, SVector};

const N: usize = 7;

/// FNV-1a over the bit patterns of every entry of every field.
struct Fold(u64);

impl Fold {
    fn bits(&mut self, b: u64) {
        for k in 0..8 {
            self.0 ^= (b >> (8 * k)) & 0xff;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

trait Bits: RealField + Copy {
    fn bits(self) -> u64;
    fn lit(x: f64) -> Self;
    fn to_f64(self) -> f64;
}
impl Bits for f64 {
    fn bits(self) -> u64 {
        self.to_bits()
    }
    fn lit(x: f64) -> Self {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
}
impl Bits for f32 {
    fn bits(self) -> u64 {
        self.to_bits() as u64
    }
    fn lit(x: f64) -> Self {
        x as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
}

fn fold_output<T: Bits>(h: &mut Fold, o: &Output<T, N>) {
    for v in [&o.s, &o.reaching, &o.h_hat, &o.equivalent, &o.switching, &o.integral, &o.v, &o.tau_unsat, &o.tau] {
        for x in v.iter() {
            h.bits(x.bits());
        }
    }
}

/// Runs `steps` closed-loop steps (plant in f64, controller in `T`) and returns the hash of
/// every output and the bits of the last torque.
fn run<T: Bits>(ctl: &mut dyn Control<T, N>, steps: usize) -> (u64, [u64; N], Visits) {
    let dt = mstfl_core::PAPER_SAMPLE_PERIOD_S;
    let inertia = [0.9, 0.7, 0.5, 0.4, 0.3, 0.2, 0.1];
    let mut q = SVector::<f64, N>::from_fn(|i, _| 1.0 - 0.3 * i as f64);
    let mut qd = SVector::<f64, N>::from_fn(|i, _| 2.0 * (i as f64 - 3.0) + 0.5);
    let mut h = Fold(0xcbf2_9ce4_8422_2325);
    let mut last = [0u64; N];
    let mut visits = Visits::default();
    let mut held = Output::zeros();
    for k in 0..steps {
        let t = k as f64 * dt;
        let r = Reference {
            q: SVector::from_fn(|i, _| T::lit(0.4 * (t + i as f64).sin())),
            qd: SVector::from_fn(|i, _| T::lit(0.4 * (t + i as f64).cos())),
            qdd: SVector::from_fn(|i, _| T::lit(-0.4 * (t + i as f64).sin())),
        };
        let m = Measurement { q: q.map(T::lit), qd: qd.map(T::lit) };
        // Odd steps go through `step_into`, into storage still holding the previous step's
        // breakdown: both entry points must give the same bits, and `step_into` must
        // overwrite every field.
        if k % 2 == 0 {
            held = ctl.step(&m, &r, T::lit(dt)).expect("the run must not fault");
        } else {
            ctl.step_into(&m, &r, T::lit(dt), &mut held).expect("the run must not fault");
        }
        let o = held;
        fold_output(&mut h, &o);
        for i in 0..N {
            let r = o.reaching[i].to_f64();
            match () {
                _ if r == 1.0 => visits.flat += 1,
                _ if r == 0.5 || r == T::lit(0.3).to_f64() => visits.floor += 1,
                _ => visits.transition += 1,
            }
        }
        visits.saturated += usize::from(o.tau != o.tau_unsat);
        for i in 0..N {
            last[i] = o.tau[i].bits();
            let acc = (o.tau[i].to_f64() + 0.5 * (3.0 * t).sin() - 0.8) / inertia[i];
            qd[i] += acc * dt;
            q[i] += qd[i] * dt;
        }
    }
    (h.0, last, visits)
}

/// How often the run visited each regime of the reaching law (joint-samples) and saturated.
#[derive(Debug, Default)]
struct Visits {
    flat: usize,
    transition: usize,
    floor: usize,
    saturated: usize,
}

fn nominal<T: Bits>() -> ConstantInertia<T, N> {
    ConstantInertia::new(SVector::from_fn(|i, _| T::lit(0.6 - 0.07 * i as f64))).unwrap()
}

fn configs<T: Bits>() -> [Config<T, N>; 2] {
    // The pins were recorded with the law alone (no rate limit, no supervision over time).
    let plain = Config::law_only();
    let limited = Config {
        limits: Limits { tau_max: SVector::repeat(T::lit(6.0)), tau_rate_max: SVector::repeat(T::lit(4000.0)), ..Limits::with_tau_max(SVector::repeat(T::lit(6.0))) },
        tde_cutoff_hz: T::lit(80.0),
        ..Config::law_only()
    };
    [plain, limited]
}

/// `(law, config index, hash, last τ bits)` for every law and both configurations.
fn all<T: Bits>() -> Vec<(&'static str, usize, u64, [u64; N])> {
    let mut rows = Vec::new();
    for (ci, cfg) in configs::<T>().into_iter().enumerate() {
        let mut ctls: Vec<Box<dyn Control<T, N>>> = vec![
            Box::new(Mstfltdc::new(MstflGains::paper(), nominal::<T>(), cfg).unwrap()),
            Box::new(Mstfltdc::new(MstflGains::uniform(T::lit(3.2), T::lit(10.0), T::lit(2.0), T::lit(0.3), T::lit(20.0), T::lit(1.5)).unwrap(), nominal::<T>(), cfg).unwrap()),
            Box::new(Stsmc::new(StsmcGains::paper(), nominal::<T>(), cfg).unwrap()),
            Box::new(Tdc::new(PdGains::default(), nominal::<T>(), cfg).unwrap()),
            Box::new(Ctc::new(PdGains::default(), nominal::<T>(), cfg).unwrap()),
            Box::new(Pid::new(PidGains::new(SVector::repeat(T::lit(40.0)), SVector::repeat(T::lit(5.0)), SVector::repeat(T::lit(4.0))).unwrap(), nominal::<T>(), cfg).unwrap()),
        ];
        for (li, c) in ctls.iter_mut().enumerate() {
            let (hash, last, visits) = run(c.as_mut(), 4000);
            println!("{} config {ci}: {visits:?}", c.name());
            if li == 0 {
                assert!(visits.flat > 0 && visits.transition > 0 && visits.floor > 0, "the run must cover every regime of Q: {visits:?}");
            }
            if li == 1 {
                assert!(visits.transition > 0 && visits.floor > 0, "the powf path must run: {visits:?}");
            }
            if ci == 1 {
                assert!(visits.saturated > 0, "the limited configuration must saturate: {visits:?}");
            }
            rows.push((c.name(), ci, hash, last));
        }
    }
    rows
}

fn check(got: &[(&'static str, usize, u64, [u64; N])], want: &[(u64, [u64; N])]) {
    for g in got {
        let last: Vec<String> = g.3.iter().map(|b| format!("{b:#x}")).collect();
        println!("PIN ({:#018x}, [{}]), // {} config {}", g.2, last.join(", "), g.0, g.1);
    }
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert_eq!((g.2, g.3), *w, "{} (config {}): outputs changed bits; want hash {:#018x}", g.0, g.1, w.0);
    }
}

#[test]
fn f64_outputs_are_bit_identical_to_the_pinned_run() {
    check(&all::<f64>(), &WANT_F64);
}

#[test]
fn f32_outputs_are_bit_identical_to_the_pinned_run() {
    check(&all::<f32>(), &WANT_F32);
}

#[rustfmt::skip]
const WANT_F64: [(u64, [u64; N]); 12] = [
    (0xd3019e3c9fbdd468, [0x3feaa215150598f0, 0x3fe11c37f48bed2a, 0x3fd76c332bdcc643, 0x3fd2ad9086cb3d30, 0x3fd9832acc14e537, 0x3fe1ae0202e936e7, 0x3ff080dc1c8efba3]), // MSTFLTDC config 0
    (0x164db71d9cbd0a85, [0x3feaa641cb2bb8ce, 0x3fe23572bd872f45, 0x3fd4652da6c5e43a, 0x3fd2b2d31303e4ba, 0x3fdcbbb1cb448675, 0x3fdecd28b000e6d9, 0xbf84169334c4ec50]), // MSTFLTDC config 0
    (0xb74b7e24378cd704, [0x3fea1f90ca452a57, 0x3fe1b51b45954736, 0x3fd5fa923219c6d5, 0x3fd4585b0709d165, 0x3fda16ed6bf0f3c1, 0x3fe06b982c7dec4c, 0x3fe02085fdf9dd4c]), // STSMC config 0
    (0x92d5f7964829ded4, [0x3fea338c3f63a2d9, 0x3fe1aa5985105d05, 0x3fd5e7f67df1c9ba, 0x3fd42bc0eba2d569, 0x3fdb2108196a1e35, 0x3fe08a74f50ec4ff, 0x3fe06e333af2a169]), // TDC config 0
    (0x8652ddf63248a4ca, [0x3fe845947a26053d, 0x3fdfe90ead8a3315, 0x3fd31e2339001c44, 0x3fd18e34f72158b7, 0x3fd8c2ba9cf85a81, 0x3fdf13bf2f4b351a, 0x3fdf7cd8223eac11]), // CTC config 0
    (0x97589c0f175d93cc, [0x3fe7227b8e41b106, 0x3fde90d201cdc887, 0x3fd2864072eed178, 0x3fd1852fb270dde1, 0x3fd93e9900ce0c66, 0x3fdfe3173c1b88b0, 0x3fe0239c5d44cc68]), // PID config 0
    (0x929d9e7836913ed6, [0x3feaf318239ee87b, 0x3fe2656c3e4f2035, 0x3fd43e75d1cf525b, 0x3fd588e9dbf0126e, 0x3fd9b37e75dc6dd1, 0x3fdfa0bf8025c9b2, 0x3fe16dddc7bf8cb9]), // MSTFLTDC config 1
    (0xf10beb7b36b37bc1, [0x3fe9d604a73e053b, 0x3fe25f15365b4aff, 0x3fd432acf3ab84d9, 0x3fd599d62e1b591c, 0x3fd9a9ac129d6329, 0x3fe1449bbd385fa9, 0x3fdee76e3f0c027e]), // MSTFLTDC config 1
    (0xd6555afdc8066480, [0x3fea1e862d874627, 0x3fe1b517e4c02826, 0x3fd5fa9255c95023, 0x3fd4585b070e704f, 0x3fda16e03aa95aff, 0x3fe06c77b3d4e845, 0x3fe0207ef0f5e19d]), // STSMC config 1
    (0xdf296e23e306c07e, [0x3fea3456f8d6d0a1, 0x3fe1ab09284022bf, 0x3fd5e91b73233f98, 0x3fd42cd672111328, 0x3fdb220533b11901, 0x3fe08ae07c594d7d, 0x3fe06e7e1c5e96ac]), // TDC config 1
    (0xfe6de0cd05cb05f8, [0x3fe8459486a332e9, 0x3fdfe90ead8a3532, 0x3fd31e2339001c44, 0x3fd18e34f72158b7, 0x3fd8c2ba9cf85a9b, 0x3fdf13bf2f4b3588, 0x3fdf7cd8223eacc6]), // CTC config 1
    (0x618e04eb9af33d14, [0xc018000000000000, 0x3fde953ada1fd8cc, 0x3fd2864072eed178, 0x3fd1852fad9a844f, 0x3fd93e71fd12a0c0, 0x3fdfe30623ff15cc, 0x3fe0239c5d44cc68]), // PID config 1
];
#[rustfmt::skip]
const WANT_F32: [(u64, [u64; N]); 12] = [
    (0xf73a9ecf6c0d494e, [0x3f557e29, 0x3f0901b2, 0x3ea34c8e, 0x3eabf966, 0x3ecd4e45, 0x3ef77211, 0x3f820470]), // MSTFLTDC config 0
    (0xd5fbf1b6970061f0, [0x3f553851, 0x3f08debd, 0x3ebb4905, 0x3e96bff0, 0x3ee38979, 0x3ef74142, 0x3f83443b]), // MSTFLTDC config 0
    (0xbeeb328663b6b645, [0x3f529a42, 0x3f0d98dc, 0x3eafd411, 0x3ea2c594, 0x3ed04e0a, 0x3f035cb4, 0x3f010421]), // STSMC config 0
    (0x187e610457a794e3, [0x3f519c5d, 0x3f0d52d3, 0x3eaf3f6e, 0x3ea15e11, 0x3ed907e0, 0x3f0453c9, 0x3f03719e]), // TDC config 0
    (0x2bab86f903510991, [0x3f422ca6, 0x3eff4876, 0x3e98f135, 0x3e8c7199, 0x3ec615ce, 0x3ef89df3, 0x3efbe6cc]), // CTC config 0
    (0xaac63d125ad82c09, [0x3f3913e2, 0x3ef4868c, 0x3e943204, 0x3e8c2981, 0x3ec9f4c8, 0x3eff18b7, 0x3f011cdf]), // PID config 0
    (0xf8a5cf42348b5cbb, [0x3f4c7be5, 0x3f073a83, 0x3ea1a027, 0x3e987f15, 0x3ee31af9, 0x3efe6514, 0x3f0a6f87]), // MSTFLTDC config 1
    (0xdedf95e065b08af9, [0x3f4ebce5, 0x3f0747d2, 0x3ebc94bf, 0x3e975999, 0x3ee37a17, 0x3efdf747, 0x3f0a1062]), // MSTFLTDC config 1
    (0xe3512a911620252a, [0x3f5105d8, 0x3f0d9e8c, 0x3eafda3d, 0x3ea2c594, 0x3ed0b8af, 0x3f0363ba, 0x3f01042e]), // STSMC config 1
    (0xb53cd16db5106a0f, [0x3f51a2b6, 0x3f0d5847, 0x3eaf48a0, 0x3ea166b0, 0x3ed91054, 0x3f0456f5, 0x3f0373f0]), // TDC config 1
    (0x325e6aa46ac052bb, [0x3f422ca7, 0x3eff4876, 0x3e98f135, 0x3e8c7199, 0x3ec615ce, 0x3ef89df3, 0x3efbe6cc]), // CTC config 1
    (0xa81efa4828497e51, [0xc0c00000, 0x3ef4a9d2, 0x3e943204, 0x3e8c2978, 0x3ec9f392, 0x3eff1826, 0x3f011cdf]), // PID config 1
];
