//! The explicit stable step of each method: the highest frequency of the medium's contacts,
//! from the stiffest pair type on the lightest particle, over the method's critical `h omega`.

use super::Ballast;
use crate::config::SurfaceRole;
use mbs_core::Method;
use mbs_core::integrator::stability;

impl Ballast {
    /// The frequency (rad/s) that sets the explicit stable step of `method` (None without
    /// particles), derived below, and the parameter that sets it: a pair type's `contact.*`
    /// constants or the ground layer's damping.
    pub(super) fn stable_frequency_and_source(
        &self,
        method: Method,
    ) -> Option<(f64, &'static str)> {
        // A contact at distance R from the centre of mass moves the contact point with
        // effective mass 1 / (1/m + R^2/J): with the UM parametrization its frequency is
        // k_c sqrt(1 + m R^2 / J). Up to Z = 6 stiff contacts (a dense 2-D packing) act in
        // parallel: omega_max = k_c sqrt(Z (1 + m R^2 / J)).
        //
        // Each mode is stable while x = h omega stays below the method's critical x for its
        // damping ratio: the normal spring-dashpot's is the method's own on a damped
        // oscillator (mbs_core::integrator::stability), the sticking spring's is that of the
        // spring on the committed displacement advanced by h v_t (`sticking_limit`). The
        // simulation takes h = safety * 2 / omega, so the reported omega is
        // omega_max * 2 / x_crit.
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
        // the implicit methods are compared with symplectic Euler's step
        let scheme = match method {
            Method::VelocityVerlet => Method::VelocityVerlet,
            _ => Method::SymplecticEuler,
        };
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
            let Some(mut x_crit) = scheme.critical_x(beta) else {
                continue;
            };
            if k.stick_stiffness > 0.0 && k.friction > 0.0 {
                let bt = k.stick_damping / (2.0 * (k.stick_stiffness * m_min).sqrt());
                let wt = (k.stick_stiffness / m_min).sqrt() * (Z * rot).sqrt();
                let xt = sticking_limit(scheme, bt);
                // the tangential mode's limit expressed on the normal frequency
                x_crit = x_crit.min(xt * w / wt);
            }
            if 2.0 * w / x_crit > omega {
                (omega, source) = (2.0 * w / x_crit, name);
            }
        }
        // a viscous rate lambda is stable up to h lambda = y_crit: 2 for symplectic Euler,
        // 1 for velocity Verlet
        let y_crit = scheme.critical_damping_step().unwrap_or(2.0);
        let damping_omega = damping_rate * 2.0 / y_crit;
        if damping_omega > omega {
            return Some((damping_omega, damping_source));
        }
        Some((omega, source))
    }

    /// Computes the stable frequencies if the particles changed since they were last
    /// computed.
    pub(super) fn refresh_max_frequency(&mut self) {
        if self.max_frequency.is_none() {
            self.max_frequency = Some(StableFrequencies {
                symplectic: self.stable_frequency_and_source(Method::SymplecticEuler),
                verlet: self.stable_frequency_and_source(Method::VelocityVerlet),
            });
        }
    }

    /// The stable frequency (rad/s) of `method` and what sets it: the one computed for these
    /// particles, else computed now.
    pub(super) fn current_max_frequency(&self, method: Method) -> Option<(f64, &'static str)> {
        match &self.max_frequency {
            Some(f) => match method {
                Method::VelocityVerlet => f.verlet,
                _ => f.symplectic,
            },
            None => self.stable_frequency_and_source(method),
        }
    }
}

/// The stable frequencies of the explicit methods for the current particles, and what sets
/// each (workspace: recomputed when the particles change).
#[derive(Clone, Copy, Debug)]
pub(super) struct StableFrequencies {
    /// Symplectic Euler's (also the one the implicit methods are compared with).
    symplectic: Option<(f64, &'static str)>,
    /// Velocity Verlet's.
    verlet: Option<(f64, &'static str)>,
}

/// The critical `x = h omega_t` of the sticking spring of damping ratio `beta_t` (>= 0)
/// under `scheme` (symplectic Euler or velocity Verlet).
///
/// The law's tangential force is `-(c_t (s + h v_t) + mu_t v_t)` with `s` the committed
/// displacement and `v_t` the slip rate at the evaluation, and `s + h v_t` is committed. Under
/// symplectic Euler the evaluation is at the step's start, so the committed `s` lags the
/// tangential position by exactly one step's drift and the force is the damped oscillator's:
/// the same limit as the normal spring. Under velocity Verlet the evaluation is at the end with
/// the predicted velocity `v* = v + h a`, and `s` advances by `h v*` while the position
/// advances by `h (v + v*) / 2`: on the state `(s, v, a)`, scaled to `omega_t = 1`,
///
/// ```text
///   s1 = s + x v*,   v* = v + x a,   a1 = -s1 - 2 beta_t v*,   v1 = v + x/2 (a + a1)
/// ```
///
/// whose limit is bisected (0.825 at beta_t = 0.4, against 0.961 for the normal spring).
pub(super) fn sticking_limit(scheme: Method, beta_t: f64) -> f64 {
    match scheme {
        Method::VelocityVerlet => stability::critical_x(|x| {
            let v_pred = [0.0, 1.0, x];
            let s1: [f64; 3] = std::array::from_fn(|k| [1.0, 0.0, 0.0][k] + x * v_pred[k]);
            let a1: [f64; 3] = std::array::from_fn(|k| -s1[k] - 2.0 * beta_t * v_pred[k]);
            let v1: [f64; 3] = std::array::from_fn(|k| [0.0, 1.0, 0.5 * x][k] + 0.5 * x * a1[k]);
            stability::contracts(&[s1, v1, a1])
        })
        .unwrap_or(f64::INFINITY),
        _ => Method::SymplecticEuler
            .critical_x(beta_t)
            .unwrap_or(f64::INFINITY),
    }
}

#[cfg(test)]
mod tests {
    use super::{Method, sticking_limit};

    // symplectic Euler's sticking spring on the committed displacement, iterated as the law
    // and the integrator run it: its limit is the damped oscillator's
    #[test]
    fn the_sticking_spring_under_symplectic_euler_turns_unstable_at_the_oscillators_limit() {
        let beta = 0.4;
        let x_crit = sticking_limit(Method::SymplecticEuler, beta);
        assert_eq!(x_crit, Method::SymplecticEuler.critical_x(beta).unwrap());
        let run = |x: f64| {
            let (mut s, mut v) = (1.0f64, 0.0f64);
            for _ in 0..20_000 {
                let s_trial = s + x * v;
                let f = -(s_trial + 2.0 * beta * v);
                v += x * f;
                s = s_trial;
            }
            s.abs() + v.abs()
        };
        assert!(run(0.999 * x_crit) < 1.0);
        assert!(run(1.001 * x_crit) > 1.0);
    }

    // the same under velocity Verlet: evaluated at the end with the predicted velocity
    #[test]
    fn the_sticking_spring_under_velocity_verlet_turns_unstable_at_its_bisected_limit() {
        let beta = 0.4;
        let x_crit = sticking_limit(Method::VelocityVerlet, beta);
        assert!((x_crit - 0.8248).abs() < 1e-4, "{x_crit}");
        let run = |x: f64| {
            let (mut s, mut v) = (1.0f64, 0.0f64);
            let mut a = -(s + x * v) - 2.0 * beta * v;
            for _ in 0..20_000 {
                let v_pred = v + x * a;
                let s_trial = s + x * v_pred;
                let a1 = -s_trial - 2.0 * beta * v_pred;
                v += 0.5 * x * (a + a1);
                (s, a) = (s_trial, a1);
            }
            s.abs() + v.abs()
        };
        assert!(run(0.999 * x_crit) < 1.0, "{}", run(0.999 * x_crit));
        assert!(run(1.001 * x_crit) > 1.0, "{}", run(1.001 * x_crit));
    }

    #[test]
    fn a_heavily_damped_sticking_spring_keeps_a_positive_limit_inverse_to_its_damping() {
        for scheme in [Method::SymplecticEuler, Method::VelocityVerlet] {
            for b in [1e3, 1e9] {
                let x = sticking_limit(scheme, b);
                assert!(
                    x > 0.0 && x * b > 0.1 && x * b < 10.0,
                    "{scheme:?} {b}: {x}"
                );
            }
        }
    }
}
