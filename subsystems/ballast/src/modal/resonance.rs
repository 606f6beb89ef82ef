//! The manual's resonance check: "to avoid resonance at the vibrocompaction stage the contact
//! frequencies must be higher than the eigenfrequencies", and the eigenfrequencies higher
//! than the frequency of vibrocompaction.
//!
//! The contact partial frequencies are `sqrt(c / m_eff)` per contact (the pair type's `k_c`
//! in automatic mode), gathered per pair type over the contacts at the state. The check holds
//! when the lowest of them is above the highest eigenfrequency computed (the band asked for)
//! and every planned vibration frequency is below the lowest eigenfrequency; the margins are
//! the ratios.

use crate::ballast::{Ballast, PairType};
use crate::config::SurfaceRole;
use serde::Serialize;
use std::f64::consts::TAU;

/// The partial frequencies of one pair type's contacts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairFrequencies {
    /// `particle`, `vertical_wall`, `horizontal_wall` or `external`.
    pub pair: &'static str,
    /// The configured `k_c / 2 pi` (Hz) in automatic mode.
    pub configured_hz: Option<f64>,
    /// Contacts of this type at the state.
    pub contacts: usize,
    /// Lowest `sqrt(c / m_eff) / 2 pi` over them (Hz).
    pub min_hz: f64,
    /// Highest (Hz).
    pub max_hz: f64,
}

/// The contact partial frequencies of a medium at its state.
pub fn contact_frequencies(b: &Ballast) -> Vec<PairFrequencies> {
    let name = |p: PairType| match p {
        PairType::Particle => "particle",
        PairType::Body(r) => SurfaceRole::ALL
            .iter()
            .find(|(x, _)| *x == r)
            .map_or("external", |(_, n)| n),
    };
    let mut out: Vec<PairFrequencies> = Vec::new();
    for c in b.contacts() {
        let f = b.partial_frequency(c) / TAU;
        let pair = name(c.pair);
        match out.iter_mut().find(|p| p.pair == pair) {
            Some(p) => {
                p.contacts += 1;
                p.min_hz = p.min_hz.min(f);
                p.max_hz = p.max_hz.max(f);
            }
            None => {
                let role = match c.pair {
                    PairType::Particle => None,
                    PairType::Body(r) => Some(r),
                };
                let cfg = b.params().pair(role);
                out.push(PairFrequencies {
                    pair,
                    configured_hz: cfg.frequency.or(cfg.k_c.map(|k| k / TAU)),
                    contacts: 1,
                    min_hz: f,
                    max_hz: f,
                });
            }
        }
    }
    out.sort_by_key(|p| p.pair);
    out
}

/// The verdict of the check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Resonance {
    /// Per pair type.
    pub pairs: Vec<PairFrequencies>,
    /// Lowest contact partial frequency (Hz).
    pub lowest_contact_hz: Option<f64>,
    /// Lowest elastic eigenfrequency (Hz).
    pub lowest_eigen_hz: Option<f64>,
    /// Highest eigenfrequency computed (Hz).
    pub highest_eigen_hz: Option<f64>,
    /// The planned vibrocompaction frequencies (Hz).
    pub vibration_hz: Vec<f64>,
    /// Lowest contact frequency over the highest eigenfrequency computed (> 1: holds).
    pub contact_margin: Option<f64>,
    /// Lowest eigenfrequency over the highest vibration frequency (> 1: holds).
    pub vibration_margin: Option<f64>,
    /// Whether both conditions hold; `None` when there is nothing to compare.
    pub holds: Option<bool>,
    /// The check in a sentence.
    pub verdict: String,
}

/// The check for the eigenfrequencies `eigen_hz` (ascending) and the planned vibrations.
pub fn check(pairs: Vec<PairFrequencies>, eigen_hz: &[f64], vibration_hz: &[f64]) -> Resonance {
    let lowest_contact = pairs.iter().map(|p| p.min_hz).reduce(f64::min);
    let (lo, hi) = (eigen_hz.first().copied(), eigen_hz.last().copied());
    let contact_margin = lowest_contact.zip(hi).map(|(c, e)| c / e);
    let vib = vibration_hz.iter().copied().reduce(f64::max);
    let vibration_margin = lo.zip(vib).map(|(e, v)| e / v);
    let holds = match (contact_margin, vibration_margin) {
        (None, None) => None,
        (c, v) => Some(c.is_none_or(|m| m > 1.0) && v.is_none_or(|m| m > 1.0)),
    };
    let mut parts = Vec::new();
    if let (Some(c), Some(e), Some(m)) = (lowest_contact, hi, contact_margin) {
        parts.push(format!(
            "the lowest contact partial frequency {c:.2} Hz is {} the highest eigenfrequency computed, {e:.2} Hz (ratio {m:.3})",
            if m > 1.0 { "above" } else { "NOT above" }
        ));
    }
    if let (Some(v), Some(e), Some(m)) = (vib, lo, vibration_margin) {
        parts.push(format!(
            "the vibrocompaction frequency {v:.2} Hz is {} the lowest eigenfrequency, {e:.2} Hz (ratio {m:.3})",
            if m > 1.0 { "below" } else { "NOT below" }
        ));
    }
    let verdict = match holds {
        None => "nothing to compare: no contacts and no planned vibration".to_string(),
        Some(h) => format!(
            "the manual's condition {}: {}",
            if h { "holds" } else { "does NOT hold" },
            parts.join("; ")
        ),
    };
    Resonance {
        pairs,
        lowest_contact_hz: lowest_contact,
        lowest_eigen_hz: lo,
        highest_eigen_hz: hi,
        vibration_hz: vibration_hz.to_vec(),
        contact_margin,
        vibration_margin,
        holds,
        verdict,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(min: f64) -> PairFrequencies {
        PairFrequencies {
            pair: "particle",
            configured_hz: Some(min),
            contacts: 10,
            min_hz: min,
            max_hz: min,
        }
    }

    #[test]
    fn the_check_holds_only_with_contacts_above_and_vibration_below_the_band() {
        let eigen = [12.0, 30.0, 55.0];
        let ok = check(vec![pair(100.0)], &eigen, &[8.0]);
        assert_eq!(ok.holds, Some(true));
        assert!((ok.contact_margin.unwrap() - 100.0 / 55.0).abs() < 1e-12);
        assert!((ok.vibration_margin.unwrap() - 1.5).abs() < 1e-12);
        assert_eq!(check(vec![pair(40.0)], &eigen, &[8.0]).holds, Some(false));
        let shaken = check(vec![pair(100.0)], &eigen, &[20.0]);
        assert_eq!(shaken.holds, Some(false));
        assert!(shaken.verdict.contains("NOT below"), "{}", shaken.verdict);
        assert_eq!(check(Vec::new(), &eigen, &[]).holds, None);
    }
}
