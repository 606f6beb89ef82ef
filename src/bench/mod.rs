//! The benchmark harness: named scenes, figures as text and JSON (never timed assertions).
//!
//! Each scene runs in a child process of its own (`ballast bench --child`), so that its peak
//! memory (the child's resident high-water mark) is its own.

use crate::cli::BenchArgs;
use anyhow::{Context, Result, anyhow, bail};
use mbs_ballast::Ballast;
use mbs_ballast::scenes::{Grain, PileScene};
use mbs_ballast::stages::FillStop;
use mbs_core::{Method, SimOptions};
use serde::{Deserialize, Serialize};
use std::time::Instant;

mod bandwidth;
pub mod find_step;
pub mod lammps;
mod memory;
mod table;

pub use bandwidth::{BANDWIDTH_SETS, BandwidthResult, bandwidth};
use lammps::PeerResult;
pub use memory::{peak_memory, resident_memory};
use table::{HEADER, PEER_HEADER, peer_row, row};

/// The figures of one scene run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BenchResult {
    /// Scene name.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// Worker threads.
    pub threads: usize,
    /// Method.
    pub method: String,
    /// Jacobian policy.
    pub jacobian: String,
    /// Step (s).
    pub step: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Model time (s).
    pub model_seconds: f64,
    /// Wall time of the stepping (s).
    pub wall_seconds: f64,
    /// Particle-steps per wall second.
    pub particle_steps_per_second: f64,
    /// Model seconds per wall second.
    pub model_seconds_per_second: f64,
    /// Mean loaded contact points per step.
    pub contacts_per_step: f64,
    /// Mean Newton iterations per step (0 for explicit methods).
    pub newton_iterations_per_step: f64,
    /// Peak resident memory of the process (bytes).
    pub peak_memory_bytes: u64,
    /// Peak memory per particle (bytes).
    pub bytes_per_particle: f64,
    /// Peak memory above the process's resident size before the scene was built (the
    /// executable's pages, the libraries, the thread pool), per particle (bytes): what the
    /// medium itself costs.
    #[serde(default)]
    pub medium_bytes_per_particle: f64,
    /// Wall time per particle-step in the broad phase: fat boxes and sweep-and-prune (ns).
    pub broad_ns_per_particle_step: f64,
    /// Sweep-and-prune swaps (endpoints passing each other) per particle-step: the broad
    /// phase's work, which stays flat in N when its cost is linear.
    #[serde(default)]
    pub swaps_per_particle_step: f64,
    /// Wall time per particle-step in the narrow phase and contact records (ns).
    pub narrow_ns_per_particle_step: f64,
    /// Wall time per particle-step in the contact forces, over all force evaluations (ns).
    pub forces_ns_per_particle_step: f64,
    /// The rest of the wall time per particle-step: integration, the other subsystems,
    /// observers (ns).
    pub other_ns_per_particle_step: f64,
    /// State hash at the end (the same on any number of threads).
    pub state_hash: String,
    /// Hash of the time, coordinates and velocities alone at the end (unchanged by a change
    /// of the state's format).
    #[serde(default)]
    pub motion_hash: String,
    /// Runs of this scene and thread count; the figures are those of the fastest.
    #[serde(default = "one")]
    pub runs: usize,
    /// Wall time of the slowest run (s): with `wall_seconds`, the spread between runs.
    #[serde(default)]
    pub slowest_wall_seconds: f64,
    /// The pile at the end of the run (absent from JSON written before it existed).
    #[serde(default)]
    pub end: PileEnd,
}

/// What the pile looks like at the end of a run: how dense and how well connected.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PileEnd {
    /// Loaded contact points (particle–particle and particle–wall) per particle.
    pub contacts_per_particle: f64,
    /// Mean coordination number: twice the particle–particle pairs in contact per particle.
    pub coordination: f64,
    /// Top middle level of the medium above the box's bottom (m).
    pub top_level: f64,
    /// Packing fraction under the top surface: 1 - the global porosity.
    pub packing_fraction: f64,
    /// With `--until-rest`: the model time (s) at which the fill's rest criterion held, or
    /// `None` when the run reached `--time` first.
    pub at_rest: Option<f64>,
    /// The largest grain speed (m/s): a settled pile's is small, an unstable step's is not.
    #[serde(default)]
    pub max_speed: f64,
    /// The largest contact depth over the mean grain diameter: a stable step keeps it a few
    /// thousandths.
    #[serde(default)]
    pub max_depth_ratio: f64,
    /// The mean grain diameter (m; a disk's, or a polygon's circumscribed circle's).
    #[serde(default)]
    pub mean_diameter: f64,
}

fn one() -> usize {
    1
}

/// Runs one scene in this process.
pub fn run_scene(name: &str, args: &BenchArgs, threads: usize) -> Result<BenchResult> {
    let scene = PileScene::from_name(name).ok_or_else(|| {
        anyhow!("unknown scene \"{name}\"; try pile-pentagons-1000 or pile-disks-10000")
    })?;
    let method: Method = args.integrator.parse().map_err(|e: String| anyhow!(e))?;
    let options = SimOptions {
        method,
        jacobian: args.jacobian.parse().map_err(|e: String| anyhow!(e))?,
        step: args.step.unwrap_or(1e-4),
        auto_step: (method.is_explicit() && args.step.is_none()).then_some(0.5),
        end_time: args.time,
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the thread pool")?;
    pool.install(|| {
        let baseline = resident_memory();
        let mut sim = scene.simulation_with(scene_params(&scene, args), options);
        let medium = sim
            .find::<Ballast>()
            .ok_or_else(|| anyhow!("{name} has no medium"))?;
        let swaps = |s: &mbs_core::Simulation| s.get(medium).broad_phase().swaps;
        let swaps_at_start = swaps(&sim);
        let step = sim.nominal_step();
        let mut contacts = 0u64;
        let mut count = |s: &mbs_core::Simulation, _: &mbs_core::StepStats| {
            contacts += s.get(medium).loaded_contacts() as u64;
            std::ops::ControlFlow::Continue(())
        };
        let start = Instant::now();
        let (run, at_rest) = if args.until_rest {
            let report = mbs_ballast::stages::fill(&mut sim, args.time, &mut count)
                .with_context(|| format!("filling {name}"))?;
            let at_rest = match report.stop {
                FillStop::AtRest(t) => Some(t),
                FillStop::EndTime => None,
            };
            (report.run, at_rest)
        } else {
            let run = sim
                .run_until(args.time, &mut count)
                .with_context(|| format!("running {name}"))?
                .stats;
            (run, None)
        };
        let wall = start.elapsed().as_secs_f64();
        let peak = peak_memory();
        let phases = sim.get(medium).phase_times;
        let particle_steps = (run.steps as f64 * scene.n as f64).max(1.0);
        let ns = |s: f64| s * 1e9 / particle_steps;
        Ok(BenchResult {
            scene: name.to_string(),
            particles: scene.n,
            threads,
            method: method.name().into(),
            jacobian: args.jacobian.clone(),
            step,
            steps: run.steps,
            model_seconds: sim.time(),
            wall_seconds: wall,
            particle_steps_per_second: (run.steps as f64 * scene.n as f64) / wall,
            model_seconds_per_second: sim.time() / wall,
            contacts_per_step: contacts as f64 / run.steps.max(1) as f64,
            newton_iterations_per_step: run.iterations_per_step(),
            peak_memory_bytes: peak,
            bytes_per_particle: peak as f64 / scene.n as f64,
            medium_bytes_per_particle: peak.saturating_sub(baseline) as f64 / scene.n as f64,
            broad_ns_per_particle_step: ns(phases.broad_phase),
            swaps_per_particle_step: (swaps(&sim) - swaps_at_start) as f64 / particle_steps,
            narrow_ns_per_particle_step: ns(phases.narrow_phase),
            forces_ns_per_particle_step: ns(phases.forces),
            other_ns_per_particle_step: ns(wall
                - phases.broad_phase
                - phases.narrow_phase
                - phases.forces),
            state_hash: format!("{:016x}", sim.state_hash()),
            motion_hash: format!("{:016x}", sim.motion_hash()),
            runs: 1,
            slowest_wall_seconds: wall,
            end: pile_end(&sim, medium, run, at_rest),
        })
    })
}

/// The scene's parameters with the arguments' changes: the tangential stiffness ratio.
pub fn scene_params(scene: &PileScene, args: &BenchArgs) -> mbs_ballast::config::BallastParams {
    let mut params = scene.params();
    if let Some(r) = args.tangential_ratio {
        params.contact.particle.stick_stiffness_ratio = Some(r);
    }
    params
}

/// Runs `name` with `args` on `threads` threads in a child process of `exe` (the ballast
/// command) and reads its figures.
pub fn child_run(
    exe: &std::path::Path,
    name: &str,
    args: &BenchArgs,
    threads: usize,
) -> Result<BenchResult> {
    let mut cmd = std::process::Command::new(exe);
    cmd.arg("--threads")
        .arg(threads.to_string())
        .arg("bench")
        .arg("--child")
        .arg(name)
        .arg("--time")
        .arg(args.time.to_string())
        .arg("--integrator")
        .arg(&args.integrator)
        .arg("--jacobian")
        .arg(&args.jacobian);
    if let Some(h) = args.step {
        cmd.arg("--step").arg(h.to_string());
    }
    if let Some(r) = args.tangential_ratio {
        cmd.arg("--tangential-ratio").arg(r.to_string());
    }
    if args.until_rest {
        cmd.arg("--until-rest");
    }
    let out = cmd.output().context("running a benchmark child")?;
    if !out.status.success() {
        bail!(
            "{name} on {threads} threads failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    serde_json::from_slice::<BenchResult>(&out.stdout)
        .with_context(|| format!("reading the figures of {name}"))
}

/// The pile at the end of a run, as the fill's report measures it.
pub fn pile_end(
    sim: &mbs_core::Simulation,
    medium: mbs_core::Handle<Ballast>,
    run: mbs_core::RunStats,
    at_rest: Option<f64>,
) -> PileEnd {
    let report = mbs_ballast::stages::fill::report(sim, medium, FillStop::EndTime, run);
    let n = report.particles.max(1) as f64;
    PileEnd {
        contacts_per_particle: report.contacts as f64 / n,
        coordination: report.coordination,
        top_level: report.structure.top_level,
        packing_fraction: 1.0 - report.structure.porosity,
        at_rest,
        max_speed: report.kinematics.max_speed,
        max_depth_ratio: max_depth_ratio(sim.get(medium)),
        mean_diameter: mean_diameter(sim.get(medium)),
    }
}

/// What `ballast bench` measured: each scene's rows, the peer's runs, and the tables.
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// One row per scene and thread count.
    pub results: Vec<BenchResult>,
    /// The peer's run of each scene (with `--peer`).
    pub peers: Vec<PeerResult>,
    /// The step search of each scene (with `--find-step`).
    pub searches: Vec<find_step::StepSearch>,
    /// The tables as text.
    pub table: String,
}

/// Runs every scene (each in a child process), then the peer on it when asked, and returns
/// the results and the tables.
pub fn bench(args: &BenchArgs) -> Result<BenchReport> {
    let scenes = if args.scenes.is_empty() {
        vec![
            "pile-pentagons-1000".to_string(),
            "pile-disks-1000".to_string(),
            "pile-pentagons-10000".to_string(),
            "pile-disks-10000".to_string(),
        ]
    } else {
        args.scenes.clone()
    };
    let exe = std::env::current_exe().context("locating the ballast executable")?;
    if args.peer.is_some() {
        lammps::executable()?;
    }
    if args.find_step {
        let mut searches = Vec::new();
        for name in &scenes {
            if name.ends_with(".toml") {
                let model = std::path::Path::new(name);
                let stem = model.file_stem().unwrap_or_default();
                let dir = args.search_dir.join(stem);
                searches.push(find_step::find_step_of_model(&exe, model, args, &dir)?);
                continue;
            }
            PileScene::from_name(name).ok_or_else(|| anyhow!("unknown scene \"{name}\""))?;
            searches.push(find_step::find_step(&exe, name, args)?);
        }
        let mut table = String::new();
        for s in &searches {
            table.push_str(&find_step::summary(s));
            table.push('\n');
        }
        return Ok(BenchReport {
            results: Vec::new(),
            peers: Vec::new(),
            searches,
            table,
        });
    }
    let mut results = Vec::new();
    let mut peers = Vec::new();
    for name in &scenes {
        let scene =
            PileScene::from_name(name).ok_or_else(|| anyhow!("unknown scene \"{name}\""))?;
        if args.peer.is_some() && scene.grain != Grain::Disk {
            bail!(
                "{name} has polygon grains: LAMMPS's granular pair styles are for spheres, so \
                 the peer runs the pile-disks scenes only"
            );
        }
        let child = |threads: usize| child_run(&exe, name, args, threads);
        // the thread counts take turns in each round, so that a machine whose speed drifts
        // slows them alike; the fastest of a count's runs is its figure (the others were
        // slowed by the machine), and every run of every count must end in the same state
        let counts = &args.thread_counts;
        let mut best: Vec<Option<BenchResult>> = vec![None; counts.len()];
        let mut slowest = vec![0.0f64; counts.len()];
        for _ in 0..args.repeat.max(1) {
            for (k, &threads) in counts.iter().enumerate() {
                let r = child(threads)?;
                if let Some(first) = best.iter().flatten().next()
                    && first.state_hash != r.state_hash
                {
                    bail!(
                        "{name} ended in different states on {} and {threads} threads or in \
                         two runs (hashes {} and {}): the run is not deterministic",
                        first.threads,
                        first.state_hash,
                        r.state_hash
                    );
                }
                slowest[k] = slowest[k].max(r.wall_seconds);
                if best[k]
                    .as_ref()
                    .is_none_or(|b| r.wall_seconds < b.wall_seconds)
                {
                    best[k] = Some(r);
                }
            }
        }
        let first = results.len();
        for (b, slowest) in best.into_iter().zip(slowest) {
            let mut r = b.expect("at least one run");
            r.runs = args.repeat.max(1);
            r.slowest_wall_seconds = slowest;
            eprintln!("{}", row(&r));
            results.push(r);
        }
        if args.peer.is_some() {
            // the one-thread row is the one a single-core peer is compared with
            let ours = &results[first..];
            let ours = ours.iter().find(|r| r.threads == 1).unwrap_or(&ours[0]);
            // to the same model time: the end, or the time the fill came to rest
            let time = ours.end.at_rest.unwrap_or(ours.model_seconds);
            let dt = args.peer_step.unwrap_or(ours.step);
            let peer = lammps::run_peer(
                name,
                &scene,
                scene_params(&scene, args),
                time,
                dt,
                &args.peer_dir.join(name),
            )?;
            eprintln!("{}", peer_row(ours, &peer));
            peers.push(peer);
        }
    }
    let mut table = String::from(HEADER);
    for r in &results {
        table.push_str(&row(r));
        table.push('\n');
    }
    if !peers.is_empty() {
        table.push('\n');
        table.push_str(PEER_HEADER);
        for peer in &peers {
            let ours = results
                .iter()
                .filter(|r| r.scene == peer.scene)
                .find(|r| r.threads == 1)
                .or_else(|| results.iter().find(|r| r.scene == peer.scene))
                .expect("every peer run follows its scene's rows");
            table.push_str(&peer_row(ours, peer));
            table.push('\n');
        }
        let json = serde_json::to_value(&peers).context("the peer's figures as JSON")?;
        mbs_io::write_json(&args.peer_dir.join("comparison.json"), &json)
            .context("writing the peer comparison")?;
    }
    Ok(BenchReport {
        results,
        peers,
        searches: Vec::new(),
        table,
    })
}

// the mean diameter of the grains' bounding circles (m)
fn mean_diameter(b: &Ballast) -> f64 {
    let n = b.len().max(1) as f64;
    b.shapes().iter().map(|s| 2.0 * s.radius).sum::<f64>() / n
}

// the deepest loaded contact over the mean grain diameter
fn max_depth_ratio(b: &Ballast) -> f64 {
    let mean_diameter = mean_diameter(b);
    let deepest = b
        .contact_forces()
        .iter()
        .filter(|r| r.law.normal > 0.0)
        .map(|r| r.penetration)
        .fold(0.0, f64::max);
    deepest / mean_diameter
}
