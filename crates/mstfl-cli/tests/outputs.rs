//! What `mstfl` writes and how it fails: a used `--out` is refused or replaced whole
//! (`--force`), a full disk (a small tmpfs, and `/dev/full` as standard output) is an error
//! naming the file with no truncated file under a final name, and `--json` keeps NaN.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(300);

/// A short simulate into `out` (0.5 s unless `extra` has `--duration`).
fn sim(out: &Path, extra: &[&str]) -> (i32, String, String) {
    let out = out.display().to_string();
    let mut args = vec!["simulate", "--task", "elbow", "--plant", "analytic", "--out", &out];
    if !extra.contains(&"--duration") {
        args.extend(["--duration", "0.5"]);
    }
    args.extend_from_slice(extra);
    mstfl(&args)
}

#[test]
fn a_used_out_directory_is_refused_unless_force_and_force_replaces_it_whole() {
    let dir = fresh("used");
    let (code, _, err) = sim(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    let first = check_manifest(&dir);
    assert_eq!(first.status, "complete");
    assert_eq!(first.command, "mstfl simulate");
    assert_eq!(first.config["arguments"]["duration"], 0.5, "the arguments, defaults filled in");
    assert!(first.config["run_config"].as_str().is_some_and(|s| s.starts_with("RunConfig {")), "the resolved configuration");
    assert!(first.library.version == env!("CARGO_PKG_VERSION"));
    // Again without --force: refused, the run untouched.
    let (code, _, err) = sim(&dir, &["--seed", "2"]);
    assert_eq!(code, 1);
    assert!(err.contains(&format!("using {}: the directory holds a previous run (manifest status: complete)", dir.display())) && err.contains("--force"), "{err}");
    assert_eq!(check_manifest(&dir), first);
    // With --force: the new run, whole.
    let (code, _, err) = sim(&dir, &["--seed", "2", "--force"]);
    assert_eq!(code, 0, "{err}");
    let second = check_manifest(&dir);
    assert_eq!(second.config["arguments"]["seed"], 2);
    assert_ne!(second.files, first.files);
    // A directory with other files is never replaced.
    let other = fresh("not-a-run");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let (code, _, err) = sim(&other, &["--force"]);
    assert_eq!(code, 1);
    assert!(err.contains("does not look like a run directory") && err.contains("--force replaces only a run directory"), "{err}");
    assert_eq!(std::fs::read_to_string(other.join("notes.txt")).unwrap(), "mine");
    // A bad option creates nothing.
    let never = fresh("never");
    let (code, _, err) = mstfl(&["simulate", "--duration", "nan", "--out", &never.display().to_string()]);
    assert_ne!(code, 0);
    assert!(err.contains("duration_s") && !never.exists(), "{err}");
}

#[test]
fn a_killed_run_is_recognised_and_replaced_with_force() {
    let dir = fresh("killed");
    let d = dir.display().to_string();
    let mut child = spawn(&["simulate", "--task", "elbow", "--plant", "analytic", "--duration", "60", "--out", &d]);
    assert!(wait_for(&dir.join(".mstfltdc.partial.mcap"), &mut child, LIMIT));
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, SIGKILL);
    let _ = wait(child, LIMIT);
    assert!(!dir.join("manifest.json").exists());
    let (code, _, err) = sim(&dir, &[]);
    assert_eq!(code, 1);
    assert!(err.contains("holds a previous run (no manifest)") && err.contains("--force"), "{err}");
    let (code, _, err) = sim(&dir, &["--force"]);
    assert_eq!(code, 0, "{err}");
    check_manifest(&dir);
    assert!(files_under(&dir).iter().all(|f| !is_partial(f)), "the killed run's temporary is gone with it");
}

#[test]
fn json_output_keeps_nan() {
    // A 0.5 s run is shorter than the limit-cycle window: its oscillation periods are NaN.
    let (code, out, err) = mstfl(&["simulate", "--controller", "stsmc", "--task", "elbow", "--plant", "analytic", "--duration", "0.5", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let periods = v["oscillation_period_s"].as_array().unwrap();
    assert_eq!(periods.len(), 7);
    assert!(periods.iter().all(|p| p == "NaN"), "{periods:?}");
    assert!(srex_report::json::number(&periods[0]).is_some_and(f64::is_nan));
    fn no_null(v: &serde_json::Value, at: &str) {
        match v {
            serde_json::Value::Null => panic!("{at} is null"),
            serde_json::Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| no_null(x, &format!("{at}[{i}]"))),
            serde_json::Value::Object(o) => o.iter().for_each(|(k, x)| no_null(x, &format!("{at}.{k}"))),
            _ => {}
        }
    }
    for (k, x) in v.as_object().unwrap() {
        if k != "fault" && k != "stopped_at_s" {
            no_null(x, k);
        }
    }
    for k in ["rms_error_rad", "chattering", "controller", "gains", "seed", "stable", "unstable_reasons", "fault", "stopped_at_s"] {
        assert!(v.get(k).is_some(), "--json lacks {k}");
    }
}

#[test]
fn reproduce_json_is_its_metrics_file_and_keeps_nan() {
    let dir = fresh("rep-json");
    let d = dir.display().to_string();
    let (code, out, err) = mstfl(&["reproduce", "--profile", "ideal", "--plant", "analytic", "--duration", "0.2", "--threads", "2", "--no-files", "--json", "--out", &d]);
    assert_eq!(code, 0, "{err}");
    let file = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
    assert_eq!(out.trim_end(), file);
    assert!(file.contains("\"NaN\"") && !file.contains("null"), "NaN is spelled out, never null");
    let m = check_manifest(&dir);
    assert_eq!(m.files.iter().map(|f| f.path.as_str()).collect::<Vec<_>>(), ["metrics.json", "table.md"]);
}

#[test]
fn a_full_standard_output_is_an_error_not_a_panic() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        println!("skipped: /dev/full is not available here");
        return;
    };
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mstfl"))
        .args(["simulate", "--task", "elbow", "--plant", "analytic", "--duration", "0.1", "--json"])
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("error: writing standard output: No space left on device (os error 28)") && !err.contains("panicked"), "{err}");
}

/// A tmpfs of `size` bytes mounted on a fresh directory, unmounted when dropped.
struct Tmpfs(PathBuf);
impl Tmpfs {
    fn mount(name: &str, size: u64) -> Result<Self, String> {
        if !cfg!(target_os = "linux") {
            return Err("tmpfs is Linux-only".into());
        }
        let uid = std::process::Command::new("id").arg("-u").output().map_err(|e| format!("id -u: {e}"))?;
        if String::from_utf8_lossy(&uid.stdout).trim() != "0" {
            return Err("mounting a tmpfs needs root".into());
        }
        let dir = fresh(name);
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let st = std::process::Command::new("mount").args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"]).arg(&dir).output().map_err(|e| format!("mount: {e}"))?;
        if !st.status.success() {
            return Err(format!("mount -t tmpfs failed: {}", String::from_utf8_lossy(&st.stderr).trim()));
        }
        Ok(Self(dir))
    }
}
impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).output();
    }
}

#[test]
fn a_full_disk_names_the_file_and_leaves_no_truncated_file() {
    // The sizes from a run on the normal disk: its MCAP and CSV.
    let probe = fresh("disk-probe");
    let (code, _, err) = sim(&probe, &["--duration", "2"]);
    assert_eq!(code, 0, "{err}");
    let size = |f: &str| std::fs::metadata(probe.join(f)).unwrap().len();
    let (mcap, csv) = (size("mstfltdc.mcap"), size("mstfltdc.csv"));
    assert!(csv > mcap, "the CSV ({csv} B) is the larger file ({mcap} B MCAP)");
    // (disk size, the file that cannot be written)
    for (bytes, victim) in [(mcap / 2, "mstfltdc.mcap"), (mcap + (csv - mcap).min(mcap) / 2 + 64 * 1024, "mstfltdc.csv")] {
        let disk = match Tmpfs::mount(&format!("disk-{victim}"), bytes) {
            Ok(d) => d,
            Err(why) => {
                println!("skipped: {why}");
                return;
            }
        };
        let run = disk.0.join("run");
        let (code, _, err) = sim(&run, &["--duration", "2"]);
        assert_eq!(code, 1, "{err}");
        let want = format!("writing {}: No space left on device (os error 28)", run.join(victim).display());
        assert!(err.contains(&want) && !err.contains("panicked"), "want {want:?} in: {err}");
        // No final-named file is truncated: each is complete or absent.
        assert!(!run.join(victim).exists());
        for f in files_under(&run) {
            if f.ends_with(".mcap") && !is_partial(&f) {
                srex_report::read_mcap(&std::fs::read(run.join(&f)).unwrap()).unwrap_or_else(|e| panic!("{f}: {e}"));
                assert_eq!(std::fs::read(run.join(&f)).unwrap(), std::fs::read(probe.join(&f)).unwrap(), "{f} is the whole log");
            }
            assert!(!is_partial(&f), "the failed file's temporary is removed: {f}");
        }
        // The manifest, if the disk had room for it, says failed and names the file.
        if run.join("manifest.json").exists() {
            let m = check_manifest(&run);
            assert_eq!(m.status, "failed");
            assert!(m.error.as_deref().is_some_and(|e| e.contains(victim)), "{:?}", m.error);
        }
        println!("disk of {bytes} B: {err}");
    }
    // A reproduction whose metrics.json does not fit: no metrics.json at all.
    let disk = match Tmpfs::mount("disk-metrics", 48 * 1024) {
        Ok(d) => d,
        Err(why) => return println!("skipped: {why}"),
    };
    let run = disk.0.join("rep");
    let (code, _, err) = mstfl(&["reproduce", "--profile", "ideal", "--plant", "analytic", "--duration", "0.2", "--threads", "2", "--no-files", "--out", &run.display().to_string()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains(&format!("writing {}: No space left on device", run.join("metrics.json").display())), "{err}");
    assert!(!run.join("metrics.json").exists() && files_under(&run).iter().all(|f| !is_partial(f)));
}
