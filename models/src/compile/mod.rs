//! `schema -> compile -> mbs_core::Model`: names are resolved, values checked, URDF includes
//! imported, and every failure is located in the file.
//!
//! One step per file, in the order the compiler takes them: the URDF includes
//! (`urdf_includes.rs`), the integrator options (`options.rs`), bodies and their outlines
//! (`bodies.rs`), drives (`drives.rs`), joints and their chains (`joints.rs`), the parts the
//! subsystems' sections add (`sections.rs`), force elements (`forces/`, one file per family of
//! kinds) and the output (`output.rs`). Names are checked in `names.rs`; errors of the core's
//! own checks are mapped back to the element that caused them in `build_error.rs`. The entry
//! points are in `load.rs`. A file with `[[stages]]` that add bodies compiles once per such
//! stage, each time without the bodies of later stages (`stages.rs`).

mod bodies;
mod build_error;
mod drives;
mod forces;
mod joints;
mod load;
mod names;
mod options;
mod output;
mod sections;
mod stages;
mod urdf_includes;

pub use load::{load, load_str, load_with, parse_str, read_text};

use crate::error::{Location, ModelError};
use crate::loaded::{LoadOptions, OutputOptions};
use crate::schema::{BodyDef, JointDef, ModelFile};
use crate::source::{ElemPath, Source};
use crate::urdf::ImportedRobot;
use mbs_core::math::{Pose2, Vec2};
use mbs_core::{Model, ModelParts, SimOptions};
use std::collections::HashMap;
use std::path::PathBuf;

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
    plugins: &'a mbs_plugin_host::PluginRegistry,
    // the stages whose bodies this compile includes
    stages: stages::StageCut<'a>,
    // the compiled sections of the subsystems, whose parts join the main system
    sections: &'a [std::sync::Arc<dyn crate::section::CompiledSection>],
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

    fn compile(
        &mut self,
    ) -> Result<(Model, SimOptions, Vec<ImportedRobot>, OutputOptions), ModelError> {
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
        if let Some(g) = ms
            .gravity
            .iter()
            .find(|g| g.abs() > crate::limits::MAX_GRAVITY)
        {
            return Err(self.invalid(
                &root.clone().key("model").key("gravity"),
                format!(
                    "gravity's components must be at most {:e} m/s^2, got {}",
                    crate::limits::MAX_GRAVITY,
                    crate::limits::shown(*g)
                ),
            ));
        }

        // file bodies and joints, then those of the URDF includes
        // (without the bodies of later stages and their joints)
        for (i, b) in self.file.bodies.iter().enumerate() {
            if self.held_out(&b.name) {
                continue;
            }
            self.bodies.push(Entry {
                def: b.clone(),
                path: root.clone().key("bodies").index(i),
                from_file: true,
            });
        }
        for (i, j) in self.file.joints.iter().enumerate() {
            if self.held_out(&j.body) {
                continue;
            }
            self.joints.push(Entry {
                def: j.clone(),
                path: root.clone().key("joints").index(i),
                from_file: true,
            });
        }
        let imported = self.import_urdfs()?;

        let options = self.sim_options()?;
        let structure = self.structure()?;
        let frames = self.initial_frames()?;
        let forces = self.forces(&structure, &frames)?;
        let Structure {
            mut parts,
            dof_path,
            dof_index,
            ..
        } = structure;
        parts.forces = forces;
        let model = Model::build(parts).map_err(|e| self.build_error(e, &dof_path))?;
        for section in self.sections {
            section.check_model(&model)?;
        }
        let output = self.output(&model, &dof_index)?;
        Ok((model, options, imported, output))
    }

    // everything but the forces: bodies, drives, joints and dofs, and the sections' parts
    fn structure(&self) -> Result<Structure, ModelError> {
        let (mut bodies, body_index) = self.bodies()?;
        let (mut drives, drive_index) = self.drives()?;
        let (mut joints, dofs) = self.joints(&body_index, &drive_index)?;
        self.add_section_parts(&mut bodies, &mut joints, &mut drives)?;
        Ok(Structure {
            parts: ModelParts {
                name: self.file.model.name.clone(),
                plane: self.file.model.plane,
                gravity: vec2(self.file.model.gravity),
                bodies,
                joints,
                dofs: dofs.dofs,
                drives,
                forces: Vec::new(),
            },
            body_index,
            dof_index: dofs.index,
            drive_index,
            dof_path: dofs.path,
        })
    }

    // the world pose of every body frame at t = 0, from a model without forces (for the
    // default free lengths of point springs)
    fn initial_frames(&self) -> Result<HashMap<String, Pose2>, ModelError> {
        let s = self.structure()?;
        let prelim = Model::build(s.parts).map_err(|e| self.build_error(e, &s.dof_path))?;
        let q: Vec<f64> = prelim.dofs.iter().map(|d| d.initial_value).collect();
        let v = vec![0.0; q.len()];
        let mut kin = Vec::new();
        mbs_core::kinematics::compute(&prelim, &q, &v, 0.0, &mut kin);
        Ok(prelim
            .bodies
            .iter()
            .zip(&kin)
            .map(|(b, k)| (b.name.clone(), k.frame))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mbs_core::{DofId, DofKind};
    use std::path::Path;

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
