//! The `mstfl` binary stopped by real signals at seeded-random instants: SIGINT and SIGTERM
//! finish the file being written, mark the run `interrupted` and exit 130 / 143; SIGKILL
//! leaves only complete files under final names (byte-identical to an uninterrupted run's)
//! and a streamed MCAP whose complete chunks hold a prefix of the run's messages.

mod common;

use common::*;
use srex_report::{LoggedMessage, read_mcap, read_mcap_prefix};
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(300);

fn simulate_args(out: &Path) -> Vec<String> {
    ["simulate", "--task", "elbow", "--plant", "analytic", "--duration", "8", "--out"].iter().map(|s| s.to_string()).chain([out.display().to_string()]).collect()
}

fn reproduce_args(out: &Path) -> Vec<String> {
    ["reproduce", "--profile", "ideal", "--plant", "analytic", "--duration", "0.2", "--threads", "2", "--out"].iter().map(|s| s.to_string()).chain([out.display().to_string()]).collect()
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// A complete run into `dir`; returns how long it took.
fn reference(args: &[String], dir: &Path) -> Duration {
    let t0 = Instant::now();
    let (st, err) = wait(spawn(&strs(args)), LIMIT);
    assert!(st.success(), "reference run failed: {err}");
    let m = check_manifest(dir);
    assert_eq!(m.status, "complete");
    t0.elapsed()
}

fn messages(path: &Path) -> Vec<LoggedMessage> {
    read_mcap(&std::fs::read(path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Files that differ between two runs of the same configuration: the table's timing line.
fn timed(rel: &str) -> bool {
    rel.ends_with("table.md")
}

/// Every final-named file of `dir` is byte-identical to the reference's (so none is
/// truncated); hidden temporaries are returned for the caller to look at.
fn finals_match_reference(dir: &Path, reference: &Path) -> Vec<String> {
    let mut partial = Vec::new();
    for f in files_under(dir) {
        if is_partial(&f) {
            partial.push(f);
        } else if f != "manifest.json" {
            let (got, want) = (std::fs::read(dir.join(&f)).unwrap(), std::fs::read(reference.join(&f)).unwrap_or_default());
            if timed(&f) {
                assert!(String::from_utf8_lossy(&got).contains("\nUnstable runs:"), "{f} is incomplete");
            } else {
                assert!(got == want, "{f}: {} bytes, the uninterrupted run's has {} bytes", got.len(), want.len());
            }
        }
    }
    partial
}

#[test]
fn simulate_stopped_by_sigint_or_sigterm_closes_its_log_and_says_interrupted() {
    // A 60 s run (several seconds of wall time, more in debug) signalled within 1 s of its
    // log appearing: the signal lands during the run.
    let mut rng = Rng(20261215);
    let mut stopped_in_run = 0;
    for (trial, (sig, code, name)) in [(SIGINT, 130, "SIGINT"), (SIGTERM, 143, "SIGTERM"), (SIGINT, 130, "SIGINT"), (SIGTERM, 143, "SIGTERM")].into_iter().enumerate() {
        let dir = fresh(&format!("sim-sig-{trial}"));
        let mut args = simulate_args(&dir);
        args[6] = "60".into();
        let mut child = spawn(&strs(&args));
        assert!(wait_for(&dir.join(".mstfltdc.partial.mcap"), &mut child, LIMIT), "the streamed log never appeared");
        let delay = rng.uniform(0.0, 1.0);
        std::thread::sleep(Duration::from_secs_f64(delay));
        if child.try_wait().unwrap().is_some() {
            println!("trial {trial}: finished before the signal ({delay:.2} s)");
            continue;
        }
        signal(&child, sig);
        let sent = Instant::now();
        let (st, err) = wait(child, LIMIT);
        let exit_after = sent.elapsed();
        assert_eq!(st.code(), Some(code), "trial {trial} ({name} after {delay:.2} s): {err}");
        assert!(err.contains(&format!("interrupted by {name}")) && !err.contains("panicked"), "{err}");
        let m = check_manifest(&dir);
        assert_eq!((m.status.as_str(), m.signal.as_deref()), ("interrupted", Some(name)));
        assert!(files_under(&dir).iter().all(|f| !is_partial(f)), "a graceful stop leaves no temporary: {:?}", files_under(&dir));
        // The log is a complete (indexed) MCAP holding every sample up to the one the run
        // stopped after: the metadata, then 5 messages per sample at t = k·t_s, k = 0, 1, …,
        // and the 3-D scene: /robot_description and /scene once, /tf at most 60 per second
        // of simulated time plus the last sample.
        let got = messages(&dir.join("mstfltdc.mcap"));
        let samples = m.details["samples"].as_u64().unwrap() as usize;
        let count = |topic: &str| got.iter().filter(|m| m.topic == topic).count();
        let scene = got.iter().filter(|m| srex_report::SCENE_TOPICS.contains(&m.topic.as_str())).count();
        assert_eq!(got.len() - scene, 1 + 5 * samples, "trial {trial}");
        assert_eq!((count("/robot_description"), count("/scene")), (1, 1), "trial {trial}");
        let ts = m.config["arguments"]["sample_period"].as_f64().unwrap();
        let tf = count("/tf") as f64;
        assert!(tf >= 1.0 && tf <= (samples as f64 * ts * srex_report::SCENE_RATE_HZ).floor() + 2.0, "trial {trial}: {tf} /tf messages for {samples} samples");
        assert_eq!(m.details["mcap_messages"].as_u64(), Some(got.len() as u64));
        let t: Vec<f64> = got.iter().filter(|m| m.topic == "/joint_state").map(|m| m.data["t"].as_f64().unwrap()).collect();
        assert!(t.iter().enumerate().all(|(k, &t)| t == k as f64 * ts), "trial {trial}: consecutive samples from t = 0");
        assert_eq!(got[0].topic, "/metadata");
        match m.details["stopped_at_s"].as_f64() {
            Some(stop) => {
                stopped_in_run += 1;
                assert_eq!(t.last().copied(), Some(stop), "the log ends at the sample the run stopped after");
                assert!(!dir.join("mstfltdc.csv").exists(), "the CSV of a stopped run is not written");
            }
            None => assert_eq!(samples, 48_000, "a run that completed before the signal has its whole log"),
        }
        println!("trial {trial}: {name} after {delay:.2} s: exit {code} after {:.3} s, {samples} samples logged, stopped at {} s", exit_after.as_secs_f64(), m.details["stopped_at_s"]);
    }
    assert!(stopped_in_run >= 1, "no signal landed during a run");
}

#[test]
fn simulate_killed_leaves_only_complete_files_and_a_readable_log_prefix() {
    let ref_dir = fresh("sim-kill-ref");
    let t_ref = reference(&simulate_args(&ref_dir), &ref_dir);
    let full = messages(&ref_dir.join("mstfltdc.mcap"));
    let mut rng = Rng(7);
    for trial in 0..6 {
        let dir = fresh(&format!("sim-kill-{trial}"));
        let mut child = spawn(&strs(&simulate_args(&dir)));
        assert!(wait_for(&dir.join(".mstfltdc.partial.mcap"), &mut child, LIMIT));
        let delay = rng.uniform(0.0, t_ref.as_secs_f64());
        std::thread::sleep(Duration::from_secs_f64(delay));
        let finished = child.try_wait().unwrap().is_some();
        if !finished {
            signal(&child, SIGKILL);
        }
        let (st, _) = wait(child, LIMIT);
        if finished {
            assert!(st.success());
            assert_eq!(check_manifest(&dir).status, "complete");
            continue;
        }
        assert_eq!(st.signal(), Some(SIGKILL));
        assert!(!dir.join("manifest.json").exists(), "a killed run has no manifest");
        let partial = finals_match_reference(&dir, &ref_dir);
        let mut readable = None;
        for p in &partial {
            if p.ends_with(".mcap") {
                let (msgs, _) = read_mcap_prefix(&std::fs::read(dir.join(p)).unwrap());
                assert!(!msgs.is_empty() && msgs[0].topic == "/metadata", "trial {trial}: the metadata chunk is flushed first");
                assert!(msgs[..] == full[..msgs.len()], "trial {trial}: the readable messages are the run's first ones");
                readable = Some(msgs.iter().filter(|m| m.topic == "/joint_state").count());
            }
        }
        println!("trial {trial}: SIGKILL after {delay:.2} s: final files {:?}, temporaries {partial:?}, samples readable in the streamed log {readable:?}", files_under(&dir).iter().filter(|f| !is_partial(f)).collect::<Vec<_>>());
    }
}

#[test]
fn reproduce_stopped_at_random_points_keeps_only_complete_listed_files() {
    let ref_dir = fresh("rep-ref");
    let t_ref = reference(&reproduce_args(&ref_dir), &ref_dir).as_secs_f64();
    let mut rng = Rng(42);
    for (trial, sig) in [SIGINT, SIGKILL, SIGTERM, SIGKILL, SIGINT].into_iter().enumerate() {
        let dir = fresh(&format!("rep-{trial}"));
        let child = spawn(&strs(&reproduce_args(&dir)));
        let delay = rng.uniform(0.1, t_ref);
        std::thread::sleep(Duration::from_secs_f64(delay));
        let mut child = child;
        if child.try_wait().unwrap().is_some() {
            println!("trial {trial}: finished before the signal ({delay:.2} s)");
            continue;
        }
        signal(&child, sig);
        let (st, err) = wait(child, LIMIT);
        let partial = finals_match_reference(&dir, &ref_dir);
        if sig == SIGKILL {
            assert_eq!(st.signal(), Some(SIGKILL));
            assert!(!dir.join("manifest.json").exists());
            println!("trial {trial}: SIGKILL after {delay:.2} s: {} final files, temporaries {partial:?}", files_under(&dir).len() - partial.len());
        } else {
            let (code, name) = if sig == SIGINT { (130, "SIGINT") } else { (143, "SIGTERM") };
            assert_eq!(st.code(), Some(code), "trial {trial} after {delay:.2} s: {err}");
            let m = check_manifest(&dir);
            assert_eq!((m.status.as_str(), m.signal.as_deref()), ("interrupted", Some(name)));
            assert!(partial.is_empty(), "{partial:?}");
            assert!(m.details["profiles_complete"].as_array().is_some_and(|a| a.is_empty()), "{}", m.details);
            println!("trial {trial}: {name} after {delay:.2} s: {} files listed", m.files.len());
        }
    }
}

#[test]
fn a_replacement_stopped_midway_never_mixes_old_and_new_runs() {
    let old = fresh("rep-replace");
    let t_ref = reference(&reproduce_args(&old), &old).as_secs_f64();
    let before = check_manifest(&old);
    // Without --force: refused, naming the directory and the flag; nothing changes.
    let (code, _, err) = mstfl(&strs(&reproduce_args(&old)));
    assert_eq!(code, 1);
    assert!(err.contains(&old.display().to_string()) && err.contains("previous run") && err.contains("--force"), "{err}");
    assert_eq!(check_manifest(&old), before);
    let mut args = reproduce_args(&old);
    args.extend(["--force".to_string(), "--seed".to_string(), "2".to_string()]);
    // Killed during the replacement: the old run is intact (its manifest still checks).
    let mut rng = Rng(3);
    let child = spawn(&strs(&args));
    std::thread::sleep(Duration::from_secs_f64(rng.uniform(0.2, 0.9 * t_ref)));
    let mut child = child;
    if child.try_wait().unwrap().is_none() {
        signal(&child, SIGKILL);
        let _ = wait(child, LIMIT);
        assert_eq!(check_manifest(&old), before, "the old run is untouched by a killed replacement");
    } else {
        let _ = wait(child, LIMIT);
    }
    // Interrupted: the new run (seed 2) replaces the old one whole.
    let child = spawn(&strs(&args));
    std::thread::sleep(Duration::from_secs_f64(rng.uniform(0.5, 0.9 * t_ref)));
    let mut child = child;
    if child.try_wait().unwrap().is_none() {
        signal(&child, SIGINT);
    }
    let (st, err) = wait(child, LIMIT);
    assert!(st.code() == Some(130) || st.success(), "{err}");
    let m = check_manifest(&old);
    assert_ne!(m.started_utc, before.started_utc);
    assert!(m.config["arguments"]["seed"] == 2, "the manifest is the new run's");
    if let Ok(text) = std::fs::read_to_string(old.join("metrics.json")) {
        assert!(text.contains("\"seed\": 2") && !text.contains("\"seed\": 1"), "metrics.json is the new run's");
    }
    for f in m.files.iter().filter(|f| f.path.ends_with(".mcap")) {
        let meta = messages(&old.join(&f.path)).into_iter().next().unwrap();
        assert_eq!(meta.data["seed"], 2, "{} is the new run's", f.path);
    }
    // No hidden sibling is left beside the run after a finished replacement (the killed
    // one's was removed by the next --force).
    let parent = old.parent().unwrap();
    let siblings: Vec<String> = std::fs::read_dir(parent).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).filter(|n| n.starts_with(".rep-replace.")).collect();
    assert!(siblings.is_empty(), "{siblings:?}");
}
