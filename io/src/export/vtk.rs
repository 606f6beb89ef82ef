//! VTK XML PolyData (`.vtp`) for ParaView, with a `.pvd` collection per series that lists
//! each frame's file with its time. The arrays are inline in VTK's binary form (base64): they
//! read back to the bits written, whatever a reader's decimal parser, and are smaller than text.
//!
//! Three series are written into the export's directory:
//! * `particles_NNNNN.vtp` (`particles.pvd`): each particle as a polygon at its pose, a disk
//!   as a regular polygon of [`DISK_SIDES`] sides, with the cell data of [`PARTICLE_FIELDS`];
//! * `bodies_NNNNN.vtp` (`bodies.pvd`): each main-system body's outline from the recording's
//!   header, posed by the frame, with the body's index in the header as cell data `body`;
//!   written when some body has an outline;
//! * `contacts_NNNNN.vtp` (`contacts.pvd`): each contact as a line from a particle's centre to
//!   the other particle's centre, or to the nearest point of a body's outline, with its normal
//!   force; written when some frame exported has contacts (then for every frame, empty where
//!   a frame has none, so that ParaView never shows an earlier frame's network).
//!
//! `NNNNN` counts the frames exported from 0. Points are `(u, w, 0)`. Each file also holds its
//! time as the field data `TimeValue`.

use super::base64::encode;
use super::{export_error, num};
use crate::atomic::write_atomic_with;
use crate::error::IoError;
use crate::record::{Frame, RecordHeader, ShapeRecord};
use mbs_core::{Pose2, Vec2};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Sides of the polygon that stands for a disk.
pub const DISK_SIDES: usize = 24;

/// The cell data of a particle, with their units.
pub const PARTICLE_FIELDS: [(&str, &str); 11] = [
    ("id", "the stable particle id"),
    ("fraction", "geometry fraction"),
    ("vertices", "vertex count (0 for a disk)"),
    ("angle", "rad"),
    ("velocity", "m/s, (u', w', 0)"),
    ("angular_velocity", "rad/s"),
    ("speed", "m/s, |(u', w')|"),
    ("acceleration", "m/s^2, (u'', w'', 0)"),
    ("angular_acceleration", "rad/s^2"),
    (
        "force_factor",
        "N, the sum of the magnitudes of its contact forces",
    ),
    (
        "body",
        "-1: a particle (the bodies' files hold the body's index)",
    ),
];

/// The cell data of a contact line.
pub const CONTACT_FIELDS: [(&str, &str); 4] = [
    ("normal_force", "N"),
    ("particle_a", "id of the first particle"),
    (
        "particle_b",
        "id of the second particle, -1 when it is a body",
    ),
    (
        "body",
        "the body's index in the header, -1 between particles",
    ),
];

/// One cell-data array.
enum Values {
    Float(usize, Vec<f64>),
    Int(Vec<i64>),
    Unsigned(Vec<u64>),
}

/// The cells of one piece, all of one kind, with their cell data.
#[derive(Default)]
struct Piece {
    points: Vec<Vec2>,
    // the end of each cell in `connectivity`
    offsets: Vec<usize>,
    connectivity: Vec<usize>,
    lines: bool,
    fields: Vec<(&'static str, Values)>,
}

impl Piece {
    fn cell(&mut self, points: impl IntoIterator<Item = Vec2>) {
        for p in points {
            self.connectivity.push(self.points.len());
            self.points.push(p);
        }
        self.offsets.push(self.connectivity.len());
    }
}

/// The files of one export, written frame by frame, and their collections.
pub(crate) struct VtkSeries {
    dir: PathBuf,
    // the file the frames come from
    source: PathBuf,
    outlines: Vec<(usize, Vec<Vec2>)>,
    particles: Vec<(f64, String)>,
    bodies: Vec<(f64, String)>,
    contacts: Vec<(f64, String)>,
    // frames written without a contacts file, while no frame had contacts
    bare: Vec<(usize, f64)>,
}

impl VtkSeries {
    pub(crate) fn new(dir: &Path, source: &Path, header: &RecordHeader) -> Self {
        let outlines = header
            .outlines
            .iter()
            .enumerate()
            .filter(|(_, o)| o.len() >= 3)
            .map(|(k, o)| (k, o.iter().map(|v| Vec2::new(v[0], v[1])).collect()))
            .collect();
        Self {
            dir: dir.to_path_buf(),
            source: source.to_path_buf(),
            outlines,
            particles: Vec::new(),
            bodies: Vec::new(),
            contacts: Vec::new(),
            bare: Vec::new(),
        }
    }

    /// Writes the files of the `n`-th frame exported and returns them; a frame with a particle
    /// of unknown shape, or a contact of bodies it does not hold, is an error naming the source.
    pub(crate) fn frame(
        &mut self,
        n: usize,
        shape: &dyn Fn(u64) -> Option<ShapeRecord>,
        f: &Frame,
    ) -> Result<Vec<PathBuf>, IoError> {
        let source = self.source.clone();
        let bad = |m: String| export_error(&source, m);
        let mut written = Vec::new();
        let name = format!("particles_{n:05}.vtp");
        written.push(self.write(&name, f.t, &particles(shape, f).map_err(bad)?)?);
        self.particles.push((f.t, name));
        if !self.outlines.is_empty() {
            let name = format!("bodies_{n:05}.vtp");
            written.push(self.write(&name, f.t, &bodies(&self.outlines, f))?);
            self.bodies.push((f.t, name));
        }
        if f.contacts.is_empty() && self.contacts.is_empty() {
            self.bare.push((n, f.t));
        } else {
            let name = format!("contacts_{n:05}.vtp");
            written.push(self.write(&name, f.t, &contacts(&self.outlines, f).map_err(bad)?)?);
            self.contacts.push((f.t, name));
        }
        Ok(written)
    }

    /// Writes the empty contacts files that the frames before the first with contacts lack,
    /// then the collections; returns those contacts files and the collections.
    pub(crate) fn finish(mut self) -> Result<(Vec<PathBuf>, Vec<PathBuf>), IoError> {
        let mut files = Vec::new();
        if !self.contacts.is_empty() {
            let mut early = Vec::new();
            for &(n, t) in &self.bare {
                let name = format!("contacts_{n:05}.vtp");
                let empty = Piece {
                    lines: true,
                    fields: contact_fields(Vec::new(), Vec::new(), Vec::new(), Vec::new()),
                    ..Default::default()
                };
                files.push(self.write(&name, t, &empty)?);
                early.push((t, name));
            }
            early.append(&mut self.contacts);
            self.contacts = early;
        }
        let mut pvds = Vec::new();
        for (series, list) in [
            ("particles", &self.particles),
            ("bodies", &self.bodies),
            ("contacts", &self.contacts),
        ] {
            if !list.is_empty() {
                let path = self.dir.join(format!("{series}.pvd"));
                write_atomic_with(&path, |w| write_pvd(w, list))
                    .map_err(|e| IoError::file("writing", &path, e))?;
                pvds.push(path);
            }
        }
        Ok((files, pvds))
    }

    fn write(&self, name: &str, t: f64, piece: &Piece) -> Result<PathBuf, IoError> {
        let path = self.dir.join(name);
        write_atomic_with(&path, |w| write_vtp(w, t, piece))
            .map_err(|e| IoError::file("writing", &path, e))?;
        Ok(path)
    }
}

// a particle's outline at its pose: a polygon's vertices, or a disk's regular polygon
fn outline(s: &ShapeRecord, pose: Pose2) -> Vec<Vec2> {
    match s {
        ShapeRecord::Disk { radius } => (0..DISK_SIDES)
            .map(|k| {
                let a = pose.angle + std::f64::consts::TAU * k as f64 / DISK_SIDES as f64;
                pose.pos + *radius * Vec2::new(a.cos(), a.sin())
            })
            .collect(),
        ShapeRecord::Polygon { vertices, .. } => vertices
            .iter()
            .map(|v| pose.transform_point(Vec2::new(v[0], v[1])))
            .collect(),
    }
}

fn pose(p: &[f64; 3]) -> Pose2 {
    Pose2::new(Vec2::new(p[0], p[1]), p[2])
}

// the particles of a frame as polygons with their fields
fn particles(shape: &dyn Fn(u64) -> Option<ShapeRecord>, f: &Frame) -> Result<Piece, String> {
    let mut piece = Piece::default();
    for (i, &id) in f.id.iter().enumerate() {
        let s = shape(id).ok_or_else(|| {
            format!(
                "the frame at t = {} s holds particle id {id}, whose shape is not known",
                f.t
            )
        })?;
        piece.cell(outline(&s, pose(&f.pose[i])));
    }
    let planar =
        |v: &[[f64; 3]]| Values::Float(3, v.iter().flat_map(|x| [x[0], x[1], 0.0]).collect());
    let third = |v: &[[f64; 3]]| Values::Float(1, v.iter().map(|x| x[2]).collect());
    let int = |v: &[u16]| Values::Int(v.iter().map(|&x| x as i64).collect());
    piece.fields = vec![
        ("id", Values::Unsigned(f.id.clone())),
        ("fraction", int(&f.fraction)),
        ("vertices", int(&f.vertices)),
        ("angle", third(&f.pose)),
        ("velocity", planar(&f.velocity)),
        ("angular_velocity", third(&f.velocity)),
        (
            "speed",
            Values::Float(1, f.velocity.iter().map(|v| v[0].hypot(v[1])).collect()),
        ),
        ("acceleration", planar(&f.acceleration)),
        ("angular_acceleration", third(&f.acceleration)),
        ("force_factor", Values::Float(1, f.force_factor.clone())),
        ("body", Values::Int(vec![-1; f.id.len()])),
    ];
    Ok(piece)
}

// the main-system bodies with outlines, at the frame's poses
fn bodies(outlines: &[(usize, Vec<Vec2>)], f: &Frame) -> Piece {
    let mut piece = Piece::default();
    let mut index = Vec::new();
    for (k, o) in outlines {
        let Some(p) = f.bodies.get(*k) else { continue };
        let p = pose(p);
        piece.cell(o.iter().map(|v| p.transform_point(*v)));
        index.push(*k as i64);
    }
    piece.fields = vec![("body", Values::Int(index))];
    piece
}

fn contact_fields(
    force: Vec<f64>,
    a: Vec<i64>,
    b: Vec<i64>,
    body: Vec<i64>,
) -> Vec<(&'static str, Values)> {
    vec![
        ("normal_force", Values::Float(1, force)),
        ("particle_a", Values::Int(a)),
        ("particle_b", Values::Int(b)),
        ("body", Values::Int(body)),
    ]
}

// the contact network as lines, each from a particle's centre
fn contacts(outlines: &[(usize, Vec<Vec2>)], f: &Frame) -> Result<Piece, String> {
    let n = f.id.len();
    let mut piece = Piece {
        lines: true,
        ..Default::default()
    };
    let (mut force, mut a, mut b, mut body) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let centre = |i: usize| Vec2::new(f.pose[i][0], f.pose[i][1]);
    for c in &f.contacts {
        let bad = || {
            format!(
                "the frame at t = {} s has a contact of {} and {}, with {n} particles and {} bodies",
                f.t,
                c.a,
                c.b,
                f.bodies.len()
            )
        };
        let (p, other) = match (end(c.a, n, f), end(c.b, n, f)) {
            (Some(End::Particle(i)), Some(e)) | (Some(e), Some(End::Particle(i))) => (i, e),
            _ => return Err(bad()),
        };
        let from = centre(p);
        let (to, other_id, k) = match other {
            End::Particle(j) => (centre(j), f.id[j] as i64, -1),
            End::Body(k) => (nearest_on_body(outlines, f, k, from), -1, k as i64),
        };
        piece.cell([from, to]);
        force.push(c.normal_force);
        a.push(f.id[p] as i64);
        b.push(other_id);
        body.push(k);
    }
    piece.fields = contact_fields(force, a, b, body);
    Ok(piece)
}

enum End {
    Particle(usize),
    Body(usize),
}

// what a contact's index names in the frame
fn end(x: u32, n: usize, f: &Frame) -> Option<End> {
    let k = (u32::MAX - x) as usize;
    if (x as usize) < n {
        Some(End::Particle(x as usize))
    } else if k < f.bodies.len() {
        Some(End::Body(k))
    } else {
        None
    }
}

/// The point of body `k`'s posed outline nearest to `p`, or the origin of its frame when it
/// has no outline.
fn nearest_on_body(outlines: &[(usize, Vec<Vec2>)], f: &Frame, k: usize, p: Vec2) -> Vec2 {
    let frame = pose(&f.bodies[k]);
    let Some((_, o)) = outlines.iter().find(|(j, _)| *j == k) else {
        return frame.pos;
    };
    let world: Vec<Vec2> = o.iter().map(|v| frame.transform_point(*v)).collect();
    let mut best = (f64::INFINITY, frame.pos);
    for (i, &s) in world.iter().enumerate() {
        let e = world[(i + 1) % world.len()];
        let d = e - s;
        let t = if d.norm_squared() > 0.0 {
            ((p - s).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = s + t * d;
        let dist = (q - p).norm_squared();
        if dist < best.0 {
            best = (dist, q);
        }
    }
    best.1
}

// one PolyData file of one piece, its arrays in VTK's inline binary form
fn write_vtp(w: &mut dyn Write, t: f64, piece: &Piece) -> std::io::Result<()> {
    let cells = piece.offsets.len();
    let (lines, polys) = if piece.lines { (cells, 0) } else { (0, cells) };
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    )?;
    writeln!(w, "  <PolyData>")?;
    writeln!(w, "    <FieldData>")?;
    array(
        w,
        r#"type="Float64" Name="TimeValue" NumberOfTuples="1""#,
        &bytes(&[t]),
    )?;
    writeln!(w, "    </FieldData>")?;
    writeln!(
        w,
        r#"    <Piece NumberOfPoints="{}" NumberOfVerts="0" NumberOfLines="{lines}" NumberOfStrips="0" NumberOfPolys="{polys}">"#,
        piece.points.len()
    )?;
    writeln!(w, "      <Points>")?;
    let points: Vec<f64> = piece.points.iter().flat_map(|p| [p.x, p.y, 0.0]).collect();
    array(
        w,
        r#"type="Float64" Name="Points" NumberOfComponents="3""#,
        &bytes(&points),
    )?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "      <CellData>")?;
    for (name, values) in &piece.fields {
        let (kind, components, data) = match values {
            Values::Float(k, v) => ("Float64", *k, bytes(v)),
            Values::Int(v) => ("Int64", 1, bytes(v)),
            Values::Unsigned(v) => ("UInt64", 1, bytes(v)),
        };
        array(
            w,
            &format!(r#"type="{kind}" Name="{name}" NumberOfComponents="{components}""#),
            &data,
        )?;
    }
    writeln!(w, "      </CellData>")?;
    let tag = if piece.lines { "Lines" } else { "Polys" };
    writeln!(w, "      <{tag}>")?;
    let int = |v: &[usize]| bytes(&v.iter().map(|&x| x as i64).collect::<Vec<_>>());
    array(
        w,
        r#"type="Int64" Name="connectivity""#,
        &int(&piece.connectivity),
    )?;
    array(w, r#"type="Int64" Name="offsets""#, &int(&piece.offsets))?;
    writeln!(w, "      </{tag}>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </PolyData>")?;
    writeln!(w, "</VTKFile>")
}

// numbers as their little-endian bytes
trait LittleEndian: Copy {
    fn le(self) -> [u8; 8];
}

impl LittleEndian for f64 {
    fn le(self) -> [u8; 8] {
        self.to_le_bytes()
    }
}

impl LittleEndian for i64 {
    fn le(self) -> [u8; 8] {
        self.to_le_bytes()
    }
}

impl LittleEndian for u64 {
    fn le(self) -> [u8; 8] {
        self.to_le_bytes()
    }
}

fn bytes<T: LittleEndian>(v: &[T]) -> Vec<u8> {
    v.iter().flat_map(|x| x.le()).collect()
}

// a data array in VTK's inline binary form: the base64 of the data's length in bytes (a
// UInt64, the file's header type) followed by the data, as VTK writes it
fn array(w: &mut dyn Write, attributes: &str, data: &[u8]) -> std::io::Result<()> {
    let mut block = (data.len() as u64).to_le_bytes().to_vec();
    block.extend_from_slice(data);
    writeln!(w, r#"        <DataArray {attributes} format="binary">"#)?;
    writeln!(w, "          {}", encode(&block))?;
    writeln!(w, "        </DataArray>")
}

/// Writes a `.pvd` collection that lists each file (relative to the collection) with its time.
pub fn write_pvd(w: &mut dyn Write, list: &[(f64, String)]) -> std::io::Result<()> {
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#
    )?;
    writeln!(w, "  <Collection>")?;
    for (t, file) in list {
        writeln!(
            w,
            r#"    <DataSet timestep="{}" group="" part="0" file="{}"/>"#,
            num(*t),
            xml_escape(file)
        )?;
    }
    writeln!(w, "  </Collection>")?;
    writeln!(w, "</VTKFile>")
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
