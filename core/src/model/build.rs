//! Building a model from its parts: validation, the tree order of bodies, the numbering of
//! dofs and ports, and gravity.

use super::*;
use crate::force::{Gravity, Port, PortKind};
use crate::geometry::Polygon;

/// The parts of a model before validation; see [`Model::build`].
#[derive(Default)]
pub struct ModelParts {
    /// Model name.
    pub name: String,
    /// Plane.
    pub plane: Plane,
    /// Gravity `(u, w)` (m/s^2).
    pub gravity: Vec2,
    /// Bodies in any order.
    pub bodies: Vec<Body>,
    /// Joints in any order; `child` and `parent` index `bodies`.
    pub joints: Vec<Joint>,
    /// Dofs; `Motion::Dof` indexes this list, `Dof::joint` indexes `joints`.
    pub dofs: Vec<Dof>,
    /// Drives.
    pub drives: Vec<NamedDrive>,
    /// Force elements; their ports index `bodies` and `dofs` as given here. Gravity is added by
    /// [`Model::build`] and must not be listed.
    pub forces: Vec<ForceSlot>,
}

impl Model {
    /// Validates the parts, orders bodies so that parents come first, and renumbers references.
    ///
    /// Checks: unique names, finite non-negative masses, valid outlines, one joint per body, a
    /// tree topology, valid references, valid drives, and that every dof moves some inertia.
    pub fn build(parts: ModelParts) -> Result<Model, ModelBuildError> {
        Self::build_after(parts, 0)
    }

    // `build`, with the first `kept` bodies (already in tree order, each joined to the base
    // or to an earlier one) kept in their places and the others ordered after them
    fn build_after(parts: ModelParts, kept: usize) -> Result<Model, ModelBuildError> {
        let ModelParts {
            name,
            plane,
            gravity,
            bodies,
            joints,
            dofs,
            drives,
            mut forces,
        } = parts;
        check_values(&gravity, &bodies, &joints, &dofs, &drives, &forces)?;
        let joint_of = joint_of_each_body(&bodies, &joints, &dofs, &drives)?;
        let order = tree_order(&bodies, &joints, &joint_of, kept)?;
        let nb = bodies.len();
        let mut new_index = vec![0usize; nb];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        let remap = |b: BodyId| BodyId(new_index[b.0]);
        let mut new_bodies = Vec::with_capacity(nb);
        let mut new_joints = Vec::with_capacity(nb);
        for &old in &order {
            new_bodies.push(bodies[old].clone());
            let mut j = joints[joint_of[old]].clone();
            j.child = remap(j.child);
            j.parent = j.parent.map(remap);
            new_joints.push(j);
        }
        let (new_dofs, dof_new) = number_dofs(&mut new_joints, &dofs)?;
        for f in &mut forces {
            attach_ports(f, nb, dofs.len(), &remap, &dof_new)?;
        }
        add_gravity(gravity, &new_bodies, &mut forces);
        let model = Model {
            name,
            plane,
            gravity,
            bodies: new_bodies,
            joints: new_joints,
            dofs: new_dofs,
            drives,
            forces,
        };
        for b in &model.bodies {
            if let Some(s) = &b.surface {
                // re-validate: outlines may have been built unchecked
                Polygon::new(s.outline.vertices().to_vec()).map_err(|source| {
                    ModelBuildError::Outline {
                        body: b.name.clone(),
                        source,
                    }
                })?;
            }
        }
        crate::kinematics::check_dofs_have_inertia(&model)?;
        Ok(model)
    }

    /// This model with more bodies, joints, dofs, drives and force elements after its own
    /// (sleepers and tools placed on a settled medium). `more` is numbered as if appended to
    /// this model's lists: its `BodyId(nbody + k)` is its `k`-th body, a reference below
    /// `nbody` is one of this model's bodies (already ordered), and likewise for dofs and
    /// drives. Everything this model has keeps its index, so its state carries over
    /// ([`Model::extends`]); gravity covers the new bodies too.
    pub fn extend(&self, more: ModelParts) -> Result<Model, ModelBuildError> {
        let mut forces: Vec<ForceSlot> = self
            .forces
            .iter()
            .filter(|f| !(f.name == "gravity" && f.element.kind() == "gravity"))
            .cloned()
            .collect();
        forces.extend(more.forces);
        let parts = ModelParts {
            name: self.name.clone(),
            plane: self.plane,
            gravity: self.gravity,
            bodies: self.bodies.iter().cloned().chain(more.bodies).collect(),
            joints: self.joints.iter().cloned().chain(more.joints).collect(),
            dofs: self.dofs.iter().cloned().chain(more.dofs).collect(),
            drives: self.drives.iter().cloned().chain(more.drives).collect(),
            forces,
        };
        Self::build_after(parts, self.bodies.len())
    }

    /// `Ok` when this model extends `old`: the same bodies, joints, dofs and drives at the same
    /// indices, and force elements of the same names and state sizes first (gravity aside,
    /// which holds no state), so that a state of `old` grows into a state of this model.
    /// Otherwise the first difference, in words.
    pub fn extends(&self, old: &Model) -> Result<(), String> {
        let prefix = |what: &str, n_old: usize, n_new: usize, same: &dyn Fn(usize) -> bool| {
            if n_new < n_old {
                return Err(format!(
                    "the new model has fewer {what} ({n_new} < {n_old})"
                ));
            }
            match (0..n_old).find(|&i| !same(i)) {
                Some(i) => Err(format!("{what} {i} differs from the old model's")),
                None => Ok(()),
            }
        };
        prefix("bodies", old.bodies.len(), self.bodies.len(), &|i| {
            self.bodies[i] == old.bodies[i]
        })?;
        prefix("joints", old.joints.len(), self.joints.len(), &|i| {
            self.joints[i] == old.joints[i]
        })?;
        prefix("dofs", old.dofs.len(), self.dofs.len(), &|i| {
            self.dofs[i] == old.dofs[i]
        })?;
        prefix("drives", old.drives.len(), self.drives.len(), &|i| {
            self.drives[i] == old.drives[i]
        })?;
        let stateful = |m: &Model| -> Vec<(String, usize)> {
            m.forces
                .iter()
                .filter(|f| f.element.n_state() > 0)
                .map(|f| (f.name.clone(), f.element.n_state()))
                .collect()
        };
        let (old_f, new_f) = (stateful(old), stateful(self));
        prefix(
            "force elements with a state",
            old_f.len(),
            new_f.len(),
            &|i| old_f[i] == new_f[i],
        )
    }
}

// the values every part must have: finite gravity, unique names, finite non-negative masses,
// valid drives, finite initial values
fn check_values(
    gravity: &Vec2,
    bodies: &[Body],
    joints: &[Joint],
    dofs: &[Dof],
    drives: &[NamedDrive],
    forces: &[ForceSlot],
) -> Result<(), ModelBuildError> {
    if !gravity.x.is_finite() || !gravity.y.is_finite() {
        return Err(ModelBuildError::BadGravity);
    }
    unique(bodies.iter().map(|b| b.name.as_str()), "body")?;
    unique(joints.iter().map(|j| j.name.as_str()), "joint")?;
    unique(drives.iter().map(|d| d.name.as_str()), "drive")?;
    unique(
        forces
            .iter()
            .map(|f| f.name.as_str())
            .chain(std::iter::once("gravity")),
        "force element",
    )?;
    for b in bodies {
        for (field, value) in [("mass", b.mass), ("inertia", b.inertia)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ModelBuildError::BadInertia {
                    body: b.name.clone(),
                    field,
                    value,
                });
            }
        }
    }
    for d in drives {
        d.drive
            .validate()
            .map_err(|source| ModelBuildError::Drive {
                drive: d.name.clone(),
                source,
            })?;
    }
    for d in dofs {
        if !d.initial_value.is_finite() || !d.initial_rate.is_finite() {
            return Err(ModelBuildError::BadInitial {
                dof: d.name.clone(),
            });
        }
    }
    Ok(())
}

// the joint of each body (exactly one), with every reference of the joints in range
fn joint_of_each_body(
    bodies: &[Body],
    joints: &[Joint],
    dofs: &[Dof],
    drives: &[NamedDrive],
) -> Result<Vec<usize>, ModelBuildError> {
    let nb = bodies.len();
    let mut joint_of = vec![usize::MAX; nb];
    let mut count = vec![0usize; nb];
    for (ji, j) in joints.iter().enumerate() {
        let bad = |what: &'static str, index: usize| ModelBuildError::BadReference {
            element: format!("joint \"{}\"", j.name),
            what,
            index,
        };
        if j.child.0 >= nb {
            return Err(bad("body", j.child.0));
        }
        if let Some(p) = j.parent
            && p.0 >= nb
        {
            return Err(bad("body", p.0));
        }
        for e in &j.chain {
            match e.motion {
                Motion::Dof(d) if d.0 >= dofs.len() => return Err(bad("dof", d.0)),
                Motion::Driven(d) if d.0 >= drives.len() => return Err(bad("drive", d.0)),
                _ => {}
            }
        }
        count[j.child.0] += 1;
        joint_of[j.child.0] = ji;
    }
    for (b, &c) in count.iter().enumerate() {
        if c != 1 {
            return Err(ModelBuildError::JointCount {
                body: bodies[b].name.clone(),
                count: c,
            });
        }
    }
    Ok(joint_of)
}

// topological order, parents first: the first `kept` bodies as they are, then the others in
// rounds (every body whose parent is placed, in index order, each round)
fn tree_order(
    bodies: &[Body],
    joints: &[Joint],
    joint_of: &[usize],
    kept: usize,
) -> Result<Vec<usize>, ModelBuildError> {
    let nb = bodies.len();
    let mut order: Vec<usize> = (0..kept).collect();
    let mut placed = vec![false; nb];
    placed[..kept].fill(true);
    while order.len() < nb {
        let before = order.len();
        for b in kept..nb {
            if placed[b] {
                continue;
            }
            let j = &joints[joint_of[b]];
            if j.parent.is_none_or(|p| placed[p.0]) {
                placed[b] = true;
                order.push(b);
            }
        }
        if order.len() == before {
            let stuck = (0..nb).find(|&b| !placed[b]).unwrap_or(0);
            return Err(ModelBuildError::Cycle {
                joint: joints[joint_of[stuck]].name.clone(),
            });
        }
    }
    Ok(order)
}

// dofs renumbered in joint (tree) order, so that a body's coordinates are contiguous; the
// new number of each old dof
fn number_dofs(
    joints: &mut [Joint],
    dofs: &[Dof],
) -> Result<(Vec<Dof>, Vec<usize>), ModelBuildError> {
    let mut dof_new = vec![usize::MAX; dofs.len()];
    let mut new_dofs = Vec::with_capacity(dofs.len());
    for (ji, j) in joints.iter_mut().enumerate() {
        for e in &mut j.chain {
            if let Motion::Dof(d) = e.motion {
                if dof_new[d.0] != usize::MAX {
                    return Err(ModelBuildError::DuplicateName {
                        what: "dof",
                        name: dofs[d.0].name.clone(),
                    });
                }
                dof_new[d.0] = new_dofs.len();
                let mut dof = dofs[d.0].clone();
                dof.joint = ji;
                dof.kind = match e.axis {
                    ElementaryAxis::Rotate => DofKind::Rotation,
                    _ => DofKind::Translation,
                };
                new_dofs.push(dof);
                e.motion = Motion::Dof(DofId(dof_new[d.0]));
            }
        }
    }
    if let Some(unused) = dof_new.iter().position(|&d| d == usize::MAX) {
        return Err(ModelBuildError::BadReference {
            element: format!("dof \"{}\"", dofs[unused].name),
            what: "dof",
            index: unused,
        });
    }
    unique(new_dofs.iter().map(|d| d.name.as_str()), "dof")?;
    Ok((new_dofs, dof_new))
}

// checks a force element's ports against the kinds it expects and renumbers them
fn attach_ports(
    f: &mut ForceSlot,
    nbody: usize,
    ndof: usize,
    remap: &dyn Fn(BodyId) -> BodyId,
    dof_new: &[usize],
) -> Result<(), ModelBuildError> {
    let kinds = f.element.port_kinds();
    if kinds.len() != f.ports.len() {
        return Err(ModelBuildError::PortMismatch {
            element: f.name.clone(),
            expected: kinds.len(),
            found: f.ports.len(),
        });
    }
    let bad = |what: &'static str, index: usize| ModelBuildError::BadReference {
        element: format!("force element \"{}\"", f.name),
        what,
        index,
    };
    for (i, (p, k)) in f.ports.iter_mut().zip(kinds).enumerate() {
        match (p, k) {
            (Port::Body(b), PortKind::Body) => {
                if b.0 >= nbody {
                    return Err(bad("body", b.0));
                }
                *b = remap(*b);
            }
            (Port::Ground, PortKind::Body) => {}
            (Port::Dof(d), PortKind::Dof) => {
                if d.0 >= ndof {
                    return Err(bad("dof", d.0));
                }
                *d = DofId(dof_new[d.0]);
            }
            _ => {
                return Err(ModelBuildError::PortKind {
                    element: f.name.clone(),
                    port: i,
                });
            }
        }
    }
    Ok(())
}

// gravity, first among the force elements, on every body with mass
fn add_gravity(gravity: Vec2, bodies: &[Body], forces: &mut Vec<ForceSlot>) {
    if gravity == Vec2::zeros() {
        return;
    }
    let massive: Vec<usize> = (0..bodies.len())
        .filter(|&b| bodies[b].mass > 0.0)
        .collect();
    if massive.is_empty() {
        return;
    }
    let masses = massive.iter().map(|&b| bodies[b].mass).collect();
    forces.insert(
        0,
        ForceSlot {
            name: "gravity".into(),
            ports: massive.iter().map(|&b| Port::Body(BodyId(b))).collect(),
            element: std::sync::Arc::new(Gravity::new(gravity, masses)),
        },
    );
}

fn unique<'a>(
    names: impl Iterator<Item = &'a str>,
    what: &'static str,
) -> Result<(), ModelBuildError> {
    let mut seen = std::collections::HashSet::new();
    for n in names {
        if !seen.insert(n) {
            return Err(ModelBuildError::DuplicateName {
                what,
                name: n.to_string(),
            });
        }
    }
    Ok(())
}
