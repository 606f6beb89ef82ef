//! A link's contact outline: the convex hull (Andrew's monotone chain, from the core's
//! geometry) of its collision geometry projected onto the plane, counter-clockwise.

use super::{
    CIRCLE_SAMPLES, ImportOptions, UrdfImportError, mesh, plane_axes, resolve_uri, rotation, v3,
};
use mbs_core::Plane;
use mbs_core::math::Vec2;
use nalgebra::Vector3;

// the convex hull of a link's projected collision geometry, in its body frame
pub(super) fn link_outline(
    link: &urdf_rs::Link,
    plane: Plane,
    options: &ImportOptions,
) -> Result<Option<Vec<[f64; 2]>>, UrdfImportError> {
    if link.collision.is_empty() {
        return Ok(None);
    }
    let [u, w, _] = plane_axes(plane);
    let proj = |p: &Vector3<f64>| Vec2::new(p.dot(&u), p.dot(&w));
    let circle = |c: Vec2, r: f64, out: &mut Vec<Vec2>| {
        for k in 0..CIRCLE_SAMPLES {
            let a = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_SAMPLES as f64;
            out.push(c + r * Vec2::new(a.cos(), a.sin()));
        }
    };
    let mut pts: Vec<Vec2> = Vec::new();
    for c in &link.collision {
        let rot = rotation(&c.origin.rpy);
        let pos = v3(&c.origin.xyz);
        let place = |p: Vector3<f64>| proj(&(rot * p + pos));
        match &c.geometry {
            urdf_rs::Geometry::Box { size } => {
                let h = v3(size) / 2.0;
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            pts.push(place(Vector3::new(sx * h.x, sy * h.y, sz * h.z)));
                        }
                    }
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                // two rims about the local z axis
                for z in [-length / 2.0, length / 2.0] {
                    for k in 0..CIRCLE_SAMPLES {
                        let a = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_SAMPLES as f64;
                        pts.push(place(Vector3::new(radius * a.cos(), radius * a.sin(), z)));
                    }
                }
            }
            urdf_rs::Geometry::Capsule { radius, length } => {
                // the shadow of a capsule is the hull of the shadows of its two end spheres
                for z in [-length / 2.0, length / 2.0] {
                    circle(place(Vector3::new(0.0, 0.0, z)), *radius, &mut pts);
                }
            }
            urdf_rs::Geometry::Sphere { radius } => {
                circle(place(Vector3::zeros()), *radius, &mut pts);
            }
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let path = resolve_uri(filename, &options.base_dir, &options.package_paths)?;
                let s = scale.map_or(Vector3::new(1.0, 1.0, 1.0), |s| v3(&s));
                let vertices =
                    mesh::read_vertices(&path).map_err(|message| UrdfImportError::Mesh {
                        link: link.name.clone(),
                        filename: filename.clone(),
                        message,
                    })?;
                pts.extend(vertices.iter().map(|v| place(v.component_mul(&s))));
            }
        }
    }
    if pts.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(UrdfImportError::BadInertial {
            link: link.name.clone(),
            message: "collision geometry has non-finite dimensions".into(),
        });
    }
    // round-off of the sampled circles (sin(pi) = 1.2e-16) is snapped to zero
    let size = mbs_core::geometry::bounding_diagonal(&pts);
    let snap = |x: f64| if x.abs() <= 1e-12 * size { 0.0 } else { x };
    let pts: Vec<Vec2> = pts
        .iter()
        .map(|p| Vec2::new(snap(p.x), snap(p.y)))
        .collect();
    let hull = mbs_core::geometry::convex_hull(&pts);
    if hull.len() < 3 || mbs_core::Polygon::new(hull.clone()).is_err() {
        return Err(UrdfImportError::DegenerateOutline {
            link: link.name.clone(),
            plane,
        });
    }
    Ok(Some(hull.iter().map(|p| [p.x, p.y]).collect()))
}
