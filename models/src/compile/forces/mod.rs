//! Force elements: each kind of `[[forces]]` table becomes a core [`ForceElement`] with its
//! ports. One function per kind, in [`springs`], [`body`] and [`plugin`]; a new kind is its
//! function, one line in `ForceCx::force` and one in `named_bodies_and_dofs`.

mod body;
mod plugin;
mod springs;

use super::{Compiler, Structure, finite2, vec2};
use crate::error::ModelError;
use crate::limits::coordinate_error;
use crate::schema::{Attach, ForceDef, ForceKind};
use crate::source::ElemPath;
use mbs_core::math::{Pose2, Vec2};
use mbs_core::{BodyId, ForceElement, ForceSlot, Port};
use std::collections::HashMap;

/// What a force kind compiles to: the element's ports, in its port order, and the element.
type Compiled = (Vec<Port>, Box<dyn ForceElement>);

/// One force element being compiled: the element's path and the structure it attaches to,
/// with the checks every kind shares.
struct ForceCx<'c, 'a> {
    /// The compiler.
    c: &'c Compiler<'a>,
    /// The element's path, `forces[i]`.
    p: &'c ElemPath,
    /// Bodies, dofs and drives, with their name tables.
    st: &'c Structure,
    /// The world pose of every body frame at t = 0, by body name.
    frames: &'c HashMap<String, Pose2>,
}

impl Compiler<'_> {
    // the force elements of the file, in file order (gravity is added by the core)
    pub(super) fn forces(
        &self,
        st: &Structure,
        frames: &HashMap<String, Pose2>,
    ) -> Result<Vec<ForceSlot>, ModelError> {
        let root = ElemPath::root();
        self.check_unique(
            "force",
            self.file.forces.iter().enumerate().map(|(i, f)| {
                (
                    f.name.as_str(),
                    root.clone().key("forces").index(i).key("name"),
                )
            }),
        )?;
        let mut out = Vec::with_capacity(self.file.forces.len());
        for (i, f) in self.file.forces.iter().enumerate() {
            // an element that names a body of a later stage enters with it
            if self.force_held_out(f) {
                continue;
            }
            let p = root.clone().key("forces").index(i);
            if f.name == "gravity" {
                return Err(self.invalid(
                    &p.clone().key("name"),
                    "\"gravity\" is reserved: gravity is added from [model].gravity",
                ));
            }
            let cx = ForceCx {
                c: self,
                p: &p,
                st,
                frames,
            };
            out.push(cx.force(f)?);
        }
        Ok(out)
    }
}

/// The bodies and the dofs a force element names (an element enters the model with the latest
/// stage among the bodies it names, see `super::stages`).
pub(super) fn named_bodies_and_dofs(f: &ForceDef) -> (Vec<&str>, Vec<&str>) {
    match &f.kind {
        ForceKind::JointSpringDamper(d) => (vec![], vec![d.dof.as_str()]),
        ForceKind::PointSpringDamper(d) => (vec![d.body_a.as_str(), d.body_b.as_str()], vec![]),
        ForceKind::BodyForce(d) => (vec![d.body.as_str()], vec![]),
        ForceKind::BodyDamping(d) => (vec![d.body.as_str()], vec![]),
        ForceKind::Plugin(d) => {
            let (mut bodies, mut dofs) = (Vec::new(), Vec::new());
            for a in &d.attach {
                match a {
                    Attach::Body(b) => bodies.push(b.as_str()),
                    Attach::Dof(q) => dofs.push(q.as_str()),
                }
            }
            (bodies, dofs)
        }
    }
}

impl ForceCx<'_, '_> {
    // one element, by its kind
    fn force(&self, f: &ForceDef) -> Result<ForceSlot, ModelError> {
        let (ports, element) = match &f.kind {
            ForceKind::JointSpringDamper(d) => self.joint_spring_damper(d)?,
            ForceKind::PointSpringDamper(d) => self.point_spring_damper(d)?,
            ForceKind::BodyForce(d) => self.body_force(d)?,
            ForceKind::BodyDamping(d) => self.body_damping(d)?,
            ForceKind::Plugin(d) => self.plugin(d)?,
        };
        Ok(ForceSlot {
            name: f.name.clone(),
            ports,
            element: element.into(),
        })
    }

    // the path of one of the element's keys
    fn key(&self, key: &str) -> ElemPath {
        self.p.clone().key(key)
    }

    // a body reference at `key`: its port and its centre of mass (body frame)
    fn body_ref(&self, key: &str, name: &str, base_ok: bool) -> Result<(Port, Vec2), ModelError> {
        let bodies = &self.st.parts.bodies;
        if name == "base" {
            if base_ok {
                return Ok((Port::Ground, Vec2::zeros()));
            }
            return Err(self.c.invalid(
                &self.key(key),
                "a force on the base does nothing: name a body",
            ));
        }
        self.st
            .body_index
            .get(name)
            .map(|&b| (Port::Body(BodyId(b)), bodies[b].com))
            .ok_or_else(|| {
                let known = std::iter::once("base".to_string())
                    .chain(bodies.iter().map(|b| b.name.clone()));
                self.c.unknown(&self.key(key), "body", name, known)
            })
    }

    fn finite(&self, x: f64, key: &str, unit: &str) -> Result<f64, ModelError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.c.invalid(
                &self.key(key),
                format!("`{key}` must be finite ({unit}), got {x}"),
            ))
        }
    }

    fn non_negative(&self, x: f64, key: &str, unit: &str) -> Result<f64, ModelError> {
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.c.invalid(
                &self.key(key),
                format!("`{key}` must be finite and non-negative ({unit}), got {x}"),
            ))
        }
    }

    // a finite vector `[u, w]` (N for a force)
    fn vector(&self, key: &str, v: [f64; 2]) -> Result<Vec2, ModelError> {
        if finite2(v) {
            Ok(vec2(v))
        } else {
            Err(self
                .c
                .invalid(&self.key(key), format!("`{key}` must be finite")))
        }
    }

    // a point `[u, w]` (m), each coordinate within the length limit
    fn point(&self, key: &str, v: [f64; 2]) -> Result<Vec2, ModelError> {
        match v.iter().find_map(|&x| coordinate_error(x)) {
            None => Ok(vec2(v)),
            Some(m) => Err(self
                .c
                .invalid(&self.key(key), format!("`{key}`: a coordinate {m} m"))),
        }
    }

    // an element whose every coefficient is zero
    fn does_nothing(&self, what: &str) -> ModelError {
        self.c.invalid(
            self.p,
            format!("this {what} does nothing: give it a positive stiffness or damping"),
        )
    }
}
