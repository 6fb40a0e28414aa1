//! Latency distribution of the MSTFLTDC step, and the `powf` investigation.
//!
//! `cargo bench --bench latency` (10⁶ steps per variant) or
//! `cargo bench --bench latency -- --quick` (10⁴ steps; CI's smoke test).
//! Options: `--steps N`; `--dump-ns FILE` (per-step times of the constant-inertia f64
//! `step_into` run, with the sample index, to tell data-dependent slow steps from others);
//! `--dump-states FILE` (recorded plant states for the MuJoCo timing);
//! `--profile const64|rnea64` (untimed steps for a profiler).
//!
//! Each variant (nominal × scalar × entry point) runs `steps` consecutive `step` (or
//! `step_into`) calls on a recorded 20 s
//! closed-loop run (MSTFLTDC on the analytic plant, triangle task, encoder quantisation and
//! backward-difference velocity: `common::record`), cycled; at each wrap-around the
//! controller is reset (outside the timing) so the trajectory stays continuous for it.
//! Before each timed step the sample is copied, untimed, into one `Measurement` and one
//! `Reference` the loop keeps, as a control loop's sensor read fills its buffer right before
//! the step: the step is timed on inputs where a control loop has them (just written, in L1).
//! Diagnostic rows ("inputs read from the recording") time the step on the 4.5 MB recording
//! itself instead, so that the step's first loads of each sample miss the caches: that is the
//! harness's streaming, which no deployed loop does.
//! Every step is timed on its own with the time-stamp counter (`lfence; rdtsc; lfence`,
//! calibrated against `Instant`; `Instant` on other architectures). The timer's own cost —
//! the median of back-to-back reads — is printed and subtracted from every sample. Every
//! buffer the loop records into is allocated and written once before timing, so no page
//! fault or reallocation lands between two timed steps. Pin the process to one core
//! (`taskset -c 1 …`) so that it does not migrate mid-run.
//!
//! Besides the distribution per variant it prints: the same step on inputs read from the
//! recording (above); which samples saturate (one untimed replay) and the p50 / p99.9
//! of the saturated steps apart from the others (a saturated step also computes the realised
//! acceleration, for the RNEA nominal an ABA); and noise floors, fixed workloads of the same
//! median length timed the same way.
//!
//! The `powf` part times the reaching law `Q(s) = δ + (1−δ) exp(−α|s|^p)` (p = 15) per decade
//! of `|s|`: the plain formula (`reaching_law`, `powf`), the integer-power formula
//! (`reaching_law_int`) and what the controller runs (`MstflGains::reaching`: thresholds on
//! `|s|` and binary exponentiation).

#[path = "common/mod.rs"]
mod common;

use common::{N, Sample, Scalar};
use mstfl_core::{Controller, Law, MstflGains, MstflLaw, NominalModel, Output, reaching_law, reaching_law_int};
use std::hint::black_box;
use std::time::Instant;

// ---------------------------------------------------------------------------------------
// Timer

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn ticks() -> u64 {
    use core::arch::x86_64::{_mm_lfence, _rdtsc};
    // SAFETY: lfence and rdtsc are available on every x86_64 CPU.
    unsafe {
        _mm_lfence();
        let t = _rdtsc();
        _mm_lfence();
        t
    }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn ticks() -> u64 {
    use std::sync::OnceLock;
    static T0: OnceLock<Instant> = OnceLock::new();
    T0.get_or_init(Instant::now).elapsed().as_nanos() as u64
}

struct Timer {
    ns_per_tick: f64,
    /// Median cost of one `ticks()` pair, in ticks.
    overhead: u64,
    overhead_p99: u64,
}

impl Timer {
    fn calibrate() -> Self {
        let (i0, t0) = (Instant::now(), ticks());
        while i0.elapsed().as_millis() < 100 {}
        let (i1, t1) = (Instant::now(), ticks());
        let ns_per_tick = (i1 - i0).as_nanos() as f64 / (t1 - t0) as f64;
        let mut d: Vec<u64> = (0..100_000)
            .map(|_| {
                let a = ticks();
                let b = ticks();
                b - a
            })
            .collect();
        d.sort_unstable();
        Self { ns_per_tick, overhead: d[d.len() / 2], overhead_p99: d[d.len() * 99 / 100] }
    }
    fn ns(&self, t: u64) -> f64 {
        t as f64 * self.ns_per_tick
    }
}

// ---------------------------------------------------------------------------------------
// Statistics

struct Dist {
    p50: f64,
    p90: f64,
    p99: f64,
    p999: f64,
    p9999: f64,
    max: f64,
    mean: f64,
}

fn dist(ns: &[f64]) -> Dist {
    let mut v = ns.to_vec();
    v.sort_unstable_by(f64::total_cmp);
    let q = |p: f64| v[((p * v.len() as f64) as usize).min(v.len() - 1)];
    Dist { p50: q(0.5), p90: q(0.9), p99: q(0.99), p999: q(0.999), p9999: q(0.9999), max: v[v.len() - 1], mean: v.iter().sum::<f64>() / v.len() as f64 }
}

// ---------------------------------------------------------------------------------------
// The latency run

struct Run {
    ns: Vec<f64>,
    /// min over joints of |s| at each step.
    min_s: Vec<f64>,
    /// Whether each step saturated (its torque differs from its command), for the runs of
    /// the controller; empty for the noise floors.
    sat: Vec<bool>,
}

/// Steps recorded into a small buffer (16 KiB with `min_s`, resident in L1 and in the TLB)
/// before it is copied out. Writing every sample straight into a multi-megabyte vector puts
/// a store to a new 4 KiB page — a TLB miss, a nested page walk under the hypervisor —
/// right before every 512th timed step (every 73rd with a 56-byte torque per step), which
/// showed up as a second mode at 2× p50 in p99 and p99.9. Now only the step after each
/// copy-out (1 in 1024, below p99.9) follows such a store.
const CHUNK: usize = 1024;

/// Which entry point of the controller a run times.
#[derive(Clone, Copy, PartialEq)]
enum Entry {
    /// `Controller::step`, the breakdown returned by value.
    Step,
    /// `Controller::step_into`, the breakdown written into one caller-owned `Output`.
    StepInto,
}

/// Where the timed step reads its inputs.
#[derive(Clone, Copy, PartialEq)]
enum Inputs {
    /// The sample first copied, untimed, into one `Measurement` and one `Reference` the loop
    /// keeps (as a control loop's sensor read fills its buffer right before the step).
    Buffer,
    /// The sample in the 4.5 MB recording itself: the step's loads of it miss the caches (a
    /// diagnostic of the harness's streaming).
    Recording,
}

fn run<T: Scalar, L: Law<T, N>, M: NominalModel<T, N>>(mut ctl: Controller<T, N, L, M>, samples: &[Sample<T>], steps: usize, timer: &Timer, entry: Entry, inputs: Inputs) -> Run {
    let dt = T::lit(common::DT);
    let f = |x: T| nalgebra::try_convert::<T, f64>(x).unwrap();
    for s in samples.iter().take(10_000) {
        let _ = ctl.step(&s.meas, &s.reference, dt);
    }
    ctl.reset();
    let mut out = Run { ns: Vec::with_capacity(steps), min_s: Vec::with_capacity(steps), sat: Vec::with_capacity(steps) };
    let (mut chunk_ns, mut chunk_s, mut chunk_sat) = ([0.0f64; CHUNK], [0.0f64; CHUNK], [false; CHUNK]);
    let mut held = Output::zeros();
    // The loop's sensor buffer (`Inputs::Buffer`): one place, written before every step.
    let mut buffer;
    let mut k = 0usize;
    let mut c = 0usize;
    for _ in 0..steps {
        if k == samples.len() {
            k = 0;
            ctl.reset();
        }
        let s = &samples[k];
        k += 1;
        let (meas, reference) = match inputs {
            Inputs::Buffer => {
                // The copy reads the sample from the recording; the step reads the copy.
                buffer = (s.meas, s.reference);
                black_box(&mut buffer);
                (&buffer.0, &buffer.1)
            }
            Inputs::Recording => (&s.meas, &s.reference),
        };
        let (t0, r, t1);
        match entry {
            Entry::Step => {
                t0 = ticks();
                let o = ctl.step(black_box(meas), black_box(reference), black_box(dt));
                t1 = ticks();
                r = black_box(o).map(|o| held = o);
            }
            Entry::StepInto => {
                t0 = ticks();
                let o = ctl.step_into(black_box(meas), black_box(reference), black_box(dt), black_box(&mut held));
                t1 = ticks();
                r = black_box(o);
            }
        }
        r.expect("the replay must not fault");
        let o = &held;
        chunk_ns[c] = timer.ns((t1 - t0).saturating_sub(timer.overhead));
        chunk_s[c] = o.s.iter().map(|x| f(*x).abs()).fold(f64::INFINITY, f64::min);
        chunk_sat[c] = o.tau != o.tau_unsat;
        c += 1;
        if c == CHUNK {
            out.ns.extend_from_slice(&chunk_ns);
            out.min_s.extend_from_slice(&chunk_s);
            out.sat.extend_from_slice(&chunk_sat);
            c = 0;
        }
    }
    out.ns.extend_from_slice(&chunk_ns[..c]);
    out.min_s.extend_from_slice(&chunk_s[..c]);
    out.sat.extend_from_slice(&chunk_sat[..c]);
    out
}

/// Replays `samples` once, untimed, through `step` and (on a second controller) `step_into`,
/// and returns the number of samples whose breakdowns differ in any bit (must be 0).
fn step_vs_step_into<T: Scalar, L: Law<T, N> + Clone, M: NominalModel<T, N> + Clone>(ctl: Controller<T, N, L, M>, samples: &[Sample<T>]) -> usize {
    let dt = T::lit(common::DT);
    let (mut a, mut b) = (ctl.clone(), ctl);
    let mut held = Output::zeros();
    let bits = |o: &Output<T, N>| -> Vec<u64> {
        [&o.s, &o.reaching, &o.h_hat, &o.equivalent, &o.switching, &o.integral, &o.v, &o.tau_unsat, &o.tau].iter().flat_map(|v| v.iter()).map(|x| f64::to_bits(nalgebra::try_convert::<T, f64>(*x).unwrap())).collect()
    };
    let mut differ = 0;
    for s in samples {
        let o = a.step(&s.meas, &s.reference, dt).expect("the replay must not fault");
        b.step_into(&s.meas, &s.reference, dt, &mut held).expect("the replay must not fault");
        differ += usize::from(bits(&o) != bits(&held));
    }
    differ
}

/// Replays `samples` once, untimed, and counts the steps with a subnormal entry in the
/// inputs or in any term of the breakdown (a subnormal operand costs ~100 cycles on x86).
fn subnormal_census<T: Scalar, L: Law<T, N>, M: NominalModel<T, N>>(mut ctl: Controller<T, N, L, M>, samples: &[Sample<T>]) -> usize {
    let dt = T::lit(common::DT);
    let mut o = Output::zeros();
    let mut count = 0;
    for s in samples {
        ctl.step_into(&s.meas, &s.reference, dt, &mut o).expect("the replay must not fault");
        let fields = [&o.s, &o.reaching, &o.h_hat, &o.equivalent, &o.switching, &o.integral, &o.v, &o.tau_unsat, &o.tau, &s.meas.q, &s.meas.qd, &s.reference.q, &s.reference.qd, &s.reference.qdd];
        count += usize::from(fields.iter().flat_map(|v| v.iter()).any(|x| is_subnormal(*x)));
    }
    count
}

/// Replays `samples` once from a reset controller, untimed, and returns the indices of the
/// samples whose step saturates (torque ≠ command: the torque or torque-rate limit), written
/// as ranges (`0–15`), with their count.
fn saturation_census<T: Scalar, L: Law<T, N>, M: NominalModel<T, N>>(mut ctl: Controller<T, N, L, M>, samples: &[Sample<T>]) -> (usize, String) {
    let dt = T::lit(common::DT);
    let mut o = Output::zeros();
    let mut ranges: Vec<(usize, usize)> = Vec::new();
    for (k, s) in samples.iter().enumerate() {
        ctl.step_into(&s.meas, &s.reference, dt, &mut o).expect("the replay must not fault");
        if o.tau != o.tau_unsat {
            match ranges.last_mut() {
                Some(r) if r.1 + 1 == k => r.1 = k,
                _ => ranges.push((k, k)),
            }
        }
    }
    let count = ranges.iter().map(|r| r.1 - r.0 + 1).sum();
    let shown: Vec<String> = ranges.iter().take(6).map(|&(a, b)| if a == b { format!("{a}") } else { format!("{a}–{b}") }).collect();
    let more = if ranges.len() > 6 { format!(", … ({} runs)", ranges.len()) } else { String::new() };
    (count, format!("{}{more}", shown.join(", ")))
}

/// p50 and p99.9 of the timed steps that saturated and of the others, ns.
fn split_by_saturation(r: &Run) -> String {
    let (mut sat, mut other) = (Vec::new(), Vec::new());
    for (ns, s) in r.ns.iter().zip(&r.sat) {
        if *s { sat.push(*ns) } else { other.push(*ns) }
    }
    let d = |v: &[f64]| if v.is_empty() { "—".to_string() } else { let d = dist(v); format!("{:.0} / {:.0}", d.p50, d.p999) };
    format!("{} | {} | {} | {}", sat.len(), d(&sat), other.len(), d(&other))
}

fn is_subnormal<T: Scalar>(x: T) -> bool {
    let v = nalgebra::try_convert::<T, f64>(x).unwrap_or(0.0).abs();
    let min_normal = if T::NAME == "f32" { f32::MIN_POSITIVE as f64 } else { f64::MIN_POSITIVE };
    v != 0.0 && v < min_normal
}

/// A fixed, data-independent workload (a dependent chain of multiply-adds) timed like a
/// step: its tail is the machine's (interrupts, preemption, cache effects), not the code's.
fn spin_run(target_ns: f64, steps: usize, timer: &Timer) -> Run {
    let chain = |n: usize| {
        let mut x = black_box(1.0f64);
        for _ in 0..n {
            x = x * 0.999_999 + 1e-9;
        }
        black_box(x)
    };
    let per = (0..20)
        .map(|_| {
            let t0 = ticks();
            chain(20_000);
            timer.ns(ticks() - t0) / 2e4
        })
        .fold(f64::INFINITY, f64::min);
    let n = ((target_ns / per) as usize).max(1);
    let mut out = Run { ns: Vec::with_capacity(steps), min_s: Vec::new(), sat: Vec::new() };
    let mut chunk = [0.0f64; CHUNK];
    for k in 0..steps {
        let t0 = ticks();
        chain(n);
        let t1 = ticks();
        chunk[k % CHUNK] = timer.ns((t1 - t0).saturating_sub(timer.overhead));
        if k % CHUNK == CHUNK - 1 || k == steps - 1 {
            out.ns.extend_from_slice(&chunk[..=k % CHUNK]);
        }
    }
    out
}

/// The same as [`spin_run`], but each step also reads the next recorded sample (the same
/// stream of inputs the controller reads, from the loop's buffer or from the recording as
/// `inputs` says) and reads and writes a 1 KiB state buffer (about the controller's state,
/// gains and `Output`), with no data-dependent branch: a fixed workload with the step's
/// memory footprint. Its tail is the machine's memory system (lines evicted by other tenants
/// between two steps), not the code's.
fn mem_spin_run(target_ns: f64, samples: &[Sample<f64>], steps: usize, timer: &Timer, inputs: Inputs) -> Run {
    let mut state = vec![1.0f64; 128];
    let mut touch = |s: &Sample<f64>, n: usize| {
        let mut x = 0.0f64;
        for v in [&s.meas.q, &s.meas.qd, &s.reference.q, &s.reference.qd, &s.reference.qdd] {
            for y in v.iter() {
                x = x * 0.5 + y;
            }
        }
        let c = x * 1e-12;
        for slot in state.iter_mut() {
            *slot = *slot * 0.999_999 + c; // independent per entry: vectorised
        }
        x += state[n % 128];
        for _ in 0..n {
            x = x * 0.999_999 + 1e-9;
        }
        black_box(x)
    };
    // Calibrate the padding so the median matches `target_ns`.
    let time_one = |touch: &mut dyn FnMut(&Sample<f64>, usize) -> f64, n: usize| {
        let mut v: Vec<f64> = (0..2000)
            .map(|k| {
                let t0 = ticks();
                touch(&samples[k % samples.len()], n);
                timer.ns((ticks() - t0).saturating_sub(timer.overhead))
            })
            .collect();
        v.sort_unstable_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let base = time_one(&mut touch, 0);
    let per = (time_one(&mut touch, 2000) - base) / 2000.0;
    let n = (((target_ns - base) / per).max(0.0)) as usize;
    let mut out = Run { ns: Vec::with_capacity(steps), min_s: Vec::new(), sat: Vec::new() };
    let mut chunk = [0.0f64; CHUNK];
    let mut buffer;
    for k in 0..steps {
        let mut s = &samples[k % samples.len()];
        if inputs == Inputs::Buffer {
            buffer = Sample { meas: s.meas, reference: s.reference };
            s = black_box(&buffer);
        }
        let t0 = ticks();
        touch(s, n);
        let t1 = ticks();
        chunk[k % CHUNK] = timer.ns((t1 - t0).saturating_sub(timer.overhead));
        if k % CHUNK == CHUNK - 1 || k == steps - 1 {
            out.ns.extend_from_slice(&chunk[..=k % CHUNK]);
        }
    }
    out
}

fn row(name: &str, r: &Run) {
    let d = dist(&r.ns);
    println!(
        "| {name} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.1} | {:.2} | {} |",
        r.ns.len(),
        d.p50,
        d.p90,
        d.p99,
        d.p999,
        d.p9999,
        d.max,
        d.mean,
        d.p999 / d.p50,
        r.sat.iter().filter(|&&s| s).count()
    );
}

/// p50 / p99.9 of the step grouped by the decade of min |s|.
fn by_decade(name: &str, r: &Run) {
    let mut buckets: Vec<(i32, Vec<f64>)> = Vec::new();
    for (ns, s) in r.ns.iter().zip(&r.min_s) {
        let d = if *s > 0.0 { s.log10().floor().clamp(-12.0, 2.0) as i32 } else { -99 };
        match buckets.iter_mut().find(|b| b.0 == d) {
            Some(b) => b.1.push(*ns),
            None => buckets.push((d, vec![*ns])),
        }
    }
    buckets.sort_by_key(|b| b.0);
    for (d, v) in &buckets {
        let x = dist(v);
        let lab = if *d == -99 { "0".to_string() } else { format!("[1e{d}, 1e{})", d + 1) };
        println!("| {name} | {lab} | {} | {:.0} | {:.0} | {:.0} |", v.len(), x.p50, x.p99, x.p999);
    }
}

// ---------------------------------------------------------------------------------------
// Reaching-law micro-benchmark per decade of |s|

fn q_micro<T: Scalar>(timer: &Timer, reps: usize) {
    let g = MstflGains::<T, N>::paper();
    let (d, a, p) = (g.delta()[0], g.alpha()[0], g.p()[0]);
    let mut rng = 0x9E37_79B9_7F4A_7C15u64;
    let mut u = move || {
        rng ^= rng >> 12;
        rng ^= rng << 25;
        rng ^= rng >> 27;
        (rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    for dec in -8..=1 {
        let xs: Vec<T> = (0..256).map(|_| T::lit(10f64.powf(dec as f64 + u()) * if u() < 0.5 { -1.0 } else { 1.0 })).collect();
        let time = |f: &dyn Fn(T) -> T| -> f64 {
            let mut best = Vec::with_capacity(reps);
            for _ in 0..reps {
                let t0 = ticks();
                for &x in &xs {
                    black_box(f(black_box(x)));
                }
                best.push(timer.ns(ticks() - t0) / xs.len() as f64);
            }
            best.sort_unstable_by(f64::total_cmp);
            best[best.len() / 2]
        };
        let t_powf = time(&|x| reaching_law(x, d, a, p));
        let t_powi = time(&|x| reaching_law_int(x, d, a, 15));
        let t_fast = time(&|x| g.reaching(0, x));
        let t_pow_only = time(&|x| x.abs().powf(p));
        let sub = (0..xs.len()).filter(|&i| nalgebra::try_convert::<T, f64>(a * xs[i].abs().powf(p)).unwrap() < if T::NAME == "f32" { 1.1754944e-38 } else { 2.2250738585072014e-308 }).count();
        println!("| {} | [1e{dec}, 1e{}) | {:.1} | {:.1} | {:.1} | {:.1} | {}/{} |", T::NAME, dec + 1, t_pow_only, t_powf, t_powi, t_fast, sub, xs.len());
    }
}

/// The profiled loop (`valgrind --tool=callgrind --toggle-collect='*profile_loop*'`).
#[inline(never)]
fn profile_loop<L: Law<f64, N>, M: NominalModel<f64, N>>(c: &mut Controller<f64, N, L, M>, s: &[Sample<f64>], steps: usize) {
    for k in 0..steps {
        let x = &s[k % s.len()];
        black_box(c.step(black_box(&x.meas), black_box(&x.reference), common::DT)).ok();
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let mut steps = if quick { 10_000 } else { 1_000_000 };
    if let Some(i) = args.iter().position(|a| a == "--steps") {
        steps = args.get(i + 1).and_then(|s| s.parse().ok()).expect("--steps N");
    }
    // `--dump-states FILE`: 64 recorded plant states (true q, q̇ and the commanded τ of the
    // closed loop, every 250th sample) for benches/mujoco/mj_timing.c.
    if let Some(i) = args.iter().position(|a| a == "--dump-states") {
        let rec = common::recording(20.0);
        let mut txt = String::new();
        for k in (0..rec.t.len()).step_by(250).take(64) {
            for v in [&rec.q[k], &rec.qd[k], &rec.tau[k]] {
                for x in v.iter() {
                    txt += &format!("{x:e} ");
                }
            }
            txt += "\n";
        }
        std::fs::write(args.get(i + 1).expect("--dump-states FILE"), txt).expect("write states");
        return;
    }
    // `--profile const64|rnea64`: only that variant's steps, untimed, for a profiler
    // (valgrind --tool=callgrind, perf record -e cpu-clock).
    if let Some(i) = args.iter().position(|a| a == "--profile") {
        let s64 = common::record::<f64>(20.0);
        let g = MstflGains::<f64, N>::paper();
        match args.get(i + 1).map(String::as_str) {
            Some("const64") => profile_loop(&mut Controller::with_law(MstflLaw::new(g), common::constant_inertia::<f64>(), common::config::<f64>()).unwrap(), &s64, steps),
            Some("rnea64") => profile_loop(&mut Controller::with_law(MstflLaw::new(g), common::rnea_nominal::<f64>(), common::config::<f64>()).unwrap(), &s64, steps),
            _ => panic!("--profile const64|rnea64"),
        }
        return;
    }
    let timer = Timer::calibrate();
    let (s64, s32) = (common::record::<f64>(20.0), common::record::<f32>(20.0));
    println!("# MSTFLTDC step latency (N = 7, SREx, subject A)");
    println!(
        "trajectory: recorded 20 s closed-loop run ({} samples, cycled, controller reset at each wrap); {steps} consecutive steps per variant",
        s64.len()
    );
    println!(
        "timer: {} (1 tick = {:.4} ns); overhead of one read pair: median {:.1} ns, p99 {:.1} ns — the median is subtracted from every sample",
        if cfg!(target_arch = "x86_64") { "lfence; rdtsc; lfence" } else { "Instant" },
        timer.ns_per_tick,
        timer.ns(timer.overhead),
        timer.ns(timer.overhead_p99)
    );
    println!();
    println!("| variant | steps | p50 ns | p90 | p99 | p99.9 | p99.99 | max | mean | p99.9/p50 | saturated steps |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let cfg64 = common::config::<f64>();
    let cfg32 = common::config::<f32>();
    let g64 = MstflGains::<f64, N>::paper();
    let g32 = MstflGains::<f32, N>::paper();
    // The four controllers timed, each built fresh for a run.
    let const64 = || Controller::with_law(MstflLaw::new(g64), common::constant_inertia::<f64>(), cfg64).unwrap();
    let const32 = || Controller::with_law(MstflLaw::new(g32), common::constant_inertia::<f32>(), cfg32).unwrap();
    let rnea64 = || Controller::with_law(MstflLaw::new(g64), common::rnea_nominal::<f64>(), cfg64).unwrap();
    let rnea32 = || Controller::with_law(MstflLaw::new(g32), common::rnea_nominal::<f32>(), cfg32).unwrap();
    use {Entry::*, Inputs::*};
    let c64 = run(const64(), &s64, steps, &timer, Step, Buffer);
    row("constant-inertia f64, step", &c64);
    let c32 = run(const32(), &s32, steps, &timer, Step, Buffer);
    row("constant-inertia f32, step", &c32);
    let i64_ = run(const64(), &s64, steps, &timer, StepInto, Buffer);
    row("constant-inertia f64, step_into", &i64_);
    let i32_ = run(const32(), &s32, steps, &timer, StepInto, Buffer);
    row("constant-inertia f32, step_into", &i32_);
    let r64 = run(rnea64(), &s64, steps, &timer, Step, Buffer);
    row("RNEA f64, step", &r64);
    let r32 = run(rnea32(), &s32, steps, &timer, Step, Buffer);
    row("RNEA f32, step", &r32);
    let ri64 = run(rnea64(), &s64, steps, &timer, StepInto, Buffer);
    row("RNEA f64, step_into", &ri64);
    let floor1 = spin_run(dist(&c64.ns).p50, steps, &timer);
    row(&format!("noise floor: fixed {:.0} ns workload", dist(&c64.ns).p50), &floor1);
    let floor2 = spin_run(dist(&r64.ns).p50, steps, &timer);
    row(&format!("noise floor: fixed {:.0} ns workload", dist(&r64.ns).p50), &floor2);
    let floor3 = mem_spin_run(dist(&i64_.ns).p50, &s64, steps, &timer, Buffer);
    row(&format!("noise floor: fixed {:.0} ns workload with the step's memory traffic", dist(&i64_.ns).p50), &floor3);
    // Diagnostics: the same steps on inputs read from the recording (cache misses of the
    // harness's streaming, see the module doc), and the matching floor.
    for (name, ctl, entry) in [("constant-inertia f64, step", const64(), Step), ("constant-inertia f64, step_into", const64(), StepInto)] {
        row(&format!("{name}, inputs read from the recording"), &run(ctl, &s64, steps, &timer, entry, Recording));
    }
    row("constant-inertia f32, step_into, inputs read from the recording", &run(const32(), &s32, steps, &timer, StepInto, Recording));
    row("RNEA f64, step_into, inputs read from the recording", &run(rnea64(), &s64, steps, &timer, StepInto, Recording));
    let floor4 = mem_spin_run(dist(&i64_.ns).p50, &s64, steps, &timer, Recording);
    row(&format!("noise floor: fixed {:.0} ns workload with the step's memory traffic, inputs read from the recording", dist(&i64_.ns).p50), &floor4);

    // `--dump-ns FILE`: per step of the constant-inertia f64 `step_into` run, the sample
    // index, the time, min |s| and the number of subnormal entries (to look for a pattern
    // in the slow steps).
    if let Some(i) = args.iter().position(|a| a == "--dump-ns") {
        let mut txt = String::from("k ns min_s\n");
        for n in 0..i64_.ns.len() {
            txt += &format!("{} {:.1} {:e}\n", n % s64.len(), i64_.ns[n], i64_.min_s[n]);
        }
        std::fs::write(args.get(i + 1).expect("--dump-ns FILE"), txt).expect("write");
    }
    println!();
    println!(
        "samples with a subnormal input or breakdown entry (one untimed replay of the {} samples): constant-inertia f64 {}, f32 {}; RNEA f64 {}",
        s64.len(),
        subnormal_census(const64(), &s64),
        subnormal_census(const32(), &s32),
        subnormal_census(rnea64(), &s64),
    );
    let (cn, cr) = saturation_census(const64(), &s64);
    let (rn, rr) = saturation_census(rnea64(), &s64);
    println!("samples whose step saturates (one untimed replay of the {} samples from a reset controller): constant-inertia f64 {cn} (samples {cr}); RNEA f64 {rn} (samples {rr})", s64.len());
    println!();
    println!("| variant | saturated steps | their p50 / p99.9 ns | other steps | their p50 / p99.9 ns |");
    println!("|---|---|---|---|---|");
    for (name, r) in [("constant-inertia f64, step_into", &i64_), ("RNEA f64, step", &r64), ("RNEA f32, step", &r32), ("RNEA f64, step_into", &ri64)] {
        println!("| {name} | {} |", split_by_saturation(r));
    }
    println!();
    println!(
        "step vs step_into, samples whose breakdowns differ in any bit (untimed replay): constant-inertia f64 {}, f32 {}; RNEA f64 {}",
        step_vs_step_into(const64(), &s64),
        step_vs_step_into(const32(), &s32),
        step_vs_step_into(rnea64(), &s64),
    );

    println!();
    println!("## Step latency by decade of min_i |s_i| (constant-inertia)");
    println!();
    println!("| variant | min abs(s), rad/s | steps | p50 ns | p99 | p99.9 |");
    println!("|---|---|---|---|---|---|");
    by_decade("step f64", &c64);
    by_decade("step f32", &c32);
    by_decade("step_into f64", &i64_);

    println!();
    println!("## Reaching law Q(s) per call, p = 15, by decade of |s| (median of batches of 256 seeded values)");
    println!();
    println!("| scalar | abs(s) | abs(s)^p powf ns | Q, reaching_law (powf) ns | Q, reaching_law_int (squaring) ns | Q, MstflGains::reaching (thresholds + squaring; the controller's) ns | α·abs(s)^p subnormal |");
    println!("|---|---|---|---|---|---|---|");
    let reps = if quick { 20 } else { 400 };
    q_micro::<f64>(&timer, reps);
    q_micro::<f32>(&timer, reps);
}
