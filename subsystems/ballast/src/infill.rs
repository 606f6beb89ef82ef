//! The initial placement of the particles ("infill", docs/physics.md §2.2).
//!
//! Particles are laid left to right, row after row, inside the infill width, each on top of
//! what is already there: a skyline (an exact piecewise-constant height profile) keeps the top
//! of the bounding boxes placed so far, each widened by the gap to its right-hand neighbour. A
//! particle's bounding box goes at the highest skyline point under it, plus the gap when it
//! rests on another particle, so bounding boxes never overlap and the first row follows the
//! lower boundary: flat for a rectangle, `bottom + amplitude (1 + sin(2 pi u / wavelength)) / 2`
//! for the sinusoidal form (followed by a fine staircase that never dips below it).

use crate::ballast::NewParticle;
use crate::config::{BallastParams, InfillMethod};
use crate::error::BallastError;
use crate::generate::GeneratedParticle;
use crate::narrow;
use mbs_core::{Pose2, Vec2};

/// A skyline: the top of what has been placed, as a piecewise-constant height over `u`,
/// segments `(u_start, height)` sorted by `u_start` over `[left, right)`.
struct Skyline {
    starts: Vec<f64>,
    heights: Vec<f64>,
    right: f64,
}

impl Skyline {
    // the highest point over the open interval (a, b)
    fn max_over(&self, a: f64, b: f64) -> f64 {
        let mut m = f64::NEG_INFINITY;
        // the first segment that ends after a
        let first = self.starts.partition_point(|&s| s <= a).saturating_sub(1);
        for k in first..self.starts.len() {
            if self.starts[k] >= b {
                break;
            }
            let end = self.starts.get(k + 1).copied().unwrap_or(self.right);
            if end > a {
                m = m.max(self.heights[k]);
            }
        }
        m
    }

    // sets the height over [a, b) (a and b inside the skyline's range)
    fn set(&mut self, a: f64, b: f64, h: f64) {
        let height_at = |sk: &Skyline, u: f64| {
            let k = sk.starts.partition_point(|&s| s <= u).saturating_sub(1);
            sk.heights[k]
        };
        let after = height_at(self, b);
        // drop the breakpoints inside [a, b], then insert a and b
        let lo = self.starts.partition_point(|&s| s < a);
        let hi = self.starts.partition_point(|&s| s <= b);
        self.starts.drain(lo..hi);
        self.heights.drain(lo..hi);
        self.starts.insert(lo, a);
        self.heights.insert(lo, h);
        if b < self.right {
            self.starts.insert(lo + 1, b);
            self.heights.insert(lo + 1, after);
        }
    }

    // raises the height over [a, b) to at least h, keeping what is higher
    fn raise(&mut self, a: f64, b: f64, h: f64) {
        let first = self.starts.partition_point(|&s| s <= a).saturating_sub(1);
        let mut pieces = Vec::new();
        for k in first..self.starts.len() {
            if self.starts[k] >= b {
                break;
            }
            let start = self.starts[k].max(a);
            let end = self.starts.get(k + 1).copied().unwrap_or(self.right).min(b);
            if end > start {
                pieces.push((start, end, self.heights[k].max(h)));
            }
        }
        for (start, end, h) in pieces {
            self.set(start, end, h);
        }
    }
}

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
    // the box's infill is centred at u = 0 above w = 0, a container's on its interior
    let origin = params.infill_origin();
    let left = origin.x - 0.5 * inf.width;
    let right = origin.x + 0.5 * inf.width;
    let floor = origin.y + inf.bottom;
    if particles.is_empty() {
        return Ok(Vec::new());
    }
    let boundary = |u: f64| match inf.method {
        InfillMethod::Rectangle => floor,
        InfillMethod::Sinusoidal => {
            let l = inf.wavelength.unwrap_or(1.0);
            floor + inf.amplitude * 0.5 * (1.0 + (2.0 * std::f64::consts::PI * u / l).sin())
        }
    };
    // the lower boundary as a staircase that never lies below the curve: each of a few
    // thousand pieces takes the highest point of the curve over it
    let pieces = match inf.method {
        InfillMethod::Rectangle => 1,
        InfillMethod::Sinusoidal => 4096,
    };
    let du = inf.width / pieces as f64;
    let mut sky = Skyline {
        starts: (0..pieces).map(|k| left + k as f64 * du).collect(),
        heights: (0..pieces)
            .map(|k| {
                let (a, b) = (left + k as f64 * du, left + (k + 1) as f64 * du);
                (0..=8)
                    .map(|j| boundary(a + (b - a) * j as f64 / 8.0))
                    .fold(f64::NEG_INFINITY, f64::max)
                    + inf.amplitude
                        * (std::f64::consts::PI * du / inf.wavelength.unwrap_or(1.0)).powi(2)
            })
            .collect(),
        right,
    };
    let top = origin.y + params.infill_top();
    let feed = params.feeding.as_ref();
    let drop = params.drop_level();
    let requested = particles.len();
    let too_small = |fitted: usize| BallastError::InfillTooSmall {
        requested,
        fitted,
        width: inf.width,
        bottom: inf.bottom,
        top: params.infill_top(),
    };
    let mut out = Vec::with_capacity(requested);
    let mut cursor = left;
    for p in particles {
        let (lo, hi) = bbox(&p.shape);
        let w = hi.x - lo.x;
        if w > inf.width {
            return Err(too_small(out.len()));
        }
        if cursor + w > right {
            cursor = left;
        }
        // on the boundary itself, or a gap above what lies under it
        let under = sky.max_over(cursor, cursor + w);
        let base = if out.is_empty() || under <= boundary(cursor).min(boundary(cursor + w)) {
            under
        } else {
            under + inf.gap
        };
        let height = hi.y - lo.y;
        if base + height > top {
            return Err(too_small(out.len()));
        }
        // the gap to the next particle of the row is part of this one's footprint; the box
        // clears everything under it, but the gap may reach over a taller neighbour of the
        // row below, whose top must stay in the skyline
        let end = (cursor + w + inf.gap).min(right);
        sky.set(cursor, cursor + w, base + height);
        if end > cursor + w {
            sky.raise(cursor + w, end, base + height);
        }
        let centre = Vec2::new(cursor - lo.x, base - lo.y + inf.vertical_translation);
        let falling = drop.is_some_and(|d| centre.y > d);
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
        cursor = end;
    }
    Ok(out)
}

/// The axis-aligned bounding box of a shape in its own frame (m).
pub fn bbox(shape: &crate::Shape) -> (Vec2, Vec2) {
    if shape.vertices().is_empty() {
        let r = Vec2::new(shape.radius, shape.radius);
        (shape.centroid - r, shape.centroid + r)
    } else {
        mbs_core::geometry::bounds(shape.vertices())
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
    for &(a, b) in sap.pairs() {
        let (pa, pb) = (&particles[a as usize], &particles[b as usize]);
        if shapes_overlap(&pa.shape, &pa.pose, &pb.shape, &pb.pose) {
            return Err(BallastError::Overlap {
                a: a as usize,
                b: b as usize,
            });
        }
    }
    Ok(())
}

/// True when the shape `sa` at pose `pa` and the shape `sb` at pose `pb` overlap: a vertex
/// (or disk) strictly inside the other, or two polygon edges crossing; shapes that only
/// touch do not overlap.
pub fn shapes_overlap(sa: &crate::Shape, pa: &Pose2, sb: &crate::Shape, pb: &Pose2) -> bool {
    // found with unbounded sensitivity depths; touching gives no contact
    let mut pts = Vec::new();
    narrow::collide(sa, pa, sb, pb, f64::MAX, f64::MAX, &mut pts);
    // two polygons can also cross with no vertex inside the other (a '+')
    !pts.is_empty()
        || (!sa.vertices().is_empty()
            && !sb.vertices().is_empty()
            && edges_cross(
                &narrow::oracle::placed_vertices(sa, pa),
                &narrow::oracle::placed_vertices(sb, pb),
            ))
}

// true when an edge of `a` and an edge of `b` cross properly (each straddles the other's line)
fn edges_cross(a: &[Vec2], b: &[Vec2]) -> bool {
    use mbs_core::math::cross;
    let (na, nb) = (a.len(), b.len());
    (0..na).any(|i| {
        let (p, q) = (a[i], a[(i + 1) % na]);
        (0..nb).any(|j| {
            let (r, s) = (b[j], b[(j + 1) % nb]);
            let d1 = cross(q - p, r - p);
            let d2 = cross(q - p, s - p);
            let d3 = cross(s - r, p - r);
            let d4 = cross(s - r, q - r);
            d1 * d2 < 0.0 && d3 * d4 < 0.0
        })
    })
}
