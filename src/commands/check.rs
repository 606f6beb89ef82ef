//! `ballast check`: loads a model, builds its simulation, compiles its stages, and prints
//! what it contains.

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
    // and its stages compile, each against the model in force during it
    if !loaded.stages.is_empty() {
        let plan = input(mbs_stages::compile_chain(
            &loaded,
            &mbs_ballast::stages::kinds(),
        ))?;
        s.push_str("stages compiled:\n");
        for st in &plan.stages {
            s.push_str(&format!(
                "  {}  {} ({}), at most {} s{}\n",
                st.dir_name(),
                st.name,
                st.kind,
                st.duration,
                match st.drives.is_empty() {
                    true => String::new(),
                    false => format!(", runs {}", st.drives.join(", ")),
                }
            ));
        }
    }
    Ok(s)
}
