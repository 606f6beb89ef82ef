//! The `[ballast]` section's part in compiling: its parameters are resolved
//! ([`crate::ballast`]), its hard box joins the main system, its raw table is kept for the
//! subsystem, and it makes the integrator defaults those of a granular medium (see
//! [`super::options`]).

use super::Compiler;
use crate::ballast::BallastSetup;
use crate::error::ModelError;
use crate::loaded::RawSection;
use crate::schema::ModelFile;
use crate::source::{ElemPath, Source};
use mbs_core::{Body, Joint, NamedDrive};
use std::path::Path;
use std::sync::Arc;

/// Safety factor of the automatic explicit step of a model with a `[ballast]` section that
/// gives neither `step` nor `auto_step` (dimensionless; docs/integrator-study.md).
pub const GRANULAR_AUTO_STEP: f64 = 0.5;

// the section's parameters and geometry, resolved against the files it names
pub(super) fn resolve(
    src: &Arc<Source>,
    file: &ModelFile,
    dir: &Path,
) -> Result<Option<BallastSetup>, ModelError> {
    match &file.ballast {
        Some(table) => Ok(Some(crate::ballast::resolve(src, table, dir)?)),
        None => Ok(None),
    }
}

// the section as written, for the subsystem to read with its own types
pub(super) fn raw_section(src: &Arc<Source>, file: &ModelFile, path: &Path) -> Option<RawSection> {
    file.ballast.as_ref().map(|table| {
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
    })
}

impl Compiler<'_> {
    // a granular medium runs explicit at half its stable step unless the file says otherwise:
    // the implicit methods reject many steps at impacts and were two to three times slower at
    // the same accuracy (docs/integrator-study.md)
    pub(super) fn granular(&self) -> bool {
        self.file.ballast.is_some()
    }

    // the hard box of the ballast joins the main system (its names are reserved)
    pub(super) fn add_ballast_box(
        &self,
        bodies: &mut Vec<Body>,
        joints: &mut Vec<Joint>,
        drives: &mut Vec<NamedDrive>,
    ) -> Result<(), ModelError> {
        let Some(params) = self.ballast else {
            return Ok(());
        };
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
        Ok(())
    }
}
