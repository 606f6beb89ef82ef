//! Pictures of the medium: its particles, coloured by their force factor or by their geometry
//! fraction, with the outlines of the main-system bodies (box walls and bottom, sleepers,
//! tools) around them; and sheets of sample particles drawn from geometry statistics.

use crate::ballast::Ballast;
use crate::bst::GeometryStats;
use crate::generate::{GeneratedParticle, ParticleGenerator};
use crate::shape::{Shape, ShapeKind};
use mbs_core::{Contactable, Handle, Pose2, Rng, Simulation, Vec2};
use mbs_io::picture::{fraction_color, ramp};
use mbs_io::{Canvas, IoError, Rgb};

// the outline colour of particles
const EDGE: Rgb = [40, 40, 40];

/// Draws a particle of `shape` at `pose` in `color`.
pub fn draw_particle(canvas: &mut Canvas, shape: &Shape, pose: Pose2, color: Rgb) {
    match shape.kind {
        ShapeKind::Disk => canvas.disk(pose, shape.radius, color, EDGE),
        ShapeKind::Polygon => {
            let w: Vec<Vec2> = shape
                .vertices()
                .iter()
                .map(|p| pose.transform_point(*p))
                .collect();
            canvas.polygon(&w, color, EDGE);
        }
    }
}

/// A PNG of the medium `width` pixels wide: the window is the medium's extent with the box
/// (or the container's interior and outlines) around it, the particles are coloured by their force factor (the sum of their contact
/// force magnitudes, over its largest value), and main-system bodies are grey.
pub fn medium_picture(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    width: u32,
) -> Result<Vec<u8>, IoError> {
    let b = sim.get(ballast);
    let ff = b.force_factor();
    let fmax = ff.iter().copied().fold(0.0, f64::max).max(1e-300);
    picture_coloured(sim, ballast, width, |i| ramp(ff[i] / fmax))
}

/// A PNG of the medium `width` pixels wide, framed as [`medium_picture`] frames it, each
/// particle in the colour of its geometry fraction ([`fraction_color`]: fraction 0 blue,
/// fraction 1 orange, fraction 2 green, ...), to show how the fractions sorted.
pub fn fraction_picture(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    width: u32,
) -> Result<Vec<u8>, IoError> {
    let b = sim.get(ballast);
    picture_coloured(sim, ballast, width, |i| {
        fraction_color(usize::from(b.info()[i].fraction))
    })
}

// the medium's picture with particle i in `colour(i)`
fn picture_coloured(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    width: u32,
    colour: impl Fn(usize) -> Rgb,
) -> Result<Vec<u8>, IoError> {
    medium_canvas(sim, ballast, width, colour).and_then(|c| c.png())
}

/// A canvas framed as [`medium_picture`] frames it, with the main-system bodies in grey and
/// particle `i` in `colour(i)`, for more to be drawn over it.
pub fn medium_canvas(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    width: u32,
    colour: impl Fn(usize) -> Rgb,
) -> Result<Canvas, IoError> {
    let (b, x) = sim.with_coords(ballast);
    let q = x.q;
    let p = b.params();
    // the box with its walls, or the container's interior with its outlines
    let (lo_u, hi_u, floor, height) = match &p.box_ {
        Some(bx) => (
            bx.shift - 0.5 * bx.width - bx.wall_thickness,
            bx.shift + 0.5 * bx.width + bx.wall_thickness,
            -bx.wall_thickness,
            bx.height,
        ),
        None => {
            let i = p.interior();
            let (mut l, mut r, mut f) = (i.u_lo, i.u_hi, i.bottom);
            for w in crate::metrics::container_outlines(sim, ballast) {
                let (a, c) = mbs_core::geometry::bounds(&w);
                (l, r, f) = (l.min(a.x), r.max(c.x), f.min(a.y));
            }
            (l, r, f, i.top)
        }
    };
    // the window: the medium's extent, the box around it
    let mut lo = Vec2::new(f64::INFINITY, floor);
    let mut hi = Vec2::new(f64::NEG_INFINITY, 0.0);
    for i in 0..b.len() {
        let r = b.shapes()[i].radius;
        lo.x = lo.x.min(q[3 * i] - r);
        hi.x = hi.x.max(q[3 * i] + r);
        hi.y = hi.y.max(q[3 * i + 1] + r);
    }
    if !lo.x.is_finite() {
        lo.x = lo_u;
        hi.x = hi_u;
        hi.y = height;
    }
    // a container is drawn whole
    if p.box_.is_none() {
        lo.x = lo.x.min(lo_u);
        hi.x = hi.x.max(hi_u);
    }
    let pad = 0.05 * (hi.x - lo.x).max(hi.y - lo.y);
    lo.x = (lo.x - pad).max(lo_u - pad);
    hi.x = (hi.x + pad).min(hi_u + pad);
    hi.y = hi.y.max(height.min(hi.y * 1.5)) + pad;
    lo.y -= pad;
    let mut canvas = Canvas::new(lo, hi, width).ok_or_else(|| IoError::Picture {
        message: format!("a picture {width} pixels wide of an empty window"),
    })?;
    for cb in sim.main().contact_bodies() {
        let w: Vec<_> = cb
            .outline
            .vertices()
            .iter()
            .map(|v| cb.frame.transform_point(*v))
            .collect();
        canvas.polygon(&w, [110, 110, 110], [60, 60, 60]);
    }
    for i in 0..b.len() {
        let pose = Pose2::new(Vec2::new(q[3 * i], q[3 * i + 1]), q[3 * i + 2]);
        draw_particle(&mut canvas, &b.shapes()[i], pose, colour(i));
    }
    Ok(canvas)
}

/// A PNG sheet of sample particles: up to 8 of every fraction and size cell with a non-zero
/// rate, one row each, to scale, coloured by fraction; drawn with their own generator seeded
/// from `seed`, so the sheet does not change the medium's particles.
pub fn sample_sheet(
    stats: &GeometryStats,
    generator: &ParticleGenerator,
    seed: u64,
) -> Result<Vec<u8>, IoError> {
    let mut rows: Vec<Vec<GeneratedParticle>> = Vec::new();
    let mut rng = Rng::new(seed ^ 0x5a4d_504c);
    for (fi, f) in stats.fractions.iter().enumerate() {
        for (i, row) in f.rates.iter().enumerate() {
            for (j, &rate) in row.iter().enumerate() {
                if rate > 0.0 {
                    let samples: Vec<_> = (0..8)
                        .filter_map(|_| generator.generate_in(fi, (i, j), &mut rng))
                        .collect();
                    rows.push(samples);
                }
            }
        }
    }
    let cell = rows
        .iter()
        .flatten()
        .map(|p| 2.2 * p.shape.radius)
        .fold(0.0, f64::max);
    let lo = Vec2::new(0.0, -(rows.len() as f64) * cell);
    let hi = Vec2::new(8.0 * cell, 0.0);
    let mut canvas = Canvas::new(lo, hi, 960).ok_or_else(|| IoError::Picture {
        message: "the geometry statistics give no particle to draw".into(),
    })?;
    for (r, samples) in rows.iter().enumerate() {
        for (c, p) in samples.iter().enumerate() {
            let centre = Vec2::new((c as f64 + 0.5) * cell, -(r as f64 + 0.5) * cell);
            draw_particle(
                &mut canvas,
                &p.shape,
                Pose2::new(centre, 0.0),
                fraction_color(p.fraction),
            );
        }
    }
    canvas.png()
}
