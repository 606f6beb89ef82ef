//! Quick timing of a pile scene (development aid; the real harness is `ballast bench`).
use mbs_ballast::scenes::PileScene;
use mbs_core::{Method, SimOptions};
fn main() {
    let name = std::env::args()
        .nth(1)
        .unwrap_or("pile-pentagons-1000".into());
    let steps: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(500);
    let scene = PileScene::from_name(&name).unwrap();
    let mut params = scene.params();
    if let Some(m) = std::env::var("MARGIN").ok().and_then(|s| s.parse().ok()) {
        params.aabb_margin = m;
    }
    let mut sim = scene.simulation_with(
        params,
        SimOptions {
            method: Method::SymplecticEuler,
            step: 1e-4,
            auto_step: Some(0.5),
            ..Default::default()
        },
    );
    eprintln!("h = {:.3e}", sim.nominal_step());
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let dt = t0.elapsed().as_secs_f64();
    let b = mbs_ballast::stages::ballast(&sim).unwrap().0;
    eprintln!(
        "{name}: {steps} steps in {dt:.3} s: {:.3e} particle-steps/s, contacts {}, t = {:.4}",
        (steps * scene.n) as f64 / dt,
        b.loaded_contacts(),
        sim.time()
    );
}
