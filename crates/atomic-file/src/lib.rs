//! The one atomic file write every tfswalk crate uses: the bytes go to a temporary file beside the
//! target (same directory, so the same file system), are flushed to disk, and the temporary file is
//! renamed over the target. A reader never sees a half-written file, and a kill leaves either the
//! old file or the new one. A target that is a symbolic link or not a regular file (a directory,
//! a FIFO, a device) is refused, never followed or replaced.
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("atomic-file-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("walk.json");
//! atomic_file::write(&path, b"{}").unwrap();
//! assert_eq!(std::fs::read(&path).unwrap(), b"{}");
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The temporary file a write to `path` goes through: `<stem>.<pid>-<n>.tmp.<ext>` beside it
/// (the extension kept, for writers that pick a format by it), unique per process and call, so
/// concurrent writers of one file never share a temporary file.
fn temporary(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let stem = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!("{stem}.{}-{n}.tmp{ext}", std::process::id()))
}

/// Lets `write_to` write the file at a temporary path beside `path` (same extension), then
/// renames it over `path`: for writers that insist on writing a file themselves (image encoders).
/// A failed rename becomes `E` through `rename_error`. On error the temporary file is removed and
/// `path` is untouched.
pub fn write_with<E>(
    path: &Path,
    write_to: impl FnOnce(&Path) -> Result<(), E>,
    rename_error: impl FnOnce(std::io::Error) -> E,
) -> Result<(), E> {
    if let Ok(meta) = std::fs::symlink_metadata(path) {
        let what = if meta.file_type().is_symlink() {
            Some("a symbolic link")
        } else if !meta.is_file() {
            Some("not a regular file")
        } else {
            None
        };
        if let Some(what) = what {
            return Err(rename_error(std::io::Error::other(format!(
                "{} is {what}: refusing to replace it",
                path.display()
            ))));
        }
    }
    let tmp = temporary(path);
    let result = write_to(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(rename_error));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to `path` atomically. The error is the file system's; on error the temporary
/// file is removed and `path` is untouched.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_with(
        path,
        |tmp| {
            let mut f = std::fs::File::create(tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        },
        |e| e,
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_symlink_or_special_file_at_the_target_is_refused_and_left_alone() {
        let dir = std::env::temp_dir().join(format!("atomic-file-link-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let real = dir.join("real.txt");
        std::fs::write(&real, b"keep").unwrap();
        let link = dir.join("link.txt");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let e = super::write(&link, b"new").unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read(&real).unwrap(), b"keep");
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        let sub = dir.join("a-directory");
        std::fs::create_dir_all(&sub).unwrap();
        let e = super::write(&sub, b"new").unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }

    #[test]
    fn a_failed_write_leaves_the_target_and_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("atomic-file-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.txt");
        super::write(&path, b"old").unwrap();
        // A directory in the way of the rename: the write fails, the old file stays.
        let blocked = dir.join("sub");
        std::fs::create_dir_all(blocked.join("inner")).unwrap();
        assert!(super::write(&blocked, b"new").is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
}
