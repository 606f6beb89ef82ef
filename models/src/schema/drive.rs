//! `[[drives]]`: named functions of time, written as the core's [`mbs_core::Drive`] with a
//! `kind` key; a `sum` holds unnamed terms of the same form.

use super::help::one_of;
use mbs_core::Drive;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `[[drives]]`: a named function of time. `kind` and the other keys are those of
/// [`mbs_core::Drive`] (see the crate docs for the table of kinds and their units).
#[derive(Clone, Debug, PartialEq)]
pub struct DriveDef {
    /// Unique name.
    pub name: String,
    /// The function of time; its values are in m for `tt`, rad for `rt`, and a dimensionless
    /// factor for a body force.
    pub drive: Drive,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum DriveTag {
    Constant,
    Linear,
    Ramp,
    Sine,
    SmoothStep,
    Table,
    Sum,
    Vibration,
}

/// The keys each drive kind takes, besides `name` and `kind`.
pub(crate) const DRIVE_KEYS: [(&str, &[&str]); 8] = [
    ("constant", &["value"]),
    ("linear", &["offset", "rate"]),
    ("ramp", &["start", "end", "from", "to"]),
    ("sine", &["amplitude", "frequency", "phase", "offset"]),
    ("smooth_step", &["start", "end", "from", "to"]),
    ("table", &["points"]),
    ("sum", &["terms"]),
    (
        "vibration",
        &["amplitude", "frequency", "phase", "ramp", "stop"],
    ),
];

#[derive(Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlatDrive {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    kind: DriveTag,
    #[serde(skip_serializing_if = "Option::is_none")]
    value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    offset: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rate: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    end: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    from: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    to: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frequency: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    phase: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ramp: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stop: Option<f64>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::pair::optional_list"
    )]
    points: Option<Vec<[f64; 2]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    terms: Option<Vec<DriveTerm>>,
}

// a term of a sum: a drive without a name
#[derive(Clone)]
struct DriveTerm(Drive);

impl Serialize for DriveTerm {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        flat_drive(None, &self.0).serialize(s)
    }
}

impl<'de> Deserialize<'de> for DriveTerm {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let f = FlatDrive::deserialize(d)?;
        if f.name.is_some() {
            return Err(serde::de::Error::custom(
                "`name` does not belong to a term of a sum: terms are not named",
            ));
        }
        drive_from_flat(f)
            .map(DriveTerm)
            .map_err(serde::de::Error::custom)
    }
}

fn drive_from_flat(f: FlatDrive) -> Result<Drive, String> {
    let kind = match f.kind {
        DriveTag::Constant => "constant",
        DriveTag::Linear => "linear",
        DriveTag::Ramp => "ramp",
        DriveTag::Sine => "sine",
        DriveTag::SmoothStep => "smooth_step",
        DriveTag::Table => "table",
        DriveTag::Sum => "sum",
        DriveTag::Vibration => "vibration",
    };
    let present: Vec<&str> = [
        ("value", f.value.is_some()),
        ("offset", f.offset.is_some()),
        ("rate", f.rate.is_some()),
        ("start", f.start.is_some()),
        ("end", f.end.is_some()),
        ("from", f.from.is_some()),
        ("to", f.to.is_some()),
        ("amplitude", f.amplitude.is_some()),
        ("frequency", f.frequency.is_some()),
        ("phase", f.phase.is_some()),
        ("ramp", f.ramp.is_some()),
        ("stop", f.stop.is_some()),
        ("points", f.points.is_some()),
        ("terms", f.terms.is_some()),
    ]
    .into_iter()
    .filter(|(_, on)| *on)
    .map(|(k, _)| k)
    .collect();
    let allowed = DRIVE_KEYS
        .iter()
        .find(|(k, _)| *k == kind)
        .map_or(&[][..], |(_, a)| *a);
    if let Some(bad) = present.iter().find(|k| !allowed.contains(k)) {
        return Err(format!(
            "`{bad}` does not belong to a `{kind}` drive; it takes {}",
            one_of(allowed)
        ));
    }
    let need = |v: Option<f64>, key: &str, what: &str| {
        v.ok_or_else(|| format!("a `{kind}` drive needs `{key}` ({what})"))
    };
    Ok(match f.kind {
        DriveTag::Constant => Drive::Constant {
            value: need(f.value, "value", "the constant value")?,
        },
        DriveTag::Linear => Drive::Linear {
            offset: f.offset.unwrap_or(0.0),
            rate: need(f.rate, "rate", "units per s")?,
        },
        DriveTag::Ramp => Drive::Ramp {
            start: need(f.start, "start", "s")?,
            end: need(f.end, "end", "s")?,
            from: f.from.unwrap_or(0.0),
            to: need(f.to, "to", "the value after `end`")?,
        },
        DriveTag::SmoothStep => Drive::SmoothStep {
            start: need(f.start, "start", "s")?,
            end: need(f.end, "end", "s")?,
            from: f.from.unwrap_or(0.0),
            to: need(f.to, "to", "the value after `end`")?,
        },
        DriveTag::Sine => Drive::Sine {
            amplitude: need(f.amplitude, "amplitude", "units of the driven value")?,
            frequency: need(f.frequency, "frequency", "Hz")?,
            phase: f.phase.unwrap_or(0.0),
            offset: f.offset.unwrap_or(0.0),
        },
        DriveTag::Vibration => Drive::Vibration {
            amplitude: need(f.amplitude, "amplitude", "units of the driven value")?,
            frequency: need(f.frequency, "frequency", "Hz")?,
            phase: f.phase.unwrap_or(0.0),
            ramp: f.ramp.unwrap_or(0.0),
            stop: f.stop,
        },
        DriveTag::Table => Drive::Table {
            points: f
                .points
                .ok_or_else(|| "a `table` drive needs `points = [[t, value], ...]`".to_string())?,
        },
        DriveTag::Sum => Drive::Sum {
            terms: f
                .terms
                .ok_or_else(|| "a `sum` drive needs `terms = [{ kind = ... }, ...]`".to_string())?
                .into_iter()
                .map(|t| t.0)
                .collect(),
        },
    })
}

fn flat_drive(name: Option<String>, d: &Drive) -> FlatDrive {
    let mut f = FlatDrive {
        name,
        kind: DriveTag::Constant,
        value: None,
        offset: None,
        rate: None,
        start: None,
        end: None,
        from: None,
        to: None,
        amplitude: None,
        frequency: None,
        phase: None,
        ramp: None,
        stop: None,
        points: None,
        terms: None,
    };
    match d {
        Drive::Constant { value } => f.value = Some(*value),
        Drive::Linear { offset, rate } => {
            f.kind = DriveTag::Linear;
            f.offset = Some(*offset);
            f.rate = Some(*rate);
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
            f.kind = if matches!(d, Drive::Ramp { .. }) {
                DriveTag::Ramp
            } else {
                DriveTag::SmoothStep
            };
            f.start = Some(*start);
            f.end = Some(*end);
            f.from = Some(*from);
            f.to = Some(*to);
        }
        Drive::Sine {
            amplitude,
            frequency,
            phase,
            offset,
        } => {
            f.kind = DriveTag::Sine;
            f.amplitude = Some(*amplitude);
            f.frequency = Some(*frequency);
            f.phase = Some(*phase);
            f.offset = Some(*offset);
        }
        Drive::Vibration {
            amplitude,
            frequency,
            phase,
            ramp,
            stop,
        } => {
            f.kind = DriveTag::Vibration;
            f.amplitude = Some(*amplitude);
            f.frequency = Some(*frequency);
            f.phase = Some(*phase);
            f.ramp = Some(*ramp);
            f.stop = *stop;
        }
        Drive::Table { points } => {
            f.kind = DriveTag::Table;
            f.points = Some(points.clone());
        }
        Drive::Sum { terms } => {
            f.kind = DriveTag::Sum;
            f.terms = Some(terms.iter().cloned().map(DriveTerm).collect());
        }
    }
    f
}

impl Serialize for DriveDef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        flat_drive(Some(self.name.clone()), &self.drive).serialize(s)
    }
}

impl<'de> Deserialize<'de> for DriveDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut f = FlatDrive::deserialize(d)?;
        let name = f
            .name
            .take()
            .ok_or_else(|| serde::de::Error::missing_field("name"))?;
        let drive = drive_from_flat(f).map_err(serde::de::Error::custom)?;
        Ok(DriveDef { name, drive })
    }
}
