//! Help for messages: the keys a table takes and what a missing key means.

use super::ForceKind;
use super::drive::DRIVE_KEYS;
use crate::source::{ElemPath, Seg, Source};

// "`a`, `b` and `c`": the keys of a kind, for messages
pub(super) fn one_of(keys: &[&str]) -> String {
    let quoted: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    match quoted.len() {
        0 => "no other keys".to_string(),
        1 => quoted[0].clone(),
        n => format!("{} and {}", quoted[..n - 1].join(", "), quoted[n - 1]),
    }
}

/// The keys allowed in the table at `parent` when serde's list would be unhelpful: the flat
/// table of drives lists the keys of all kinds, and a force kind's table lacks `name` and
/// `kind`.
pub(crate) fn expected_keys(src: &Source, parent: &ElemPath) -> Option<Vec<String>> {
    let segs = &parent.0;
    let (section, named) = match segs.as_slice() {
        [Seg::Key(s), Seg::Index(_)] => (s.as_str(), true),
        [.., Seg::Key(t), Seg::Index(_)] if t == "terms" => ("drives", false),
        _ => return None,
    };
    let kind = src.str_at(&parent.clone().key("kind"))?;
    let keys = match section {
        "drives" => DRIVE_KEYS.iter().find(|(k, _)| *k == kind)?.1,
        "forces" => ForceKind::keys(kind)?,
        _ => return None,
    };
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
