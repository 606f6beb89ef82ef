//! Joints: each places one body relative to its parent by a chain of elementary
//! transformations, whose `tv` and `rv` elements declare the degrees of freedom. The joints
//! must form a tree rooted at the base.

use super::{Compiler, Entry};
use crate::error::ModelError;
use crate::limits::coordinate_error;
use crate::schema::{Axis, ChainElement, JointDef};
use crate::source::ElemPath;
use mbs_core::{BodyId, Dof, DofId, DofKind, DriveId, Elementary, ElementaryAxis, Joint, Motion};
use std::collections::HashMap;

/// The degrees of freedom declared so far, in declaration order, with the chain element that
/// declares each.
#[derive(Default)]
pub(super) struct DofTable {
    /// The dofs.
    pub(super) dofs: Vec<Dof>,
    /// The index of each dof name.
    pub(super) index: HashMap<String, usize>,
    /// The chain element that declares each dof.
    pub(super) path: Vec<ElemPath>,
}

// where a chain element is: one of the chain in the file, or the whole URDF joint
struct ElementAt<'e> {
    joint: &'e Entry<JointDef>,
    // the joint's index
    ji: usize,
    // the element's index in the chain
    k: usize,
    path: ElemPath,
}

impl Compiler<'_> {
    // the joints of the file and the URDF includes, and the dofs their chains declare
    pub(super) fn joints(
        &self,
        body_index: &HashMap<String, usize>,
        drive_index: &HashMap<String, usize>,
    ) -> Result<(Vec<Joint>, DofTable), ModelError> {
        self.check_unique(
            "joint",
            self.joints
                .iter()
                .map(|e| (e.def.name.as_str(), self.name_path(&e.path, e.from_file))),
        )?;
        let mut joint_of_body: Vec<Option<usize>> = vec![None; self.bodies.len()];
        let mut joints = Vec::with_capacity(self.joints.len());
        let mut dofs = DofTable::default();
        for (ji, e) in self.joints.iter().enumerate() {
            let (parent, child) = self.joint_ends(e, body_index, &joint_of_body)?;
            joint_of_body[child] = Some(ji);
            if e.from_file && e.def.chain.is_empty() {
                return Err(self.invalid(
                    &e.path.clone().key("chain"),
                    "the chain is empty: give the joint at least one element (`[{ tc = \"u\", value = 0.0 }]` fixes the body at its parent's frame)",
                ));
            }
            let mut chain = Vec::with_capacity(e.def.chain.len());
            for (k, el) in e.def.chain.iter().enumerate() {
                let path = if e.from_file {
                    e.path.clone().key("chain").index(k)
                } else {
                    e.path.clone()
                };
                let at = ElementAt {
                    joint: e,
                    ji,
                    k,
                    path,
                };
                chain.push(self.elementary(el, &at, drive_index, &mut dofs)?);
            }
            joints.push(Joint {
                name: e.def.name.clone(),
                parent: parent.map(BodyId),
                child: BodyId(child),
                chain,
            });
        }
        self.check_tree(&joints, &joint_of_body)?;
        Ok((joints, dofs))
    }

    // the parent (`None` for the base) and the child of a joint; a child has one joint
    fn joint_ends(
        &self,
        e: &Entry<JointDef>,
        body_index: &HashMap<String, usize>,
        joint_of_body: &[Option<usize>],
    ) -> Result<(Option<usize>, usize), ModelError> {
        let j = &e.def;
        let known_bodies = || self.bodies.iter().map(|e| e.def.name.clone());
        let body_path = if e.from_file {
            e.path.clone().key("body")
        } else {
            e.path.clone()
        };
        let child = *body_index
            .get(&j.body)
            .ok_or_else(|| self.unknown(&body_path, "body", &j.body, known_bodies()))?;
        let parent_path = self.parent_path(e);
        let parent = if j.parent == "base" {
            None
        } else {
            Some(*body_index.get(&j.parent).ok_or_else(|| {
                self.unknown(&parent_path, "parent body", &j.parent, known_bodies())
            })?)
        };
        if parent == Some(child) {
            return Err(ModelError::Cycle {
                at: self.at(&parent_path),
                joint: j.name.clone(),
                cycle: vec![j.body.clone(), j.body.clone()],
            });
        }
        if let Some(first) = joint_of_body[child] {
            return Err(ModelError::JointCount {
                at: self.at(&body_path),
                body: j.body.clone(),
                count: 1,
                first_line: self.src.line_of(&self.joints[first].path),
            });
        }
        Ok((parent, child))
    }

    // one element of a chain, its values checked and its dof or drive resolved
    fn elementary(
        &self,
        el: &ChainElement,
        at: &ElementAt<'_>,
        drive_index: &HashMap<String, usize>,
        dofs: &mut DofTable,
    ) -> Result<Elementary, ModelError> {
        let translate = |a: &Axis| match a {
            Axis::U => ElementaryAxis::TranslateU,
            Axis::W => ElementaryAxis::TranslateW,
        };
        let finite = |x: f64, key: &str, unit: &str| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(self.invalid(
                    &at.path.clone().key(key),
                    format!("`{key}` must be finite ({unit}), got {x}"),
                ))
            }
        };
        let length = |x: f64, key: &str| match coordinate_error(x) {
            None => Ok(()),
            Some(m) => Err(self.invalid(&at.path.clone().key(key), format!("`{key}` {m} m"))),
        };
        let drive_ref = |name: &str| {
            drive_index.get(name).map(|&d| DriveId(d)).ok_or_else(|| {
                self.unknown(
                    &at.path.clone().key("drive"),
                    "drive",
                    name,
                    self.file.drives.iter().map(|d| d.name.clone()),
                )
            })
        };
        Ok(match el {
            ChainElement::Tc { axis, value } => {
                finite(*value, "value", "m")?;
                length(*value, "value")?;
                Elementary {
                    axis: translate(axis),
                    motion: Motion::Constant(*value),
                }
            }
            ChainElement::Rc { angle } => {
                if !angle.is_finite() {
                    return Err(self.invalid(&at.path, "the angle must be finite (rad)"));
                }
                Elementary {
                    axis: ElementaryAxis::Rotate,
                    motion: Motion::Constant(*angle),
                }
            }
            ChainElement::Tv {
                axis,
                dof,
                initial,
                rate,
            } => {
                finite(*initial, "initial", "m")?;
                length(*initial, "initial")?;
                finite(*rate, "rate", "m/s")?;
                let id = self.declare_dof(dofs, at, dof, *initial, *rate, DofKind::Translation)?;
                Elementary {
                    axis: translate(axis),
                    motion: Motion::Dof(id),
                }
            }
            ChainElement::Rv { dof, initial, rate } => {
                finite(*initial, "initial", "rad")?;
                finite(*rate, "rate", "rad/s")?;
                let id = self.declare_dof(dofs, at, dof, *initial, *rate, DofKind::Rotation)?;
                Elementary {
                    axis: ElementaryAxis::Rotate,
                    motion: Motion::Dof(id),
                }
            }
            ChainElement::Tt { axis, drive } => Elementary {
                axis: translate(axis),
                motion: Motion::Driven(drive_ref(drive)?),
            },
            ChainElement::Rt { drive } => Elementary {
                axis: ElementaryAxis::Rotate,
                motion: Motion::Driven(drive_ref(drive)?),
            },
        })
    }

    // a new dof, named `joint[k]` unless the element names it; names are unique
    fn declare_dof(
        &self,
        dofs: &mut DofTable,
        at: &ElementAt<'_>,
        name: &Option<String>,
        initial: f64,
        rate: f64,
        kind: DofKind,
    ) -> Result<DofId, ModelError> {
        let name = name
            .clone()
            .unwrap_or_else(|| format!("{}[{}]", at.joint.def.name, at.k));
        if let Some(&first) = dofs.index.get(&name) {
            return Err(ModelError::DuplicateName {
                at: self.at(&at.path),
                what: "dof",
                name,
                first_line: self.src.line_of(&dofs.path[first]),
            });
        }
        let id = dofs.dofs.len();
        dofs.index.insert(name.clone(), id);
        dofs.path.push(at.path.clone());
        dofs.dofs.push(Dof {
            name,
            joint: at.ji,
            kind,
            initial_value: initial,
            initial_rate: rate,
        });
        Ok(DofId(id))
    }

    // every body has a joint, and following parents from any body reaches the base
    fn check_tree(
        &self,
        joints: &[Joint],
        joint_of_body: &[Option<usize>],
    ) -> Result<(), ModelError> {
        if let Some(b) = joint_of_body.iter().position(Option::is_none) {
            return Err(ModelError::JointCount {
                at: self.at(&self.bodies[b].path),
                body: self.bodies[b].def.name.clone(),
                count: 0,
                first_line: 0,
            });
        }
        let name = |i: usize| self.bodies[i].def.name.clone();
        for start in 0..joint_of_body.len() {
            let mut seen = vec![start];
            let mut b = start;
            while let Some(p) = joint_of_body[b].and_then(|j| joints[j].parent) {
                if p.0 == start {
                    let je = &self.joints[joint_of_body[start].unwrap_or(0)];
                    let mut cycle: Vec<String> = seen.iter().map(|&i| name(i)).collect();
                    cycle.push(name(start));
                    return Err(ModelError::Cycle {
                        at: self.at(&self.parent_path(je)),
                        joint: je.def.name.clone(),
                        cycle,
                    });
                }
                if seen.contains(&p.0) {
                    // a loop further up; it is reported when its own body is the start
                    break;
                }
                seen.push(p.0);
                b = p.0;
            }
        }
        Ok(())
    }
}
