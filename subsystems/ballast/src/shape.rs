//! Particle and outline shapes with their contact precomputation (docs/physics.md §2.1, §3.1).
//!
//! A [`Shape`] is immutable once made; each particle has its own. Polygon vertices are stored counter-clockwise
//! in the shape's own frame; for generated particles that frame has its origin at the centroid.
//! Per vertex `i` it keeps the data of the sensitivity-area method: `rho_i` (vertex), `n_i`
//! (outward unit normal of edge `i`) and `b_i` (unit outward bisector of the corner at `i`),
//! plus the sensitivity depth `delta`; the unit edge direction `e_i` to vertex `i+1` and the
//! edge length `l_i` are derived ([`Shape::edge_dir`], [`Shape::edge_length`]).

use mbs_core::Vec2;
use serde::{Deserialize, Serialize};

/// Whether a shape is a polygon or a true disk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShapeKind {
    /// A simple counter-clockwise polygon.
    Polygon,
    /// A disk of radius [`Shape::radius`] centred at the frame origin.
    Disk,
}

/// A particle or outline shape with its contact precomputation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    /// Polygon or disk.
    pub kind: ShapeKind,
    /// Disk radius, or for a polygon the bounding radius about the frame origin (m).
    pub radius: f64,
    // the vertices, then the normals, then the bisectors (3 nv): one allocation per shape
    // (see the accessors)
    corners: Vec<Vec2>,
    /// True for a convex polygon (to within round-off of its size): a point is then inside
    /// exactly when it lies strictly below every edge line, so the narrow phase stops testing a
    /// vertex at the first edge line it is above. False for a disk.
    pub convex: bool,
    /// Radius of the inscribed circle used to scale tolerances and the sensitivity depth (m).
    pub inscribed_radius: f64,
    /// Sensitivity depth `delta` of the edges (m).
    pub delta: f64,
    /// Area (m^2).
    pub area: f64,
    /// Centroid in the shape frame (m); zero for generated particles.
    pub centroid: Vec2,
    /// Polar second moment of area about the centroid (m^4).
    pub polar_moment: f64,
}

impl Shape {
    /// Vertices `rho_i`, counter-clockwise, in the shape frame (m) (nv; empty for a disk).
    #[inline]
    pub fn vertices(&self) -> &[Vec2] {
        &self.corners[..self.len()]
    }

    /// Outward unit edge normals `n_i = (e_i.y, -e_i.x)` (nv), where `e_i` is the unit
    /// direction from vertex `i` to `i+1` ([`Shape::edge_dir`]).
    #[inline]
    pub fn normals(&self) -> &[Vec2] {
        let n = self.len();
        &self.corners[n..2 * n]
    }

    /// Unit outward corner bisectors `b_i` (nv).
    #[inline]
    pub fn bisectors(&self) -> &[Vec2] {
        let n = self.len();
        &self.corners[2 * n..]
    }

    /// The unit direction `e_i` of edge `i`, from vertex `i` to `i + 1`: `perp(n_i) =
    /// (-n_i.y, n_i.x)`, exactly the direction the normal was made from (kept implicit: one
    /// array less per particle).
    #[inline]
    pub fn edge_dir(&self, i: usize) -> Vec2 {
        let n = self.normals()[i];
        Vec2::new(-n.y, n.x)
    }

    /// The length `l_i` of edge `i` (m), from vertex `i` to `i + 1`: computed as the shape's
    /// normals were, so it has the same bits as a stored value (one array less per particle).
    #[inline]
    pub fn edge_length(&self, i: usize) -> f64 {
        let n = self.vertices().len();
        let next = if i + 1 == n { 0 } else { i + 1 };
        (self.vertices()[next] - self.vertices()[i]).norm()
    }

    /// A polygon shape from counter-clockwise vertices given in the shape frame (kept as given:
    /// the frame origin need not be the centroid). `sa_depth_ratio` sets the sensitivity depth
    /// `delta = sa_depth_ratio * inscribed_radius`.
    pub fn polygon_in_frame(
        vertices: Vec<Vec2>,
        sa_depth_ratio: f64,
    ) -> Result<Shape, mbs_core::geometry::PolygonError> {
        let poly = mbs_core::Polygon::new(vertices)?;
        let v = poly.vertices().to_vec();
        let n = v.len();
        let mut edge_dirs = Vec::with_capacity(n);
        let mut normals = Vec::with_capacity(n);
        let mut lengths = Vec::with_capacity(n);
        for i in 0..n {
            let d = v[(i + 1) % n] - v[i];
            let l = d.norm();
            let e = d / l;
            edge_dirs.push(e);
            normals.push(Vec2::new(e.y, -e.x));
            lengths.push(l);
        }
        // the outward bisector of corner i bisects the normals of the two edges meeting there
        let bisectors: Vec<Vec2> = (0..n)
            .map(|i| {
                let s = normals[(i + n - 1) % n] + normals[i];
                let len = s.norm();
                if len > 1e-12 {
                    s / len
                } else {
                    // a straight-through vertex: the bisector is the common normal
                    normals[i]
                }
            })
            .collect();
        let ap = poly.area_properties();
        let convex = poly.is_convex();
        // inscribed radius: for convex shapes the distance from the centroid to the nearest edge
        // line; otherwise the distance to the nearest edge segment, bounded by 2A / perimeter
        let perimeter: f64 = lengths.iter().sum();
        let mut r_in = f64::INFINITY;
        for i in 0..n {
            let rel = ap.centroid - v[i];
            let d = if convex {
                -rel.dot(&normals[i])
            } else {
                let s = rel.dot(&edge_dirs[i]).clamp(0.0, lengths[i]);
                (rel - edge_dirs[i] * s).norm()
            };
            r_in = r_in.min(d);
        }
        if !convex || !(r_in > 0.0) {
            r_in = r_in
                .min(2.0 * ap.area / perimeter)
                .max(1e-3 * 2.0 * ap.area / perimeter);
        }
        Ok(Shape {
            kind: ShapeKind::Polygon,
            radius: poly.bounding_radius(),
            corners: [v, normals, bisectors].concat(),
            convex,
            inscribed_radius: r_in,
            delta: sa_depth_ratio * r_in,
            area: ap.area,
            centroid: ap.centroid,
            polar_moment: ap.polar_moment,
        })
    }

    /// A particle polygon: the vertices are shifted so that the frame origin is the centroid.
    pub fn polygon(
        vertices: Vec<Vec2>,
        sa_depth_ratio: f64,
    ) -> Result<Shape, mbs_core::geometry::PolygonError> {
        // validate first: the centroid of fewer than three vertices is undefined (or panics)
        let poly = mbs_core::Polygon::new(vertices)?;
        let c = poly.area_properties().centroid;
        Shape::polygon_in_frame(
            poly.vertices().iter().map(|p| p - c).collect(),
            sa_depth_ratio,
        )
    }

    /// A disk of radius `radius` (m) centred at the frame origin.
    pub fn disk(radius: f64, sa_depth_ratio: f64) -> Shape {
        let area = std::f64::consts::PI * radius * radius;
        Shape {
            kind: ShapeKind::Disk,
            radius,
            corners: Vec::new(),
            convex: false,
            inscribed_radius: radius,
            delta: sa_depth_ratio * radius,
            area,
            centroid: Vec2::zeros(),
            polar_moment: 0.5 * area * radius * radius,
        }
    }

    /// Checks a shape read from a checkpoint: it must be exactly what its own vertices (or
    /// radius) and its sensitivity depth make, so that no damaged bit reaches the contact
    /// code. Says what differs.
    pub fn check_saved(&self) -> Result<(), String> {
        let ratio = self.delta / self.inscribed_radius;
        if !(ratio.is_finite() && ratio >= 0.0) {
            return Err(format!(
                "a sensitivity depth {} m on an inscribed radius {} m",
                self.delta, self.inscribed_radius
            ));
        }
        let rebuilt = match self.kind {
            ShapeKind::Disk if self.corners.is_empty() && self.radius > 0.0 => {
                Shape::disk(self.radius, ratio)
            }
            ShapeKind::Disk => {
                return Err(format!(
                    "a disk of radius {} m with {} corner vectors",
                    self.radius,
                    self.corners.len()
                ));
            }
            ShapeKind::Polygon if self.corners.len().is_multiple_of(3) => {
                Shape::polygon_in_frame(self.vertices().to_vec(), ratio)
                    .map_err(|e| format!("its vertices: {e}"))?
            }
            ShapeKind::Polygon => {
                return Err(format!(
                    "{} corner vectors, not three per vertex",
                    self.corners.len()
                ));
            }
        };
        // the depth is rebuilt from the ratio, to round-off; everything else to the bit
        let depth_matches = (rebuilt.delta - self.delta).abs() <= 1e-12 * self.delta.abs();
        if depth_matches
            && rebuilt
                == (Shape {
                    delta: rebuilt.delta,
                    ..self.clone()
                })
        {
            Ok(())
        } else {
            Err("its derived data are not those of its vertices".into())
        }
    }

    /// Number of vertices (0 for a disk).
    #[inline]
    pub fn len(&self) -> usize {
        self.corners.len() / 3
    }

    /// True for a disk.
    pub fn is_empty(&self) -> bool {
        self.corners.is_empty()
    }
}
