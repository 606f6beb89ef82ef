//! The medium's potential energy: the particles' weight and the springs of its contacts.
//!
//! Gravity counts for every particle, those the feeding still holds above the drop height
//! included **(choice)**: the feeding then takes energy out of the medium as the ground
//! layer's damping does. Counting only the particles that feel gravity would make the total
//! energy jump as each one is fed.

use super::Ballast;
use mbs_core::Vec2;

impl Ballast {
    /// The gravity potential of the particles at the positions `q` under gravity `g`
    /// (m/s^2): `-sum_i m_i g . x_i` (J, per thickness), with the zero of the main system's
    /// gravity.
    pub fn gravity_potential(&self, q: &[f64], g: Vec2) -> f64 {
        self.particles
            .mass
            .iter()
            .enumerate()
            .map(|(i, m)| -m * (g.x * q[3 * i] + g.y * q[3 * i + 1]))
            .sum()
    }

    /// The elastic energy of the contacts' springs at the last force evaluation (that of
    /// [`Ballast::loaded_contacts`] and the body reactions): `c Delta^2 / 2 + c_t s^2 / 2` over
    /// the contacts that carry a normal force, with `c`, `c_t` the pair's normal and sticking
    /// stiffness (N/m), `Delta` the penetration and `s` the tangential spring's stretch (m).
    /// In J per thickness.
    pub fn contact_elastic_energy(&self) -> f64 {
        let set = &self.frozen;
        set.contacts
            .iter()
            .zip(&set.results)
            .filter(|(_, r)| r.law.normal > 0.0)
            .map(|(c, r)| {
                let k = self.contact_constants(c);
                let (d, s) = (r.penetration, r.law.history);
                0.5 * (k.stiffness * d * d + k.stick_stiffness * s * s)
            })
            .sum()
    }
}
