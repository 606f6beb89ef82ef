//! The compiled model: bodies, generalized joints, drives, force elements and options.
//!
//! A [`Model`] is immutable once built. It is what the model file compiles to; everything that
//! changes during a run lives in [`crate::State`].

use crate::drive::{Drive, DriveError};
use crate::force::{ForceSlot, Gravity, Port, PortKind};
use crate::geometry::{Polygon, PolygonError};
use crate::integrate::SimOptions;
use crate::math::Vec2;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Index of a main-system body in [`Model::bodies`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct BodyId(pub usize);

/// Index of a joint coordinate (degree of freedom) of the main system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct DofId(pub usize);

/// Index of a drive in [`Model::drives`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct DriveId(pub usize);

/// The plane of 3-D space the model lives in, named by its (horizontal, vertical) axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Plane {
    /// `u = Y`, `w = Z` (the default).
    #[default]
    YZ,
    /// `u = X`, `w = Z`.
    XZ,
    /// `u = X`, `w = Y`.
    XY,
}

impl Plane {
    /// Maps a planar point `(u, w)` to 3-D `(X, Y, Z)`.
    pub fn to_3d(self, p: Vec2) -> [f64; 3] {
        match self {
            Plane::YZ => [0.0, p.x, p.y],
            Plane::XZ => [p.x, 0.0, p.y],
            Plane::XY => [p.x, p.y, 0.0],
        }
    }

    /// Indices of the 3-D axes that are `u`, `w` and the plane normal.
    pub fn axes(self) -> [usize; 3] {
        match self {
            Plane::YZ => [1, 2, 0],
            Plane::XZ => [0, 2, 1],
            Plane::XY => [0, 1, 2],
        }
    }
}

impl fmt::Display for Plane {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Plane::YZ => "YZ",
            Plane::XZ => "XZ",
            Plane::XY => "XY",
        })
    }
}

/// How a subsystem should treat contacts with a body's outline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceRole {
    /// An external object such as a sleeper or a tamping tine.
    #[default]
    External,
    /// A vertical wall (side of a box).
    VerticalWall,
    /// A horizontal wall (bottom of a box, base).
    HorizontalWall,
}

/// A contact outline attached to a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactSurface {
    /// Counter-clockwise outline in the body frame (m).
    pub outline: Polygon,
    /// Pair type of contacts with this outline.
    pub role: SurfaceRole,
}

/// A rigid body of the main system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// Mass (kg); zero for a massless (fictive) body.
    pub mass: f64,
    /// Moment of inertia about the centre of mass, about the plane normal (kg m^2).
    pub inertia: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vec2,
    /// Optional contact outline.
    pub surface: Option<ContactSurface>,
}

/// The axis of an elementary transformation, in the frame reached so far along the chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ElementaryAxis {
    /// Translation along the local horizontal axis `u`.
    TranslateU,
    /// Translation along the local vertical axis `w`.
    TranslateW,
    /// Rotation about the plane normal.
    Rotate,
}

/// What sets the value of an elementary transformation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Motion {
    /// A constant (m or rad): `tc` / `rc`.
    Constant(f64),
    /// A degree of freedom: `tv` / `rv`.
    Dof(DofId),
    /// A prescribed function of time: `tt` / `rt`.
    Driven(DriveId),
}

/// One elementary transformation of a generalized joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Elementary {
    /// Its axis.
    pub axis: ElementaryAxis,
    /// Its value.
    pub motion: Motion,
}

impl Elementary {
    /// The chain of a body moving freely in the plane (or driven in all three directions):
    /// translation along u, then along w, then rotation about the normal.
    pub fn planar(u: Motion, w: Motion, rotation: Motion) -> Vec<Elementary> {
        vec![
            Elementary {
                axis: ElementaryAxis::TranslateU,
                motion: u,
            },
            Elementary {
                axis: ElementaryAxis::TranslateW,
                motion: w,
            },
            Elementary {
                axis: ElementaryAxis::Rotate,
                motion: rotation,
            },
        ]
    }
}

/// A generalized joint: the child body's frame is the parent's frame (or the base) followed by
/// the chain of elementary transformations, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// Unique name.
    pub name: String,
    /// The parent body, or `None` for the base.
    pub parent: Option<BodyId>,
    /// The child body.
    pub child: BodyId,
    /// The chain, applied left to right.
    pub chain: Vec<Elementary>,
}

/// Whether a degree of freedom is a length or an angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum DofKind {
    /// A translation (m).
    Translation,
    /// A rotation (rad).
    Rotation,
}

/// A joint coordinate of the main system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dof {
    /// Name, `joint[index]` unless the model gave one.
    pub name: String,
    /// The joint it belongs to (index into [`Model::joints`]).
    pub joint: usize,
    /// Length or angle.
    pub kind: DofKind,
    /// Initial value (m or rad).
    pub initial_value: f64,
    /// Initial rate (m/s or rad/s).
    pub initial_rate: f64,
}

/// A named drive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedDrive {
    /// Unique name.
    pub name: String,
    /// The function of time.
    pub drive: Drive,
}

/// Why the parts do not form a valid model. Each variant names the element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelBuildError {
    /// Two bodies, joints, drives or dofs share a name.
    #[error("duplicate {what} name \"{name}\"")]
    DuplicateName {
        /// "body", "joint", "drive" or "force element".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A body's mass or inertia is negative or not finite.
    #[error("body \"{body}\": {field} must be finite and non-negative, got {value}")]
    BadInertia {
        /// Body name.
        body: String,
        /// "mass" or "inertia".
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A body's contact outline is invalid.
    #[error("body \"{body}\": contact polygon: {source}")]
    Outline {
        /// Body name.
        body: String,
        /// What is wrong.
        source: PolygonError,
    },
    /// A body has no joint, or more than one.
    #[error(
        "body \"{body}\" has {count} joints; every body needs exactly one (a single `tc` fixes it)"
    )]
    JointCount {
        /// Body name.
        body: String,
        /// Number of joints whose child it is.
        count: usize,
    },
    /// Joints form a cycle: the topology must be a tree rooted at the base.
    #[error("joint \"{joint}\" closes a loop; the joints must form a tree rooted at the base")]
    Cycle {
        /// A joint on the loop.
        joint: String,
    },
    /// An index points nowhere.
    #[error("{element}: {what} {index} does not exist")]
    BadReference {
        /// Which element refers.
        element: String,
        /// "body", "dof" or "drive".
        what: &'static str,
        /// The index.
        index: usize,
    },
    /// A drive is invalid.
    #[error("drive \"{drive}\": {source}")]
    Drive {
        /// Drive name.
        drive: String,
        /// What is wrong.
        source: DriveError,
    },
    /// A degree of freedom moves no mass: the mass matrix would be singular.
    #[error("degree of freedom \"{dof}\" moves no mass or inertia; the mass matrix is singular")]
    MasslessDof {
        /// Dof name.
        dof: String,
    },
    /// A dof's initial value or rate is not finite.
    #[error("degree of freedom \"{dof}\": initial value and rate must be finite")]
    BadInitial {
        /// Dof name.
        dof: String,
    },
    /// Gravity is not finite.
    #[error("gravity must be finite")]
    BadGravity,
    /// A force element got the wrong number of ports.
    #[error("force element \"{element}\" needs {expected} attachments, got {found}")]
    PortMismatch {
        /// Element name.
        element: String,
        /// Number it needs.
        expected: usize,
        /// Number given.
        found: usize,
    },
    /// A port is of the wrong kind (a body where a dof is needed, or the reverse).
    #[error(
        "force element \"{element}\": attachment {port} is of the wrong kind (body vs degree of freedom)"
    )]
    PortKind {
        /// Element name.
        element: String,
        /// Index of the port.
        port: usize,
    },
}

/// The compiled, immutable model of the main system.
pub struct Model {
    /// Model name.
    pub name: String,
    /// The plane of the model.
    pub plane: Plane,
    /// Gravitational acceleration `(u, w)` (m/s^2); usually `(0, -9.81)`.
    pub gravity: Vec2,
    /// Bodies, ordered so that a parent comes before its children (nbody).
    pub bodies: Vec<Body>,
    /// Joints; `joints[i].child == BodyId(i)` (nbody).
    pub joints: Vec<Joint>,
    /// Degrees of freedom of the main system, in joint order (nq).
    pub dofs: Vec<Dof>,
    /// Drives (ndrive).
    pub drives: Vec<NamedDrive>,
    /// Force elements acting on the main system, gravity first when it is non-zero (nforce).
    pub forces: Vec<ForceSlot>,
    /// Integrator and step options.
    pub options: SimOptions,
}

impl fmt::Debug for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Model")
            .field("name", &self.name)
            .field("bodies", &self.bodies.len())
            .field("dofs", &self.dofs.len())
            .field("forces", &self.forces.len())
            .finish()
    }
}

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
    /// Options.
    pub options: SimOptions,
}

impl Model {
    /// Validates the parts, orders bodies so that parents come first, and renumbers references.
    ///
    /// Checks: unique names, finite non-negative masses, valid outlines, one joint per body, a
    /// tree topology, valid references, valid drives, and that every dof moves some inertia.
    pub fn build(parts: ModelParts) -> Result<Model, ModelBuildError> {
        let ModelParts {
            name,
            plane,
            gravity,
            bodies,
            joints,
            dofs,
            drives,
            forces,
            options,
        } = parts;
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
        for b in &bodies {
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
        for d in &drives {
            d.drive
                .validate()
                .map_err(|source| ModelBuildError::Drive {
                    drive: d.name.clone(),
                    source,
                })?;
        }
        for d in &dofs {
            if !d.initial_value.is_finite() || !d.initial_rate.is_finite() {
                return Err(ModelBuildError::BadInitial {
                    dof: d.name.clone(),
                });
            }
        }
        // one joint per body, references in range
        let nb = bodies.len();
        let mut joint_of = vec![None; nb];
        let mut count = vec![0usize; nb];
        for (ji, j) in joints.iter().enumerate() {
            let check_body = |b: BodyId| {
                if b.0 >= nb {
                    Err(ModelBuildError::BadReference {
                        element: format!("joint \"{}\"", j.name),
                        what: "body",
                        index: b.0,
                    })
                } else {
                    Ok(())
                }
            };
            check_body(j.child)?;
            if let Some(p) = j.parent {
                check_body(p)?;
            }
            for e in &j.chain {
                match e.motion {
                    Motion::Dof(d) if d.0 >= dofs.len() => {
                        return Err(ModelBuildError::BadReference {
                            element: format!("joint \"{}\"", j.name),
                            what: "dof",
                            index: d.0,
                        });
                    }
                    Motion::Driven(d) if d.0 >= drives.len() => {
                        return Err(ModelBuildError::BadReference {
                            element: format!("joint \"{}\"", j.name),
                            what: "drive",
                            index: d.0,
                        });
                    }
                    _ => {}
                }
            }
            count[j.child.0] += 1;
            joint_of[j.child.0] = Some(ji);
        }
        for (b, &c) in count.iter().enumerate() {
            if c != 1 {
                return Err(ModelBuildError::JointCount {
                    body: bodies[b].name.clone(),
                    count: c,
                });
            }
        }
        // topological order: parents first (depth-first from the base)
        let mut order = Vec::with_capacity(nb);
        let mut placed = vec![false; nb];
        while order.len() < nb {
            let before = order.len();
            for b in 0..nb {
                if placed[b] {
                    continue;
                }
                let j = &joints[joint_of[b].unwrap()];
                if j.parent.is_none_or(|p| placed[p.0]) {
                    placed[b] = true;
                    order.push(b);
                }
            }
            if order.len() == before {
                let stuck = (0..nb).find(|&b| !placed[b]).unwrap();
                return Err(ModelBuildError::Cycle {
                    joint: joints[joint_of[stuck].unwrap()].name.clone(),
                });
            }
        }
        let mut new_index = vec![0usize; nb];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        let remap = |b: BodyId| BodyId(new_index[b.0]);
        let mut new_bodies = Vec::with_capacity(nb);
        let mut new_joints = Vec::with_capacity(nb);
        for &old in &order {
            new_bodies.push(bodies[old].clone());
            let mut j = joints[joint_of[old].unwrap()].clone();
            j.child = remap(j.child);
            j.parent = j.parent.map(remap);
            new_joints.push(j);
        }
        // dofs are renumbered in joint (tree) order so that a body's coordinates are contiguous
        let mut dof_new = vec![usize::MAX; dofs.len()];
        let mut new_dofs = Vec::with_capacity(dofs.len());
        for (ji, j) in new_joints.iter_mut().enumerate() {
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
        let mut forces = forces;
        for f in &mut forces {
            let kinds = f.element.port_kinds();
            if kinds.len() != f.ports.len() {
                return Err(ModelBuildError::PortMismatch {
                    element: f.name.clone(),
                    expected: kinds.len(),
                    found: f.ports.len(),
                });
            }
            for (i, (p, k)) in f.ports.iter_mut().zip(kinds).enumerate() {
                match (p, k) {
                    (Port::Body(b), PortKind::Body) => {
                        if b.0 >= nb {
                            return Err(ModelBuildError::BadReference {
                                element: format!("force element \"{}\"", f.name),
                                what: "body",
                                index: b.0,
                            });
                        }
                        *b = remap(*b);
                    }
                    (Port::Ground, PortKind::Body) => {}
                    (Port::Dof(d), PortKind::Dof) => {
                        if d.0 >= dofs.len() {
                            return Err(ModelBuildError::BadReference {
                                element: format!("force element \"{}\"", f.name),
                                what: "dof",
                                index: d.0,
                            });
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
        }
        if gravity != Vec2::zeros() {
            let massive: Vec<usize> = (0..nb).filter(|&b| new_bodies[b].mass > 0.0).collect();
            if !massive.is_empty() {
                let masses = massive.iter().map(|&b| new_bodies[b].mass).collect();
                forces.insert(
                    0,
                    ForceSlot {
                        name: "gravity".into(),
                        ports: massive.iter().map(|&b| Port::Body(BodyId(b))).collect(),
                        element: Box::new(Gravity::new(gravity, masses)),
                    },
                );
            }
        }
        let model = Model {
            name,
            plane,
            gravity,
            bodies: new_bodies,
            joints: new_joints,
            dofs: new_dofs,
            drives,
            forces,
            options,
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

    /// Number of main-system degrees of freedom.
    pub fn nq(&self) -> usize {
        self.dofs.len()
    }

    /// Looks a body up by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(BodyId)
    }

    /// Looks a dof up by name.
    pub fn dof_id(&self, name: &str) -> Option<DofId> {
        self.dofs.iter().position(|d| d.name == name).map(DofId)
    }

    /// True when the body's motion has no degree of freedom (fixed or fully driven).
    pub fn is_prescribed(&self, body: BodyId) -> bool {
        let mut b = Some(body);
        while let Some(id) = b {
            let j = &self.joints[id.0];
            if j.chain.iter().any(|e| matches!(e.motion, Motion::Dof(_))) {
                return false;
            }
            b = j.parent;
        }
        true
    }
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
