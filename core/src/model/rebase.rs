//! A larger model renumbered so that it extends a smaller one: the model of a later stage,
//! built whole from its parts, made to keep the numbering of the model that runs before it
//! (so that the running state grows into it, [`crate::Simulation::extend_model`]).

use super::*;
use crate::force::Port;

// gravity as `Model::build` adds it: it holds no state and covers every body with mass
fn is_gravity(f: &ForceSlot) -> bool {
    f.name == "gravity" && f.element.kind() == "gravity"
}

// the first property in which two bodies of the same name differ
fn body_difference(a: &Body, b: &Body) -> Option<&'static str> {
    if a.mass != b.mass {
        Some("mass")
    } else if a.inertia != b.inertia {
        Some("inertia")
    } else if a.com != b.com {
        Some("centre of mass")
    } else if a.surface != b.surface {
        Some("contact outline")
    } else {
        None
    }
}

// the index of every element of `small` in `large`, matched by name
fn positions<T>(
    small: &[T],
    large: &[T],
    name: impl Fn(&T) -> &str,
    what: &'static str,
) -> Result<Vec<usize>, ModelBuildError> {
    let index: std::collections::HashMap<&str, usize> = large
        .iter()
        .enumerate()
        .map(|(i, x)| (name(x), i))
        .collect();
    small
        .iter()
        .map(|x| {
            index
                .get(name(x))
                .copied()
                .ok_or_else(|| ModelBuildError::MissingInExtension {
                    what,
                    name: name(x).to_string(),
                })
        })
        .collect()
}

// the new number of every element of the larger model: the matched ones keep the smaller
// model's number, the others follow in the larger model's order; also the others' indices
fn numbering(matched: &[usize], n_large: usize) -> (Vec<usize>, Vec<usize>) {
    let mut number = vec![usize::MAX; n_large];
    for (i, &at) in matched.iter().enumerate() {
        number[at] = i;
    }
    let others: Vec<usize> = (0..n_large).filter(|&i| number[i] == usize::MAX).collect();
    for (k, &i) in others.iter().enumerate() {
        number[i] = matched.len() + k;
    }
    (number, others)
}

impl Model {
    /// `full` renumbered so that it extends this model: the result passes
    /// `result.extends(self)` ([`Model::extends`]) and is built by [`Model::extend`].
    ///
    /// This model's bodies, joints, dofs, drives and force elements (gravity aside), matched
    /// in `full` by name, keep their indices; `full`'s other bodies, joints, dofs, drives and
    /// force elements follow in `full`'s order, with every reference (a joint's parent and
    /// child, `Motion::Dof` and `Motion::Driven`, a force element's ports) renumbered. A force
    /// element's parameters are opaque: a matched one is compared by kind, state size and
    /// ports, and the result keeps this model's element.
    ///
    /// Errors: [`ModelBuildError::MissingInExtension`] when an element of this model has no
    /// namesake in `full`, [`ModelBuildError::DiffersInExtension`] when one differs (or when
    /// the plane or gravity does), and the errors of [`Model::extend`].
    pub fn extended_to(&self, full: &Model) -> Result<Model, ModelBuildError> {
        let differs = |what: &'static str, name: &str, field: &'static str| {
            ModelBuildError::DiffersInExtension {
                what,
                name: name.to_string(),
                field,
            }
        };
        if self.plane != full.plane {
            return Err(differs("model", &self.name, "plane"));
        }
        if self.gravity != full.gravity {
            return Err(differs("model", &self.name, "gravity"));
        }
        let body_at = positions(&self.bodies, &full.bodies, |b| &b.name, "body")?;
        let joint_at = positions(&self.joints, &full.joints, |j| &j.name, "joint")?;
        let dof_at = positions(&self.dofs, &full.dofs, |d| &d.name, "dof")?;
        let drive_at = positions(&self.drives, &full.drives, |d| &d.name, "drive")?;
        let own_forces: Vec<&ForceSlot> = self.forces.iter().filter(|f| !is_gravity(f)).collect();
        let full_forces: Vec<&ForceSlot> = full.forces.iter().filter(|f| !is_gravity(f)).collect();
        let force_at = positions(&own_forces, &full_forces, |f| &f.name, "force element")?;

        for (b, &at) in self.bodies.iter().zip(&body_at) {
            if let Some(field) = body_difference(b, &full.bodies[at]) {
                return Err(differs("body", &b.name, field));
            }
        }
        // this model's motion as it reads in `full`'s numbering
        let motion_in_full = |m: Motion| match m {
            Motion::Dof(d) => Motion::Dof(DofId(dof_at[d.0])),
            Motion::Driven(d) => Motion::Driven(DriveId(drive_at[d.0])),
            constant => constant,
        };
        for (j, &at) in self.joints.iter().zip(&joint_at) {
            let f = &full.joints[at];
            if f.child.0 != body_at[j.child.0] {
                return Err(differs("joint", &j.name, "body"));
            }
            if f.parent.map(|p| p.0) != j.parent.map(|p| body_at[p.0]) {
                return Err(differs("joint", &j.name, "parent"));
            }
            let same_chain = f.chain.len() == j.chain.len()
                && f.chain
                    .iter()
                    .zip(&j.chain)
                    .all(|(a, b)| a.axis == b.axis && a.motion == motion_in_full(b.motion));
            if !same_chain {
                return Err(differs("joint", &j.name, "chain"));
            }
        }
        for (d, &at) in self.dofs.iter().zip(&dof_at) {
            let f = &full.dofs[at];
            let field = if f.joint != joint_at[d.joint] {
                Some("joint")
            } else if f.kind != d.kind {
                Some("kind")
            } else if f.initial_value != d.initial_value {
                Some("initial value")
            } else if f.initial_rate != d.initial_rate {
                Some("initial rate")
            } else {
                None
            };
            if let Some(field) = field {
                return Err(differs("dof", &d.name, field));
            }
        }
        for (d, &at) in self.drives.iter().zip(&drive_at) {
            if full.drives[at].drive != d.drive {
                return Err(differs("drive", &d.name, "function"));
            }
        }
        let port_in_full = |p: Port| match p {
            Port::Body(b) => Port::Body(BodyId(body_at[b.0])),
            Port::Dof(d) => Port::Dof(DofId(dof_at[d.0])),
            Port::Ground => Port::Ground,
        };
        for (f, &at) in own_forces.iter().zip(&force_at) {
            let g = full_forces[at];
            let field = if g.element.kind() != f.element.kind() {
                Some("kind")
            } else if g.element.n_state() != f.element.n_state() {
                Some("state size")
            } else if g.ports.len() != f.ports.len()
                || g.ports
                    .iter()
                    .zip(&f.ports)
                    .any(|(a, b)| *a != port_in_full(*b))
            {
                Some("ports")
            } else {
                None
            };
            if let Some(field) = field {
                return Err(differs("force element", &f.name, field));
            }
        }

        // `full`'s other elements, numbered as `Model::extend` wants them: after this model's
        let (body_new, new_bodies) = numbering(&body_at, full.bodies.len());
        let (dof_new, new_dofs) = numbering(&dof_at, full.dofs.len());
        let (drive_new, new_drives) = numbering(&drive_at, full.drives.len());
        let mut joint_of_body = vec![None; full.bodies.len()];
        for (ji, j) in full.joints.iter().enumerate() {
            if let Some(slot) = joint_of_body.get_mut(j.child.0) {
                *slot = Some(ji);
            }
        }
        let mut joint_new = vec![usize::MAX; full.joints.len()];
        for (i, &at) in joint_at.iter().enumerate() {
            joint_new[at] = i;
        }
        let mut joints = Vec::with_capacity(new_bodies.len());
        for &b in &new_bodies {
            let ji = joint_of_body[b].ok_or_else(|| ModelBuildError::JointCount {
                body: full.bodies[b].name.clone(),
                count: 0,
            })?;
            joint_new[ji] = self.joints.len() + joints.len();
            let j = &full.joints[ji];
            joints.push(Joint {
                name: j.name.clone(),
                parent: j.parent.map(|p| BodyId(body_new[p.0])),
                child: BodyId(body_new[j.child.0]),
                chain: j
                    .chain
                    .iter()
                    .map(|e| Elementary {
                        axis: e.axis,
                        motion: match e.motion {
                            Motion::Dof(d) => Motion::Dof(DofId(dof_new[d.0])),
                            Motion::Driven(d) => Motion::Driven(DriveId(drive_new[d.0])),
                            constant => constant,
                        },
                    })
                    .collect(),
            });
        }
        let dofs = new_dofs
            .iter()
            .map(|&d| {
                let mut dof = full.dofs[d].clone();
                dof.joint = joint_new.get(dof.joint).copied().unwrap_or(usize::MAX);
                dof
            })
            .collect();
        let mut matched_force = vec![false; full_forces.len()];
        for &at in &force_at {
            matched_force[at] = true;
        }
        let forces = full_forces
            .iter()
            .zip(&matched_force)
            .filter(|(_, matched)| !**matched)
            .map(|(f, _)| ForceSlot {
                name: f.name.clone(),
                ports: f
                    .ports
                    .iter()
                    .map(|p| match *p {
                        Port::Body(b) => Port::Body(BodyId(body_new[b.0])),
                        Port::Dof(d) => Port::Dof(DofId(dof_new[d.0])),
                        Port::Ground => Port::Ground,
                    })
                    .collect(),
                element: f.element.clone(),
            })
            .collect();
        self.extend(ModelParts {
            name: self.name.clone(),
            plane: self.plane,
            gravity: self.gravity,
            bodies: new_bodies.iter().map(|&b| full.bodies[b].clone()).collect(),
            joints,
            dofs,
            drives: new_drives.iter().map(|&d| full.drives[d].clone()).collect(),
            forces,
        })
    }
}
