//! A run directory: every output of one command in one directory, each file written
//! atomically ([`crate::atomic`]), and a manifest `manifest.json` written last.
//!
//! # The manifest
//!
//! `manifest.json` ([`Manifest`], JSON with the crate's non-finite convention,
//! [`crate::json`]) is written last, atomically, so a directory whose manifest says
//! `complete` holds every file the command meant to write, and each of them is listed with
//! its size and SHA-256:
//!
//! | key | meaning |
//! |---|---|
//! | `format` | [`MANIFEST_FORMAT`] |
//! | `status` | `complete`, `interrupted` (with `signal`, e.g. `SIGINT`) or `failed` (with `error`) |
//! | `command` | e.g. `mstfl simulate` |
//! | `config` | the full configuration: the command's arguments with every default filled in, and the resolved run configuration(s) |
//! | `library` | `name`, `version` (`CARGO_PKG_VERSION`) and `git` (`git describe --always --dirty` when the library was built, when available) |
//! | `started_utc`, `ended_utc`, `elapsed_s` | wall-clock times, RFC 3339 UTC, and the duration in s |
//! | `files` | every file of the run but the manifest: `path` (relative, `/`-separated), `bytes`, `sha256` (hex) |
//! | `details` | what the command adds (e.g. `stopped_at_s` of an interrupted `simulate`) |
//!
//! A run without a manifest was killed (`SIGKILL`, power loss) or could not write one (a
//! full disk); its final-named files are complete, hidden `.*.partial.*` files are not.
//!
//! # A used directory
//!
//! [`RunDir::create`] refuses a directory that exists and is not empty, unless asked to
//! replace it. A replacement is written into a hidden sibling (`.<name>.replacing-<pid>`)
//! and swapped in whole when it finishes (`complete` or `interrupted`): atomically with
//! `renameat2(RENAME_EXCHANGE)` on Linux, else by two renames; the previous run is then
//! deleted. A `failed` replacement is deleted and the previous run kept. Old and new files
//! never mix. Only a directory that looks like a run (it has a manifest, or holds nothing but
//! `.mcap`, `.csv`, `.json`, `.md` and `.png` files, as runs from before the manifest did) is
//! replaced; anything else is refused, so a mistyped `--out` cannot delete unrelated files.

use crate::atomic::{AtomicFile, FileError, FileOp, render_atomic, sync_parent, write_atomic};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// File name of the manifest.
pub const MANIFEST: &str = "manifest.json";
/// Value of the manifest's `format` key.
pub const MANIFEST_FORMAT: &str = "mstfl-run-manifest/1";
/// Version of this library (`CARGO_PKG_VERSION`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// `git describe --always --dirty` of the source tree this library was built from, when git
/// and the repository were there at build time.
pub const GIT_DESCRIBE: Option<&str> = option_env!("SREX_REPORT_GIT_DESCRIBE");

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    /// Every output was written.
    Complete,
    /// Stopped by a signal (its name, e.g. `SIGINT`); the files listed are complete, the
    /// command did not write the others.
    Interrupted {
        /// Signal name.
        signal: String,
    },
    /// Stopped by an error (its message, naming the file).
    Failed {
        /// Error message.
        error: String,
    },
}

impl Status {
    /// `complete`, `interrupted` or `failed`.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Complete => "complete",
            Status::Interrupted { .. } => "interrupted",
            Status::Failed { .. } => "failed",
        }
    }
}

/// One file of a run.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// Path relative to the run directory, `/`-separated.
    pub path: String,
    /// Size, bytes.
    pub bytes: u64,
    /// SHA-256 of the contents, lowercase hex.
    pub sha256: String,
}

/// The library that wrote a run.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Library {
    /// Crate name.
    pub name: String,
    /// [`VERSION`].
    pub version: String,
    /// [`GIT_DESCRIBE`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git: Option<String>,
}

/// The contents of `manifest.json` (module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// [`Status::name`].
    pub status: String,
    /// The signal of an interrupted run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signal: Option<String>,
    /// The error of a failed run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The command, e.g. `mstfl reproduce`.
    pub command: String,
    /// The full configuration.
    pub config: Value,
    /// The library.
    pub library: Library,
    /// Start, RFC 3339 UTC.
    pub started_utc: String,
    /// End (when the manifest was written), RFC 3339 UTC.
    pub ended_utc: String,
    /// `ended − started`, s.
    pub elapsed_s: f64,
    /// Every file but the manifest, sorted by path.
    pub files: Vec<FileEntry>,
    /// Command-specific details.
    #[serde(default)]
    pub details: Value,
}

impl Manifest {
    /// Reads `<dir>/manifest.json`.
    pub fn read(dir: &Path) -> Result<Self, FileError> {
        let p = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&p).map_err(|e| FileError::new(FileOp::Reading, &p, e))?;
        serde_json::from_str(&text).map_err(|e| FileError::new(FileOp::Reading, &p, e))
    }

    /// Checks that every listed file exists with its size and SHA-256; returns the first
    /// mismatch as an error naming the file.
    pub fn verify(&self, dir: &Path) -> Result<(), FileError> {
        for f in &self.files {
            let p = dir.join(&f.path);
            let (bytes, sha256) = hash_file(&p)?;
            if bytes != f.bytes || sha256 != f.sha256 {
                return Err(FileError::new(FileOp::Reading, &p, format!("{bytes} bytes, SHA-256 {sha256}; the manifest lists {} bytes, {}", f.bytes, f.sha256)));
            }
        }
        Ok(())
    }
}

/// Size and SHA-256 (lowercase hex) of a file.
pub fn hash_file(path: &Path) -> Result<(u64, String), FileError> {
    let mut f = std::fs::File::open(path).map_err(|e| FileError::new(FileOp::Reading, path, e))?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf).map_err(|e| FileError::new(FileOp::Reading, path, e))?;
        if k == 0 {
            break;
        }
        h.update(&buf[..k]);
        n += k as u64;
    }
    Ok((n, format!("{:x}", h.finalize())))
}

/// `t` as RFC 3339 UTC with milliseconds, e.g. `2026-12-15T20:15:24.123Z`.
pub fn utc(t: SystemTime) -> String {
    let d = t.duration_since(UNIX_EPOCH).unwrap_or_default();
    let secs = d.as_secs() as i64;
    let (days, sod) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Days since 1970-01-01 to the proleptic Gregorian date (H. Hinnant, "chrono-Compatible
    // Low-Level Date Algorithms", civil_from_days).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{:03}Z", sod / 3600, sod % 3600 / 60, sod % 60, d.subsec_millis())
}

/// What [`RunDir::finish`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Finished {
    /// The manifest written.
    pub manifest: Manifest,
    /// Where the run is now (the directory the caller named; for a failed replacement, the
    /// previous run, which was kept).
    pub dir: PathBuf,
    /// A directory that could not be removed after a replacement (the previous run, hidden),
    /// for the caller to report.
    pub leftover: Option<PathBuf>,
    /// A failed replacement: the new run was dropped (its manifest not written) and the
    /// previous run kept.
    pub kept_previous: bool,
}

/// Why a directory was refused by [`RunDir::create`], for the caller's message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// It holds a run (with its manifest's status, or none for a run from before manifests).
    UsedByRun(Option<String>),
    /// It holds files that are not a run's.
    NotARun,
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::UsedByRun(Some(s)) => write!(f, "the directory holds a previous run (manifest status: {s})"),
            Refusal::UsedByRun(None) => write!(f, "the directory holds a previous run (no manifest)"),
            Refusal::NotARun => write!(f, "the directory is not empty and does not look like a run directory (no {MANIFEST}, and files other than .mcap/.csv/.json/.md/.png)"),
        }
    }
}

/// A run directory being written (module docs).
pub struct RunDir {
    target: PathBuf,
    root: PathBuf,
    replacing: bool,
    files: BTreeMap<String, FileEntry>,
    started: SystemTime,
    command: String,
    config: Value,
    cancel: Option<Arc<AtomicBool>>,
    finished: bool,
}

fn looks_like_a_run(dir: &Path) -> Result<bool, FileError> {
    if dir.join(MANIFEST).is_file() {
        return Ok(true);
    }
    for e in std::fs::read_dir(dir).map_err(|e| FileError::new(FileOp::Reading, dir, e))? {
        let e = e.map_err(|e| FileError::new(FileOp::Reading, dir, e))?;
        let p = e.path();
        let ft = e.file_type().map_err(|e| FileError::new(FileOp::Reading, &p, e))?;
        let ok = if ft.is_dir() {
            looks_like_a_run(&p)?
        } else {
            ft.is_file() && p.extension().and_then(|x| x.to_str()).is_some_and(|x| ["mcap", "csv", "json", "md", "png"].contains(&x))
        };
        if !ok {
            return Ok(false);
        }
    }
    Ok(true)
}

/// What a used directory holds: [`Refusal::UsedByRun`] or [`Refusal::NotARun`].
pub fn refusal(dir: &Path) -> Result<Refusal, FileError> {
    if dir.join(MANIFEST).is_file() {
        return Ok(Refusal::UsedByRun(Manifest::read(dir).ok().map(|m| m.status)));
    }
    Ok(if looks_like_a_run(dir)? { Refusal::UsedByRun(None) } else { Refusal::NotARun })
}

fn sibling(target: &Path, tag: &str) -> Result<PathBuf, FileError> {
    let name = target.file_name().ok_or_else(|| FileError::new(FileOp::Using, target, "a run directory to replace must have a name (not `.`, `..` or `/`)"))?;
    Ok(target.with_file_name(format!(".{}.{tag}-{}", name.to_string_lossy(), std::process::id())))
}

/// Exchanges two directory entries atomically (Linux `renameat2(RENAME_EXCHANGE)`).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let ca = std::ffi::CString::new(a.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
    let cb = std::ffi::CString::new(b.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
    // SAFETY: both arguments are valid NUL-terminated paths that outlive the call; the call
    // has no other memory effects.
    let r = unsafe { libc::renameat2(libc::AT_FDCWD, ca.as_ptr(), libc::AT_FDCWD, cb.as_ptr(), libc::RENAME_EXCHANGE) };
    if r == 0 { Ok(()) } else { Err(std::io::Error::last_os_error()) }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

impl RunDir {
    /// Opens `target` for a run of `command` with `config`: creates it if missing, uses it if
    /// empty; a used directory is refused ([`FileOp::Using`], the message from
    /// [`Refusal`]) unless `replace`, in which case the run is written into a hidden sibling
    /// and swapped in by [`RunDir::finish`] (module docs). With `replace`, leftovers of
    /// killed replacements of `target` (`.<name>.replacing-*`) are removed first.
    pub fn create(target: &Path, replace: bool, command: &str, config: Value) -> Result<Self, FileError> {
        let started = SystemTime::now();
        let mut root = target.to_path_buf();
        let mut replacing = false;
        if target.exists() {
            if !target.is_dir() {
                return Err(FileError::new(FileOp::Using, target, "exists and is not a directory"));
            }
            let used = std::fs::read_dir(target).map_err(|e| FileError::new(FileOp::Reading, target, e))?.next().is_some();
            if used {
                let why = refusal(target)?;
                if !replace || why == Refusal::NotARun {
                    return Err(FileError::new(FileOp::Using, target, why));
                }
                let name = sibling(target, "replacing")?;
                Self::remove_leftovers(target)?;
                std::fs::create_dir(&name).map_err(|e| FileError::new(FileOp::Creating, &name, e))?;
                root = name;
                replacing = true;
            }
        } else {
            std::fs::create_dir_all(target).map_err(|e| FileError::new(FileOp::Creating, target, e))?;
        }
        Ok(Self { target: target.to_path_buf(), root, replacing, files: BTreeMap::new(), started, command: command.into(), config, cancel: None, finished: false })
    }

    fn remove_leftovers(target: &Path) -> Result<(), FileError> {
        let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else { return Ok(()) };
        let parent = if parent.as_os_str().is_empty() { Path::new(".") } else { parent };
        let prefix = format!(".{}.replacing-", name.to_string_lossy());
        for e in std::fs::read_dir(parent).map_err(|e| FileError::new(FileOp::Reading, parent, e))?.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                std::fs::remove_dir_all(e.path()).map_err(|err| FileError::new(FileOp::Removing, &e.path(), err))?;
            }
        }
        Ok(())
    }

    /// Stops [`RunDir::cancelled`] writers between files when `flag` is set (a signal handler's).
    pub fn with_cancel(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// Whether the cancel flag ([`RunDir::with_cancel`]) is set: writers of many files check
    /// it between files and stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// Where files go now: the directory itself, or the hidden sibling of a replacement.
    /// Join relative paths to it.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The directory the caller named.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The files recorded so far.
    pub fn files(&self) -> impl Iterator<Item = &FileEntry> {
        self.files.values()
    }

    /// `path` (under [`RunDir::root`]) as the user will find it (under [`RunDir::target`]).
    pub fn shown(&self, path: &Path) -> PathBuf {
        path.strip_prefix(&self.root).map_or_else(|_| path.to_path_buf(), |r| self.target.join(r))
    }

    fn relative(&self, path: &Path) -> Result<String, FileError> {
        let r = path.strip_prefix(&self.root).map_err(|_| FileError::new(FileOp::Using, path, format!("is outside the run directory {}", self.target.display())))?;
        Ok(r.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/"))
    }

    fn shown_err(&self, mut e: FileError) -> FileError {
        e.path = self.shown(&e.path);
        e
    }

    /// Creates the directory `path` (under [`RunDir::root`]) and its parents.
    pub fn create_dir(&self, path: &Path) -> Result<(), FileError> {
        std::fs::create_dir_all(path).map_err(|e| FileError::new(FileOp::Creating, &self.shown(path), e))
    }

    /// Records a file already written atomically under its final name (hashes it).
    pub fn record(&mut self, path: &Path) -> Result<(), FileError> {
        let rel = self.relative(path)?;
        let (bytes, sha256) = hash_file(path).map_err(|e| self.shown_err(e))?;
        self.files.insert(rel.clone(), FileEntry { path: rel, bytes, sha256 });
        Ok(())
    }

    /// Writes `path` atomically ([`write_atomic`]) and records it.
    pub fn write<T, E: fmt::Display>(&mut self, path: &Path, write: impl FnOnce(&mut AtomicFile) -> Result<T, E>) -> Result<T, FileError> {
        self.relative(path)?;
        let v = write_atomic(path, write).map_err(|e| self.shown_err(e))?;
        self.record(path)?;
        Ok(v)
    }

    /// Writes `bytes` to `path` atomically and records it.
    pub fn write_bytes(&mut self, path: &Path, bytes: &[u8]) -> Result<(), FileError> {
        self.write(path, |f| std::io::Write::write_all(f, bytes))
    }

    /// Renders `path` atomically ([`render_atomic`]) and records it.
    pub fn render<T, E: fmt::Display>(&mut self, path: &Path, render: impl FnOnce(&Path) -> Result<T, E>) -> Result<T, FileError> {
        self.relative(path)?;
        let v = render_atomic(path, render).map_err(|e| self.shown_err(e))?;
        self.record(path)?;
        Ok(v)
    }

    /// Opens `path` for a file written over time (a streaming log); give it to
    /// [`RunDir::commit`] when it is complete.
    pub fn open(&self, path: &Path) -> Result<AtomicFile, FileError> {
        self.relative(path)?;
        AtomicFile::create(path).map_err(|e| self.shown_err(e))
    }

    /// Commits a file from [`RunDir::open`] ([`AtomicFile::commit`]) and records it.
    pub fn commit(&mut self, file: AtomicFile) -> Result<(), FileError> {
        let path = file.path().to_path_buf();
        file.commit().map_err(|e| self.shown_err(e))?;
        self.record(&path)
    }

    /// Writes the manifest with `status` and `details` (atomically, last) and, for a
    /// replacement, swaps the new run in (module docs).
    pub fn finish(mut self, status: Status, details: Value) -> Result<Finished, FileError> {
        self.finished = true;
        let ended = SystemTime::now();
        let (signal, error) = match &status {
            Status::Complete => (None, None),
            Status::Interrupted { signal } => (Some(signal.clone()), None),
            Status::Failed { error } => (None, Some(error.clone())),
        };
        let manifest = Manifest {
            format: MANIFEST_FORMAT.into(),
            status: status.name().into(),
            signal,
            error,
            command: std::mem::take(&mut self.command),
            config: std::mem::take(&mut self.config),
            library: Library { name: env!("CARGO_PKG_NAME").into(), version: VERSION.into(), git: GIT_DESCRIBE.map(str::to_string) },
            started_utc: utc(self.started),
            ended_utc: utc(ended),
            elapsed_s: ended.duration_since(self.started).map_or(0.0, |d| d.as_secs_f64()),
            files: self.files.values().cloned().collect(),
            details,
        };
        let failed = matches!(status, Status::Failed { .. });
        if self.replacing && failed {
            // Keep the previous run; drop the new one.
            let _ = std::fs::remove_dir_all(&self.root);
            return Ok(Finished { manifest, dir: self.target.clone(), leftover: None, kept_previous: true });
        }
        let text = crate::json::to_string_pretty(&manifest).map_err(|e| FileError::new(FileOp::Writing, &self.target.join(MANIFEST), e))?;
        let path = self.root.join(MANIFEST);
        write_atomic(&path, |f| std::io::Write::write_all(f, text.as_bytes())).map_err(|e| self.shown_err(e))?;
        let mut leftover = None;
        if self.replacing {
            let old = match exchange(&self.root, &self.target) {
                // The previous run is now at our old name.
                Ok(()) => self.root.clone(),
                Err(_) => {
                    let aside = sibling(&self.target, "replaced")?;
                    std::fs::rename(&self.target, &aside).map_err(|e| FileError::new(FileOp::Renaming, &self.target, format!("{e} (to {})", aside.display())))?;
                    if let Err(e) = std::fs::rename(&self.root, &self.target) {
                        let _ = std::fs::rename(&aside, &self.target);
                        return Err(FileError::new(FileOp::Renaming, &self.root, format!("{e} (to {})", self.target.display())));
                    }
                    aside
                }
            };
            sync_parent(&self.target)?;
            if std::fs::remove_dir_all(&old).is_err() {
                leftover = Some(old);
            }
        }
        Ok(Finished { manifest, dir: self.target.clone(), leftover, kept_previous: false })
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        // An unfinished replacement (an early return, a panic) is dropped; the previous run stays.
        if self.replacing && !self.finished {
            let _ = std::fs::remove_dir_all(&self.root);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_matches_known_dates() {
        let at = |s: u64, ms: u64| utc(UNIX_EPOCH + std::time::Duration::from_millis(s * 1000 + ms));
        assert_eq!(at(0, 0), "1970-01-01T00:00:00.000Z");
        // Expected values from `date -u -d @<s>` (GNU coreutils).
        assert_eq!(at(951_782_400, 5), "2000-02-29T00:00:00.005Z"); // the leap day of a 400-year century
        assert_eq!(at(951_868_799, 999), "2000-02-29T23:59:59.999Z");
        assert_eq!(at(4_107_542_400, 0), "2100-03-01T00:00:00.000Z"); // 2100 is not a leap year
        assert_eq!(at(1_798_143_324, 123), "2026-12-24T20:15:24.123Z");
    }
}
