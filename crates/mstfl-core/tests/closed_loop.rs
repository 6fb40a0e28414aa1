//! Closed loop on the analytic test plant of `common` (independent reference: the plant's
//! exact dynamics, which the controllers do not know; the nominal inertia is 0.6× the true one).

mod common;
use common::*;
use mstfl_core::{Config, ConstantInertia, Ctc, MstflGains, Mstfltdc, PdGains, Pid, PidGains, Stsmc, StsmcGains, Tdc};

const DT: f64 = mstfl_core::PAPER_SAMPLE_PERIOD_S;
const T_RUN: f64 = 8.0;
const E0: f64 = 0.05;

fn nominal() -> ConstantInertia<f64, N> {
    ConstantInertia::new(m_bar(0.6)).unwrap()
}

fn mstfl_run(dt: f64) -> RunStats {
    let mut c = Mstfltdc::new(MstflGains::paper(), nominal(), Config::law_only()).unwrap();
    run(&mut c, dt, T_RUN, E0)
}

fn stsmc_run(l1: f64, l2: f64) -> RunStats {
    let mut c = Stsmc::new(StsmcGains::uniform(3.2, l1, l2).unwrap(), nominal(), Config::law_only()).unwrap();
    run(&mut c, DT, T_RUN, E0)
}

#[test]
fn mstfltdc_tracks_with_small_error() {
    let s = mstfl_run(DT);
    println!("MSTFLTDC: {s:?}");
    assert!(s.rms_error < 1e-4 && s.max_error < 2e-4, "want RMS < 1e-4 rad, max < 2e-4 rad; got {s:?}");
}

#[test]
fn tde_error_is_first_order_in_ts() {
    let errs: Vec<f64> = [2.0 * DT, DT, 0.5 * DT].iter().map(|&dt| mstfl_run(dt).max_tde_error).collect();
    println!("max |ĥ − h| at ts = 2.5, 1.25, 0.625 ms: {errs:?} (max |h| ≈ 22 rad/s²)");
    for (k, &dt) in [2.0 * DT, DT, 0.5 * DT].iter().enumerate() {
        assert!(errs[k] < 50.0 * dt, "want |ĥ − h| < 50 rad/s³ · ts = {}; got {}", 50.0 * dt, errs[k]);
    }
    for k in 0..2 {
        let ratio = errs[k + 1] / errs[k];
        assert!((0.4..0.6).contains(&ratio), "halving ts should halve the TDE error; ratio {ratio}");
    }
}

#[test]
fn stsmc_with_table1_gains_does_not_track_and_larger_gains_chatter() {
    let m = mstfl_run(DT);
    let same = stsmc_run(10.0, 2.0);
    println!("MSTFLTDC: {m:?}\nSTSMC (Table 1 gains): {same:?}");
    // Without TDE, λ₂ = 2 cannot follow |ḣ| of this plant: STSMC does not track.
    assert!(same.rms_error > 1e3 * m.rms_error, "STSMC with Table 1 gains should fail to track");
    // Gains that do track pay in chattering; no sweep point beats MSTFLTDC on both.
    for (l1, l2) in [(30.0, 100.0), (60.0, 1000.0), (100.0, 4000.0), (200.0, 10000.0)] {
        let s = stsmc_run(l1, l2);
        println!("STSMC λ₁={l1} λ₂={l2}: {s:?}");
        assert!(s.rms_error > m.rms_error, "STSMC {l1},{l2} error {} vs MSTFLTDC {}", s.rms_error, m.rms_error);
        assert!(s.tv_per_s > 10.0 * m.tv_per_s, "STSMC {l1},{l2} TV {} vs MSTFLTDC {}", s.tv_per_s, m.tv_per_s);
    }
}

#[test]
fn baselines_behave_as_their_theory_says() {
    let mut tdc = Tdc::new(PdGains::default(), nominal(), Config::law_only()).unwrap();
    let t = run(&mut tdc, DT, T_RUN, E0);
    let mut ctc = Ctc::new(PdGains::default(), nominal(), Config::law_only()).unwrap();
    let c = run(&mut ctc, DT, T_RUN, E0);
    let g = PidGains::new(V::repeat(60.0), V::repeat(40.0), V::repeat(6.0)).unwrap();
    let mut pid = Pid::new(g, nominal(), Config::law_only()).unwrap();
    let p = run(&mut pid, DT, T_RUN, E0);
    println!("TDC: {t:?}\nCTC: {c:?}\nPID: {p:?}");
    // TDC: TDE cancels h, so PD error dynamics: small error.
    assert!(t.rms_error < 1e-3, "TDC {t:?}");
    // CTC with a wrong model and no TDE: the uncancelled h ≈ 22 rad/s² leaves an error of
    // order h/K_p = 0.2 rad.
    assert!(c.rms_error > 0.05 && c.rms_error < 0.5, "CTC {c:?}");
    // PID with integral action tracks, worse than TDC.
    assert!(p.rms_error < 0.05 && p.rms_error > t.rms_error, "PID {p:?}");
}
