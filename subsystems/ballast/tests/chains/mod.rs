//! What the chain tests share: the box of 100 test1 pentagons, loading a model's text with the
//! Ballast's section, temporary output directories, and a chain run without pictures or plots.
#![allow(dead_code)]

use mbs_ballast::BallastSection;
use mbs_models::{LoadOptions, LoadedModel, ModelError, SectionRegistry};
use mbs_stages::chain::{ChainConfig, ChainHooks, ChainProgress, ChainReport};
use mbs_stages::{compile_chain, run_chain};
use std::path::{Path, PathBuf};

/// The model library.
pub fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/library")
}

/// A box 1 m wide and 2 m high with 100 test1 pentagons (the box-test1 medium at 100 Hz
/// contacts), named `name`, with `stages`.
pub fn box_model(name: &str, stages: &str) -> String {
    format!(
        r#"version = 1
[model]
name = "{name}"
[integrator]
end_time = 4.0
[output]
every = 50
[ballast]
geometry_file = "{lib}/test1.bst"
seed = 1
[ballast.box]
width = 1.0
height = 2.0
wall_thickness = 0.2
[ballast.infill]
count = 100
width = 0.95
bottom = 0.02
gap = 0.01
[ballast.feeding]
drop_height = 1.2
feed_speed = 1.0
[ballast.contact.particle]
frequency = 100.0
damping_ratio = 0.3
friction = 0.5
[ballast.rest]
max_speed = 0.01
hold_time = 0.2
{stages}
"#,
        lib = library().display()
    )
}

/// Loads a model's text as the file `file` of the library (for its messages and paths).
pub fn try_load(text: &str, file: &str) -> Result<LoadedModel, ModelError> {
    let options = LoadOptions {
        sections: SectionRegistry::new().with(BallastSection),
        ..Default::default()
    };
    mbs_models::load_str(text, &library().join(file), &options)
}

/// An empty temporary directory for one test, `mbs-<prefix>-<name>-<pid>`.
pub fn out_dir(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbs-{prefix}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A whole chain into `out`, with a checkpoint every 0.25 s.
pub fn config(out: &Path) -> ChainConfig {
    ChainConfig {
        out: out.to_path_buf(),
        from: None,
        only: None,
        resume: false,
        checkpoint_every: 0.25,
        force_model_change: false,
    }
}

/// Runs the chain of `loaded` as `cfg` says, telling `progress` of every step.
pub fn run_with(
    loaded: &LoadedModel,
    cfg: &ChainConfig,
    progress: &mut dyn FnMut(&ChainProgress<'_>),
) -> ChainReport {
    let plan = compile_chain(loaded, &mbs_ballast::stages::kinds()).unwrap();
    let mut hooks = ChainHooks {
        frames: Some(std::sync::Arc::new(mbs_ballast::record::MediumFrames)),
        picture: &|_, _, _| Ok(None),
        progress,
        plots: &|_, _| Ok(Vec::new()),
    };
    run_chain(loaded, &plan, cfg, &mut hooks).unwrap()
}
