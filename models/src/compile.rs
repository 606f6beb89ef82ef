//! `schema -> compile -> mbs_core::Model`: names are resolved, values checked, URDF includes
//! imported, and every failure is located in the file.

use crate::error::{Location, ModelError};
use crate::loaded::{LoadOptions, LoadedModel, OutputOptions, RawSection};
use crate::plugin;
use crate::schema::{
    Attach, Axis, BodyDampingDef, BodyDef, BodyForceDef, ChainElement, ForceDef, ForceKind,
    IntegratorSection, JointDef, JointSpringDamperDef, ModelFile, PluginDef, PointSpringDamperDef,
};
use crate::source::{ElemPath, Source};
use crate::urdf::{self, ImportOptions, ImportedRobot};
use mbs_core::drive::DriveError;
use mbs_core::force::{BodyDamping, BodyForce, JointSpringDamper, PointSpringDamper};
use mbs_core::integrate::{AdaptiveOptions, NewtonOptions};
use mbs_core::math::Vec2;
use mbs_core::{
    Body, BodyId, ContactSurface, Dof, DofId, DofKind, Drive, DriveId, Elementary, ElementaryAxis,
    ForceElement, ForceSlot, Joint, Method, Model, ModelBuildError, ModelParts, Motion, NamedDrive,
    Polygon, Port, PortKind, SimOptions,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Safety factor of the automatic explicit step of a model with a `[ballast]` section that
/// gives neither `step` nor `auto_step` (dimensionless; docs/integrator-study.md).
pub const GRANULAR_AUTO_STEP: f64 = 0.5;

/// Reads and loads a model file with default options.
pub fn load(path: &Path) -> Result<LoadedModel, ModelError> {
    load_with(path, &LoadOptions::default())
}

/// Reads and loads a model file.
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<LoadedModel, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        at: Location {
            file: Arc::from(path),
            line: 1,
            column: 1,
            path: String::new(),
        },
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    load_str(&text, path, options)
}

/// Parses the text of a model file, without compiling it.
pub fn parse_str(text: &str, path: &Path) -> Result<ModelFile, ModelError> {
    let src = Source::parse(text, path)?;
    parse_source(&src)
}

fn parse_source(src: &Source) -> Result<ModelFile, ModelError> {
    src.check_version()?;
    let de = toml::Deserializer::parse(&src.text).map_err(|e| ModelError::Syntax {
        at: src.locate(&ElemPath::root()),
        message: e.message().to_string(),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        // serde reads a force element whole: its error is located by reading it again
        let mut segs = e.path().iter();
        if let (
            Some(serde_path_to_error::Segment::Map { key }),
            Some(serde_path_to_error::Segment::Seq { index }),
        ) = (segs.next(), segs.next())
            && key == "forces"
            && let Some(located) = crate::schema::located_force_error(src, *index)
        {
            return located;
        }
        src.serde_error(e.path(), e.inner(), &ElemPath::root())
    })
}

/// Loads a model from its text; `path` names it in messages and anchors relative paths (URDF
/// files, plugin libraries).
pub fn load_str(text: &str, path: &Path, options: &LoadOptions) -> Result<LoadedModel, ModelError> {
    let src = Arc::new(Source::parse(text, path)?);
    let file = parse_source(&src)?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("."));
    let ballast_setup = match &file.ballast {
        Some(table) => Some(crate::ballast::resolve(&src, table, &dir)?),
        None => None,
    };
    let mut c = Compiler {
        src: &src,
        file: &file,
        dir,
        options,
        bodies: Vec::new(),
        joints: Vec::new(),
        plugins: mbs_plugin_host::PluginRegistry::new(),
        ballast: ballast_setup.as_ref().map(|b| &b.params),
    };
    let (model, imported, output) = c.compile()?;
    let ballast = file.ballast.as_ref().map(|table| {
        let p = ElemPath::root().key("ballast");
        let at = src.locate(&p);
        let span = src.key_span(&p).unwrap_or(0..0);
        RawSection {
            table: table.clone(),
            file: path.to_path_buf(),
            line: at.line,
            column: at.column,
            span,
            source: src.clone(),
        }
    });
    Ok(LoadedModel {
        model: Arc::new(model),
        file,
        imported,
        ballast,
        ballast_setup,
        output,
        source_path: path.to_path_buf(),
    })
}

// a body or joint with the path that locates it (in the file or in a URDF include)
struct Entry<T> {
    def: T,
    path: ElemPath,
    // where a reference to the parent is written (joints only)
    from_file: bool,
}

struct Compiler<'a> {
    src: &'a Source,
    file: &'a ModelFile,
    dir: PathBuf,
    options: &'a LoadOptions,
    bodies: Vec<Entry<BodyDef>>,
    joints: Vec<Entry<JointDef>>,
    // plugin libraries loaded for this model (elements keep their own library alive)
    plugins: mbs_plugin_host::PluginRegistry,
    // the ballast parameters, whose box joins the main system
    ballast: Option<&'a mbs_ballast::BallastParams>,
}

// the structure of the model (everything but forces), with name tables
struct Structure {
    parts: ModelParts,
    body_index: HashMap<String, usize>,
    dof_index: HashMap<String, usize>,
    drive_index: HashMap<String, usize>,
    // the chain element that declares each dof
    dof_path: Vec<ElemPath>,
}

fn finite2(v: [f64; 2]) -> bool {
    v[0].is_finite() && v[1].is_finite()
}

fn vec2(v: [f64; 2]) -> Vec2 {
    Vec2::new(v[0], v[1])
}

impl Compiler<'_> {
    fn at(&self, path: &ElemPath) -> Location {
        self.src.locate(path)
    }

    fn invalid(&self, path: &ElemPath, message: impl Into<String>) -> ModelError {
        ModelError::InvalidValue {
            at: self.at(path),
            message: message.into(),
        }
    }

    fn unknown(
        &self,
        path: &ElemPath,
        what: &'static str,
        name: &str,
        known: impl Iterator<Item = String>,
    ) -> ModelError {
        ModelError::UnknownReference {
            at: self.at(path),
            what,
            name: name.to_string(),
            known: known.collect::<Vec<_>>().into_boxed_slice(),
        }
    }

    fn compile(&mut self) -> Result<(Model, Vec<ImportedRobot>, OutputOptions), ModelError> {
        let root = ElemPath::root();
        let ms = &self.file.model;
        if !finite2(ms.gravity) {
            return Err(self.invalid(
                &root.clone().key("model").key("gravity"),
                format!(
                    "gravity must be finite, got [{}, {}] m/s^2",
                    ms.gravity[0], ms.gravity[1]
                ),
            ));
        }

        // file bodies and joints, then those of the URDF includes
        for (i, b) in self.file.bodies.iter().enumerate() {
            self.bodies.push(Entry {
                def: b.clone(),
                path: root.clone().key("bodies").index(i),
                from_file: true,
            });
        }
        for (i, j) in self.file.joints.iter().enumerate() {
            self.joints.push(Entry {
                def: j.clone(),
                path: root.clone().key("joints").index(i),
                from_file: true,
            });
        }
        let imported = self.import_urdfs()?;

        let options = self.sim_options()?;
        let structure = self.structure(options)?;

        // a model without forces gives the initial configuration for default free lengths
        let prelim = {
            let s = self.structure(options)?;
            Model::build(s.parts).map_err(|e| self.build_error(e, &s.dof_path))?
        };
        let q: Vec<f64> = prelim.dofs.iter().map(|d| d.initial_value).collect();
        let v = vec![0.0; q.len()];
        let mut kin = Vec::new();
        mbs_core::kinematics::compute(&prelim, &q, &v, 0.0, &mut kin);
        let frames: HashMap<String, mbs_core::math::Pose2> = prelim
            .bodies
            .iter()
            .zip(&kin)
            .map(|(b, k)| (b.name.clone(), k.frame))
            .collect();

        let forces = self.forces(&structure, &frames)?;
        let Structure {
            mut parts,
            dof_path,
            dof_index,
            ..
        } = structure;
        parts.forces = forces;
        let model = Model::build(parts).map_err(|e| self.build_error(e, &dof_path))?;
        let output = self.output(&model, &dof_index)?;
        Ok((model, imported, output))
    }

    fn import_urdfs(&mut self) -> Result<Vec<ImportedRobot>, ModelError> {
        let mut out = Vec::new();
        for (k, inc) in self.file.urdf.iter().enumerate() {
            let p = ElemPath::root().key("urdf").index(k);
            let package_paths = inc
                .package_paths
                .iter()
                .map(|(name, dir)| (name.clone(), self.dir.join(dir)))
                .collect();
            let file = urdf::resolve_uri(&inc.file, &self.dir, &package_paths).map_err(|e| {
                ModelError::Urdf {
                    at: self.at(&p.clone().key("file")),
                    source: Box::new(e),
                }
            })?;
            if !file.is_file() {
                return Err(ModelError::Io {
                    at: self.at(&p.clone().key("file")),
                    file,
                    message: "no such file (paths are relative to the model file)".into(),
                });
            }
            let robot = urdf::read(&file).map_err(|e| ModelError::Urdf {
                at: self.at(&p.clone().key("file")),
                source: Box::new(e),
            })?;
            let angle = match (inc.angle, inc.angle_deg) {
                (Some(_), Some(_)) => {
                    return Err(self.invalid(
                        &p.clone().key("angle_deg"),
                        "`angle` and `angle_deg` both given: write the angle once",
                    ));
                }
                (Some(a), None) => a,
                (None, Some(d)) => d.to_radians(),
                (None, None) => 0.0,
            };
            if !finite2(inc.offset) || !angle.is_finite() {
                return Err(self.invalid(&p, "`offset` and `angle` must be finite"));
            }
            let opts = ImportOptions {
                prefix: inc.prefix.clone(),
                parent: inc.parent.clone(),
                offset: inc.offset,
                angle,
                base_dir: file
                    .parent()
                    .map(Path::to_path_buf)
                    .unwrap_or_else(|| PathBuf::from(".")),
                package_paths,
            };
            let robot = urdf::import(&robot, self.file.model.plane, &opts).map_err(|e| {
                ModelError::Urdf {
                    at: self.at(&p),
                    source: Box::new(e),
                }
            })?;
            for (b, link) in robot.bodies.iter().zip(&robot.link_of_body) {
                self.bodies.push(Entry {
                    def: b.clone(),
                    path: p.clone().label(format!("link \"{link}\"")),
                    from_file: false,
                });
            }
            for (i, (j, name)) in robot.joints.iter().zip(&robot.joint_of_joint).enumerate() {
                // the mount joint's parent is written in the include
                let path = if i == 0 {
                    p.clone().label(format!("mount of link \"{name}\""))
                } else {
                    p.clone().label(format!("joint \"{name}\""))
                };
                self.joints.push(Entry {
                    def: j.clone(),
                    path,
                    from_file: false,
                });
            }
            out.push(robot);
        }
        Ok(out)
    }

    // the first line at which a name was defined, for duplicate messages
    fn check_unique<'n>(
        &self,
        what: &'static str,
        items: impl Iterator<Item = (&'n str, ElemPath)>,
    ) -> Result<(), ModelError> {
        let mut seen: HashMap<&str, ElemPath> = HashMap::new();
        for (name, path) in items {
            if name.is_empty() {
                return Err(self.invalid(&path, format!("a {what} name must not be empty")));
            }
            if let Some(first) = seen.get(name) {
                return Err(ModelError::DuplicateName {
                    at: self.at(&path),
                    what,
                    name: name.to_string(),
                    first_line: self.src.line_of(first),
                });
            }
            seen.insert(name, path);
        }
        Ok(())
    }

    fn name_path(&self, path: &ElemPath, from_file: bool) -> ElemPath {
        if from_file {
            path.clone().key("name")
        } else {
            path.clone()
        }
    }

    fn structure(&self, options: SimOptions) -> Result<Structure, ModelError> {
        let root = ElemPath::root();

        // bodies
        self.check_unique(
            "body",
            self.bodies
                .iter()
                .map(|e| (e.def.name.as_str(), self.name_path(&e.path, e.from_file))),
        )?;
        let mut body_index = HashMap::new();
        let mut bodies = Vec::with_capacity(self.bodies.len());
        for (i, e) in self.bodies.iter().enumerate() {
            let b = &e.def;
            if b.name == "base" {
                return Err(self.invalid(
                    &self.name_path(&e.path, e.from_file),
                    "\"base\" is the fixed base; a body cannot be called so",
                ));
            }
            for (key, value, unit) in [("mass", b.mass, "kg"), ("inertia", b.inertia, "kg m^2")] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(self.invalid(
                        &e.path.clone().key(key),
                        format!("{key} must be finite and non-negative, got {value} {unit}"),
                    ));
                }
            }
            if !finite2(b.com) {
                return Err(self.invalid(&e.path.clone().key("com"), "com must be finite (m)"));
            }
            let surface = match &b.outline {
                Some(outline) => {
                    let poly = Polygon::new(outline.iter().map(|p| vec2(*p)).collect()).map_err(
                        |source| ModelError::Outline {
                            at: self.at(&e.path.clone().key("outline")),
                            source,
                        },
                    )?;
                    Some(ContactSurface {
                        outline: poly,
                        role: b.contact.unwrap_or_default(),
                    })
                }
                None => {
                    if b.contact.is_some() {
                        return Err(self.invalid(
                            &e.path.clone().key("contact"),
                            "`contact` needs an `outline` to act on",
                        ));
                    }
                    None
                }
            };
            body_index.insert(b.name.clone(), i);
            bodies.push(Body {
                name: b.name.clone(),
                mass: b.mass,
                inertia: b.inertia,
                com: vec2(b.com),
                surface,
            });
        }

        // drives
        self.check_unique(
            "drive",
            self.file.drives.iter().enumerate().map(|(i, d)| {
                (
                    d.name.as_str(),
                    root.clone().key("drives").index(i).key("name"),
                )
            }),
        )?;
        let mut drive_index = HashMap::new();
        let mut drives = Vec::new();
        for (i, d) in self.file.drives.iter().enumerate() {
            self.check_drive(&d.drive, &root.clone().key("drives").index(i))?;
            drive_index.insert(d.name.clone(), i);
            drives.push(NamedDrive {
                name: d.name.clone(),
                drive: d.drive.clone(),
            });
        }

        // joints
        self.check_unique(
            "joint",
            self.joints
                .iter()
                .map(|e| (e.def.name.as_str(), self.name_path(&e.path, e.from_file))),
        )?;
        let mut joint_of_body: Vec<Option<usize>> = vec![None; bodies.len()];
        let mut joints = Vec::with_capacity(self.joints.len());
        let mut dofs: Vec<Dof> = Vec::new();
        let mut dof_index: HashMap<String, usize> = HashMap::new();
        let mut dof_path: Vec<ElemPath> = Vec::new();
        let known_bodies = || self.bodies.iter().map(|e| e.def.name.clone());
        for (ji, e) in self.joints.iter().enumerate() {
            let j = &e.def;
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
            joint_of_body[child] = Some(ji);
            let mut chain = Vec::with_capacity(j.chain.len());
            for (k, el) in j.chain.iter().enumerate() {
                let ep = if e.from_file {
                    e.path.clone().key("chain").index(k)
                } else {
                    e.path.clone()
                };
                let translate = |a: &Axis| match a {
                    Axis::U => ElementaryAxis::TranslateU,
                    Axis::W => ElementaryAxis::TranslateW,
                };
                let finite = |x: f64, key: &str, unit: &str| {
                    if x.is_finite() {
                        Ok(())
                    } else {
                        Err(self.invalid(
                            &ep.clone().key(key),
                            format!("`{key}` must be finite ({unit}), got {x}"),
                        ))
                    }
                };
                let mut new_dof =
                    |name: &Option<String>, initial: f64, rate: f64, kind: DofKind| {
                        let name = name.clone().unwrap_or_else(|| format!("{}[{k}]", j.name));
                        if let Some(&first) = dof_index.get(&name) {
                            return Err(ModelError::DuplicateName {
                                at: self.at(&ep),
                                what: "dof",
                                name,
                                first_line: self.src.line_of(&dof_path[first]),
                            });
                        }
                        let id = dofs.len();
                        dof_index.insert(name.clone(), id);
                        dof_path.push(ep.clone());
                        dofs.push(Dof {
                            name,
                            joint: ji,
                            kind,
                            initial_value: initial,
                            initial_rate: rate,
                        });
                        Ok(DofId(id))
                    };
                let drive_ref = |name: &str| {
                    drive_index.get(name).map(|&d| DriveId(d)).ok_or_else(|| {
                        self.unknown(
                            &ep.clone().key("drive"),
                            "drive",
                            name,
                            self.file.drives.iter().map(|d| d.name.clone()),
                        )
                    })
                };
                let elementary = match el {
                    ChainElement::Tc { axis, value } => {
                        finite(*value, "value", "m")?;
                        Elementary {
                            axis: translate(axis),
                            motion: Motion::Constant(*value),
                        }
                    }
                    ChainElement::Rc { angle } => {
                        if !angle.is_finite() {
                            return Err(self.invalid(&ep, "the angle must be finite (rad)"));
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
                        finite(*rate, "rate", "m/s")?;
                        Elementary {
                            axis: translate(axis),
                            motion: Motion::Dof(new_dof(
                                dof,
                                *initial,
                                *rate,
                                DofKind::Translation,
                            )?),
                        }
                    }
                    ChainElement::Rv { dof, initial, rate } => {
                        finite(*initial, "initial", "rad")?;
                        finite(*rate, "rate", "rad/s")?;
                        Elementary {
                            axis: ElementaryAxis::Rotate,
                            motion: Motion::Dof(new_dof(dof, *initial, *rate, DofKind::Rotation)?),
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
                };
                chain.push(elementary);
            }
            joints.push(Joint {
                name: j.name.clone(),
                parent: parent.map(BodyId),
                child: BodyId(child),
                chain,
            });
        }
        if let Some(b) = joint_of_body.iter().position(Option::is_none) {
            return Err(ModelError::JointCount {
                at: self.at(&self.bodies[b].path),
                body: self.bodies[b].def.name.clone(),
                count: 0,
                first_line: 0,
            });
        }
        // loops: follow parents from every body
        for start in 0..bodies.len() {
            let mut seen = vec![start];
            let mut b = start;
            while let Some(p) = joint_of_body[b].and_then(|j| joints[j].parent) {
                if p.0 == start {
                    let je = &self.joints[joint_of_body[start].unwrap_or(0)];
                    let mut cycle: Vec<String> =
                        seen.iter().map(|&i| bodies[i].name.clone()).collect();
                    cycle.push(bodies[start].name.clone());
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

        // the hard box of the ballast joins the main system (its names are reserved)
        if let Some(params) = self.ballast {
            for e in &self.bodies {
                if mbs_ballast::hard_box::BOX_BODIES.contains(&e.def.name.as_str()) {
                    return Err(self.invalid(
                        &self.name_path(&e.path, e.from_file),
                        format!(
                            "\"{}\" is the name of a box body of the [ballast] section",
                            e.def.name
                        ),
                    ));
                }
            }
            let bx = mbs_ballast::hard_box::hard_box(params, bodies.len(), drives.len());
            bodies.extend(bx.bodies);
            joints.extend(bx.joints);
            drives.extend(bx.drives);
        }

        Ok(Structure {
            parts: ModelParts {
                name: self.file.model.name.clone(),
                plane: self.file.model.plane,
                gravity: vec2(self.file.model.gravity),
                bodies,
                joints,
                dofs,
                drives,
                forces: Vec::new(),
                options,
            },
            body_index,
            dof_index,
            drive_index,
            dof_path,
        })
    }

    fn parent_path(&self, e: &Entry<JointDef>) -> ElemPath {
        if e.from_file {
            return e.path.clone().key("parent");
        }
        // the mount joint's parent is the include's `parent`
        match e.path.0.last() {
            Some(crate::source::Seg::Label(l)) if l.starts_with("mount") => {
                let mut p = e.path.clone();
                p.0.pop();
                p.key("parent")
            }
            _ => e.path.clone(),
        }
    }

    // validates a drive, naming the offending key (recursing into sums)
    fn check_drive(&self, d: &Drive, path: &ElemPath) -> Result<(), ModelError> {
        if let Drive::Sum { terms } = d {
            if terms.is_empty() {
                return Err(
                    self.invalid(&path.clone().key("terms"), "a sum needs at least one term")
                );
            }
            for (j, t) in terms.iter().enumerate() {
                self.check_drive(t, &path.clone().key("terms").index(j))?;
            }
            return Ok(());
        }
        d.validate().map_err(|source| {
            let at = match &source {
                DriveError::EmptyInterval { .. } => path.clone().key("end"),
                DriveError::TableNotIncreasing { index } => {
                    path.clone().key("points").index(*index)
                }
                DriveError::EmptyTable => path.clone().key("points"),
                DriveError::NonFinite { name } => match *name {
                    "t" | "value" if matches!(d, Drive::Table { .. }) => path.clone().key("points"),
                    key => path.clone().key(key),
                },
                DriveError::NegativeFrequency(_) => path.clone().key("frequency"),
                _ => path.clone(),
            };
            ModelError::Drive {
                at: self.at(&at),
                source,
            }
        })
    }

    fn sim_options(&self) -> Result<SimOptions, ModelError> {
        if let Some(o) = self.options.options {
            return Ok(o);
        }
        let d = SimOptions::default();
        let s: &IntegratorSection = &self.file.integrator;
        let p = ElemPath::root().key("integrator");
        let positive = |v: Option<f64>, key: &str, unit: &str, default: f64| match v {
            None => Ok(default),
            Some(x) if x.is_finite() && x > 0.0 => Ok(x),
            Some(x) => Err(self.invalid(
                &p.clone().key(key),
                format!("`{key}` must be positive and finite, got {x}{unit}"),
            )),
        };
        // a granular medium runs explicit at half its stable step unless the file says
        // otherwise: the implicit methods reject many steps at impacts and were two to three
        // times slower at the same accuracy (docs/integrator-study.md)
        let granular = self.file.ballast.is_some();
        let method = s.method.unwrap_or(if granular {
            Method::VelocityVerlet
        } else {
            d.method
        });
        let step = positive(s.step, "step", " s", d.step)?;
        let end_time = positive(s.end_time, "end_time", " s", d.end_time)?;
        let tolerance = positive(
            s.newton_tolerance,
            "newton_tolerance",
            "",
            d.newton.tolerance,
        )?;
        let auto_step = match s.auto_step {
            Some(f) if !(f > 0.0 && f <= 1.0) => {
                return Err(self.invalid(
                    &p.clone().key("auto_step"),
                    format!("the automatic step's safety factor must be in (0, 1], got {f}"),
                ));
            }
            None if granular && method.is_explicit() && s.step.is_none() => {
                Some(GRANULAR_AUTO_STEP)
            }
            other => other,
        };
        let max_iterations = s.newton_max_iterations.unwrap_or(d.newton.max_iterations);
        if max_iterations == 0 {
            return Err(self.invalid(
                &p.clone().key("newton_max_iterations"),
                "`newton_max_iterations` must be at least 1",
            ));
        }
        let adaptive = match &s.adaptive {
            None => None,
            Some(a) => {
                let ap = p.clone().key("adaptive");
                if method.is_explicit() {
                    return Err(self.invalid(
                        &ap,
                        format!(
                            "the adaptive step needs an implicit method (implicit-euler, bdf2 or park), not {}",
                            method.name()
                        ),
                    ));
                }
                for (key, v) in [
                    ("tolerance", a.tolerance),
                    ("min_step", a.min_step),
                    ("max_step", a.max_step),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(self.invalid(
                            &ap.clone().key(key),
                            format!("`{key}` must be positive and finite, got {v}"),
                        ));
                    }
                }
                if a.max_step < a.min_step {
                    return Err(self.invalid(
                        &ap.clone().key("max_step"),
                        format!(
                            "`max_step` ({} s) must not be below `min_step` ({} s)",
                            a.max_step, a.min_step
                        ),
                    ));
                }
                Some(AdaptiveOptions {
                    tolerance: a.tolerance,
                    min_step: a.min_step,
                    max_step: a.max_step,
                })
            }
        };
        Ok(SimOptions {
            method,
            jacobian: s.jacobian.unwrap_or(d.jacobian),
            jacobian_update: s.jacobian_update.unwrap_or(d.jacobian_update),
            step,
            auto_step,
            newton: NewtonOptions {
                tolerance,
                max_iterations,
                max_halvings: s.max_halvings.unwrap_or(d.newton.max_halvings),
            },
            adaptive,
            end_time,
        })
    }

    fn forces(
        &self,
        st: &Structure,
        frames: &HashMap<String, mbs_core::math::Pose2>,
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
            let p = root.clone().key("forces").index(i);
            if f.name == "gravity" {
                return Err(self.invalid(
                    &p.clone().key("name"),
                    "\"gravity\" is reserved: gravity is added from [model].gravity",
                ));
            }
            out.push(self.force(f, &p, st, frames)?);
        }
        Ok(out)
    }

    fn force(
        &self,
        f: &ForceDef,
        p: &ElemPath,
        st: &Structure,
        frames: &HashMap<String, mbs_core::math::Pose2>,
    ) -> Result<ForceSlot, ModelError> {
        let bodies = &st.parts.bodies;
        let known_bodies =
            || std::iter::once("base".to_string()).chain(bodies.iter().map(|b| b.name.clone()));
        // a body reference: its port and its centre of mass (body frame)
        let body_ref = |key: &str, name: &str, base_ok: bool| -> Result<(Port, Vec2), ModelError> {
            if name == "base" {
                if base_ok {
                    return Ok((Port::Ground, Vec2::zeros()));
                }
                return Err(self.invalid(
                    &p.clone().key(key),
                    "a force on the base does nothing: name a body",
                ));
            }
            st.body_index
                .get(name)
                .map(|&b| (Port::Body(BodyId(b)), bodies[b].com))
                .ok_or_else(|| self.unknown(&p.clone().key(key), "body", name, known_bodies()))
        };
        let finite = |x: f64, key: &str, unit: &str| {
            if x.is_finite() {
                Ok(x)
            } else {
                Err(self.invalid(
                    &p.clone().key(key),
                    format!("`{key}` must be finite ({unit}), got {x}"),
                ))
            }
        };
        let non_negative = |x: f64, key: &str, unit: &str| {
            if x.is_finite() && x >= 0.0 {
                Ok(x)
            } else {
                Err(self.invalid(
                    &p.clone().key(key),
                    format!("`{key}` must be finite and non-negative ({unit}), got {x}"),
                ))
            }
        };
        let point = |key: &str, v: [f64; 2]| {
            if finite2(v) {
                Ok(vec2(v))
            } else {
                Err(self.invalid(&p.clone().key(key), format!("`{key}` must be finite (m)")))
            }
        };
        let does_nothing = |what: &str| {
            self.invalid(
                p,
                format!("this {what} does nothing: give it a positive stiffness or damping"),
            )
        };
        let (ports, element): (Vec<Port>, Box<dyn ForceElement>) = match &f.kind {
            ForceKind::JointSpringDamper(JointSpringDamperDef {
                dof,
                stiffness,
                damping,
                free_value,
                preload,
            }) => {
                let d = *st.dof_index.get(dof).ok_or_else(|| {
                    self.unknown(
                        &p.clone().key("dof"),
                        "dof",
                        dof,
                        st.parts.dofs.iter().map(|d| d.name.clone()),
                    )
                })?;
                let stiffness = non_negative(*stiffness, "stiffness", "N/m or N m/rad")?;
                let damping = non_negative(*damping, "damping", "N s/m or N m s/rad")?;
                if stiffness == 0.0 && damping == 0.0 {
                    return Err(does_nothing("spring-damper"));
                }
                (
                    vec![Port::Dof(DofId(d))],
                    Box::new(JointSpringDamper {
                        stiffness,
                        damping,
                        free_value: finite(*free_value, "free_value", "m or rad")?,
                        preload: finite(*preload, "preload", "N or N m")?,
                    }),
                )
            }
            ForceKind::PointSpringDamper(PointSpringDamperDef {
                body_a,
                point_a,
                body_b,
                point_b,
                stiffness,
                damping,
                free_length,
                preload,
            }) => {
                let (port_a, com_a) = body_ref("body_a", body_a, true)?;
                let (port_b, com_b) = body_ref("body_b", body_b, true)?;
                if body_a == body_b {
                    return Err(self.invalid(
                        &p.clone().key("body_b"),
                        "both ends are on the same body: the spring would do nothing",
                    ));
                }
                let pa = point("point_a", *point_a)?;
                let pb = point("point_b", *point_b)?;
                let stiffness = non_negative(*stiffness, "stiffness", "N/m")?;
                let damping = non_negative(*damping, "damping", "N s/m")?;
                if stiffness == 0.0 && damping == 0.0 {
                    return Err(does_nothing("spring-damper"));
                }
                // the initial distance of the points, from the world pose of the body frames
                let world = |name: &str, local: Vec2| {
                    frames
                        .get(name)
                        .map_or(local, |frame| frame.transform_point(local))
                };
                let distance = (world(body_b, pb) - world(body_a, pa)).norm();
                if distance <= 1e-12 * (1.0 + pa.norm() + pb.norm()) {
                    return Err(self.invalid(
                        &p.clone().key("point_b"),
                        "the two attachment points coincide at t = 0: the spring direction is undefined",
                    ));
                }
                let free_length = match free_length {
                    Some(l) => non_negative(*l, "free_length", "m")?,
                    None => distance,
                };
                (
                    vec![port_a, port_b],
                    // the core wants points relative to the centre of mass (body frame)
                    Box::new(PointSpringDamper {
                        point_a: pa - com_a,
                        point_b: pb - com_b,
                        stiffness,
                        damping,
                        free_length,
                        preload: finite(*preload, "preload", "N")?,
                    }),
                )
            }
            ForceKind::BodyForce(BodyForceDef {
                body,
                force,
                moment,
                point: at,
                frame,
                drive,
            }) => {
                let (port, com) = body_ref("body", body, false)?;
                let force_v = point("force", *force)?;
                let moment = finite(*moment, "moment", "N m")?;
                if force_v == Vec2::zeros() && moment == 0.0 {
                    return Err(self.invalid(
                        p,
                        "this body force does nothing: give it a `force` or a `moment`",
                    ));
                }
                let at = match at {
                    Some(v) => point("point", *v)? - com,
                    None => Vec2::zeros(),
                };
                let drive = match drive {
                    None => None,
                    Some(name) => Some(
                        st.drive_index
                            .get(name)
                            .map(|&d| st.parts.drives[d].drive.clone())
                            .ok_or_else(|| {
                                self.unknown(
                                    &p.clone().key("drive"),
                                    "drive",
                                    name,
                                    st.parts.drives.iter().map(|d| d.name.clone()),
                                )
                            })?,
                    ),
                };
                (
                    vec![port],
                    Box::new(BodyForce {
                        force: force_v,
                        moment,
                        point: at,
                        frame: *frame,
                        drive,
                    }),
                )
            }
            ForceKind::BodyDamping(BodyDampingDef {
                body,
                linear,
                angular,
            }) => {
                let (port, _) = body_ref("body", body, false)?;
                let linear = non_negative(*linear, "linear", "N s/m")?;
                let angular = non_negative(*angular, "angular", "N m s/rad")?;
                if linear == 0.0 && angular == 0.0 {
                    return Err(self.invalid(
                        p,
                        "this damping does nothing: give it a positive `linear` or `angular`",
                    ));
                }
                (vec![port], Box::new(BodyDamping { linear, angular }))
            }
            ForceKind::Plugin(PluginDef {
                library,
                element,
                attach,
                params,
            }) => self.plugin_force(p, st, library, element, attach, params)?,
        };
        Ok(ForceSlot {
            name: f.name.clone(),
            ports,
            element,
        })
    }

    fn plugin_force(
        &self,
        p: &ElemPath,
        st: &Structure,
        library: &str,
        element: &str,
        attach: &[Attach],
        params: &std::collections::BTreeMap<String, f64>,
    ) -> Result<(Vec<Port>, Box<dyn ForceElement>), ModelError> {
        // attachments first: they are checked without the library
        let mut ports = Vec::with_capacity(attach.len());
        for (k, a) in attach.iter().enumerate() {
            let ap = p.clone().key("attach").index(k);
            ports.push(match a {
                Attach::Dof(name) => {
                    Port::Dof(DofId(*st.dof_index.get(name).ok_or_else(|| {
                        self.unknown(
                            &ap.clone().key("dof"),
                            "dof",
                            name,
                            st.parts.dofs.iter().map(|d| d.name.clone()),
                        )
                    })?))
                }
                Attach::Body(name) if name == "base" => Port::Ground,
                Attach::Body(name) => {
                    Port::Body(BodyId(*st.body_index.get(name).ok_or_else(|| {
                        self.unknown(
                            &ap.clone().key("body"),
                            "body",
                            name,
                            st.parts.bodies.iter().map(|b| b.name.clone()),
                        )
                    })?))
                }
            });
        }
        let mut values = Vec::with_capacity(params.len());
        for (name, v) in params {
            if !v.is_finite() {
                return Err(self.invalid(
                    &p.clone().key("params").key(name),
                    format!("parameter `{name}` must be finite, got {v}"),
                ));
            }
            values.push((name.clone(), *v));
        }
        let elem = plugin::create_force(
            &self.plugins,
            &plugin::PluginRequest {
                library,
                element,
                params: &values,
                search_dirs: &self.options.plugin_dirs,
                model_dir: &self.dir,
            },
        )
        .map_err(|e| ModelError::Plugin {
            at: self.at(&p.clone().key(match e.fault {
                plugin::Fault::Library => "library",
                plugin::Fault::Element => "element",
                plugin::Fault::Params => "params",
            })),
            library: library.to_string(),
            message: e.message,
        })?;
        // the element's ports against the attachments
        let kinds = elem.port_kinds();
        let describe = |k: &PortKind| match k {
            PortKind::Body => "a body",
            PortKind::Dof => "a dof",
        };
        if kinds.len() != ports.len() {
            return Err(self.invalid(
                &p.clone().key("attach"),
                format!(
                    "element \"{element}\" takes {} attachment(s) ({}), got {}",
                    kinds.len(),
                    kinds.iter().map(describe).collect::<Vec<_>>().join(", "),
                    ports.len()
                ),
            ));
        }
        for (k, (port, kind)) in ports.iter().zip(&kinds).enumerate() {
            let ok = matches!(
                (port, kind),
                (Port::Dof(_), PortKind::Dof) | (Port::Body(_) | Port::Ground, PortKind::Body)
            );
            if !ok {
                return Err(self.invalid(
                    &p.clone().key("attach").index(k),
                    format!(
                        "attachment {k} of element \"{element}\" must be {}",
                        describe(kind)
                    ),
                ));
            }
        }
        Ok((ports, elem))
    }

    fn output(
        &self,
        model: &Model,
        dof_index: &HashMap<String, usize>,
    ) -> Result<OutputOptions, ModelError> {
        let o = &self.file.output;
        let p = ElemPath::root().key("output");
        let every = o.every.unwrap_or(1);
        if every == 0 {
            return Err(self.invalid(
                &p.clone().key("every"),
                "`every` must be at least 1 (record every n-th step)",
            ));
        }
        let dofs = match &o.dofs {
            None => (0..model.nq()).map(DofId).collect(),
            Some(names) => {
                let mut ids = Vec::with_capacity(names.len());
                for (k, name) in names.iter().enumerate() {
                    let id = model.dof_id(name).filter(|_| dof_index.contains_key(name));
                    ids.push(id.ok_or_else(|| {
                        self.unknown(
                            &p.clone().key("dofs").index(k),
                            "dof",
                            name,
                            model.dofs.iter().map(|d| d.name.clone()),
                        )
                    })?);
                }
                ids
            }
        };
        Ok(OutputOptions {
            every,
            dofs,
            energy: o.energy.unwrap_or(false),
        })
    }

    // maps a core build error back to the element that caused it
    fn build_error(&self, e: ModelBuildError, dof_path: &[ElemPath]) -> ModelError {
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
                source,
            },
            ModelBuildError::Drive { drive: d, source } => ModelError::Drive {
                at: self.at(&drive(&d)),
                source,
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

#[cfg(test)]
mod tests {
    use super::*;

    const PENDULUM: &str = r#"
version = 1
[model]
name = "p"
[[bodies]]
name = "bob"
mass = 1.0
inertia = 0.0
[[joints]]
name = "pivot"
body = "bob"
chain = [{ rv = true, dof = "theta", initial = 2.0 }, { tc = "w", value = -1.0 }]
"#;

    #[test]
    fn a_pendulum_compiles_to_one_rotational_dof() {
        let m = load_str(PENDULUM, Path::new("p.toml"), &LoadOptions::default()).unwrap();
        assert_eq!(m.model.nq(), 1);
        assert_eq!(m.model.dofs[0].name, "theta");
        assert_eq!(m.model.dofs[0].kind, DofKind::Rotation);
        assert_eq!(m.model.dofs[0].initial_value, 2.0);
        // gravity is added automatically
        assert_eq!(m.model.forces.len(), 1);
        assert_eq!(m.output.dofs, vec![DofId(0)]);
    }

    #[test]
    fn a_typo_in_a_chain_element_is_located_and_lists_the_keys() {
        let text = PENDULUM.replace("initial = 2.0", "inital = 2.0");
        let e = load_str(&text, Path::new("p.toml"), &LoadOptions::default()).unwrap_err();
        let s = e.to_string();
        assert!(
            s.starts_with("p.toml:12:") && s.contains("joints[0] (\"pivot\").chain[0].inital"),
            "{s}"
        );
        assert!(s.contains("`initial`"), "{s}");
    }
}
