//! `[[joints]]` and their chains of elementary transformations, each an inline table with one
//! kind key (`tc`, `rc`, `tv`, `rv`, `tt`, `rt`).

use super::help::one_of;
use super::{base, is_base};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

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
