//! The axes of a sweep: the values of one or more model keys (a list, a range, or given by the
//! listed points), or a number of seeds.

use crate::error::SweepError;
use crate::file::{invalid, is_column_name};
use mbs_models::{ElemPath, Location, Source};
use serde::Deserialize;

/// The most values an axis may have.
pub const MAX_VALUES: usize = 100_000;

/// An axis as serde reads it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AxisDef {
    name: String,
    #[serde(default)]
    key: Option<String>,
    #[serde(default)]
    keys: Option<Vec<String>>,
    #[serde(default)]
    values: Option<Vec<toml::Value>>,
    #[serde(default)]
    range: Option<RangeDef>,
    #[serde(default)]
    seeds: Option<i64>,
    #[serde(default)]
    first: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeDef {
    from: f64,
    to: f64,
    #[serde(default)]
    step: Option<f64>,
    #[serde(default)]
    count: Option<i64>,
}

/// One axis of a sweep.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Its name: a column of the results and part of each job's folder.
    pub name: String,
    /// Where the axis is written (its `[[axes]]` entry).
    pub at: Location,
    /// The model keys it sets, each with where it is written; a seed axis without `keys`
    /// has none here and sets every `seed` key the model file writes.
    pub keys: Vec<(String, Location)>,
    /// Its values.
    pub kind: AxisKind,
}

/// Where an axis's values come from.
#[derive(Clone, Debug)]
pub enum AxisKind {
    /// A list or a range, each value with where it is written.
    Values(Vec<(toml::Value, Location)>),
    /// The seeds `first`, `first + 1`, ... (`count` of them), set where `at` says.
    Seeds {
        /// The first seed.
        first: i64,
        /// How many.
        count: i64,
        /// Where `seeds` is written.
        at: Location,
    },
    /// The listed points give its values.
    Listed,
}

impl Axis {
    /// Whether this is the seed axis.
    pub fn is_seed(&self) -> bool {
        matches!(self.kind, AxisKind::Seeds { .. })
    }
}

/// A value of an axis as a number, when it is one.
pub fn value_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// A value of an axis as the results show it: a number in its shortest form that reads back
/// to the same bits, a string as it is, anything else as TOML.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => format!("{x}"),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Checks the axes as read: names, keys, values; at most one seed axis.
pub(crate) fn check(src: &Source, defs: Vec<AxisDef>) -> Result<Vec<Axis>, SweepError> {
    if defs.is_empty() {
        return Err(invalid(
            src.locate(&ElemPath::root()),
            "the sweep has no axis: add an [[axes]] entry (name, key and values, or seeds)",
        ));
    }
    let mut axes: Vec<Axis> = Vec::with_capacity(defs.len());
    for (i, d) in defs.into_iter().enumerate() {
        let here = ElemPath::root().key("axes").index(i);
        let at = |k: &str| src.locate(&here.clone().key(k));
        if !is_column_name(&d.name) {
            return Err(invalid(
                at("name"),
                format!(
                    "`{}` is not an axis name: letters, digits and `_` (a unit as a suffix, e.g. `frequency_Hz`)",
                    d.name
                ),
            ));
        }
        if axes.iter().any(|a| a.name == d.name) {
            return Err(invalid(
                at("name"),
                format!("axis `{}` is defined twice", d.name),
            ));
        }
        let keys: Vec<(String, Location)> = match (d.key, d.keys) {
            (Some(_), Some(_)) => {
                return Err(invalid(at("keys"), "give `key` or `keys`, not both"));
            }
            (Some(k), None) => vec![(k, at("key"))],
            (None, Some(ks)) => {
                if ks.is_empty() {
                    return Err(invalid(at("keys"), "`keys` is empty"));
                }
                ks.into_iter()
                    .enumerate()
                    .map(|(j, k)| (k, src.locate(&here.clone().key("keys").index(j))))
                    .collect()
            }
            (None, None) => Vec::new(),
        };
        let kind = match (d.values, d.range, d.seeds) {
            (Some(values), None, None) => {
                if values.is_empty() || values.len() > MAX_VALUES {
                    return Err(invalid(
                        at("values"),
                        format!("an axis has 1 to {MAX_VALUES} values, not {}", values.len()),
                    ));
                }
                AxisKind::Values(
                    values
                        .into_iter()
                        .enumerate()
                        .map(|(j, v)| (v, src.locate(&here.clone().key("values").index(j))))
                        .collect(),
                )
            }
            (None, Some(r), None) => {
                let at = at("range");
                let values = range_values(&r).map_err(|m| invalid(at.clone(), m))?;
                AxisKind::Values(
                    values
                        .into_iter()
                        .map(|x| (toml::Value::Float(x), at.clone()))
                        .collect(),
                )
            }
            (None, None, Some(count)) => {
                let first = d.first.unwrap_or(1);
                if !(1..=MAX_VALUES as i64).contains(&count) {
                    return Err(invalid(
                        at("seeds"),
                        format!("{count} seeds is not 1 to {MAX_VALUES}"),
                    ));
                }
                if first < 0 || first.checked_add(count).is_none() {
                    return Err(invalid(
                        at("first"),
                        format!("{first} is not a first seed from 0 (seeds are whole numbers)"),
                    ));
                }
                AxisKind::Seeds {
                    first,
                    count,
                    at: at("seeds"),
                }
            }
            (None, None, None) => AxisKind::Listed,
            (_, _, seeds) => {
                let second = match seeds {
                    Some(_) => "seeds",
                    None => "range",
                };
                return Err(invalid(
                    at(second),
                    "give an axis one of `values`, `range` and `seeds`, not several",
                ));
            }
        };
        if d.first.is_some() && !matches!(kind, AxisKind::Seeds { .. }) {
            return Err(invalid(at("first"), "`first` belongs to a seed axis"));
        }
        if keys.is_empty() && !matches!(kind, AxisKind::Seeds { .. }) {
            return Err(invalid(
                src.locate(&here),
                format!(
                    "axis `{}` sets no model key: give `key` (an element path such as `ballast.contact.particle.friction`) or `keys`",
                    d.name
                ),
            ));
        }
        if matches!(kind, AxisKind::Seeds { .. }) && axes.iter().any(Axis::is_seed) {
            return Err(invalid(at("seeds"), "a sweep has at most one seed axis"));
        }
        axes.push(Axis {
            name: d.name,
            at: src.locate(&here),
            keys,
            kind,
        });
    }
    Ok(axes)
}

// a range's values: from `from` by `step` up to `to` (within a billionth of the step), or
// `count` values from `from` to `to`; each rounded to 12 significant digits, so that 0.1 + 0.2
// is the 0.3 a reader wrote
fn range_values(r: &RangeDef) -> Result<Vec<f64>, String> {
    if !(r.from.is_finite() && r.to.is_finite()) || r.to < r.from {
        return Err(format!(
            "a range runs from `from` up to `to`, finite numbers: not {} to {}",
            r.from, r.to
        ));
    }
    let (n, step) = match (r.step, r.count) {
        (Some(step), None) => {
            if !(step.is_finite() && step > 0.0) {
                return Err(format!("{step} is not a positive step"));
            }
            let n = ((r.to - r.from) / step * (1.0 + 1e-9) + 1e-9).floor() + 1.0;
            (n, step)
        }
        (None, Some(count)) => {
            if count < 2 {
                return Err(format!(
                    "a range of {count} values: give at least 2 (or a list of `values`)"
                ));
            }
            (count as f64, (r.to - r.from) / (count - 1) as f64)
        }
        _ => return Err("give a range `step` or `count`, not both nor neither".into()),
    };
    if n > MAX_VALUES as f64 {
        return Err(format!("the range has more than {MAX_VALUES} values"));
    }
    Ok((0..n as usize)
        .map(|i| significant(r.from + step * i as f64))
        .collect())
}

// `x` rounded to 12 significant digits
fn significant(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn range(from: f64, to: f64, step: Option<f64>, count: Option<i64>) -> Vec<f64> {
        range_values(&RangeDef {
            from,
            to,
            step,
            count,
        })
        .unwrap()
    }

    #[test]
    fn a_range_holds_its_ends_and_the_values_a_reader_wrote() {
        assert_eq!(range(0.1, 0.5, Some(0.1), None), [0.1, 0.2, 0.3, 0.4, 0.5]);
        assert_eq!(range(20.0, 30.0, None, Some(3)), [20.0, 25.0, 30.0]);
        assert_eq!(range(1.0, 1.95, Some(0.5), None), [1.0, 1.5]);
        for bad in [
            (1.0, 0.0, Some(1.0), None),
            (0.0, 1.0, Some(0.0), None),
            (0.0, 1.0, None, Some(1)),
            (0.0, 1.0, Some(0.5), Some(3)),
            (0.0, 1.0, Some(1e-9), None),
        ] {
            assert!(
                range_values(&RangeDef {
                    from: bad.0,
                    to: bad.1,
                    step: bad.2,
                    count: bad.3
                })
                .is_err(),
                "{bad:?}"
            );
        }
    }
}
