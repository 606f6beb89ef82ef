//! Drawing one polygon outline: the star polygon scaled to its cell, its hull and its cut
//! corners (steps 1-5 of the module docs of [`crate::generate`]), then its random rotation
//! (step 6).

use mbs_core::geometry::{bounds, convex_hull};
use mbs_core::{Rng, Vec2};

use super::corners::cut_acute_corners;
use super::generator::Plan;
use super::trig::sin_cos;

// steps 1-5 of the module docs: a CCW simple outline of bounding box width x height, or None
pub(super) fn draft(
    plan: &Plan,
    strength: f64,
    width: f64,
    height: f64,
    rng: &mut Rng,
) -> Option<(Vec<Vec2>, usize)> {
    let n = plan.vertices;
    let step = 2.0 * std::f64::consts::PI / n as f64;
    let h = if n == 3 { 0.2 } else { 0.35 };
    // star polygon about the origin: angles increase strictly, every gap is below pi
    let star: Vec<Vec2> = (0..n)
        .map(|k| {
            let (du, dr) = if strength > 0.0 {
                let u = 2.0 * rng.uniform() - 1.0;
                let v = 2.0 * rng.uniform() - 1.0;
                (strength * h * u, 0.5 * strength * v)
            } else {
                (0.0, 0.0)
            };
            let (s, c) = sin_cos(std::f64::consts::FRAC_PI_4 + step * (k as f64 + du));
            Vec2::new(c, s) * (1.0 + dr)
        })
        .collect();
    // scale each axis so the bounding box is exactly width x height about the origin
    let (lo, hi) = bounds(&star);
    let scaled: Vec<Vec2> = star
        .iter()
        .map(|p| {
            Vec2::new(
                (p.x - lo.x) / (hi.x - lo.x) * width - 0.5 * width,
                (p.y - lo.y) / (hi.y - lo.y) * height - 0.5 * height,
            )
        })
        .collect();
    let outline = if plan.params.convex {
        convex_hull(&scaled)
    } else {
        scaled
    };
    let cut = cut_acute_corners(
        &outline,
        plan.params.min_corner_angle_deg,
        plan.params.corner_cut,
    );
    if !cut.converged || mbs_core::Polygon::new(cut.vertices.clone()).is_err() {
        return None;
    }
    Some((cut.vertices, cut.corners_cut))
}

// step 6: the random rotation about the origin
pub(super) fn orient(plan: &Plan, outline: Vec<Vec2>, rng: &mut Rng) -> Vec<Vec2> {
    if !plan.params.random_orientation {
        return outline;
    }
    let (s, c) = sin_cos(2.0 * std::f64::consts::PI * rng.uniform());
    outline
        .into_iter()
        .map(|p| Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y))
        .collect()
}
