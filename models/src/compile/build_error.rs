//! Errors of the core's own checks ([`mbs_core::Model::build`]), mapped back to the element
//! of the file that caused them.

use super::Compiler;
use crate::error::ModelError;
use crate::schema::ChainElement;
use crate::source::ElemPath;
use mbs_core::ModelBuildError;

impl Compiler<'_> {
    // maps a core build error back to the element that caused it
    pub(super) fn build_error(&self, e: ModelBuildError, dof_path: &[ElemPath]) -> ModelError {
        let root = ElemPath::root();
        let body = |name: &str| {
            self.bodies
                .iter()
                .find(|b| b.def.name == name)
                .map_or_else(|| root.clone(), |b| b.path.clone())
        };
        let joint = |name: &str| {
            self.joints
                .iter()
                .find(|j| j.def.name == name)
                .map_or_else(|| root.clone(), |j| j.path.clone())
        };
        let dof = |name: &str| {
            // the dof list is in declaration order, like dof_path
            let mut k = 0;
            for j in &self.joints {
                for (c, el) in j.def.chain.iter().enumerate() {
                    let declared = match el {
                        ChainElement::Tv { dof, .. } | ChainElement::Rv { dof, .. } => Some(
                            dof.clone()
                                .unwrap_or_else(|| format!("{}[{c}]", j.def.name)),
                        ),
                        _ => None,
                    };
                    if let Some(d) = declared {
                        if d == name {
                            return dof_path.get(k).cloned().unwrap_or_else(|| root.clone());
                        }
                        k += 1;
                    }
                }
            }
            root.clone()
        };
        let force = |name: &str| {
            self.file
                .forces
                .iter()
                .position(|f| f.name == name)
                .map_or_else(|| root.clone(), |i| root.clone().key("forces").index(i))
        };
        let drive = |name: &str| {
            self.file
                .drives
                .iter()
                .position(|d| d.name == name)
                .map_or_else(|| root.clone(), |i| root.clone().key("drives").index(i))
        };
        let message = e.to_string();
        match e {
            ModelBuildError::MasslessDof { dof: d } => ModelError::MasslessDof {
                at: self.at(&dof(&d)),
                dof: d,
            },
            ModelBuildError::Outline { body: b, source } => ModelError::Outline {
                at: self.at(&body(&b).key("outline")),
                error: source,
            },
            ModelBuildError::Drive { drive: d, source } => ModelError::Drive {
                at: self.at(&drive(&d)),
                error: source,
            },
            ModelBuildError::JointCount { body: b, count } => ModelError::JointCount {
                at: self.at(&body(&b)),
                body: b,
                count,
                first_line: 0,
            },
            ModelBuildError::Cycle { joint: j } => ModelError::Cycle {
                at: self.at(&joint(&j)),
                joint: j,
                cycle: Vec::new(),
            },
            other => {
                let path = match &other {
                    ModelBuildError::BadInertia { body: b, field, .. } => body(b).key(field),
                    ModelBuildError::BadInitial { dof: d } => dof(d),
                    ModelBuildError::BadGravity => root.clone().key("model").key("gravity"),
                    ModelBuildError::PortMismatch { element, .. } => force(element).key("attach"),
                    ModelBuildError::PortKind { element, port } => {
                        force(element).key("attach").index(*port)
                    }
                    ModelBuildError::DuplicateName { what, name } => match *what {
                        "body" => body(name),
                        "joint" => joint(name),
                        "drive" => drive(name),
                        "dof" => dof(name),
                        _ => force(name),
                    },
                    _ => root.clone(),
                };
                ModelError::Build {
                    at: self.at(&path),
                    message,
                }
            }
        }
    }
}
