//! The statistics of a sweep's outputs over the seeds of each point.

use serde::Serialize;

/// The mean, standard deviation and count of one output at one point.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Summary {
    /// The number of finished jobs at the point.
    pub count: usize,
    /// Their mean (`None` without a job).
    pub mean: Option<f64>,
    /// Their sample standard deviation, `sqrt(sum (x - mean)^2 / (n - 1))` (`None` with
    /// fewer than two jobs).
    pub std: Option<f64>,
}

/// The statistics of `values`, summed in their order (so that the figures do not depend on
/// the order in which the jobs ran, only on their indices).
pub fn summarize(values: &[f64]) -> Summary {
    let n = values.len();
    if n == 0 {
        return Summary {
            count: 0,
            mean: None,
            std: None,
        };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let std = (n > 1).then(|| {
        let ss: f64 = values.iter().map(|x| (x - mean) * (x - mean)).sum();
        (ss / (n - 1) as f64).sqrt()
    });
    Summary {
        count: n,
        mean: Some(mean),
        std,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spread_over_seeds_is_the_sample_standard_deviation() {
        let s = summarize(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!((s.count, s.mean), (4, Some(2.5)));
        assert!((s.std.unwrap() - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(summarize(&[7.0]).std, None);
        assert_eq!(summarize(&[]).mean, None);
    }
}
