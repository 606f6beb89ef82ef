//! Where a TOML syntax error is, read from the text itself (the parser says only where it
//! stopped): the table header in force and the key whose value is being read, a value that an
//! earlier line opened and that is still open there, and the line where that value starts.

use crate::source::{ElemPath, Source};
use std::collections::HashMap;

// the element a syntax error at a byte offset is in, read from the text itself: the
// table header in force and the key whose value is being read (one that starts on an
// earlier line and is still open there, or the key on the offending line); with the line
// where that open value starts
pub(crate) fn syntax_path(src: &Source, offset: usize) -> (ElemPath, Option<usize>) {
    let (line, _) = src.line_col(offset);
    let lines: Vec<&str> = src.text.lines().collect();
    let open = open_lines(&src.text, line);
    let mut path = ElemPath::root();
    let mut counts: HashMap<String, usize> = HashMap::new();
    // the last key written at the start of a statement, and its line
    let mut last_key: Option<(String, usize)> = None;
    for (i, l) in lines.iter().enumerate().take(line.saturating_sub(1)) {
        if open.get(i).copied().unwrap_or(false) {
            continue;
        }
        match header(l) {
            Some((h, true)) => {
                let n = counts.entry(h.clone()).or_insert(0);
                *n += 1;
                path = keys_path(ElemPath::root(), &h).index(*n - 1);
                last_key = None;
            }
            Some((h, false)) => {
                path = keys_path(ElemPath::root(), &h);
                last_key = None;
            }
            None => {
                if let Some(k) = key_on(l) {
                    last_key = Some((k, i + 1));
                }
            }
        }
    }
    let here = lines
        .get(line.saturating_sub(1))
        .copied()
        .unwrap_or_default();
    if open.get(line.saturating_sub(1)).copied().unwrap_or(false) {
        // inside a value that an earlier line opened
        return match last_key {
            Some((k, at)) => (keys_path(path, &k), Some(at)),
            None => (path, None),
        };
    }
    match (header(here), key_on(here)) {
        // the offending line is a header: the table it names
        (Some((h, _)), _) => (keys_path(ElemPath::root(), &h), None),
        (None, Some(k)) => (keys_path(path, &k), None),
        (None, None) => (path, None),
    }
}

// a table header line, `[a.b]` or `[[a.b]]` (closed or not): its dotted keys, and whether it
// is an array of tables
fn header(line: &str) -> Option<(String, bool)> {
    let t = line.trim();
    let array = t.starts_with("[[");
    let h = t.strip_prefix('[')?.trim_start_matches('[');
    let h = h.split(']').next().unwrap_or(h).trim();
    Some((h.to_string(), array))
}

// the key at the start of a `key = value` line, when it is a plain (dotted) key; else the
// bare key the line starts with, where the parser stopped reading it
fn key_on(line: &str) -> Option<String> {
    let t = line.trim_start();
    if t.starts_with(['[', '#']) {
        return None;
    }
    let bare = |c: char| c.is_alphanumeric() || "_-.\"'".contains(c);
    if let Some((k, _)) = t.split_once('=')
        && !k.trim().is_empty()
        && k.trim().chars().all(bare)
    {
        return Some(k.trim().to_string());
    }
    let end = t.find(|c: char| !bare(c)).unwrap_or(t.len());
    (end > 0).then(|| t[..end].trim_end_matches('.').to_string())
}

// `path` extended by the dotted keys `a.b."c"`
fn keys_path(mut path: ElemPath, keys: &str) -> ElemPath {
    for k in keys.split('.') {
        path = path.key(k.trim().trim_matches('"').trim_matches('\''));
    }
    path
}

// for each line (from 0) up to `upto` (1-based), whether a value is still open at its start:
// inside brackets or braces, or inside a multi-line string
fn open_lines(text: &str, upto: usize) -> Vec<bool> {
    #[derive(PartialEq)]
    enum In {
        Plain,
        Comment,
        Basic,
        Literal,
        MultiBasic,
        MultiLiteral,
    }
    let mut out = vec![false];
    let (mut state, mut depth) = (In::Plain, 0i64);
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() && out.len() <= upto {
        let (c, rest) = (b[i], &b[i..]);
        match state {
            In::Plain => match c {
                b'#' => state = In::Comment,
                b'"' if rest.starts_with(b"\"\"\"") => (state, i) = (In::MultiBasic, i + 2),
                b'"' => state = In::Basic,
                b'\'' if rest.starts_with(b"'''") => (state, i) = (In::MultiLiteral, i + 2),
                b'\'' => state = In::Literal,
                b'[' | b'{' => depth += 1,
                b']' | b'}' => depth -= 1,
                _ => {}
            },
            In::Comment => {}
            // an escape takes the next character, unless it ends the line
            In::Basic | In::MultiBasic if c == b'\\' && rest.get(1) != Some(&b'\n') => i += 1,
            In::Basic if c == b'"' => state = In::Plain,
            In::Literal if c == b'\'' => state = In::Plain,
            In::MultiBasic if rest.starts_with(b"\"\"\"") => (state, i) = (In::Plain, i + 2),
            In::MultiLiteral if rest.starts_with(b"'''") => (state, i) = (In::Plain, i + 2),
            _ => {}
        }
        if b.get(i) == Some(&b'\n') {
            if matches!(state, In::Comment | In::Basic | In::Literal) {
                state = In::Plain;
            }
            out.push(depth > 0 || matches!(state, In::MultiBasic | In::MultiLiteral));
        }
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::source::Source;
    use std::path::Path;

    // the element, line and message of the syntax error in `text`
    fn located(text: &str) -> (String, usize, String) {
        let e = Source::parse(text, Path::new("x.toml")).unwrap_err();
        let at = e.location().clone();
        (at.path, at.line, e.to_string())
    }

    #[test]
    fn a_value_still_open_from_an_earlier_line_is_named_with_the_line_it_starts_on() {
        let (path, line, m) = located("[model]\ngravity = [0.0, -9.81\n\n[integrator]\n");
        assert_eq!((path.as_str(), line), ("model.gravity", 4), "{m}");
        assert!(m.contains("(in the value that starts at line 2)"), "{m}");
        let (path, _, m) = located("[a]\nx = \"\"\"never closed\n\ny = 1\n");
        assert_eq!(path, "a.x", "{m}");
        assert!(m.contains("(in the value that starts at line 2)"), "{m}");
    }

    #[test]
    fn a_header_line_at_fault_names_its_table_and_a_bare_key_its_key() {
        assert_eq!(located("[a]\nk = 1\n[a]\n").0, "a");
        assert_eq!(located("[a.b]\nseed 1\n").0, "a.b.seed");
        assert_eq!(located("[[f]]\nv = 1\n[[f]]\nv = 1,\n").0, "f[1].v");
    }
}
