//! An element path as a sweep writes it, and where it lands in a model file's document.
//!
//! A path is keys joined by `.`, each bare (letters, digits, `_`, `-`) or quoted (`"my
//! body"`), each followed by any number of indices `[N]`: `ballast.contact.particle.frequency`,
//! `stages[2].frequency`. An element of an array of named tables may also be named by its
//! name instead of its index: `stages.vertical.frequency` is the `frequency` of the
//! `[[stages]]` entry called `vertical` (bodies, joints, drives and forces alike).

use crate::source::{ElemPath, NAMED, Node, Source};
use std::ops::Range;

/// One segment of a path as written.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum KeySeg {
    /// A key of a table, or the name of an element of an array.
    Key(String),
    /// An index into an array.
    Index(usize),
}

/// Reads a path; the message says what is wrong with it.
pub(crate) fn parse_key(key: &str) -> Result<Vec<KeySeg>, String> {
    let mut segs = Vec::new();
    let mut rest = key;
    loop {
        // a key, bare or quoted
        let (name, after) = if let Some(q) = rest.strip_prefix('"') {
            let end = q
                .find('"')
                .ok_or_else(|| format!("the quoted key in `{key}` is not closed"))?;
            (q[..end].to_string(), &q[end + 1..])
        } else {
            let end = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '-'))
                .unwrap_or(rest.len());
            if end == 0 {
                return Err(match rest.chars().next() {
                    None => format!("`{key}` ends without a key"),
                    Some(c) => format!(
                        "`{key}` has `{c}` where a key should be: keys are letters, digits, `_` and `-`, or quoted"
                    ),
                });
            }
            (rest[..end].to_string(), &rest[end..])
        };
        segs.push(KeySeg::Key(name));
        rest = after;
        // its indices
        while let Some(ix) = rest.strip_prefix('[') {
            let end = ix
                .find(']')
                .ok_or_else(|| format!("an index in `{key}` is not closed with `]`"))?;
            let n = ix[..end].trim().parse::<usize>().map_err(|_| {
                format!(
                    "`[{}]` in `{key}` is not an index (a whole number from 0)",
                    &ix[..end]
                )
            })?;
            segs.push(KeySeg::Index(n));
            rest = &ix[end + 1..];
        }
        match rest.strip_prefix('.') {
            Some(r) => rest = r,
            None if rest.is_empty() => return Ok(segs),
            None => {
                return Err(format!(
                    "`{key}` goes on with `{rest}` where a `.` or an index should be"
                ));
            }
        }
    }
}

/// How a key that is not written is added to the table that should hold it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum InsertForm {
    /// On a line of its own after the header `[table]` or `[[array]]`.
    AfterHeader,
    /// Inside the braces of an inline table (which is empty or not).
    Inline { empty: bool },
    /// On a line of its own at the top of the file.
    Top,
}

/// Where a path lands in a document.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Target {
    /// The value written at `span` is replaced.
    Replace {
        /// The value's bytes in the text.
        span: Range<usize>,
    },
    /// The keys `keys` (as a dotted key) are added at byte `at` in the form `form`.
    Insert {
        /// Where the text goes.
        at: usize,
        /// How it is written.
        form: InsertForm,
        /// The keys from the table that exists on, the last one being the value's.
        keys: Vec<String>,
    },
}

/// Where `segs` land in `src`, and the element path of the value (for messages and to tell
/// two overrides of one element apart); the message says why a path lands nowhere.
pub(crate) fn resolve(src: &Source, segs: &[KeySeg]) -> Result<(Target, ElemPath), String> {
    let mut node = &src.root;
    let mut path = ElemPath::root();
    for (i, seg) in segs.iter().enumerate() {
        let shown = || src.display_path(&path);
        match (seg, node) {
            (KeySeg::Key(k), Node::Table { .. }) => match node.get(k) {
                Some((_, child)) => {
                    node = child;
                    path = path.key(k);
                }
                None => {
                    let keys = segs[i..]
                        .iter()
                        .map(|s| match s {
                            KeySeg::Key(k) => Ok(k.clone()),
                            KeySeg::Index(n) => Err(format!(
                                "`{}` is not written in the model file, so it has no element [{n}]",
                                src.display_path(&path.clone().key(k))
                            )),
                        })
                        .collect::<Result<Vec<_>, _>>()?;
                    let (at, form) = insertion(src, node, &path)?;
                    for k in &keys {
                        path = path.key(k);
                    }
                    return Ok((Target::Insert { at, form, keys }, path));
                }
            },
            (KeySeg::Key(k), Node::Array { items, .. }) => {
                let field = name_field(&path);
                let found = items.iter().position(|item| {
                    item.get(field)
                        .and_then(|(_, n)| n.as_str())
                        .is_some_and(|name| name == k)
                });
                match found {
                    Some(ix) => {
                        node = &items[ix];
                        path = path.index(ix);
                    }
                    None => {
                        let names: Vec<String> = items
                            .iter()
                            .filter_map(|it| it.get(field).and_then(|(_, n)| n.as_str()))
                            .map(|n| format!("\"{n}\""))
                            .collect();
                        return Err(format!(
                            "no element of `{}` has the {field} \"{k}\" ({})",
                            shown(),
                            match names.is_empty() {
                                true => "none has a name".to_string(),
                                false => format!("they are {}", names.join(", ")),
                            }
                        ));
                    }
                }
            }
            (KeySeg::Index(n), Node::Array { items, .. }) => match items.get(*n) {
                Some(item) => {
                    node = item;
                    path = path.index(*n);
                }
                None => {
                    return Err(format!(
                        "`{}` has {} element{}, so none at [{n}]",
                        shown(),
                        items.len(),
                        if items.len() == 1 { "" } else { "s" }
                    ));
                }
            },
            (KeySeg::Index(n), _) => {
                return Err(format!(
                    "`{}` is not an array, so it has no element [{n}]",
                    shown()
                ));
            }
            (KeySeg::Key(k), Node::Leaf { .. }) => {
                return Err(format!(
                    "`{}` is a value, not a table, so it has no key `{k}`",
                    shown()
                ));
            }
        }
    }
    let span = node.span();
    if matches!(node, Node::Table { .. }) && !src.text[span.clone()].starts_with('{') {
        return Err(format!(
            "`{}` is a table written with its own header: set its keys one by one (`{}.KEY`)",
            src.display_path(&path),
            src.display_path(&path)
        ));
    }
    Ok((Target::Replace { span }, path))
}

// the key that names the elements of the array at `path`: `file` for `[[urdf]]`, else `name`
fn name_field(path: &ElemPath) -> &'static str {
    let section = match path.0.as_slice() {
        [crate::source::Seg::Key(s)] => s.as_str(),
        _ => "",
    };
    NAMED
        .iter()
        .find(|(s, _)| *s == section)
        .map_or("name", |(_, f)| f)
}

// where a key is added to the table `node` at `path`: after its header, inside its braces, or
// at the top of the file for the file itself
fn insertion(src: &Source, node: &Node, path: &ElemPath) -> Result<(usize, InsertForm), String> {
    if path.0.is_empty() {
        return Ok((0, InsertForm::Top));
    }
    let span = node.span();
    let written = &src.text[span.clone()];
    if written.starts_with('[') {
        Ok((span.end, InsertForm::AfterHeader))
    } else if written.starts_with('{') {
        let empty = matches!(node, Node::Table { entries, .. } if entries.is_empty());
        Ok((span.start + 1, InsertForm::Inline { empty }))
    } else {
        Err(format!(
            "`{}` is made by dotted keys or the headers of its sub-tables only, and has no place for another key: write the key in the model file",
            src.display_path(path)
        ))
    }
}

/// The paths of every value written under the key `name` anywhere in `src` (the file's
/// `seed` keys, say), in the order written, in the form [`parse_key`] reads.
pub(crate) fn written_keys_named(src: &Source, name: &str) -> Vec<String> {
    fn walk(node: &Node, name: &str, path: String, out: &mut Vec<(usize, String)>) {
        match node {
            Node::Table { entries, .. } => {
                for (k, ks, child) in entries {
                    let shown = match k
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                    {
                        true => k.clone(),
                        false => format!("{k:?}"),
                    };
                    let p = match path.is_empty() {
                        true => shown,
                        false => format!("{path}.{shown}"),
                    };
                    if k == name && matches!(child, Node::Leaf { .. }) {
                        out.push((ks.start, p.clone()));
                    }
                    walk(child, name, p, out);
                }
            }
            Node::Array { items, .. } => {
                for (i, item) in items.iter().enumerate() {
                    walk(item, name, format!("{path}[{i}]"), out);
                }
            }
            Node::Leaf { .. } => {}
        }
    }
    let mut out = Vec::new();
    walk(&src.root, name, String::new(), &mut out);
    out.sort_by_key(|(at, _)| *at);
    out.into_iter().map(|(_, p)| p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn keys(s: &str) -> Vec<KeySeg> {
        parse_key(s).unwrap()
    }

    #[test]
    fn paths_are_keys_with_indices_and_quoted_keys() {
        use KeySeg::*;
        assert_eq!(
            keys("stages[2].frequency"),
            [Key("stages".into()), Index(2), Key("frequency".into())]
        );
        assert_eq!(
            keys("bodies.\"my body\".mass"),
            [
                Key("bodies".into()),
                Key("my body".into()),
                Key("mass".into())
            ]
        );
        for bad in ["", "a.", "a..b", "a[x]", "a[1", "a b", "\"open"] {
            assert!(parse_key(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn named_elements_written_values_and_missing_keys_land_where_they_belong() {
        let text = "version = 1\n[ballast]\nseed = 1\n[[stages]]\nname = \"fill\"\nrest = { hold_time = 0.1 }\n";
        let src = Source::parse(text, Path::new("m.toml")).unwrap();
        let at = |k: &str| resolve(&src, &keys(k));
        let (t, p) = at("stages.fill.rest.hold_time").unwrap();
        assert_eq!(src.display_path(&p), "stages[0] (\"fill\").rest.hold_time");
        assert!(matches!(t, Target::Replace { span } if &text[span.clone()] == "0.1"));
        let (t, _) = at("ballast.rest.max_speed").unwrap();
        assert_eq!(
            t,
            Target::Insert {
                at: text.find("[ballast]").unwrap() + 9,
                form: InsertForm::AfterHeader,
                keys: vec!["rest".into(), "max_speed".into()]
            }
        );
        let (t, _) = at("stages[0].rest.max_speed").unwrap();
        assert!(matches!(
            t,
            Target::Insert {
                form: InsertForm::Inline { empty: false },
                ..
            }
        ));
        assert!(
            at("stages.shake.duration")
                .unwrap_err()
                .contains("\"fill\"")
        );
        assert!(at("ballast.seed.x").unwrap_err().contains("is a value"));
        assert!(at("ballast").unwrap_err().contains("its own header"));
        assert!(
            at("stages[3].x")
                .unwrap_err()
                .contains("has 1 element, so none at [3]")
        );
    }

    #[test]
    fn the_written_keys_of_a_name_are_found_in_the_order_written() {
        let text = "version = 1\n[ballast]\nseed = 3\n[[stages]]\nname = \"a\"\n[[stages]]\nname = \"b\"\nseed = 4\n";
        let src = Source::parse(text, Path::new("m.toml")).unwrap();
        assert_eq!(
            written_keys_named(&src, "seed"),
            ["ballast.seed", "stages[1].seed"]
        );
    }
}
