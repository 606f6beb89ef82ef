//! CSV time series: kept in memory, written atomically, continued by a resumed run, and read
//! back (for plots).

use crate::IoError;
use crate::atomic::write_atomic;
use std::fs;
use std::path::{Path, PathBuf};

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

    /// Reads a series written by this type, strictly: the first line names the columns and
    /// every further line holds one number per column. A file that cannot be read, or a line
    /// that is not such a row, is an error naming the file (and the line).
    pub fn read(path: PathBuf) -> Result<Self, IoError> {
        let text = fs::read_to_string(&path).map_err(|e| IoError::file("reading", &path, e))?;
        let mut lines = text.lines();
        let header: Vec<String> = match lines.next() {
            Some(h) if !h.trim().is_empty() => h.split(',').map(|c| c.trim().to_string()).collect(),
            _ => {
                return Err(IoError::Series {
                    path,
                    message: "has no header line naming the columns".into(),
                });
            }
        };
        let mut s = Self::new(path, header);
        for (i, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let bad = |message: String| IoError::Series {
                path: s.path.clone(),
                message: format!("line {}: {message}", i + 2),
            };
            let row = line
                .split(',')
                .map(|x| {
                    x.trim()
                        .parse::<f64>()
                        .map_err(|_| bad(format!("{x:?} is not a number")))
                })
                .collect::<Result<Vec<f64>, _>>()?;
            if row.len() != s.header.len() {
                return Err(bad(format!(
                    "{} values for {} columns",
                    row.len(),
                    s.header.len()
                )));
            }
            s.rows.push(row);
        }
        Ok(s)
    }

    /// The column names.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The file the series is written to.
    pub fn path(&self) -> &Path {
        &self.path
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
}
