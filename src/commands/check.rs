//! `ballast check`: loads a model, builds its simulation, compiles its stages, and prints
//! what it contains.

use super::{Failure, input, load};
use crate::cli::IntegratorArgs;
use mbs_core::Method;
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
    let sim = input(loaded.simulation())?;
    s.push_str(&step_line(&sim));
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

// the step the run takes beside the explicit stable step of the model's stiffest contact
fn step_line(sim: &mbs_core::Simulation) -> String {
    let o = sim.options();
    let chosen = sim.nominal_step();
    let Some(stable) = sim.stable_step() else {
        return format!("step: {chosen:.3e} s (no subsystem names a stable step)\n");
    };
    let how = match (o.auto_step, o.method.is_explicit()) {
        (Some(safety), _) => format!("automatic, safety {safety}"),
        (None, true) if chosen > stable => "fixed, ABOVE the stable step: a run refuses it".into(),
        (None, true) => "fixed".into(),
        (None, false) => "fixed, implicit method".into(),
    };
    // the other explicit method's stable step, which may be the better choice: symplectic
    // Euler's is 1.59 times velocity Verlet's on the library's box
    let other = match o.method {
        Method::SymplecticEuler => Some(Method::VelocityVerlet),
        Method::VelocityVerlet => Some(Method::SymplecticEuler),
        _ => None,
    };
    let beside = other
        .and_then(|m| sim.stable_step_of(m).map(|h| (m, h)))
        .map_or(String::new(), |(m, h)| {
            format!(" ({}'s: {h:.3e} s)", m.name())
        });
    format!(
        "step: {chosen:.3e} s ({how}); explicit stable step {stable:.3e} s, {:.2} of it{beside}\n",
        chosen / stable
    )
}
