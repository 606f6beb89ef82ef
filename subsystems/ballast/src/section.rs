//! The `[ballast]` section of a model file, compiled by the Ballast subsystem's own
//! [`BallastSection`] (registered with the model loader, which knows no subsystem): the
//! subsystem's parameters (a `.blt` document) and its geometry statistics (a `.bst`
//! document), with errors located in whichever file holds the key.
//!
//! ```toml
//! [ballast]
//! parameters = "box.blt"      # optional: a .blt file; the keys below override its keys
//! geometry_file = "test1.bst" # or an inline [ballast.geometry] table
//! seed = 7
//! [ballast.infill]
//! count = 300
//! ```
//!
//! Without `parameters` every key is inline. The box (three bodies `box.left`, `box.right`,
//! `box.bottom`, moved by the compaction drives) is added to the main system; a
//! `[ballast.container]` instead names bodies of the model file that hold the medium
//! ([`crate::container`]), and the section adds none (checked against the compiled model by
//! [`CompiledSection::check_model`]). A model's `[ballast.box]` replaces a `[container]` of
//! its `.blt` file and a model's `[ballast.container]` a `[box]`. A model with a
//! `[ballast]` section runs velocity Verlet at half its stable step unless its
//! `[integrator]` section says otherwise (the implicit methods reject many steps at impacts
//! and were two to three times slower at the same accuracy: docs/integrator-study.md).

use crate::bst::GeometryStats;
use crate::config::{ConfigError, SurfaceRole};
use crate::container::{ContainerError, check_container};
use crate::hard_box::{BOX_BODIES, BoxVibration, hard_box};
use crate::{Ballast, BallastError, BallastParams};
use mbs_core::{Method, Model, Subsystem};
use mbs_models::{
    CompiledSection, ElemPath, IntegratorDefaults, MainParts, ModelError, RawSection,
    SectionCompiler, Source,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Safety factor of the automatic explicit step of a model with a `[ballast]` section that
/// gives neither `step` nor `auto_step` (dimensionless; docs/integrator-study.md).
pub const GRANULAR_AUTO_STEP: f64 = 0.5;

/// The compiler of the `[ballast]` section, to register with the model loader
/// ([`mbs_models::SectionRegistry::with`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct BallastSection;

impl SectionCompiler for BallastSection {
    fn key(&self) -> &'static str {
        "ballast"
    }

    fn surface_tags(&self) -> &'static [&'static str] {
        &SurfaceRole::TAGS
    }

    fn compile(&self, raw: RawSection, dir: &Path) -> Result<Arc<dyn CompiledSection>, ModelError> {
        let mut setup = resolve(raw.source(), &raw.table, dir)?;
        setup.vibrations = crate::stages::box_vibrations(raw.source().text());
        setup.raw = Some(raw);
        Ok(Arc::new(setup))
    }
}

impl CompiledSection for BallastSetup {
    fn key(&self) -> &'static str {
        "ballast"
    }

    fn reserved_bodies(&self) -> &'static [&'static str] {
        match self.params.box_ {
            Some(_) => &BOX_BODIES,
            None => &[],
        }
    }

    fn main_parts(&self, nbody: usize, ndrive: usize) -> MainParts {
        let bx = hard_box(&self.params, &self.vibrations, nbody, ndrive);
        MainParts {
            bodies: bx.bodies,
            joints: bx.joints,
            drives: bx.drives,
        }
    }

    fn check_model(&self, model: &Model) -> Result<(), ModelError> {
        check_container(&self.params, model).map_err(|e| {
            let key = match &e {
                ContainerError::UnknownBody { index, .. }
                | ContainerError::NoOutline { index, .. } => format!("container.bodies[{index}]"),
                ContainerError::InfillInside { .. } => "infill.bottom".into(),
            };
            ModelError::InvalidValue {
                at: self.locate_key(&key),
                message: e.to_string(),
            }
        })
    }

    fn integrator_defaults(&self) -> Option<IntegratorDefaults> {
        Some(IntegratorDefaults {
            method: Method::VelocityVerlet,
            auto_step: Some(GRANULAR_AUTO_STEP),
        })
    }

    fn subsystem(&self) -> Result<Box<dyn Subsystem>, ModelError> {
        Ok(Box::new(self.medium().map_err(|e| self.located(e))?))
    }

    fn empty_subsystem(&self) -> Result<Box<dyn Subsystem>, ModelError> {
        Ok(Box::new(self.empty().map_err(|e| self.located(e))?))
    }

    fn summary(&self) -> String {
        BallastSetup::summary(self)
    }

    fn expanded(&self) -> Option<toml::Table> {
        let mut p = self.params.clone();
        p.version = None;
        p.geometry_file = None;
        p.geometry = Some(self.stats.clone());
        toml::Table::try_from(&p).ok()
    }
}

/// The Ballast subsystem of a model, resolved and validated.
#[derive(Clone, Debug)]
pub struct BallastSetup {
    /// The effective parameters (the `.blt` file's, overridden by the model's keys).
    pub params: BallastParams,
    /// The geometry statistics.
    pub stats: GeometryStats,
    /// The `.blt` file the parameters came from, if any.
    pub parameters_file: Option<PathBuf>,
    /// The `.bst` file the statistics came from, if any.
    pub geometry_file: Option<PathBuf>,
    /// The box motions of the model file's vibrocompaction stages, in stage order.
    pub vibrations: Vec<BoxVibration>,
    // the section as written, to locate the errors of building the medium
    raw: Option<RawSection>,
    // where each key of the parameters was written, to locate the errors of checking them
    // against the model
    origins: Origins,
}

// the documents the parameters were merged from
#[derive(Clone, Debug)]
struct Origins {
    model: Arc<Source>,
    overlay: toml::Table,
    blt: Option<(Arc<Source>, toml::Table)>,
}

impl BallastSetup {
    // an error of building the medium, located at the section (the infill's when too many
    // particles are asked for)
    fn located(&self, e: BallastError) -> ModelError {
        let at = match (&self.raw, &e) {
            (Some(raw), BallastError::InfillTooSmall { .. }) => raw.locate("infill"),
            (Some(raw), _) => raw.locate(""),
            (None, _) => mbs_models::Location {
                file: Arc::from(Path::new("")),
                line: 1,
                column: 1,
                path: "ballast".into(),
            },
        };
        ModelError::InvalidValue {
            at,
            message: e.to_string(),
        }
    }

    // the location of a dotted key path of the parameters (`container.bodies[1]`), in the
    // model file or in its .blt file, whichever holds it
    fn locate_key(&self, path: &str) -> mbs_models::Location {
        let o = &self.origins;
        let origin = Origin {
            model: &o.model,
            overlay: &o.overlay,
            blt: o.blt.as_ref().map(|(s, t)| (&**s, t)),
        };
        let (src, p) = origin.locate(&split_path(path));
        src.locate(&p)
    }

    /// A medium generated and placed from the parameters (the state at t = 0).
    pub fn medium(&self) -> Result<Ballast, BallastError> {
        crate::ballast::medium(self.params.clone(), &self.stats)
    }

    /// An empty subsystem with these parameters, to restore a snapshot into.
    pub fn empty(&self) -> Result<Ballast, BallastError> {
        Ballast::new(self.params.clone())
    }

    /// The effective parameters as a self-contained `.blt` document (geometry inline).
    pub fn blt_string(&self) -> Result<String, toml::ser::Error> {
        let mut p = self.params.clone();
        p.version = Some(1);
        p.geometry_file = None;
        p.geometry = Some(self.stats.clone());
        toml::to_string(&p)
    }

    /// A readable summary for `ballast check`.
    pub fn summary(&self) -> String {
        use std::fmt::Write;
        let p = &self.params;
        let mut s = String::new();
        let _ = writeln!(s, "ballast:");
        if let Some(f) = &self.parameters_file {
            let _ = writeln!(s, "  parameters   {}", f.display());
        }
        if let Some(b) = &p.box_ {
            let _ = writeln!(
                s,
                "  box          width {} m, height {} m, walls {} m, shift {} m",
                b.width, b.height, b.wall_thickness, b.shift
            );
        }
        if let Some(c) = &p.container {
            let i = &c.interior;
            let _ = writeln!(
                s,
                "  container    bodies {}; interior u {} to {} m, w {} to {} m",
                c.bodies.join(", "),
                i.u_lo,
                i.u_hi,
                i.bottom,
                i.top
            );
        }
        let _ = writeln!(
            s,
            "  infill       {:?}: {} particles, {} m wide from {} m, gap {} m, seed {}",
            p.infill.method, p.infill.count, p.infill.width, p.infill.bottom, p.infill.gap, p.seed
        );
        let g = match &self.geometry_file {
            Some(f) => f.display().to_string(),
            None => "inline".into(),
        };
        let _ = writeln!(s, "  geometry     {g}");
        for (i, f) in self.stats.fractions.iter().enumerate() {
            let _ = writeln!(
                s,
                "    fraction {i}: {} {}, ratio {}, density {} kg/m^3, sizes {:?} x {:?} m",
                f.vertices,
                if f.circle { "(disks)" } else { "vertices" },
                f.ratio,
                f.density,
                f.horizontal_sizes,
                f.vertical_sizes
            );
        }
        for (name, role) in [
            ("particle", None),
            ("vertical wall", Some(SurfaceRole::VerticalWall)),
            ("bottom", Some(SurfaceRole::HorizontalWall)),
            ("external", Some(SurfaceRole::External)),
        ] {
            let c = p.pair(role);
            let law = match (c.k_c(), c.stiffness) {
                (Some(k), _) => format!(
                    "k_c {:.1} rad/s ({:.1} Hz), damping ratio {}",
                    k,
                    k / (2.0 * std::f64::consts::PI),
                    c.damping_ratio.unwrap_or(0.0)
                ),
                (None, Some(st)) => format!(
                    "stiffness {st} N/m, damping {} N s/m",
                    c.damping.unwrap_or(0.0)
                ),
                _ => "none".into(),
            };
            let _ = writeln!(
                s,
                "  contact      {name:<13} {law}, friction {}",
                c.friction
            );
        }
        if let Some(f) = &p.feeding {
            let _ = writeln!(
                s,
                "  feeding      drop height {} m, feed speed {} m/s",
                f.drop_height, f.feed_speed
            );
        }
        if let Some(l) = &p.ground_layer {
            let _ = writeln!(
                s,
                "  ground layer {} kg/s, {} kg m^2/s below {} m",
                l.damping, l.angular_damping, l.height
            );
        }
        let c = &p.compaction;
        if c.horizontal_amplitude > 0.0 || c.vertical_amplitude > 0.0 {
            let _ = writeln!(
                s,
                "  compaction   horizontal {} m at {} Hz, vertical {} m at {} Hz",
                c.horizontal_amplitude,
                c.horizontal_frequency,
                c.vertical_amplitude,
                c.vertical_frequency
            );
        }
        let _ = writeln!(
            s,
            "  rest         max speed {} m/s held for {} s",
            p.rest.max_speed, p.rest.hold_time
        );
        s
    }
}

// where a key of the effective parameters was written
struct Origin<'a> {
    model: &'a Source,
    overlay: &'a toml::Table,
    blt: Option<(&'a Source, &'a toml::Table)>,
}

impl Origin<'_> {
    // the source and element path of a dotted key path inside the parameters
    fn locate(&self, keys: &[String]) -> (&Source, ElemPath) {
        let in_overlay = first_present(self.overlay, keys);
        match (&self.blt, in_overlay) {
            (Some((src, table)), false)
                if first_present(table, keys) || self.overlay.is_empty() =>
            {
                (src, path_of(ElemPath::root(), keys))
            }
            _ => (self.model, path_of(ElemPath::root().key("ballast"), keys)),
        }
    }
}

fn first_present(t: &toml::Table, keys: &[String]) -> bool {
    keys.first().is_some_and(|k| t.contains_key(k))
}

fn path_of(mut p: ElemPath, keys: &[String]) -> ElemPath {
    for k in keys {
        match k.parse::<usize>() {
            Ok(i) => p = p.index(i),
            Err(_) => p = p.key(k),
        }
    }
    p
}

fn split_path(path: &str) -> Vec<String> {
    path.split(['.', '[', ']'])
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// The kinds of stage that add grains to the medium: a model with one of them may start with
/// none.
pub const STAGES_THAT_ADD_GRAINS: [&str; 2] = ["pour", "add_particles"];

// a medium of no particles, unless a stage of the model file (`text`) adds them
fn some_particles(params: &BallastParams, text: &str) -> Result<(), ConfigError> {
    if params.infill.count > 0 {
        return Ok(());
    }
    let kinds: Vec<String> = toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|t| t.get("stages").and_then(|s| s.as_array()).cloned())
        .unwrap_or_default()
        .iter()
        .filter_map(|s| s.get("kind").and_then(|k| k.as_str()).map(str::to_string))
        .collect();
    if kinds
        .iter()
        .any(|k| STAGES_THAT_ADD_GRAINS.contains(&k.as_str()))
    {
        return Ok(());
    }
    Err(crate::limits::invalid(
        "infill.count",
        "give at least 1 particle: a medium of none has nothing to fill, compact or load (a model whose [[stages]] pour or add the grains may start empty)",
    ))
}

// recursive merge: tables merge, everything else is replaced by the overlay
fn merge(base: &mut toml::Table, overlay: &toml::Table) {
    for (k, v) in overlay {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Resolves the `[ballast]` section of a model (`section`), whose file is `model` in
/// directory `dir`.
pub fn resolve(
    model: &Arc<Source>,
    section: &toml::Table,
    dir: &Path,
) -> Result<BallastSetup, ModelError> {
    let root = ElemPath::root().key("ballast");
    let mut overlay = section.clone();
    // the .blt file, if any
    let mut blt: Option<(Source, toml::Table, PathBuf)> = None;
    if let Some(v) = overlay.remove("parameters") {
        let at = model.locate(&root.clone().key("parameters"));
        let name = v.as_str().ok_or_else(|| ModelError::InvalidValue {
            at: at.clone(),
            message: "`parameters` must be the path of a .blt file".into(),
        })?;
        let file = dir.join(name);
        let text = std::fs::read_to_string(&file).map_err(|e| ModelError::Io {
            at: at.clone(),
            file: file.clone(),
            message: e.to_string(),
        })?;
        let src = Source::parse(&text, &file)?;
        src.check_version()?;
        let table: toml::Table = toml::from_str(&text).map_err(|e| ModelError::Syntax {
            at: src.locate(&ElemPath::root()),
            message: e.message().to_string(),
        })?;
        blt = Some((src, table, file));
    }
    let mut merged = match &blt {
        Some((_, t, _)) => t.clone(),
        None => toml::Table::new(),
    };
    // the model's box replaces the .blt file's container, and its container the box
    for (given, replaced) in [("box", "container"), ("container", "box")] {
        if overlay.contains_key(given) && !overlay.contains_key(replaced) {
            merged.remove(replaced);
        }
    }
    merge(&mut merged, &overlay);
    let origin = Origin {
        model,
        overlay: &overlay,
        blt: blt.as_ref().map(|(s, t, _)| (s, t)),
    };
    let params: BallastParams = serde_path_to_error::deserialize(toml::Value::Table(merged))
        .map_err(|e| {
            let keys: Vec<String> = e
                .path()
                .iter()
                .filter_map(|s| match s {
                    serde_path_to_error::Segment::Map { key } => Some(key.clone()),
                    serde_path_to_error::Segment::Seq { index } => Some(index.to_string()),
                    _ => None,
                })
                .collect();
            let (src, _) = origin.locate(&keys);
            let prefix = if std::ptr::eq(src, &**model) {
                root.clone()
            } else {
                ElemPath::root()
            };
            src.serde_error(e.path(), e.inner(), &prefix)
        })?;
    let checked = params
        .validate()
        .and_then(|()| some_particles(&params, model.text()));
    checked.map_err(|e| {
        let ConfigError::Invalid { path, message } = &e;
        let keys = split_path(path);
        let (src, p) = origin.locate(&keys);
        ModelError::InvalidValue {
            at: src.locate(&p),
            message: message.clone(),
        }
    })?;
    // the geometry statistics: a file relative to the document that names it, or inline
    let (stats, geometry_file) = match (&params.geometry_file, &params.geometry) {
        (Some(name), None) => {
            let keys = vec!["geometry_file".to_string()];
            let (src, p) = origin.locate(&keys);
            let base = if std::ptr::eq(src, &**model) {
                dir.to_path_buf()
            } else {
                blt.as_ref()
                    .and_then(|(_, _, f)| f.parent().map(Path::to_path_buf))
                    .unwrap_or_else(|| dir.to_path_buf())
            };
            let file = base.join(name);
            let stats = GeometryStats::from_path(&file).map_err(|e| ModelError::InvalidValue {
                at: src.locate(&p),
                message: e.to_string(),
            })?;
            (stats, Some(file))
        }
        (None, Some(stats)) => {
            let keys = vec!["geometry".to_string()];
            let (src, p) = origin.locate(&keys);
            stats.validate().map_err(|e| ModelError::InvalidValue {
                at: src.locate(&p),
                message: e.to_string(),
            })?;
            (stats.clone(), None)
        }
        _ => {
            return Err(ModelError::MissingKey {
                at: model.locate(&root),
                key: "geometry_file".into(),
                hint: "the geometry statistics: a .bst file, or an inline [ballast.geometry] table"
                    .into(),
            });
        }
    };
    let origins = Origins {
        model: model.clone(),
        overlay: overlay.clone(),
        blt: blt
            .as_ref()
            .map(|(s, t, _)| (Arc::new(s.clone()), t.clone())),
    };
    Ok(BallastSetup {
        params,
        stats,
        parameters_file: blt.map(|(_, _, f)| f),
        geometry_file,
        vibrations: Vec::new(),
        raw: None,
        origins,
    })
}
