//! The source text of a model file with the spans of its keys and values, so that any error,
//! syntactic or semantic, can name its line, column and element path.

use crate::error::{Location, ModelError};
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;
use toml::de::{DeTable, DeValue};

/// A scalar value as written, kept for names and the version.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Scalar {
    Str(String),
    Int(i64),
    Other,
}

/// One node of the span tree: a table, an array or a scalar, with its span (bytes).
#[derive(Clone, Debug)]
pub(crate) enum Node {
    Table {
        span: Range<usize>,
        entries: Vec<(String, Range<usize>, Node)>,
    },
    Array {
        span: Range<usize>,
        items: Vec<Node>,
    },
    Leaf {
        span: Range<usize>,
        value: Scalar,
    },
}

impl Node {
    pub(crate) fn span(&self) -> Range<usize> {
        match self {
            Node::Table { span, .. } | Node::Array { span, .. } | Node::Leaf { span, .. } => {
                span.clone()
            }
        }
    }

    /// The entry `key` of a table, with the key's span.
    pub(crate) fn get(&self, key: &str) -> Option<(&Range<usize>, &Node)> {
        match self {
            Node::Table { entries, .. } => entries
                .iter()
                .find(|(k, _, _)| k == key)
                .map(|(_, ks, n)| (ks, n)),
            _ => None,
        }
    }

    pub(crate) fn item(&self, index: usize) -> Option<&Node> {
        match self {
            Node::Array { items, .. } => items.get(index),
            _ => None,
        }
    }

    pub(crate) fn as_str(&self) -> Option<&str> {
        match self {
            Node::Leaf {
                value: Scalar::Str(s),
                ..
            } => Some(s),
            _ => None,
        }
    }

    fn from_de(value: &DeValue<'_>, span: Range<usize>) -> Node {
        match value {
            DeValue::Table(t) => Node::from_table(t, span),
            DeValue::Array(a) => Node::Array {
                span,
                items: a
                    .iter()
                    .map(|v| Node::from_de(v.get_ref(), v.span()))
                    .collect(),
            },
            DeValue::String(s) => Node::Leaf {
                span,
                value: Scalar::Str(s.to_string()),
            },
            DeValue::Integer(i) => Node::Leaf {
                span,
                value: i64::from_str_radix(i.as_str(), i.radix())
                    .map_or(Scalar::Other, Scalar::Int),
            },
            _ => Node::Leaf {
                span,
                value: Scalar::Other,
            },
        }
    }

    fn from_table(t: &DeTable<'_>, span: Range<usize>) -> Node {
        let mut entries: Vec<(String, Range<usize>, Node)> = t
            .iter()
            .map(|(k, v)| {
                (
                    k.get_ref().to_string(),
                    k.span(),
                    Node::from_de(v.get_ref(), v.span()),
                )
            })
            .collect();
        // keep the entries in the order they were written
        entries.sort_by_key(|(_, ks, _)| ks.start);
        Node::Table { span, entries }
    }
}

/// One segment of an element path.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Seg {
    /// A key of a table.
    Key(String),
    /// An index into an array.
    Index(usize),
    /// A free-form label that is not in the file (e.g. `link "upper"` of a URDF).
    Label(String),
}

/// An element path such as `bodies[2].outline`, built segment by segment.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ElemPath(pub(crate) Vec<Seg>);

impl ElemPath {
    /// The document itself.
    pub fn root() -> Self {
        Self(Vec::new())
    }
    /// The path to a key of this element.
    pub fn key(mut self, k: &str) -> Self {
        self.0.push(Seg::Key(k.to_string()));
        self
    }
    /// The path to an item of this array.
    pub fn index(mut self, i: usize) -> Self {
        self.0.push(Seg::Index(i));
        self
    }
    pub(crate) fn label(mut self, l: impl Into<String>) -> Self {
        self.0.push(Seg::Label(l.into()));
        self
    }
    /// The path extended by a path written relative to it, like `box.width` or
    /// `fractions[2].ratio` (an empty path is this one).
    pub(crate) fn relative(mut self, path: &str) -> Self {
        for part in path.split('.').filter(|s| !s.is_empty()) {
            let mut pieces = part.split('[');
            if let Some(key) = pieces.next()
                && !key.is_empty()
            {
                self = self.key(key);
            }
            for ix in pieces {
                if let Ok(i) = ix.trim_end_matches(']').parse::<usize>() {
                    self = self.index(i);
                }
            }
        }
        self
    }
    /// The path extended by serde's path to an error (keys and indices; enum variants are
    /// not in the file, and the path stops at a segment serde does not know).
    pub(crate) fn serde(mut self, path: &serde_path_to_error::Path) -> Self {
        for seg in path.iter() {
            match seg {
                serde_path_to_error::Segment::Map { key } => self = self.key(key),
                serde_path_to_error::Segment::Seq { index } => self = self.index(*index),
                serde_path_to_error::Segment::Enum { .. } => {}
                serde_path_to_error::Segment::Unknown => break,
            }
        }
        self
    }
}

/// Sections whose elements are shown with their name: `bodies[2] ("sleeper")`.
pub(crate) const NAMED: [(&str, &str); 6] = [
    ("bodies", "name"),
    ("joints", "name"),
    ("drives", "name"),
    ("forces", "name"),
    ("urdf", "file"),
    ("stages", "name"),
];

/// A TOML document's text (a model file, or a file a section names), its span tree and its
/// name for messages: what locates an error at its file, line, column and element.
#[derive(Clone, Debug)]
pub struct Source {
    pub(crate) file: Arc<Path>,
    pub(crate) text: String,
    line_starts: Vec<usize>,
    pub(crate) root: Node,
}

impl Source {
    /// Parses `text`; a syntax error is returned located.
    pub fn parse(text: &str, file: &Path) -> Result<Source, ModelError> {
        let mut src = Source {
            file: Arc::from(file),
            text: text.to_string(),
            line_starts: std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
            root: Node::Table {
                span: 0..0,
                entries: Vec::new(),
            },
        };
        match DeTable::parse(text) {
            Ok(t) => {
                src.root = Node::from_table(t.get_ref(), t.span());
                Ok(src)
            }
            Err(e) => {
                // what could be read names the element the error is in
                let (partial, _) = DeTable::parse_recoverable(text);
                src.root = Node::from_table(partial.get_ref(), partial.span());
                let span = e.span().unwrap_or(0..0);
                let (path, opened) = crate::syntax::syntax_path(&src, span.start);
                let mut message = first_line(e.message());
                if let Some(line) = opened {
                    message.push_str(&format!(" (in the value that starts at line {line})"));
                }
                Err(ModelError::Syntax {
                    at: src.location_of_span(span, src.display_path(&path)),
                    message,
                })
            }
        }
    }

    /// 1-based line and column of a byte offset.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.line_starts[line];
        let column = self
            .text
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count());
        (line + 1, column + 1)
    }

    fn location_of_span(&self, span: Range<usize>, path: String) -> Location {
        let (line, column) = self.line_col(span.start);
        Location {
            file: self.file.clone(),
            line,
            column,
            path,
        }
    }

    /// The node at the end of `path`, or the deepest one that exists on the way.
    fn deepest(&self, path: &ElemPath) -> &Node {
        let mut node = &self.root;
        for seg in &path.0 {
            let next = match seg {
                Seg::Key(k) => node.get(k).map(|(_, n)| n),
                Seg::Index(i) => node.item(*i),
                Seg::Label(_) => None,
            };
            match next {
                Some(n) => node = n,
                None => break,
            }
        }
        node
    }

    /// The span of a key's name (rather than its value), when the key is written.
    pub(crate) fn key_span(&self, path: &ElemPath) -> Option<Range<usize>> {
        let (last, parent) = path.0.split_last()?;
        let Seg::Key(k) = last else { return None };
        let parent = ElemPath(parent.to_vec());
        let node = self.node(&parent)?;
        node.get(k).map(|(ks, _)| ks.clone())
    }

    /// The node at exactly `path`.
    pub(crate) fn node(&self, path: &ElemPath) -> Option<&Node> {
        let mut node = &self.root;
        for seg in &path.0 {
            node = match seg {
                Seg::Key(k) => node.get(k).map(|(_, n)| n)?,
                Seg::Index(i) => node.item(*i)?,
                Seg::Label(_) => return None,
            };
        }
        Some(node)
    }

    /// The line of the element at `path` (or of its deepest written ancestor).
    pub(crate) fn line_of(&self, path: &ElemPath) -> usize {
        self.line_col(self.deepest(path).span().start).0
    }

    /// The location of the element at `path`: its value's position when it is written, else
    /// that of the deepest written ancestor (the table that lacks it).
    /// The location of an element.
    pub fn locate(&self, path: &ElemPath) -> Location {
        self.location_of_span(self.deepest(path).span(), self.display_path(path))
    }

    /// The location of a span together with a path to display.
    pub(crate) fn locate_span(&self, span: Range<usize>, path: &ElemPath) -> Location {
        self.location_of_span(span, self.display_path(path))
    }

    /// Renders a path with the names of named elements: `joints[0] ("arm").chain[1]`.
    pub(crate) fn display_path(&self, path: &ElemPath) -> String {
        let mut out = String::new();
        let mut prefix = ElemPath::root();
        for (i, seg) in path.0.iter().enumerate() {
            match seg {
                Seg::Key(k) => {
                    if !out.is_empty() {
                        out.push('.');
                    }
                    out.push_str(k);
                }
                Seg::Index(ix) => {
                    out.push_str(&format!("[{ix}]"));
                    // a named element of a top-level section
                    if i == 1
                        && let Some(Seg::Key(section)) = path.0.first()
                        && let Some((_, field)) = NAMED.iter().find(|(s, _)| s == section)
                        && let Some(name) = self
                            .node(&prefix.clone().index(*ix).key(field))
                            .and_then(Node::as_str)
                    {
                        out.push_str(&format!(" (\"{name}\")"));
                    }
                }
                Seg::Label(l) => {
                    if !out.is_empty() {
                        out.push(' ');
                    }
                    out.push_str(l);
                }
            }
            prefix.0.push(seg.clone());
        }
        out
    }

    /// The string at `path`, when it is one.
    pub(crate) fn str_at(&self, path: &ElemPath) -> Option<&str> {
        self.node(path).and_then(Node::as_str)
    }

    /// The text of the file.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Checks `version = 1` before anything else is read.
    pub fn check_version(&self) -> Result<(), ModelError> {
        let path = ElemPath::root().key("version");
        match self.node(&path) {
            None => Err(ModelError::Version {
                at: self.location_of_span(0..0, "version".into()),
                found: None,
            }),
            Some(Node::Leaf {
                value: Scalar::Int(1),
                ..
            }) => Ok(()),
            Some(Node::Leaf {
                value: Scalar::Int(v),
                ..
            }) => Err(ModelError::Version {
                at: self.locate(&path),
                found: Some(*v),
            }),
            Some(_) => Err(ModelError::Schema {
                at: self.locate(&path),
                message: "`version` must be the integer 1".into(),
            }),
        }
    }

    /// Converts a serde error (with its path) into a located [`ModelError`].
    pub fn serde_error(
        &self,
        path: &serde_path_to_error::Path,
        err: &toml::de::Error,
        prefix: &ElemPath,
    ) -> ModelError {
        self.serde_error_at(prefix.clone().serde(path), err)
    }

    /// Converts a serde error at the element path `p` into a located [`ModelError`].
    pub(crate) fn serde_error_at(&self, mut p: ElemPath, err: &toml::de::Error) -> ModelError {
        let message = first_line(err.message());
        // an unknown key: serde's path already ends with it
        if let Some(rest) = message.strip_prefix("unknown field `") {
            let key = rest.split('`').next().unwrap_or_default().to_string();
            if !matches!(p.0.last(), Some(Seg::Key(k)) if *k == key) {
                p = p.key(&key);
            }
            let span = self
                .key_span(&p)
                .or_else(|| err.span())
                .unwrap_or_else(|| self.deepest(&p).span());
            let parent = ElemPath(p.0[..p.0.len().saturating_sub(1)].to_vec());
            let expected = crate::schema::expected_keys(self, &parent)
                .unwrap_or_else(|| parse_expected(&message));
            return ModelError::UnknownKey {
                at: self.locate_span(span, &p),
                key,
                expected,
            };
        }
        let span = err.span().unwrap_or_else(|| self.deepest(&p).span());
        if let Some(rest) = message.strip_prefix("missing field `") {
            let key = rest.split('`').next().unwrap_or_default().to_string();
            let hint = crate::schema::key_hint(&key).to_string();
            // at the top level the missing key itself is the element
            if p.0.is_empty() {
                p = p.key(&key);
            }
            return ModelError::MissingKey {
                at: self.locate_span(span, &p),
                key,
                hint,
            };
        }
        // our own messages about one key start with it: "`amplitude` does not belong ..."
        if let Some(rest) = message.strip_prefix('`')
            && let Some((key, _)) = rest.split_once('`')
        {
            let kp = p.clone().key(key);
            if let Some(ks) = self.key_span(&kp) {
                return ModelError::Schema {
                    at: self.locate_span(ks, &kp),
                    message,
                };
            }
        }
        // the element itself when serde's span is that of a table or array around it
        let span = match self.node(&p).map(Node::span) {
            Some(n) if span.start <= n.start && n.end <= span.end => n,
            _ => span,
        };
        ModelError::Schema {
            at: self.locate_span(span, &p),
            message: plain_types(&message),
        }
    }
}

fn first_line(s: &str) -> String {
    s.trim()
        .lines()
        .next()
        .unwrap_or_default()
        .trim()
        .to_string()
}

// "expected one of `a`, `b`" or "expected `a` or `b`" or "expected `a`"
fn parse_expected(message: &str) -> Vec<String> {
    let Some((_, tail)) = message.split_once("expected") else {
        return Vec::new();
    };
    tail.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.to_string())
        .collect()
}

// serde speaks Rust; users write TOML
fn plain_types(message: &str) -> String {
    let mut m = message.to_string();
    for (rust, toml) in [
        ("expected f64", "expected a number"),
        ("expected u32", "expected a non-negative integer"),
        ("expected u64", "expected a non-negative integer"),
        ("expected usize", "expected a non-negative integer"),
        ("expected i64", "expected an integer"),
        ("expected a sequence", "expected an array"),
        ("expected a map", "expected a table"),
        ("invalid type: sequence", "invalid type: array"),
        ("invalid type: map", "invalid type: table"),
        ("expected an array of length 2", "expected a pair [u, w]"),
    ] {
        m = m.replace(rust, toml);
    }
    if let Some(i) = m.find("expected struct ") {
        m.replace_range(i.., "expected a table");
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based_and_count_characters() {
        let s = Source::parse("a = 1\nb = \"é\"\nc = 2\n", Path::new("x.toml")).unwrap();
        assert_eq!(s.line_col(0), (1, 1));
        assert_eq!(s.line_col(6), (2, 1));
        // "b = \"é\"" is 9 bytes: the newline after it is at byte 15
        let c = s.text.find("c =").unwrap();
        assert_eq!(s.line_col(c), (3, 1));
        let q = s.text.rfind('"').unwrap();
        assert_eq!(s.line_col(q), (2, 7));
    }

    #[test]
    fn named_elements_show_their_name_in_paths() {
        let s = Source::parse(
            "[[bodies]]\nname = \"a\"\n[[bodies]]\nname = \"sleeper\"\nmass = -1\n",
            Path::new("x.toml"),
        )
        .unwrap();
        let p = ElemPath::root().key("bodies").index(1).key("mass");
        assert_eq!(s.display_path(&p), "bodies[1] (\"sleeper\").mass");
        let at = s.locate(&p);
        assert_eq!((at.line, at.column), (5, 8));
    }
}
