//! URDF links become bodies: the mass is kept, the inertia is the component about the plane
//! normal of the inertia tensor turned into the world at q = 0, the centre of mass is the
//! inertial origin projected onto the plane, and the outline comes from the collision geometry.

use super::outline::link_outline;
use super::{ImportOptions, UrdfImportError, plane_axes, rotation, v3};
use crate::schema::BodyDef;
use mbs_core::Plane;
use nalgebra::{Matrix3, Rotation3};

/// The body of a link whose frame is turned by `rot` in the world at q = 0.
pub(super) fn link_body(
    l: &urdf_rs::Link,
    rot: &Rotation3<f64>,
    plane: Plane,
    options: &ImportOptions,
) -> Result<BodyDef, UrdfImportError> {
    let [u, w, n] = plane_axes(plane);
    let inertial = &l.inertial;
    let mass = inertial.mass.value;
    if !(mass.is_finite() && mass >= 0.0) {
        return Err(UrdfImportError::BadInertial {
            link: l.name.clone(),
            message: format!("mass must be finite and non-negative, got {mass} kg"),
        });
    }
    if mass > crate::limits::MAX_MASS {
        return Err(UrdfImportError::BadInertial {
            link: l.name.clone(),
            message: format!(
                "mass must be at most {:e} kg, got {} kg",
                crate::limits::MAX_MASS,
                crate::limits::shown(mass)
            ),
        });
    }
    let i = &inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    // n^T (R I R^T) n with R the inertial frame's rotation in the world
    let r = (rot * rotation(&inertial.origin.rpy)).into_inner();
    let world = r * tensor * r.transpose();
    let inertia = n.dot(&(world * n));
    if !(inertia.is_finite() && inertia >= -1e-12 * tensor.norm()) {
        return Err(UrdfImportError::BadInertial {
            link: l.name.clone(),
            message: format!(
                "the inertia about the plane normal is {inertia} kg m^2; it must be finite and non-negative"
            ),
        });
    }
    let com = v3(&inertial.origin.xyz);
    Ok(BodyDef {
        name: format!("{}{}", options.prefix, l.name),
        mass,
        inertia: inertia.max(0.0),
        com: [com.dot(&u), com.dot(&w)],
        outline: link_outline(l, plane, options)?,
        contact: None,
    })
}
