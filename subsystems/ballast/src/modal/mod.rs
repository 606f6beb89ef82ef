//! The linear analysis of a model with (or without) a medium: its eigenfrequencies and modes
//! about the current state ([`mbs_core::analysis::modes`]), the manual's resonance check, a
//! warning when the state is not at rest, and the files a user reads (`files.rs`: the
//! frequency table, the summary, a picture per mode).

pub mod files;
mod picture;
pub mod resonance;

pub use picture::mode_picture;
pub use resonance::{PairFrequencies, Resonance};

use crate::ballast::Ballast;
use mbs_core::Simulation;
use mbs_core::analysis::modes::{ModalAnalysis, ModalError, ModalOptions, analyse_linearization};
use serde::Serialize;
use std::time::Instant;

/// What a linear analysis found.
#[derive(Clone, Debug, Serialize)]
pub struct ModalReport {
    /// The modes.
    pub analysis: ModalAnalysis,
    /// The resonance check.
    pub resonance: Resonance,
    /// Warnings about the state (not at rest).
    pub warnings: Vec<String>,
    /// Particles of the medium (0 without one).
    pub particles: usize,
    /// Wall time of the analysis (s).
    pub wall_seconds: f64,
}

/// The linear analysis of `sim` at its current state, checked against the planned
/// vibration frequencies `vibration_hz` (Hz). The run is left as it was.
pub fn report(
    sim: &mut Simulation,
    options: &ModalOptions,
    vibration_hz: &[f64],
) -> Result<ModalReport, ModalError> {
    let wall = Instant::now();
    let medium = sim.find::<Ballast>();
    let (lin, pairs) = sim.linearize_with(|s| {
        medium.map_or_else(Vec::new, |h| resonance::contact_frequencies(s.get(h)))
    })?;
    let analysis = analyse_linearization(sim, &lin, options)?;
    let eigen: Vec<f64> = analysis.modes.iter().map(|m| m.frequency).collect();
    let resonance = resonance::check(pairs, &eigen, vibration_hz);
    let mut warnings = Vec::new();
    let mut particles = 0;
    if let Some(h) = medium {
        let (b, x) = sim.with_coords(h);
        particles = b.len();
        let rest = b.params().rest.max_speed;
        let fastest = (0..b.len())
            .map(|i| x.v[3 * i].hypot(x.v[3 * i + 1]))
            .fold(0.0, f64::max);
        if particles > 0 && resonance.pairs.is_empty() {
            warnings.push(
                "the medium touches nothing (no contacts): every particle is a free body; fill it first (ballast fill, or a fill stage) and analyse its checkpoint".into(),
            );
        }
        if fastest > rest {
            warnings.push(format!(
                "the state is not at rest: kinetic energy {:.4e} J, the fastest particle moves at {fastest:.4e} m/s, above the rest speed {rest} m/s; the modes describe small motion about a moving state",
                analysis.kinetic_energy
            ));
        }
    } else if analysis.kinetic_energy > 0.0 {
        warnings.push(format!(
            "the state is not at rest: kinetic energy {:.4e} J; the modes describe small motion about a moving state",
            analysis.kinetic_energy
        ));
    }
    if options.damped && analysis.modes.iter().any(|m| m.damping_ratio.is_none()) {
        warnings.push(format!(
            "the damped modes were not computed: the state-space form is solved densely up to {} dofs, and this system keeps {}",
            options.damped_limit,
            analysis.dofs - analysis.free_dofs
        ));
    }
    if !analysis.unstable.is_empty() {
        warnings.push(format!(
            "{} unstable mode(s) (negative omega^2, lowest {:.4e} 1/s^2): the state is not a stable equilibrium",
            analysis.unstable.len(),
            analysis.unstable[0]
        ));
    }
    Ok(ModalReport {
        analysis,
        resonance,
        warnings,
        particles,
        wall_seconds: wall.elapsed().as_secs_f64(),
    })
}

/// The vibration frequencies (Hz) a model plans: its `[ballast.compaction]` frequencies and
/// the `frequency` of its `vibrocompaction` stages.
pub fn planned_vibrations(loaded: &mbs_models::LoadedModel) -> Vec<f64> {
    let mut f = Vec::new();
    if let Some(setup) = loaded.section::<crate::section::BallastSetup>() {
        let c = &setup.params.compaction;
        for (a, hz) in [
            (c.horizontal_amplitude, c.horizontal_frequency),
            (c.vertical_amplitude, c.vertical_frequency),
        ] {
            if a > 0.0 && hz > 0.0 {
                f.push(hz);
            }
        }
    }
    for st in &loaded.stages {
        if st.kind == "vibrocompaction"
            && let Some(hz) = st.table.get("frequency").and_then(|v| v.as_float())
        {
            f.push(hz);
        }
    }
    f
}

/// Why a restored state is not one of the model's.
#[derive(Debug, thiserror::Error)]
#[error(
    "particle {index} (id {id}) lies at (u, w) = ({u:.4}, {w:.4}) m, outside the model's box or container (u from {u_lo} to {u_hi} m, bottom at {bottom} m): the state belongs to another model"
)]
pub struct StateMismatch {
    /// Index of the particle.
    pub index: usize,
    /// Its id.
    pub id: u64,
    /// Its centre (m).
    pub u: f64,
    /// Its centre (m).
    pub w: f64,
    /// The interior's sides and bottom (m).
    pub u_lo: f64,
    /// The interior's right side (m).
    pub u_hi: f64,
    /// The interior's bottom (m).
    pub bottom: f64,
}

/// Checks that the medium of a restored state fits the model it was restored under: every
/// particle inside the box or container's interior, within its own size (a vibrating box
/// moves by its amplitude, far less). A state of another model (a wider base) fails here.
pub fn check_state_fits(sim: &Simulation) -> Result<(), StateMismatch> {
    let Some(h) = sim.find::<Ballast>() else {
        return Ok(());
    };
    let (b, x) = sim.with_coords(h);
    let i = b.params().interior();
    for k in 0..b.len() {
        let r = b.shapes()[k].radius;
        let (u, w) = (x.q[3 * k], x.q[3 * k + 1]);
        if !(u >= i.u_lo - r && u <= i.u_hi + r && w >= i.bottom - r) {
            return Err(StateMismatch {
                index: k,
                id: b.info()[k].id,
                u,
                w,
                u_lo: i.u_lo,
                u_hi: i.u_hi,
                bottom: i.bottom,
            });
        }
    }
    Ok(())
}
