//! Sections of a model file that subsystems own: a subsystem crate registers a
//! [`SectionCompiler`] for its top-level table (the Ballast subsystem's `[ballast]`), and the
//! command registers the ones it ships in the [`SectionRegistry`] of its
//! [`crate::LoadOptions`]. This crate names no subsystem: a section it does not find in the
//! registry is an unknown key, like any other.
//!
//! A section compiles to a [`CompiledSection`], which may add main-system parts (the Ballast
//! subsystem's hard box), propose integrator defaults for the model, check the compiled model
//! against the bodies it names (the Ballast subsystem's container), and builds its subsystem
//! for a simulation. The surface tags a subsystem knows (`contact = "external"` on a body) are
//! declared by its compiler; a body's tag that no registered compiler knows is an error that
//! names the body.

use crate::error::ModelError;
use crate::loaded::RawSection;
use mbs_core::{Body, Joint, Method, Model, NamedDrive, Subsystem};
use std::any::Any;
use std::fmt;
use std::path::Path;
use std::sync::Arc;

/// The compiler of one top-level section of a model file.
pub trait SectionCompiler: Send + Sync {
    /// The section's key, e.g. `ballast`.
    fn key(&self) -> &'static str;

    /// The surface tags of bodies' `contact` keys that the subsystem understands.
    fn surface_tags(&self) -> &'static [&'static str] {
        &[]
    }

    /// Compiles the section as written; relative paths in it are relative to `dir`, the model
    /// file's directory. Errors are located in the model file (or in a file the section
    /// names) through `raw`.
    fn compile(&self, raw: RawSection, dir: &Path) -> Result<Arc<dyn CompiledSection>, ModelError>;
}

/// Main-system parts a section adds: bodies, their joints and drives, numbered after the
/// model's own.
#[derive(Default)]
pub struct MainParts {
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Their joints (`child` and `parent` index the model's bodies, these after them).
    pub joints: Vec<Joint>,
    /// Drives (indexed after the model's drives).
    pub drives: Vec<NamedDrive>,
}

/// Integrator defaults a section proposes for a model whose `[integrator]` section leaves
/// them open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorDefaults {
    /// The method when the file names none.
    pub method: Method,
    /// The automatic step's safety factor, for an explicit method when the file gives neither
    /// `step` nor `auto_step` (dimensionless).
    pub auto_step: Option<f64>,
}

/// A compiled section: what its subsystem needs, resolved and checked.
pub trait CompiledSection: Any + Send + Sync + fmt::Debug {
    /// The section's key.
    fn key(&self) -> &'static str;

    /// Names of main-system bodies the section reserves (a body of the file may not use them).
    fn reserved_bodies(&self) -> &'static [&'static str] {
        &[]
    }

    /// The main-system parts the section adds, numbered after `nbody` bodies and `ndrive`
    /// drives of the model.
    fn main_parts(&self, _nbody: usize, _ndrive: usize) -> MainParts {
        MainParts::default()
    }

    /// The integrator defaults the section proposes.
    fn integrator_defaults(&self) -> Option<IntegratorDefaults> {
        None
    }

    /// Checks the section against the compiled main-system `model` (the file's bodies, those
    /// of its URDF includes and the sections' parts), for a section that names bodies of the
    /// file (the Ballast subsystem's container); errors are located in the section. Called
    /// after every compile of the model, the model of each stage included.
    fn check_model(&self, _model: &Model) -> Result<(), ModelError> {
        Ok(())
    }

    /// The subsystem at the model's initial state.
    fn subsystem(&self) -> Result<Box<dyn Subsystem>, ModelError>;

    /// The subsystem empty, to restore a snapshot into.
    fn empty_subsystem(&self) -> Result<Box<dyn Subsystem>, ModelError>;

    /// A readable summary, for `ballast check`.
    fn summary(&self) -> String;

    /// The section with its effective values and everything it refers to inline, for a
    /// self-contained copy of the model ([`crate::LoadedModel::expanded_file`]).
    fn expanded(&self) -> Option<toml::Table> {
        None
    }
}

/// The section compilers a load knows.
#[derive(Clone, Default)]
pub struct SectionRegistry {
    compilers: Vec<Arc<dyn SectionCompiler>>,
}

impl fmt::Debug for SectionRegistry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.keys()).finish()
    }
}

impl SectionRegistry {
    /// An empty registry: a model file with a subsystem's section then fails to load.
    pub fn new() -> Self {
        Self::default()
    }

    /// The registry with `compiler` added (a later compiler of the same key replaces it).
    pub fn with(mut self, compiler: impl SectionCompiler + 'static) -> Self {
        self.compilers.retain(|c| c.key() != compiler.key());
        self.compilers.push(Arc::new(compiler));
        self
    }

    /// The keys of the registered sections, in registration order.
    pub fn keys(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.compilers.iter().map(|c| c.key())
    }

    /// The compiler of a key.
    pub fn get(&self, key: &str) -> Option<&Arc<dyn SectionCompiler>> {
        self.compilers.iter().find(|c| c.key() == key)
    }

    /// Every surface tag a registered subsystem knows.
    pub fn surface_tags(&self) -> Vec<&'static str> {
        self.compilers
            .iter()
            .flat_map(|c| c.surface_tags().iter().copied())
            .collect()
    }
}
