//! The recording as the page embeds it: the frames streamed one at a time into a JSON array
//! of compact frames, then the rest (shapes, window, colour scales, series) as one JSON
//! document.
//!
//! A frame is `{"t": time, "s": step, "g": stage, "n": particles, "k": keys, "d": data}`.
//! `d` is the base64 of little-endian `f32` values: `3 n` poses `(u, w, phi)`, `n` speeds
//! (m/s), `n` force factors (N) and `3 nb` body poses. `k` is the base64 of `n` little-endian
//! `u32` indices into the document's shape table, or the number of an earlier frame whose
//! particles are the same (most frames), so that the keys are embedded once per change of the
//! medium.

use super::series::{Curve, FrameSeries, area_moments};
use crate::error::IoError;
use crate::picture::{fraction_color, ramp};
use crate::record::colour::Scales;
use crate::record::{Frame, RecordHeader, RecordReader, ShapeRecord};
use serde::Serialize;
use std::collections::HashMap;
use std::io::Write;

/// Samples of the colour ramp the page interpolates (the one `ballast play` uses).
const RAMP_SAMPLES: usize = 65;

/// One particle shape of the table: its outline in its body frame and the constants of its
/// particle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub(crate) struct ShapeOut {
    /// The particle's id.
    pub id: u64,
    /// Circumscribed radius (m): a disk's radius.
    pub r: f32,
    /// Vertices `u0, w0, u1, w1, ...` (m); empty for a disk.
    pub v: Vec<f32>,
    /// Geometry fraction.
    pub fraction: u16,
    /// Vertex count (0 for a disk).
    pub vertices: u16,
    /// Area (m²), for the kinetic energy.
    #[serde(skip)]
    pub area: f64,
    /// Polar second moment of area about the centre (m⁴), for the kinetic energy.
    #[serde(skip)]
    pub polar: f64,
}

/// Everything but the frames: what the page needs to draw and plot them.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct Document {
    /// The model's name.
    pub model: String,
    /// The recording's file name.
    pub record: String,
    /// The main-system bodies' names, in the order of a frame's body poses.
    pub bodies: Vec<String>,
    /// Each body's outline, flat `u0, w0, u1, ...` (m; empty for a body without one).
    pub outlines: Vec<Vec<f32>>,
    /// The particles' shapes, indexed by a frame's keys.
    pub shapes: Vec<ShapeOut>,
    /// The world window that holds every embedded frame: `[u_lo, w_lo, u_hi, w_hi]` (m).
    pub window: [f64; 4],
    /// The tops of the force (N) and speed (m/s) colour scales: the largest 98th percentile
    /// over the embedded frames, as `ballast play` takes them.
    pub scales: [f64; 2],
    /// The colour ramp from 0 to 1, sampled evenly.
    pub ramp: Vec<[u8; 3]>,
    /// The colours of the geometry fractions, in turn.
    pub palette: Vec<[u8; 3]>,
    /// The curves under the animation: those computed from the frames, then a series file's.
    pub series: Vec<Curve>,
    /// What was embedded, for the page's size note.
    pub note: Note,
}

/// What the page embeds of the recording.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct Note {
    /// Frames embedded.
    pub frames: usize,
    /// Frames in the recording.
    pub frames_in_record: usize,
    /// Every this many frames.
    pub increment: usize,
    /// Model times of the first and last frame embedded (s).
    pub span_s: (f64, f64),
    /// Bytes of the frames' JSON.
    pub frame_bytes: u64,
    /// The series file plotted, if any (its file name), and the rows it has.
    pub series_file: Option<(String, usize)>,
}

// the compact form of one frame
#[derive(Serialize)]
struct FrameOut<'a> {
    t: f64,
    s: u64,
    g: &'a str,
    n: usize,
    k: Keys,
    d: String,
}

#[derive(Serialize)]
#[serde(untagged)]
enum Keys {
    Same(usize),
    Own(String),
}

/// The shape table, the window and the per-frame figures that the frames build up as they
/// stream by.
pub(crate) struct Gathered {
    pub shapes: Vec<ShapeOut>,
    pub window: [f64; 4],
    pub scales: Scales,
    pub curves: FrameSeries,
    pub frame_bytes: u64,
    pub span_s: (f64, f64),
}

/// Streams frames `picked` of `r` into `w`, the writer of `page`, as a JSON array, one frame
/// read at a time.
pub(crate) fn write_frames(
    w: &mut dyn Write,
    r: &mut RecordReader,
    picked: &[usize],
    page: &std::path::Path,
) -> Result<Gathered, IoError> {
    let path = r.path().to_path_buf();
    let path = path.as_path();
    let io = |e| IoError::file("writing", page, e);
    let mut table: HashMap<u64, u32> = HashMap::new();
    let mut shapes = Vec::new();
    let mut bounds = Bounds::default();
    let mut scales = Scales::default();
    let mut curves = FrameSeries::default();
    let mut last_keys: Option<(Vec<u32>, usize)> = None;
    let mut frame_bytes = 0u64;
    let mut span_s = (f64::NAN, f64::NAN);
    w.write_all(b"[").map_err(io)?;
    for (n, &k) in picked.iter().enumerate() {
        let f = r.frame(k)?;
        let mut keys = Vec::with_capacity(f.id.len());
        for (i, &id) in f.id.iter().enumerate() {
            let key = match table.get(&id) {
                Some(&key) => key,
                None => {
                    let key = shapes.len() as u32;
                    shapes.push(shape_out(r, &f, i, path)?);
                    table.insert(id, key);
                    key
                }
            };
            keys.push(key);
        }
        bounds.frame(r.header(), &f, &keys, &shapes);
        scales.include(&f);
        curves.include(&f, &keys, &shapes, r.header().thickness);
        let keys = match &last_keys {
            Some((prev, at)) if *prev == keys => Keys::Same(*at),
            _ => {
                let bytes: Vec<u8> = keys.iter().flat_map(|x| x.to_le_bytes()).collect();
                let text = base64(&bytes);
                last_keys = Some((keys, n));
                Keys::Own(text)
            }
        };
        let out = FrameOut {
            t: f.t,
            s: f.step,
            g: &f.stage,
            n: f.id.len(),
            k: keys,
            d: base64(
                &frame_values(&f)
                    .flat_map(f32::to_le_bytes)
                    .collect::<Vec<u8>>(),
            ),
        };
        let text = json(&out, path)?;
        if n > 0 {
            w.write_all(b",\n").map_err(io)?;
        }
        w.write_all(text.as_bytes()).map_err(io)?;
        frame_bytes += text.len() as u64 + 2;
        if n == 0 {
            span_s.0 = f.t;
        }
        span_s.1 = f.t;
    }
    w.write_all(b"]").map_err(io)?;
    Ok(Gathered {
        shapes,
        window: bounds.window(),
        scales,
        curves,
        frame_bytes,
        span_s,
    })
}

// a frame's floats in the order of its `d`
fn frame_values(f: &Frame) -> impl Iterator<Item = f32> + '_ {
    let poses = f.pose.iter().flatten().map(|&x| x as f32);
    let speeds = f.velocity.iter().map(|v| v[0].hypot(v[1]) as f32);
    let forces = f.force_factor.iter().map(|&x| x as f32);
    let bodies = f.bodies.iter().flatten().map(|&x| x as f32);
    poses.chain(speeds).chain(forces).chain(bodies)
}

// the table entry of particle i of f
fn shape_out(
    r: &RecordReader,
    f: &Frame,
    i: usize,
    path: &std::path::Path,
) -> Result<ShapeOut, IoError> {
    let id = f.id[i];
    let (radius, v): (f64, &[[f64; 2]]) = match r.shape(id) {
        Some(ShapeRecord::Disk { radius }) => (*radius, &[]),
        Some(ShapeRecord::Polygon { radius, vertices }) => (*radius, vertices),
        None => {
            return Err(IoError::Record {
                path: path.to_path_buf(),
                message: format!(
                    "particle id {id} of the frame at t = {} s has no shape in the file",
                    f.t
                ),
            });
        }
    };
    let (area, polar) = area_moments(radius, v);
    Ok(ShapeOut {
        id,
        r: radius as f32,
        v: v.iter().flatten().map(|&x| x as f32).collect(),
        fraction: f.fraction[i],
        vertices: f.vertices[i],
        area,
        polar,
    })
}

// the smallest box of the posed outlines and particles seen
#[derive(Clone, Copy)]
struct Bounds {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Default for Bounds {
    fn default() -> Self {
        Self {
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
        }
    }
}

impl Bounds {
    fn grow(&mut self, x: f64, y: f64, r: f64) {
        if x.is_finite() && y.is_finite() {
            self.lo = [self.lo[0].min(x - r), self.lo[1].min(y - r)];
            self.hi = [self.hi[0].max(x + r), self.hi[1].max(y + r)];
        }
    }

    fn frame(&mut self, h: &RecordHeader, f: &Frame, keys: &[u32], shapes: &[ShapeOut]) {
        for (outline, p) in h.outlines.iter().zip(&f.bodies) {
            let (s, c) = p[2].sin_cos();
            for v in outline {
                self.grow(p[0] + c * v[0] - s * v[1], p[1] + s * v[0] + c * v[1], 0.0);
            }
        }
        for (p, &key) in f.pose.iter().zip(keys) {
            self.grow(p[0], p[1], shapes[key as usize].r as f64);
        }
    }

    // the box padded by 5 % of its larger side; a unit box about the origin when empty
    fn window(&self) -> [f64; 4] {
        let span = (self.hi[0] - self.lo[0]).max(self.hi[1] - self.lo[1]);
        if !(span.is_finite() && span >= 0.0) {
            return [-1.0, -1.0, 1.0, 1.0];
        }
        let pad = if span > 0.0 { 0.05 * span } else { 0.5 };
        [
            self.lo[0] - pad,
            self.lo[1] - pad,
            self.hi[0] + pad,
            self.hi[1] + pad,
        ]
    }
}

/// The document of a recording whose frames were gathered.
pub(crate) fn document(
    header: &RecordHeader,
    record: &str,
    frames_in_record: usize,
    increment: usize,
    g: Gathered,
    file_curves: Vec<Curve>,
    series_file: Option<(String, usize)>,
    frames: usize,
) -> Document {
    let mut series = g.curves.curves();
    series.extend(file_curves);
    Document {
        model: header.model.clone(),
        record: record.to_string(),
        bodies: header.bodies.clone(),
        outlines: header
            .outlines
            .iter()
            .map(|o| o.iter().flatten().map(|&x| x as f32).collect())
            .collect(),
        shapes: g.shapes,
        window: g.window,
        scales: [g.scales.force, g.scales.speed],
        ramp: (0..RAMP_SAMPLES)
            .map(|k| ramp(k as f64 / (RAMP_SAMPLES - 1) as f64))
            .collect(),
        palette: (0..8).map(fraction_color).collect(),
        series,
        note: Note {
            frames,
            frames_in_record,
            increment,
            span_s: g.span_s,
            frame_bytes: g.frame_bytes,
            series_file,
        },
    }
}

/// `value` as JSON that is safe inside a `<script>` element: every `<` escaped.
pub(crate) fn json<T: Serialize>(value: &T, path: &std::path::Path) -> Result<String, IoError> {
    serde_json::to_string(value)
        .map(|s| s.replace('<', "\\u003c"))
        .map_err(|source| IoError::Json {
            path: path.to_path_buf(),
            source,
        })
}

/// The standard base64 (RFC 4648, padded) of `bytes`.
pub(crate) fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for b in bytes.chunks(3) {
        let at = |k: usize| b.get(k).copied().unwrap_or(0) as u32;
        let n = at(0) << 16 | at(1) << 8 | at(2);
        for k in 0..4 {
            out.push(if k <= b.len() {
                A[(n >> (18 - 6 * k) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    out
}
