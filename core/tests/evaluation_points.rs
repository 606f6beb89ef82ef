//! The evaluation points of `StepContext::point`: a subsystem may keep what it derived from
//! the coordinates for as long as the point stays the same, so every method of the simulation
//! must draw a new point whenever it hands over other coordinates (each Newton iteration).

use mbs_core::*;
use std::sync::{Arc, Mutex};

/// What a spy saw in one call: the point and the bits of its coordinates.
type Seen = (u64, Vec<u64>);

/// One unit mass on a hardening spring (`f = -k q - k3 q^3`), which records every call.
struct Spy {
    seen: Arc<Mutex<Vec<Seen>>>,
    q0: f64,
}

const K: f64 = 4.0e4;
const K3: f64 = 4.0e8;

impl Spy {
    fn record(&self, ctx: &StepContext, x: Coords<'_>) {
        let bits = x.q.iter().chain(x.v).map(|z| z.to_bits()).collect();
        self.seen.lock().unwrap().push((ctx.point, bits));
    }
}

impl Subsystem for Spy {
    fn name(&self) -> &str {
        "spy"
    }
    fn ndof(&self) -> usize {
        1
    }
    fn topology_version(&self) -> u64 {
        0
    }
    fn write_coordinates(&self, q: &mut [f64], v: &mut [f64]) {
        q[0] = self.q0;
        v[0] = 0.0;
    }
    fn dof_scales(&self, scales: &mut [f64]) {
        scales[0] = 0.01;
    }
    fn diagonal_blocks(&self, sizes: &mut Vec<usize>) {
        sizes.push(1);
    }
    fn dof_name(&self, _i: usize) -> String {
        "q".into()
    }
    fn prepare(&mut self, ctx: &StepContext, x: Coords<'_>) -> Result<(), CoreError> {
        self.record(ctx, x);
        Ok(())
    }
    fn detect(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        self.record(ctx, x);
        Ok(())
    }
    fn load_forces(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
        f: &mut [f64],
        _loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        self.record(ctx, x);
        let q = x.q[0];
        f[0] += -K * q - K3 * q * q * q;
        Ok(())
    }
    fn load_jacobian(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) -> Result<(), CoreError> {
        self.record(ctx, x);
        let q = x.q[0];
        sink.add(offset, offset, c.cm + c.ck * (K + 3.0 * K3 * q * q));
        Ok(())
    }
    fn mass_times(&self, _x: Coords<'_>, a: &[f64], out: &mut [f64]) {
        out[0] = a[0];
    }
    fn apply_inverse_mass(
        &self,
        _x: Coords<'_>,
        f: &[f64],
        out: &mut [f64],
    ) -> Result<(), CoreError> {
        out[0] = f[0];
        Ok(())
    }
    fn end_step(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        self.record(ctx, x);
        Ok(())
    }
    fn kinetic_energy(&self, x: Coords<'_>) -> f64 {
        0.5 * x.v[0] * x.v[0]
    }
    fn save(&self) -> SubsystemSnapshot {
        SubsystemSnapshot {
            kind: "spy".into(),
            version: 1,
            payload: Vec::new(),
        }
    }
    fn restore(&mut self, _snapshot: &SubsystemSnapshot) -> Result<(), CoreError> {
        Ok(())
    }
}

fn spied_run(method: Method, policy: JacobianPolicy) -> Vec<Seen> {
    let seen = Arc::new(Mutex::new(Vec::new()));
    let model = Model::build(ModelParts {
        name: "spy".into(),
        gravity: Vec2::zeros(),
        ..Default::default()
    })
    .unwrap();
    let spy = Spy {
        seen: seen.clone(),
        q0: 0.01,
    };
    let options = SimOptions {
        method,
        step: 2e-4,
        jacobian: policy,
        ..Default::default()
    };
    let mut sim = Simulation::new(Arc::new(model), options, vec![Box::new(spy)]).unwrap();
    for _ in 0..20 {
        sim.step().unwrap();
    }
    seen.lock().unwrap().clone()
}

#[test]
fn calls_at_the_same_point_see_the_same_coordinates_for_every_method() {
    let runs = [
        (Method::SymplecticEuler, JacobianPolicy::BlockDiagonal),
        (Method::VelocityVerlet, JacobianPolicy::BlockDiagonal),
        (Method::ImplicitEuler, JacobianPolicy::BlockDiagonal),
        (Method::Bdf2, JacobianPolicy::Full),
        (Method::Park, JacobianPolicy::None),
    ];
    for (method, policy) in runs {
        let seen = spied_run(method, policy);
        let mut at: std::collections::HashMap<u64, &Vec<u64>> = Default::default();
        for (point, bits) in &seen {
            assert_ne!(
                *point, 0,
                "{method:?}: the simulation always names its points"
            );
            let first = at.entry(*point).or_insert(bits);
            assert_eq!(
                *first, bits,
                "{method:?}: two calls at point {point} saw other coordinates"
            );
        }
        // the implicit methods iterate: more points than steps, each with its own coordinates
        if !method.is_explicit() {
            assert!(
                at.len() > 2 * 20,
                "{method:?}: {} points in 20 steps",
                at.len()
            );
        }
    }
}
