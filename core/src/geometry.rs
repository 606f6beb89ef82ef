//! Simple polygons: validation, mass properties, hulls and point queries.
//!
//! Outlines are stored counter-clockwise. Input that is clockwise, degenerate or
//! self-intersecting is an error, never silently repaired: the caller names the body.
//! Tolerances are relative to the polygon's size (its bounding-box diagonal).

use crate::math::{Vec2, cross};
use serde::{Deserialize, Serialize};

/// Why a vertex list is not a valid contact outline.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// Number of vertices given.
        count: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {index} is not finite")]
    NonFinite {
        /// Index of the offending vertex.
        index: usize,
    },
    /// Two consecutive vertices coincide (relative to the polygon's size).
    #[error("vertices {index} and {next} coincide")]
    RepeatedVertex {
        /// Index of the first vertex.
        index: usize,
        /// Index of the next vertex.
        next: usize,
    },
    /// The enclosed area is zero relative to the polygon's size.
    #[error("the polygon is degenerate (area {area:.3e} m^2)")]
    Degenerate {
        /// Signed area (m^2).
        area: f64,
    },
    /// The vertices run clockwise.
    #[error("the vertices run clockwise (signed area {area:.3e} m^2); list them counter-clockwise")]
    Clockwise {
        /// Signed area (m^2), negative.
        area: f64,
    },
    /// Two non-adjacent edges cross.
    #[error("edges {first} and {second} intersect: the polygon is not simple")]
    SelfIntersecting {
        /// Index of the first edge (from vertex `first` to `first + 1`).
        first: usize,
        /// Index of the second edge.
        second: usize,
    },
}

/// Area properties of a polygon of unit density and unit thickness.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AreaProperties {
    /// Area (m^2).
    pub area: f64,
    /// Centroid in the polygon's frame (m).
    pub centroid: Vec2,
    /// Polar second moment of area about the centroid (m^4); `J = rho * thickness * polar`.
    pub polar_moment: f64,
}

/// A simple, counter-clockwise polygon in some body frame (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    vertices: Vec<Vec2>,
}

/// Signed area by the shoelace formula (m^2): positive for counter-clockwise vertices.
pub fn signed_area(v: &[Vec2]) -> f64 {
    let n = v.len();
    let mut a2 = 0.0;
    for i in 0..n {
        a2 += cross(v[i], v[(i + 1) % n]);
    }
    0.5 * a2
}

/// Length of the diagonal of the bounding box of `v` (m); the size tolerances are relative to it.
pub fn bounding_diagonal(v: &[Vec2]) -> f64 {
    let (lo, hi) = bounds(v);
    (hi - lo).norm()
}

/// Lower-left and upper-right corners of the bounding box of `v`.
pub fn bounds(v: &[Vec2]) -> (Vec2, Vec2) {
    let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in v {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// Area, centroid and polar second moment of a counter-clockwise polygon.
///
/// Standard signed-area formulas (e.g. Bourke, "Calculating the area and centroid of a polygon"):
/// with `c_i = x_i y_{i+1} - x_{i+1} y_i`,
/// `A = sum c_i / 2`, `C = sum (p_i + p_{i+1}) c_i / (6 A)`,
/// `I_O = sum c_i (x_i^2 + x_i x_{i+1} + x_{i+1}^2 + y_i^2 + y_i y_{i+1} + y_{i+1}^2) / 12`,
/// and the parallel-axis theorem `I_C = I_O - A |C|^2`. Accumulated about the first vertex to
/// keep round-off small for polygons far from the origin.
pub fn area_properties(v: &[Vec2]) -> AreaProperties {
    let o = v[0];
    let n = v.len();
    let (mut a2, mut cx, mut cy, mut io) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        let p = v[i] - o;
        let q = v[(i + 1) % n] - o;
        let c = cross(p, q);
        a2 += c;
        cx += (p.x + q.x) * c;
        cy += (p.y + q.y) * c;
        io += c * (p.x * p.x + p.x * q.x + q.x * q.x + p.y * p.y + p.y * q.y + q.y * q.y);
    }
    let area = 0.5 * a2;
    let c_local = Vec2::new(cx, cy) / (3.0 * a2);
    let polar_o = io / 12.0;
    AreaProperties {
        area,
        centroid: o + c_local,
        polar_moment: polar_o - area * c_local.norm_squared(),
    }
}

/// True when segments `[a, b]` and `[c, d]` intersect (touching counts), with a tolerance `eps`
/// on the orientation tests (m^2).
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2, eps: f64) -> bool {
    let d1 = cross(b - a, c - a);
    let d2 = cross(b - a, d - a);
    let d3 = cross(d - c, a - c);
    let d4 = cross(d - c, b - c);
    let straddle = |x: f64, y: f64| (x > eps && y < -eps) || (x < -eps && y > eps);
    if straddle(d1, d2) && straddle(d3, d4) {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, o: f64| {
        o.abs() <= eps
            && r.x >= p.x.min(q.x) - eps.sqrt()
            && r.x <= p.x.max(q.x) + eps.sqrt()
            && r.y >= p.y.min(q.y) - eps.sqrt()
            && r.y <= p.y.max(q.y) + eps.sqrt()
    };
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

impl Polygon {
    /// Validates and wraps a counter-clockwise simple polygon.
    pub fn new(vertices: Vec<Vec2>) -> Result<Self, PolygonError> {
        let n = vertices.len();
        if n < 3 {
            return Err(PolygonError::TooFewVertices { count: n });
        }
        if let Some(index) = vertices
            .iter()
            .position(|p| !p.x.is_finite() || !p.y.is_finite())
        {
            return Err(PolygonError::NonFinite { index });
        }
        let size = bounding_diagonal(&vertices);
        let len_eps = 1e-9 * size;
        for i in 0..n {
            let j = (i + 1) % n;
            if (vertices[j] - vertices[i]).norm() <= len_eps {
                return Err(PolygonError::RepeatedVertex { index: i, next: j });
            }
        }
        let area = signed_area(&vertices);
        if area.abs() <= 1e-9 * size * size {
            return Err(PolygonError::Degenerate { area });
        }
        if area < 0.0 {
            return Err(PolygonError::Clockwise { area });
        }
        // non-adjacent edges must not touch (O(n^2): outlines are small)
        let eps = 1e-12 * size * size;
        for i in 0..n {
            for j in i + 1..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    continue;
                }
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                let (c, d) = (vertices[j], vertices[(j + 1) % n]);
                if segments_intersect(a, b, c, d, eps) {
                    return Err(PolygonError::SelfIntersecting {
                        first: i,
                        second: j,
                    });
                }
            }
        }
        Ok(Self { vertices })
    }

    /// Wraps vertices that the caller guarantees are counter-clockwise and simple.
    ///
    /// Used for generated particles, which are CCW by construction; debug builds still check.
    pub fn new_unchecked(vertices: Vec<Vec2>) -> Self {
        debug_assert!(
            Polygon::new(vertices.clone()).is_ok(),
            "invalid polygon {vertices:?}"
        );
        Self { vertices }
    }

    /// The vertices, counter-clockwise (m).
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Always false: a valid polygon has at least three vertices.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Area, centroid and polar moment.
    pub fn area_properties(&self) -> AreaProperties {
        area_properties(&self.vertices)
    }

    /// True when every interior angle is at most 180 degrees.
    pub fn is_convex(&self) -> bool {
        let n = self.vertices.len();
        let size = bounding_diagonal(&self.vertices);
        (0..n).all(|i| {
            let a = self.vertices[i];
            let b = self.vertices[(i + 1) % n];
            let c = self.vertices[(i + 2) % n];
            cross(b - a, c - b) >= -1e-12 * size * size
        })
    }

    /// True when `p` lies inside the polygon (even-odd ray test; boundary points are unspecified).
    pub fn contains(&self, p: Vec2) -> bool {
        point_in_polygon(&self.vertices, p)
    }

    /// Radius of the smallest circle about the origin that contains the polygon (m).
    pub fn bounding_radius(&self) -> f64 {
        self.vertices.iter().map(|p| p.norm()).fold(0.0, f64::max)
    }
}

/// Even-odd ray-crossing test (Shimrat / Franklin's `pnpoly`).
pub fn point_in_polygon(v: &[Vec2], p: Vec2) -> bool {
    let n = v.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (v[i], v[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Convex hull, counter-clockwise, without collinear points (Andrew's monotone chain).
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut p: Vec<Vec2> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let size = bounding_diagonal(&p);
    let eps = 1e-14 * size * size;
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2 {
                let a = hull[hull.len() - 2];
                let b = hull[hull.len() - 1];
                if cross(b - a, q - a) <= eps {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn square(s: f64) -> Vec<Vec2> {
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(s, 0.0),
            Vec2::new(s, s),
            Vec2::new(0.0, s),
        ]
    }

    #[test]
    fn square_mass_properties_match_closed_form() {
        let p = Polygon::new(square(2.0)).unwrap();
        let ap = p.area_properties();
        assert_relative_eq!(ap.area, 4.0);
        assert_relative_eq!(ap.centroid, Vec2::new(1.0, 1.0), epsilon = 1e-14);
        // I_polar = A (a^2 + b^2) / 12
        assert_relative_eq!(ap.polar_moment, 4.0 * 8.0 / 12.0, epsilon = 1e-13);
    }

    #[test]
    fn mass_properties_do_not_depend_on_placement() {
        let far: Vec<Vec2> = square(0.01)
            .into_iter()
            .map(|p| p + Vec2::new(1e4, -3e4))
            .collect();
        let ap = area_properties(&far);
        assert_relative_eq!(ap.polar_moment, 1e-4 * 2e-4 / 12.0, max_relative = 1e-6);
    }

    #[test]
    fn clockwise_polygon_is_rejected() {
        let mut v = square(1.0);
        v.reverse();
        assert!(matches!(
            Polygon::new(v),
            Err(PolygonError::Clockwise { .. })
        ));
    }

    #[test]
    fn bow_tie_is_rejected_as_self_intersecting() {
        let v = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        // its signed area is zero, so it is first caught as degenerate
        assert!(Polygon::new(v).is_err());
        let v = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(1.0, -1.0),
            Vec2::new(0.0, 2.0),
        ];
        assert!(matches!(
            Polygon::new(v),
            Err(PolygonError::SelfIntersecting { .. })
        ));
    }

    #[test]
    fn collinear_polygon_is_degenerate() {
        let v = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
        ];
        assert!(matches!(
            Polygon::new(v),
            Err(PolygonError::Degenerate { .. })
        ));
    }

    #[test]
    fn hull_of_square_with_inner_point_is_the_square() {
        let mut pts = square(1.0);
        pts.push(Vec2::new(0.5, 0.5));
        pts.push(Vec2::new(0.5, 0.0));
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert!(signed_area(&h) > 0.0);
    }

    #[test]
    fn point_in_polygon_inside_and_outside() {
        let p = Polygon::new(square(1.0)).unwrap();
        assert!(p.contains(Vec2::new(0.5, 0.5)));
        assert!(!p.contains(Vec2::new(1.5, 0.5)));
    }
}
