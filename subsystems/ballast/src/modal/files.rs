//! The files of a linear analysis: `frequencies.csv` (one row per mode), their plot
//! `frequencies.png` with the planned vibration and the lowest contact frequency, a picture
//! per mode (`mode-01.png`, ...), and the summary's text.

use super::ModalReport;
use super::picture::mode_picture;
use crate::ballast::Ballast;
use mbs_core::Simulation;
use mbs_io::plot::{PLOT_HEIGHT, PLOT_WIDTH};
use mbs_io::{Curve, IoError, PlotSpec};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The header of `frequencies.csv`.
pub const FREQUENCIES_HEADER: &str = "index,omega_rad_s,f_hz,damping_ratio,damped_f_hz,participation_horizontal,participation_vertical,participation_rotational";

/// `frequencies.csv`: the elastic modes ascending; the damping columns are empty when the
/// damped modes were not computed.
pub fn frequencies_csv(r: &ModalReport) -> String {
    let mut s = String::from(FREQUENCIES_HEADER);
    s.push('\n');
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.12e}"));
    for (i, m) in r.analysis.modes.iter().enumerate() {
        let _ = writeln!(
            s,
            "{},{:.12e},{:.12e},{},{},{:.6},{:.6},{:.6}",
            i + 1,
            m.omega,
            m.frequency,
            opt(m.damping_ratio),
            opt(m.damped_frequency),
            m.participation[0],
            m.participation[1],
            m.participation[2]
        );
    }
    s
}

/// Writes `frequencies.csv` and the pictures of the first `pictures` modes (when there is a
/// medium) into `dir`, atomically; returns their paths.
pub fn write(
    r: &ModalReport,
    sim: &Simulation,
    dir: &Path,
    pictures: usize,
    width: u32,
) -> Result<Vec<PathBuf>, IoError> {
    std::fs::create_dir_all(dir).map_err(|e| IoError::file("creating", dir, e))?;
    let mut files = Vec::new();
    let csv = dir.join("frequencies.csv");
    mbs_io::write_atomic(&csv, frequencies_csv(r).as_bytes())
        .map_err(|e| IoError::file("writing", &csv, e))?;
    files.push(csv);
    if !r.analysis.modes.is_empty() {
        let png = dir.join("frequencies.png");
        mbs_io::line_plot_png(&png, &frequency_plot(r), PLOT_WIDTH, PLOT_HEIGHT)?;
        files.push(png);
    }
    if let Some(h) = sim.find::<Ballast>().filter(|h| !sim.get(*h).is_empty()) {
        for (i, m) in r.analysis.modes.iter().take(pictures).enumerate() {
            let png = mode_picture(sim, h, &m.shape, width)?;
            let p = dir.join(format!("mode-{:02}.png", i + 1));
            mbs_io::write_atomic(&p, &png).map_err(|e| IoError::file("writing", &p, e))?;
            files.push(p);
        }
    }
    Ok(files)
}

/// The plot of the eigenfrequencies against their index, with a level line at each planned
/// vibration frequency and at the lowest contact partial frequency (the manual's condition
/// wants every eigenfrequency below the contacts' and the vibration away from them).
pub fn frequency_plot(r: &ModalReport) -> PlotSpec {
    let modes = &r.analysis.modes;
    let n = modes.len() as f64;
    let level = |label: String, f: f64| Curve {
        label,
        points: vec![(1.0, f), (n.max(2.0), f)],
        marks: false,
    };
    let mut curves = vec![Curve {
        label: "eigenfrequency".into(),
        points: modes
            .iter()
            .enumerate()
            .map(|(i, m)| ((i + 1) as f64, m.frequency))
            .collect(),
        marks: true,
    }];
    for &f in &r.resonance.vibration_hz {
        curves.push(level(format!("vibration {f:.4} Hz"), f));
    }
    if let Some(f) = r.resonance.lowest_contact_hz {
        curves.push(level(format!("lowest contact {f:.4} Hz"), f));
    }
    PlotSpec {
        title: format!(
            "eigenfrequencies at t = {:.4} s ({} dofs)",
            r.analysis.t, r.analysis.dofs
        ),
        x_label: "mode".into(),
        y_label: "f (Hz)".into(),
        curves,
    }
}

/// The report in a few lines for a person.
pub fn summary_text(r: &ModalReport) -> String {
    let a = &r.analysis;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "linear analysis at t = {:.6} s: {} dofs ({} particles), {} solver, {:.3} s",
        a.t,
        a.dofs,
        r.particles,
        a.solver.name(),
        r.wall_seconds
    );
    let _ = writeln!(
        s,
        "zero modes: {} ({} free dofs left out); unstable modes: {}; |K - K^T|/|K| = {:.3e}",
        a.zero_modes,
        a.free_dofs,
        a.unstable.len(),
        a.asymmetry
    );
    let _ = writeln!(s, "lowest elastic eigenfrequencies (Hz):");
    for (i, m) in a.modes.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {:>3}  {:>12.4}  (h {:.2}, v {:.2}, r {:.2}){}",
            i + 1,
            m.frequency,
            m.participation[0],
            m.participation[1],
            m.participation[2],
            m.damping_ratio
                .map_or(String::new(), |z| format!("  damping ratio {z:.4}"))
        );
    }
    let _ = writeln!(s, "resonance: {}", r.resonance.verdict);
    for w in &r.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}
