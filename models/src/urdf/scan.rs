//! A scan of a URDF file's tags before the XML parser sees it, so that every fault is told
//! with its line: elements nested too deep (the parser recurses once per level, so a file
//! nested a hundred thousand deep would overflow the stack; real robots nest a handful of
//! levels), tags that do not close or close the wrong element, numbers that are not numbers,
//! and the line of a named link or joint.
//!
//! Tags are counted from their `<`: `</` closes, `/>` opens and closes at once, and
//! declarations, comments, CDATA and processing instructions (`<?`, `<!`) do not count. A
//! quoted attribute value may hold `>`.

/// The deepest element nesting a URDF file may have.
pub const MAX_URDF_DEPTH: usize = 64;

/// A tag of the text.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Tag<'a> {
    /// The element's name (`link`), without the `/` of a closing tag.
    pub(super) name: &'a str,
    /// The text between the name and the `>` (the attributes, and a final `/`).
    pub(super) attributes: &'a str,
    /// `</name>`.
    pub(super) closing: bool,
    /// `<name ... />`.
    pub(super) empty: bool,
    /// The 1-based line of its `<`.
    pub(super) line: usize,
}

/// The tags of `text` in order; `Err(line)` for a tag whose `>` is missing.
pub(super) fn tags(text: &str) -> impl Iterator<Item = Result<Tag<'_>, usize>> {
    let b = text.as_bytes();
    let (mut i, mut line, mut done) = (0usize, 1usize, false);
    std::iter::from_fn(move || {
        while !done {
            let k = b[i..].iter().position(|&c| c == b'<')?;
            let at = i + k;
            line += b[i..at].iter().filter(|&&c| c == b'\n').count();
            let rest = &text[at..];
            // what is no element is skipped to its end
            let skip_to = |end: &str| rest.find(end).map(|e| at + e + end.len());
            let next = if rest.starts_with("<!--") {
                skip_to("-->")
            } else if rest.starts_with("<![CDATA[") {
                skip_to("]]>")
            } else if rest.starts_with("<?") || rest.starts_with("<!") {
                skip_to(">")
            } else {
                // a tag: to its `>` outside quotes
                let mut quote = None;
                let end = b[at + 1..].iter().enumerate().find_map(|(j, &c)| {
                    match (quote, c) {
                        (None, b'"' | b'\'') => quote = Some(c),
                        (Some(q), c) if c == q => quote = None,
                        (None, b'>') => return Some(at + 1 + j),
                        _ => {}
                    }
                    None
                });
                let Some(end) = end else {
                    done = true;
                    return Some(Err(line));
                };
                let inner = &text[at + 1..end];
                let closing = inner.starts_with('/');
                let inner = inner.trim_start_matches('/');
                let empty = inner.ends_with('/');
                let split = inner
                    .find(|c: char| c.is_whitespace() || c == '/')
                    .unwrap_or(inner.len());
                let tag = Tag {
                    name: &inner[..split],
                    attributes: &inner[split..],
                    closing,
                    empty,
                    line,
                };
                line += b[at..=end].iter().filter(|&&c| c == b'\n').count();
                i = end + 1;
                return Some(Ok(tag));
            };
            match next {
                Some(n) => {
                    line += b[at..n].iter().filter(|&&c| c == b'\n').count();
                    i = n;
                }
                None => done = true,
            }
        }
        None
    })
}

/// The value of attribute `key` in a tag's attribute text.
pub(super) fn attribute<'a>(attributes: &'a str, key: &str) -> Option<&'a str> {
    let mut rest = attributes;
    while let Some(eq) = rest.find('=') {
        let name = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let quote = after.chars().next()?;
        if quote != '"' && quote != '\'' {
            return None;
        }
        let close = after[1..].find(quote)?;
        if name == key {
            return Some(&after[1..1 + close]);
        }
        rest = &after[close + 2..];
    }
    None
}

/// The 1-based line of the first element nested deeper than `max`, if any.
pub fn too_deep(text: &str, max: usize) -> Option<usize> {
    let mut depth = 0usize;
    for tag in tags(text) {
        let Ok(tag) = tag else { return None };
        if tag.closing {
            depth = depth.saturating_sub(1);
        } else if !tag.empty {
            depth += 1;
            if depth > max {
                return Some(tag.line);
            }
        }
    }
    None
}

/// The first fault of the tags' structure, with its line: a tag without its `>`, a closing
/// tag of another element than the open one, an element that is never closed, or no element.
pub(super) fn structure_fault(text: &str) -> Option<(usize, String)> {
    let mut open: Vec<(&str, usize)> = Vec::new();
    let mut any = false;
    for tag in tags(text) {
        let tag = match tag {
            Ok(t) => t,
            Err(line) => return Some((line, "a tag without its closing `>`".into())),
        };
        any = true;
        if tag.closing {
            match open.pop() {
                Some((name, _)) if name == tag.name => {}
                Some((name, line)) => {
                    return Some((
                        tag.line,
                        format!("</{}> closes <{name}> of line {line}", tag.name),
                    ));
                }
                None => {
                    return Some((tag.line, format!("</{}> closes no element", tag.name)));
                }
            }
        } else if !tag.empty {
            open.push((tag.name, tag.line));
        }
    }
    if let Some((name, line)) = open.pop() {
        return Some((
            line,
            format!("<{name}> is not closed (no </{name}> before the end of the file)"),
        ));
    }
    (!any).then(|| (1, "no <robot> element: not a URDF file".into()))
}

// the numeric attributes of URDF elements and how many numbers each holds (0: one or more)
const NUMBERS: [(&str, usize); 22] = [
    ("xyz", 3),
    ("rpy", 3),
    ("size", 3),
    ("scale", 3),
    ("rgba", 4),
    ("value", 1),
    ("ixx", 1),
    ("ixy", 1),
    ("ixz", 1),
    ("iyy", 1),
    ("iyz", 1),
    ("izz", 1),
    ("radius", 1),
    ("length", 1),
    ("lower", 1),
    ("upper", 1),
    ("effort", 1),
    ("velocity", 1),
    ("damping", 1),
    ("friction", 1),
    ("multiplier", 1),
    ("offset", 1),
];

/// The first numeric attribute that does not hold its numbers, with its line and what is
/// wrong (`<mass value="heavy">`), if any.
pub(super) fn bad_number(text: &str) -> Option<(usize, String)> {
    for tag in tags(text).map_while(Result::ok) {
        if tag.closing {
            continue;
        }
        for (key, count) in NUMBERS {
            let Some(v) = attribute(tag.attributes, key) else {
                continue;
            };
            let words: Vec<&str> = v.split_whitespace().collect();
            let numbers = words.iter().all(|w| w.parse::<f64>().is_ok());
            if !numbers || words.is_empty() || (count > 1 && words.len() != count) {
                let want = match count {
                    1 => "a number".to_string(),
                    n => format!("{n} numbers"),
                };
                return Some((
                    tag.line,
                    format!("<{} {key}=\"{v}\">: `{key}` must be {want}", tag.name),
                ));
            }
        }
    }
    None
}

/// The 1-based line of the start tag of the `nth` (from 0) element `<kind name="name">`.
pub(super) fn element_line(text: &str, kind: &str, name: &str, nth: usize) -> Option<usize> {
    tags(text)
        .map_while(Result::ok)
        .filter(|t| !t.closing && t.name == kind && attribute(t.attributes, "name") == Some(name))
        .nth(nth)
        .map(|t| t.line)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROBOT: &str = "<?xml version=\"1.0\"?>\n<!-- a > in a comment -->\n<robot name=\"r\">\n  <link name=\"a>b\">\n    <visual><geometry><box size=\"1 1 1\"/></geometry></visual>\n  </link>\n  <link name=\"c\">\n    <inertial><mass value=\"heavy\"/></inertial>\n  </link>\n</robot>\n";

    #[test]
    fn a_robot_is_shallow_and_a_file_nested_past_the_limit_is_found_at_its_line() {
        assert_eq!(too_deep(ROBOT, 4), None);
        assert_eq!(too_deep(ROBOT, 3), Some(5));
        let deep = format!(
            "<robot name=\"r\">\n{}{}</robot>",
            "<a>".repeat(100_000),
            "</a>".repeat(100_000)
        );
        assert_eq!(too_deep(&deep, MAX_URDF_DEPTH), Some(2));
    }

    #[test]
    fn elements_are_found_by_kind_and_name_at_their_line() {
        assert_eq!(element_line(ROBOT, "link", "a>b", 0), Some(4));
        assert_eq!(element_line(ROBOT, "link", "c", 0), Some(7));
        assert_eq!(element_line(ROBOT, "link", "c", 1), None);
        assert_eq!(element_line(ROBOT, "robot", "r", 0), Some(3));
    }

    #[test]
    fn faults_of_the_tags_and_numbers_are_told_with_their_line() {
        assert_eq!(structure_fault(ROBOT), None);
        let (line, m) = structure_fault(&ROBOT.replace("</link>\n  <link", "\n  <link")).unwrap();
        assert_eq!((line, m.as_str()), (10, "</robot> closes <link> of line 4"));
        let (line, m) = structure_fault(&ROBOT.replace("</robot>", "")).unwrap();
        assert_eq!(line, 3, "{m}");
        assert!(m.contains("<robot> is not closed"), "{m}");
        assert_eq!(structure_fault("").unwrap().0, 1);
        let (line, m) = bad_number(ROBOT).unwrap();
        assert_eq!(line, 8);
        assert_eq!(m, "<mass value=\"heavy\">: `value` must be a number");
        let (_, m) = bad_number("<box size=\"1 2\"/>").unwrap();
        assert!(m.contains("`size` must be 3 numbers"), "{m}");
    }
}
