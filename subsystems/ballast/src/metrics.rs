//! Results of a medium (docs/physics.md §7): kinematics, statistics and structure.
//!
//! * The **top surface** is the upper envelope of the particles, sampled at the centres of
//!   columns half a median particle radius wide: in each column, the highest point of any
//!   particle outline on the column's centre line (exact for polygons and disks).
//! * The **top middle level** `H` is the mean of the envelope over the columns the medium
//!   covers inside the box.
//! * **Global porosity** `zeta = (S - S1) / S`: `S` is the area between the bottom (`w = 0`) and
//!   the envelope over those columns (midpoint rule), `S1` the area of the particles in it.
//! * **Local porosity** in a rectangle: particle outlines are clipped to the rectangle exactly
//!   (Sutherland–Hodgman against a convex window; disks by the exact circle–rectangle area).

use crate::ballast::Ballast;
use crate::shape::{Shape, ShapeKind};
use mbs_core::{Pose2, Vec2};
use serde::{Deserialize, Serialize};

/// Kinematic summary of the particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    /// Kinetic energy (J, per thickness).
    pub kinetic_energy: f64,
    /// Largest centre-of-mass speed (m/s).
    pub max_speed: f64,
    /// Mean centre-of-mass speed (m/s).
    pub mean_speed: f64,
}

/// Speeds and kinetic energy from the subsystem's velocities (3 per particle).
pub fn kinematics(b: &Ballast, v: &[f64]) -> Kinematics {
    let n = b.len();
    let mut k = Kinematics::default();
    let (m, shapes) = (b.masses(), b.shapes());
    for i in 0..n {
        let (vx, vy, w) = (v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        let speed = (vx * vx + vy * vy).sqrt();
        let inertia = m[i] * shapes[i].polar_moment / shapes[i].area;
        k.kinetic_energy += 0.5 * (m[i] * speed * speed + inertia * w * w);
        k.max_speed = k.max_speed.max(speed);
        k.mean_speed += speed;
    }
    if n > 0 {
        k.mean_speed /= n as f64;
    }
    k
}

/// The world outline of particle `i` at coordinates `q` (disks: `None`).
pub fn world_polygon(shape: &Shape, q: &[f64], i: usize) -> Option<Vec<Vec2>> {
    if shape.kind == ShapeKind::Disk {
        return None;
    }
    let pose = Pose2::new(Vec2::new(q[3 * i], q[3 * i + 1]), q[3 * i + 2]);
    Some(
        shape
            .vertices()
            .iter()
            .map(|p| pose.transform_point(*p))
            .collect(),
    )
}

// highest point of a placed shape on the vertical line u (None if the line misses it)
fn top_at(shape: &Shape, q: &[f64], i: usize, u: f64) -> Option<f64> {
    let c = Vec2::new(q[3 * i], q[3 * i + 1]);
    match shape.kind {
        ShapeKind::Disk => {
            let d = u - c.x;
            (d.abs() <= shape.radius).then(|| c.y + (shape.radius * shape.radius - d * d).sqrt())
        }
        ShapeKind::Polygon => {
            let w = world_polygon(shape, q, i)?;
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
    }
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
    /// Column centres `u` (m) and envelope heights (m) of the top surface.
    pub surface: Vec<(f64, f64)>,
}

/// Top level and global porosity of the particles at `q`, inside the interior `[u_lo, u_hi]`
/// of the box.
pub fn structure(b: &Ballast, q: &[f64], u_lo: f64, u_hi: f64) -> Structure {
    let n = b.len();
    if n == 0 {
        return Structure::default();
    }
    let shapes = b.shapes();
    let mut radii: Vec<f64> = shapes.iter().map(|s| s.radius).collect();
    radii.sort_by(f64::total_cmp);
    let dx = 0.5 * radii[n / 2];
    // the columns the medium covers inside the box
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        lo = lo.min(q[3 * i] - shapes[i].radius);
        hi = hi.max(q[3 * i] + shapes[i].radius);
    }
    let (lo, hi) = (lo.max(u_lo), hi.min(u_hi));
    if hi <= lo {
        return Structure::default();
    }
    let ncol = ((hi - lo) / dx).ceil().max(1.0) as usize;
    let dx = (hi - lo) / ncol as f64;
    let mut env = vec![0.0f64; ncol];
    for i in 0..n {
        let c = q[3 * i];
        let r = shapes[i].radius;
        let k0 = (((c - r - lo) / dx).floor().max(0.0)) as usize;
        let k1 = ((((c + r - lo) / dx).ceil()) as usize).min(ncol);
        for (k, e) in env.iter_mut().enumerate().take(k1).skip(k0) {
            let u = lo + (k as f64 + 0.5) * dx;
            if let Some(t) = top_at(&shapes[i], q, i, u) {
                *e = e.max(t);
            }
        }
    }
    let surface: Vec<(f64, f64)> = env
        .iter()
        .enumerate()
        .map(|(k, &e)| (lo + (k as f64 + 0.5) * dx, e.max(0.0)))
        .collect();
    let occupied: f64 = surface.iter().map(|s| s.1).sum::<f64>() * dx;
    let top_level = surface.iter().map(|s| s.1).sum::<f64>() / ncol as f64;
    // particles inside the occupied region: clip to the columns' u-range and to w >= 0
    let window = (Vec2::new(lo, 0.0), Vec2::new(hi, f64::MAX / 4.0));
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

/// Local porosity in the rectangle `[lo, hi]` (m): `1 - particle area inside / rectangle area`.
pub fn local_porosity(b: &Ballast, q: &[f64], lo: Vec2, hi: Vec2) -> f64 {
    let area = (hi.x - lo.x) * (hi.y - lo.y);
    let inside: f64 = (0..b.len())
        .map(|i| clipped_area(&b.shapes()[i], q, i, lo, hi))
        .sum();
    1.0 - inside / area
}

/// Area of particle `i` inside the rectangle `[lo, hi]` (m^2).
pub fn clipped_area(shape: &Shape, q: &[f64], i: usize, lo: Vec2, hi: Vec2) -> f64 {
    let c = Vec2::new(q[3 * i], q[3 * i + 1]);
    let r = shape.radius;
    if c.x + r <= lo.x || c.x - r >= hi.x || c.y + r <= lo.y || c.y - r >= hi.y {
        return 0.0;
    }
    if c.x - r >= lo.x && c.x + r <= hi.x && c.y - r >= lo.y && c.y + r <= hi.y {
        return shape.area;
    }
    match shape.kind {
        ShapeKind::Disk => disk_rectangle_area(c, r, lo, hi),
        ShapeKind::Polygon => {
            let poly = world_polygon(shape, q, i).unwrap_or_default();
            let rect = [lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)];
            let clipped = crate::narrow::oracle::clip_convex(&poly, &rect);
            if clipped.len() < 3 {
                0.0
            } else {
                mbs_core::geometry::signed_area(&clipped).abs()
            }
        }
    }
}

// exact area of a disk inside a rectangle, by inclusion-exclusion of the "quadrant" areas
// A(x, y) = |{(u, w) in disk : u <= x, w <= y}| (centre at the origin), each integrated in
// closed form with the primitive P(w) = (w sqrt(r^2 - w^2) + r^2 asin(w / r)) / 2 of the
// half-chord sqrt(r^2 - w^2)
fn disk_rectangle_area(c: Vec2, r: f64, lo: Vec2, hi: Vec2) -> f64 {
    let p = |w: f64| {
        let w = w.clamp(-r, r);
        0.5 * (w * (r * r - w * w).max(0.0).sqrt() + r * r * (w / r).clamp(-1.0, 1.0).asin())
    };
    let quadrant = |x: f64, y: f64| -> f64 {
        let x = x.clamp(-r, r);
        let y = y.clamp(-r, r);
        let ws = (r * r - x * x).max(0.0).sqrt();
        // the chord length is 2 h(w) where |w| >= ws (or 0 if x < 0), and x + h(w) inside
        let clip = |a: f64, b: f64| (a.max(-r), b.min(y));
        let mut area = 0.0;
        for (a, b) in [(-r, -ws), (ws, r)] {
            let (a, b) = clip(a, b);
            if b > a && x >= 0.0 {
                area += 2.0 * (p(b) - p(a));
            }
        }
        let (a, b) = clip(-ws, ws);
        if b > a {
            area += x * (b - a) + (p(b) - p(a));
        }
        area
    };
    let (x0, x1, y0, y1) = (lo.x - c.x, hi.x - c.x, lo.y - c.y, hi.y - c.y);
    (quadrant(x1, y1) - quadrant(x0, y1) - quadrant(x1, y0) + quadrant(x0, y0)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    use std::f64::consts::PI;

    #[test]
    fn disk_clipped_by_a_rectangle_matches_closed_forms() {
        let r = 0.3;
        let c = Vec2::new(1.0, -2.0);
        let area = |lo: Vec2, hi: Vec2| disk_rectangle_area(c, r, c + lo, c + hi);
        let big = 10.0;
        // whole, half, quarter
        assert!((area(Vec2::new(-big, -big), Vec2::new(big, big)) - PI * r * r).abs() < 1e-15);
        assert!((area(Vec2::new(0.0, -big), Vec2::new(big, big)) - PI * r * r / 2.0).abs() < 1e-15);
        assert!((area(Vec2::new(0.0, 0.0), Vec2::new(big, big)) - PI * r * r / 4.0).abs() < 1e-15);
        // a circular segment of half-height r/2: r^2 (theta - sin theta) / 2, theta = 2 pi / 3
        let th = 2.0 * PI / 3.0;
        let seg = r * r * (th - th.sin()) / 2.0;
        assert!((area(Vec2::new(-big, r / 2.0), Vec2::new(big, big)) - seg).abs() < 1e-14);
        assert!((area(Vec2::new(r / 2.0, -big), Vec2::new(big, big)) - seg).abs() < 1e-14);
    }
}
