//! The box motion of a vibrocompaction stage, as the manual gives it: `A sin(omega t)`
//! horizontal, vertical or both, from the stage's start, optionally with the amplitude
//! ramped in over a number of cycles (and out again before the stage's end).
//!
//! Without a ramp the box starts moving with the velocity `A omega` at once (a velocity jump
//! of `A omega` that kicks every particle touching the walls); it stops at the last whole
//! cycle before the stage's end, at rest position with a jump of `A omega` back to rest.
//! With a ramp the envelope rises by the quintic smoothstep over `ramp_cycles / f` seconds
//! and falls over the same time before the stage's end, with no jump at either end.

use crate::hard_box::BoxVibration;
use crate::limits::{MAX_FREQUENCY, check_length, shown};
use serde::Deserialize;

/// The direction of the box's vibration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Along `u`.
    Horizontal,
    /// Along `w`.
    Vertical,
    /// Both at once, in phase.
    Combined,
}

/// The motion keys of a `vibrocompaction` stage.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct MotionKeys {
    /// Horizontal, vertical or combined.
    pub direction: Direction,
    /// Amplitude of every moving component (m).
    #[serde(default)]
    pub amplitude: Option<f64>,
    /// Horizontal amplitude (m), instead of `amplitude`.
    #[serde(default)]
    pub horizontal_amplitude: Option<f64>,
    /// Vertical amplitude (m), instead of `amplitude`.
    #[serde(default)]
    pub vertical_amplitude: Option<f64>,
    /// Frequency (Hz).
    pub frequency: f64,
    /// Cycles over which the amplitude ramps in (and out); 0: none.
    #[serde(default)]
    pub ramp_cycles: f64,
}

impl MotionKeys {
    /// The horizontal and vertical amplitudes (m), or what is wrong and at which key (the
    /// key the value was written under: a component's own, else `amplitude`).
    pub fn amplitudes(&self) -> Result<(f64, f64), (&'static str, String)> {
        let component = |own: Option<f64>, own_key: &'static str| match own {
            Some(a) => (Some(a), own_key),
            None => (self.amplitude, "amplitude"),
        };
        let need = |(x, key): (Option<f64>, &'static str)| match x {
            Some(a) if a > 0.0 => check_length(a)
                .map(|()| a)
                .map_err(|m| (key, format!("the amplitude {m}"))),
            Some(a) => Err((key, format!("the amplitude must be positive, got {a} m"))),
            None => Err((
                "amplitude",
                format!("a {:?} vibration needs `amplitude` (m)", self.direction).to_lowercase(),
            )),
        };
        let h = || component(self.horizontal_amplitude, "horizontal_amplitude");
        let v = || component(self.vertical_amplitude, "vertical_amplitude");
        match self.direction {
            Direction::Horizontal => Ok((need(h())?, 0.0)),
            Direction::Vertical => Ok((0.0, need(v())?)),
            Direction::Combined => Ok((need(h())?, need(v())?)),
        }
    }

    /// Checks the frequency and the ramp; the key at fault and why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if !(self.frequency > 0.0 && self.frequency <= MAX_FREQUENCY) {
            return Err((
                "frequency",
                format!(
                    "the frequency must be positive and at most {MAX_FREQUENCY:e} Hz, got {} Hz",
                    self.frequency
                ),
            ));
        }
        if !(self.ramp_cycles >= 0.0 && self.ramp_cycles.is_finite()) {
            return Err((
                "ramp_cycles",
                format!(
                    "the ramp must be 0 or more cycles, got {}",
                    self.ramp_cycles
                ),
            ));
        }
        self.amplitudes().map(|_| ())
    }

    /// Checks that the ramp in and the ramp out fit in a stage of `duration` (s): the ramp
    /// lasts at most half of it.
    pub fn check_ramp(&self, duration: f64) -> Result<(), (&'static str, String)> {
        let ramp = self.ramp_cycles / self.frequency;
        if ramp > 0.5 * duration {
            return Err((
                "ramp_cycles",
                format!(
                    "a ramp of {} cycles at {} Hz lasts {} s, more than half the stage's {duration} s (it ramps in and out again)",
                    shown(self.ramp_cycles),
                    shown(self.frequency),
                    shown(ramp)
                ),
            ));
        }
        Ok(())
    }

    /// The box motion of stage `stage` lasting `duration` (s).
    pub fn box_vibration(&self, stage: &str, duration: f64) -> Option<BoxVibration> {
        self.check().ok()?;
        let (h, v) = self.amplitudes().ok()?;
        let ramp = self.ramp_cycles / self.frequency;
        // without a ramp the box stops at the last whole cycle, at its rest position
        let stop = match ramp > 0.0 {
            true => duration,
            false => (duration * self.frequency).floor().max(1.0) / self.frequency,
        };
        Some(BoxVibration {
            stage: stage.to_string(),
            horizontal: h,
            vertical: v,
            frequency: self.frequency,
            ramp: ramp.min(0.5 * duration),
            stop,
        })
    }
}

/// The box motions of the `vibrocompaction` entries of a model file's `[[stages]]`, read
/// from its text, in stage order. Entries that do not read are left out: the stage's own
/// compiler reports them, located.
pub fn box_vibrations(text: &str) -> Vec<BoxVibration> {
    let Ok(doc) = toml::from_str::<toml::Table>(text) else {
        return Vec::new();
    };
    let Some(toml::Value::Array(stages)) = doc.get("stages") else {
        return Vec::new();
    };
    stages
        .iter()
        .filter_map(|s| {
            let t = s.as_table()?;
            if t.get("kind")?.as_str()? != "vibrocompaction" {
                return None;
            }
            let name = t.get("name")?.as_str()?;
            let d = t.get("duration")?;
            let duration = d.as_float().or(d.as_integer().map(|i| i as f64))?;
            let keys: MotionKeys = toml::Value::Table(t.clone()).try_into().ok()?;
            keys.box_vibration(name, duration)
        })
        .collect()
}
