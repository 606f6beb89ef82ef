//! How a force element is read: `kind` first, then that kind's own table, whose serde errors
//! about unknown and missing keys are told in our words.
//!
//! Serde reads an element whole to find its `kind`, which loses where an error inside it is;
//! [`located_error`] reads the element again from the spanned document, so that the error
//! names the key and its line.

use super::force::needs;
use super::help::one_of;
use super::kinds::Tag;
use super::{ForceDef, ForceKind};
use crate::error::ModelError;
use crate::source::{ElemPath, Seg, Source};
use serde::de::{DeserializeSeed, Error as _};
use serde::{Deserialize, Deserializer};
use toml::de::{DeTable, DeValue, ValueDeserializer};

/// Reads a force element from its `name`, its `kind` and the rest of its table. An error comes
/// with its path inside the element.
pub(super) fn read<'de, D>(
    name: Option<D>,
    kind: Option<D>,
    rest: D,
) -> Result<ForceDef, (ElemPath, toml::de::Error)>
where
    D: Deserializer<'de, Error = toml::de::Error>,
{
    let root = ElemPath::root();
    let kind = match kind {
        Some(k) => Some(
            Tag(ForceKind::KINDS)
                .deserialize(k)
                .map_err(|e| (root.clone().key("kind"), e))?,
        ),
        None => None,
    };
    let name = match name {
        Some(n) => Some(String::deserialize(n).map_err(|e| (root.clone().key("name"), e))?),
        None => None,
    };
    let Some(kind) = kind else {
        let missing = if name.is_none() { "name" } else { "kind" };
        return Err((root, toml::de::Error::missing_field(missing)));
    };
    // the kind's table, with the path of an error inside it
    let mut track = serde_path_to_error::Track::new();
    let table = ForceKind::read(
        kind,
        serde_path_to_error::Deserializer::new(rest, &mut track),
    )
    .map_err(|e| in_our_words(kind, root.clone().serde(&track.path()), e))?;
    let name = name.ok_or_else(|| (root, toml::de::Error::missing_field("name")))?;
    Ok(ForceDef { name, kind: table })
}

// serde's words about the kind's table, in ours: a key of another kind, a missing key
fn in_our_words(kind: &str, path: ElemPath, e: toml::de::Error) -> (ElemPath, toml::de::Error) {
    let message = e.message();
    if let Some(key) = quoted_after(message, "unknown field `") {
        let mut parent = path.clone();
        if matches!(parent.0.last(), Some(Seg::Key(k)) if k == key) {
            parent.0.pop();
        }
        let of_a_kind = ForceKind::KINDS
            .iter()
            .any(|k| ForceKind::keys(k).is_some_and(|keys| keys.contains(&key)));
        if parent.0.is_empty() && of_a_kind {
            let takes = one_of(ForceKind::keys(kind).unwrap_or_default());
            let message = format!("`{key}` does not belong to a `{kind}` force; it takes {takes}");
            return (parent, toml::de::Error::custom(message));
        }
    } else if let Some(key) = quoted_after(message, "missing field `")
        && path.0.is_empty()
    {
        let message = format!("a `{kind}` force needs {}", needs(key));
        return (path, toml::de::Error::custom(message));
    }
    (path, e)
}

// the word in backquotes after `prefix`: "unknown field `x`, ..." gives "x"
fn quoted_after<'m>(message: &'m str, prefix: &str) -> Option<&'m str> {
    message.strip_prefix(prefix)?.split('`').next()
}

/// The error of `forces[index]`, read again from the spanned document so that it names the key
/// at fault and its line; `None` when the element is not a table or reads without error.
pub(crate) fn located_error(src: &Source, index: usize) -> Option<ModelError> {
    let doc = DeTable::parse(&src.text).ok()?;
    let DeValue::Array(items) = doc.get_ref().get("forces")?.get_ref() else {
        return None;
    };
    let item = items.get(index)?.clone();
    let span = item.span();
    let DeValue::Table(mut table) = item.into_inner() else {
        return None;
    };
    let name = table.remove("name").map(ValueDeserializer::from);
    let kind = table.remove("kind").map(ValueDeserializer::from);
    let rest = ValueDeserializer::from(toml::Spanned::new(span, DeValue::Table(table)));
    let (path, e) = read(name, kind, rest).err()?;
    let mut at = ElemPath::root().key("forces").index(index);
    at.0.extend(path.0);
    Some(src.serde_error_at(at, &e))
}

#[cfg(test)]
mod tests {
    use crate::{LoadOptions, ModelFile, load_str};
    use std::path::Path;

    const MODEL: &str = "version = 1\n[model]\nname = \"m\"\n[[bodies]]\nname = \"b\"\nmass = 1.0\n\
                         inertia = 0.1\n[[joints]]\nname = \"j\"\nbody = \"b\"\n\
                         chain = [{ tv = \"w\", dof = \"z\" }]\n";

    fn error(force: &str) -> String {
        let text = format!("{MODEL}[[forces]]\nname = \"k\"\n{force}\n");
        load_str(&text, Path::new("m.toml"), &LoadOptions::default())
            .map(|_| ())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_wrong_value_in_a_kinds_table_is_located_at_its_key() {
        // `stiffness` (line 15) comes before `kind`: the element is read whole, then by kind
        let e = error("dof = \"z\"\nstiffness = \"stiff\"\nkind = \"joint_spring_damper\"");
        assert_eq!(
            e,
            "m.toml:15:13: forces[0] (\"k\").stiffness: invalid type: string \"stiff\", \
             expected a number"
        );
    }

    #[test]
    fn a_key_of_another_kind_names_the_keys_of_this_one() {
        let e = error("kind = \"body_damping\"\nbody = \"b\"\nstiffness = 1.0");
        assert!(
            e.starts_with("m.toml:16:1: forces[0] (\"k\").stiffness: `stiffness` does not belong")
                && e.ends_with("it takes `body`, `linear` and `angular`"),
            "{e}"
        );
        let e = error("kind = \"body_damping\"\nbody = \"b\"\nstifness = 1.0");
        assert!(
            e.ends_with("unknown key `stifness`; expected one of `name`, `kind`, `body`, `linear`, `angular`"),
            "{e}"
        );
    }

    #[test]
    fn the_kind_is_read_before_its_table() {
        let e = error("kind = \"torsion\"\nstifness = 1.0");
        assert!(
            e.contains("forces[0] (\"k\").kind: unknown variant `torsion`"),
            "{e}"
        );
        let e = error("body = \"b\"");
        assert!(
            e.ends_with("missing key `kind` (which kind of element)"),
            "{e}"
        );
        let e = error("kind = \"point_spring_damper\"\nbody_b = \"b\"");
        assert!(
            e.ends_with("a `point_spring_damper` force needs `body_a` (a body name or \"base\")"),
            "{e}"
        );
    }

    #[test]
    fn serde_alone_reads_and_writes_a_force_as_one_table() {
        // without the loader (no located errors), as any serde user would
        let text = format!(
            "{MODEL}[[forces]]\nname = \"k\"\nkind = \"body_damping\"\nbody = \"b\"\nlinear = 2.0\n"
        );
        let file: ModelFile = toml::from_str(&text).unwrap();
        let again: ModelFile = toml::from_str(&file.to_toml_string().unwrap()).unwrap();
        assert_eq!(file, again);
        assert_eq!(file.forces[0].kind.kind(), "body_damping");
        let bad = text.replace("linear = 2.0", "linear = \"fast\"");
        let e = toml::from_str::<ModelFile>(&bad).unwrap_err();
        assert!(e.message().contains("expected f64"), "{}", e.message());
    }
}
