//! A picture of a mode: the medium at its state, each particle filled by the amplitude of its
//! motion in the mode and an arrow along its displacement. The scale is the 98th percentile of
//! the amplitudes (a few loosely held grains can move far more than the rest and would leave
//! everything else blank): it is the top of the colour ramp and the displacement drawn as long
//! as the mean particle's diameter, larger ones clamped to it. Main-system bodies that move in
//! the mode get an arrow at their centre of mass.

use crate::ballast::Ballast;
use crate::picture::medium_canvas;
use mbs_core::{Handle, Simulation, Vec2};
use mbs_io::IoError;
use mbs_io::picture::ramp;

// the scale of a mode's picture: never 0, a mode moves something
fn percentile(x: &[f64], q: f64) -> f64 {
    mbs_io::picture::percentile(x, q).max(1e-300)
}

/// The PNG of the mode `shape` (over every dof of the simulation), `width` pixels wide.
pub fn mode_picture(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    shape: &[f64],
    width: u32,
) -> Result<Vec<u8>, IoError> {
    let r = sim.range(ballast.index());
    let (b, x) = sim.with_coords(ballast);
    let phi = &shape[r];
    let n = b.len();
    // a particle's amplitude: its centre's displacement plus its rotation times its radius
    let amp: Vec<f64> = (0..n)
        .map(|i| phi[3 * i].hypot(phi[3 * i + 1]) + b.shapes()[i].radius * phi[3 * i + 2].abs())
        .collect();
    let top = percentile(&amp, 0.98);
    let mut canvas = medium_canvas(sim, ballast, width, |i| ramp(amp[i] / top))?;
    let mean_r = b.shapes().iter().map(|s| s.radius).sum::<f64>() / n.max(1) as f64;
    let disp: Vec<f64> = (0..n).map(|i| phi[3 * i].hypot(phi[3 * i + 1])).collect();
    let scale = 2.0 * mean_r / percentile(&disp, 0.98);
    for i in 0..n {
        let from = Vec2::new(x.q[3 * i], x.q[3 * i + 1]);
        let d = Vec2::new(phi[3 * i], phi[3 * i + 1]) * scale;
        let len = d.norm();
        if len > 0.25 * mean_r {
            canvas.arrow(
                from,
                from + d * (2.0 * mean_r / len).min(1.0),
                [20, 20, 20],
                1.2,
            );
        }
    }
    // the main system's bodies: their centres' displacement
    let main = sim.main();
    for kin in main.kinematics() {
        let t = kin
            .columns
            .iter()
            .fold(mbs_core::Vec3::zeros(), |t, &(d, col)| t + col * shape[d]);
        let d = Vec2::new(t.x, t.y);
        if d.norm() > 0.0 {
            let d = d * scale;
            let d = d * (4.0 * mean_r / d.norm()).min(1.0);
            canvas.arrow(kin.com, kin.com + d, [30, 30, 160], 2.0);
        }
    }
    canvas.png()
}
