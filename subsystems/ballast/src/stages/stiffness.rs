//! Stiffness of a loaded body from its force–displacement samples.
//!
//! * secant stiffness: `(F1 - F0) / (d1 - d0)` between the samples at 10 % and 90 % of the
//!   load's magnitude (the seating at the start and the end of the ramp left out);
//! * tangent stiffness: the least-squares slope of `F(d)` over the samples between 70 % and
//!   90 % of the magnitude;
//! * resistance: the largest reaction of the medium against the load, and the displacement
//!   at which it was reached (a lateral push's peak resistance).

use serde_json::{Value, json};

/// What the samples give.
#[derive(Clone, Debug, PartialEq)]
pub struct Stiffness {
    /// Secant stiffness (N/m, per thickness); `None` when the load did not reach 90 %.
    pub secant: Option<f64>,
    /// Tangent stiffness (N/m, per thickness).
    pub tangent: Option<f64>,
    /// The largest resistance (N, per thickness).
    pub peak_resistance: f64,
    /// The displacement at the peak (m).
    pub displacement_at_peak: f64,
    /// The load and displacement at the end (N, m).
    pub end: (f64, f64),
}

impl Stiffness {
    /// From samples `[t, load, displacement, resistance, contacts]` of a load ramping to
    /// `magnitude` (N).
    pub fn of(samples: &[[f64; 5]], magnitude: f64) -> Stiffness {
        let at = |frac: f64| samples.iter().find(|s| s[1] >= frac * magnitude);
        let secant = match (at(0.1), at(0.9)) {
            (Some(a), Some(b)) if b[2] != a[2] => Some((b[1] - a[1]) / (b[2] - a[2])),
            _ => None,
        };
        let band: Vec<(f64, f64)> = samples
            .iter()
            .filter(|s| s[1] >= 0.7 * magnitude && s[1] <= 0.9 * magnitude)
            .map(|s| (s[2], s[1]))
            .collect();
        let tangent = slope(&band);
        let peak = samples
            .iter()
            .max_by(|a, b| a[3].total_cmp(&b[3]))
            .copied()
            .unwrap_or([0.0; 5]);
        let last = samples.last().copied().unwrap_or([0.0; 5]);
        Stiffness {
            secant,
            tangent,
            peak_resistance: peak[3],
            displacement_at_peak: peak[2],
            end: (last[1], last[2]),
        }
    }

    /// The results as summary entries, units in the keys.
    pub fn entries(&self) -> Vec<(&'static str, Value)> {
        let opt = |x: Option<f64>| x.map_or(Value::Null, |v| json!(v));
        vec![
            ("secant_stiffness_N_m", opt(self.secant)),
            ("tangent_stiffness_N_m", opt(self.tangent)),
            ("peak_resistance_N", json!(self.peak_resistance)),
            ("displacement_at_peak_m", json!(self.displacement_at_peak)),
            ("load_end_N", json!(self.end.0)),
            ("displacement_end_m", json!(self.end.1)),
        ]
    }
}

// least-squares slope of y(x), `None` with fewer than 3 points or no spread in x
fn slope(p: &[(f64, f64)]) -> Option<f64> {
    if p.len() < 3 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|a| a.0).sum::<f64>() / n,
        p.iter().map(|a| a.1).sum::<f64>() / n,
    );
    let sxx: f64 = p.iter().map(|a| (a.0 - mx) * (a.0 - mx)).sum();
    let sxy: f64 = p.iter().map(|a| (a.0 - mx) * (a.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_spring_gives_its_stiffness_as_secant_and_tangent() {
        let k = 7.0e6;
        let samples: Vec<[f64; 5]> = (0..=100)
            .map(|i| {
                let f = 200.0 * i as f64;
                [i as f64, f, f / k + 1e-4, f, 5.0]
            })
            .collect();
        let s = Stiffness::of(&samples, 20000.0);
        assert!((s.secant.unwrap() - k).abs() < 1e-6 * k);
        assert!((s.tangent.unwrap() - k).abs() < 1e-6 * k);
        assert_eq!(s.peak_resistance, 20000.0);
    }
}
