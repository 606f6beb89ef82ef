//! The file format, version 1: what users write, as serde types.
//!
//! These types are the parsed file, before names are resolved and values checked (that is
//! [`crate::compile`]'s job). They serialize back to TOML with [`ModelFile::to_toml_string`].
//! Every table rejects unknown keys. Lengths are in m, angles in rad (keys ending in `_deg`
//! take degrees), masses in kg, times in s; points and vectors are `[u, w]` pairs in the model
//! plane.

use crate::source::{ElemPath, Seg, Source};
use mbs_core::force::ForceFrame;
use mbs_core::{Drive, JacobianPolicy, JacobianUpdate, Method, Plane, SurfaceRole};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;

/// A whole model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Format version; must be 1.
    pub version: u32,
    /// Name, plane and gravity.
    pub model: ModelSection,
    /// Rigid bodies of the main system.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodyDef>,
    /// Generalized joints, one per body.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<JointDef>,
    /// Named functions of time used by `tt` / `rt` elements and by body forces.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub drives: Vec<DriveDef>,
    /// Force elements (gravity is added automatically and is not listed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub forces: Vec<ForceDef>,
    /// Integrator options; omitted keys take the core's defaults.
    #[serde(default, skip_serializing_if = "IntegratorSection::is_empty")]
    pub integrator: IntegratorSection,
    /// What to record.
    #[serde(default, skip_serializing_if = "OutputSection::is_empty")]
    pub output: OutputSection,
    /// URDF files whose links and joints become bodies and joints of this model.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub urdf: Vec<UrdfInclude>,
    /// The Ballast subsystem's section, kept raw: it is validated by the ballast subsystem, not
    /// here (see [`crate::RawSection`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast: Option<toml::Table>,
}

/// `[model]`: name, plane and gravity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// Name of the model (free text).
    pub name: String,
    /// Plane of 3-D space the model lives in: `"YZ"` (default), `"XZ"` or `"XY"`. Only input
    /// (URDF import) and 3-D output depend on it.
    #[serde(default)]
    pub plane: Plane,
    /// Gravitational acceleration `[u, w]` (m/s^2); default `[0, -9.81]`.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 2],
    /// Optional description (free text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}

/// `[[bodies]]`: a rigid body of the main system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDef {
    /// Unique name; `"base"` is reserved for the fixed base.
    pub name: String,
    /// Mass (kg), finite and >= 0; 0 for a massless (fictive) body.
    pub mass: f64,
    /// Moment of inertia about the centre of mass, about the plane normal (kg m^2), >= 0.
    pub inertia: f64,
    /// Centre of mass in the body frame `[u, w]` (m); default `[0, 0]`.
    #[serde(default)]
    pub com: [f64; 2],
    /// Contact outline in the body frame: vertices `[u, w]` (m), counter-clockwise, simple.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outline: Option<Vec<[f64; 2]>>,
    /// How a subsystem treats contacts with the outline: `"external"` (default),
    /// `"vertical_wall"` or `"horizontal_wall"`. Needs an `outline`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<SurfaceRole>,
}

/// `[[joints]]`: the generalized joint of one body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDef {
    /// Unique name.
    pub name: String,
    /// The child body it places.
    pub body: String,
    /// The parent body, or `"base"` (the default).
    #[serde(default = "base", skip_serializing_if = "is_base")]
    pub parent: String,
    /// Elementary transformations from the parent's frame to the child's, applied in order.
    pub chain: Vec<ChainElement>,
}

fn base() -> String {
    "base".to_string()
}

fn is_base(s: &String) -> bool {
    s == "base"
}

/// A translation axis of the frame reached so far along a chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The local horizontal axis.
    U,
    /// The local vertical axis.
    W,
}

/// One elementary transformation of a chain (written as an inline table, see the crate docs).
#[derive(Clone, Debug, PartialEq)]
pub enum ChainElement {
    /// `{ tc = "u", value = 0.5 }`: constant translation (m).
    Tc {
        /// Axis.
        axis: Axis,
        /// Length (m).
        value: f64,
    },
    /// `{ rc = 0.3 }` or `{ rc_deg = 15 }`: constant rotation about the plane normal.
    Rc {
        /// Angle (rad).
        angle: f64,
    },
    /// `{ tv = "u", dof = "x", initial = 0.0, rate = 0.0 }`: a translational degree of freedom.
    Tv {
        /// Axis.
        axis: Axis,
        /// Name of the coordinate; default `joint[i]` with `i` the element's index.
        dof: Option<String>,
        /// Initial value (m).
        initial: f64,
        /// Initial rate (m/s).
        rate: f64,
    },
    /// `{ rv = true, dof = "theta", initial = 0.5, rate = 0.0 }`: a rotational degree of freedom.
    Rv {
        /// Name of the coordinate; default `joint[i]` with `i` the element's index.
        dof: Option<String>,
        /// Initial angle (rad; `initial_deg` in degrees).
        initial: f64,
        /// Initial angular rate (rad/s; `rate_deg` in degrees/s).
        rate: f64,
    },
    /// `{ tt = "u", drive = "lift" }`: a translation prescribed by a drive (m).
    Tt {
        /// Axis.
        axis: Axis,
        /// Name of the drive.
        drive: String,
    },
    /// `{ rt = true, drive = "swing" }`: a rotation prescribed by a drive (rad).
    Rt {
        /// Name of the drive.
        drive: String,
    },
}

impl ChainElement {
    /// The short name of the element's kind: `tc`, `rc`, `tv`, `rv`, `tt` or `rt`.
    pub fn kind(&self) -> &'static str {
        match self {
            ChainElement::Tc { .. } => "tc",
            ChainElement::Rc { .. } => "rc",
            ChainElement::Tv { .. } => "tv",
            ChainElement::Rv { .. } => "rv",
            ChainElement::Tt { .. } => "tt",
            ChainElement::Rt { .. } => "rt",
        }
    }
}

/// `true`, the only value of `rv` and `rt`: a rotation is always about the plane normal.
#[derive(Clone, Copy, Debug, PartialEq)]
struct True;

impl Serialize for True {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bool(true)
    }
}

impl<'de> Deserialize<'de> for True {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = True;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(
                    "`true` (a rotation is always about the plane normal; name its coordinate \
                     with `dof = \"...\"` or its drive with `drive = \"...\"`)",
                )
            }
            fn visit_bool<E: serde::de::Error>(self, b: bool) -> Result<True, E> {
                if b {
                    Ok(True)
                } else {
                    Err(E::custom(
                        "`false` means nothing here: write `true` (the rotation is about the plane normal)",
                    ))
                }
            }
        }
        d.deserialize_bool(V)
    }
}

// the chain element as written: every key optional, combinations checked in `try_from`
#[derive(Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlatChain {
    #[serde(skip_serializing_if = "Option::is_none")]
    tc: Option<Axis>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rc: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rc_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tv: Option<Axis>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rv: Option<True>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tt: Option<Axis>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rt: Option<True>,
    #[serde(skip_serializing_if = "Option::is_none")]
    value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    dof: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    initial: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    initial_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rate: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rate_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    drive: Option<String>,
}

/// The keys a chain element of each kind takes, besides its kind key.
const CHAIN_KEYS: [(&str, &[&str]); 7] = [
    ("tc", &["value"]),
    ("rc", &[]),
    ("rc_deg", &[]),
    ("tv", &["dof", "initial", "rate"]),
    ("rv", &["dof", "initial", "initial_deg", "rate", "rate_deg"]),
    ("tt", &["drive"]),
    ("rt", &["drive"]),
];

fn one_of(keys: &[&str]) -> String {
    let quoted: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    match quoted.len() {
        0 => "no other keys".to_string(),
        1 => quoted[0].clone(),
        n => format!("{} and {}", quoted[..n - 1].join(", "), quoted[n - 1]),
    }
}

// one of `a` / `a_deg`, converted to rad
fn angle(rad: Option<f64>, deg: Option<f64>, key: &str) -> Result<Option<f64>, String> {
    match (rad, deg) {
        (Some(_), Some(_)) => Err(format!(
            "`{key}` and `{key}_deg` both given: write the angle once"
        )),
        (Some(r), None) => Ok(Some(r)),
        (None, Some(d)) => Ok(Some(d.to_radians())),
        (None, None) => Ok(None),
    }
}

impl TryFrom<FlatChain> for ChainElement {
    type Error = String;
    fn try_from(f: FlatChain) -> Result<Self, String> {
        let kinds: Vec<&str> = [
            ("tc", f.tc.is_some()),
            ("rc", f.rc.is_some()),
            ("rc_deg", f.rc_deg.is_some()),
            ("tv", f.tv.is_some()),
            ("rv", f.rv.is_some()),
            ("tt", f.tt.is_some()),
            ("rt", f.rt.is_some()),
        ]
        .into_iter()
        .filter(|(_, on)| *on)
        .map(|(k, _)| k)
        .collect();
        let kind = match kinds.as_slice() {
            [] => {
                return Err(
                    "a chain element needs its kind: one of `tc`, `rc` (or `rc_deg`), `tv`, `rv`, \
                     `tt`, `rt`, e.g. `{ tc = \"w\", value = -1.0 }`"
                        .into(),
                );
            }
            [k] => *k,
            [a, b, ..] => {
                return Err(format!(
                    "`{a}` and `{b}` in one element: write one elementary transformation per \
                     element of the chain"
                ));
            }
        };
        let present: Vec<&str> = [
            ("value", f.value.is_some()),
            ("dof", f.dof.is_some()),
            ("initial", f.initial.is_some()),
            ("initial_deg", f.initial_deg.is_some()),
            ("rate", f.rate.is_some()),
            ("rate_deg", f.rate_deg.is_some()),
            ("drive", f.drive.is_some()),
        ]
        .into_iter()
        .filter(|(_, on)| *on)
        .map(|(k, _)| k)
        .collect();
        let allowed = CHAIN_KEYS
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(&[][..], |(_, a)| *a);
        if let Some(bad) = present.iter().find(|k| !allowed.contains(k)) {
            return Err(format!(
                "`{bad}` does not belong to a `{kind}` element; it takes {}",
                one_of(allowed)
            ));
        }
        let need = |v: Option<f64>, key: &str, what: &str| {
            v.ok_or_else(|| format!("a `{kind}` element needs `{key}` ({what})"))
        };
        let need_drive = |d: Option<String>| {
            d.ok_or_else(|| {
                format!("a `{kind}` element needs `drive = \"name\"` (a [[drives]] name)")
            })
        };
        Ok(match kind {
            "tc" => ChainElement::Tc {
                axis: f.tc.unwrap_or(Axis::U),
                value: need(f.value, "value", "the length in m")?,
            },
            "rc" | "rc_deg" => ChainElement::Rc {
                angle: angle(f.rc, f.rc_deg, "rc")?.unwrap_or(0.0),
            },
            "tv" => ChainElement::Tv {
                axis: f.tv.unwrap_or(Axis::U),
                dof: f.dof,
                initial: f.initial.unwrap_or(0.0),
                rate: f.rate.unwrap_or(0.0),
            },
            "rv" => ChainElement::Rv {
                dof: f.dof,
                initial: angle(f.initial, f.initial_deg, "initial")?.unwrap_or(0.0),
                rate: angle(f.rate, f.rate_deg, "rate")?.unwrap_or(0.0),
            },
            "tt" => ChainElement::Tt {
                axis: f.tt.unwrap_or(Axis::U),
                drive: need_drive(f.drive)?,
            },
            _ => ChainElement::Rt {
                drive: need_drive(f.drive)?,
            },
        })
    }
}

impl From<&ChainElement> for FlatChain {
    fn from(e: &ChainElement) -> Self {
        let mut f = FlatChain::default();
        match e {
            ChainElement::Tc { axis, value } => {
                f.tc = Some(*axis);
                f.value = Some(*value);
            }
            ChainElement::Rc { angle } => f.rc = Some(*angle),
            ChainElement::Tv {
                axis,
                dof,
                initial,
                rate,
            } => {
                f.tv = Some(*axis);
                f.dof = dof.clone();
                f.initial = Some(*initial);
                f.rate = Some(*rate);
            }
            ChainElement::Rv { dof, initial, rate } => {
                f.rv = Some(True);
                f.dof = dof.clone();
                f.initial = Some(*initial);
                f.rate = Some(*rate);
            }
            ChainElement::Tt { axis, drive } => {
                f.tt = Some(*axis);
                f.drive = Some(drive.clone());
            }
            ChainElement::Rt { drive } => {
                f.rt = Some(True);
                f.drive = Some(drive.clone());
            }
        }
        f
    }
}

impl Serialize for ChainElement {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        FlatChain::from(self).serialize(s)
    }
}

impl<'de> Deserialize<'de> for ChainElement {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let flat = FlatChain::deserialize(d)?;
        ChainElement::try_from(flat).map_err(serde::de::Error::custom)
    }
}

// ---------------------------------------------------------------------------------------------
// drives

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
}

/// The keys each drive kind takes, besides `name` and `kind`.
pub(crate) const DRIVE_KEYS: [(&str, &[&str]); 7] = [
    ("constant", &["value"]),
    ("linear", &["offset", "rate"]),
    ("ramp", &["start", "end", "from", "to"]),
    ("sine", &["amplitude", "frequency", "phase", "offset"]),
    ("smooth_step", &["start", "end", "from", "to"]),
    ("table", &["points"]),
    ("sum", &["terms"]),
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

// ---------------------------------------------------------------------------------------------
// forces

/// `[[forces]]`: a named force element.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceDef {
    /// Unique name (`"gravity"` is reserved).
    pub name: String,
    /// The element and its attachments.
    pub kind: ForceKind,
}

/// One attachment of a plugin element: `{ dof = "x" }` or `{ body = "arm" }` (`"base"` allowed).
#[derive(Clone, Debug, PartialEq)]
pub enum Attach {
    /// A joint coordinate, by its dof name.
    Dof(String),
    /// A body, by name, or `"base"`.
    Body(String),
}

#[derive(Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlatAttach {
    #[serde(skip_serializing_if = "Option::is_none")]
    dof: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body: Option<String>,
}

impl Serialize for Attach {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Attach::Dof(d) => FlatAttach {
                dof: Some(d.clone()),
                body: None,
            },
            Attach::Body(b) => FlatAttach {
                dof: None,
                body: Some(b.clone()),
            },
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Attach {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match FlatAttach::deserialize(d)? {
            FlatAttach {
                dof: Some(x),
                body: None,
            } => Ok(Attach::Dof(x)),
            FlatAttach {
                dof: None,
                body: Some(b),
            } => Ok(Attach::Body(b)),
            _ => Err(serde::de::Error::custom(
                "an attachment is `{ dof = \"name\" }` or `{ body = \"name\" }` (exactly one key)",
            )),
        }
    }
}

/// The kinds of force element and their parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum ForceKind {
    /// `kind = "joint_spring_damper"`: `f = -stiffness (q - free_value) - damping q' + preload`
    /// on one joint coordinate.
    JointSpringDamper {
        /// The coordinate (a dof name).
        dof: String,
        /// Stiffness (N/m or N m/rad), >= 0; default 0.
        stiffness: f64,
        /// Damping (N s/m or N m s/rad), >= 0; default 0.
        damping: f64,
        /// Relaxed value of the coordinate (m or rad); default 0.
        free_value: f64,
        /// Constant force or torque added (N or N m); default 0.
        preload: f64,
    },
    /// `kind = "point_spring_damper"`: a linear spring-damper between two points; the tension
    /// `k (L - free_length) + c L' + preload` pulls the points together.
    PointSpringDamper {
        /// Body A, or `"base"`.
        body_a: String,
        /// Attachment on A in A's body frame (m); absolute for the base. Default `[0, 0]`.
        point_a: [f64; 2],
        /// Body B, or `"base"`.
        body_b: String,
        /// Attachment on B in B's body frame (m); absolute for the base. Default `[0, 0]`.
        point_b: [f64; 2],
        /// Stiffness (N/m), >= 0; default 0.
        stiffness: f64,
        /// Damping (N s/m), >= 0; default 0.
        damping: f64,
        /// Free length (m), >= 0; default: the distance of the points at t = 0.
        free_length: Option<f64>,
        /// Constant tension added (N); default 0.
        preload: f64,
    },
    /// `kind = "body_force"`: a force and a moment on a body, optionally scaled by a drive.
    BodyForce {
        /// The body.
        body: String,
        /// Force `[u, w]` (N), in `frame`; default `[0, 0]`.
        force: [f64; 2],
        /// Moment (N m); default 0.
        moment: f64,
        /// Point of application in the body frame (m); default: the centre of mass.
        point: Option<[f64; 2]>,
        /// Frame of `force`: `"world"` (default) or `"body"` (turns with the body).
        frame: ForceFrame,
        /// Optional drive name: force and moment are multiplied by its value (dimensionless).
        drive: Option<String>,
    },
    /// `kind = "body_damping"`: `F = -linear v`, `M = -angular omega` on the body's absolute
    /// motion.
    BodyDamping {
        /// The body.
        body: String,
        /// Translational damping (N s/m), >= 0; default 0.
        linear: f64,
        /// Rotational damping (N m s/rad), >= 0; default 0.
        angular: f64,
    },
    /// `kind = "plugin"`: an element from a dynamic library.
    Plugin {
        /// Library: a path (relative to the model file) or a bare name such as
        /// `"hysteretic_spring"`, searched in the plugin directories.
        library: String,
        /// Name of the element inside the library.
        element: String,
        /// Attachments in the element's port order.
        attach: Vec<Attach>,
        /// Named parameters (units as the element documents).
        params: BTreeMap<String, f64>,
    },
}

impl ForceKind {
    /// The kind as written in files.
    pub fn kind(&self) -> &'static str {
        match self {
            ForceKind::JointSpringDamper { .. } => "joint_spring_damper",
            ForceKind::PointSpringDamper { .. } => "point_spring_damper",
            ForceKind::BodyForce { .. } => "body_force",
            ForceKind::BodyDamping { .. } => "body_damping",
            ForceKind::Plugin { .. } => "plugin",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ForceTag {
    JointSpringDamper,
    PointSpringDamper,
    BodyForce,
    BodyDamping,
    Plugin,
}

/// The keys each force kind takes, besides `name` and `kind`.
pub(crate) const FORCE_KEYS: [(&str, &[&str]); 5] = [
    (
        "joint_spring_damper",
        &["dof", "stiffness", "damping", "free_value", "preload"],
    ),
    (
        "point_spring_damper",
        &[
            "body_a",
            "point_a",
            "body_b",
            "point_b",
            "stiffness",
            "damping",
            "free_length",
            "preload",
        ],
    ),
    (
        "body_force",
        &["body", "force", "moment", "point", "frame", "drive"],
    ),
    ("body_damping", &["body", "linear", "angular"]),
    ("plugin", &["library", "element", "attach", "params"]),
];

#[derive(Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlatForce {
    name: String,
    kind: ForceTag,
    #[serde(skip_serializing_if = "Option::is_none")]
    dof: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body_a: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    point_a: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body_b: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    point_b: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stiffness: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    free_value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    free_length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    preload: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    force: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    moment: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    point: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frame: Option<ForceFrame>,
    #[serde(skip_serializing_if = "Option::is_none")]
    drive: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    linear: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    angular: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    library: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    element: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    attach: Option<Vec<Attach>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    params: Option<BTreeMap<String, f64>>,
}

impl FlatForce {
    fn empty(name: String, kind: ForceTag) -> Self {
        FlatForce {
            name,
            kind,
            dof: None,
            body: None,
            body_a: None,
            point_a: None,
            body_b: None,
            point_b: None,
            stiffness: None,
            damping: None,
            free_value: None,
            free_length: None,
            preload: None,
            force: None,
            moment: None,
            point: None,
            frame: None,
            drive: None,
            linear: None,
            angular: None,
            library: None,
            element: None,
            attach: None,
            params: None,
        }
    }
}

impl TryFrom<FlatForce> for ForceDef {
    type Error = String;
    fn try_from(f: FlatForce) -> Result<Self, String> {
        let kind = match f.kind {
            ForceTag::JointSpringDamper => "joint_spring_damper",
            ForceTag::PointSpringDamper => "point_spring_damper",
            ForceTag::BodyForce => "body_force",
            ForceTag::BodyDamping => "body_damping",
            ForceTag::Plugin => "plugin",
        };
        let present: Vec<&str> = [
            ("dof", f.dof.is_some()),
            ("body", f.body.is_some()),
            ("body_a", f.body_a.is_some()),
            ("point_a", f.point_a.is_some()),
            ("body_b", f.body_b.is_some()),
            ("point_b", f.point_b.is_some()),
            ("stiffness", f.stiffness.is_some()),
            ("damping", f.damping.is_some()),
            ("free_value", f.free_value.is_some()),
            ("free_length", f.free_length.is_some()),
            ("preload", f.preload.is_some()),
            ("force", f.force.is_some()),
            ("moment", f.moment.is_some()),
            ("point", f.point.is_some()),
            ("frame", f.frame.is_some()),
            ("drive", f.drive.is_some()),
            ("linear", f.linear.is_some()),
            ("angular", f.angular.is_some()),
            ("library", f.library.is_some()),
            ("element", f.element.is_some()),
            ("attach", f.attach.is_some()),
            ("params", f.params.is_some()),
        ]
        .into_iter()
        .filter(|(_, on)| *on)
        .map(|(k, _)| k)
        .collect();
        let allowed = FORCE_KEYS
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(&[][..], |(_, a)| *a);
        if let Some(bad) = present.iter().find(|k| !allowed.contains(k)) {
            return Err(format!(
                "`{bad}` does not belong to a `{kind}` force; it takes {}",
                one_of(allowed)
            ));
        }
        let need = |v: Option<String>, key: &str, what: &str| {
            v.ok_or_else(|| format!("a `{kind}` force needs `{key}` ({what})"))
        };
        let kind = match f.kind {
            ForceTag::JointSpringDamper => ForceKind::JointSpringDamper {
                dof: need(f.dof, "dof", "the name of a joint coordinate")?,
                stiffness: f.stiffness.unwrap_or(0.0),
                damping: f.damping.unwrap_or(0.0),
                free_value: f.free_value.unwrap_or(0.0),
                preload: f.preload.unwrap_or(0.0),
            },
            ForceTag::PointSpringDamper => ForceKind::PointSpringDamper {
                body_a: need(f.body_a, "body_a", "a body name or \"base\"")?,
                point_a: f.point_a.unwrap_or([0.0, 0.0]),
                body_b: need(f.body_b, "body_b", "a body name or \"base\"")?,
                point_b: f.point_b.unwrap_or([0.0, 0.0]),
                stiffness: f.stiffness.unwrap_or(0.0),
                damping: f.damping.unwrap_or(0.0),
                free_length: f.free_length,
                preload: f.preload.unwrap_or(0.0),
            },
            ForceTag::BodyForce => ForceKind::BodyForce {
                body: need(f.body, "body", "a body name")?,
                force: f.force.unwrap_or([0.0, 0.0]),
                moment: f.moment.unwrap_or(0.0),
                point: f.point,
                frame: f.frame.unwrap_or_default(),
                drive: f.drive,
            },
            ForceTag::BodyDamping => ForceKind::BodyDamping {
                body: need(f.body, "body", "a body name")?,
                linear: f.linear.unwrap_or(0.0),
                angular: f.angular.unwrap_or(0.0),
            },
            ForceTag::Plugin => ForceKind::Plugin {
                library: need(f.library, "library", "a path or a bare library name")?,
                element: need(f.element, "element", "the element's name in the library")?,
                attach: f.attach.ok_or_else(|| {
                    "a `plugin` force needs `attach = [{ dof = \"...\" }, ...]` in the element's \
                     port order"
                        .to_string()
                })?,
                params: f.params.unwrap_or_default(),
            },
        };
        Ok(ForceDef { name: f.name, kind })
    }
}

impl From<&ForceDef> for FlatForce {
    fn from(d: &ForceDef) -> Self {
        let tag = match d.kind {
            ForceKind::JointSpringDamper { .. } => ForceTag::JointSpringDamper,
            ForceKind::PointSpringDamper { .. } => ForceTag::PointSpringDamper,
            ForceKind::BodyForce { .. } => ForceTag::BodyForce,
            ForceKind::BodyDamping { .. } => ForceTag::BodyDamping,
            ForceKind::Plugin { .. } => ForceTag::Plugin,
        };
        let mut f = FlatForce::empty(d.name.clone(), tag);
        match &d.kind {
            ForceKind::JointSpringDamper {
                dof,
                stiffness,
                damping,
                free_value,
                preload,
            } => {
                f.dof = Some(dof.clone());
                f.stiffness = Some(*stiffness);
                f.damping = Some(*damping);
                f.free_value = Some(*free_value);
                f.preload = Some(*preload);
            }
            ForceKind::PointSpringDamper {
                body_a,
                point_a,
                body_b,
                point_b,
                stiffness,
                damping,
                free_length,
                preload,
            } => {
                f.body_a = Some(body_a.clone());
                f.point_a = Some(*point_a);
                f.body_b = Some(body_b.clone());
                f.point_b = Some(*point_b);
                f.stiffness = Some(*stiffness);
                f.damping = Some(*damping);
                f.free_length = *free_length;
                f.preload = Some(*preload);
            }
            ForceKind::BodyForce {
                body,
                force,
                moment,
                point,
                frame,
                drive,
            } => {
                f.body = Some(body.clone());
                f.force = Some(*force);
                f.moment = Some(*moment);
                f.point = *point;
                f.frame = Some(*frame);
                f.drive = drive.clone();
            }
            ForceKind::BodyDamping {
                body,
                linear,
                angular,
            } => {
                f.body = Some(body.clone());
                f.linear = Some(*linear);
                f.angular = Some(*angular);
            }
            ForceKind::Plugin {
                library,
                element,
                attach,
                params,
            } => {
                f.library = Some(library.clone());
                f.element = Some(element.clone());
                f.attach = Some(attach.clone());
                f.params = Some(params.clone());
            }
        }
        f
    }
}

impl Serialize for ForceDef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        FlatForce::from(self).serialize(s)
    }
}

impl<'de> Deserialize<'de> for ForceDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let f = FlatForce::deserialize(d)?;
        ForceDef::try_from(f).map_err(serde::de::Error::custom)
    }
}

// ---------------------------------------------------------------------------------------------
// options

/// `[integrator]`: method, step and Newton options. Every key is optional; an omitted key takes
/// the value of [`mbs_core::SimOptions::default`], except in a model with a `[ballast]`
/// section, where the method defaults to velocity Verlet and an explicit method without `step`
/// or `auto_step` takes the automatic step with safety 0.5 (docs/integrator-study.md).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSection {
    /// `"symplectic-euler"`, `"velocity-verlet"`, `"implicit-euler"`, `"bdf2"` or `"park"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<Method>,
    /// Jacobian of the implicit methods: `"block-diagonal"`, `"full"` or `"none"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jacobian: Option<JacobianPolicy>,
    /// When the Jacobian is rebuilt: `"every-iteration"` or `"every-step"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jacobian_update: Option<JacobianUpdate>,
    /// Step (s), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Safety factor in (0, 1] of the automatic step of explicit methods (dimensionless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auto_step: Option<f64>,
    /// End time of a run (s), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_time: Option<f64>,
    /// Newton tolerance on position corrections, relative to each dof's scale (dimensionless), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub newton_tolerance: Option<f64>,
    /// Newton iterations before a step is rejected, >= 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub newton_max_iterations: Option<u32>,
    /// Halvings of a rejected step before the run fails.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_halvings: Option<u32>,
    /// `[integrator.adaptive]`: adaptive step of the implicit methods.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<AdaptiveSection>,
}

impl IntegratorSection {
    fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// `[integrator.adaptive]`: step control from a local error estimate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSection {
    /// Tolerated local error relative to each dof's scale (dimensionless), > 0.
    pub tolerance: f64,
    /// Smallest step (s), > 0.
    pub min_step: f64,
    /// Largest step (s), >= `min_step`.
    pub max_step: f64,
}

/// `[output]`: what the CSV time series records.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Record every n-th accepted step (>= 1, default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub every: Option<u64>,
    /// Names of the dofs to record (value and rate); default all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<Vec<String>>,
    /// Also record kinetic and potential energy (J); default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<bool>,
}

impl OutputSection {
    fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// `[[urdf]]`: a URDF file whose links and joints become bodies and joints of the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfInclude {
    /// The URDF file, relative to the model file, or `package://NAME/...`.
    pub file: String,
    /// Directories of ROS packages, `{ NAME = "dir" }`, relative to the model file; used for
    /// `package://NAME/...` in `file` and in mesh file names.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub package_paths: BTreeMap<String, String>,
    /// The body the URDF's root link is fixed to, or `"base"` (the default).
    #[serde(default = "base", skip_serializing_if = "is_base")]
    pub parent: String,
    /// Prefix added to every link, joint and dof name (default none).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub prefix: String,
    /// Position `[u, w]` of the root link's frame in the parent's frame (m); default `[0, 0]`.
    #[serde(default, skip_serializing_if = "is_zero2")]
    pub offset: [f64; 2],
    /// Rotation of the root link's frame relative to the parent's (rad); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
    /// The same rotation in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
}

fn is_zero2(v: &[f64; 2]) -> bool {
    v[0] == 0.0 && v[1] == 0.0
}

impl ModelFile {
    /// Writes the model back out as TOML (it loads again to the same model).
    ///
    /// Comments and the original key order are not kept: keys come in a fixed, natural order,
    /// chain elements one per line; angles are written in rad and defaults explicitly.
    pub fn to_toml_string(&self) -> Result<String, toml::ser::Error> {
        crate::writer::to_toml(self)
    }
}

// ---------------------------------------------------------------------------------------------
// help for messages

/// The keys allowed in the table at `parent` when serde's list would be unhelpful (the flat
/// tables of drives and forces list the keys of all kinds).
pub(crate) fn expected_keys(src: &Source, parent: &ElemPath) -> Option<Vec<String>> {
    let segs = &parent.0;
    let (section, named) = match segs.as_slice() {
        [Seg::Key(s), Seg::Index(_)] => (s.as_str(), true),
        [.., Seg::Key(t), Seg::Index(_)] if t == "terms" => ("drives", false),
        _ => return None,
    };
    let table: &[(&str, &[&str])] = match section {
        "drives" => &DRIVE_KEYS,
        "forces" => &FORCE_KEYS,
        _ => return None,
    };
    let kind = src.str_at(&parent.clone().key("kind"))?;
    let (_, keys) = table.iter().find(|(k, _)| *k == kind)?;
    let mut out: Vec<String> = Vec::new();
    if named {
        out.push("name".into());
    }
    out.push("kind".into());
    out.extend(keys.iter().map(|k| k.to_string()));
    Some(out)
}

/// What a key means, with its unit, for "missing key" messages.
pub(crate) fn key_hint(key: &str) -> &'static str {
    match key {
        "version" => "write `version = 1` at the top",
        "name" => "a unique name",
        "mass" => "kg",
        "inertia" => "kg m^2 about the centre of mass",
        "body" => "the name of the body the joint places",
        "chain" => "elementary transformations, e.g. `chain = [{ rv = true, dof = \"phi\" }]`",
        "kind" => "which kind of element",
        "file" => "a path relative to the model file",
        "model" => "a `[model]` table with at least `name`",
        "tolerance" => "dimensionless",
        "min_step" | "max_step" => "s",
        _ => "",
    }
}
