//! The sweep end to end: specification → plan → local runs → Parquet parts → resume.

use srex_sweep::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("srex-sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A small, fast sweep: ideal profile, analytic plant, 0.3 s runs, 6 samples × 2 controllers.
const SMALL: &str = r#"
name = "small"
seed = 7
sampling = "halton"
samples = 6
profile = "ideal"
plant = "analytic"
duration_s = 0.3

[plant_levels]
disturbance_scale = { range = [0.0, 2.0] }

[[controllers]]
name = "MSTFLTDC paper"
preset = "paper"
law = "MSTFLTDC"

[[controllers]]
name = "TDC"
preset = "custom"
law = "TDC"
gains = { omega = 20.0 }
m_bar_scale = 0.5

[output]
rows_per_part = 5
"#;

fn all_rows(dir: &std::path::Path) -> Vec<Row> {
    let mut rows = Vec::new();
    for e in std::fs::read_dir(dir.join("parts")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "parquet") {
            rows.extend(read_part_rows(std::fs::read(&p).unwrap().into()).unwrap());
        }
    }
    rows.sort_by_key(|r| r.run());
    rows
}

/// Bitwise equality of rows (NaN == NaN), so "the same rows" means exactly the same.
fn same_rows(a: &[Row], b: &[Row]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.cells.len() == y.cells.len()
                && x.cells.iter().zip(&y.cells).all(|((n1, c1), (n2, c2))| {
                    n1 == n2
                        && match (c1, c2) {
                            (Cell::F64(p), Cell::F64(q)) => p.to_bits() == q.to_bits(),
                            _ => c1 == c2,
                        }
                })
        })
}

/// The module-docs example of the specification parses and resolves.
#[test]
fn documented_example_parses() {
    let src = include_str!("../src/spec.rs");
    let example: String = src
        .lines()
        .skip_while(|l| !l.starts_with("//! ```toml"))
        .skip(1)
        .take_while(|l| !l.starts_with("//! ```"))
        .map(|l| l.strip_prefix("//! ").or_else(|| l.strip_prefix("//!")).unwrap_or(l))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(example.contains("[[controllers]]"));
    let spec = SweepSpec::from_toml(&example).unwrap();
    let plan = Plan::new(&spec).unwrap();
    assert_eq!(plan.samples(), 64);
    assert_eq!(plan.runs(), 64 * 3);
    // Every sampled level is inside its declared set.
    for s in 0..plan.samples() {
        let v = plan.sample_values(s).unwrap();
        assert!(v.sex == "female" || v.sex == "male");
        assert!((5.0..=95.0).contains(&v.height_percentile) && (5.0..=95.0).contains(&v.bmi_percentile));
        assert!([0.0, 1.0, 2.0].contains(&v.disturbance_scale) && [0, 1, 2].contains(&v.delay_samples));
        assert_eq!(v.encoder_counts_per_rev, 200_000);
    }
}

/// The same specification gives the same runs; the grid enumerates the product in order;
/// halton points are spread (every eighth of a range is hit by 64 points).
#[test]
fn sampling_is_deterministic_and_covers() {
    let mut spec = SweepSpec::from_toml(SMALL).unwrap();
    let a = Plan::new(&spec).unwrap();
    let b = Plan::new(&spec).unwrap();
    for r in 0..a.runs() {
        let (x, y) = (a.run(r).unwrap(), b.run(r).unwrap());
        assert_eq!(x.config, y.config);
        assert_eq!(x.values, y.values);
    }
    // Paired: both controllers of a sample share its plant and seed.
    let (r0, r1) = (a.run(4).unwrap(), a.run(5).unwrap());
    assert_eq!((r0.sample, r1.sample), (2, 2));
    assert_eq!(r0.config.seed, r1.config.seed);
    assert_eq!(r0.config.disturbance, r1.config.disturbance);
    assert_ne!(r0.config.controller, r1.config.controller);

    spec.samples = Some(64);
    let p = Plan::new_unchecked(&spec).unwrap();
    let mut bins = [0usize; 8];
    for s in 0..64 {
        let d = p.sample_values(s).unwrap().disturbance_scale;
        bins[((d / 2.0 * 8.0) as usize).min(7)] += 1;
    }
    assert!(bins.iter().all(|&n| (6..=10).contains(&n)), "halton bins {bins:?}");
    // Another seed rotates the point set.
    spec.seed = 8;
    let q = Plan::new_unchecked(&spec).unwrap();
    assert_ne!(q.sample_values(0).unwrap().disturbance_scale, p.sample_values(0).unwrap().disturbance_scale);

    let grid = SweepSpec::from_toml(
        r#"
seed = 1
sampling = "grid"
profile = "ideal"
[population]
sex = "male"
height_percentile = { range = [10.0, 90.0], points = 3 }
bmi_percentile = 50.0
[plant_levels]
delay_samples = { values = [0, 1] }
[[controllers]]
name = "a"
preset = "paper"
law = "TDC"
"#,
    )
    .unwrap();
    let g = Plan::new(&grid).unwrap();
    assert_eq!(g.runs(), 6);
    let got: Vec<(f64, u64)> = (0..6).map(|s| g.sample_values(s).map(|v| (v.height_percentile, v.delay_samples)).unwrap()).collect();
    assert_eq!(got, vec![(10.0, 0), (10.0, 1), (50.0, 0), (50.0, 1), (90.0, 0), (90.0, 1)]);
    // The median man of the default anthropometry.
    let v = g.sample_values(2).unwrap();
    assert!((v.height_m - 1.753).abs() < 1e-12);

    // Every kind of level in a grid: float lists, integer lists, strings and ranges each take
    // every value, the last varying level fastest (LEVELS order).
    let mixed = SweepSpec::from_toml(
        r#"
seed = 1
sampling = "grid"
profile = "srex"
[population]
sex = { values = ["female", "male"] }
height_percentile = 50.0
bmi_percentile = { values = [5.0, 95.0] }
[plant_levels]
disturbance_scale = { values = [0.0, 3.0] }
delay_samples = { values = [0, 2] }
[[controllers]]
name = "a"
preset = "paper"
law = "TDC"
"#,
    )
    .unwrap();
    let m = Plan::new_unchecked(&mixed).unwrap();
    assert_eq!(m.samples(), 16);
    let got: Vec<(String, f64, f64, u64)> = (0..16).map(|s| m.sample_values(s).map(|v| (v.sex, v.bmi_percentile, v.disturbance_scale, v.delay_samples)).unwrap()).collect();
    let mut want = Vec::new();
    for sex in ["female", "male"] {
        for bmi in [5.0, 95.0] {
            for d in [0.0, 3.0] {
                for delay in [0, 2] {
                    want.push((sex.to_string(), bmi, d, delay));
                }
            }
        }
    }
    assert_eq!(got, want);
}

/// Bad specifications are errors naming the key.
#[test]
fn bad_specifications_name_the_key() {
    let with = |from: &str, to: &str| SMALL.replacen(from, to, 1);
    let parse_err = |text: &str| SweepSpec::from_toml(text).map(|_| ()).unwrap_err();
    let plan_err = |text: &str| Plan::new(&SweepSpec::from_toml(text).unwrap()).map(|_| ()).unwrap_err();
    let e = parse_err(&with("duration_s = 0.3", "duration_s = 0.3\ndurration = 1"));
    assert!(e.reason.contains("durration"), "{e}");
    assert!(parse_err(&with("sampling = \"halton\"", "sampling = \"sobol\"")).reason.contains("sobol"));
    assert_eq!(plan_err(&with("profile = \"ideal\"", "profile = \"exo\"")).field, "profile");
    assert_eq!(plan_err(&with("samples = 6", "samples = 0")).field, "samples");
    let e = plan_err(&with("sampling = \"halton\"", "sampling = \"grid\""));
    assert_eq!(e.field, "population.height_percentile", "{e}");
    let e = plan_err(&with("gains = { omega = 20.0 }", "gains = { omega = 20.0, rho = 1.0 }"));
    assert_eq!(e.field, "controllers[1].gains.rho", "{e}");
    let e = plan_err(&with("gains = { omega = 20.0 }", "gains = { omega = -20.0 }"));
    assert!(e.field.starts_with("controllers[1].gains."), "{e}");
    let e = plan_err(&with("name = \"TDC\"", "name = \"MSTFLTDC paper\""));
    assert_eq!(e.field, "controllers[1].name");
    // A subject outside srex-sim's range: the run and the field are named.
    let heavy = with("[plant_levels]", "[population]\nbmi_percentile = 99.99999\n[population.male]\nheight_mean_m = 1.75\nheight_sd_m = 0.07\nbmi_median = 59.0\nbmi_gsd = 3.0\n[plant_levels]");
    let e = plan_err(&heavy);
    assert!(e.field.contains("truth.params.subject.mass_kg"), "{e}");
    let e = plan_err(&with("disturbance_scale = { range = [0.0, 2.0] }", "disturbance_scale = { range = [0.0, 1e9] }"));
    assert_eq!(e.field, "plant_levels.disturbance_scale", "{e}");
    let e = plan_err(&with("duration_s = 0.3", "duration_s = -1.0"));
    assert!(e.field.ends_with("duration_s"), "{e}");
    assert!(SweepSpec::from_json("{\"seed\": 1}").is_err());
}

/// A local sweep writes every run once; threads do not change a bit; an interrupted sweep
/// resumes without recomputing; a worker's batch gives the same rows; another specification
/// is refused.
#[test]
fn local_sweep_resumes_and_matches_batches() {
    let spec = SweepSpec::from_toml(SMALL).unwrap();
    let plan = Plan::new(&spec).unwrap();
    let full = tmp("full");
    let calls = AtomicUsize::new(0);
    let progress = |p: &Progress| {
        calls.fetch_add(1, Ordering::Relaxed);
        assert!(p.done <= p.total && p.total == 12);
    };
    let s = sweep(&spec, &full, &LocalOptions { threads: 2, progress: Some(&progress), ..LocalOptions::default() }).unwrap();
    assert_eq!(s.status, Status::Complete);
    assert_eq!(calls.load(Ordering::Relaxed), 12);
    let rows = all_rows(&full);
    assert_eq!(rows.iter().map(|r| r.run().unwrap()).collect::<Vec<_>>(), (0..12).collect::<Vec<_>>());
    // 12 rows in parts of at most 5.
    assert!(std::fs::read_dir(full.join("parts")).unwrap().count() >= 3);
    for r in &rows {
        assert_eq!(r.get("error"), Some(&Cell::Str(String::new())));
        assert!(matches!(r.get("rms_error_rad"), Some(Cell::F64(x)) if x.is_finite() && *x > 0.0));
    }
    let status: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(full.join("status.json")).unwrap()).unwrap();
    assert_eq!(status["status"], "complete");

    // Running it again computes nothing.
    let again = sweep(&spec, &full, &LocalOptions::default()).unwrap();
    assert_eq!((again.progress.resumed, again.progress.done), (12, 12));
    assert!(same_rows(&all_rows(&full), &rows));

    // One thread: the same rows, bit for bit.
    let one = tmp("one");
    sweep(&spec, &one, &LocalOptions { threads: 1, ..LocalOptions::default() }).unwrap();
    assert!(same_rows(&all_rows(&one), &rows));

    // Interrupt after 5 finished runs, then resume: the union is the full sweep, no run twice.
    let cut = tmp("cut");
    let cancel = AtomicBool::new(false);
    let stop = |p: &Progress| {
        if p.done >= 5 {
            cancel.store(true, Ordering::Relaxed);
        }
    };
    let s = sweep(&spec, &cut, &LocalOptions { threads: 1, progress: Some(&stop), cancel: Some(&cancel), ..LocalOptions::default() }).unwrap();
    assert_eq!(s.status, Status::Interrupted);
    let partial = all_rows(&cut);
    assert!(partial.len() >= 5 && partial.len() < 12, "{}", partial.len());
    let status: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cut.join("status.json")).unwrap()).unwrap();
    assert_eq!(status["status"], "interrupted");
    let s = sweep(&spec, &cut, &LocalOptions::default()).unwrap();
    assert_eq!(s.status, Status::Complete);
    assert_eq!(s.progress.resumed, partial.len());
    assert!(same_rows(&all_rows(&cut), &rows));
    // status.json counts this session's runs and, separately, all the directory holds.
    let status: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cut.join("status.json")).unwrap()).unwrap();
    let unstable = rows.iter().filter(|r| matches!(r.get("stable"), Some(Cell::Bool(Some(false))))).count();
    let unstable_partial = partial.iter().filter(|r| matches!(r.get("stable"), Some(Cell::Bool(Some(false))))).count();
    assert_eq!((status["unstable"].as_u64(), status["errors"].as_u64()), (Some(unstable as u64), Some(0)), "{status}");
    assert_eq!(status["unstable_this_session"].as_u64(), Some((unstable - unstable_partial) as u64), "{status}");

    // A worker's batch (JSON specification, any subset of runs) gives the same rows.
    let bytes = run_batch_parquet(&spec.canonical_json(), &[3, 11, 0]).unwrap();
    // The second call finds the worker's cached plan and gives the same bytes as the first.
    assert_eq!(run_batch_parquet(&spec.canonical_json(), &[3, 11, 0]).unwrap(), bytes);
    let batch = read_part_rows(bytes.into()).unwrap();
    for b in &batch {
        let r = b.run().unwrap() as usize;
        assert!(same_rows(std::slice::from_ref(b), std::slice::from_ref(&rows[r])), "run {r}");
    }
    // ...and is accepted by a directory of the same sweep only for runs it does not hold.
    let mut dir = SweepDir::open(&full, &spec, plan.runs()).unwrap();
    assert!(dir.write_part_bytes(&run_batch_parquet(&spec.canonical_json(), &[3]).unwrap()).is_err());

    // Another specification in the same directory is refused.
    let mut other = spec.clone();
    other.seed = 8;
    let e = SweepDir::open(&full, &other, plan.runs()).unwrap_err();
    assert!(e.to_string().contains("different sweep"), "{e}");
    // A directory with other files is refused.
    let junk = tmp("junk");
    std::fs::create_dir_all(&junk).unwrap();
    std::fs::write(junk.join("notes.txt"), "x").unwrap();
    assert!(SweepDir::open(&junk, &spec, plan.runs()).is_err());
    for d in [full, one, cut, junk] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The verdict columns: the gain checker for super-twisting laws (Table 1 holds), the delayed
/// TDE condition for TDE laws, null for the others.
#[test]
fn verdicts_follow_the_checkers() {
    let spec = SweepSpec::from_toml(SMALL).unwrap();
    let plan = Plan::new(&spec).unwrap();
    let rows = run_batch(&plan, &[0, 1], None);
    assert_eq!(rows[0].get("gain_conditions_hold"), Some(&Cell::Bool(Some(true))));
    assert_eq!(rows[1].get("gain_conditions_hold"), Some(&Cell::Bool(None)));
    // The verdict is the radius below 1. At Table 1's M̄ × 1 the condition (sufficient, over
    // the worst of 17 poses of the perturbed model) fails narrowly; at M̄ × 0.5 it holds.
    let radius = |r: &Row| match r.get("tde_radius") {
        Some(Cell::F64(x)) => *x,
        _ => f64::NAN,
    };
    assert!(radius(&rows[0]) > 1.0 && radius(&rows[0]) < 1.1, "{}", radius(&rows[0]));
    assert_eq!(rows[0].get("tde_condition_holds"), Some(&Cell::Bool(Some(false))));
    assert!(radius(&rows[1]) > 0.5 && radius(&rows[1]) < 1.0, "{}", radius(&rows[1]));
    assert_eq!(rows[1].get("tde_condition_holds"), Some(&Cell::Bool(Some(true))));
    // Halving M̄ moves every μ into the stable range: the radius falls.
    assert!(radius(&rows[1]) < radius(&rows[0]));
    // The radius follows srex-sim's recommendation machinery: with one period of plant delay
    // the unaligned TDE loop at M̄ × 1 is unstable (issue "The SREx as built": the limit cycle).
    let mut delayed = spec.clone();
    delayed.plant_levels.delay_samples = Some(Level::Fixed(1));
    delayed.controllers.truncate(1);
    let p = Plan::new(&delayed).unwrap();
    let (r, ok) = tde_condition(&p.run(0).unwrap()).unwrap();
    assert!(!ok && r >= 1.0, "{r}");
}

/// A run replayed alone gives the row the sweep computes for it, bit for bit, and its
/// recording; out-of-range runs are errors naming the range.
#[test]
fn replay_gives_the_sweep_row_and_the_recording() {
    let spec = SweepSpec::from_toml(SMALL).unwrap();
    let plan = Plan::new(&spec).unwrap();
    let rows = run_batch(&plan, &[7], None);
    let (row, res) = replay(&plan, 7, None).unwrap().unwrap();
    assert!(same_rows(std::slice::from_ref(&row), &rows));
    assert_eq!(res.recording.len(), plan.run(7).unwrap().config.steps_for(0.3).unwrap());
    assert_eq!(row.get("rms_error_rad"), Some(&Cell::F64(res.metrics.rms_error_rad)));
    let e = replay(&plan, 12, None).unwrap_err();
    assert!(e.reason.contains("0 ..= 11"), "{e}");
    // Cancelled before it starts: nothing.
    let stop = AtomicBool::new(true);
    assert!(replay(&plan, 0, Some(&stop)).unwrap().is_none());
}
