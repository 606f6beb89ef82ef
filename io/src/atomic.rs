//! Atomic writes: a temporary file in the same directory, synced, then renamed over the
//! final name and the directory synced, so that a crash never leaves a half-written file
//! under it and a write that returned survives a power cut.

use std::fs;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], with the contents streamed by `write` into a buffered writer, so
/// that a large file (a checkpoint of a big medium) is never held in memory whole. If `write`
/// fails or panics, or the rename fails, the temporary file is removed and the file at `path`
/// is left as it was.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(d) = dir {
        fs::create_dir_all(d)?;
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = path.with_file_name(crate::crash::temporary_name(&name, std::process::id()));
    // removes the temporary file unless it was renamed: after a failed write or rename, and
    // when `write` panics
    struct Temporary<'a>(&'a Path, bool);
    impl Drop for Temporary<'_> {
        fn drop(&mut self) {
            if !self.1 {
                let _ = fs::remove_file(self.0);
            }
        }
    }
    let mut guard = Temporary(&tmp, false);
    let mut f = std::io::BufWriter::new(fs::File::create(&tmp)?);
    write(&mut f)?;
    f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    crate::kill_point("atomic-before-rename");
    fs::rename(&tmp, path)?;
    guard.1 = true;
    // the rename itself is durable once the directory is synced
    sync_directory(dir.unwrap_or(Path::new(".")));
    Ok(())
}

// syncs a directory's entries (Unix; elsewhere, and where a directory cannot be opened, the
// rename is left to the file system)
fn sync_directory(dir: &Path) {
    #[cfg(unix)]
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// Writes `value` as pretty JSON to `path`, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), crate::IoError> {
    let text = serde_json::to_string_pretty(value).map_err(|source| crate::IoError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomic(path, text.as_bytes()).map_err(|e| crate::IoError::file("writing", path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_streamed_write_keeps_the_old_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("ballast-atomic-{}", std::process::id()));
        let p = dir.join("state.mbs");
        write_atomic(&p, b"good state").unwrap();
        let failed = write_atomic_with(&p, |w| {
            w.write_all(b"half of a new st")?;
            Err(std::io::Error::other("the disk is full"))
        });
        assert_eq!(failed.unwrap_err().to_string(), "the disk is full");
        assert_eq!(fs::read(&p).unwrap(), b"good state");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["state.mbs"], "no temporary file is left behind");
        write_atomic_with(&p, |w| w.write_all(b"new state")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new state");
        fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn a_failed_rename_or_a_panic_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("ballast-rename-{}", std::process::id()));
        // a directory that is not empty cannot be replaced by a file
        let p = dir.join("state.mbs");
        fs::create_dir_all(p.join("occupied")).unwrap();
        assert!(write_atomic_with(&p, |w| w.write_all(b"state")).is_err());
        let panicked = std::panic::catch_unwind(|| {
            let _ = write_atomic_with(&dir.join("other.mbs"), |_| panic!("a writer bug"));
        });
        assert!(panicked.is_err());
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["state.mbs"], "no temporary file is left behind");
        fs::remove_dir_all(dir).ok();
    }
}
