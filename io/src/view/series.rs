//! The curves plotted under the animation: kinetic energy, mean speed and contact counts
//! computed frame by frame from the recording, and the columns of a series file beside it.

use super::data::ShapeOut;
use crate::error::IoError;
use crate::plot::column_label;
use crate::record::Frame;
use crate::series::Series;
use serde::Serialize;
use std::path::Path;

/// At most this many points of a series file's column are embedded (every k-th row).
pub const MAX_FILE_POINTS: usize = 2000;

/// One curve: a label and its points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub(crate) struct Curve {
    /// What it shows, with its unit.
    pub name: String,
    /// Model times (s).
    pub t: Vec<f64>,
    /// Values.
    pub y: Vec<f64>,
    /// True for a series file's column, false for a curve computed from the frames.
    pub from_file: bool,
}

/// The figures of each frame, gathered as the frames stream by.
#[derive(Clone, Debug, Default)]
pub(crate) struct FrameSeries {
    t: Vec<f64>,
    kinetic: Vec<f64>,
    mean_speed: Vec<f64>,
    contacts: Vec<f64>,
    touching: Vec<f64>,
    any_contact: bool,
}

impl FrameSeries {
    /// Adds frame `f`, whose particle `i` has shape `shapes[keys[i]]`, in a medium
    /// `thickness` thick.
    pub fn include(&mut self, f: &Frame, keys: &[u32], shapes: &[ShapeOut], thickness: f64) {
        let mut kinetic = 0.0;
        let mut speed = 0.0;
        for (v, &key) in f.velocity.iter().zip(keys) {
            let s = &shapes[key as usize];
            kinetic += 0.5 * (s.area * (v[0] * v[0] + v[1] * v[1]) + s.polar * v[2] * v[2]);
            speed += v[0].hypot(v[1]);
        }
        let n = f.velocity.len().max(1) as f64;
        self.t.push(f.t);
        self.kinetic.push(kinetic * thickness);
        self.mean_speed.push(speed / n);
        self.contacts.push(f.contacts.len() as f64);
        self.touching
            .push(f.force_factor.iter().filter(|&&x| x > 0.0).count() as f64);
        self.any_contact |= !f.contacts.is_empty();
    }

    /// The curves: the kinetic energy over the density, the mean speed, the contacts (when
    /// the recording holds the contact network) and the particles that touch another body.
    pub fn curves(self) -> Vec<Curve> {
        let curve = |name: &str, y: Vec<f64>| Curve {
            name: name.into(),
            t: self.t.clone(),
            y,
            from_file: false,
        };
        let mut out = vec![
            curve("kinetic energy / density (J m³/kg)", self.kinetic.clone()),
            curve("mean speed (m/s)", self.mean_speed.clone()),
        ];
        if self.any_contact {
            out.push(curve("contacts", self.contacts.clone()));
        }
        out.push(curve(
            "particles touching (force factor > 0)",
            self.touching.clone(),
        ));
        out
    }
}

/// The area (m²) and polar second moment of area about the centre (m⁴) of a shape in its
/// body frame.
pub(crate) fn area_moments(radius: f64, vertices: &[[f64; 2]]) -> (f64, f64) {
    if vertices.len() < 3 {
        let a = std::f64::consts::PI * radius * radius;
        return (a, 0.5 * a * radius * radius);
    }
    let (mut a, mut j) = (0.0, 0.0);
    for (k, p) in vertices.iter().enumerate() {
        let q = vertices[(k + 1) % vertices.len()];
        let cross = p[0] * q[1] - q[0] * p[1];
        a += cross;
        j += cross
            * (p[0] * p[0] + p[0] * q[0] + q[0] * q[0] + p[1] * p[1] + p[1] * q[1] + q[1] * q[1]);
    }
    (0.5 * a.abs(), (j / 12.0).abs())
}

/// The columns of the series file `path` (its first column the time) between `t0` and `t1`,
/// at most [`MAX_FILE_POINTS`] points each; the step column is left out. Also returns the
/// rows the file has.
pub(crate) fn file_curves(path: &Path, t0: f64, t1: f64) -> Result<(Vec<Curve>, usize), IoError> {
    let s = Series::read(path.to_path_buf())?;
    let slack = 1e-9 * (t1 - t0).abs().max(1e-9);
    let rows: Vec<&Vec<f64>> = s
        .rows()
        .iter()
        .filter(|r| r[0] >= t0 - slack && r[0] <= t1 + slack)
        .collect();
    let stride = rows.len().div_ceil(MAX_FILE_POINTS).max(1);
    let kept: Vec<&Vec<f64>> = rows.iter().step_by(stride).copied().collect();
    let curves = s
        .header()
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, name)| name.as_str() != "step")
        .map(|(c, name)| Curve {
            name: column_label(name),
            t: kept.iter().map(|r| r[0]).collect(),
            y: kept.iter().map(|r| r[c]).collect(),
            from_file: true,
        })
        .collect();
    Ok((curves, s.len()))
}
