//! Particle and outline shapes with their contact precomputation (PHYSICS.md §2.1, §3.1).
//!
//! A [`Shape`] is immutable and shared by index. Polygon vertices are stored counter-clockwise
//! in the shape's own frame; for generated particles that frame has its origin at the centroid.
//! Per vertex `i` it keeps the data of the sensitivity-area method: `rho_i` (vertex), `e_i` (unit
//! edge direction to vertex `i+1`), `n_i` (outward unit normal of edge `i`), `b_i` (unit outward
//! bisector of the corner at `i`) and `l_i` (edge length), plus the sensitivity depth `delta`.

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
    /// Vertices `rho_i`, counter-clockwise, in the shape frame (m) (nv; empty for a disk).
    pub vertices: Vec<Vec2>,
    /// Unit edge directions `e_i` from vertex `i` to `i+1` (nv).
    pub edge_dirs: Vec<Vec2>,
    /// Outward unit edge normals `n_i = (e_i.y, -e_i.x)` (nv).
    pub normals: Vec<Vec2>,
    /// Unit outward corner bisectors `b_i` (nv).
    pub bisectors: Vec<Vec2>,
    /// Edge lengths `l_i` (m) (nv).
    pub lengths: Vec<f64>,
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
