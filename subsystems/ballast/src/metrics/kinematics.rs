//! Speeds and kinetic energy of the particles.

use crate::ballast::Ballast;
use serde::{Deserialize, Serialize};

/// Kinematic summary of the particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    /// Kinetic energy (J, per thickness).
    pub kinetic_energy: f64,
    /// Largest centre-of-mass speed (m/s).
    pub max_speed: f64,
    /// Mean centre-of-mass speed (m/s).
    pub mean_speed: f64,
}

/// Speeds and kinetic energy from the subsystem's velocities (3 per particle).
pub fn kinematics(b: &Ballast, v: &[f64]) -> Kinematics {
    let n = b.len();
    let mut k = Kinematics::default();
    let (m, shapes) = (b.masses(), b.shapes());
    for i in 0..n {
        let (vx, vy, w) = (v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        let speed = (vx * vx + vy * vy).sqrt();
        let inertia = m[i] * shapes[i].polar_moment / shapes[i].area;
        k.kinetic_energy += 0.5 * (m[i] * speed * speed + inertia * w * w);
        k.max_speed = k.max_speed.max(speed);
        k.mean_speed += speed;
    }
    if n > 0 {
        k.mean_speed /= n as f64;
    }
    k
}
