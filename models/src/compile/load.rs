//! The entry points: a model file's text is parsed into the schema ([`parse_str`]) and
//! compiled into a [`LoadedModel`] ([`load`], [`load_with`], [`load_str`]).

use super::Compiler;
use crate::error::{Location, ModelError};
use crate::loaded::{LoadOptions, LoadedModel};
use crate::schema::ModelFile;
use crate::source::{ElemPath, Source};
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    let ballast_setup = super::ballast::resolve(&src, &file, &dir)?;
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
    let (model, options, imported, output) = c.compile()?;
    let ballast = super::ballast::raw_section(&src, &file, path);
    Ok(LoadedModel {
        model: Arc::new(model),
        options,
        file,
        imported,
        ballast,
        ballast_setup,
        output,
        source_path: path.to_path_buf(),
    })
}
