//! Simple pendulum against the exact (elliptic-integral) period.

use mbs_core::*;
use std::sync::Arc;

fn pendulum(theta0: f64, method: Method, h: f64) -> Simulation {
    let l = 1.0;
    let parts = ModelParts {
        name: "pendulum".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: vec![Body {
            name: "bob".into(),
            mass: 1.0,
            inertia: 0.0,
            com: Vec2::zeros(),
            surface: None,
        }],
        joints: vec![Joint {
            name: "pivot".into(),
            parent: None,
            child: BodyId(0),
            chain: vec![
                Elementary {
                    axis: ElementaryAxis::Rotate,
                    motion: Motion::Dof(DofId(0)),
                },
                Elementary {
                    axis: ElementaryAxis::TranslateW,
                    motion: Motion::Constant(-l),
                },
            ],
        }],
        dofs: vec![Dof {
            name: "angle".into(),
            joint: 0,
            kind: DofKind::Rotation,
            initial_value: theta0,
            initial_rate: 0.0,
        }],
        ..Default::default()
    };
    let options = SimOptions {
        method,
        step: h,
        ..Default::default()
    };
    Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap()
}

// complete elliptic integral of the first kind by the arithmetic-geometric mean
fn ellip_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0, (1.0 - k * k).sqrt());
    for _ in 0..30 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}

#[test]
fn pendulum_period_at_large_amplitude_matches_elliptic_integral() {
    let theta0: f64 = 2.0; // rad, about 115 degrees
    let exact = 4.0 * (1.0f64 / 9.81).sqrt() * ellip_k((theta0 / 2.0).sin());
    for method in Method::ALL {
        let mut sim = pendulum(theta0, method, 1e-4);
        // time of the first upward zero crossing of the rate after release: half a period
        let mut prev_rate = 0.0;
        let mut half = None;
        sim.run_until(exact * 0.75, &mut |s: &Simulation, _: &StepStats| {
            let rate = s.state().v[0];
            if half.is_none() && prev_rate < 0.0 && rate >= 0.0 {
                // linear interpolation of the zero crossing
                let t = s.time();
                let h = s.state().h;
                half = Some(t - h * rate / (rate - prev_rate));
            }
            prev_rate = rate;
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        let period = 2.0 * half.expect("a half period");
        let rel = (period - exact).abs() / exact;
        assert!(
            rel < 2e-4,
            "{}: period {period} vs exact {exact} (rel {rel:.2e})",
            method.name()
        );
    }
}
