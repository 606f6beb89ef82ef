//! A job's outputs: the figures its stages' summaries hold, by the keys the sweep file names.

use crate::error::{SweepError, folder};
use crate::plan::{PlannedOutput, SweepPlan};
use std::collections::BTreeMap;
use std::path::Path;

/// The file of a stage's folder (and of a job's folder) that holds its summary.
pub const SUMMARY_FILE: &str = mbs_stages::chain::SUMMARY_FILE;

/// The outputs of the job whose folder is `job_dir`, in the sweep file's order. A number is taken as it is, a
/// truth value as 1 or 0; a key that the summary lacks, or that holds something else, is an
/// error located at the output in the sweep file.
pub fn extract(plan: &SweepPlan, job_dir: &Path) -> Result<Vec<f64>, SweepError> {
    let mut out = Vec::with_capacity(plan.outputs.len());
    let mut read: BTreeMap<&str, serde_json::Value> = BTreeMap::new();
    for o in &plan.outputs {
        if !read.contains_key(o.stage_dir.as_str()) {
            let path = job_dir.join(&o.stage_dir).join(SUMMARY_FILE);
            read.insert(&o.stage_dir, read_json(&path)?);
        }
        let doc = &read[o.stage_dir.as_str()];
        out.push(value(o, doc)?);
    }
    Ok(out)
}

/// A JSON file of a sweep's folder.
pub(crate) fn read_json(path: &Path) -> Result<serde_json::Value, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|e| folder(path, e.to_string()))?;
    serde_json::from_str(&text).map_err(|e| folder(path, format!("not JSON: {e}")))
}

// the value of one output in its stage's summary
fn value(o: &PlannedOutput, doc: &serde_json::Value) -> Result<f64, SweepError> {
    let fail = |message: String| SweepError::Output {
        at: o.at.location(),
        output: o.output.name.clone(),
        message,
    };
    let mut v = doc;
    let mut walked = Vec::new();
    for k in o.output.key.split('.') {
        let next = match v {
            serde_json::Value::Array(a) => k.parse::<usize>().ok().and_then(|i| a.get(i)),
            other => other.get(k),
        };
        match next {
            Some(n) => {
                v = n;
                walked.push(k);
            }
            None => {
                let here = match walked.is_empty() {
                    true => "the summary".to_string(),
                    false => format!("`{}`", walked.join(".")),
                };
                let has = match v {
                    serde_json::Value::Object(m) => format!(
                        "{here} has {}",
                        m.keys()
                            .map(|k| format!("`{k}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    serde_json::Value::Array(a) => {
                        format!("{here} has elements 0 to {}", a.len().saturating_sub(1))
                    }
                    other => format!("{here} is {other}"),
                };
                return Err(fail(format!(
                    "{}/{SUMMARY_FILE} has no `{}`: {has}",
                    o.stage_dir, o.output.key
                )));
            }
        }
    }
    match v {
        serde_json::Value::Number(n) => n
            .as_f64()
            .ok_or_else(|| fail(format!("`{}` is {n}, not a number", o.output.key))),
        serde_json::Value::Bool(b) => Ok(f64::from(u8::from(*b))),
        other => Err(fail(format!(
            "{}/{SUMMARY_FILE}: `{}` is {other}, not a number",
            o.stage_dir, o.output.key
        ))),
    }
}
