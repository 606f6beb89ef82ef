//! Uniform gravity.

use super::{ForceElement, ForceError, ForceInput, PortKind};
use crate::math::Vec2;

/// Uniform gravity on the bodies of its ports: `f = m g`, no moment (`K = R = 0`).
#[derive(Clone, Debug)]
pub struct Gravity {
    g: Vec2,
    masses: Vec<f64>,
}

impl Gravity {
    /// Gravity `g` (m/s^2) on bodies of the given masses (kg), one per port.
    pub fn new(g: Vec2, masses: Vec<f64>) -> Self {
        Self { g, masses }
    }
}

impl ForceElement for Gravity {
    fn kind(&self) -> &str {
        "gravity"
    }
    fn port_kinds(&self) -> Vec<PortKind> {
        vec![PortKind::Body; self.masses.len()]
    }
    fn eval(&self, _input: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        for (i, m) in self.masses.iter().enumerate() {
            f[3 * i] = m * self.g.x;
            f[3 * i + 1] = m * self.g.y;
            f[3 * i + 2] = 0.0;
        }
        Ok(())
    }
    fn jacobian(&self, _: &ForceInput<'_>, k: &mut [f64], r: &mut [f64]) -> Result<(), ForceError> {
        k.fill(0.0);
        r.fill(0.0);
        Ok(())
    }
    fn potential_energy(&self, inp: &ForceInput<'_>) -> Option<f64> {
        Some(
            self.masses
                .iter()
                .enumerate()
                .map(|(i, m)| -m * (self.g.x * inp.x[3 * i] + self.g.y * inp.x[3 * i + 1]))
                .sum(),
        )
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}
