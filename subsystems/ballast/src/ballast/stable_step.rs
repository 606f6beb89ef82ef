//! The explicit stable step: the highest frequency of the medium's contacts, from the stiffest
//! pair type on the lightest particle.

use super::Ballast;
use crate::config::SurfaceRole;

impl Ballast {
    /// The frequency (rad/s) that sets the explicit stable step (None without particles),
    /// derived below.
    pub(super) fn stable_frequency(&self) -> Option<f64> {
        self.stable_frequency_and_source().map(|(w, _)| w)
    }

    /// [`Ballast::stable_frequency`] and the parameter that sets it: a pair type's
    /// `contact.*` constants or the ground layer's damping.
    pub(super) fn stable_frequency_and_source(&self) -> Option<(f64, &'static str)> {
        // A contact at distance R from the centre of mass moves the contact point with
        // effective mass 1 / (1/m + R^2/J): with the UM parametrization its frequency is
        // k_c sqrt(1 + m R^2 / J). Up to Z = 6 stiff contacts (a dense 2-D packing) act in
        // parallel: omega_max = k_c sqrt(Z (1 + m R^2 / J)).
        //
        // Explicit stability of a damped mode under symplectic Euler: with x = h omega,
        // |trace| < 1 + det gives x^2 + 4 beta x - 4 < 0, i.e. x < 2 (sqrt(1 + beta^2) - beta),
        // for the normal spring-dashpot (velocity Verlet, whose damping sees the predicted
        // velocity v_n + h a_n, allows less: 0.96 instead of 1.35 at beta = 0.4;
        // docs/benchmarks.md "The step a contact really allows"); the sticking spring advanced
        // by h v_t adds a damping c_t h, so 3 x^2 + 4 beta_t x - 4 < 0, i.e.
        // x < (sqrt(16 beta_t^2 + 48) - 4 beta_t) / 6. The simulation takes
        // h = safety * 2 / omega, so the reported omega is omega_max * 2 / x_crit.
        const Z: f64 = 6.0;
        let mut rot: f64 = 1.0;
        let mut m_min = f64::INFINITY;
        let mut damping_rate: f64 = 0.0;
        let mut damping_source = "ground_layer.damping";
        let layer = self.model.params.ground_layer.as_ref();
        let parts = &self.particles;
        for i in 0..self.len() {
            let r = parts.shapes[i].radius;
            rot = rot.max(1.0 + parts.mass[i] * r * r / parts.inertia[i]);
            m_min = m_min.min(parts.mass[i]);
            if let Some(l) = layer {
                for (rate, name) in [
                    (l.damping / parts.mass[i], "ground_layer.damping"),
                    (
                        l.angular_damping / parts.inertia[i],
                        "ground_layer.angular_damping",
                    ),
                ] {
                    if rate > damping_rate {
                        (damping_rate, damping_source) = (rate, name);
                    }
                }
            }
        }
        if !m_min.is_finite() {
            return None;
        }
        let p = &self.model.params;
        let mut omega: f64 = 0.0;
        let mut source = "contact.particle";
        for (pair, name) in [
            (p.pair(None), "contact.particle"),
            (
                p.pair(Some(SurfaceRole::VerticalWall)),
                "contact.vertical_wall",
            ),
            (
                p.pair(Some(SurfaceRole::HorizontalWall)),
                "contact.horizontal_wall",
            ),
            (p.pair(Some(SurfaceRole::External)), "contact.external"),
        ] {
            let k = pair.constants(m_min);
            if k.stiffness <= 0.0 {
                continue;
            }
            let w = (k.stiffness / m_min).sqrt() * (Z * rot).sqrt();
            let beta = k.damping / (2.0 * (k.stiffness * m_min).sqrt());
            let mut x_crit = normal_limit(beta);
            if k.stick_stiffness > 0.0 && k.friction > 0.0 {
                let bt = k.stick_damping / (2.0 * (k.stick_stiffness * m_min).sqrt());
                let wt = (k.stick_stiffness / m_min).sqrt() * (Z * rot).sqrt();
                let xt = sticking_limit(bt);
                // the tangential mode's limit expressed on the normal frequency
                x_crit = x_crit.min(xt * w / wt);
            }
            if 2.0 * w / x_crit > omega {
                (omega, source) = (2.0 * w / x_crit, name);
            }
        }
        // an explicit step of 2 / lambda also bounds a viscous rate lambda
        if damping_rate > omega {
            return Some((damping_rate, damping_source));
        }
        Some((omega, source))
    }

    /// Computes the stable frequency if the particles changed since it was last computed.
    pub(super) fn refresh_max_frequency(&mut self) {
        if self.max_frequency.is_none() {
            self.max_frequency = Some(self.stable_frequency());
        }
    }

    /// The stable frequency (rad/s): the one computed for these particles, else computed now.
    pub(super) fn current_max_frequency(&self) -> Option<f64> {
        match self.max_frequency {
            Some(w) => w,
            None => self.stable_frequency(),
        }
    }
}

// The limits below are roots `sqrt(b^2 + c) - b`. Above b^2 = c the difference loses the
// digits of c (it is 0 at beta ~ 1e9), so the rationalized form c / (sqrt(b^2 + c) + b) is
// taken there; below, the difference loses none and gives the steps of earlier versions bit
// for bit, so that a checkpoint written by one continues with the same steps.

/// The limit of x = h omega for a normal spring-dashpot of damping ratio `beta` (>= 0):
/// 2 (sqrt(1 + beta^2) - beta).
fn normal_limit(beta: f64) -> f64 {
    let root = (1.0 + beta * beta).sqrt();
    if beta <= 1.0 {
        2.0 * (root - beta)
    } else {
        2.0 / (root + beta)
    }
}

/// The limit of x for a sticking spring of damping ratio `beta_t` (>= 0):
/// (sqrt(16 beta_t^2 + 48) - 4 beta_t) / 6.
fn sticking_limit(beta_t: f64) -> f64 {
    let root = (16.0 * beta_t * beta_t + 48.0).sqrt();
    if beta_t * beta_t <= 3.0 {
        (root - 4.0 * beta_t) / 6.0
    } else {
        8.0 / (root + 4.0 * beta_t)
    }
}

#[cfg(test)]
mod tests {
    use super::{normal_limit, sticking_limit};

    #[test]
    fn each_limit_is_continuous_at_its_switch_and_tends_to_its_asymptote_far_beyond() {
        // at the switch the two forms agree to round-off
        let (below, above) = (normal_limit(1.0), normal_limit(1.0 + 1e-15));
        assert!((below / above - 1.0).abs() < 1e-12, "{below} {above}");
        let s = 3f64.sqrt();
        let (below, above) = (sticking_limit(s), sticking_limit(s * (1.0 + 1e-15)));
        assert!((below / above - 1.0).abs() < 1e-12, "{below} {above}");
        // far beyond: 2 (sqrt(1 + b^2) - b) -> 1 / b, (sqrt(16 b^2 + 48) - 4 b) / 6 -> 1 / b
        for b in [1e3, 1e9, 1e15] {
            assert!((normal_limit(b) * b - 1.0).abs() < 1e-6, "{b}");
            assert!((sticking_limit(b) * b - 1.0).abs() < 1e-6, "{b}");
        }
        // undamped: 2 and 2 / sqrt(3)
        assert_eq!(normal_limit(0.0), 2.0);
        assert!((sticking_limit(0.0) - 2.0 / s).abs() < 1e-15);
    }
}
