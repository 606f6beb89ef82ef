//! Contact laws: penetration, its rate, the slip rate and the tangential history => forces.
//!
//! A law sees scalars only (detection and geometry never know the law): the penetration
//! `Delta` (m), its rate `Delta'` (m/s), the slip rate `v_t` (m/s) along the contact tangent,
//! the committed tangential displacement `s` (m) and the step `h` (s). It returns the normal
//! force `N` (N), the tangential force `F` (N, along the tangent, acting on the body whose
//! vertex penetrates), the trial displacement to commit if the step is accepted, and the
//! partial derivatives the Jacobian needs.

use serde::{Deserialize, Serialize};

/// Constants of one contact, from its pair type and the masses of its bodies.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairConstants {
    /// Normal stiffness `c` (N/m).
    pub stiffness: f64,
    /// Normal damping `mu` (N s/m).
    pub damping: f64,
    /// Tangential (sticking) stiffness `c_t` (N/m).
    pub stick_stiffness: f64,
    /// Tangential (sticking) damping `mu_t` (N s/m).
    pub stick_damping: f64,
    /// Coefficient of sliding friction `f`.
    pub friction: f64,
}

/// Inputs of a law at one contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawInput {
    /// Penetration `Delta` (m), positive when overlapping.
    pub penetration: f64,
    /// Penetration rate `Delta'` (m/s).
    pub penetration_rate: f64,
    /// Slip rate `v_t` (m/s): tangential relative velocity of the penetrating body.
    pub slip_rate: f64,
    /// Committed tangential displacement `s` (m).
    pub history: f64,
    /// Step (s): the history advances by `h v_t` if the step is accepted.
    pub h: f64,
}

/// Outputs of a law at one contact, with partial derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawOutput {
    /// Normal force `N >= 0` (N).
    pub normal: f64,
    /// Tangential force `F` (N).
    pub tangential: f64,
    /// The tangential displacement to commit if the step is accepted (m).
    pub history: f64,
    /// True when the contact sticks.
    pub sticking: bool,
    /// `dN / dDelta` (N/m).
    pub dn_dpen: f64,
    /// `dN / dDelta'` (N s/m).
    pub dn_drate: f64,
    /// `dF / dDelta` (N/m).
    pub dt_dpen: f64,
    /// `dF / dDelta'` (N s/m).
    pub dt_drate: f64,
    /// `dF / dv_t` (N s/m).
    pub dt_dslip: f64,
    /// `dF / ds` (N/m): the sticking spring on the committed tangential displacement, which a
    /// linear analysis takes as a spring on the relative tangential motion.
    pub dt_dhistory: f64,
}

/// A contact law.
pub trait ContactLaw: Send + Sync {
    /// A short name for summaries.
    fn name(&self) -> &str;
    /// Forces and derivatives at one contact.
    fn evaluate(&self, k: &PairConstants, x: &LawInput) -> LawOutput;
    /// This law as the built-in one, if it is: the force loop then calls it directly, so that
    /// it is inlined and the derivatives the forces do not need are never computed (the same
    /// arithmetic, so the same bits). Other laws keep the default.
    fn as_builtin(&self) -> Option<&LinearViscoelasticCoulomb> {
        None
    }
}

/// Linear spring-dashpot normal force with the no-adhesion clamp, and Coulomb friction with a
/// tangential spring-dashpot for sticking (docs/physics.md §3.2-§3.3, Cundall & Strack 1979):
///
/// ```text
///   N = max(c Delta + mu Delta', 0)
///   s* = s + h v_t,   F* = -(c_t s* + mu_t v_t)
///   |F*| <= f N, f > 0:  stick, F = F*,          commit s*
///   otherwise:           slide, F = f N sign(F*), commit -sign(F*) f N / c_t
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearViscoelasticCoulomb;

impl ContactLaw for LinearViscoelasticCoulomb {
    fn name(&self) -> &str {
        "linear viscoelastic + Coulomb with sticking"
    }

    fn as_builtin(&self) -> Option<&LinearViscoelasticCoulomb> {
        Some(self)
    }

    #[inline]
    fn evaluate(&self, k: &PairConstants, x: &LawInput) -> LawOutput {
        let n = k.stiffness * x.penetration + k.damping * x.penetration_rate;
        if n <= 0.0 {
            // no adhesion: the contact carries nothing and forgets its history
            return LawOutput::default();
        }
        let ct = k.stick_stiffness;
        let s_trial = x.history + x.h * x.slip_rate;
        let f_trial = -(ct * s_trial + k.stick_damping * x.slip_rate);
        let limit = k.friction * n;
        let mut out = LawOutput {
            normal: n,
            dn_dpen: k.stiffness,
            dn_drate: k.damping,
            ..Default::default()
        };
        // without friction (a limit of zero) nothing holds the contact: it slides
        if limit > 0.0 && f_trial.abs() <= limit {
            out.tangential = f_trial;
            out.history = s_trial;
            out.sticking = true;
            out.dt_dslip = -(ct * x.h + k.stick_damping);
            out.dt_dhistory = -ct;
        } else {
            let sign = f_trial.signum();
            out.tangential = sign * limit;
            out.history = if ct > 0.0 { -sign * limit / ct } else { 0.0 };
            out.dt_dpen = sign * k.friction * k.stiffness;
            out.dt_drate = sign * k.friction * k.damping;
        }
        out
    }
}

/// Contact constants from a partial contact frequency `k_c` (rad/s) and a damping ratio
/// `beta`: `c = m_eff k_c^2`, `mu = 2 beta sqrt(c m_eff)` (the UM manual's Fig. 14.2).
pub fn automatic_constants(m_eff: f64, k_c: f64, beta: f64) -> (f64, f64) {
    // sqrt(c m_eff) = m_eff k_c
    let c = m_eff * k_c * k_c;
    (c, 2.0 * beta * m_eff * k_c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k() -> PairConstants {
        PairConstants {
            stiffness: 1e5,
            damping: 20.0,
            stick_stiffness: 8e4,
            stick_damping: 10.0,
            friction: 0.5,
        }
    }

    // central differences of the law's outputs against its reported partials
    #[test]
    fn law_partials_match_finite_differences_in_stick_and_slip() {
        let law = LinearViscoelasticCoulomb;
        for (s, vt) in [(1e-6, 1e-4), (1e-3, 0.5), (-2e-3, -0.3)] {
            let x = LawInput {
                penetration: 1e-4,
                penetration_rate: 0.01,
                slip_rate: vt,
                history: s,
                h: 1e-4,
            };
            let o = law.evaluate(&k(), &x);
            let eps = 1e-9;
            let mut p = x;
            p.penetration += eps;
            let mut m = x;
            m.penetration -= eps;
            let (op, om) = (law.evaluate(&k(), &p), law.evaluate(&k(), &m));
            assert!(((op.normal - om.normal) / (2.0 * eps) - o.dn_dpen).abs() < 1e-3);
            assert!(
                ((op.tangential - om.tangential) / (2.0 * eps) - o.dt_dpen).abs() < 1e-3 * 1e5,
                "stick {}",
                o.sticking
            );
            let mut p = x;
            p.slip_rate += eps;
            let mut m = x;
            m.slip_rate -= eps;
            let (op, om) = (law.evaluate(&k(), &p), law.evaluate(&k(), &m));
            assert!(((op.tangential - om.tangential) / (2.0 * eps) - o.dt_dslip).abs() < 1e-3);
            // the history partial: the sticking spring, and nothing while sliding
            let mut p = x;
            p.history += eps;
            let mut m = x;
            m.history -= eps;
            let (op, om) = (law.evaluate(&k(), &p), law.evaluate(&k(), &m));
            let fd = (op.tangential - om.tangential) / (2.0 * eps);
            assert!(
                (fd - o.dt_dhistory).abs() < 1e-6 * 8e4,
                "fd {fd} vs {}",
                o.dt_dhistory
            );
        }
    }

    #[test]
    fn separating_contact_has_no_force_and_no_history() {
        let law = LinearViscoelasticCoulomb;
        let o = law.evaluate(
            &k(),
            &LawInput {
                penetration: 1e-6,
                penetration_rate: -1.0,
                slip_rate: 0.2,
                history: 1e-3,
                h: 1e-4,
            },
        );
        assert_eq!(o, LawOutput::default());
    }

    #[test]
    fn sliding_spring_carries_exactly_the_coulomb_limit() {
        let law = LinearViscoelasticCoulomb;
        let o = law.evaluate(
            &k(),
            &LawInput {
                penetration: 1e-4,
                penetration_rate: 0.0,
                slip_rate: 1.0,
                history: 0.0,
                h: 1e-3,
            },
        );
        assert!(!o.sticking);
        assert!((o.tangential + 0.5 * 10.0).abs() < 1e-12);
        assert!((-k().stick_stiffness * o.history - o.tangential).abs() < 1e-12);
    }
}
