//! Helpers of the tests that run the `mstfl` binary as a user (or a supervisor) does:
//! spawning it, sending signals at seeded-random instants, and checking what it left.
#![allow(dead_code)]

use srex_report::run_dir::Manifest;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

pub const SIGINT: i32 = libc::SIGINT;
pub const SIGTERM: i32 = libc::SIGTERM;
pub const SIGKILL: i32 = libc::SIGKILL;

/// A fresh directory under the test target dir (removed if it exists).
pub fn fresh(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-runs").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.parent().unwrap_or(Path::new("."))).unwrap();
    d
}

/// Runs `mstfl args` to the end: (exit code, stdout, stderr).
pub fn mstfl(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mstfl")).args(args).output().expect("runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

/// Starts `mstfl args` (stdout discarded, stderr piped).
pub fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_mstfl")).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("spawns")
}

/// Sends `sig` to `child`.
pub fn signal(child: &Child, sig: i32) {
    // SAFETY: kill(2) on the pid of our own child; no memory is involved.
    let r = unsafe { libc::kill(child.id() as libc::pid_t, sig) };
    assert_eq!(r, 0, "kill({}, {sig}) failed", child.id());
}

/// Waits for `child` to exit (killing it and failing after `limit`, so a hang fails the
/// test instead of blocking it); returns its status and stderr.
pub fn wait(mut child: Child, limit: Duration) -> (ExitStatus, String) {
    let t0 = Instant::now();
    loop {
        if let Some(st) = child.try_wait().expect("waits") {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                let _ = std::io::Read::read_to_string(&mut e, &mut err);
            }
            return (st, err);
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("mstfl did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Waits until `path` exists (the child got that far) or the child exits; true if it exists.
pub fn wait_for(path: &Path, child: &mut Child, limit: Duration) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if path.exists() {
            return true;
        }
        if child.try_wait().ok().flatten().is_some() {
            return path.exists();
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    false
}

/// A seeded generator (SplitMix64) for the instants at which signals are sent.
pub struct Rng(pub u64);
impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every file under `dir`, relative, `/`-separated, sorted (directories not listed).
pub fn files_under(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/"));
            }
        }
    }
    let mut v = Vec::new();
    if dir.is_dir() {
        walk(dir, dir, &mut v);
    }
    v.sort();
    v
}

/// A hidden temporary of the atomic writer (`.<stem>.partial.<ext>`).
pub fn is_partial(rel: &str) -> bool {
    rel.rsplit('/').next().is_some_and(|n| n.starts_with('.') && n.contains(".partial"))
}

/// SHA-256 by coreutils' `sha256sum` (independent of the library's), if installed.
pub fn sha256sum(p: &Path) -> Option<String> {
    let out = Command::new("sha256sum").arg(p).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).split_whitespace().next().unwrap_or_default().to_string())
}

/// The manifest of `dir` checked: every listed file has its size and SHA-256 (the library's
/// check and `sha256sum`), and every final-named file in `dir` but the manifest is listed.
pub fn check_manifest(dir: &Path) -> Manifest {
    let m = Manifest::read(dir).unwrap_or_else(|e| panic!("{e}"));
    m.verify(dir).unwrap_or_else(|e| panic!("{e}"));
    for f in &m.files {
        if let Some(h) = sha256sum(&dir.join(&f.path)) {
            assert_eq!(h, f.sha256, "{}: sha256sum disagrees with the manifest", f.path);
        }
    }
    let listed: Vec<&str> = m.files.iter().map(|f| f.path.as_str()).collect();
    for f in files_under(dir) {
        if f != "manifest.json" && !is_partial(&f) {
            assert!(listed.contains(&f.as_str()), "{f} is in {} but not in its manifest", dir.display());
        }
    }
    m
}
