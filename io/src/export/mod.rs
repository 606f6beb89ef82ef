//! Exports of frames for other tools: VTK XML PolyData files with `.pvd` collections for
//! ParaView ([`vtk`]) and one CSV table per frame for spreadsheets and pandas ([`csv`]).
//!
//! An [`Exporter`] takes frames one at a time (a frame is written and dropped before the next
//! is read, so a long recording streams) and writes the collections that list them when it is
//! finished. [`export_recording`] exports every `increment`-th frame of a recording between two
//! times; [`export_state`] exports one frame made from a simulation's state (a checkpoint).
//! Every file is written atomically.
//!
//! Coordinates are the model's in-plane coordinates `(u, w)`, written as `x` and `y` (VTK
//! points get `z = 0`). Units are those of the recording: m, rad, s, N (per unit thickness
//! where the model's forces are).

mod base64;
pub mod csv;
pub mod vtk;

use crate::error::IoError;
use crate::record::{Frame, FramePick, RecordHeader, RecordReader, ShapeRecord};
use std::path::{Path, PathBuf};

/// What to export, and where.
#[derive(Clone, Debug, Default)]
pub struct ExportOptions {
    /// Every this many frames of the window (1 or 0: all).
    pub increment: usize,
    /// From this model time (s).
    pub from: Option<f64>,
    /// To this model time (s).
    pub to: Option<f64>,
    /// The directory of the VTK files and their `.pvd` collections, if wanted.
    pub vtk: Option<PathBuf>,
    /// The directory of the CSV tables, if wanted.
    pub csv: Option<PathBuf>,
}

/// What an export wrote.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ExportReport {
    /// Frames exported.
    pub frames: usize,
    /// Model time of the first and the last frame exported (s).
    pub span_s: (f64, f64),
    /// The collections: the `.pvd` files and the CSV index `frames.csv`.
    pub collections: Vec<PathBuf>,
    /// The files of the frames (`.vtp`, `.csv`), in the order they were written.
    pub files: Vec<PathBuf>,
}

/// The frames an export with `o` takes.
pub fn pick(o: &ExportOptions) -> FramePick {
    FramePick {
        increment: o.increment,
        from: o.from,
        to: o.to,
    }
}

/// Writes frames as the options ask, one at a time.
pub struct Exporter {
    source: PathBuf,
    vtk: Option<vtk::VtkSeries>,
    csv: Option<csv::CsvSeries>,
    frames: usize,
    span: (f64, f64),
    files: Vec<PathBuf>,
}

impl Exporter {
    /// An exporter of the frames of `source` (the file they come from, named in errors);
    /// `header` says which main-system bodies there are and their outlines.
    ///
    /// Asking for neither VTK nor CSV is an error.
    pub fn new(source: &Path, header: &RecordHeader, o: &ExportOptions) -> Result<Self, IoError> {
        if o.vtk.is_none() && o.csv.is_none() {
            return Err(export_error(
                source,
                "nothing to write: ask for VTK files, CSV tables or both".into(),
            ));
        }
        Ok(Self {
            source: source.to_path_buf(),
            vtk: o
                .vtk
                .as_ref()
                .map(|d| vtk::VtkSeries::new(d, source, header)),
            csv: o.csv.as_ref().map(|d| csv::CsvSeries::new(d)),
            frames: 0,
            span: (f64::NAN, f64::NAN),
            files: Vec::new(),
        })
    }

    /// Writes `frame`, whose particles' outlines `shape` gives by id.
    pub fn frame(
        &mut self,
        shape: &dyn Fn(u64) -> Option<ShapeRecord>,
        frame: &Frame,
    ) -> Result<(), IoError> {
        check(&self.source, frame)?;
        let n = self.frames;
        if let Some(v) = &mut self.vtk {
            self.files.extend(v.frame(n, shape, frame)?);
        }
        if let Some(c) = &mut self.csv {
            self.files.push(c.frame(n, frame)?);
        }
        if n == 0 {
            self.span.0 = frame.t;
        }
        self.span.1 = frame.t;
        self.frames += 1;
        Ok(())
    }

    /// Writes the collections that list the frames written, and says what was written.
    pub fn finish(mut self) -> Result<ExportReport, IoError> {
        let mut collections = Vec::new();
        if let Some(v) = self.vtk {
            let (files, pvds) = v.finish()?;
            self.files.extend(files);
            collections.extend(pvds);
        }
        if let Some(c) = self.csv {
            collections.push(c.finish()?);
        }
        Ok(ExportReport {
            frames: self.frames,
            span_s: self.span,
            collections,
            files: self.files,
        })
    }
}

/// Exports the recording at `path`: every `o.increment`-th frame between `o.from` and `o.to`.
///
/// A recording without a frame in that window is an error that names the file and says which
/// times it holds.
pub fn export_recording(path: &Path, o: &ExportOptions) -> Result<ExportReport, IoError> {
    let mut r = RecordReader::open(path)?;
    let picked = r.pick(&pick(o))?;
    let mut e = Exporter::new(path, r.header(), o)?;
    for k in picked {
        let f = r.frame(k)?;
        e.frame(&|id| r.shape(id).cloned(), &f)?;
    }
    e.finish()
}

/// Exports one frame made from a state (a checkpoint's, read from `source`), its particles'
/// outlines given by `shape`, unless its time lies outside the window of `o`, which is an
/// error naming `source`.
pub fn export_state(
    source: &Path,
    header: &RecordHeader,
    shape: &dyn Fn(u64) -> Option<ShapeRecord>,
    frame: &Frame,
    o: &ExportOptions,
) -> Result<ExportReport, IoError> {
    if pick(o).indices([frame.t]).is_empty() {
        return Err(export_error(
            source,
            format!(
                "its state at t = {} s lies outside the window from {} to {}",
                frame.t,
                bound(o.from, "the start"),
                bound(o.to, "the end")
            ),
        ));
    }
    let mut e = Exporter::new(source, header, o)?;
    e.frame(shape, frame)?;
    e.finish()
}

// a window's end for a message
fn bound(t: Option<f64>, open: &str) -> String {
    t.map_or_else(|| open.into(), |t| format!("t = {t} s"))
}

pub(crate) fn export_error(path: &Path, message: String) -> IoError {
    IoError::Export {
        path: path.to_path_buf(),
        message,
    }
}

// a frame's per-particle lists all have one entry per particle
fn check(source: &Path, f: &Frame) -> Result<(), IoError> {
    let n = f.id.len();
    let lens = [
        f.fraction.len(),
        f.vertices.len(),
        f.pose.len(),
        f.velocity.len(),
        f.acceleration.len(),
        f.force_factor.len(),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(export_error(
            source,
            format!(
                "the frame at t = {} s has {n} ids but lists of {lens:?} entries",
                f.t
            ),
        ));
    }
    Ok(())
}

/// A number as text that reads back to the same `f64`: plain decimals for ordinary
/// magnitudes, scientific notation for very small and very large ones.
pub(crate) fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-5..1e15).contains(&a) || !a.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_to_read_back_exactly() {
        for x in [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            1e-7,
            -2.5e-12,
            6.02e23,
            1e15,
            123.456,
        ] {
            let s = num(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.len() < 26, "{s}");
        }
        assert_eq!(num(1e-7), "1e-7");
        assert_eq!(num(0.25), "0.25");
    }
}
