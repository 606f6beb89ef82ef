//! Stages in compiling: which stage adds each staged body (checked against the file's bodies,
//! joints and URDF includes), and what the compile of the model in force during a stage
//! leaves out: the bodies of later stages, their joints and the force elements that name
//! them. Drives and the sections' parts are never left out.

use super::Compiler;
use super::forces::named_bodies_and_dofs;
use crate::error::ModelError;
use crate::schema::{ChainElement, ForceDef, ModelFile};
use crate::source::{ElemPath, Source};
use std::collections::HashMap;

/// The stage that adds each staged body, by body name; a body not in it is in the base model.
pub(super) type StageOf = HashMap<String, usize>;

/// The stages' `bodies` checked against the file: every name is a `[[bodies]]` entry, added
/// by one stage only, and joins with its parent or after it. Returns the stage of each
/// staged body.
pub(super) fn stage_of_bodies(src: &Source, file: &ModelFile) -> Result<StageOf, ModelError> {
    let root = ElemPath::root().key("stages");
    let mut stage_of = StageOf::new();
    // where each staged body is listed
    let mut listed: HashMap<&str, ElemPath> = HashMap::new();
    for (i, s) in file.stages.iter().enumerate() {
        for (j, b) in s.bodies.iter().enumerate() {
            let p = root.clone().index(i).key("bodies").index(j);
            if !file.bodies.iter().any(|d| d.name == *b) {
                return Err(ModelError::UnknownReference {
                    at: src.locate(&p),
                    what: "body",
                    name: b.clone(),
                    known: file.bodies.iter().map(|d| d.name.clone()).collect(),
                });
            }
            if let Some(first) = listed.get(b.as_str()) {
                let by = stage_of
                    .get(b)
                    .map_or("", |&k| file.stages[k].name.as_str());
                return Err(ModelError::InvalidValue {
                    at: src.locate(&p),
                    message: format!(
                        "body \"{b}\" is already added by stage \"{by}\" (line {}); a body joins \
                         the model once",
                        src.line_of(first)
                    ),
                });
            }
            listed.insert(b, p);
            stage_of.insert(b.clone(), i);
        }
    }
    // a body joins with its parent or after it
    let stage = |b: &str| stage_of.get(b).copied();
    let too_early = |parent: &str, child: String| ModelError::InvalidValue {
        at: listed
            .get(parent)
            .map_or_else(|| src.locate(&root), |p| src.locate(p)),
        message: format!(
            "body \"{parent}\" is the parent of {child}: a stage adds a body with its parent or \
             after it"
        ),
    };
    for (k, j) in file.joints.iter().enumerate() {
        if let Some(ps) = stage(&j.parent)
            && stage(&j.body) < Some(ps)
        {
            let joins = match stage(&j.body) {
                None => "in the base model".to_string(),
                Some(c) => format!("with stage \"{}\"", file.stages[c].name),
            };
            let line = src.line_of(&ElemPath::root().key("joints").index(k));
            let child = format!(
                "\"{}\" (joint \"{}\", line {line}), which joins earlier, {joins}",
                j.body, j.name
            );
            return Err(too_early(&j.parent, child));
        }
    }
    for (k, inc) in file.urdf.iter().enumerate() {
        if stage(&inc.parent).is_some() {
            let line = src.line_of(&ElemPath::root().key("urdf").index(k));
            let child = format!(
                "the URDF include \"{}\" (line {line}), whose bodies are in the base model",
                inc.file
            );
            return Err(too_early(&inc.parent, child));
        }
    }
    Ok(stage_of)
}

/// The body of the joint that declares each dof of the file's joints, by dof name.
pub(super) fn dof_bodies(file: &ModelFile) -> HashMap<String, String> {
    let mut out = HashMap::new();
    for j in &file.joints {
        for (c, el) in j.chain.iter().enumerate() {
            if let ChainElement::Tv { dof, .. } | ChainElement::Rv { dof, .. } = el {
                let name = dof.clone().unwrap_or_else(|| format!("{}[{c}]", j.name));
                out.insert(name, j.body.clone());
            }
        }
    }
    out
}

impl Compiler<'_> {
    /// True when the body joins in a stage after the one compiled.
    pub(super) fn held_out(&self, body: &str) -> bool {
        self.stages
            .stage_of
            .get(body)
            .is_some_and(|&s| Some(s) > self.stages.upto)
    }

    /// True when a force element names a body held out, directly or through one of its dofs.
    pub(super) fn force_held_out(&self, f: &ForceDef) -> bool {
        if self.stages.stage_of.is_empty() {
            return false;
        }
        let (bodies, dofs) = named_bodies_and_dofs(f);
        bodies.into_iter().any(|b| self.held_out(b))
            || dofs.into_iter().any(|d| {
                self.stages
                    .dof_body
                    .get(d)
                    .is_some_and(|b| self.held_out(b))
            })
    }
}

/// What one compile includes of the stages: the stage of each staged body and the stage
/// compiled (`None`: the base model).
pub(super) struct StageCut<'a> {
    /// The stage that adds each staged body.
    pub(super) stage_of: &'a StageOf,
    /// The body of each dof of the file's joints.
    pub(super) dof_body: &'a HashMap<String, String>,
    /// The last stage whose bodies are in (`None`: none are).
    pub(super) upto: Option<usize>,
}
