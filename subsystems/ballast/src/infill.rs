//! The initial placement of the particles ("infill", PHYSICS.md §2.2).
//!
//! Particles are laid left to right, row after row, inside the infill width, each on top of
//! what is already there: a skyline (height profile) over narrow columns keeps, for every
//! column, the top of the highest bounding box placed over it. A particle's bounding box goes
//! at the highest skyline point under it plus the gap, so bounding boxes never overlap and
//! the rows follow the lower boundary, flat for a rectangle or
//! `bottom + amplitude (1 + sin(2 pi u / wavelength)) / 2` for the sinusoidal form.

use crate::ballast::NewParticle;
use crate::config::{BallastParams, InfillMethod};
use crate::error::BallastError;
use crate::generate::GeneratedParticle;
use crate::narrow;
use mbs_core::{Pose2, Vec2};

/// Places generated particles (already oriented) according to the infill parameters.
///
/// Particles whose centre is above the feeding drop height start with the feed speed downwards.
/// Fails with [`BallastError::InfillTooSmall`] (saying how many fit) when the infill top is
/// reached before all are placed.
pub fn place(
    params: &BallastParams,
    particles: Vec<GeneratedParticle>,
) -> Result<Vec<NewParticle>, BallastError> {
    let inf = &params.infill;
    let left = -0.5 * inf.width;
    let right = 0.5 * inf.width;
    let min_width = particles
        .iter()
        .map(|p| bbox(&p.shape).1.x - bbox(&p.shape).0.x)
        .fold(f64::INFINITY, f64::min);
    if particles.is_empty() {
        return Ok(Vec::new());
    }
    // columns a quarter of the narrowest particle wide, at most a million
    let dx = (0.25 * min_width).max(inf.width / 1.0e6);
    let ncol = (inf.width / dx).ceil() as usize + 1;
    let boundary = |u: f64| match inf.method {
        InfillMethod::Rectangle => inf.bottom,
        InfillMethod::Sinusoidal => {
            let l = inf.wavelength.unwrap_or(1.0);
            inf.bottom + inf.amplitude * 0.5 * (1.0 + (2.0 * std::f64::consts::PI * u / l).sin())
        }
    };
    // the skyline starts one gap below the boundary so the first row sits on it
    let mut sky: Vec<f64> = (0..ncol)
        .map(|k| boundary(left + (k as f64 + 0.5) * dx) - inf.gap)
        .collect();
    let top = inf.top.unwrap_or(f64::INFINITY);
    let feed = params.feeding.as_ref();
    let requested = particles.len();
    let mut out = Vec::with_capacity(requested);
    let mut cursor = left;
    for p in particles {
        let (lo, hi) = bbox(&p.shape);
        let w = hi.x - lo.x;
        if w > inf.width {
            return Err(BallastError::InfillTooSmall {
                requested,
                fitted: out.len(),
                width: inf.width,
                bottom: inf.bottom,
                top,
            });
        }
        if cursor + w > right {
            cursor = left;
        }
        let c0 = ((cursor - left) / dx).floor() as usize;
        let c1 = (((cursor + w - left) / dx).ceil() as usize).min(ncol);
        let base = sky[c0..c1.max(c0 + 1)]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            + inf.gap;
        let height = hi.y - lo.y;
        if base + height > top {
            return Err(BallastError::InfillTooSmall {
                requested,
                fitted: out.len(),
                width: inf.width,
                bottom: inf.bottom,
                top,
            });
        }
        for s in &mut sky[c0..c1.max(c0 + 1)] {
            *s = base + height;
        }
        let centre = Vec2::new(cursor - lo.x, base - lo.y + inf.vertical_translation);
        let falling = feed.is_some_and(|f| centre.y > f.drop_height);
        let speed = if falling {
            feed.map_or(0.0, |f| f.feed_speed)
        } else {
            0.0
        };
        out.push(NewParticle {
            density: p.density,
            fraction: p.fraction as u16,
            pose: Pose2::new(centre, 0.0),
            vel: Vec2::new(0.0, -speed),
            omega: 0.0,
            shape: p.shape,
        });
        cursor += w + inf.gap;
    }
    Ok(out)
}

/// The axis-aligned bounding box of a shape in its own frame (m).
pub fn bbox(shape: &crate::Shape) -> (Vec2, Vec2) {
    if shape.vertices.is_empty() {
        let r = Vec2::new(shape.radius, shape.radius);
        (shape.centroid - r, shape.centroid + r)
    } else {
        mbs_core::geometry::bounds(&shape.vertices)
    }
}

/// Checks that no two placed particles overlap (exact polygon intersection, exact disk
/// distances), naming the first overlapping pair.
pub fn check_no_overlap(particles: &[NewParticle]) -> Result<(), BallastError> {
    use crate::broad_phase::{Aabb, SweepAndPrune};
    let boxes: Vec<Aabb> = particles
        .iter()
        .map(|p| {
            let r = Vec2::new(p.shape.radius, p.shape.radius);
            Aabb {
                min: p.pose.pos - r,
                max: p.pose.pos + r,
            }
        })
        .collect();
    let mut sap = SweepAndPrune::new();
    sap.rebuild(&boxes);
    let mut pts = Vec::new();
    for &(a, b) in sap.pairs() {
        let (pa, pb) = (&particles[a as usize], &particles[b as usize]);
        let overlap = match (pa.shape.vertices.is_empty(), pb.shape.vertices.is_empty()) {
            (false, false) => {
                let wa = narrow::oracle::placed_vertices(&pa.shape, &pa.pose);
                let wb = narrow::oracle::placed_vertices(&pb.shape, &pb.pose);
                // touching counts as a contact with zero depth, not an overlap
                narrow::oracle::polygons_overlap(&wa, &wb) && {
                    pts.clear();
                    narrow::collide(
                        &pa.shape,
                        &pa.pose,
                        &pb.shape,
                        &pb.pose,
                        f64::MAX,
                        f64::MAX,
                        &mut pts,
                    );
                    !pts.is_empty()
                }
            }
            _ => {
                pts.clear();
                narrow::collide(
                    &pa.shape,
                    &pa.pose,
                    &pb.shape,
                    &pb.pose,
                    f64::MAX,
                    f64::MAX,
                    &mut pts,
                );
                !pts.is_empty()
            }
        };
        if overlap {
            return Err(BallastError::Overlap {
                a: a as usize,
                b: b as usize,
            });
        }
    }
    Ok(())
}
