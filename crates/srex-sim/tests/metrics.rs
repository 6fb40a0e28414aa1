//! Metrics against hand-computed values on synthetic signals.

use nalgebra::{SVector, Vector3};
use srex_sim::*;

type V2 = SVector<f64, 2>;

fn rec_from(t: &[f64], q: &[V2], q_d: &[V2], tau: &[V2]) -> Recording<2> {
    let mut r = Recording::new(RunMetadata::default(), &[], t.len());
    for k in 0..t.len() {
        let z = V2::zeros();
        let x = Vector3::new(k as f64 * 0.001, 0.0, 0.0);
        r.push(&Sample { t: t[k], q: q[k], qd: z, meas: Measurement { q: q[k], qd: z }, reference: Reference { q: q_d[k], qd: z, qdd: z }, tau: tau[k], tau_ex: z, x_d: Vector3::zeros(), x, arm: None, terms: &[] });
    }
    r
}

#[test]
fn rms_max_and_tv_by_hand() {
    let t = [0.0, 1.0, 2.0, 3.0];
    let q = [V2::new(1.0, 0.0), V2::new(0.0, 2.0), V2::new(-1.0, 0.0), V2::new(0.0, 0.0)];
    let z = [V2::zeros(); 4];
    let tau = [V2::new(3.0, 4.0), V2::new(0.0, 0.0), V2::new(3.0, -4.0), V2::new(0.0, 0.0)];
    let r = rec_from(&t, &q, &z, &tau);
    let m = Metrics::of_recording(&r, &[f64::INFINITY; 2], f64::NEG_INFINITY);
    // ‖e‖² = 1, 4, 1, 0 → mean 1.5
    assert!((m.rms_error_rad - 1.5f64.sqrt()).abs() < 1e-15);
    assert_eq!(m.max_error_rad, 2.0);
    // ‖τ‖² = 25, 0, 25, 0 → mean 12.5
    assert!((m.rms_torque_nm - 12.5f64.sqrt()).abs() < 1e-15);
    // TV = (3+4) + (3+4) + (3+4) = 21 over 3 s
    assert!((m.torque_tv_per_s - 7.0).abs() < 1e-15);
    // Cartesian error x_k = k mm: sqrt((0 + 1 + 4 + 9)/4) mm
    assert!((m.rms_error_cartesian_m - 1e-3 * 3.5f64.sqrt()).abs() < 1e-15);
    // window from t = 2
    let w = Metrics::of_recording(&r, &[f64::INFINITY; 2], 2.0);
    assert!((w.rms_error_rad - 0.5f64.sqrt()).abs() < 1e-15);
}

#[test]
fn chattering_index_separates_switching_from_motion() {
    let fs = 800.0;
    let n = 8000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
    let slow: Vec<V2> = t.iter().map(|&t| V2::new(5.0 * (std::f64::consts::TAU * 0.5 * t).sin() + 2.0, 1.0)).collect();
    let c_slow = chattering_index(&t, &slow);
    assert!(c_slow < 1e-3, "a 0.5 Hz torque is not chattering: {c_slow}");
    // add ±1 N·m switching at 200 Hz (above the 15 Hz cutoff) on joint 0
    let sw: Vec<V2> = t.iter().zip(&slow).map(|(&t, s)| s + V2::new(if (t * 400.0).floor() as i64 % 2 == 0 { 1.0 } else { -1.0 }, 0.0)).collect();
    let total: f64 = sw.iter().map(|v| v.norm_squared()).sum();
    let want = (n as f64 / total).sqrt(); // HF power is 1 per sample
    let c = chattering_index(&t, &sw);
    println!("chattering: slow {c_slow:.2e}, with switching {c:.4} (want ≈ {want:.4})");
    assert!((c - want).abs() < 0.02 * want);
    assert_eq!(chattering_index(&t, &vec![V2::zeros(); n]), 0.0);
    // zero-phase: a 2 Hz sine passes without lag
    let x: Vec<f64> = t.iter().map(|&t| (std::f64::consts::TAU * 2.0 * t).sin()).collect();
    let y = lowpass_zero_phase(&x, CHATTER_CUTOFF_HZ, fs);
    let mid = n / 2;
    assert!(x[mid - 500..mid + 500].iter().zip(&y[mid - 500..mid + 500]).all(|(a, b)| (a - b).abs() < 1e-3));
    // Butterworth: unit DC gain
    let [b0, b1, b2, a1, a2] = butterworth2(15.0, fs);
    assert!(((b0 + b1 + b2) / (1.0 + a1 + a2) - 1.0).abs() < 1e-12);
}

#[test]
fn empty_inputs_give_nan() {
    assert!(rms_norm::<2>(&[]).is_nan());
    assert!(max_abs::<2>(&[]).is_nan());
    assert!(total_variation_rate::<2>(&[0.0], &[V2::zeros()]).is_nan());
}

// ---- saturation, per-joint chattering and TV, reaching, settling -------------------------

fn uniform_t(fs: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 / fs).collect()
}

#[test]
fn saturation_fraction_counts_samples_at_the_limit() {
    let lim = [2.0, 10.0];
    // 4 samples: joint 0 at +limit, inside, joint 1 at −limit, both inside → 2 of 4.
    let tau = [V2::new(2.0, 0.0), V2::new(1.999, 9.99), V2::new(0.0, -10.0), V2::new(-1.0, 1.0)];
    assert_eq!(saturation_fraction(&tau, &lim), 0.5);
    // within 1e-9 relative counts, 1e-6 inside does not
    assert_eq!(saturation_fraction(&[V2::new(2.0 * (1.0 - 1e-10), 0.0)], &lim), 1.0);
    assert_eq!(saturation_fraction(&[V2::new(2.0 * (1.0 - 1e-6), 0.0)], &lim), 0.0);
    assert_eq!(saturation_fraction(&tau, &[f64::INFINITY; 2]), 0.0, "no limit, never saturated");
    assert!(saturation_fraction::<2>(&[], &lim).is_nan());
}

#[test]
fn per_joint_chattering_and_tv_by_hand() {
    let fs = 800.0;
    let n = 8000;
    let t = uniform_t(fs, n);
    // joint 0: slow 0.5 Hz torque plus ±0.3 N·m switching at 200 Hz; joint 1: slow only.
    let tau: Vec<V2> = t
        .iter()
        .map(|&t| {
            let slow = 5.0 * (std::f64::consts::TAU * 0.5 * t).sin();
            V2::new(slow + if (t * 400.0).floor() as i64 % 2 == 0 { 0.3 } else { -0.3 }, slow + 14.0)
        })
        .collect();
    let c = chattering_per_joint(&t, &tau);
    println!("per-joint chattering {c:?} N·m (want [0.3, 0])");
    assert!((c[0] - 0.3).abs() < 0.01, "square wave ±0.3 N·m has RMS 0.3: {}", c[0]);
    assert!(c[1] < 1e-3, "slow torque is not chattering: {}", c[1]);
    let mut r = Recording::new(RunMetadata::default(), &[], n);
    for k in 0..n {
        let z = V2::zeros();
        r.push(&Sample { t: t[k], q: z, qd: z, meas: Measurement { q: z, qd: z }, reference: Reference { q: z, qd: z, qdd: z }, tau: tau[k], tau_ex: z, x_d: Vector3::zeros(), x: Vector3::zeros(), arm: None, terms: &[] });
    }
    let m = Metrics::of_recording(&r, &[10.0, 15.0], f64::NEG_INFINITY);
    assert_eq!(m.chattering_per_joint_nm, c);
    assert!((m.chattering_per_joint_rel[0] - c[0] / 10.0).abs() < 1e-15 && (m.chattering_per_joint_rel[1] - c[1] / 15.0).abs() < 1e-15);
    assert_eq!(m.chattering_max_nm, c[0]);
    // the pooled index is the old one
    assert_eq!(m.chattering, chattering_index(&t, &tau));
    // TV: joint 1 is a 0.5 Hz sine of amplitude 5 over 5 periods → 4·5 per period = 100 N·m / 9.99875 s
    let tv = total_variation_rate_per_joint(&t, &tau);
    let want1 = 100.0 / t[n - 1];
    assert!((tv[1] - want1).abs() < 1e-3 * want1, "{} vs {want1}", tv[1]);
    assert!(((tv[0] + tv[1]) - m.torque_tv_per_s).abs() < 1e-9 * m.torque_tv_per_s, "per-joint TV sums to the pooled one");
    assert_eq!(m.torque_tv_per_joint_per_s, tv);
    // no `reaching` term recorded → NaN; τ₁ = 14 + 5 sin ≥ 15 when sin ≥ 0.2: a share 1/2 − asin(0.2)/π
    assert!(m.reaching_active_fraction.is_nan());
    let want_sat = 0.5 - 0.2f64.asin() / std::f64::consts::PI;
    assert!((m.saturation_fraction - want_sat).abs() < 1e-3, "saturation {} want {want_sat}", m.saturation_fraction);
    assert_eq!(m.saturation_fraction_per_joint[0], 0.0);
    assert_eq!(m.saturation_fraction_per_joint[1], m.saturation_fraction);
}

#[test]
fn reaching_fraction_from_the_recorded_term() {
    let names = ["s", "reaching"];
    let mut r = Recording::<2>::new(RunMetadata::default(), &names, 10);
    for k in 0..10 {
        let z = V2::zeros();
        // Q ≠ 1 on samples 0, 1, 2 (joint 1 on sample 2 only)
        let q = match k {
            0 | 1 => V2::new(0.4, 0.9),
            2 => V2::new(1.0, 0.999),
            _ => V2::repeat(1.0),
        };
        r.push(&Sample { t: k as f64 * 0.1, q: z, qd: z, meas: Measurement { q: z, qd: z }, reference: Reference { q: z, qd: z, qdd: z }, tau: z, tau_ex: z, x_d: Vector3::zeros(), x: Vector3::zeros(), arm: None, terms: &[z, q] });
    }
    let m = Metrics::of_recording(&r, &[1.0; 2], f64::NEG_INFINITY);
    assert!((m.reaching_active_fraction - 0.3).abs() < 1e-15, "{}", m.reaching_active_fraction);
}

#[test]
fn settling_time_by_hand() {
    let t = [0.0, 0.5, 1.0, 1.5, 2.0];
    let band = 0.01;
    let e = [V2::new(0.1, 0.0), V2::new(0.0, -0.02), V2::new(0.005, 0.0), V2::new(0.0, 0.02), V2::new(0.0, 0.0)];
    assert_eq!(settling_time(&t, &e, band), 2.0, "last excursion at t = 1.5 → settled from 2.0");
    assert_eq!(settling_time(&t, &[V2::zeros(); 5], band), 0.0);
    let mut out = e;
    out[4] = V2::new(1.0, 0.0);
    assert!(settling_time(&t, &out, band).is_nan(), "never settles");
    // first-order decay e = e0 exp(−t/τ): settles at τ ln(e0 / band)
    let fs = 1000.0;
    let tt = uniform_t(fs, 5000);
    let tau_c = 0.4;
    let ee: Vec<V2> = tt.iter().map(|&t| V2::new(0.2 * (-t / tau_c).exp(), 0.0)).collect();
    let want = tau_c * (0.2 / SETTLING_BAND_RAD).ln();
    let got = settling_time(&tt, &ee, SETTLING_BAND_RAD);
    assert!((got - want).abs() <= 1.0 / fs, "settling {got} s, want {want} s");
}

// ---- limit-cycle detector on synthetic errors with known answers ---------------------------

fn gauss(seed: &mut u64) -> f64 {
    // Box–Muller on a 64-bit LCG (deterministic, independent of the simulator's RNG).
    let mut u = || {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let (a, b) = (u(), u());
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

const FS: f64 = 800.0;

#[test]
fn sinusoidal_limit_cycle_is_detected() {
    // 0.5° at 7 Hz for 8 s, plus encoder-level noise.
    let mut s = 1;
    let a = 0.5f64.to_radians();
    let x: Vec<f64> = uniform_t(FS, 6400).iter().map(|&t| a * (std::f64::consts::TAU * 7.0 * t).sin() + 5e-7 * gauss(&mut s)).collect();
    let (amp, per, period) = limit_cycle(&x, FS);
    println!("limit cycle: amplitude {amp:.3e} (want {a:.3e}), periodicity {per:.3}, period {period:.4} s (want {:.4})", 1.0 / 7.0);
    assert!((amp - a).abs() < 0.03 * a);
    assert!(per > 0.95);
    assert!((period - 1.0 / 7.0).abs() <= 1.0 / FS);
    assert!(is_limit_cycle(amp, per));
}

#[test]
fn decaying_oscillation_is_not_a_limit_cycle() {
    // 1° at 7 Hz decaying with a 0.3 s time constant: strongly periodic, but gone by the end.
    let a = 1f64.to_radians();
    let x: Vec<f64> = uniform_t(FS, 6400).iter().map(|&t| a * (-t / 0.3).exp() * (std::f64::consts::TAU * 7.0 * t).sin()).collect();
    let (amp, per, _) = limit_cycle(&x, FS);
    println!("decaying: amplitude {amp:.3e}, periodicity {per:.3}");
    assert!(per > 0.5, "it is periodic");
    assert!(amp < LIMIT_CYCLE_MIN_AMPLITUDE_RAD, "but not sustained: {amp:e}");
    assert!(!is_limit_cycle(amp, per));
}

#[test]
fn white_noise_is_not_a_limit_cycle() {
    let mut s = 7;
    // encoder level (4.8e-7 rad quanta) and a noise 10× the amplitude floor: neither is periodic.
    for sd in [4.8e-7, 10.0 * LIMIT_CYCLE_MIN_AMPLITUDE_RAD] {
        let x: Vec<f64> = (0..6400).map(|_| sd * gauss(&mut s)).collect();
        let (amp, per, _) = limit_cycle(&x, FS);
        println!("white noise σ = {sd:e}: amplitude {amp:.3e}, periodicity {per:.3}");
        assert!(per < 0.2, "white noise is not periodic: {per}");
        assert!(!is_limit_cycle(amp, per));
    }
    // quantisation of a slow error to encoder quanta
    let q = 4.8e-7;
    let x: Vec<f64> = uniform_t(FS, 6400).iter().map(|&t| (2e-5 * (t * 0.7).sin() / q).round() * q).collect();
    let (amp, per, _) = limit_cycle(&x, FS);
    assert!(!is_limit_cycle(amp, per), "quantised slow error: amplitude {amp:e}, periodicity {per}");
}

#[test]
fn slow_drift_and_tracking_error_are_not_a_limit_cycle() {
    // 2° ramp plus a 0.2 Hz tracking error of 1°: large, but slow.
    let x: Vec<f64> = uniform_t(FS, 6400).iter().map(|&t| (0.25 * t + (std::f64::consts::TAU * 0.2 * t).sin()).to_radians()).collect();
    let (amp, per, _) = limit_cycle(&x, FS);
    println!("drift: amplitude {amp:.3e}, periodicity {per:.3}");
    assert!(amp < LIMIT_CYCLE_MIN_AMPLITUDE_RAD, "slow error passes the high-pass: {amp:e}");
    assert!(!is_limit_cycle(amp, per));
}

#[test]
fn short_window_is_not_judged() {
    let x: Vec<f64> = uniform_t(FS, 400).iter().map(|&t| (std::f64::consts::TAU * 7.0 * t).sin()).collect();
    // 0.5 s of a 7 Hz sinusoid: too short to tell, so NaN (not "no oscillation").
    let (a, p, l) = limit_cycle(&x, FS);
    assert!(a.is_nan() && p.is_nan() && l.is_nan(), "{a} {p} {l}");
    assert!(limit_cycle(&[f64::NAN; 2000], FS).0.is_nan());
    // The verdict: a run with less than LIMIT_CYCLE_MIN_WINDOW_S after the transient is not
    // judged, whatever it did (here a 1° limit cycle at 7 Hz from the start); at 2.5 s the
    // same signal is judged and called a limit cycle.
    let lim = [10.0, 10.0];
    let osc = |t: f64| V2::new(1f64.to_radians() * (std::f64::consts::TAU * 7.0 * t).sin(), 0.0);
    for (samples, judged) in [(400, false), (1200, false), (1599, false), (2000, true)] {
        let t = uniform_t(FS, samples);
        let m = Metrics::of_recording(&rec_err(&t, osc, |_| V2::zeros()), &lim, 0.0);
        let v = Stability::assess(None, &m);
        let too_short = v.reasons.iter().any(|r| matches!(r, Instability::TooShort { .. }));
        assert_eq!(too_short, !judged, "{samples} samples: {:?}", v.describe());
        assert!(!v.is_stable(), "{samples} samples: {:?}", v.describe());
        assert_eq!(v.reasons.iter().any(|r| matches!(r, Instability::LimitCycle { joint: 0, .. })), judged, "{samples}: {:?}", v.describe());
        if !judged {
            assert!(v.describe().iter().any(|d| d.starts_with("not judged")), "{:?}", v.describe());
        }
    }
    // A non-finite run is reported as such, not also as too short.
    let t = uniform_t(FS, 400);
    let nan = Metrics::of_recording(&rec_err(&t, |_| V2::new(f64::NAN, 0.0), |_| V2::zeros()), &lim, 0.0);
    let v = Stability::assess(None, &nan);
    assert!(v.reasons.iter().any(|r| matches!(r, Instability::NonFinite { .. })) && !v.reasons.iter().any(|r| matches!(r, Instability::TooShort { .. })), "{:?}", v.describe());
    // The metrics of a run that could not run: all NaN, one entry per joint, judged non-finite.
    let none = Metrics::nan(7);
    assert!(none.rms_error_rad.is_nan() && none.oscillation_period_s.len() == 7 && none.chattering_per_joint_nm.iter().all(|v| v.is_nan()));
    let v = Stability::assess(None, &none);
    assert!(v.reasons.iter().filter(|r| matches!(r, Instability::NonFinite { .. })).count() == 5 && !v.reasons.iter().any(|r| matches!(r, Instability::TooShort { .. })), "{:?}", v.describe());
}

// ---- the verdict ------------------------------------------------------------------------

fn rec_err(t: &[f64], e: impl Fn(f64) -> V2, tau: impl Fn(f64) -> V2) -> Recording<2> {
    let q: Vec<V2> = t.iter().map(|&t| e(t)).collect();
    let tq: Vec<V2> = t.iter().map(|&t| tau(t)).collect();
    rec_from(t, &q, &vec![V2::zeros(); t.len()], &tq)
}

#[test]
fn stability_names_every_failed_condition() {
    let t = uniform_t(FS, 4800); // 6 s
    let lim = [10.0, 10.0];
    // good: 0.5° slow error, no saturation
    let good = Metrics::of_recording(&rec_err(&t, |t| V2::new((0.5 * (0.3 * t).sin()).to_radians(), 0.0), |_| V2::new(1.0, 2.0)), &lim, 0.0);
    let v = Stability::assess(None, &good);
    assert!(v.is_stable(), "{:?}", v.describe());
    // a fault alone
    let v = Stability::assess(Some("state out of range"), &good);
    assert!(matches!(v.reasons.as_slice(), [Instability::Fault { .. }]));
    // limit cycle of 0.5° at 9 Hz on joint 1 after a quiet transient, torque saturated on 20 % of samples
    let lc = Metrics::of_recording(
        &rec_err(&t, |t| V2::new(0.0, 0.5f64.to_radians() * (std::f64::consts::TAU * 9.0 * t).sin()), |t| V2::new(if (t * 5.0).fract() < 0.2 { 10.0 } else { 0.0 }, 0.0)),
        &lim,
        0.0,
    );
    let v = Stability::assess(None, &lc);
    println!("{:?}", v.describe());
    assert!(v.reasons.iter().any(|r| matches!(r, Instability::LimitCycle { joint: 1, .. })), "{:?}", v.describe());
    assert!(v.reasons.iter().any(|r| matches!(r, Instability::Saturation { fraction, .. } if (fraction - 0.2).abs() < 0.01)), "{:?}", v.describe());
    assert!(!v.reasons.iter().any(|r| matches!(r, Instability::LimitCycle { joint: 0, .. })));
    // error bounds: 4° constant error on joint 0 after the transient
    let big = Metrics::of_recording(&rec_err(&t, |_| V2::new(4f64.to_radians(), 0.0), |_| V2::zeros()), &lim, 0.0);
    let v = Stability::assess(None, &big);
    assert!(v.reasons.iter().any(|r| matches!(r, Instability::MaxError { .. })) && v.reasons.iter().any(|r| matches!(r, Instability::RmsError { .. })), "{:?}", v.describe());
    // non-finite
    let nan = Metrics::of_recording(&rec_err(&t, |t| V2::new(if t > 3.0 { f64::NAN } else { 0.0 }, 0.0), |_| V2::zeros()), &lim, 0.0);
    assert!(Stability::assess(None, &nan).reasons.iter().any(|r| matches!(r, Instability::NonFinite { .. })));
    // a large error in the transient only is allowed (it is reported by the settling time)
    let tr = Metrics::of_recording(&rec_err(&t, |t| V2::new(10f64.to_radians() * (-t / 0.1).exp(), 0.0), |_| V2::zeros()), &lim, 0.0);
    assert!(Stability::assess(None, &tr).is_stable());
    let want = 0.1 * (10.0 / 0.5f64).ln(); // 10° e^{−t/0.1} reaches the 0.5° band
    assert!((tr.settling_time_s - want).abs() <= 1.0 / FS, "settling {} want {want}", tr.settling_time_s);
}

// ---- closed loop: the --delay run oscillates, the default run does not -------------------

#[test]
fn delayed_measurement_run_is_unstable_and_default_is_stable() {
    use srex_model::Subject;
    let task = TriangleTask::new(&TruthConfig::with_subject(Subject::A).nominal(), TriangleTaskConfig::srex_default());
    let base = RunConfig::paper(Subject::A, ControllerSpec::mstfltdc_paper(), 1);
    let mut delayed = base;
    delayed.sensor.one_sample_delay = true;
    let d = run(&delayed, &task).expect("valid configuration");
    let v = d.stability();
    println!(
        "--delay: rms {:.3} rad, saturation {:.3} (per joint {:?}), amplitude {:?}, periodicity {:?}, reasons {:?}",
        d.metrics.rms_error_rad, d.metrics.saturation_fraction, d.metrics.saturation_fraction_per_joint, d.metrics.oscillation_amplitude_rad, d.metrics.oscillation_periodicity, v.describe()
    );
    assert!(!d.stable());
    assert!(v.reasons.iter().any(|r| matches!(r, Instability::Saturation { .. } | Instability::LimitCycle { .. })), "{:?}", v.describe());
    assert!(d.metrics.saturation_fraction > 0.2, "the delayed loop lives on the torque limit: {}", d.metrics.saturation_fraction);
    let ok = run(&base, &task).expect("valid configuration");
    println!("default: rms {:.2e} rad, saturation {}, amplitude {:?}, periodicity {:?}", ok.metrics.rms_error_rad, ok.metrics.saturation_fraction, ok.metrics.oscillation_amplitude_rad, ok.metrics.oscillation_periodicity);
    assert!(ok.stable(), "{:?}", ok.stability().describe());
    assert_eq!(ok.metrics.saturation_fraction, 0.0);
}

/// The closed form against the explicit sum of the definition, and its continuous-time
/// limit `e₀ √(n (1 − e^{−2ρT}) / (2ρT))` for `t_s → 0`.
#[test]
fn sliding_floor_is_the_sum_it_names() {
    let (e0, ts, k) = (5f64.to_radians(), 0.00125, 12_000usize);
    let rho = [3.2, 3.2, 10.0, 20.0];
    let mut sum = 0.0;
    for r in rho {
        for i in 0..k {
            sum += (e0 * (-r * i as f64 * ts).exp()).powi(2);
        }
    }
    let direct = (sum / k as f64).sqrt();
    let closed = sliding_floor_rms_error_rad(e0, &rho, ts, k);
    assert!((closed - direct).abs() <= 1e-12 * direct, "{closed} vs {direct}");
    // Seven joints at Table 1's ρ = 3.2 over the 15 s lap: 0.02361 rad (0.02357 in continuous time).
    let table1 = sliding_floor_rms_error_rad(e0, &[3.2; 7], ts, k);
    let t = k as f64 * ts;
    let continuous = e0 * (7.0 * (1.0 - (-2.0 * 3.2 * t).exp()) / (2.0 * 3.2 * t)).sqrt();
    assert!((table1 - 0.023612).abs() < 5e-6 && (continuous - 0.023565).abs() < 5e-6, "{table1} {continuous}");
    let fine = sliding_floor_rms_error_rad(e0, &[3.2; 7], ts / 100.0, k * 100);
    assert!((fine - continuous).abs() < 1e-3 * continuous, "{fine} vs {continuous}");
    assert!(sliding_floor_rms_error_rad(-e0, &[3.2; 7], ts, k) == table1);
    for bad in [sliding_floor_rms_error_rad(e0, &[0.0], ts, k), sliding_floor_rms_error_rad(e0, &[3.2], f64::NAN, k), sliding_floor_rms_error_rad(e0, &[3.2], ts, 0)] {
        assert!(bad.is_nan());
    }
}
