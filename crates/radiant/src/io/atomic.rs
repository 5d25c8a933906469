//! Atomic file output: write a temporary file beside the target, then
//! rename it over the target.
//!
//! A reader never sees a partial file: until [`AtomicFile::commit`] the
//! target is untouched (an older version stays as it was), and a writer
//! dropped before its commit (an error mid-way, a panic) removes its
//! temporary file. The temporary file is in the target's directory so the
//! final rename stays on one file system. A process killed outright (kill
//! -9, a power cut) cannot remove its temporary file: the next writer of
//! the same target removes those of processes that no longer run.

use super::WriteError;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Makes temporary names unique between writers of one process.
static NEXT_TEMP: AtomicU64 = AtomicU64::new(0);

/// A buffered file that appears at its target path only when committed.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    /// `None` once committed.
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates the temporary file for `target`; an error names `target`
    /// (a missing or unwritable directory, a directory in the way).
    pub fn create(target: &Path) -> Result<AtomicFile, WriteError> {
        let io_error = |source| WriteError::Io { path: target.to_owned(), source };
        let file_name = target.file_name().ok_or_else(|| io_error(io::Error::other("not a file name")))?;
        if target.is_dir() {
            return Err(io_error(io::Error::other("is a directory")));
        }
        remove_stale_temporaries(target);
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(file_name);
        temp_name.push(format!(".{}.{}.tmp", std::process::id(), NEXT_TEMP.fetch_add(1, Ordering::Relaxed)));
        let temp = target.with_file_name(temp_name);
        let file = OpenOptions::new().write(true).create_new(true).open(&temp).map_err(io_error)?;
        Ok(AtomicFile { target: target.to_owned(), temp, writer: Some(BufWriter::new(file)) })
    }

    /// The path the file will have once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes, syncs and renames the file to its target.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let io_error = |source| WriteError::Io { path: self.target.clone(), source };
        if let Some(writer) = self.writer.take() {
            let file = writer.into_inner().map_err(|e| io_error(e.into_error()))?;
            file.sync_all().map_err(io_error)?;
            std::fs::rename(&self.temp, &self.target).map_err(io_error)?;
        }
        Ok(())
    }

    fn writer(&mut self) -> io::Result<&mut BufWriter<File>> {
        self.writer.as_mut().ok_or_else(|| io::Error::other("the file was already committed"))
    }
}

/// Writes `bytes` to `target` atomically after `verify` accepted them (a
/// checkpoint decoded back to the state it encodes), so a good file is
/// never replaced by a broken one: the one checkpoint writer of `render`
/// and `radiosity`.
pub fn write_verified(
    target: &Path,
    bytes: &[u8],
    verify: impl FnOnce(&[u8]) -> bool,
) -> Result<(), WriteError> {
    if !verify(bytes) {
        return Err(WriteError::Unverified { path: target.to_owned() });
    }
    let mut file = AtomicFile::create(target)?;
    file.write_all(bytes).map_err(|source| WriteError::Io { path: target.to_owned(), source })?;
    file.commit()
}

/// Checks that `target` can be written (its directory exists and takes a
/// new file) by creating and removing a temporary file beside it, so a
/// long computation does not find out only at its end.
pub fn check_writable(target: &Path) -> Result<(), WriteError> {
    AtomicFile::create(target).map(drop)
}

/// The process id in a temporary name `.{name}.{pid}.{n}.tmp` made for
/// the target file `name`.
fn temporary_owner(temp: &str, name: &str) -> Option<u32> {
    let rest = temp.strip_prefix('.')?.strip_prefix(name)?.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (pid, n) = rest.split_once('.')?;
    n.parse::<u64>().ok()?;
    pid.parse().ok()
}

/// Removes the temporary files that writers of `target` in processes no
/// longer running left behind. Only where `/proc` tells which processes
/// run (Linux); failures are ignored (the files are only clutter).
fn remove_stale_temporaries(target: &Path) {
    let proc = Path::new("/proc");
    let (Some(name), Some(dir)) = (target.file_name().and_then(|n| n.to_str()), target.parent()) else {
        return;
    };
    if !proc.join("self").exists() {
        return;
    }
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let owner = file.to_str().and_then(|f| temporary_owner(f, name));
        if owner.is_some_and(|pid| pid != std::process::id() && !proc.join(pid.to_string()).exists()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            // Nothing to report from a drop: the write already failed.
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer()?.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer()?.flush()
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.writer()?.seek(pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("radiant-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn the_target_appears_only_on_commit() {
        let d = dir("commit");
        let target = d.join("out.txt");
        std::fs::write(&target, "old").unwrap();
        let mut f = AtomicFile::create(&target).unwrap();
        f.write_all(b"new").unwrap();
        f.flush().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
        assert_eq!(entries(&d).len(), 2, "the temporary file sits beside the target");
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(entries(&d), ["out.txt"]);
    }

    #[test]
    fn dropping_without_commit_leaves_nothing() {
        let d = dir("drop");
        let mut f = AtomicFile::create(&d.join("out.txt")).unwrap();
        f.write_all(&[0; 100_000]).unwrap();
        drop(f);
        assert!(entries(&d).is_empty());
    }

    /// Row 8 of issue 13: a writer killed outright leaves its temporary
    /// file; the next writer of the target removes it, but not one of a
    /// running process (this one) or of another target.
    #[test]
    fn regression_row08_stale_temporaries_are_removed() {
        let d = dir("stale");
        let dead = u32::MAX - 7; // above Linux's pid_max: never a running process
        let stale = d.join(format!(".run.ckpt.{dead}.0.tmp"));
        let live = d.join(format!(".run.ckpt.{}.999.tmp", std::process::id()));
        let other = d.join(format!(".other.ckpt.{dead}.0.tmp"));
        for f in [&stale, &live, &other] {
            std::fs::write(f, [0u8; 64]).unwrap();
        }
        let mut f = AtomicFile::create(&d.join("run.ckpt")).unwrap();
        f.write_all(b"state").unwrap();
        f.commit().unwrap();
        if Path::new("/proc/self").exists() {
            assert!(!stale.exists(), "the dead writer's file stays");
        }
        assert!(live.exists() && other.exists());
        assert_eq!(temporary_owner(&format!(".a.b.{dead}.3.tmp"), "a.b"), Some(dead));
        assert_eq!(temporary_owner(".a.b.12.tmp", "a.b"), None);
    }

    #[test]
    fn check_writable_leaves_nothing() {
        let d = dir("probe");
        check_writable(&d.join("out.csv")).unwrap();
        assert!(entries(&d).is_empty());
        assert!(check_writable(&d.join("no/such/out.csv")).is_err());
    }

    #[test]
    fn unwritable_targets_are_named() {
        let d = dir("bad");
        std::fs::write(d.join("file"), "").unwrap();
        for target in [d.join("missing/out.csv"), d.join("file/out.csv"), d.clone()] {
            let err = AtomicFile::create(&target).unwrap_err().to_string();
            assert!(err.contains(&*target.to_string_lossy()), "{err}");
        }
    }
}
