//! The integrator study on `pile-pentagons-1000` (docs/integrator-study.md):
//!
//!     cargo run --release --example integrator_study -- [model seconds, default 1]
//!
//! Runs the scene with each method and step, one thread, and compares it with a reference
//! (velocity Verlet at a quarter of its stable step). The flow is chaotic, so trajectories are
//! compared by their aggregates: the kinetic-energy history (every 10 ms; error = mean absolute
//! difference over the run divided by the reference's peak) and the final top level of the
//! pile (error relative to the reference). Prints a Markdown table and writes
//! `out/integrator-study.json`.

use mbs_ballast::scenes::PileScene;
use mbs_ballast::{Ballast, metrics};
use mbs_core::{JacobianPolicy, Method, SimOptions, Simulation, StepStats};
use std::time::Instant;

#[derive(serde::Serialize)]
struct Row {
    method: String,
    jacobian: String,
    step: f64,
    steps: u64,
    rejected: u64,
    newton_per_step: f64,
    wall_s: f64,
    ke_error: f64,
    top_level_m: f64,
    top_error: f64,
    ke: Vec<f64>,
}

fn run(
    method: Method,
    jacobian: JacobianPolicy,
    step: Option<f64>,
    safety: f64,
    t_end: f64,
) -> Row {
    let scene = PileScene::from_name("pile-pentagons-1000").unwrap();
    let options = SimOptions {
        method,
        jacobian,
        step: step.unwrap_or(1e-4),
        auto_step: step.is_none().then_some(safety),
        newton: mbs_core::NewtonOptions {
            tolerance: 1e-6,
            max_iterations: 12,
            max_halvings: 12,
        },
        ..Default::default()
    };
    let mut sim = scene.simulation(options);
    let h = sim.nominal_step();
    let mut ke = vec![sim.kinetic_energy()];
    let mut next = 0.01;
    let start = Instant::now();
    let run = sim
        .run_until(t_end, &mut |s: &Simulation, _: &StepStats| {
            if s.time() >= next - 1e-12 {
                ke.push(s.kinetic_energy());
                next += 0.01;
            }
            std::ops::ControlFlow::Continue(())
        })
        .unwrap_or_else(|e| panic!("{} h = {h:.2e}: {e}", method.name()))
        .stats;
    let wall = start.elapsed().as_secs_f64();
    let medium = sim.find::<Ballast>().expect("the scene's medium");
    let (b, x) = sim.with_coords(medium);
    let p = b.params();
    let s = metrics::structure(b, x.q, p.interior().u_lo, p.interior().u_hi);
    Row {
        method: method.name().into(),
        jacobian: match method.is_explicit() {
            true => "-".into(),
            false => jacobian.name().into(),
        },
        step: h,
        steps: run.steps,
        rejected: run.rejected,
        newton_per_step: run.iterations_per_step(),
        wall_s: wall,
        ke_error: 0.0,
        top_level_m: s.top_level,
        top_error: 0.0,
        ke,
    }
}

/// One markdown table row of a scored run.
fn table_row(r: &Row) -> String {
    format!(
        "| {} | {} | {:.2e} | {} | {} | {:.2} | {:.1} | {:.3} | {:.5} | {:+.2}% |",
        r.method,
        r.jacobian,
        r.step,
        r.steps,
        r.rejected,
        r.newton_per_step,
        r.wall_s,
        r.ke_error,
        r.top_level_m,
        100.0 * r.top_error
    )
}

fn main() {
    let t_end: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        use JacobianPolicy::{BlockDiagonal, Full};
        use Method::{Bdf2, ImplicitEuler, Park, SymplecticEuler, VelocityVerlet};
        let reference = run(VelocityVerlet, BlockDiagonal, None, 0.125, t_end);
        eprintln!("reference: h = {:.2e} s, {:.1} s wall", reference.step, reference.wall_s);
        let peak = reference.ke.iter().copied().fold(0.0, f64::max);
        // each row is scored and printed as soon as it is run, so a long study that is cut
        // short still leaves its finished rows on stderr
        let score = |mut r: Row| {
            let n = r.ke.len().min(reference.ke.len());
            r.ke_error = (0..n).map(|i| (r.ke[i] - reference.ke[i]).abs()).sum::<f64>() / (n as f64 * peak);
            r.top_error = (r.top_level_m - reference.top_level_m) / reference.top_level_m;
            eprintln!("{}", table_row(&r));
            r
        };
        let mut rows = vec![
            score(run(VelocityVerlet, BlockDiagonal, None, 0.5, t_end)),
            score(run(SymplecticEuler, BlockDiagonal, None, 0.5, t_end)),
        ];
        for h in [5e-5, 1e-4, 2e-4, 4e-4] {
            for (m, j) in [(Bdf2, BlockDiagonal), (ImplicitEuler, BlockDiagonal), (Park, BlockDiagonal)] {
                eprintln!("{} {:?} h = {h:e}", m.name(), j);
                rows.push(score(run(m, j, Some(h), 0.5, t_end)));
            }
        }
        // the full sparse LU refactorizes ~3,000 dofs at every iteration: the larger steps only
        for h in [2e-4, 4e-4] {
            eprintln!("bdf2 Full h = {h:e}");
            rows.push(score(run(Bdf2, Full, Some(h), 0.5, t_end)));
        }
        println!("reference: velocity-verlet at h = {:.3e} s (a quarter of its stable step), top level {:.5} m, {:.1} s wall\n", reference.step, reference.top_level_m, reference.wall_s);
        println!("| method | jacobian | step (s) | steps | rejected | Newton it./step | wall (s) | KE history error | top level (m) | top level error |");
        println!("|---|---|---|---|---|---|---|---|---|---|");
        for r in &rows {
            println!("{}", table_row(r));
        }
        std::fs::create_dir_all("out").ok();
        let mut all = vec![reference];
        all.extend(rows);
        std::fs::write("out/integrator-study.json", serde_json::to_string_pretty(&all).unwrap()).unwrap();
    });
}
