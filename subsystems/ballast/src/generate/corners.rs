//! Cutting the acute corners of an outline (step 4 of the module docs of [`crate::generate`]),
//! and the interior angles that the reports measure.

use mbs_core::Vec2;
use mbs_core::math::cross;

use super::trig::sin_cos;

/// Largest number of corner-cutting passes over one polygon.
pub const MAX_CUT_PASSES: usize = 8;

// relative slack on the corner limit, so a corner exactly at the limit (a regular triangle at
// 60 degrees) is not cut because of round-off
const ANGLE_SLACK: f64 = 1e-9;

/// The result of [`cut_acute_corners`].
#[derive(Clone, Debug, PartialEq)]
pub struct CornerCut {
    /// The new outline, counter-clockwise (m).
    pub vertices: Vec<Vec2>,
    /// Number of corners cut, over all passes.
    pub corners_cut: usize,
    /// True when the last pass found no corner to cut (false only if [`MAX_CUT_PASSES`] ran
    /// out, which cannot happen for a limit of at most 150 degrees).
    pub converged: bool,
}

/// Cuts every convex corner of a counter-clockwise outline whose interior angle is below
/// `min_corner_angle_deg` (degrees; 0 disables the cut), repeating until none is left or
/// [`MAX_CUT_PASSES`] passes have run.
///
/// A corner `v` between edges of lengths `l_prev` and `l_next` is replaced by the two points at
/// `d = corner_cut * min(l_prev, l_next)` from `v` along each edge (`corner_cut` in
/// `(0, 0.5)`); all corners of one pass are cut at once, from the lengths before the pass.
///
/// ```text
///        prev                       prev
///          \                          \
///           \                          p        |v - p| = |v - q| = d
///            v ------ next    ->        \
///                                        q ---- next
/// ```
///
/// The cut triangle `(p, v, q)` is isosceles, so the two new interior angles are both
/// `90 + theta / 2` degrees, above `theta`; the other corners keep their angles because the
/// edges keep their lines (a chamfer, the first step of Chaikin's corner cutting: G. Chaikin,
/// "An algorithm for high-speed curve generation", CGIP 3, 1974). Since `2 d < l` on every edge,
/// consecutive cuts never meet. A corner is cut when `cos(theta) > cos(limit (1 - 1e-9))`,
/// computed without transcendental functions of the outline, so the decision is portable.
/// A convex outline stays convex; a non-convex one should be checked by the caller.
pub fn cut_acute_corners(
    vertices: &[Vec2],
    min_corner_angle_deg: f64,
    corner_cut: f64,
) -> CornerCut {
    let mut v = vertices.to_vec();
    let mut corners_cut = 0;
    if !(min_corner_angle_deg > 0.0) || v.len() < 3 {
        return CornerCut {
            vertices: v,
            corners_cut,
            converged: true,
        };
    }
    let limit = min_corner_angle_deg.to_radians() * (1.0 - ANGLE_SLACK);
    let cos_limit = sin_cos(limit).1;
    for _ in 0..MAX_CUT_PASSES {
        let n = v.len();
        let mut next_v = Vec::with_capacity(2 * n);
        let mut cut_now = 0;
        for i in 0..n {
            let (prev, here, next) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
            let (a, b) = (prev - here, next - here);
            let (la, lb) = (a.norm(), b.norm());
            // a left turn is a convex corner; its interior angle theta has cos = a.b / |a||b|
            let convex = cross(here - prev, next - here) > 0.0;
            if convex && a.dot(&b) > cos_limit * la * lb {
                let d = corner_cut * la.min(lb);
                next_v.push(here + a * (d / la));
                next_v.push(here + b * (d / lb));
                cut_now += 1;
            } else {
                next_v.push(here);
            }
        }
        if cut_now == 0 {
            return CornerCut {
                vertices: v,
                corners_cut,
                converged: true,
            };
        }
        corners_cut += cut_now;
        v = next_v;
    }
    CornerCut {
        vertices: v,
        corners_cut,
        converged: false,
    }
}

/// Interior angles of a counter-clockwise outline (rad, in `(0, 2 pi)`), one per vertex.
///
/// For reports and checks only: it uses `atan2`, whose last bit may differ between platforms.
pub fn interior_angles(vertices: &[Vec2]) -> Vec<f64> {
    let n = vertices.len();
    (0..n)
        .map(|i| {
            let e0 = vertices[i] - vertices[(i + n - 1) % n];
            let e1 = vertices[(i + 1) % n] - vertices[i];
            // the turning angle at a vertex is pi minus its interior angle
            std::f64::consts::PI - cross(e0, e1).atan2(e0.dot(&e1))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_cut_turns_a_right_angle_into_two_of_135_degrees() {
        let square = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let cut = cut_acute_corners(&square, 100.0, 0.1);
        assert_eq!(cut.corners_cut, 4);
        assert_eq!(cut.vertices.len(), 8);
        for a in interior_angles(&cut.vertices) {
            assert!((a.to_degrees() - 135.0).abs() < 1e-9);
        }
        // nothing to cut below 90 degrees
        assert_eq!(cut_acute_corners(&square, 90.0, 0.1).corners_cut, 0);
    }
}
