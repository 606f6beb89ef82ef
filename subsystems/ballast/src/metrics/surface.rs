//! The top surface of the medium: its envelope, the top middle level, the global porosity
//! under it, the highest point over an interval, and the shrinkage.
//!
//! The envelope is sampled at the centres of columns about half a median bounding radius wide:
//! in each column, the highest point of any particle outline on the column's centre line
//! (exact for polygons and disks). Heights are measured above a given bottom level; a column
//! that no particle reaches has the height 0 (the bottom).

use super::MeasureError;
use super::area::{clipped_area, world_polygon, world_polygon_into};
use crate::ballast::Ballast;
use crate::shape::{Shape, ShapeKind};
use mbs_core::Vec2;
use serde::{Deserialize, Serialize};

// highest point of a world polygon on the vertical line u (None if the line misses it)
fn polygon_top_at(w: &[Vec2], u: f64) -> Option<f64> {
    let n = w.len();
    let mut top: Option<f64> = None;
    for k in 0..n {
        let (a, b) = (w[k], w[(k + 1) % n]);
        if (a.x <= u && u <= b.x) || (b.x <= u && u <= a.x) {
            let y = if (b.x - a.x).abs() > 0.0 {
                a.y + (b.y - a.y) * (u - a.x) / (b.x - a.x)
            } else {
                a.y.max(b.y)
            };
            top = Some(top.map_or(y, |t: f64| t.max(y)));
        }
    }
    top
}

// highest point of a placed shape on the vertical line u (None if the line misses it)
pub(super) fn top_at(shape: &Shape, q: &[f64], i: usize, u: f64) -> Option<f64> {
    let c = Vec2::new(q[3 * i], q[3 * i + 1]);
    match shape.kind {
        ShapeKind::Disk => {
            let d = u - c.x;
            (d.abs() <= shape.radius).then(|| c.y + (shape.radius * shape.radius - d * d).sqrt())
        }
        ShapeKind::Polygon => polygon_top_at(&world_polygon(shape, q, i)?, u),
    }
}

// the columns' nominal width: half the median bounding radius (m); None without particles
pub(super) fn column_width(shapes: &[Shape]) -> Option<f64> {
    let n = shapes.len();
    if n == 0 {
        return None;
    }
    let mut radii: Vec<f64> = shapes.iter().map(|s| s.radius).collect();
    radii.sort_by(f64::total_cmp);
    Some(0.5 * radii[n / 2])
}

/// Columns over `[lo, hi]` (m) of about `width` (m): their number and exact width.
pub(super) fn columns(lo: f64, hi: f64, width: f64) -> (usize, f64) {
    let ncol = ((hi - lo) / width).ceil().max(1.0) as usize;
    (ncol, (hi - lo) / ncol as f64)
}

// the highest point of any particle on the centre line of each of `ncol` columns of width `dx`
// from `lo` (m), as a height above `bottom` (m), or 0 where none is higher.
//
// A maximum does not depend on the order it is taken in, so the particles go from the last
// to the first (a fill's later, higher grains first), and a particle whose bounding circle
// stays under every column it spans is skipped: the result is the same, bit for bit, with
// most grains of a deep bed never placed.
fn column_tops(b: &Ballast, q: &[f64], (lo, dx, ncol): (f64, f64, usize), bottom: f64) -> Vec<f64> {
    // a placed vertex lies within its bounding radius of the centre up to rounding
    const BOUND: f64 = 1.0 + 1e-9;
    let shapes = b.shapes();
    let mut env = vec![0.0f64; ncol];
    let mut outline = Vec::new();
    for i in (0..b.len()).rev() {
        let (cx, cy) = (q[3 * i], q[3 * i + 1]);
        let r = shapes[i].radius;
        let k0 = (((cx - r - lo) / dx).floor().max(0.0)) as usize;
        let k1 = ((((cx + r - lo) / dx).ceil()) as usize).min(ncol);
        if k0 >= k1 {
            continue;
        }
        let highest = cy + BOUND * r - bottom;
        if env[k0..k1].iter().all(|&e| e > highest) {
            continue;
        }
        let polygon = shapes[i].kind == ShapeKind::Polygon;
        if polygon {
            world_polygon_into(&shapes[i], q, i, &mut outline);
        }
        for (k, e) in env.iter_mut().enumerate().take(k1).skip(k0) {
            let u = lo + (k as f64 + 0.5) * dx;
            let top = if polygon {
                polygon_top_at(&outline, u)
            } else {
                top_at(&shapes[i], q, i, u)
            };
            if let Some(t) = top {
                *e = e.max(t - bottom);
            }
        }
    }
    env
}

/// Structure of the medium: top level and global porosity.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Structure {
    /// Top middle level `H` above the bottom (m).
    pub top_level: f64,
    /// Global porosity `(S - S1) / S`.
    pub porosity: f64,
    /// Area `S` under the top surface (m^2).
    pub occupied_area: f64,
    /// Area `S1` of the particles in it (m^2).
    pub particle_area: f64,
    /// Column centres `u` (m, world) and envelope heights above the bottom (m) of the top
    /// surface.
    pub surface: Vec<(f64, f64)>,
}

/// Top level and global porosity of the particles at `q`, inside the interior `[u_lo, u_hi]`
/// (m, world) of the box, above `w = 0` (the bottom of a box at rest).
pub fn structure(b: &Ballast, q: &[f64], u_lo: f64, u_hi: f64) -> Structure {
    structure_above(b, q, u_lo, u_hi, 0.0)
}

/// Top level and global porosity of the particles at `q`, inside `[u_lo, u_hi]` (m, world),
/// with heights and areas above the level `bottom` (m, world): the top middle level is the
/// mean envelope height over the columns the medium covers in `[u_lo, u_hi]`, `S` the area
/// between `bottom` and the envelope, `S1` the particles' area in those columns above
/// `bottom`. With `bottom = 0` it is [`structure`], bit for bit.
pub fn structure_above(b: &Ballast, q: &[f64], u_lo: f64, u_hi: f64, bottom: f64) -> Structure {
    structure_with_solids(b, q, (u_lo, u_hi), bottom, &[])
}

/// [`structure_above`] over `[u_lo, u_hi]` (m, world) above `bottom` (m, world) in a
/// container whose outlines (`solids`: convex or simple world polygons, m, counter-clockwise)
/// reach into the interior, such as a track bed's sloped shoulders: the area of the outlines
/// under the envelope, column by column, is no pore space and leaves `S`. Without solids it is
/// [`structure_above`], bit for bit.
pub fn structure_with_solids(
    b: &Ballast,
    q: &[f64],
    (u_lo, u_hi): (f64, f64),
    bottom: f64,
    solids: &[Vec<Vec2>],
) -> Structure {
    let n = b.len();
    let shapes = b.shapes();
    let Some(TopSurface {
        surface,
        lo,
        hi,
        dx,
    }) = top_surface(b, q, (u_lo, u_hi), bottom)
    else {
        return Structure::default();
    };
    let ncol = surface.len();
    let mut occupied: f64 = surface.iter().map(|s| s.1).sum::<f64>() * dx;
    if !solids.is_empty() {
        occupied = (occupied - solid_area_under(solids, &surface, dx, bottom)).max(0.0);
    }
    let top_level = surface.iter().map(|s| s.1).sum::<f64>() / ncol as f64;
    // particles inside the occupied region: clip to the columns' u-range and above the bottom
    let window = (Vec2::new(lo, bottom), Vec2::new(hi, f64::MAX / 4.0));
    let particle_area: f64 = (0..n)
        .map(|i| clipped_area(&shapes[i], q, i, window.0, window.1))
        .sum();
    Structure {
        top_level,
        porosity: if occupied > 0.0 {
            (occupied - particle_area) / occupied
        } else {
            0.0
        },
        occupied_area: occupied,
        particle_area,
        surface,
    }
}

/// The top surface of a medium: its columns' centres `u` (m, world) and envelope heights
/// above the bottom (m), over the span `[lo, hi]` (m, world) the medium covers, `dx` (m) wide
/// each.
#[derive(Clone, Debug, PartialEq)]
pub struct TopSurface {
    /// Column centres and heights (m).
    pub surface: Vec<(f64, f64)>,
    /// Left end of the columns (m, world).
    pub lo: f64,
    /// Right end of the columns (m, world).
    pub hi: f64,
    /// Column width (m).
    pub dx: f64,
}

/// The top surface of the particles at `q` inside `[u_lo, u_hi]` (m, world) above `bottom`
/// (m, world), as [`structure_with_solids`] measures it, without the areas; `None` for a
/// medium without particles there.
pub fn top_surface(
    b: &Ballast,
    q: &[f64],
    (u_lo, u_hi): (f64, f64),
    bottom: f64,
) -> Option<TopSurface> {
    let shapes = b.shapes();
    let width = column_width(shapes)?;
    // the columns the medium covers inside the box
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..b.len() {
        lo = lo.min(q[3 * i] - shapes[i].radius);
        hi = hi.max(q[3 * i] + shapes[i].radius);
    }
    let (lo, hi) = (lo.max(u_lo), hi.min(u_hi));
    if hi <= lo {
        return None;
    }
    let (ncol, dx) = columns(lo, hi, width);
    let env = column_tops(b, q, (lo, dx, ncol), bottom);
    let surface = env
        .iter()
        .enumerate()
        .map(|(k, &e)| (lo + (k as f64 + 0.5) * dx, e.max(0.0)))
        .collect();
    Some(TopSurface {
        surface,
        lo,
        hi,
        dx,
    })
}

// the area of the solids inside the columns of width `dx` centred at the surface's `u`, between
// `bottom` and the envelope
fn solid_area_under(solids: &[Vec<Vec2>], surface: &[(f64, f64)], dx: f64, bottom: f64) -> f64 {
    let mut area = 0.0;
    for solid in solids {
        if solid.len() < 3 {
            continue;
        }
        let (lo, hi) = mbs_core::geometry::bounds(solid);
        for &(u, h) in surface {
            let (a, c) = (u - 0.5 * dx, u + 0.5 * dx);
            if h <= 0.0 || c <= lo.x || a >= hi.x || bottom + h <= lo.y || bottom >= hi.y {
                continue;
            }
            let rect = [
                Vec2::new(a, bottom),
                Vec2::new(c, bottom),
                Vec2::new(c, bottom + h),
                Vec2::new(a, bottom + h),
            ];
            let clipped = crate::narrow::oracle::clip_convex(solid, &rect);
            if clipped.len() >= 3 {
                area += mbs_core::geometry::signed_area(&clipped).abs();
            }
        }
    }
    area
}

/// The top level over the interval `[u0, u1]` (m, world): the mean height of the envelope
/// above `bottom` (m, world) over columns of about half a median bounding radius that span the
/// interval, a column no particle reaches counting as 0 (m).
///
/// This is the manual's top middle level taken in the middle of the box, where the slopes at
/// the walls do not weigh; over the span that [`structure_above`] covers it gives that
/// structure's `top_level`, bit for bit. A medium without particles has the level 0.
///
/// # Errors
/// [`MeasureError::Interval`] unless `u0 < u1` and both and `bottom` are finite.
pub fn top_level_between(
    b: &Ballast,
    q: &[f64],
    u0: f64,
    u1: f64,
    bottom: f64,
) -> Result<f64, MeasureError> {
    if !(u0.is_finite() && u1.is_finite() && u0 < u1 && bottom.is_finite()) {
        return Err(MeasureError::Interval { u0, u1 });
    }
    let Some(width) = column_width(b.shapes()) else {
        return Ok(0.0);
    };
    let (ncol, dx) = columns(u0, u1, width);
    let env = column_tops(b, q, (u0, dx, ncol), bottom);
    Ok(env.iter().map(|e| e.max(0.0)).sum::<f64>() / ncol as f64)
}

/// The highest point (m, world `w`) of any particle outline over the interval `[u0, u1]` (m,
/// world `u`): the largest `w` of a particle point whose `u` lies in the interval, exact for
/// polygons (a vertex inside the interval or an edge's crossing of one of its ends) and disks.
/// `None` when no particle reaches the interval, or when `u0 <= u1` does not hold. This is
/// where a sleeper placed over the interval first meets the medium.
pub fn surface_under(b: &Ballast, q: &[f64], u0: f64, u1: f64) -> Option<f64> {
    if !(u0 <= u1) {
        return None;
    }
    let shapes = b.shapes();
    let mut best: Option<f64> = None;
    let mut keep = |y: f64| best = Some(best.map_or(y, |b: f64| b.max(y)));
    for (i, shape) in shapes.iter().enumerate() {
        let c = Vec2::new(q[3 * i], q[3 * i + 1]);
        let r = shape.radius;
        if c.x + r < u0 || c.x - r > u1 {
            continue;
        }
        match shape.kind {
            ShapeKind::Disk => {
                let d = c.x.clamp(u0, u1) - c.x;
                if d.abs() <= r {
                    keep(c.y + (r * r - d * d).max(0.0).sqrt());
                }
            }
            ShapeKind::Polygon => {
                let Some(w) = world_polygon(shape, q, i) else {
                    continue;
                };
                for p in w.iter().filter(|p| u0 <= p.x && p.x <= u1) {
                    keep(p.y);
                }
                for u in [u0, u1] {
                    if let Some(y) = polygon_top_at(&w, u) {
                        keep(y);
                    }
                }
            }
        }
    }
    best
}

/// The shrinkage `xi = (H0 - H) / H0` of a medium whose top middle level fell from `h0` to
/// `h` (m, both above the box's current bottom; docs/physics.md §7): positive when the medium
/// settled, 0.05 for a level 5 % lower. `H` is the top middle level of [`Structure::top_level`]
/// or, in the middle of the box, of [`top_level_between`]. `NaN` unless `h0 > 0`.
pub fn shrinkage(h0: f64, h: f64) -> f64 {
    if h0 > 0.0 { (h0 - h) / h0 } else { f64::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::{Grain, PileScene};
    use mbs_core::Rng;

    // every particle on every column it spans, in index order: the definition of the envelope
    fn column_tops_of_every_particle(
        b: &Ballast,
        q: &[f64],
        (lo, dx, ncol): (f64, f64, usize),
        bottom: f64,
    ) -> Vec<f64> {
        let mut env = vec![0.0f64; ncol];
        for (i, shape) in b.shapes().iter().enumerate() {
            for (k, e) in env.iter_mut().enumerate() {
                if let Some(t) = top_at(shape, q, i, lo + (k as f64 + 0.5) * dx) {
                    *e = e.max(t - bottom);
                }
            }
        }
        env
    }

    #[test]
    fn skipping_the_grains_under_the_envelope_gives_the_envelope_of_every_grain_bit_for_bit() {
        for grain in [Grain::Pentagon, Grain::Disk] {
            let scene = PileScene {
                grain,
                n: 600,
                per_row: 20,
                aligned: false,
            };
            let mut b = Ballast::new(scene.params()).unwrap();
            b.place_particles(scene.grains());
            // a heap of grains at random heights and angles, some under the bottom level
            let mut rng = Rng::new(7);
            let q: Vec<f64> = (0..b.len())
                .flat_map(|_| {
                    [
                        rng.range(-0.2, 0.2),
                        rng.range(-0.05, 0.3),
                        rng.range(0.0, 6.3),
                    ]
                })
                .collect();
            let cols = (-0.21, 0.003, 140);
            let fast = column_tops(&b, &q, cols, 0.01);
            assert_eq!(fast, column_tops_of_every_particle(&b, &q, cols, 0.01));
            assert!(fast.iter().filter(|&&e| e > 0.0).count() > 100);
        }
    }
}
