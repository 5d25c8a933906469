//! Reading input files within bounds: every loader reads through here.
//!
//! - Only regular files are read. A FIFO, a socket or a device (`/dev/zero`)
//!   is refused before it is opened, so nothing blocks on an open with no
//!   writer and nothing reads without end.
//! - A file larger than the memory budget ([`crate::limits::Limits`]) is
//!   refused before it is read, and the read itself stops one byte past
//!   the size the file had, should it grow meanwhile.
//! - Files a scene refers to (an OBJ's `mtllib`, a scene's mesh, a glTF
//!   buffer or image) are resolved against the referring file's directory
//!   by [`reference`]; when a sandbox is set ([`set_sandbox`], the CLI's
//!   `--sandbox DIR`, on by default for served runs) a reference that
//!   leads outside it (`..`, an absolute path, a symbolic link) is refused.
//!
//! Errors are `std::io::Error`s whose message says what is wrong; callers
//! add the file name as they already do for an unreadable file.

use crate::limits::{Bytes, Limits};
use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::sync::RwLock;

/// The directory references must stay in; `None`: no sandbox.
static SANDBOX: RwLock<Option<PathBuf>> = RwLock::new(None);

/// Restricts the files scenes may refer to to `dir` and below (`None`
/// lifts the restriction). For the whole process: the CLI sets it once.
pub fn set_sandbox(dir: Option<&Path>) -> io::Result<()> {
    let root = dir.map(std::fs::canonicalize).transpose()?;
    *SANDBOX.write().unwrap_or_else(|e| e.into_inner()) = root;
    Ok(())
}

/// The sandbox directory (canonical), if any.
pub fn sandbox() -> Option<PathBuf> {
    SANDBOX.read().unwrap_or_else(|e| e.into_inner()).clone()
}

/// The path of `reference` (as written in `referrer`), relative to the
/// referrer's directory unless absolute, checked against the sandbox.
pub fn reference(referrer: &Path, reference: &Path) -> io::Result<PathBuf> {
    resolve(referrer.parent().unwrap_or(Path::new("")), reference)
}

/// `reference` relative to the directory `dir` unless absolute, checked
/// against the sandbox (with an empty `dir`: only the check).
pub fn resolve(dir: &Path, reference: &Path) -> io::Result<PathBuf> {
    let path = dir.join(reference);
    match sandbox() {
        Some(root) => within(&root, &path),
        None => Ok(path),
    }
}

/// `path`, canonical, if it lies inside `root` (canonical); an error
/// otherwise, or when it does not exist.
pub fn within(root: &Path, path: &Path) -> io::Result<PathBuf> {
    let real = std::fs::canonicalize(path)?;
    if real.starts_with(root) {
        Ok(real)
    } else {
        Err(io::Error::new(
            io::ErrorKind::PermissionDenied,
            format!("{} is outside the sandbox {} (--sandbox)", path.display(), root.display()),
        ))
    }
}

/// What kind of file `path` is, when it is not a regular file.
fn not_regular(metadata: &std::fs::Metadata) -> Option<&'static str> {
    let kind = metadata.file_type();
    if kind.is_file() {
        return None;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if kind.is_socket() {
            return Some("a socket");
        }
        if kind.is_char_device() || kind.is_block_device() {
            return Some("a device");
        }
    }
    Some(if kind.is_dir() { "a directory" } else { "not a regular file" })
}

/// The bytes of the regular file `path`, refused when it is something
/// else or larger than the memory budget.
pub fn read(path: &Path) -> io::Result<Vec<u8>> {
    read_within(path, Limits::default().memory_bytes)
}

/// [`read`] with an explicit size limit in bytes.
pub fn read_within(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let metadata = std::fs::metadata(path)?;
    if let Some(kind) = not_regular(&metadata) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{kind}: only regular files are read (copy it to a file first)"),
        ));
    }
    let size = metadata.len();
    if size > limit {
        return Err(too_large(size, limit));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    std::fs::File::open(path)?.take(size.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > size {
        return Err(io::Error::other("the file grew while it was read"));
    }
    Ok(bytes)
}

fn too_large(size: u64, limit: u64) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!(
            "{} is larger than the memory limit of {} ({} overrides it)",
            Bytes(size),
            Bytes(limit),
            crate::limits::MEMORY_LIMIT_VAR
        ),
    )
}

/// [`read`] as UTF-8 text.
pub fn read_to_string(path: &Path) -> io::Result<String> {
    String::from_utf8(read(path)?).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        io::Error::new(io::ErrorKind::InvalidData, format!("line {line} is not valid UTF-8"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("radiant-input-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn only_regular_files_within_the_limit_are_read() {
        let d = scratch("regular");
        let file = d.join("a.obj");
        std::fs::write(&file, "v 0 0 0\n").unwrap();
        assert_eq!(read(&file).unwrap(), b"v 0 0 0\n");
        assert_eq!(read_to_string(&file).unwrap(), "v 0 0 0\n");
        let err = read_within(&file, 4).unwrap_err().to_string();
        assert!(err.contains("larger than the memory limit"), "{err}");
        let err = read(&d).unwrap_err().to_string();
        assert!(err.contains("a directory"), "{err}");
        #[cfg(unix)]
        {
            let err = read(Path::new("/dev/zero")).unwrap_err().to_string();
            assert!(err.contains("a device"), "{err}");
        }
        std::fs::write(&file, b"v 0\n\xff").unwrap();
        let err = read_to_string(&file).unwrap_err().to_string();
        assert!(err.contains("line 2"), "{err}");
    }

    #[test]
    fn references_outside_the_root_are_refused() {
        let d = scratch("within");
        std::fs::create_dir_all(d.join("scene")).unwrap();
        std::fs::write(d.join("scene/box.mtl"), "").unwrap();
        std::fs::write(d.join("secret.txt"), "").unwrap();
        let root = std::fs::canonicalize(d.join("scene")).unwrap();
        assert!(within(&root, &d.join("scene/box.mtl")).is_ok());
        for outside in [d.join("scene/../secret.txt"), d.join("secret.txt")] {
            let err = within(&root, &outside).unwrap_err();
            assert_eq!(err.kind(), io::ErrorKind::PermissionDenied);
            assert!(err.to_string().contains("outside the sandbox"), "{err}");
        }
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(d.join("secret.txt"), d.join("scene/link.txt")).unwrap();
            assert!(within(&root, &d.join("scene/link.txt")).is_err());
        }
        let joined = reference(&d.join("scene/a.obj"), Path::new("box.mtl"));
        assert_eq!(joined.unwrap(), d.join("scene/box.mtl"), "no sandbox in the library's tests");
    }
}
