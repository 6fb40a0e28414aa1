//! A sweep's results directory: Parquet parts written as runs finish, a status file, and the
//! specification; resumable.
//!
//! ```text
//! OUT/sweep.json             the specification (every default filled in) and its fingerprint
//! OUT/status.json            running / complete / interrupted / failed, runs done, timing
//! OUT/parts/part-NNNNNN.parquet   result rows (crate::row), any number of runs each
//! OUT/mcap/run-NNNNNN.mcap   full logs of the runs of `output.mcap_runs`
//! ```
//!
//! Every file is written under a hidden partial name, synced, and renamed (srex-report's
//! `atomic`), so a part under its final name is complete. Opening a directory that holds a
//! sweep resumes it: the runs in its parts are done and are never computed again; a different
//! specification is refused. Read the results with `pandas.read_parquet("OUT/parts")`,
//! `polars.read_parquet("OUT/parts/*.parquet")` or `pyarrow.dataset.dataset("OUT/parts")`.

use crate::row::{Row, read_part_summary, to_parquet};
use crate::spec::SweepSpec;
use srex_report::atomic::{FileError, FileOp, write_atomic};
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// Version of the directory layout.
pub const FORMAT: u32 = 1;

/// An error of the results directory.
#[derive(Debug)]
pub enum StoreError {
    /// A file operation failed (names the file and the operation).
    File(FileError),
    /// The directory holds something else (another sweep, other files).
    Refused {
        /// The directory.
        dir: PathBuf,
        /// Why.
        reason: String,
    },
    /// A part could not be read back.
    BadPart {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

impl std::fmt::Display for StoreError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::File(e) => e.fmt(f),
            Self::Refused { dir, reason } => write!(f, "{}: {reason}", dir.display()),
            Self::BadPart { path, reason } => write!(f, "reading {}: {reason}", path.display()),
        }
    }
}

impl std::error::Error for StoreError {}

impl From<FileError> for StoreError {
    fn from(e: FileError) -> Self {
        Self::File(e)
    }
}

/// The state a sweep is in (`status.json`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Runs are being computed (after a kill, the file still says so, with its last update).
    Running,
    /// Every run is done.
    Complete,
    /// Stopped by a signal or a cancel request; resume by running the same command again.
    Interrupted,
    /// Stopped by an error (in `message`).
    Failed,
}

impl Status {
    /// "running", "complete", "interrupted" or "failed".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Running => "running",
            Self::Complete => "complete",
            Self::Interrupted => "interrupted",
            Self::Failed => "failed",
        }
    }
}

/// An open results directory.
#[derive(Debug)]
pub struct SweepDir {
    dir: PathBuf,
    fingerprint: String,
    total: usize,
    done: BTreeSet<u64>,
    resumed: usize,
    next_part: u64,
    started: Instant,
    started_unix_s: f64,
    unstable: usize,
    errors: usize,
    /// Unstable runs and errors in the parts found when the directory was opened.
    unstable_before: usize,
    errors_before: usize,
}

fn unix_now() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

impl SweepDir {
    /// Opens (creating it, or resuming the sweep it holds) the results directory `dir` for
    /// `spec` with `total` runs. Refuses a directory that holds another specification's sweep
    /// or files that are not a sweep's. Leftover partial files of a killed writer are removed.
    pub fn open(dir: &Path, spec: &SweepSpec, total: usize) -> Result<Self, StoreError> {
        let fingerprint = spec.fingerprint();
        let refuse = |reason: String| StoreError::Refused { dir: dir.to_path_buf(), reason };
        let sweep_json = dir.join("sweep.json");
        if dir.exists() {
            if !dir.is_dir() {
                return Err(refuse("exists and is not a directory".into()));
            }
            if sweep_json.exists() {
                let text = std::fs::read_to_string(&sweep_json).map_err(|e| FileError::new(FileOp::Reading, &sweep_json, e))?;
                let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| StoreError::BadPart { path: sweep_json.clone(), reason: e.to_string() })?;
                let theirs = v.get("fingerprint").and_then(|f| f.as_str()).unwrap_or("");
                if theirs != fingerprint {
                    return Err(refuse(format!("holds a different sweep (fingerprint {theirs}, this specification's is {fingerprint}); choose another output directory")));
                }
            } else {
                let mut entries = std::fs::read_dir(dir).map_err(|e| FileError::new(FileOp::Reading, dir, e))?;
                if entries.next().is_some() {
                    return Err(refuse("is not empty and holds no sweep (no sweep.json); choose another output directory".into()));
                }
            }
        }
        for d in [dir.to_path_buf(), dir.join("parts"), dir.join("mcap")] {
            std::fs::create_dir_all(&d).map_err(|e| FileError::new(FileOp::Creating, &d, e))?;
        }
        if !sweep_json.exists() {
            let spec_value: serde_json::Value = serde_json::from_str(&spec.canonical_json()).unwrap_or(serde_json::Value::Null);
            let meta = serde_json::json!({
                "format": FORMAT,
                "fingerprint": fingerprint,
                "runs": total,
                "version": env!("CARGO_PKG_VERSION"),
                "spec": spec_value,
            });
            write_atomic(&sweep_json, |f| f.write_all(serde_json::to_string_pretty(&meta).unwrap_or_default().as_bytes()))?;
        }
        let mut s = Self { dir: dir.to_path_buf(), fingerprint, total, done: BTreeSet::new(), resumed: 0, next_part: 0, started: Instant::now(), started_unix_s: unix_now(), unstable: 0, errors: 0, unstable_before: 0, errors_before: 0 };
        s.scan()?;
        s.resumed = s.done.len();
        Ok(s)
    }

    fn scan(&mut self) -> Result<(), StoreError> {
        let parts = self.dir.join("parts");
        let rd = std::fs::read_dir(&parts).map_err(|e| FileError::new(FileOp::Reading, &parts, e))?;
        let mut names: Vec<PathBuf> = Vec::new();
        for e in rd {
            let e = e.map_err(|e| FileError::new(FileOp::Reading, &parts, e))?;
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') && name.contains(".partial") {
                let p = e.path();
                std::fs::remove_file(&p).map_err(|err| FileError::new(FileOp::Removing, &p, err))?;
            } else if let Some(n) = name.strip_prefix("part-").and_then(|n| n.strip_suffix(".parquet")) {
                if let Ok(k) = n.parse::<u64>() {
                    self.next_part = self.next_part.max(k + 1);
                }
                names.push(e.path());
            }
        }
        names.sort();
        for p in names {
            let bytes = std::fs::read(&p).map_err(|e| FileError::new(FileOp::Reading, &p, e))?;
            let part = read_part_summary(bytes.into()).map_err(|reason| StoreError::BadPart { path: p.clone(), reason })?;
            if part.fingerprint.as_deref() != Some(self.fingerprint.as_str()) {
                return Err(StoreError::BadPart { path: p, reason: "written for a different specification".into() });
            }
            self.unstable_before += part.unstable;
            self.errors_before += part.errors;
            for r in part.runs {
                if r as usize >= self.total || !self.done.insert(r) {
                    return Err(StoreError::BadPart { path: p, reason: format!("run {r} is out of range or already in another part") });
                }
            }
        }
        Ok(())
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The specification's fingerprint.
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    /// Total runs of the sweep.
    pub fn total(&self) -> usize {
        self.total
    }

    /// Runs done (in parts), this session and before.
    pub fn done(&self) -> usize {
        self.done.len()
    }

    /// Runs that were already done when the directory was opened.
    pub fn resumed(&self) -> usize {
        self.resumed
    }

    /// Whether run `r` is done.
    pub fn is_done(&self, r: usize) -> bool {
        self.done.contains(&(r as u64))
    }

    /// The runs not yet done, ascending.
    pub fn pending(&self) -> Vec<usize> {
        (0..self.total).filter(|r| !self.done.contains(&(*r as u64))).collect()
    }

    /// Unstable runs and runs with an error written this session.
    pub fn failures(&self) -> (usize, usize) {
        (self.unstable, self.errors)
    }

    /// The path of run `r`'s MCAP log.
    pub fn mcap_path(&self, r: usize) -> PathBuf {
        self.dir.join("mcap").join(format!("run-{r:06}.mcap"))
    }

    /// Writes `rows` as the next part (atomically) and marks their runs done. Rows of runs
    /// already done are refused (nothing is written).
    pub fn write_rows(&mut self, rows: &[Row]) -> Result<(), StoreError> {
        if rows.is_empty() {
            return Ok(());
        }
        let bytes = to_parquet(rows, &self.fingerprint).map_err(|reason| StoreError::BadPart { path: self.dir.join("parts"), reason })?;
        self.write_part_bytes(&bytes)
    }

    /// Writes an encoded part (from [`crate::run_batch_parquet`], e.g. computed on another
    /// machine) after checking it: readable, this specification's fingerprint, runs in range
    /// and not done yet.
    pub fn write_part_bytes(&mut self, bytes: &[u8]) -> Result<(), StoreError> {
        let path = self.dir.join("parts").join(format!("part-{:06}.parquet", self.next_part));
        let part = read_part_summary(bytes.to_vec().into()).map_err(|reason| StoreError::BadPart { path: path.clone(), reason })?;
        if part.fingerprint.as_deref() != Some(self.fingerprint.as_str()) {
            return Err(StoreError::BadPart { path, reason: "the part was computed for a different specification".into() });
        }
        let mut seen = BTreeSet::new();
        for &r in &part.runs {
            if r as usize >= self.total || self.done.contains(&r) || !seen.insert(r) {
                return Err(StoreError::BadPart { path, reason: format!("run {r} is out of range or already done") });
            }
        }
        write_atomic(&path, |f| f.write_all(bytes))?;
        self.next_part += 1;
        self.done.extend(part.runs);
        self.errors += part.errors;
        self.unstable += part.unstable;
        Ok(())
    }

    /// Writes `status.json` (atomically): `status`, runs done and total, this session's
    /// runs, unstable runs and errors (this session's, and all the directory holds), times; `message` for a failure or the signal.
    pub fn write_status(&self, status: Status, message: &str) -> Result<(), StoreError> {
        let elapsed = self.started.elapsed().as_secs_f64();
        let session = self.done.len() - self.resumed;
        let v = serde_json::json!({
            "status": status.name(),
            "message": message,
            "runs_total": self.total,
            "runs_done": self.done.len(),
            "runs_done_before_this_session": self.resumed,
            "runs_this_session": session,
            "unstable_this_session": self.unstable,
            "errors_this_session": self.errors,
            "unstable": self.unstable_before + self.unstable,
            "errors": self.errors_before + self.errors,
            "session_started_unix_s": self.started_unix_s,
            "updated_unix_s": unix_now(),
            "session_elapsed_s": elapsed,
            "runs_per_s": if elapsed > 0.0 { session as f64 / elapsed } else { 0.0 },
        });
        let path = self.dir.join("status.json");
        write_atomic(&path, |f| f.write_all(serde_json::to_string_pretty(&v).unwrap_or_default().as_bytes()))?;
        Ok(())
    }
}
