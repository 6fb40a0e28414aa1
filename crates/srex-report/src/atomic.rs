//! Output files that are never seen half-written.
//!
//! Each file is written to a hidden temporary in the same directory ([`partial_path`]:
//! `.<stem>.partial.<ext>`, so its extension is kept and a `*.mcap` glob does not match it),
//! flushed, `fsync`ed, and renamed to its final name; the directory is then `fsync`ed so the
//! new name survives a power cut. A rename within one file system is atomic (POSIX
//! `rename(2)`), so under a final name a reader finds either nothing (or the previous
//! version) or the whole new file. After a crash or a `SIGKILL` only hidden `*.partial.*`
//! files can be incomplete; a failed write removes its temporary. Every error names the file
//! (its final name) and the operation: `writing out/x.mcap: No space left on device (os error 28)`.
//!
//! # Limitations
//! - The directory must be on a file system with atomic rename (every local POSIX one; not
//!   some network mounts). On non-Unix platforms the directory is not `fsync`ed.
//! - A temporary left by a killed process is overwritten by the next write of the same file.

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// What was being done to a file when it failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileOp {
    /// Creating the file (or its temporary) or a directory.
    Creating,
    /// Writing (or rendering) its contents.
    Writing,
    /// Flushing it to the disk (`fsync`).
    Syncing,
    /// Renaming the temporary to the final name, or swapping directories.
    Renaming,
    /// Reading it back (hashing for the manifest).
    Reading,
    /// Removing it.
    Removing,
    /// Using a directory that is not fit for a run (e.g. not empty).
    Using,
}

impl fmt::Display for FileOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FileOp::Creating => "creating",
            FileOp::Writing => "writing",
            FileOp::Syncing => "syncing",
            FileOp::Renaming => "renaming",
            FileOp::Reading => "reading",
            FileOp::Removing => "removing",
            FileOp::Using => "using",
        })
    }
}

/// A file operation that failed: the file, the operation and the cause.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileError {
    /// The file (its final name) or directory.
    pub path: PathBuf,
    /// What was being done.
    pub op: FileOp,
    /// The cause, e.g. `No space left on device (os error 28)`.
    pub message: String,
}

impl FileError {
    /// An error of `op` on `path` with `cause` as the message.
    pub fn new(op: FileOp, path: &Path, cause: impl fmt::Display) -> Self {
        Self { path: path.to_path_buf(), op, message: cause.to_string() }
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}: {}", self.op, self.path.display(), self.message)
    }
}

impl std::error::Error for FileError {}

/// The hidden temporary of `path`: `<dir>/.<stem>.partial.<ext>` (`<dir>/.<name>.partial`
/// without an extension), e.g. `out/.mstfltdc.partial.mcap` for `out/mstfltdc.mcap`.
pub fn partial_path(path: &Path) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!(".{stem}.partial.{}", ext.to_string_lossy()),
        None => format!(".{stem}.partial"),
    };
    path.with_file_name(name)
}

/// `fsync` of the directory holding `path` (makes a rename in it durable). A no-op off Unix.
pub fn sync_parent(path: &Path) -> Result<(), FileError> {
    #[cfg(unix)]
    {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        File::open(dir).and_then(|d| d.sync_all()).map_err(|e| FileError::new(FileOp::Syncing, dir, e))?;
    }
    #[cfg(not(unix))]
    let _ = path;
    Ok(())
}

/// A file being written under its [`partial_path`]; [`AtomicFile::commit`] gives it its final
/// name. Dropped without a commit (an error, a panic), it removes its temporary.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates (or truncates) the temporary of `path`. The directory must exist.
    pub fn create(path: &Path) -> Result<Self, FileError> {
        let tmp = partial_path(path);
        let f = OpenOptions::new().write(true).create(true).truncate(true).open(&tmp).map_err(|e| FileError::new(FileOp::Creating, path, e))?;
        Ok(Self { path: path.to_path_buf(), tmp, out: Some(BufWriter::with_capacity(1 << 16, f)) })
    }

    /// The final name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary being written.
    pub fn partial(&self) -> &Path {
        &self.tmp
    }

    /// Flushes and `fsync`s the temporary, renames it to the final name (replacing a file of
    /// that name) and `fsync`s the directory.
    pub fn commit(mut self) -> Result<(), FileError> {
        let Some(out) = self.out.take() else { return Err(FileError::new(FileOp::Writing, &self.path, "already committed")) };
        let path = self.path.clone();
        let tmp = self.tmp.clone();
        let fail = |op: FileOp, e: &dyn fmt::Display| {
            let _ = std::fs::remove_file(&tmp);
            FileError::new(op, &path, e)
        };
        let f = out.into_inner().map_err(|e| fail(FileOp::Writing, e.error()))?;
        f.sync_all().map_err(|e| fail(FileOp::Syncing, &e))?;
        drop(f);
        std::fs::rename(&tmp, &path).map_err(|e| fail(FileOp::Renaming, &format!("{e} (from {})", tmp.display())))?;
        sync_parent(&path)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.out {
            Some(w) => w.write(buf),
            None => Err(io::Error::other("file already committed")),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.out {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `path` atomically: `write` fills the temporary, then [`AtomicFile::commit`]. An
/// error of `write` is reported as [`FileOp::Writing`] of `path` (its message as the cause)
/// and removes the temporary.
pub fn write_atomic<T, E: fmt::Display>(path: &Path, write: impl FnOnce(&mut AtomicFile) -> Result<T, E>) -> Result<T, FileError> {
    let mut f = AtomicFile::create(path)?;
    let v = write(&mut f).map_err(|e| FileError::new(FileOp::Writing, path, e))?;
    f.commit()?;
    Ok(v)
}

/// Writes `path` atomically with a renderer that takes a path (e.g. a PNG encoder that picks
/// the format from the extension): `render` writes [`partial_path`]`(path)`, which is then
/// `fsync`ed and renamed. An error of `render` is reported as [`FileOp::Writing`] of `path`
/// and removes the temporary.
pub fn render_atomic<T, E: fmt::Display>(path: &Path, render: impl FnOnce(&Path) -> Result<T, E>) -> Result<T, FileError> {
    let tmp = partial_path(path);
    let fail = |op: FileOp, e: &dyn fmt::Display| {
        let _ = std::fs::remove_file(&tmp);
        FileError::new(op, path, e)
    };
    let v = render(&tmp).map_err(|e| fail(FileOp::Writing, &e))?;
    File::open(&tmp).and_then(|f| f.sync_all()).map_err(|e| fail(FileOp::Syncing, &e))?;
    std::fs::rename(&tmp, path).map_err(|e| fail(FileOp::Renaming, &format!("{e} (from {})", tmp.display())))?;
    sync_parent(path)?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("srex-report-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn partial_names_keep_the_extension_and_are_hidden() {
        assert_eq!(partial_path(Path::new("out/srex/a_b.mcap")), Path::new("out/srex/.a_b.partial.mcap"));
        assert_eq!(partial_path(Path::new("metrics.json")), Path::new(".metrics.partial.json"));
        assert_eq!(partial_path(Path::new("out/README")), Path::new("out/.README.partial"));
    }

    #[test]
    fn the_final_name_appears_only_on_commit_and_an_error_leaves_nothing() {
        let d = dir("commit");
        let p = d.join("x.csv");
        std::fs::write(&p, "old").unwrap();
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"new contents").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old", "the old file stays until the commit");
        assert!(d.join(".x.partial.csv").exists());
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new contents");
        assert!(!d.join(".x.partial.csv").exists());
        // A failing writer: the old file is untouched, no temporary is left, the error names the file.
        let e = write_atomic(&p, |f| {
            f.write_all(b"half").map_err(|e| e.to_string())?;
            Err::<(), _>("disk on fire".to_string())
        })
        .unwrap_err();
        assert_eq!(e.to_string(), format!("writing {}: disk on fire", p.display()));
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new contents");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "only x.csv");
        // A missing directory names the file and the operation.
        let e = AtomicFile::create(&d.join("missing/y.json")).err().unwrap();
        assert_eq!(e.op, FileOp::Creating);
        assert!(e.to_string().starts_with(&format!("creating {}", d.join("missing/y.json").display())), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A writer that accepts `budget` bytes, then fails as a full disk does.
    struct Budget<W> {
        inner: W,
        budget: usize,
    }
    impl<W: Write> Write for Budget<W> {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.budget == 0 {
                return Err(io::Error::from_raw_os_error(28));
            }
            let n = buf.len().min(self.budget);
            self.budget -= n;
            self.inner.write(&buf[..n])
        }
        fn flush(&mut self) -> io::Result<()> {
            self.inner.flush()
        }
    }

    #[test]
    fn a_full_disk_mid_file_leaves_no_file_and_names_it() {
        let d = dir("budget");
        let p = d.join("big.csv");
        let e = write_atomic(&p, |f| {
            let mut w = Budget { inner: f, budget: 10_000 };
            for _ in 0..1000 {
                w.write_all(b"0123456789,0123456789,0123456789\n")?;
            }
            w.flush()
        })
        .unwrap_err();
        assert_eq!(e.to_string(), format!("writing {}: No space left on device (os error 28)", p.display()));
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "neither big.csv nor its temporary");
        let _ = std::fs::remove_dir_all(&d);
    }
}
