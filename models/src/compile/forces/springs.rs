//! Spring-dampers: on one joint coordinate, and between two points.

use super::{Compiled, ForceCx};
use crate::error::ModelError;
use crate::schema::{JointSpringDamperDef, PointSpringDamperDef};
use mbs_core::force::{JointSpringDamper, PointSpringDamper};
use mbs_core::math::Vec2;
use mbs_core::{DofId, Port};

impl ForceCx<'_, '_> {
    // `f = -k (q - free_value) - c q' + preload` on a dof
    pub(super) fn joint_spring_damper(
        &self,
        d: &JointSpringDamperDef,
    ) -> Result<Compiled, ModelError> {
        let dof = *self.st.dof_index.get(&d.dof).ok_or_else(|| {
            self.c.unknown(
                &self.key("dof"),
                "dof",
                &d.dof,
                self.st.parts.dofs.iter().map(|d| d.name.clone()),
            )
        })?;
        let stiffness = self.non_negative(d.stiffness, "stiffness", "N/m or N m/rad")?;
        let damping = self.non_negative(d.damping, "damping", "N s/m or N m s/rad")?;
        if stiffness == 0.0 && damping == 0.0 {
            return Err(self.does_nothing("spring-damper"));
        }
        Ok((
            vec![Port::Dof(DofId(dof))],
            Box::new(JointSpringDamper {
                stiffness,
                damping,
                free_value: self.finite(d.free_value, "free_value", "m or rad")?,
                preload: self.finite(d.preload, "preload", "N or N m")?,
            }),
        ))
    }

    // a tension `k (L - free_length) + c L' + preload` between two points
    pub(super) fn point_spring_damper(
        &self,
        d: &PointSpringDamperDef,
    ) -> Result<Compiled, ModelError> {
        let (port_a, com_a) = self.body_ref("body_a", &d.body_a, true)?;
        let (port_b, com_b) = self.body_ref("body_b", &d.body_b, true)?;
        if d.body_a == d.body_b {
            return Err(self.c.invalid(
                &self.key("body_b"),
                "both ends are on the same body: the spring would do nothing",
            ));
        }
        let pa = self.point("point_a", d.point_a)?;
        let pb = self.point("point_b", d.point_b)?;
        let stiffness = self.non_negative(d.stiffness, "stiffness", "N/m")?;
        let damping = self.non_negative(d.damping, "damping", "N s/m")?;
        if stiffness == 0.0 && damping == 0.0 {
            return Err(self.does_nothing("spring-damper"));
        }
        // the initial distance of the points, from the world pose of the body frames
        let world = |name: &str, local: Vec2| {
            self.frames
                .get(name)
                .map_or(local, |frame| frame.transform_point(local))
        };
        let distance = (world(&d.body_b, pb) - world(&d.body_a, pa)).norm();
        if distance <= 1e-12 * (1.0 + pa.norm() + pb.norm()) {
            return Err(self.c.invalid(
                &self.key("point_b"),
                "the two attachment points coincide at t = 0: the spring direction is undefined",
            ));
        }
        let free_length = match d.free_length {
            Some(l) => self.non_negative(l, "free_length", "m")?,
            None => distance,
        };
        Ok((
            vec![port_a, port_b],
            // the core wants points relative to the centre of mass (body frame)
            Box::new(PointSpringDamper {
                point_a: pa - com_a,
                point_b: pb - com_b,
                stiffness,
                damping,
                free_length,
                preload: self.finite(d.preload, "preload", "N")?,
            }),
        ))
    }
}
