//! Central normal impact on a wall: restitution and contact duration against the closed form
//! of the clamped linear spring-dashpot (docs/physics.md §8.1, definition B:
//! the contact ends when the force returns to zero, so it is never attractive).

mod common;
use common::*;
use mbs_ballast::config::PairConfig;
use mbs_core::*;

// closed form for damping ratio z and natural frequency w: (restitution, duration)
fn closed_form(z: f64, w: f64) -> (f64, f64) {
    let s = (1.0 - z * z).sqrt();
    let phi = (2.0 * z * s).atan2(2.0 * z * z - 1.0);
    ((-z * phi / s).exp(), phi / (w * s))
}

struct Impact {
    restitution: f64,
    duration: f64,
}

// drops the particle on the floor without gravity at 1 m/s; `half` is the distance from the
// centre to the contacting face, `n` the number of contact points
fn impact(shape: mbs_ballast::Shape, half: f64, beta: f64, method: Method, h: f64) -> Impact {
    let f_c = 500.0;
    let pair = PairConfig::automatic(f_c, beta, 0.0);
    let v0 = 1.0;
    let gap = 2e-5;
    let p = particle(
        shape,
        2600.0,
        Vec2::new(0.0, half + gap),
        0.0,
        Vec2::new(0.0, -v0),
        0.0,
    );
    let mut sim = scene(
        true,
        Vec2::zeros(),
        params(pair),
        vec![p],
        options(method, h),
    );
    let k = sim.model().nq(); // particle dofs start after the main system's
    let (mut prev_t, mut prev_pen, mut prev_n) = (0.0, -gap, 0.0f64);
    let (mut start, mut end) = (None, None);
    let c_over_mu = {
        // N = c Delta + mu Delta' is proportional to Delta + (2 beta / k_c) Delta'
        2.0 * beta / (2.0 * std::f64::consts::PI * f_c)
    };
    let run_until = 4.0 * std::f64::consts::PI / (2.0 * std::f64::consts::PI * f_c) + gap / v0;
    sim.run_until(run_until, &mut |s: &Simulation, _: &StepStats| {
        let (y, vy) = (s.state().q[k + 1], s.state().v[k + 1]);
        let t = s.time();
        let pen = half - y;
        let n = pen + c_over_mu * (-vy);
        if start.is_none() && pen > 0.0 {
            start = Some(prev_t + (t - prev_t) * (0.0 - prev_pen) / (pen - prev_pen));
        }
        if start.is_some() && end.is_none() && prev_n > 0.0 && (n <= 0.0 || pen <= 0.0) {
            end = Some(prev_t + (t - prev_t) * prev_n / (prev_n - n.max(pen.min(n))));
        }
        prev_t = t;
        prev_pen = pen;
        prev_n = if pen > 0.0 { n } else { 0.0 };
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    Impact {
        restitution: sim.state().v[k + 1] / v0,
        duration: end.expect("contact ended") - start.expect("contact started"),
    }
}

fn check(label: &str, shape: fn() -> mbs_ballast::Shape, half: f64, points: f64) {
    let k_c = 2.0 * std::f64::consts::PI * 500.0;
    // (method, steps per nominal contact duration pi / k_c)
    let cases = [
        (Method::SymplecticEuler, 2000.0),
        (Method::VelocityVerlet, 400.0),
        (Method::ImplicitEuler, 4000.0),
        (Method::Bdf2, 400.0),
        (Method::Park, 400.0),
    ];
    for beta in [0.0, 0.1, 0.3, 0.5] {
        // n equal contacts in parallel: frequency sqrt(n) k_c, damping ratio sqrt(n) beta
        let (e, tc) = closed_form(points.sqrt() * beta, points.sqrt() * k_c);
        for (method, per) in cases {
            let h = std::f64::consts::PI / k_c / per;
            let r = impact(shape(), half, beta, method, h);
            let (de, dt) = ((r.restitution - e) / e, (r.duration - tc) / tc);
            eprintln!(
                "{label} beta {beta}: {} h = {h:.2e} s: e {:.6} (exact {e:.6}, {de:+.2e}), t_c {:.4e} s ({dt:+.2e})",
                method.name(),
                r.restitution,
                r.duration
            );
            assert!(
                de.abs() < 0.01,
                "{label} {}: restitution off by {de:.3e}",
                method.name()
            );
            assert!(
                dt.abs() < 0.01,
                "{label} {}: duration off by {dt:.3e}",
                method.name()
            );
        }
    }
}

#[test]
fn disk_on_wall_restitution_and_duration_match_the_clamped_closed_form() {
    check("disk", || mbs_ballast::Shape::disk(0.01, 0.2), 0.01, 1.0);
}

#[test]
fn square_face_on_wall_restitution_and_duration_match_the_clamped_closed_form() {
    // two vertex contacts in parallel
    check("square", || square(0.02), 0.01, 2.0);
}
