//! What a recording holds: its header, the particles' shapes and the frames, and their byte
//! layouts (see the module docs).

use serde::{Deserialize, Serialize};

/// What a recording is of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecordHeader {
    /// The model's name.
    pub model: String,
    /// The plane of 3-D space the model lies in (`YZ`, `XZ` or `XY`).
    pub plane: String,
    /// Out-of-plane thickness of the medium (m).
    pub thickness: f64,
    /// The main-system bodies, in the order of a frame's body poses.
    pub bodies: Vec<String>,
    /// Each body's contact outline in its own frame (m; empty for a body without one), so
    /// that a player draws the box, sleepers and tools where the poses put them.
    #[serde(default)]
    pub outlines: Vec<Vec<[f64; 2]>>,
}

/// The outline of a particle in its body frame (centre of mass at the origin).
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeRecord {
    /// A disk of this radius (m).
    Disk {
        /// Radius (m).
        radius: f64,
    },
    /// A counter-clockwise polygon (m); `radius` bounds it.
    Polygon {
        /// Circumscribed radius about the centre of mass (m).
        radius: f64,
        /// Vertices `(u, w)` (m).
        vertices: Vec<[f64; 2]>,
    },
}

/// A contact of a frame: two bodies and the normal force between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// The first body: a particle's index in the frame, or `u32::MAX - k` for main-system
    /// body `k`.
    pub a: u32,
    /// The second body, numbered as `a`.
    pub b: u32,
    /// Normal force (N, per unit thickness).
    pub normal_force: f64,
}

/// What an area of a frame marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AreaKind {
    /// The area the medium occupies, `S` of the global porosity (the manual's red filling).
    Occupied,
    /// A working area of local porosity (the manual's green one).
    Window,
}

/// An area a frame marks: a world polygon (m, counter-clockwise) and its name.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaRecord {
    /// What it marks.
    pub kind: AreaKind,
    /// Its name (a porosity window's; "occupied" for the occupied area).
    pub name: String,
    /// Its outline in world coordinates `(u, w)` (m).
    pub outline: Vec<[f64; 2]>,
}

/// One frame: the state of every particle and main-system body at a time. Arrays have one
/// entry per particle, in the order of `id`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Model time (s).
    pub t: f64,
    /// Accepted steps of the run so far.
    pub step: u64,
    /// The stage that was running (empty outside a stage).
    pub stage: String,
    /// Stable particle ids.
    pub id: Vec<u64>,
    /// Geometry fraction of each particle.
    pub fraction: Vec<u16>,
    /// Vertex count (0 for a disk).
    pub vertices: Vec<u16>,
    /// Pose `(u, w, phi)` (m, m, rad).
    pub pose: Vec<[f64; 3]>,
    /// Velocity `(u', w', phi')` (m/s, m/s, rad/s).
    pub velocity: Vec<[f64; 3]>,
    /// Acceleration (m/s^2, m/s^2, rad/s^2).
    pub acceleration: Vec<[f64; 3]>,
    /// Force factor: the sum of the magnitudes of the particle's contact forces (N).
    pub force_factor: Vec<f64>,
    /// Pose of each main-system body's frame `(u, w, phi)`, in the header's order.
    pub bodies: Vec<[f64; 3]>,
    /// The areas the frame marks (the occupied area, porosity windows), when the run has
    /// them; a frame without areas has the bytes of format version 1.
    pub areas: Vec<AreaRecord>,
    /// The contact network, when recorded.
    pub contacts: Vec<ContactRecord>,
}

// little-endian encoding and decoding of the chunk bodies
pub(crate) struct Bytes<'a> {
    buf: &'a [u8],
    at: usize,
}

impl<'a> Bytes<'a> {
    pub(crate) fn new(buf: &'a [u8]) -> Self {
        Self { buf, at: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.buf.len())
            .ok_or_else(|| {
                format!(
                    "the chunk ends at byte {} of {}",
                    self.buf.len(),
                    self.at + n
                )
            })?;
        let s = &self.buf[self.at..end];
        self.at = end;
        Ok(s)
    }

    pub(crate) fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(
            self.take(2)?.try_into().unwrap_or_default(),
        ))
    }

    pub(crate) fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or_default(),
        ))
    }

    pub(crate) fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or_default(),
        ))
    }

    pub(crate) fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }

    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }

    fn f64s<const K: usize>(&mut self, n: usize) -> Result<Vec<[f64; K]>, String> {
        (0..n)
            .map(|_| {
                let mut a = [0.0; K];
                for x in &mut a {
                    *x = self.f64()?;
                }
                Ok(a)
            })
            .collect()
    }

    fn is_done(&self) -> bool {
        self.at == self.buf.len()
    }

    fn remaining(&self) -> usize {
        self.buf.len() - self.at
    }

    pub(crate) fn done(&self) -> Result<(), String> {
        if self.at == self.buf.len() {
            Ok(())
        } else {
            Err(format!(
                "{} bytes left after the chunk's body",
                self.buf.len() - self.at
            ))
        }
    }
}

impl Frame {
    /// The raw body of the frame's chunk.
    pub(crate) fn encode(&self) -> Vec<u8> {
        let n = self.id.len();
        let mut b = Vec::with_capacity(40 + n * 92 + self.bodies.len() * 24);
        b.extend_from_slice(&self.t.to_le_bytes());
        b.extend_from_slice(&self.step.to_le_bytes());
        for k in [n, self.bodies.len(), self.contacts.len()] {
            b.extend_from_slice(&(k as u32).to_le_bytes());
        }
        let stage = self.stage.as_bytes();
        let len = stage.len().min(u16::MAX as usize);
        b.extend_from_slice(&(len as u16).to_le_bytes());
        b.extend_from_slice(&stage[..len]);
        self.id
            .iter()
            .for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
        self.fraction
            .iter()
            .for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
        self.vertices
            .iter()
            .for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
        let mut f64s = |xs: &mut dyn Iterator<Item = &f64>| {
            xs.for_each(|x| b.extend_from_slice(&x.to_le_bytes()))
        };
        f64s(&mut self.pose.iter().flatten());
        f64s(&mut self.velocity.iter().flatten());
        f64s(&mut self.acceleration.iter().flatten());
        f64s(&mut self.force_factor.iter());
        f64s(&mut self.bodies.iter().flatten());
        self.contacts
            .iter()
            .for_each(|c| b.extend_from_slice(&c.a.to_le_bytes()));
        self.contacts
            .iter()
            .for_each(|c| b.extend_from_slice(&c.b.to_le_bytes()));
        self.contacts
            .iter()
            .for_each(|c| b.extend_from_slice(&c.normal_force.to_le_bytes()));
        if !self.areas.is_empty() {
            encode_areas(&self.areas, &mut b);
        }
        b
    }

    /// A frame from the raw body of its chunk.
    pub(crate) fn decode(buf: &[u8]) -> Result<Frame, String> {
        let mut r = Bytes::new(buf);
        let t = r.f64()?;
        let step = r.u64()?;
        let (n, nb, nc) = (r.u32()? as usize, r.u32()? as usize, r.u32()? as usize);
        let s = r.u16()? as usize;
        let stage = String::from_utf8_lossy(r.take(s)?).into_owned();
        // every count is checked against the bytes there are before anything is allocated
        let need = n * 92 + nb * 24 + nc * 16;
        if need > buf.len() {
            return Err(format!(
                "the frame says {n} particles, {nb} bodies and {nc} contacts, which take more than its {} bytes",
                buf.len()
            ));
        }
        let f = Frame {
            t,
            step,
            stage,
            id: (0..n).map(|_| r.u64()).collect::<Result<_, _>>()?,
            fraction: (0..n).map(|_| r.u16()).collect::<Result<_, _>>()?,
            vertices: (0..n).map(|_| r.u16()).collect::<Result<_, _>>()?,
            pose: r.f64s(n)?,
            velocity: r.f64s(n)?,
            acceleration: r.f64s(n)?,
            force_factor: r.f64s::<1>(n)?.into_iter().map(|[x]| x).collect(),
            bodies: r.f64s(nb)?,
            contacts: {
                let a: Vec<u32> = (0..nc).map(|_| r.u32()).collect::<Result<_, _>>()?;
                let b: Vec<u32> = (0..nc).map(|_| r.u32()).collect::<Result<_, _>>()?;
                let f: Vec<f64> = (0..nc).map(|_| r.f64()).collect::<Result<_, _>>()?;
                (0..nc)
                    .map(|k| ContactRecord {
                        a: a[k],
                        b: b[k],
                        normal_force: f[k],
                    })
                    .collect()
            },
            areas: Vec::new(),
        };
        let mut f = f;
        if !r.is_done() {
            f.areas = decode_areas(&mut r)?;
        }
        r.done()?;
        Ok(f)
    }
}

// the areas' tail of a frame: u16 count, then each: u8 kind (0 occupied, 1 window),
// u16 s, s bytes name, u32 m, f64[2 m] outline
fn encode_areas(areas: &[AreaRecord], b: &mut Vec<u8>) {
    let na = areas.len().min(u16::MAX as usize);
    b.extend_from_slice(&(na as u16).to_le_bytes());
    for a in &areas[..na] {
        b.push(match a.kind {
            AreaKind::Occupied => 0,
            AreaKind::Window => 1,
        });
        let name = a.name.as_bytes();
        let len = name.len().min(u16::MAX as usize);
        b.extend_from_slice(&(len as u16).to_le_bytes());
        b.extend_from_slice(&name[..len]);
        b.extend_from_slice(&(a.outline.len() as u32).to_le_bytes());
        for x in a.outline.iter().flatten() {
            b.extend_from_slice(&x.to_le_bytes());
        }
    }
}

fn decode_areas(r: &mut Bytes<'_>) -> Result<Vec<AreaRecord>, String> {
    let na = r.u16()? as usize;
    let mut areas = Vec::with_capacity(na);
    for _ in 0..na {
        let kind = match r.u8()? {
            0 => AreaKind::Occupied,
            1 => AreaKind::Window,
            k => return Err(format!("an area of kind {k}")),
        };
        let s = r.u16()? as usize;
        let name = String::from_utf8_lossy(r.take(s)?).into_owned();
        let m = r.u32()? as usize;
        if m.saturating_mul(16) > r.remaining() {
            return Err(format!("an area of {m} points in a shorter chunk"));
        }
        areas.push(AreaRecord {
            kind,
            name,
            outline: r.f64s(m)?,
        });
    }
    Ok(areas)
}

/// The raw body of a shapes chunk.
pub(crate) fn encode_shapes(shapes: &[(u64, ShapeRecord)]) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(&(shapes.len() as u32).to_le_bytes());
    for (id, s) in shapes {
        b.extend_from_slice(&id.to_le_bytes());
        let (kind, radius, vertices): (u8, f64, &[[f64; 2]]) = match s {
            ShapeRecord::Disk { radius } => (0, *radius, &[]),
            ShapeRecord::Polygon { radius, vertices } => (1, *radius, vertices),
        };
        b.push(kind);
        b.extend_from_slice(&radius.to_le_bytes());
        b.extend_from_slice(&(vertices.len() as u16).to_le_bytes());
        vertices
            .iter()
            .flatten()
            .for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    }
    b
}

/// The shapes of a shapes chunk's raw body.
pub(crate) fn decode_shapes(buf: &[u8]) -> Result<Vec<(u64, ShapeRecord)>, String> {
    let mut r = Bytes::new(buf);
    let k = r.u32()? as usize;
    if k * 19 > buf.len() {
        return Err(format!("the chunk says {k} shapes in {} bytes", buf.len()));
    }
    let mut out = Vec::with_capacity(k);
    for _ in 0..k {
        let id = r.u64()?;
        let kind = r.u8()?;
        let radius = r.f64()?;
        let m = r.u16()? as usize;
        let vertices = r.f64s::<2>(m)?;
        out.push((
            id,
            match kind {
                0 => ShapeRecord::Disk { radius },
                1 => ShapeRecord::Polygon { radius, vertices },
                x => return Err(format!("unknown shape kind {x} for particle id {id}")),
            },
        ));
    }
    r.done()?;
    Ok(out)
}
