//! The entry points: a model file's text is parsed into the schema ([`parse_str`]) and
//! compiled into a [`LoadedModel`] ([`load`], [`load_with`], [`load_str`]).

use super::Compiler;
use super::stages::{StageCut, dof_bodies, stage_of_bodies};
use crate::error::{Location, ModelError};
use crate::loaded::{LoadOptions, LoadedModel, RawSection};
use crate::schema::ModelFile;
use crate::section::{CompiledSection, SectionRegistry};
use crate::source::{ElemPath, Source};
use crate::stage::RawStage;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Reads and loads a model file with default options (no subsystem sections registered).
pub fn load(path: &Path) -> Result<LoadedModel, ModelError> {
    load_with(path, &LoadOptions::default())
}

/// Reads and loads a model file.
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<LoadedModel, ModelError> {
    load_str(&read_text(path)?, path, options)
}

/// The text of a file the loader reads (a model file, or another TOML document whose errors
/// are located as a model file's); one that cannot be read is an error at its line 1.
pub fn read_text(path: &Path) -> Result<String, ModelError> {
    std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        at: Location {
            file: Arc::from(path),
            line: 1,
            column: 1,
            path: String::new(),
        },
        file: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Parses the text of a model file, without compiling it; the sections of `registry` are
/// kept raw in [`ModelFile::sections`].
pub fn parse_str(
    text: &str,
    path: &Path,
    registry: &SectionRegistry,
) -> Result<ModelFile, ModelError> {
    let src = Source::parse(text, path)?;
    parse_source(&src, registry)
}

fn parse_source(src: &Source, registry: &SectionRegistry) -> Result<ModelFile, ModelError> {
    src.check_version()?;
    let syntax = |e: toml::de::Error| ModelError::Syntax {
        at: src.locate(&ElemPath::root()),
        message: e.message().to_string(),
    };
    // the registered sections are set aside raw; the rest is the schema's
    let doc = toml::de::DeTable::parse(&src.text).map_err(syntax)?;
    let span = doc.span();
    let mut rest = doc.into_inner();
    let mut raw: toml::Table = toml::from_str(&src.text).map_err(syntax)?;
    // the stages are read generically, their kinds' keys kept raw
    rest.remove("stages");
    let stages = match raw.remove("stages") {
        Some(v) => crate::schema::read_stages(src, v)?,
        None => Vec::new(),
    };
    let mut sections = std::collections::BTreeMap::new();
    for key in registry.keys() {
        rest.remove(key);
        if let Some(toml::Value::Table(t)) = raw.remove(key) {
            sections.insert(key.to_string(), t);
        }
    }
    let de = toml::de::Deserializer::from(toml::Spanned::new(span, rest));
    let mut file: ModelFile = serde_path_to_error::deserialize(de).map_err(|e| {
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
    })?;
    file.sections = sections;
    file.stages = stages;
    Ok(file)
}

// the file's sections, each compiled by its registered compiler
fn compile_sections(
    src: &Arc<Source>,
    file: &ModelFile,
    path: &Path,
    dir: &Path,
    registry: &SectionRegistry,
) -> Result<Vec<Arc<dyn CompiledSection>>, ModelError> {
    let mut out = Vec::new();
    for (key, table) in &file.sections {
        let Some(compiler) = registry.get(key) else {
            continue;
        };
        let raw = RawSection::new(key, table.clone(), path, src.clone());
        out.push(compiler.compile(raw, dir)?);
    }
    Ok(out)
}

/// Loads a model from its text; `path` names it in messages and anchors relative paths (URDF
/// files, plugin libraries, the files a section names).
///
/// A file whose `[[stages]]` add bodies is compiled whole first (its errors are those of the
/// file without stages), then without them (the base model) and for each other such stage,
/// with the bodies of the stages up to it; each stage's model is renumbered to extend the one
/// before it ([`mbs_core::Model::extended_to`]).
pub fn load_str(text: &str, path: &Path, options: &LoadOptions) -> Result<LoadedModel, ModelError> {
    let src = Arc::new(Source::parse(text, path)?);
    let file = parse_source(&src, &options.sections)?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("."));
    let sections = compile_sections(&src, &file, path, &dir, &options.sections)?;
    let stage_of = stage_of_bodies(&src, &file)?;
    let dof_body = if stage_of.is_empty() {
        Default::default()
    } else {
        dof_bodies(&file)
    };
    let plugins = mbs_plugin_host::PluginRegistry::new();
    // the model with the bodies of the stages up to `upto` (`None`: the base model)
    let compile = |upto: Option<usize>| {
        Compiler {
            src: &src,
            file: &file,
            dir: dir.clone(),
            options,
            bodies: Vec::new(),
            joints: Vec::new(),
            plugins: &plugins,
            sections: &sections,
            stages: StageCut {
                stage_of: &stage_of,
                dof_body: &dof_body,
                upto,
            },
        }
        .compile()
    };
    // the whole model first, so that its errors are those of the file without stages (a
    // name missing in a partial model is listed as unknown among fewer names)
    let last_adding = file.stages.iter().rposition(|s| !s.bodies.is_empty());
    let mut whole = match last_adding {
        Some(k) => Some(compile(Some(k))?.0),
        None => None,
    };
    let (model, sim_options, imported, output) = compile(None)?;
    let model = Arc::new(model);
    let stages: Vec<RawStage> = file
        .stages
        .iter()
        .enumerate()
        .map(|(i, s)| RawStage::new(i, s, src.clone()))
        .collect();
    let mut stage_models = Vec::with_capacity(stages.len());
    let mut current = model.clone();
    for s in &stages {
        // a stage that adds no bodies runs under the model before it
        if !s.bodies.is_empty() {
            let full = if Some(s.index) == last_adding
                && let Some(m) = whole.take()
            {
                m
            } else {
                compile(Some(s.index))?.0
            };
            let extended = current.extended_to(&full).map_err(|e| ModelError::Build {
                at: s.locate(""),
                message: format!(
                    "the model of stage \"{}\" does not extend the model before it: {e}",
                    s.name
                ),
            })?;
            current = Arc::new(extended);
        }
        stage_models.push(current.clone());
    }
    Ok(LoadedModel {
        model,
        options: sim_options,
        file,
        imported,
        sections,
        output,
        source_path: path.to_path_buf(),
        stages,
        stage_models,
        source: src,
    })
}
