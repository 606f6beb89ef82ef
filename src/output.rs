//! Writing results: atomically (temp file + rename), so that a crash never leaves a half
//! written file under the final name.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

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
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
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
    fs::rename(&tmp, path)?;
    guard.1 = true;
    Ok(())
}

/// A CSV time series kept in memory and written atomically on [`Series::flush`].
#[derive(Debug, Clone)]
pub struct Series {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Series {
    /// A series with the given column names (units in the names, e.g. `t_s`).
    pub fn new(path: PathBuf, header: Vec<String>) -> Self {
        Self {
            path,
            header,
            rows: Vec::new(),
        }
    }

    /// Reads an existing series written by this type, keeping the rows whose first column is
    /// at most `t_max` (used to continue a resumed run without duplicating rows).
    pub fn resume(path: PathBuf, header: Vec<String>, t_max: f64) -> Self {
        let mut s = Self::new(path.clone(), header);
        if let Ok(text) = fs::read_to_string(&path) {
            for line in text.lines().skip(1) {
                let row: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
                if let Ok(row) = row
                    && row.first().is_some_and(|&t| t <= t_max)
                    && row.len() == s.header.len()
                {
                    s.rows.push(row);
                }
            }
        }
        s
    }

    /// Keeps the rows for which `keep` is true.
    pub fn retain(&mut self, keep: impl FnMut(&Vec<f64>) -> bool) {
        self.rows.retain(keep);
    }

    /// Appends a row.
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The rows.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Writes the file (atomically).
    pub fn flush(&self) -> std::io::Result<()> {
        let mut s = String::with_capacity(32 * (self.rows.len() + 1) * self.header.len());
        s.push_str(&self.header.join(","));
        s.push('\n');
        for r in &self.rows {
            let mut first = true;
            for x in r {
                if !first {
                    s.push(',');
                }
                first = false;
                // shortest representation that reads back exactly
                s.push_str(&format!("{x:?}"));
            }
            s.push('\n');
        }
        write_atomic(&self.path, s.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_round_trips_and_resume_drops_later_rows() {
        let dir = std::env::temp_dir().join(format!("ballast-series-{}", std::process::id()));
        let p = dir.join("s.csv");
        let mut s = Series::new(p.clone(), vec!["t_s".into(), "x_m".into()]);
        s.push(vec![0.0, 1.0]);
        s.push(vec![0.1, 0.25]);
        s.push(vec![0.2, -3.5e-7]);
        s.flush().unwrap();
        let r = Series::resume(p, vec!["t_s".into(), "x_m".into()], 0.15);
        assert_eq!(r.rows(), &[vec![0.0, 1.0], vec![0.1, 0.25]]);
        std::fs::remove_dir_all(dir).ok();
    }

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
