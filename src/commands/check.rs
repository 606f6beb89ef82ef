//! `ballast check`: loads a model, builds its simulation, and prints what it contains.

use super::{Failure, input, load};
use crate::cli::IntegratorArgs;
use std::path::{Path, PathBuf};

/// `ballast check`: the summary text of the model and of each of its sections.
pub fn check(model: &Path, plugin_dirs: &[PathBuf]) -> Result<String, Failure> {
    let args = IntegratorArgs {
        plugin_dirs: plugin_dirs.to_vec(),
        ..Default::default()
    };
    let loaded = input(load(model, &args))?;
    let mut s = format!("{}", loaded.summary());
    for section in &loaded.sections {
        s.push_str(&section.summary());
    }
    // a model that loads must also build: its subsystems are checked here
    input(loaded.simulation())?;
    Ok(s)
}
