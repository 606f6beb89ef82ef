//! The jobs of a sweep: every point with every seed, each with a stable name and folder made
//! from its values, and the overrides that make its model.

use crate::axes::{Axis, AxisKind};
use crate::error::SweepError;
use crate::file::{SweepFile, invalid};
use mbs_models::{Location, Override};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// The folder of the sweep's folder that holds the jobs' folders.
pub const JOBS_DIR: &str = "jobs";

/// The longest job name kept whole; a longer one is cut and given a hash of the whole.
const LONGEST_NAME: usize = 150;

/// Where something is written in a file, as `plan.json` keeps it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Origin {
    /// The file.
    pub file: PathBuf,
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
    /// The element path.
    pub path: String,
}

impl From<&Location> for Origin {
    fn from(at: &Location) -> Self {
        Origin {
            file: at.file.to_path_buf(),
            line: at.line,
            column: at.column,
            path: at.path.clone(),
        }
    }
}

impl Origin {
    /// As a location for messages.
    pub fn location(&self) -> Location {
        Location {
            file: Arc::from(self.file.as_path()),
            line: self.line,
            column: self.column,
            path: self.path.clone(),
        }
    }
}

/// One value of a model file a job changes.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct JobOverride {
    /// The model key's element path.
    pub key: String,
    /// The value.
    pub value: toml::Value,
    /// Where the sweep file names the key.
    pub key_at: Origin,
    /// Where the sweep file gives the value.
    pub value_at: Origin,
}

impl JobOverride {
    /// As the model loader takes it.
    pub fn to_override(&self) -> Override {
        Override {
            key: self.key.clone(),
            value: self.value.clone(),
            key_at: self.key_at.location(),
            value_at: self.value_at.location(),
        }
    }
}

/// One job: a point of the sweep with one seed.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Job {
    /// Its position in the job list (from 0): the index of `ballast sweep run-one` and of the
    /// Slurm array.
    pub index: usize,
    /// Its name, made from its values: `frequency_Hz-25_seed-2`.
    pub name: String,
    /// Its folder, relative to the sweep's folder: `jobs/NAME`.
    pub folder: String,
    /// The point it belongs to (from 0), over whose seeds the statistics go.
    pub point: usize,
    /// The value of each axis, in axis order.
    pub values: Vec<(String, toml::Value)>,
    /// The model's values it changes, in axis order.
    pub overrides: Vec<JobOverride>,
}

impl Job {
    /// The overrides as the model loader takes them.
    pub fn model_overrides(&self) -> Vec<Override> {
        self.overrides
            .iter()
            .map(JobOverride::to_override)
            .collect()
    }

    /// One line of `jobs.tsv`: index, folder, and the overrides as `key=value`.
    pub fn tsv_line(&self) -> String {
        let o: Vec<String> = self
            .overrides
            .iter()
            .map(|o| format!("{}={}", o.key, o.value))
            .collect();
        format!("{}\t{}\t{}", self.index, self.folder, o.join(" "))
    }
}

/// The jobs of `file`: each point (listed, or the grid of the axes' values with the first
/// axis slowest) with each seed (innermost). `seed_keys` are the model keys of a seed axis
/// that names none. Two jobs whose values make the same name are refused.
pub fn expand(file: &SweepFile, seed_keys: &[(String, Location)]) -> Result<Vec<Job>, SweepError> {
    let listed: Vec<&Axis> = file.axes.iter().filter(|a| !a.is_seed()).collect();
    let points = points(file, &listed);
    let seeds: Vec<(i64, Location)> = match file.axes.iter().find_map(|a| match &a.kind {
        AxisKind::Seeds { first, count, at } => Some((*first, *count, at.clone())),
        _ => None,
    }) {
        Some((first, count, at)) => (first..first + count).map(|s| (s, at.clone())).collect(),
        None => Vec::new(),
    };
    let seed_runs: Vec<Option<&(i64, Location)>> = match seeds.is_empty() {
        true => vec![None],
        false => seeds.iter().map(Some).collect(),
    };
    let mut jobs = Vec::with_capacity(points.len() * seed_runs.len());
    let mut names: HashMap<String, usize> = HashMap::new();
    for (p, point) in points.iter().enumerate() {
        for seed in &seed_runs {
            let index = jobs.len();
            let mut values = Vec::with_capacity(file.axes.len());
            let mut overrides = Vec::new();
            let mut listed_values = point.iter();
            for axis in &file.axes {
                let (value, value_at) = match (&axis.kind, seed) {
                    (AxisKind::Seeds { .. }, Some((s, at))) => (toml::Value::Integer(*s), at),
                    _ => match listed_values.next() {
                        Some((v, at)) => (v.clone(), at),
                        None => unreachable!("a point has a value of every listed axis"),
                    },
                };
                let keys = match axis.keys.is_empty() {
                    true => seed_keys,
                    false => &axis.keys,
                };
                for (key, key_at) in keys {
                    overrides.push(JobOverride {
                        key: key.clone(),
                        value: value.clone(),
                        key_at: key_at.into(),
                        value_at: value_at.into(),
                    });
                }
                values.push((axis.name.clone(), value));
            }
            let name = job_name(&values);
            if let Some(other) = names.insert(name.clone(), index) {
                let at = point
                    .first()
                    .map(|(_, at)| at.clone())
                    .unwrap_or_else(|| file.axes[0].at.clone());
                return Err(invalid(
                    at,
                    format!(
                        "job {index} gets the folder `{name}` of job {other}: their values are equal, or differ only in characters a folder name cannot hold"
                    ),
                ));
            }
            jobs.push(Job {
                index,
                folder: format!("{JOBS_DIR}/{name}"),
                name,
                point: p,
                values,
                overrides,
            });
        }
    }
    Ok(jobs)
}

// the values of the listed (not seed) axes at each point: the listed points, or the grid
fn points(file: &SweepFile, listed: &[&Axis]) -> Vec<Vec<(toml::Value, Location)>> {
    if !file.points.is_empty() {
        return file.points.iter().map(|p| p.values.clone()).collect();
    }
    let lists: Vec<&Vec<(toml::Value, Location)>> = listed
        .iter()
        .filter_map(|a| match &a.kind {
            AxisKind::Values(v) => Some(v),
            _ => None,
        })
        .collect();
    let mut out: Vec<Vec<(toml::Value, Location)>> = vec![Vec::new()];
    for list in lists {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                list.iter().map(move |v| {
                    let mut p = prefix.clone();
                    p.push(v.clone());
                    p
                })
            })
            .collect();
    }
    out
}

/// The name of a job with `values`: `name-value` of each axis joined by `_`, a value's minus
/// sign written `m` and the characters a folder name cannot hold `_`.
pub fn job_name(values: &[(String, toml::Value)]) -> String {
    let parts: Vec<String> = values
        .iter()
        .map(|(axis, v)| format!("{axis}-{}", value_part(v)))
        .collect();
    let name = parts.join("_");
    match name.len() > LONGEST_NAME {
        false => name,
        true => {
            let hash = fnv1a(&name);
            let mut cut: String = name.chars().take(LONGEST_NAME - 17).collect();
            cut.push_str(&format!("-{hash:016x}"));
            cut
        }
    }
}

// a value as part of a folder name: `25`, `0.001`, `m5`, `true`, `vertical`
fn value_part(v: &toml::Value) -> String {
    let raw = match v {
        toml::Value::Float(x) => format!("{x}"),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    let signed = match raw.strip_prefix('-') {
        Some(rest) => format!("m{rest}"),
        None => raw,
    };
    signed
        .chars()
        .map(
            |c| match c.is_ascii_alphanumeric() || c == '.' || c == '+' {
                true => c,
                false => '_',
            },
        )
        .collect()
}

// FNV-1a of a name
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_is_named_by_its_values_in_axis_order() {
        let v = |a: &str, x: toml::Value| (a.to_string(), x);
        assert_eq!(
            job_name(&[
                v("frequency_Hz", toml::Value::Float(25.0)),
                v("seed", toml::Value::Integer(2))
            ]),
            "frequency_Hz-25_seed-2"
        );
        assert_eq!(
            job_name(&[
                v("shift_m", toml::Value::Float(-0.05)),
                v("method", toml::Value::String("velocity verlet".into()))
            ]),
            "shift_m-m0.05_method-velocity_verlet"
        );
        let long = job_name(&[v("x", toml::Value::String("a".repeat(400)))]);
        assert_eq!(long.len(), LONGEST_NAME);
    }
}
