//! Run directories: the manifest is written last and lists every file with its size and
//! SHA-256 (checked against `sha256sum`); a used directory is refused, or replaced whole
//! (never mixed), and only if it looks like a run; a failed replacement keeps the old run.

use serde_json::json;
use srex_report::atomic::FileOp;
use srex_report::run_dir::{MANIFEST, MANIFEST_FORMAT, Manifest, Refusal, RunDir, Status};
use std::path::{Path, PathBuf};

fn fresh(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("run-dir").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.parent().unwrap()).unwrap();
    d
}

/// SHA-256 by coreutils' `sha256sum` (an independent implementation), when it is installed.
fn sha256sum(p: &Path) -> Option<String> {
    let out = std::process::Command::new("sha256sum").arg(p).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).split_whitespace().next().unwrap_or_default().to_string())
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn write_run(dir: &Path, replace: bool, tag: &str) -> Result<Manifest, srex_report::atomic::FileError> {
    let mut run = RunDir::create(dir, replace, "test", json!({"tag": tag, "x": f64::NAN.to_string()}))?;
    let root = run.root().to_path_buf();
    run.write_bytes(&root.join("a.csv"), format!("t,q\n0,{tag}\n").as_bytes())?;
    run.create_dir(&root.join("figures"))?;
    run.write_bytes(&root.join("figures/b.json"), b"{}")?;
    Ok(run.finish(Status::Complete, json!({"tag": tag}))?.manifest)
}

#[test]
fn the_manifest_lists_every_file_with_its_size_and_hash() {
    let dir = fresh("manifest");
    let m = write_run(&dir, false, "one").unwrap();
    assert_eq!(names(&dir), ["a.csv", "figures", MANIFEST]);
    let back = Manifest::read(&dir).unwrap();
    assert_eq!(back, m);
    assert_eq!((back.format.as_str(), back.status.as_str(), back.command.as_str()), (MANIFEST_FORMAT, "complete", "test"));
    assert_eq!(back.files.iter().map(|f| f.path.as_str()).collect::<Vec<_>>(), ["a.csv", "figures/b.json"]);
    assert_eq!(back.config["tag"], "one");
    assert_eq!(back.library.version, env!("CARGO_PKG_VERSION"));
    assert!(back.started_utc <= back.ended_utc && back.elapsed_s >= 0.0);
    for f in &back.files {
        let p = dir.join(&f.path);
        assert_eq!(f.bytes, std::fs::metadata(&p).unwrap().len());
        match sha256sum(&p) {
            Some(want) => assert_eq!(f.sha256, want, "{}", f.path),
            None => println!("sha256sum not installed: hash of {} not cross-checked", f.path),
        }
    }
    back.verify(&dir).unwrap();
    // A file changed after the run fails the check, naming it.
    std::fs::write(dir.join("a.csv"), "t,q\n0,tampered\n").unwrap();
    let e = back.verify(&dir).unwrap_err();
    assert!(e.to_string().contains("a.csv") && e.to_string().contains("the manifest lists"), "{e}");
}

#[test]
fn a_used_directory_is_refused_or_replaced_whole() {
    let dir = fresh("replace");
    write_run(&dir, false, "old").unwrap();
    std::fs::write(dir.join("old-only.csv"), "x\n").unwrap();
    // Refused without replace, naming the directory and what it holds.
    let e = RunDir::create(&dir, false, "test", json!({})).err().unwrap();
    assert_eq!(e.op, FileOp::Using);
    assert_eq!(e.to_string(), format!("using {}: the directory holds a previous run (manifest status: complete)", dir.display()));
    // Replaced: the old files are gone (old-only.csv too), the new manifest is in place.
    let m = write_run(&dir, true, "new").unwrap();
    assert_eq!(names(&dir), ["a.csv", "figures", MANIFEST]);
    assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "t,q\n0,new\n");
    assert_eq!(Manifest::read(&dir).unwrap(), m);
    let parent = dir.parent().unwrap();
    assert!(names(parent).iter().all(|n| !n.starts_with(".replace.")), "no hidden sibling left: {:?}", names(parent));
}

#[test]
fn a_replacement_is_invisible_until_it_finishes_and_a_failed_one_keeps_the_old_run() {
    let dir = fresh("failed-replacement");
    write_run(&dir, false, "old").unwrap();
    let mut run = RunDir::create(&dir, true, "test", json!({})).unwrap();
    let root = run.root().to_path_buf();
    assert_ne!(root, dir, "a replacement is written beside the directory");
    run.write_bytes(&root.join("a.csv"), b"t,q\n0,new\n").unwrap();
    assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "t,q\n0,old\n", "the old run is untouched while the new one is written");
    let f = run.finish(Status::Failed { error: "writing x: No space left on device (os error 28)".into() }, json!({})).unwrap();
    assert!(f.kept_previous);
    assert!(!root.exists(), "the failed replacement is removed");
    assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "t,q\n0,old\n");
    assert_eq!(Manifest::read(&dir).unwrap().status, "complete");
    // An unfinished replacement (dropped: an early return) also leaves the old run as it was.
    let run = RunDir::create(&dir, true, "test", json!({})).unwrap();
    let root = run.root().to_path_buf();
    drop(run);
    assert!(!root.exists());
    Manifest::read(&dir).unwrap().verify(&dir).unwrap();
}

#[test]
fn an_interrupted_or_failed_run_in_place_says_so() {
    let dir = fresh("statuses");
    let mut run = RunDir::create(&dir, false, "test", json!({})).unwrap();
    run.write_bytes(&dir.join("a.csv"), b"1\n").unwrap();
    run.finish(Status::Interrupted { signal: "SIGINT".into() }, json!({"stopped_at_s": 1.25})).unwrap();
    let m = Manifest::read(&dir).unwrap();
    assert_eq!((m.status.as_str(), m.signal.as_deref(), m.error.as_deref()), ("interrupted", Some("SIGINT"), None));
    assert_eq!(m.details["stopped_at_s"], 1.25);
    assert_eq!(srex_report::run_dir::refusal(&dir).unwrap(), Refusal::UsedByRun(Some("interrupted".into())));
    let dir = fresh("statuses-failed");
    let run = RunDir::create(&dir, false, "test", json!({})).unwrap();
    run.finish(Status::Failed { error: "boom".into() }, json!({})).unwrap();
    let m = Manifest::read(&dir).unwrap();
    assert_eq!((m.status.as_str(), m.error.as_deref()), ("failed", Some("boom")));
}

#[test]
fn only_a_run_directory_is_replaced() {
    // Files a run never writes: refused even with replace, and left alone.
    let dir = fresh("not-a-run");
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::write(dir.join("src/main.rs"), "fn main() {}").unwrap();
    let e = RunDir::create(&dir, true, "test", json!({})).err().unwrap();
    assert!(e.to_string().contains("does not look like a run directory"), "{e}");
    assert!(dir.join("src/main.rs").is_file());
    // A run from before manifests (logs, tables, figures only) is a run.
    let dir = fresh("legacy-run");
    std::fs::create_dir_all(dir.join("figures")).unwrap();
    for f in ["m.mcap", "m.csv", "metrics.json", "table.md", "figures/x.png"] {
        std::fs::write(dir.join(f), "old").unwrap();
    }
    assert_eq!(srex_report::run_dir::refusal(&dir).unwrap(), Refusal::UsedByRun(None));
    write_run(&dir, true, "new").unwrap();
    assert_eq!(names(&dir), ["a.csv", "figures", MANIFEST]);
    // `.` cannot be replaced (it has no name to swap).
    let here = RunDir::create(Path::new("."), true, "test", json!({})).err().unwrap();
    assert!(here.to_string().contains("using ."), "{here}");
    // A path that is a file.
    let file = fresh("a-file");
    std::fs::write(&file, "x").unwrap();
    assert!(RunDir::create(&file, true, "test", json!({})).err().unwrap().to_string().contains("not a directory"));
}

#[test]
fn leftovers_of_a_killed_replacement_are_removed_by_the_next_one() {
    let dir = fresh("leftover");
    write_run(&dir, false, "old").unwrap();
    let stale = dir.with_file_name(".leftover.replacing-999999");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("a.csv"), "half").unwrap();
    write_run(&dir, true, "new").unwrap();
    assert!(!stale.exists());
    assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "t,q\n0,new\n");
}

#[test]
fn files_outside_the_run_directory_are_refused() {
    let dir = fresh("outside");
    let mut run = RunDir::create(&dir, false, "test", json!({})).unwrap();
    let e = run.write_bytes(&dir.with_file_name("elsewhere.csv"), b"x").unwrap_err();
    assert!(e.to_string().contains("outside the run directory"), "{e}");
    assert!(!dir.with_file_name("elsewhere.csv").exists());
}
