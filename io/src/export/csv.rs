//! CSV tables of frames: `particles_NNNNN.csv` with one row per particle for each frame
//! exported (`NNNNN` counts them from 0), and the index `frames.csv` with a row per frame.
//!
//! The columns of a frame's table are [`COLUMNS`], each name carrying its unit. Numbers read
//! back to the bits written.

use super::num;
use crate::atomic::write_atomic_with;
use crate::error::IoError;
use crate::record::Frame;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The columns of a frame's table: the time, the particle's id, fraction and vertex count (0
/// for a disk), its pose, velocity and acceleration, its speed and its force factor.
pub const COLUMNS: [&str; 15] = [
    "t_s",
    "id",
    "fraction",
    "vertices",
    "x_m",
    "y_m",
    "phi_rad",
    "vx_m_s",
    "vy_m_s",
    "omega_rad_s",
    "ax_m_s2",
    "ay_m_s2",
    "alpha_rad_s2",
    "speed_m_s",
    "force_factor_N",
];

/// The columns of the index `frames.csv`: the frame's number in the export, its time, the
/// accepted steps of its run, its stage, its particles and its table's file name.
pub const INDEX_COLUMNS: [&str; 6] = ["frame", "t_s", "step", "stage", "particles", "file"];

/// The tables of one export, written frame by frame, and their index.
pub(crate) struct CsvSeries {
    dir: PathBuf,
    index: Vec<String>,
}

impl CsvSeries {
    pub(crate) fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            index: Vec::new(),
        }
    }

    /// Writes the table of the `n`-th frame exported and returns its path.
    pub(crate) fn frame(&mut self, n: usize, f: &Frame) -> Result<PathBuf, IoError> {
        let name = format!("particles_{n:05}.csv");
        let path = self.dir.join(&name);
        write_atomic_with(&path, |w| write_table(w, f))
            .map_err(|e| IoError::file("writing", &path, e))?;
        self.index.push(format!(
            "{n},{},{},{},{},{name}",
            num(f.t),
            f.step,
            quoted(&f.stage),
            f.id.len()
        ));
        Ok(path)
    }

    /// Writes the index and returns its path.
    pub(crate) fn finish(self) -> Result<PathBuf, IoError> {
        let path = self.dir.join("frames.csv");
        write_atomic_with(&path, |w| {
            writeln!(w, "{}", INDEX_COLUMNS.join(","))?;
            self.index.iter().try_for_each(|row| writeln!(w, "{row}"))
        })
        .map_err(|e| IoError::file("writing", &path, e))?;
        Ok(path)
    }
}

/// Writes the table of frame `f`: the header line of [`COLUMNS`], then a row per particle.
pub fn write_table(w: &mut dyn Write, f: &Frame) -> std::io::Result<()> {
    writeln!(w, "{}", COLUMNS.join(","))?;
    let t = num(f.t);
    for i in 0..f.id.len() {
        let (p, v, a) = (f.pose[i], f.velocity[i], f.acceleration[i]);
        write!(w, "{t},{},{},{}", f.id[i], f.fraction[i], f.vertices[i])?;
        for x in p.iter().chain(&v).chain(&a) {
            write!(w, ",{}", num(*x))?;
        }
        writeln!(w, ",{},{}", num(v[0].hypot(v[1])), num(f.force_factor[i]))?;
    }
    Ok(())
}

// a text field, quoted when it holds a comma, a quote or a line break
fn quoted(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_table_has_the_header_and_a_row_per_particle_in_order() {
        let f = Frame {
            t: 0.5,
            id: vec![7, 9],
            fraction: vec![1, 2],
            vertices: vec![0, 5],
            pose: vec![[1.0, 2.0, 0.5], [3.0, 4.0, -0.25]],
            velocity: vec![[3.0, 4.0, 1.0], [0.0, 0.0, 0.0]],
            acceleration: vec![[0.0, -9.81, 0.0], [0.0; 3]],
            force_factor: vec![0.0, 12.5],
            ..Default::default()
        };
        let mut out = Vec::new();
        write_table(&mut out, &f).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], COLUMNS.join(","));
        assert_eq!(lines[1], "0.5,7,1,0,1,2,0.5,3,4,1,0,-9.81,0,5,0");
        assert_eq!(lines[2], "0.5,9,2,5,3,4,-0.25,0,0,0,0,0,0,0,12.5");
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn a_stage_name_with_a_comma_or_a_quote_is_quoted() {
        assert_eq!(quoted("fill"), "fill");
        assert_eq!(quoted("a,b"), "\"a,b\"");
        assert_eq!(quoted("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
