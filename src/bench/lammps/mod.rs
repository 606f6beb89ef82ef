//! The peer in the same run: LAMMPS (`lmp`, Debian's `lammps`, installed by
//! `bench/peers/lammps/install.sh`) on the grains of a disk pile scene, started from the very
//! positions, sizes and masses Ballast starts from, and the end of its run measured with
//! Ballast's own measures (top level, packing fraction, contacts).

mod deck;
mod output;

pub use deck::{DeckError, MatchedLaw, data_file, input_script, matched_law};
pub use output::{LoopTime, final_positions, loop_time, printed_mass};

use super::PileEnd;
use anyhow::{Context, Result, anyhow, bail};
use mbs_ballast::Ballast;
use mbs_ballast::scenes::PileScene;
use mbs_core::{SimOptions, Simulation};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The figures of the peer's run of a scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PeerResult {
    /// Scene name.
    pub scene: String,
    /// The peer's name and version line.
    pub code: String,
    /// Step (s).
    pub step: f64,
    /// Steps.
    pub steps: u64,
    /// Model time (s).
    pub model_seconds: f64,
    /// Wall time of the peer's time loop, as it reports it (s).
    pub wall_seconds: f64,
    /// Wall time of the whole peer process, reading its data included (s).
    pub process_seconds: f64,
    /// Model seconds per wall second (of the time loop).
    pub model_seconds_per_second: f64,
    /// The peer's matched constants.
    pub kn: f64,
    /// Normal stiffness of the wall contacts (N/m).
    pub kn_wall: f64,
    /// Normal damping rate (1/s).
    pub gamma_n: f64,
    /// The pile at the end, measured by Ballast on the peer's final positions.
    pub end: PileEnd,
    /// The peer's own count of particle–particle contacts at the end, per particle (its
    /// `contact/atom`, which counts a touching pair for both grains).
    pub peer_coordination: f64,
    /// Where the deck, the log and the final positions are.
    pub dir: PathBuf,
}

/// The LAMMPS executable: `$BALLAST_LAMMPS`, else `lmp` on the `PATH`.
pub fn executable() -> Result<PathBuf> {
    if let Some(p) = std::env::var_os("BALLAST_LAMMPS") {
        return Ok(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|d| d.join("lmp"))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            anyhow!(
                "LAMMPS (the `lmp` command) is not on this machine: `bash bench/peers/lammps/install.sh` \
                 installs Debian's lammps package (or set BALLAST_LAMMPS to an lmp executable)"
            )
        })
}

/// Runs LAMMPS on the grains of `scene` with `params` (named `name` in the figures) for `time` (s) of model
/// time at the step `dt` (s), in `dir` (made if missing): writes `data.lammps` and
/// `in.lammps`, runs them on one core, and measures the pile at the end.
pub fn run_peer(
    name: &str,
    scene: &PileScene,
    params: mbs_ballast::config::BallastParams,
    time: f64,
    dt: f64,
    dir: &Path,
) -> Result<PeerResult> {
    if !(dt > 0.0 && time > 0.0 && (time / dt).is_finite()) {
        bail!("the peer needs a positive step and time (step {dt} s, time {time} s)");
    }
    let exe = executable()?;
    let sim = scene.simulation_with(params, SimOptions::default());
    let medium = sim
        .find::<Ballast>()
        .ok_or_else(|| anyhow!("{} has no medium", scene.name()))?;
    let (b, x) = sim.with_coords(medium);
    let law = matched_law(b)?;
    let g = -sim.model().gravity.y;
    let steps = (time / dt).round().max(1.0) as u64;
    std::fs::create_dir_all(dir).with_context(|| format!("making {}", dir.display()))?;
    let write = |name: &str, text: String| {
        mbs_io::write_atomic(&dir.join(name), text.as_bytes())
            .with_context(|| format!("writing {}", dir.join(name).display()))
    };
    write("data.lammps", data_file(b, x.q, name)?)?;
    write("in.lammps", input_script(b, &law, g, dt, steps)?)?;
    let start = Instant::now();
    let out = Command::new(&exe)
        .current_dir(dir)
        .args(["-in", "in.lammps", "-log", "log.lammps", "-screen", "none"])
        .env("OMP_NUM_THREADS", "1")
        .output()
        .with_context(|| format!("running {}", exe.display()))?;
    let process_seconds = start.elapsed().as_secs_f64();
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap_or_default();
    if !out.status.success() {
        let last = log
            .lines()
            .rev()
            .find(|l| l.contains("ERROR"))
            .unwrap_or("no ERROR line in the log");
        bail!(
            "LAMMPS failed on {name} ({}): {last} (the deck and log.lammps are in {})",
            out.status,
            dir.display()
        );
    }
    check_mass(b, &log)?;
    let LoopTime {
        seconds,
        steps: ran,
        last_contact_sum,
    } = loop_time(&log)
        .ok_or_else(|| anyhow!("no \"Loop time\" in {}", dir.join("log.lammps").display()))?;
    if ran != steps {
        bail!("LAMMPS ran {ran} steps of the {steps} asked");
    }
    let dump = std::fs::read_to_string(dir.join("final.dump"))
        .with_context(|| format!("reading {}", dir.join("final.dump").display()))?;
    let positions = final_positions(&dump, b.len())?;
    let mut q = x.q.to_vec();
    for (i, p) in positions.iter().enumerate() {
        q[3 * i] = p[0];
        q[3 * i + 1] = p[1];
    }
    let max_speed = positions
        .iter()
        .map(|p| p[2].hypot(p[3]))
        .fold(0.0, f64::max);
    let model_seconds = steps as f64 * dt;
    Ok(PeerResult {
        scene: name.to_string(),
        code: log.lines().next().unwrap_or("LAMMPS").trim().to_string(),
        step: dt,
        steps,
        model_seconds,
        wall_seconds: seconds,
        process_seconds,
        model_seconds_per_second: model_seconds / seconds.max(f64::MIN_POSITIVE),
        kn: law.kn,
        kn_wall: law.kn_wall,
        gamma_n: law.gamma_n,
        end: PileEnd {
            max_speed,
            ..measured_end(&sim, medium, &q)
        },
        peer_coordination: last_contact_sum / b.len().max(1) as f64,
        dir: dir.to_path_buf(),
    })
}

// LAMMPS's masses must be Ballast's: the deck's densities are made for that
fn check_mass(b: &Ballast, log: &str) -> Result<()> {
    let ours: f64 = b.masses().iter().sum();
    let theirs = printed_mass(log).ok_or_else(|| anyhow!("LAMMPS did not print the total mass"))?;
    if ((theirs - ours) / ours).abs() > 1e-9 {
        bail!(
            "LAMMPS's grains weigh {theirs} kg, Ballast's {ours} kg: the data file's densities did not give the disks' masses"
        );
    }
    Ok(())
}

/// The pile of `medium` with its grains at `q` (m and rad, `3 n`), measured as Ballast
/// measures its own: the top level and packing fraction of the fill's report, the
/// particle–particle pairs and the wall contacts that overlap, and the deepest overlap (its
/// speeds are not in `q`: `max_speed` is 0).
pub fn measured_end(sim: &Simulation, medium: mbs_core::Handle<Ballast>, q: &[f64]) -> PileEnd {
    let b = sim.get(medium);
    let (x_lo, x_hi, _) = deck::interior(b.params()).unwrap_or((f64::MIN, f64::MAX, 0.0));
    let structure = mbs_ballast::metrics::structure(b, q, x_lo, x_hi);
    let radii: Vec<f64> = b.shapes().iter().map(|s| s.radius).collect();
    let Overlaps {
        pairs,
        walls,
        deepest,
    } = overlaps(q, &radii, (x_lo, x_hi));
    let n = b.len().max(1) as f64;
    let mean_diameter = radii.iter().map(|r| 2.0 * r).sum::<f64>() / n;
    PileEnd {
        contacts_per_particle: (pairs + walls) as f64 / n,
        coordination: 2.0 * pairs as f64 / n,
        top_level: structure.top_level,
        packing_fraction: 1.0 - structure.porosity,
        at_rest: None,
        max_speed: 0.0,
        max_depth_ratio: deepest / mean_diameter,
        mean_diameter,
    }
}

// what the disks' overlaps say
struct Overlaps {
    // touching disk pairs
    pairs: usize,
    // disks reaching a side wall or the floor
    walls: usize,
    // the deepest overlap (m)
    deepest: f64,
}

// the disk pairs that overlap and the disks that reach a side wall or the floor, by a sweep
// over x
fn overlaps(q: &[f64], radii: &[f64], (x_lo, x_hi): (f64, f64)) -> Overlaps {
    let n = radii.len();
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| q[3 * a].total_cmp(&q[3 * b]));
    let mut found = Overlaps {
        pairs: 0,
        walls: 0,
        deepest: 0.0,
    };
    for (k, &i) in order.iter().enumerate() {
        let (xi, yi, ri) = (q[3 * i], q[3 * i + 1], radii[i]);
        for depth in [x_lo - (xi - ri), xi + ri - x_hi, ri - yi] {
            if depth > 0.0 {
                found.walls += 1;
                found.deepest = found.deepest.max(depth);
            }
        }
        for &j in &order[k + 1..] {
            let dx = q[3 * j] - xi;
            if dx > ri + r_max {
                break;
            }
            let dy = q[3 * j + 1] - yi;
            let reach = ri + radii[j];
            if dx * dx + dy * dy < reach * reach {
                found.pairs += 1;
                found.deepest = found.deepest.max(reach - dx.hypot(dy));
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlaps_count_each_touching_pair_once_and_each_wall_contact() {
        // three disks of radius 1 in a row, the first two overlapping, the last on the right
        // wall, all on the floor
        let q = [0.0, 0.9, 0.0, 1.5, 0.9, 0.0, 4.5, 0.9, 0.0];
        let o = overlaps(&q, &[1.0, 1.0, 1.0], (-10.0, 5.0));
        assert_eq!((o.pairs, o.walls), (1, 4));
        assert!((o.deepest - 0.5).abs() < 1e-15, "{}", o.deepest);
    }
}
