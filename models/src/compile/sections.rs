//! The subsystems' sections in compiling: the main-system parts they add (the Ballast
//! subsystem's hard box) join the structure after the file's own, their reserved body names
//! are checked, and their integrator defaults complete the `[integrator]` section (see
//! [`super::options`]).

use super::Compiler;
use crate::error::ModelError;
use crate::section::IntegratorDefaults;
use crate::source::ElemPath;
use mbs_core::drive::DriveError;
use mbs_core::{Body, Drive, Joint, NamedDrive};

impl Compiler<'_> {
    // the integrator defaults of the first section that proposes some
    pub(super) fn integrator_defaults(&self) -> Option<IntegratorDefaults> {
        self.sections.iter().find_map(|s| s.integrator_defaults())
    }

    // the sections' main-system parts join the structure (their reserved names may not be
    // the file's)
    pub(super) fn add_section_parts(
        &self,
        bodies: &mut Vec<Body>,
        joints: &mut Vec<Joint>,
        drives: &mut Vec<NamedDrive>,
    ) -> Result<(), ModelError> {
        for section in self.sections {
            for e in &self.bodies {
                if section.reserved_bodies().contains(&e.def.name.as_str()) {
                    return Err(self.invalid(
                        &self.name_path(&e.path, e.from_file),
                        format!(
                            "\"{}\" is the name of a body of the [{}] section",
                            e.def.name,
                            section.key()
                        ),
                    ));
                }
            }
            let parts = section.main_parts(bodies.len(), drives.len());
            // a section's drive that cannot be used is the section's error, at the section
            for d in &parts.drives {
                if let Some(e) = drive_fault(&d.drive) {
                    return Err(self.invalid(
                        &ElemPath::root().key(section.key()),
                        format!(
                            "the drive \"{}\" this section adds is unusable: {e}",
                            d.name
                        ),
                    ));
                }
            }
            bodies.extend(parts.bodies);
            joints.extend(parts.joints);
            drives.extend(parts.drives);
        }
        Ok(())
    }
}

// why a drive (or a term of a sum) cannot be used, if it cannot
fn drive_fault(d: &Drive) -> Option<DriveError> {
    match d {
        Drive::Sum { terms } => terms.iter().find_map(drive_fault),
        d => d.validate().err(),
    }
}
