//! `mstfl sweep` driven as a user does: a small sweep completes and its parts read back, a
//! SIGINT mid-sweep leaves an interrupted sweep that the same command finishes with exactly
//! the rows of an uninterrupted one, bad specifications and another specification's
//! directory are refused naming the key or the directory, `--replay` gives the sweep row's
//! metrics bit for bit, and every example specification resolves.

mod common;

use common::*;
use serde_json::Value;
use srex_sweep::{Cell, Plan, Row, SweepSpec, read_part_rows};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(300);

/// A small sweep on the ideal analytic plant: `samples` halton samples × 2 controllers of
/// `duration_s` runs, `rows_per_part` rows per part.
fn spec(samples: usize, duration_s: f64, rows_per_part: usize) -> String {
    format!(
        r#"
name = "cli test"
seed = 3
sampling = "halton"
samples = {samples}
profile = "ideal"
plant = "analytic"
duration_s = {duration_s:?}

[plant_levels]
disturbance_scale = {{ range = [0.0, 2.0] }}

[[controllers]]
name = "MSTFLTDC paper"
preset = "paper"
law = "MSTFLTDC"

[[controllers]]
name = "TDC"
preset = "custom"
law = "TDC"
gains = {{ omega = 20.0 }}
m_bar_scale = 0.5

[output]
rows_per_part = {rows_per_part}
"#
    )
}

fn write_spec(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// Every row of every part of `out`, sorted by run.
fn rows(out: &Path) -> Vec<Row> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(out.join("parts")).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "parquet") {
            v.extend(read_part_rows(std::fs::read(&p).unwrap().into()).unwrap_or_else(|e| panic!("{}: {e}", p.display())));
        }
    }
    v.sort_by_key(|r| r.run());
    v
}

fn part_count(out: &Path) -> usize {
    std::fs::read_dir(out.join("parts")).unwrap().flatten().filter(|e| e.path().extension().is_some_and(|x| x == "parquet")).count()
}

/// Exact equality of two rows: every column, in order, floats by their bits.
fn assert_same_rows(a: &[Row], b: &[Row]) {
    assert_eq!(a.len(), b.len(), "row counts");
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.cells.len(), y.cells.len(), "run {:?}: column counts", x.run());
        for ((n1, c1), (n2, c2)) in x.cells.iter().zip(&y.cells) {
            assert_eq!(n1, n2, "run {:?}: column order", x.run());
            match (c1, c2) {
                (Cell::F64(p), Cell::F64(q)) => assert_eq!(p.to_bits(), q.to_bits(), "run {:?}, {n1}: {p} vs {q}", x.run()),
                _ => assert_eq!(c1, c2, "run {:?}, {n1}", x.run()),
            }
        }
    }
}

fn status(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("status.json")).unwrap()).unwrap()
}

fn f64_of(row: &Row, col: &str) -> f64 {
    match row.get(col) {
        Some(Cell::F64(x)) => *x,
        other => panic!("column {col}: {other:?}"),
    }
}

/// A float of metrics.json (a number, or "NaN" / "Infinity" / "-Infinity").
fn json_f64(v: &Value) -> f64 {
    match v {
        Value::Number(n) => n.as_f64().unwrap(),
        Value::String(s) if s == "NaN" => f64::NAN,
        Value::String(s) if s == "Infinity" => f64::INFINITY,
        Value::String(s) if s == "-Infinity" => f64::NEG_INFINITY,
        other => panic!("not a float: {other}"),
    }
}

/// Bitwise float equality, every NaN equal (JSON keeps no NaN payload).
fn same_f64(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn a_small_sweep_completes_resumes_to_nothing_and_refuses_another_spec() {
    let t0 = Instant::now();
    let dir = fresh("sweep-small");
    let spec_path = write_spec(&dir, "small.toml", &spec(4, 0.3, 3));
    let out = dir.join("out");
    let args = ["sweep", &s(&spec_path), "--out", &s(&out), "--threads", "2", "--no-progress"];
    let (code, stdout, stderr) = mstfl(&args);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(stdout.contains("complete: 8 of 8 runs done (4 samples × 2 controllers)"), "{stdout}");
    // 0.3 s runs end inside srex-sim's transient: the verdicts after it judge nothing.
    assert!(srex_sim::TRANSIENT_S + srex_sim::LIMIT_CYCLE_MIN_WINDOW_S > 0.3 && stderr.contains("warning: the runs last 0.3 s"), "{stderr}");
    assert!(stdout.contains(&format!("pandas.read_parquet(\"{}\")", s(&out.join("parts")))), "{stdout}");
    assert!(!stdout.contains("resumed"), "{stdout}");
    assert_eq!(status(&out)["status"], "complete");
    assert_eq!(status(&out)["runs_done"], 8);
    // 8 rows in parts of at most 3: every run once, in the numbering of the plan (run r is
    // sample r / 2 with controller r mod 2).
    let got = rows(&out);
    assert!(part_count(&out) >= 3, "{} parts", part_count(&out));
    assert_eq!(got.iter().map(|r| r.run().unwrap()).collect::<Vec<_>>(), (0..8).collect::<Vec<_>>());
    for (r, row) in got.iter().enumerate() {
        assert_eq!(row.get("sample"), Some(&Cell::U64(r as u64 / 2)));
        assert_eq!(row.get("controller"), Some(&Cell::Str(if r % 2 == 0 { "MSTFLTDC paper" } else { "TDC" }.into())));
        assert_eq!(row.get("error"), Some(&Cell::Str(String::new())));
        let rms = f64_of(row, "rms_error_rad");
        assert!(rms.is_finite() && rms > 0.0, "run {r}: {rms}");
        let d = f64_of(row, "disturbance_scale");
        assert!((0.0..=2.0).contains(&d), "run {r}: {d}");
    }

    // The same command again: nothing to compute, the rows unchanged.
    let parts_before = part_count(&out);
    let (code, stdout, stderr) = mstfl(&args);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("resumed: 8 runs already done"), "{stdout}");
    assert!(stdout.contains("this session  0 runs"), "{stdout}");
    assert_eq!(part_count(&out), parts_before);
    assert_same_rows(&rows(&out), &got);

    // Another specification into the same directory is refused; nothing changes.
    let other = write_spec(&dir, "other.toml", &spec(4, 0.3, 3).replace("seed = 3", "seed = 4"));
    let files = files_under(&out);
    let (code, _, stderr) = mstfl(&["sweep", &s(&other), "--out", &s(&out), "--no-progress"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains(&s(&out)) && stderr.contains("different sweep"), "{stderr}");
    assert_eq!(files_under(&out), files);
    assert_same_rows(&rows(&out), &got);
    println!("small sweep test: {:.1} s", t0.elapsed().as_secs_f64());
}

#[test]
fn sigint_mid_sweep_then_the_same_command_gives_the_uninterrupted_rows() {
    let t0 = Instant::now();
    let dir = fresh("sweep-sigint");
    // 6 s runs: the 14 runs after the first part take seconds, so the signal lands mid-sweep.
    let spec_path = write_spec(&dir, "sixteen.toml", &spec(8, 6.0, 2));
    // The reference: uninterrupted.
    let reference = dir.join("reference");
    let (code, _, stderr) = mstfl(&["sweep", &s(&spec_path), "--out", &s(&reference), "--threads", "2", "--no-progress"]);
    assert_eq!(code, 0, "{stderr}");
    let want = rows(&reference);
    assert_eq!(want.len(), 16);
    let t_ref = t0.elapsed();

    // One worker, so parts appear one after another; SIGINT once the first part is there.
    let out = dir.join("out");
    let args = ["sweep", &s(&spec_path), "--out", &s(&out), "--threads", "1", "--no-progress"];
    let mut child = spawn(&args);
    assert!(wait_for(&out.join("parts").join("part-000000.parquet"), &mut child, LIMIT), "the first part never appeared");
    assert!(child.try_wait().unwrap().is_none(), "the sweep finished before the signal (reference took {t_ref:?}); make the runs longer");
    signal(&child, SIGINT);
    let (st, stderr) = wait(child, LIMIT);
    assert_eq!(st.code(), Some(130), "{stderr}");
    let partial = rows(&out);
    let n = partial.len();
    assert!((2..16).contains(&n), "{n} runs done");
    assert!(stderr.contains(&format!("interrupted by SIGINT: {n} of 16 runs done; run the same command again to resume")), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let st = status(&out);
    assert_eq!((st["status"].as_str(), st["runs_done"].as_u64()), (Some("interrupted"), Some(n as u64)));
    assert!(files_under(&out).iter().all(|f| !is_partial(f)), "{:?}", files_under(&out));
    // The rows written are the reference's rows of those runs.
    let subset: Vec<Row> = partial.iter().map(|r| want[r.run().unwrap() as usize].clone()).collect();
    assert_same_rows(&partial, &subset);

    // The same command resumes: only the missing runs are computed; the union is exactly
    // the uninterrupted sweep's rows.
    let (code, stdout, stderr) = mstfl(&args);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains(&format!("resumed: {n} runs already done")), "{stdout}");
    assert!(stdout.contains(&format!("this session  {} runs", 16 - n)), "{stdout}");
    assert_eq!(status(&out)["status"], "complete");
    assert_same_rows(&rows(&out), &want);
    println!("sigint test: {n} of 16 runs before the signal; {:.1} s (reference {:.1} s)", t0.elapsed().as_secs_f64(), t_ref.as_secs_f64());
}

#[test]
fn bad_specifications_fail_naming_the_file_and_the_key() {
    let dir = fresh("sweep-bad");
    let good = spec(2, 0.3, 3);
    let cases = [
        (good.replace("duration_s = 0.3", "duration_s = 0.3\ndurration_s = 1.0"), vec!["durration_s"]),
        // Checked on each run's configuration: the run and srex-sim's field are named.
        (good.replace("disturbance_scale = { range = [0.0, 2.0] }", "disturbance_scale = { range = [0.0, 2.0] }\ndelay_samples = { values = [0, 99] }"), vec!["run 0", "timing.actuation_delay_samples", "99"]),
        (good.replace("profile = \"ideal\"", "profile = \"exo\""), vec!["profile", "exo"]),
        (good.replace("gains = { omega = 20.0 }", "gains = { omega = 20.0, rho = 3.0 }"), vec!["controllers[1].gains.rho"]),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        let p = write_spec(&dir, &format!("bad-{i}.toml"), text);
        let out = dir.join(format!("out-{i}"));
        let (code, stdout, stderr) = mstfl(&["sweep", &s(&p), "--out", &s(&out), "--no-progress"]);
        assert_eq!(code, 1, "case {i}: {stdout}{stderr}");
        assert!(stderr.contains(&s(&p)), "case {i} names the file: {stderr}");
        for n in needles {
            assert!(stderr.contains(n), "case {i} names {n}: {stderr}");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists(), "case {i}: nothing is written for a bad specification");
    }
    let missing = dir.join("missing.toml");
    let (code, _, stderr) = mstfl(&["sweep", &s(&missing), "--out", &s(&dir.join("o"))]);
    assert_eq!(code, 1);
    assert!(stderr.contains(&s(&missing)), "{stderr}");
    // Usage errors are clap's (exit 2): no --out, --force without --replay.
    let p = write_spec(&dir, "good.toml", &good);
    assert_eq!(mstfl(&["sweep", &s(&p)]).0, 2);
    assert_eq!(mstfl(&["sweep", &s(&p), "--out", &s(&dir.join("o")), "--force"]).0, 2);
    let (code, _, stderr) = mstfl(&["sweep", &s(&p), "--out", &s(&dir.join("o")), "--threads", "100000"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--threads"), "{stderr}");
}

#[test]
fn replay_writes_the_run_with_the_sweep_rows_metrics_bit_for_bit() {
    let t0 = Instant::now();
    let dir = fresh("sweep-replay");
    let spec_path = write_spec(&dir, "two.toml", &spec(2, 0.3, 8));
    let out = dir.join("out");
    let (code, _, stderr) = mstfl(&["sweep", &s(&spec_path), "--out", &s(&out), "--threads", "2", "--no-progress"]);
    assert_eq!(code, 0, "{stderr}");
    let sweep_rows = rows(&out);
    {
        let r = 2usize;
        let row = &sweep_rows[r];
        let run_dir = dir.join(format!("run-{r}"));
        let (code, stdout, stderr) = mstfl(&["sweep", &s(&spec_path), "--replay", &r.to_string(), "--out", &s(&run_dir)]);
        assert_eq!(code, 0, "{stdout}{stderr}");
        assert!(stdout.contains(&format!("run {r} of sweep \"cli test\"")), "{stdout}");
        let m = check_manifest(&run_dir);
        assert_eq!(m.status, "complete");
        assert_eq!(m.command, "mstfl sweep --replay");
        let stem = format!("run-{r:06}");
        let files = files_under(&run_dir);
        for f in ["metrics.json".to_string(), format!("{stem}.mcap"), format!("{stem}.csv")] {
            assert!(files.contains(&f), "{f} missing: {files:?}");
        }
        assert!(files.iter().any(|f| f.starts_with(&stem) && f.ends_with(".png")), "no figure: {files:?}");
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(run_dir.join("metrics.json")).unwrap()).unwrap();
        assert_eq!(doc["run"], r);
        // srex-sim's metrics of the replayed run are the sweep row's, bit for bit: every
        // metric (per-joint ones as the row's `name_0 … name_6`), none left unchecked.
        let metrics = doc["metrics"].as_object().unwrap();
        assert!(metrics.len() >= 20, "{} metrics", metrics.len());
        for (k, v) in metrics {
            match v {
                Value::Array(xs) => {
                    assert_eq!(xs.len(), 7, "{k}");
                    for (j, x) in xs.iter().enumerate() {
                        let (a, b) = (json_f64(x), f64_of(row, &format!("{k}_{j}")));
                        assert!(same_f64(a, b), "run {r}, {k}[{j}]: replay {a:e}, sweep {b:e}");
                    }
                }
                _ => {
                    let (a, b) = (json_f64(v), f64_of(row, k));
                    assert!(same_f64(a, b), "run {r}, {k}: replay {a:e}, sweep {b:e}");
                }
            }
        }
        for k in ["rms_error_rad", "max_error_rad", "chattering", "rms_torque_nm", "max_error_steady_rad"] {
            assert!(metrics.contains_key(k), "{k}");
        }
        // ...and so is the whole row metrics.json carries (every input and verdict too).
        let jrow = doc["row"].as_object().unwrap();
        assert_eq!(jrow.len(), row.cells.len());
        for (name, cell) in &row.cells {
            let v = &jrow[name];
            let ok = match cell {
                Cell::F64(x) => same_f64(json_f64(v), *x),
                Cell::U64(x) => v.as_u64() == Some(*x),
                Cell::I64(x) => v.as_i64() == Some(*x),
                Cell::Bool(b) => v.as_bool() == *b,
                Cell::Str(t) => v.as_str() == Some(t.as_str()),
            };
            assert!(ok, "run {r}, {name}: replay {v}, sweep {cell:?}");
        }
        assert_eq!(doc["stable"].as_bool(), match row.get("stable") {
            Some(Cell::Bool(b)) => *b,
            _ => None,
        });
        // The CSV holds one line per sample of the 0.3 s run.
        let csv = std::fs::read_to_string(run_dir.join(format!("{stem}.csv"))).unwrap();
        let samples = csv.lines().count() - 1;
        assert!(samples >= 200, "{samples} samples");
        let log = srex_report::read_mcap(&std::fs::read(run_dir.join(format!("{stem}.mcap"))).unwrap()).unwrap();
        assert_eq!(log.iter().filter(|m| m.topic == "/joint_state").count(), samples);
    }
    // Out of range: names the range, writes nothing.
    let (code, _, stderr) = mstfl(&["sweep", &s(&spec_path), "--replay", "4", "--out", &s(&dir.join("run-4"))]);
    assert_eq!(code, 1);
    assert!(stderr.contains("0 ..= 3"), "{stderr}");
    assert!(!dir.join("run-4").exists());
    println!("replay test: {:.1} s", t0.elapsed().as_secs_f64());
}

fn examples() -> Vec<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sweeps");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())).flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect();
    v.sort();
    v
}

#[test]
fn every_example_specification_resolves_and_documents_every_line() {
    let files = examples();
    assert!(files.len() >= 2, "{files:?}");
    let mut plans = std::collections::BTreeMap::new();
    for p in &files {
        let text = std::fs::read_to_string(p).unwrap();
        let spec = SweepSpec::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let plan = Plan::new(&spec).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        for (i, line) in text.lines().enumerate() {
            let l = line.trim();
            assert!(l.is_empty() || l.contains('#'), "{}:{}: undocumented line {l:?}", p.display(), i + 1);
        }
        plans.insert(p.file_name().unwrap().to_string_lossy().into_owned(), (spec, plan));
    }
    // The population study: 2 sexes × BMI {5, 50, 95} × delay {0..3} × disturbance {0, 1, 3}
    // on srex, analytic, whole task, three controllers.
    let (spec, plan) = &plans["population.toml"];
    assert_eq!((spec.profile.as_str(), spec.plant.as_str(), spec.duration_s), ("srex", "analytic", None));
    assert_eq!((plan.samples(), plan.runs()), (72, 216));
    let names: Vec<&str> = spec.controllers.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["MSTFLTDC recommended", "STSMC tuned", "TDC tuned"]);
    let mut seen = std::collections::BTreeSet::new();
    for smp in 0..plan.samples() {
        let v = plan.sample_values(smp).unwrap();
        assert_eq!(v.height_percentile, 50.0);
        seen.insert((v.sex.clone(), v.bmi_percentile.to_bits(), v.delay_samples, v.disturbance_scale.to_bits()));
    }
    assert_eq!(seen.len(), 72, "every combination once");
    for v in seen {
        assert!([5.0, 50.0, 95.0].contains(&f64::from_bits(v.1)) && v.2 <= 3 && [0.0, 1.0, 3.0].contains(&f64::from_bits(v.3)), "{v:?}");
    }
    // The quick try: 3 s runs (the verdicts need samples after the 1 s transient), the same controllers.
    let (quick, quick_plan) = &plans["quick.toml"];
    assert_eq!((quick.profile.as_str(), quick.plant.as_str(), quick.duration_s), ("srex", "analytic", Some(3.0)));
    // Long enough that the verdicts after srex-sim's transient have samples to judge.
    assert!(quick.duration_s.is_some_and(|d| d >= srex_sim::TRANSIENT_S + 1.0), "{:?}", quick.duration_s);
    assert_eq!(quick.controllers, spec.controllers);
    assert!(quick_plan.runs() < plan.runs());
}

#[test]
fn dry_run_lists_the_plan_and_runs_nothing() {
    let p = examples().into_iter().find(|p| p.ends_with("population.toml")).unwrap();
    let dir = fresh("sweep-dry");
    let out = dir.join("out");
    let (code, stdout, stderr) = mstfl(&["sweep", &s(&p), "--dry-run", "--out", &s(&out)]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("samples      72") && stdout.contains("runs         216"), "{stdout}");
    assert!(stdout.contains("controllers  3: \"MSTFLTDC recommended\", \"STSMC tuned\", \"TDC tuned\""), "{stdout}");
    // The first runs: sample 0 with each controller, then sample 1 (the last varying level
    // in srex-sweep's LEVELS order, the delay, moves fastest in a grid).
    let lines: Vec<&str> = stdout.lines().filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit())).collect();
    assert_eq!(lines.len(), 10, "{stdout}");
    let cols = |l: &str| l.split_whitespace().map(str::to_string).collect::<Vec<_>>();
    let (r0, r1, r3) = (cols(lines[0]), cols(lines[1]), cols(lines[3]));
    assert_eq!((r0[0].as_str(), r0[1].as_str(), r0[2].as_str(), r0[7].as_str(), r0[8].as_str()), ("0", "0", "female", "0", "0"));
    assert!(lines[0].ends_with("MSTFLTDC recommended") && lines[1].ends_with("STSMC tuned") && lines[2].ends_with("TDC tuned"), "{stdout}");
    assert_eq!(r1[1], "0");
    assert_eq!((r3[1].as_str(), r3[7].as_str(), r3[8].as_str()), ("1", "1", "0"));
    assert!(!out.exists(), "a dry run writes nothing");
    assert!(!stderr.contains("warning"), "the whole task is longer than the transient: {stderr}");
}
