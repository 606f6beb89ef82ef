//! The model a run's checkpoints were written under, kept beside them as `model.json`: when a
//! checkpoint is refused (or continued with `--force-model-change`) under another model, the
//! two are compared key by key and the differences listed, where the stamps alone only say
//! that they differ.

use crate::loaded::LoadedModel;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// File name of a [`ModelRecord`] in a run's output directory.
pub const MODEL_RECORD_FILE: &str = "model.json";

/// A model as a run's checkpoints are stamped with it: its fingerprint and the content the
/// fingerprint is taken of (the file as parsed, every key and value, in JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelRecord {
    /// The model's name.
    pub name: String,
    /// The fingerprint the checkpoints carry ([`LoadedModel::fingerprint`], or
    /// [`LoadedModel::fingerprint_through_stage`] of `through_stage`).
    pub fingerprint: u64,
    /// The last stage of the chain the content holds (0 first); `None`: all of them.
    pub through_stage: Option<usize>,
    /// The content: `{"file": ..., "sections": ...}`.
    pub content: Value,
}

/// One difference between two models: the key's path (`ballast.contact.particle.friction`,
/// `stages[2].frequency`) and its value in each (`None` where it is not written).
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    /// The key's path.
    pub path: String,
    /// Its value in the model the checkpoint was written under.
    pub before: Option<Value>,
    /// Its value in this model.
    pub now: Option<Value>,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let shown = |v: &Option<Value>| v.as_ref().map_or("(not set)".into(), Value::to_string);
        write!(
            f,
            "{}: {} then, {} now",
            self.path,
            shown(&self.before),
            shown(&self.now)
        )
    }
}

impl LoadedModel {
    /// The record of this model as the checkpoints of its stage `through_stage` (or, with
    /// `None`, of a run of the whole file) are stamped with it.
    pub fn record(&self, through_stage: Option<usize>) -> ModelRecord {
        let mut file = self.file.clone();
        if let Some(k) = through_stage {
            file.stages.truncate(k + 1);
        }
        let fingerprint = match through_stage {
            Some(k) => self.fingerprint_through_stage(k),
            None => self.fingerprint(),
        };
        ModelRecord {
            name: self.model.name.clone(),
            fingerprint,
            through_stage,
            content: serde_json::json!({
                "file": serde_json::to_value(&file).unwrap_or(Value::Null),
                "sections": serde_json::to_value(&file.sections).unwrap_or(Value::Null),
            }),
        }
    }
}

/// The keys whose values differ between `before` and `now`, in key order, with the paths of
/// the model file (the sections' keys under their section's name).
pub fn differences(before: &ModelRecord, now: &ModelRecord) -> Vec<Difference> {
    let mut out = Vec::new();
    let part = |r: &ModelRecord, k: &str| r.content.get(k).cloned().unwrap_or(Value::Null);
    let (mut b, mut n) = (part(before, "file"), part(now, "file"));
    // the sections are compared under their own names, not twice
    for v in [&mut b, &mut n] {
        if let Some(o) = v.as_object_mut() {
            o.remove("sections");
        }
    }
    walk("", Some(&b), Some(&n), &mut out);
    walk(
        "",
        Some(&part(before, "sections")),
        Some(&part(now, "sections")),
        &mut out,
    );
    out
}

// the differences below `path`
fn walk(path: &str, before: Option<&Value>, now: Option<&Value>, out: &mut Vec<Difference>) {
    let join = |k: &str| match path.is_empty() {
        true => k.to_string(),
        false => format!("{path}.{k}"),
    };
    match (before, now) {
        (Some(Value::Object(b)), Some(Value::Object(n))) => {
            let mut keys: Vec<&String> = b.keys().chain(n.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                walk(&join(k), b.get(k), n.get(k), out);
            }
        }
        (Some(Value::Array(b)), Some(Value::Array(n))) => {
            for i in 0..b.len().max(n.len()) {
                walk(&format!("{path}[{i}]"), b.get(i), n.get(i), out);
            }
        }
        (b, n) if b == n => {}
        // a key the serializer writes as null is not set
        (Some(Value::Null) | None, Some(Value::Null) | None) => {}
        (b, n) => out.push(Difference {
            path: path.to_string(),
            before: b.filter(|v| !v.is_null()).cloned(),
            now: n.filter(|v| !v.is_null()).cloned(),
        }),
    }
}

/// The differences as lines for a message: at most `max`, then how many more.
pub fn listed(diffs: &[Difference], max: usize) -> String {
    let mut s: Vec<String> = diffs.iter().take(max).map(|d| format!("  {d}")).collect();
    if diffs.len() > max {
        s.push(format!("  and {} more", diffs.len() - max));
    }
    s.join("\n")
}

#[cfg(test)]
mod tests {
    use super::{ModelRecord, differences, listed};
    use serde_json::json;

    fn record(file: serde_json::Value, sections: serde_json::Value) -> ModelRecord {
        ModelRecord {
            name: "m".into(),
            fingerprint: 1,
            through_stage: None,
            content: json!({ "file": file, "sections": sections }),
        }
    }

    #[test]
    fn differences_name_each_changed_added_and_removed_key_by_its_path_in_key_order() {
        let before = record(
            json!({ "model": { "name": "m" }, "stages": [{ "name": "a", "duration": 1.0 }], "gone": 2 }),
            json!({ "ballast": { "contact": { "particle": { "friction": 0.5 } }, "seed": 7 } }),
        );
        let now = record(
            json!({ "model": { "name": "m" }, "stages": [{ "name": "a", "duration": 2.0 }, { "name": "b" }], "new": null }),
            json!({ "ballast": { "contact": { "particle": { "friction": 0.6 } }, "seed": 7 } }),
        );
        let d = differences(&before, &now);
        let shown: Vec<String> = d.iter().map(ToString::to_string).collect();
        assert_eq!(
            shown,
            [
                "gone: 2 then, (not set) now",
                "stages[0].duration: 1.0 then, 2.0 now",
                "stages[1]: (not set) then, {\"name\":\"b\"} now",
                "ballast.contact.particle.friction: 0.5 then, 0.6 now",
            ]
        );
        assert!(differences(&before, &before).is_empty());
        assert_eq!(listed(&d, 2).lines().last(), Some("  and 2 more"));
    }
}
