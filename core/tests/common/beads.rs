//! Beads: a small subsystem for tests of handles and edits. Each bead is one vertical dof,
//! a unit mass on a spring-damper to its own rest height (`f = -k (q - rest) - c q'`), so the
//! motion is known and the beads can be added while the simulation runs.

use mbs_core::*;

/// Spring stiffness of each bead (N/m, unit mass: omega = 20 rad/s).
pub const K: f64 = 400.0;
/// Damping of each bead (N s/m).
pub const C: f64 = 0.5;

/// The beads' subsystem.
#[derive(Debug, Clone, Default)]
pub struct Beads {
    /// Rest height of each bead (m).
    pub rest: Vec<f64>,
    /// Bumped when beads are added.
    pub version: u64,
    /// A physical check of the beads' distance from their rest heights: its limit (m) and
    /// whether it looks at the new state or at the last force evaluation.
    pub check: Option<(f64, Seen)>,
    /// The positions of the last force evaluation (m).
    pub evaluated: Vec<f64>,
}

impl Beads {
    /// Beads with these rest heights (m), each starting 0.1 m above it.
    pub fn new(rest: &[f64]) -> Self {
        Self {
            rest: rest.to_vec(),
            version: 0,
            check: None,
            evaluated: Vec::new(),
        }
    }

    /// Adds beads with their rest heights, each starting 0.1 m above it at rest, growing the
    /// coordinates in place.
    pub fn add(&mut self, coords: &mut EditCoords<'_>, rest: &[f64]) {
        let q: Vec<f64> = rest.iter().map(|r| r + 0.1).collect();
        coords.append(&q, &vec![0.0; rest.len()]);
        self.rest.extend_from_slice(rest);
        self.version += 1;
    }
}

impl Subsystem for Beads {
    fn name(&self) -> &str {
        "beads"
    }
    fn ndof(&self) -> usize {
        self.rest.len()
    }
    fn topology_version(&self) -> u64 {
        self.version
    }
    fn write_coordinates(&self, q: &mut [f64], v: &mut [f64]) {
        for (i, r) in self.rest.iter().enumerate() {
            q[i] = r + 0.1;
            v[i] = 0.0;
        }
    }
    fn dof_scales(&self, scales: &mut [f64]) {
        scales.fill(0.1);
    }
    fn diagonal_blocks(&self, sizes: &mut Vec<usize>) {
        sizes.extend(std::iter::repeat_n(1, self.rest.len()));
    }
    fn dof_name(&self, i: usize) -> String {
        format!("bead {i}")
    }
    fn load_forces(
        &mut self,
        _ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
        f: &mut [f64],
        _loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        for i in 0..self.rest.len() {
            f[i] += -K * (x.q[i] - self.rest[i]) - C * x.v[i];
        }
        self.evaluated = x.q.to_vec();
        Ok(())
    }
    fn check_physics(
        &mut self,
        _ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Sanity {
        let mut s = Sanity::default();
        if let Some((limit, seen)) = self.check {
            let q = match seen {
                Seen::NewState => x.q,
                Seen::LastEvaluation => &self.evaluated,
            };
            for (i, (q, r)) in q.iter().zip(&self.rest).enumerate() {
                s.consider(Unphysical {
                    element: format!("bead {i}"),
                    quantity: "distance from rest".into(),
                    value: (q - r).abs(),
                    limit,
                    unit: "m",
                    seen,
                    hint: None,
                });
            }
        }
        s
    }
    fn load_jacobian(
        &mut self,
        _ctx: &StepContext,
        _x: Coords<'_>,
        _env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) -> Result<(), CoreError> {
        for i in 0..self.rest.len() {
            sink.add(offset + i, offset + i, c.cm + c.cr * C + c.ck * K);
        }
        Ok(())
    }
    fn mass_times(&self, _x: Coords<'_>, a: &[f64], out: &mut [f64]) {
        out.copy_from_slice(a);
    }
    fn apply_inverse_mass(
        &self,
        _x: Coords<'_>,
        f: &[f64],
        out: &mut [f64],
    ) -> Result<(), CoreError> {
        out.copy_from_slice(f);
        Ok(())
    }
    fn end_step(
        &mut self,
        _ctx: &StepContext,
        _x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        Ok(())
    }
    fn max_frequency(&self, _method: mbs_core::Method) -> Option<f64> {
        Some(K.sqrt())
    }
    fn kinetic_energy(&self, x: Coords<'_>) -> f64 {
        x.v.iter().map(|v| 0.5 * v * v).sum()
    }
    fn save(&self) -> SubsystemSnapshot {
        let mut payload = Vec::new();
        for r in &self.rest {
            payload.extend_from_slice(&r.to_le_bytes());
        }
        payload.extend_from_slice(&self.version.to_le_bytes());
        SubsystemSnapshot {
            kind: "beads".into(),
            version: 1,
            payload,
        }
    }
    fn restore(&mut self, snapshot: &SubsystemSnapshot) -> Result<(), CoreError> {
        let p = &snapshot.payload;
        let n = (p.len() - 8) / 8;
        self.rest = (0..n)
            .map(|i| f64::from_le_bytes(p[8 * i..8 * i + 8].try_into().unwrap()))
            .collect();
        self.version = u64::from_le_bytes(p[8 * n..].try_into().unwrap());
        Ok(())
    }
}
