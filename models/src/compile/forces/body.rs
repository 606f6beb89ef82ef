//! Forces on one body: a (driven) force and moment, and viscous damping of its motion.

use super::{Compiled, ForceCx};
use crate::error::ModelError;
use crate::schema::{BodyDampingDef, BodyForceDef};
use mbs_core::force::{BodyDamping, BodyForce};
use mbs_core::math::Vec2;

impl ForceCx<'_, '_> {
    // `F(t) = s(t) force` at `point`, `M(t) = s(t) moment`, with `s` a drive or 1
    pub(super) fn body_force(&self, d: &BodyForceDef) -> Result<Compiled, ModelError> {
        let (port, com) = self.body_ref("body", &d.body, false)?;
        let force = self.vector("force", d.force)?;
        let moment = self.finite(d.moment, "moment", "N m")?;
        if force == Vec2::zeros() && moment == 0.0 {
            return Err(self.c.invalid(
                self.p,
                "this body force does nothing: give it a `force` or a `moment`",
            ));
        }
        // the core wants the point relative to the centre of mass (body frame)
        let point = match d.point {
            Some(v) => self.point("point", v)? - com,
            None => Vec2::zeros(),
        };
        let drive = match &d.drive {
            None => None,
            Some(name) => Some(
                self.st
                    .drive_index
                    .get(name)
                    .map(|&i| self.st.parts.drives[i].drive.clone())
                    .ok_or_else(|| {
                        self.c.unknown(
                            &self.key("drive"),
                            "drive",
                            name,
                            self.st.parts.drives.iter().map(|d| d.name.clone()),
                        )
                    })?,
            ),
        };
        Ok((
            vec![port],
            Box::new(BodyForce {
                force,
                moment,
                point,
                frame: d.frame,
                drive,
            }),
        ))
    }

    // `F = -linear v`, `M = -angular omega` on the body's absolute motion
    pub(super) fn body_damping(&self, d: &BodyDampingDef) -> Result<Compiled, ModelError> {
        let (port, _) = self.body_ref("body", &d.body, false)?;
        let linear = self.non_negative(d.linear, "linear", "N s/m")?;
        let angular = self.non_negative(d.angular, "angular", "N m s/rad")?;
        if linear == 0.0 && angular == 0.0 {
            return Err(self.c.invalid(
                self.p,
                "this damping does nothing: give it a positive `linear` or `angular`",
            ));
        }
        Ok((vec![port], Box::new(BodyDamping { linear, angular })))
    }
}
