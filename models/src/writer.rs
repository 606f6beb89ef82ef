//! Writes a [`ModelFile`] as TOML that reads like the hand-written files: sections in the
//! schema's order (the stages after the URDF includes, the subsystems' sections last), keys
//! in a fixed, natural order (`name` and `kind` first), arrays and chain elements inline, one
//! chain element per line.

use crate::schema::ModelFile;
use toml::{Table, Value};

// the order keys are written in; keys not listed follow alphabetically
const KEY_ORDER: &[&str] = &[
    // a named element's name and kind lead its table (a stage's before its `bodies`)
    "name",
    "kind",
    "version",
    "model",
    "bodies",
    "joints",
    "drives",
    "forces",
    "integrator",
    "output",
    "urdf",
    "stages",
    // chain element kinds lead their inline table
    "tc",
    "rc",
    "rc_deg",
    "tv",
    "rv",
    "tt",
    "rt",
    "file",
    "description",
    "plane",
    "gravity",
    "body",
    "parent",
    "mass",
    "inertia",
    "com",
    "outline",
    "contact",
    "chain",
    "body_a",
    "point_a",
    "body_b",
    "point_b",
    "library",
    "element",
    "attach",
    "params",
    "force",
    "moment",
    "point",
    "frame",
    "dof",
    "value",
    "initial",
    "initial_deg",
    "rate",
    "rate_deg",
    "drive",
    "stiffness",
    "damping",
    "free_value",
    "free_length",
    "preload",
    "linear",
    "angular",
    "start",
    "end",
    "from",
    "to",
    "amplitude",
    "frequency",
    "phase",
    "offset",
    "points",
    "terms",
    "method",
    "jacobian",
    "jacobian_update",
    "step",
    "auto_step",
    "end_time",
    "newton_tolerance",
    "newton_max_iterations",
    "max_halvings",
    "adaptive",
    "tolerance",
    "min_step",
    "max_step",
    "every",
    "dofs",
    "energy",
    "package_paths",
    "prefix",
    "angle",
    "angle_deg",
];

fn ordered(t: &Table) -> Vec<(&String, &Value)> {
    let mut entries: Vec<(&String, &Value)> = t.iter().collect();
    let rank = |k: &str| KEY_ORDER.iter().position(|o| *o == k).unwrap_or(usize::MAX);
    entries.sort_by(|(a, _), (b, _)| rank(a).cmp(&rank(b)).then(a.cmp(b)));
    entries
}

fn key(k: &str) -> String {
    if !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        k.to_string()
    } else {
        Value::String(k.to_string()).to_string()
    }
}

fn inline(v: &Value) -> String {
    match v {
        Value::Table(t) if t.is_empty() => "{}".to_string(),
        Value::Table(t) => format!(
            "{{ {} }}",
            ordered(t)
                .iter()
                .map(|(k, v)| format!("{} = {}", key(k), inline(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Value::Array(a) => format!("[{}]", a.iter().map(inline).collect::<Vec<_>>().join(", ")),
        scalar => scalar.to_string(),
    }
}

fn is_table_array(v: &Value) -> bool {
    matches!(v, Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_table))
}

// `key = value` lines of a table; sub-tables as `[path.key]` sections unless `inline_tables`
fn body(out: &mut String, t: &Table, path: &str, inline_tables: bool) {
    let mut sections = Vec::new();
    for (k, v) in ordered(t) {
        match v {
            Value::Table(sub) if !inline_tables => sections.push((k, sub)),
            v if is_table_array(v) => {
                // one element per line: chains, sum terms, attachments
                out.push_str(&format!("{} = [\n", key(k)));
                if let Value::Array(items) = v {
                    for item in items {
                        out.push_str(&format!("  {},\n", inline(item)));
                    }
                }
                out.push_str("]\n");
            }
            v => out.push_str(&format!("{} = {}\n", key(k), inline(v))),
        }
    }
    for (k, sub) in sections {
        let p = format!("{path}.{}", key(k));
        out.push_str(&format!("\n[{p}]\n"));
        body(out, sub, &p, false);
    }
}

/// The TOML text of a model file.
pub(crate) fn to_toml(file: &ModelFile) -> Result<String, toml::ser::Error> {
    let mut doc = Table::try_from(file)?;
    // the subsystems' sections come after the others (their keys are not listed)
    for (k, t) in &file.sections {
        doc.insert(k.clone(), Value::Table(t.clone()));
    }
    let mut out = String::new();
    // scalars first (the version), then the sections
    for (k, v) in ordered(&doc) {
        if !v.is_table() && !is_table_array(v) {
            out.push_str(&format!("{} = {}\n", key(k), inline(v)));
        }
    }
    for (k, v) in ordered(&doc) {
        match v {
            Value::Table(t) => {
                out.push_str(&format!("\n[{}]\n", key(k)));
                body(&mut out, t, &key(k), false);
            }
            Value::Array(items) if is_table_array(v) => {
                for item in items {
                    if let Value::Table(t) = item {
                        out.push_str(&format!("\n[[{}]]\n", key(k)));
                        body(&mut out, t, &key(k), true);
                    }
                }
            }
            _ => {}
        }
    }
    Ok(out)
}
