//! Drives: prescribed functions of time with their first and second derivatives.
//!
//! A drive gives the value of a `tt` / `rt` elementary transformation (m or rad) at time `t` (s).
//! Derivatives are analytic; at the kinks of piecewise definitions the right-hand derivative is
//! returned. Profiles such as "penetrate, then squeeze, then lift" are sums of smooth steps.

use serde::{Deserialize, Serialize};

/// A function of time with value, rate and acceleration (units of the driven coordinate).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Drive {
    /// `value` for all t.
    Constant {
        /// The constant value.
        value: f64,
    },
    /// `offset + rate * t`.
    Linear {
        /// Value at t = 0.
        #[serde(default)]
        offset: f64,
        /// Rate (unit/s).
        rate: f64,
    },
    /// From `from` at `start` to `to` at `end`, linearly; constant outside.
    Ramp {
        /// Start time (s).
        start: f64,
        /// End time (s), greater than `start`.
        end: f64,
        /// Value before `start`.
        #[serde(default)]
        from: f64,
        /// Value after `end`.
        to: f64,
    },
    /// `offset + amplitude * sin(2 pi frequency t + phase)`.
    Sine {
        /// Amplitude (unit).
        amplitude: f64,
        /// Frequency (Hz).
        frequency: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
        /// Offset (unit).
        #[serde(default)]
        offset: f64,
    },
    /// From `from` to `to` between `start` and `end` by the quintic smoothstep
    /// `10 s^3 - 15 s^4 + 6 s^5`, with zero rate and acceleration at both ends (C2).
    SmoothStep {
        /// Start time (s).
        start: f64,
        /// End time (s), greater than `start`.
        end: f64,
        /// Value before `start`.
        #[serde(default)]
        from: f64,
        /// Value after `end`.
        to: f64,
    },
    /// A vibration switched on at `t = 0`: `amplitude e(t) sin(2 pi frequency t + phase)` on
    /// `[0, stop]`, where the envelope `e` rises from 0 to 1 over the first `ramp` seconds
    /// and falls back to 0 over the last `ramp` seconds by the quintic smoothstep (`e = 1`
    /// without a ramp). Before 0 and after `stop` the drive holds its value there, with zero
    /// rate: without a ramp the rate jumps by `amplitude 2 pi frequency` at 0.
    Vibration {
        /// Amplitude (unit).
        amplitude: f64,
        /// Frequency (Hz), positive.
        frequency: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
        /// Duration of the ramp-in and of the ramp-out (s); 0: none.
        #[serde(default)]
        ramp: f64,
        /// End of the vibration (s); none: it never ends.
        #[serde(default)]
        stop: Option<f64>,
    },
    /// Piecewise-linear interpolation of `(t, value)` points with increasing `t`; constant
    /// beyond the first and last point.
    Table {
        /// `(t (s), value)` pairs.
        points: Vec<[f64; 2]>,
    },
    /// The sum of several drives.
    Sum {
        /// The terms.
        terms: Vec<Drive>,
    },
}

/// Why a drive definition is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DriveError {
    /// `end <= start` in a ramp or smooth step.
    #[error("end time {end} s must be after start time {start} s")]
    EmptyInterval {
        /// Start (s).
        start: f64,
        /// End (s).
        end: f64,
    },
    /// A table needs at least one point and increasing times.
    #[error("table times must increase (point {index})")]
    TableNotIncreasing {
        /// Index of the first point out of order.
        index: usize,
    },
    /// A table without points.
    #[error("a table needs at least one point")]
    EmptyTable,
    /// A parameter is NaN or infinite.
    #[error("parameter `{name}` is not finite")]
    NonFinite {
        /// Name of the parameter.
        name: &'static str,
    },
    /// A negative frequency.
    #[error("frequency must be non-negative, got {0} Hz")]
    NegativeFrequency(f64),
}

/// Value, rate and acceleration of a drive at one time.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DriveValue {
    /// Value (unit).
    pub value: f64,
    /// First time derivative (unit/s).
    pub rate: f64,
    /// Second time derivative (unit/s^2).
    pub accel: f64,
}

impl Drive {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), DriveError> {
        let finite = |x: f64, name: &'static str| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(DriveError::NonFinite { name })
            }
        };
        match self {
            Drive::Constant { value } => finite(*value, "value"),
            Drive::Linear { offset, rate } => {
                finite(*offset, "offset")?;
                finite(*rate, "rate")
            }
            Drive::Ramp {
                start,
                end,
                from,
                to,
            }
            | Drive::SmoothStep {
                start,
                end,
                from,
                to,
            } => {
                finite(*start, "start")?;
                finite(*end, "end")?;
                finite(*from, "from")?;
                finite(*to, "to")?;
                if end <= start {
                    return Err(DriveError::EmptyInterval {
                        start: *start,
                        end: *end,
                    });
                }
                Ok(())
            }
            Drive::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => {
                finite(*amplitude, "amplitude")?;
                finite(*frequency, "frequency")?;
                finite(*phase, "phase")?;
                finite(*offset, "offset")?;
                if *frequency < 0.0 {
                    return Err(DriveError::NegativeFrequency(*frequency));
                }
                Ok(())
            }
            Drive::Vibration {
                amplitude,
                frequency,
                phase,
                ramp,
                stop,
            } => {
                finite(*amplitude, "amplitude")?;
                finite(*frequency, "frequency")?;
                finite(*phase, "phase")?;
                finite(*ramp, "ramp")?;
                if !(*frequency > 0.0) {
                    return Err(DriveError::NegativeFrequency(*frequency));
                }
                if *ramp < 0.0 {
                    return Err(DriveError::EmptyInterval {
                        start: 0.0,
                        end: *ramp,
                    });
                }
                if let Some(stop) = stop {
                    finite(*stop, "stop")?;
                    if !(*stop > 0.0) {
                        return Err(DriveError::EmptyInterval {
                            start: 0.0,
                            end: *stop,
                        });
                    }
                }
                Ok(())
            }
            Drive::Table { points } => {
                if points.is_empty() {
                    return Err(DriveError::EmptyTable);
                }
                for (i, p) in points.iter().enumerate() {
                    finite(p[0], "t")?;
                    finite(p[1], "value")?;
                    if i > 0 && p[0] <= points[i - 1][0] {
                        return Err(DriveError::TableNotIncreasing { index: i });
                    }
                }
                Ok(())
            }
            Drive::Sum { terms } => terms.iter().try_for_each(|d| d.validate()),
        }
    }

    /// Value, rate and acceleration at time `t` (s).
    pub fn eval(&self, t: f64) -> DriveValue {
        match self {
            Drive::Constant { value } => DriveValue {
                value: *value,
                ..Default::default()
            },
            Drive::Linear { offset, rate } => DriveValue {
                value: offset + rate * t,
                rate: *rate,
                accel: 0.0,
            },
            Drive::Ramp {
                start,
                end,
                from,
                to,
            } => {
                if t < *start {
                    DriveValue {
                        value: *from,
                        ..Default::default()
                    }
                } else if t >= *end {
                    DriveValue {
                        value: *to,
                        ..Default::default()
                    }
                } else {
                    let rate = (to - from) / (end - start);
                    DriveValue {
                        value: from + rate * (t - start),
                        rate,
                        accel: 0.0,
                    }
                }
            }
            Drive::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                let (s, c) = (w * t + phase).sin_cos();
                DriveValue {
                    value: offset + amplitude * s,
                    rate: amplitude * w * c,
                    accel: -amplitude * w * w * s,
                }
            }
            Drive::SmoothStep {
                start,
                end,
                from,
                to,
            } => {
                if t <= *start {
                    return DriveValue {
                        value: *from,
                        ..Default::default()
                    };
                }
                if t >= *end {
                    return DriveValue {
                        value: *to,
                        ..Default::default()
                    };
                }
                let d = end - start;
                let s = (t - start) / d;
                let (s2, s3) = (s * s, s * s * s);
                let h = s3 * (10.0 - 15.0 * s + 6.0 * s2);
                let dh = 30.0 * s2 * (1.0 - s) * (1.0 - s);
                let ddh = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
                let a = to - from;
                DriveValue {
                    value: from + a * h,
                    rate: a * dh / d,
                    accel: a * ddh / (d * d),
                }
            }
            Drive::Vibration {
                amplitude,
                frequency,
                phase,
                ramp,
                stop,
            } => vibration(*amplitude, *frequency, *phase, *ramp, *stop, t),
            Drive::Table { points } => {
                let n = points.len();
                if t < points[0][0] || n == 1 {
                    return DriveValue {
                        value: points[0][1],
                        ..Default::default()
                    };
                }
                if t >= points[n - 1][0] {
                    return DriveValue {
                        value: points[n - 1][1],
                        ..Default::default()
                    };
                }
                // first point with time greater than t
                let k = points.partition_point(|p| p[0] <= t);
                let (a, b) = (points[k - 1], points[k]);
                let rate = (b[1] - a[1]) / (b[0] - a[0]);
                DriveValue {
                    value: a[1] + rate * (t - a[0]),
                    rate,
                    accel: 0.0,
                }
            }
            Drive::Sum { terms } => {
                let mut acc = DriveValue::default();
                for d in terms {
                    let v = d.eval(t);
                    acc.value += v.value;
                    acc.rate += v.rate;
                    acc.accel += v.accel;
                }
                acc
            }
        }
    }
}

// the quintic smoothstep and its first two derivatives at `s` in [0, 1]
fn smoothstep(s: f64) -> (f64, f64, f64) {
    let (s2, s3) = (s * s, s * s * s);
    (
        s3 * (10.0 - 15.0 * s + 6.0 * s2),
        30.0 * s2 * (1.0 - s) * (1.0 - s),
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
    )
}

// `Drive::Vibration` at `t`: the sine times the envelope, by the product rule; held outside
// [0, stop]
fn vibration(
    amplitude: f64,
    frequency: f64,
    phase: f64,
    ramp: f64,
    stop: Option<f64>,
    t: f64,
) -> DriveValue {
    let end = stop.unwrap_or(f64::INFINITY);
    let held = |at: f64| DriveValue {
        value: vibration(amplitude, frequency, phase, ramp, stop, at).value,
        rate: 0.0,
        accel: 0.0,
    };
    if t < 0.0 {
        return held(0.0);
    }
    if t > end {
        return held(end);
    }
    // envelope: rise over [0, ramp], fall over [end - ramp, end]
    let (mut e, mut de, mut dde) = (1.0, 0.0, 0.0);
    if ramp > 0.0 && t < ramp {
        let (h, dh, ddh) = smoothstep(t / ramp);
        (e, de, dde) = (h, dh / ramp, ddh / (ramp * ramp));
    }
    if ramp > 0.0 && t > end - ramp {
        let (h, dh, ddh) = smoothstep((end - t) / ramp);
        let (f, df, ddf) = (h, -dh / ramp, ddh / (ramp * ramp));
        (e, de, dde) = (e * f, de * f + e * df, dde * f + 2.0 * de * df + e * ddf);
    }
    let w = 2.0 * std::f64::consts::PI * frequency;
    let (s, c) = (w * t + phase).sin_cos();
    DriveValue {
        value: amplitude * e * s,
        rate: amplitude * (de * s + e * w * c),
        accel: amplitude * (dde * s + 2.0 * de * w * c - e * w * w * s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    // central differences of value and rate agree with the analytic derivatives
    fn check_derivatives(d: &Drive, t: f64) {
        let h = 1e-6;
        let fd_rate = (d.eval(t + h).value - d.eval(t - h).value) / (2.0 * h);
        let fd_acc = (d.eval(t + h).rate - d.eval(t - h).rate) / (2.0 * h);
        let v = d.eval(t);
        assert_relative_eq!(v.rate, fd_rate, epsilon = 1e-6, max_relative = 1e-6);
        assert_relative_eq!(v.accel, fd_acc, epsilon = 1e-5, max_relative = 1e-5);
    }

    #[test]
    fn analytic_derivatives_match_finite_differences() {
        let drives = [
            Drive::Sine {
                amplitude: 0.004,
                frequency: 35.0,
                phase: 0.3,
                offset: 0.1,
            },
            Drive::SmoothStep {
                start: 0.1,
                end: 0.6,
                from: 0.0,
                to: -0.2,
            },
            Drive::Linear {
                offset: 1.0,
                rate: -2.0,
            },
            Drive::Sum {
                terms: vec![
                    Drive::SmoothStep {
                        start: 0.0,
                        end: 0.5,
                        from: 0.0,
                        to: -0.1,
                    },
                    Drive::Sine {
                        amplitude: 0.01,
                        frequency: 2.0,
                        phase: 0.0,
                        offset: 0.0,
                    },
                ],
            },
        ];
        for d in &drives {
            for t in [0.05, 0.2, 0.33, 0.45, 0.9] {
                check_derivatives(d, t);
            }
        }
    }

    #[test]
    fn a_ramped_vibration_has_analytic_derivatives_and_starts_and_ends_at_rest() {
        let d = Drive::Vibration {
            amplitude: 0.002,
            frequency: 20.0,
            phase: 0.0,
            ramp: 0.15,
            stop: Some(1.0),
        };
        d.validate().unwrap();
        // in the ramp-in, the plateau, the ramp-out
        for t in [0.03, 0.11, 0.5, 0.77, 0.9, 0.97] {
            check_derivatives(&d, t);
        }
        for t in [0.0, 1.0, 1.5] {
            let v = d.eval(t);
            assert!(v.value.abs() < 1e-15 && v.rate.abs() < 1e-12, "{t}: {v:?}");
        }
        assert_relative_eq!(d.eval(0.5125).value, 0.002, max_relative = 1e-12);
    }

    #[test]
    fn an_unramped_vibration_starts_with_the_velocity_jump_a_omega() {
        let d = Drive::Vibration {
            amplitude: 0.002,
            frequency: 20.0,
            phase: 0.0,
            ramp: 0.0,
            stop: None,
        };
        assert_eq!(d.eval(-0.1).rate, 0.0);
        let jump = d.eval(0.0).rate;
        assert_relative_eq!(jump, 0.002 * 2.0 * std::f64::consts::PI * 20.0);
        check_derivatives(&d, 0.3);
    }

    #[test]
    fn smooth_step_reaches_its_end_values_with_zero_rate() {
        let d = Drive::SmoothStep {
            start: 1.0,
            end: 2.0,
            from: 3.0,
            to: 5.0,
        };
        assert_eq!(d.eval(0.0).value, 3.0);
        assert_eq!(d.eval(2.5).value, 5.0);
        assert_relative_eq!(d.eval(1.5).value, 4.0);
        assert!(d.eval(1.0 + 1e-9).rate.abs() < 1e-12);
    }

    #[test]
    fn table_interpolates_and_clamps() {
        let d = Drive::Table {
            points: vec![[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]],
        };
        d.validate().unwrap();
        assert_relative_eq!(d.eval(0.5).value, 1.0);
        assert_relative_eq!(d.eval(0.5).rate, 2.0);
        assert_eq!(d.eval(10.0).value, 2.0);
        assert_eq!(d.eval(-1.0).value, 0.0);
    }

    #[test]
    fn table_with_decreasing_times_is_rejected() {
        let d = Drive::Table {
            points: vec![[0.0, 0.0], [1.0, 2.0], [0.5, 2.0]],
        };
        assert_eq!(
            d.validate(),
            Err(DriveError::TableNotIncreasing { index: 2 })
        );
    }
}
