//! World outlines of the particles and the exact area of a particle inside a rectangle.

use crate::shape::{Shape, ShapeKind};
use mbs_core::{Pose2, Vec2};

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

/// [`world_polygon`] of a polygon into `out` (cleared first), without allocating once `out`
/// is large enough; `out` is left empty for a disk.
pub fn world_polygon_into(shape: &Shape, q: &[f64], i: usize, out: &mut Vec<Vec2>) {
    out.clear();
    if shape.kind == ShapeKind::Disk {
        return;
    }
    let pose = Pose2::new(Vec2::new(q[3 * i], q[3 * i + 1]), q[3 * i + 2]);
    out.extend(shape.vertices().iter().map(|p| pose.transform_point(*p)));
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
