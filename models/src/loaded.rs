//! What a load returns: the compiled model and its options, the parsed file, the compiled
//! sections of the subsystems, the stages and the model in force during each, the output
//! options and a summary.

use crate::error::{Location, ModelError};
use crate::schema::ModelFile;
use crate::section::{CompiledSection, SectionRegistry};
use crate::source::{ElemPath, Source};
use crate::stage::RawStage;
use crate::urdf::ImportedRobot;
use mbs_core::{BodyId, DofId, DofKind, Drive, Model, SimOptions};
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

/// Options of the loader.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// Directories searched first for plugin libraries given by bare name; then come the model
    /// file's directory, `MBS_PLUGIN_PATH` and the executable's directory.
    pub plugin_dirs: Vec<PathBuf>,
    /// The compilers of the subsystems' sections (the command registers those it ships).
    pub sections: SectionRegistry,
}

/// Why a saved state cannot continue under a loaded model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RestoreError {
    /// The model's subsystems cannot be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The state holds values no run can continue from: a step that is not a positive finite
    /// time, a coordinate or velocity that is not finite.
    #[error("the state cannot be continued: {what}")]
    Values {
        /// The first such value.
        what: String,
    },
    /// The state is not one of this model (another layout, another subsystem, another
    /// format).
    #[error("the state does not fit the model {}", model.display())]
    State {
        /// The model file.
        model: PathBuf,
        /// What does not fit.
        #[source]
        source: mbs_core::CoreError,
    },
}

// whether a run can continue from the values of `state`: its step a positive finite time, its
// coordinates and velocities finite (its time is checked where checkpoints are read)
fn continuable(state: &mbs_core::State) -> Result<(), RestoreError> {
    let bad = |what: String| Err(RestoreError::Values { what });
    let dofs: usize = state.layout.iter().sum();
    if state.q.len() != dofs || state.v.len() != dofs {
        return bad(format!(
            "it has {} coordinates and {} velocities, but its layout {:?} counts {dofs} dofs",
            state.q.len(),
            state.v.len(),
            state.layout
        ));
    }
    if !(state.h.is_finite() && state.h > 0.0) {
        return bad(format!(
            "its step is {} s, not a positive finite time",
            state.h
        ));
    }
    for (name, values) in [("coordinate", &state.q), ("velocity", &state.v)] {
        if let Some((i, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return bad(format!("its {name} {i} (of {}) is {x}", values.len()));
        }
    }
    Ok(())
}

/// What the time series records, resolved against the model.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputOptions {
    /// Record every n-th accepted step (>= 1).
    pub every: u64,
    /// The dofs recorded (value and rate), in the model's dof order.
    pub dofs: Vec<DofId>,
    /// Also record kinetic and potential energy (J).
    pub energy: bool,
}

/// A subsystem's section as written, for its compiler, which reads it with its own types
/// ([`RawSection::deserialize`]) and locates its errors in the model file
/// ([`RawSection::locate`]).
#[derive(Clone, Debug)]
pub struct RawSection {
    /// The section's key, e.g. `ballast`.
    pub key: String,
    /// The section as a TOML table.
    pub table: toml::Table,
    /// The model file it was read from.
    pub file: PathBuf,
    /// Line of the section's header (1-based).
    pub line: usize,
    /// Column of the section's header (1-based).
    pub column: usize,
    /// Byte span of the section's header in the model file's text.
    pub span: std::ops::Range<usize>,
    source: Arc<Source>,
}

impl RawSection {
    /// The section `key` of the model file `source`, read from `path`.
    pub(crate) fn new(
        key: &str,
        table: toml::Table,
        path: &std::path::Path,
        source: Arc<Source>,
    ) -> Self {
        let p = ElemPath::root().key(key);
        let at = source.locate(&p);
        let span = source.key_span(&p).unwrap_or(0..0);
        RawSection {
            key: key.to_string(),
            table,
            file: path.to_path_buf(),
            line: at.line,
            column: at.column,
            span,
            source,
        }
    }

    /// The model file's document, to locate errors in it.
    pub fn source(&self) -> &Arc<Source> {
        &self.source
    }

    /// The path of the section's header in the model file.
    pub fn root(&self) -> ElemPath {
        ElemPath::root().key(&self.key)
    }

    /// Deserializes the section into `T` (whose types should `deny_unknown_fields`), with errors
    /// located in the model file: `model.toml:31:1: ballast.box.width: invalid type: ...`.
    pub fn deserialize<T: serde::de::DeserializeOwned>(&self) -> Result<T, ModelError> {
        let prefix = self.root();
        let at = || self.source.locate(&prefix);
        let doc = toml::de::DeTable::parse(&self.source.text).map_err(|e| ModelError::Syntax {
            at: at(),
            message: e.message().to_string(),
        })?;
        let value =
            doc.into_inner()
                .remove(self.key.as_str())
                .ok_or_else(|| ModelError::MissingKey {
                    at: at(),
                    key: self.key.clone(),
                    hint: String::new(),
                })?;
        let de = toml::de::ValueDeserializer::from(value);
        serde_path_to_error::deserialize(de)
            .map_err(|e| self.source.serde_error(e.path(), e.inner(), &prefix))
    }

    /// The location of a key inside the section, written like `box.width` or
    /// `fractions[2].ratio` (relative to the section); for semantic errors of the subsystem.
    pub fn locate(&self, path: &str) -> Location {
        self.source.locate(&self.root().relative(path))
    }
}

/// A loaded model: the compiled core model and what it was made of.
#[derive(Debug)]
pub struct LoadedModel {
    /// The compiled model, ready for [`mbs_core::Simulation::new`].
    pub model: Arc<Model>,
    /// The run's options: the `[integrator]` section completed with defaults. They are apart
    /// from the model: a caller may change them (the command line does) without compiling
    /// again.
    pub options: SimOptions,
    /// The file as parsed (URDF includes not expanded), for write-back and summaries.
    pub file: ModelFile,
    /// What each `[[urdf]]` include imported, in include order.
    pub imported: Vec<ImportedRobot>,
    /// The compiled sections of the subsystems, in key order.
    pub sections: Vec<Arc<dyn CompiledSection>>,
    /// What to record.
    pub output: OutputOptions,
    /// The model file.
    pub source_path: PathBuf,
    /// The `[[stages]]` entries, in run order, for the compiler of stage kinds.
    pub stages: Vec<RawStage>,
    // the model in force during each stage
    pub(crate) stage_models: Vec<Arc<Model>>,
    // the model file's document, to locate what the compiled model cannot
    pub(crate) source: Arc<Source>,
}

impl LoadedModel {
    /// A fingerprint of the model's content: the FNV-1a hash of its file as parsed, in JSON (every
    /// key and value, sections and stages included; not the comments, the layout, nor the
    /// contents of the files it names). A checkpoint is stamped with it, so that a state is
    /// not read under another model, or the same model with another friction, unnoticed.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint_of(&self.file)
    }

    /// The fingerprint of the model as stage `k` of its chain sees it: the file with its
    /// `[[stages]]` cut after the `k`-th (0 first). A chain stamps stage `k`'s checkpoint with
    /// it, so that editing a later stage, not yet run, leaves the checkpoints before it valid.
    pub fn fingerprint_through_stage(&self, k: usize) -> u64 {
        let mut file = self.file.clone();
        file.stages.truncate(k + 1);
        self.fingerprint_of(&file)
    }

    fn fingerprint_of(&self, file: &crate::schema::ModelFile) -> u64 {
        mbs_core::state::fnv1a_of(|w| {
            serde_json::to_writer(&mut *w, file).map_err(std::io::Error::other)?;
            // the subsystems' sections are kept apart from the schema's keys
            serde_json::to_writer(w, &file.sections).map_err(std::io::Error::other)
        })
    }

    /// The compiled section of type `T`, if the model has one (a subsystem crate reads its
    /// own section back this way).
    pub fn section<T: CompiledSection>(&self) -> Option<&T> {
        self.sections
            .iter()
            .find_map(|s| (s.as_ref() as &dyn std::any::Any).downcast_ref::<T>())
    }

    /// Fresh, empty subsystems for [`mbs_core::Simulation::restore`], one per section (the
    /// snapshot holds their contents).
    pub fn subsystems(&self) -> Result<Vec<Box<dyn mbs_core::Subsystem>>, ModelError> {
        self.sections.iter().map(|s| s.empty_subsystem()).collect()
    }

    /// A simulation at t = 0: the main system and the subsystem of every section at its
    /// initial state (a medium generated and placed).
    pub fn simulation(&self) -> Result<mbs_core::Simulation, ModelError> {
        let subs = self
            .sections
            .iter()
            .map(|s| s.subsystem())
            .collect::<Result<Vec<_>, _>>()?;
        mbs_core::Simulation::new(self.model.clone(), self.options, subs).map_err(|e| {
            ModelError::InvalidValue {
                at: self.integrator_location(),
                message: e.to_string(),
            }
        })
    }

    /// The simulation of a checkpoint's state under this model and its options (subsystems
    /// built empty, then restored from the state's snapshots).
    pub fn restore(&self, state: mbs_core::State) -> Result<mbs_core::Simulation, RestoreError> {
        continuable(&state)?;
        mbs_core::Simulation::restore(self.model.clone(), self.options, self.subsystems()?, state)
            .map_err(|source| RestoreError::State {
                model: self.source_path.clone(),
                source,
            })
    }

    /// The main-system model in force during stage `stage` (an index into
    /// [`LoadedModel::stages`]): the base model [`LoadedModel::model`] with the bodies of the
    /// stages `0..=stage`, their joints and the force elements that name them. Each stage's
    /// model extends the one before it ([`mbs_core::Model::extends`]), so a running
    /// simulation grows into it ([`mbs_core::Simulation::extend_model`]); a stage that adds no
    /// bodies shares the model before it.
    ///
    /// # Panics
    ///
    /// When `stage` is not an index of [`LoadedModel::stages`].
    pub fn model_at(&self, stage: usize) -> Arc<Model> {
        self.stage_models[stage].clone()
    }

    /// The simulation of a checkpoint's state written during stage `stage`, under that stage's
    /// model ([`LoadedModel::model_at`]) and this model's options; subsystems built empty,
    /// then restored from the state's snapshots.
    ///
    /// # Panics
    ///
    /// When `stage` is not an index of [`LoadedModel::stages`].
    pub fn restore_at(
        &self,
        stage: usize,
        state: mbs_core::State,
    ) -> Result<mbs_core::Simulation, RestoreError> {
        continuable(&state)?;
        mbs_core::Simulation::restore(
            self.model_at(stage),
            self.options,
            self.subsystems()?,
            state,
        )
        .map_err(|source| RestoreError::State {
            model: self.source_path.clone(),
            source,
        })
    }

    fn integrator_location(&self) -> Location {
        self.locate("integrator")
    }

    /// The location in the model file of the element at `path`, written like
    /// `ballast.contact.particle` or `bodies[2].outline`: where its value is written, else
    /// its deepest written ancestor (the table that lacks it, or the file's start).
    pub fn locate(&self, path: &str) -> Location {
        self.source.locate(&ElemPath::root().relative(path))
    }

    /// The file with every URDF include replaced by the bodies and joints it imported, and
    /// each subsystem's section by its effective values with what it refers to inline: a
    /// self-contained model that can be written anywhere.
    pub fn expanded_file(&self) -> ModelFile {
        let mut f = self.file.clone();
        for robot in &self.imported {
            f.bodies.extend(robot.bodies.iter().cloned());
            f.joints.extend(robot.joints.iter().cloned());
        }
        f.urdf.clear();
        for s in &self.sections {
            if let Some(t) = s.expanded() {
                f.sections.insert(s.key().to_string(), t);
            }
        }
        f
    }

    /// A listing of the base model's bodies, dofs, drives and forces, the options and the
    /// stages (what `ballast check` prints).
    pub fn summary(&self) -> ModelSummary {
        let m = &self.model;
        ModelSummary {
            name: m.name.clone(),
            file: self.source_path.clone(),
            plane: m.plane,
            gravity: [m.gravity.x, m.gravity.y],
            bodies: m
                .bodies
                .iter()
                .enumerate()
                .map(|(i, b)| BodySummary {
                    name: b.name.clone(),
                    mass: b.mass,
                    inertia: b.inertia,
                    outline_vertices: b.surface.as_ref().map_or(0, |s| s.outline.len()),
                    parent: m.joints[i]
                        .parent
                        .map_or_else(|| "base".to_string(), |p| m.bodies[p.0].name.clone()),
                    prescribed: m.is_prescribed(BodyId(i)),
                })
                .collect(),
            dofs: m
                .dofs
                .iter()
                .map(|d| DofSummary {
                    name: d.name.clone(),
                    joint: m.joints[d.joint].name.clone(),
                    kind: d.kind,
                    initial_value: d.initial_value,
                    initial_rate: d.initial_rate,
                })
                .collect(),
            drives: m
                .drives
                .iter()
                .map(|d| (d.name.clone(), drive_kind(&d.drive).to_string()))
                .collect(),
            forces: m
                .forces
                .iter()
                .map(|f| (f.name.clone(), f.element.kind().to_string()))
                .collect(),
            options: self.options,
            sections: self.sections.iter().map(|s| s.key().to_string()).collect(),
            stages: self
                .stages
                .iter()
                .map(|s| StageSummary {
                    name: s.name.clone(),
                    kind: s.kind.clone(),
                    bodies: s.bodies.clone(),
                })
                .collect(),
        }
    }
}

/// One body in a [`ModelSummary`].
#[derive(Clone, Debug, PartialEq)]
pub struct BodySummary {
    /// Name.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about the centre of mass (kg m^2).
    pub inertia: f64,
    /// Number of outline vertices (0 without an outline).
    pub outline_vertices: usize,
    /// Name of the parent body, or `"base"`.
    pub parent: String,
    /// True when the body has no degree of freedom on its path (fixed or fully driven).
    pub prescribed: bool,
}

/// One degree of freedom in a [`ModelSummary`].
#[derive(Clone, Debug, PartialEq)]
pub struct DofSummary {
    /// Name.
    pub name: String,
    /// Its joint.
    pub joint: String,
    /// Length or angle.
    pub kind: DofKind,
    /// Initial value (m or rad).
    pub initial_value: f64,
    /// Initial rate (m/s or rad/s).
    pub initial_rate: f64,
}

/// One stage in a [`ModelSummary`].
#[derive(Clone, Debug, PartialEq)]
pub struct StageSummary {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: String,
    /// The bodies it adds to the main system.
    pub bodies: Vec<String>,
}

/// What a model contains, for `ballast check`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSummary {
    /// Model name.
    pub name: String,
    /// Model file.
    pub file: PathBuf,
    /// Plane.
    pub plane: mbs_core::Plane,
    /// Gravity `[u, w]` (m/s^2).
    pub gravity: [f64; 2],
    /// Bodies in tree order.
    pub bodies: Vec<BodySummary>,
    /// Degrees of freedom in model order.
    pub dofs: Vec<DofSummary>,
    /// Drives: `(name, kind)`.
    pub drives: Vec<(String, String)>,
    /// Force elements, gravity included: `(name, kind)`.
    pub forces: Vec<(String, String)>,
    /// Integrator options.
    pub options: SimOptions,
    /// The keys of the subsystems' sections the model has.
    pub sections: Vec<String>,
    /// The stages, in run order (the bodies they add are not among `bodies`).
    pub stages: Vec<StageSummary>,
}

impl fmt::Display for ModelSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "model \"{}\" ({})", self.name, self.file.display())?;
        writeln!(
            f,
            "  plane {}, gravity [{}, {}] m/s^2",
            self.plane, self.gravity[0], self.gravity[1]
        )?;
        writeln!(f, "  bodies ({}):", self.bodies.len())?;
        for b in &self.bodies {
            writeln!(
                f,
                "    {:<20} mass {} kg, inertia {} kg m^2, parent {}{}{}",
                b.name,
                b.mass,
                b.inertia,
                b.parent,
                if b.outline_vertices > 0 {
                    format!(", outline {} vertices", b.outline_vertices)
                } else {
                    String::new()
                },
                if b.prescribed { ", prescribed" } else { "" }
            )?;
        }
        writeln!(f, "  degrees of freedom ({}):", self.dofs.len())?;
        for d in &self.dofs {
            let (unit, rate) = match d.kind {
                DofKind::Translation => ("m", "m/s"),
                DofKind::Rotation => ("rad", "rad/s"),
            };
            writeln!(
                f,
                "    {:<20} {:?} in joint \"{}\", initial {} {unit}, rate {} {rate}",
                d.name, d.kind, d.joint, d.initial_value, d.initial_rate
            )?;
        }
        writeln!(f, "  drives ({}):", self.drives.len())?;
        for (n, k) in &self.drives {
            writeln!(f, "    {n:<20} {k}")?;
        }
        writeln!(f, "  forces ({}):", self.forces.len())?;
        for (n, k) in &self.forces {
            writeln!(f, "    {n:<20} {k}")?;
        }
        let o = &self.options;
        writeln!(
            f,
            "  integrator: {}, step {}, end {} s, jacobian {} ({}), newton tol {} max {} halvings {}{}",
            o.method.name(),
            o.auto_step.map_or(format!("{} s", o.step), |s| format!(
                "automatic (safety {s}; {} s without a stiff element)",
                o.step
            )),
            o.end_time,
            match o.jacobian {
                mbs_core::JacobianPolicy::BlockDiagonal => "block-diagonal",
                mbs_core::JacobianPolicy::Full => "full",
                mbs_core::JacobianPolicy::None => "none",
            },
            match o.jacobian_update {
                mbs_core::JacobianUpdate::EveryIteration => "every-iteration",
                mbs_core::JacobianUpdate::EveryStep => "every-step",
            },
            o.newton.tolerance,
            o.newton.max_iterations,
            o.newton.max_halvings,
            o.adaptive.map_or(String::new(), |a| format!(
                ", adaptive tol {} step [{}, {}] s",
                a.tolerance, a.min_step, a.max_step
            )),
        )?;
        if !self.stages.is_empty() {
            writeln!(f, "  stages ({}):", self.stages.len())?;
        }
        for s in &self.stages {
            let adds = if s.bodies.is_empty() {
                String::new()
            } else {
                format!(", adds {}", s.bodies.join(", "))
            };
            writeln!(f, "    {:<20} {}{adds}", s.name, s.kind)?;
        }
        for key in &self.sections {
            writeln!(f, "  [{key}] section (checked by its subsystem; see below)")?;
        }
        Ok(())
    }
}

fn drive_kind(d: &Drive) -> &'static str {
    match d {
        Drive::Constant { .. } => "constant",
        Drive::Linear { .. } => "linear",
        Drive::Ramp { .. } => "ramp",
        Drive::Sine { .. } => "sine",
        Drive::SmoothStep { .. } => "smooth_step",
        Drive::Table { .. } => "table",
        Drive::Sum { .. } => "sum",
        Drive::Vibration { .. } => "vibration",
    }
}
