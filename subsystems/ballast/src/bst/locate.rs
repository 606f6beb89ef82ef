//! Where an element sits in a `.bst` text: the line and column of a byte offset, the value at
//! an element path, and the path of the element at an offset.

// 1-based line and column (in characters) of a byte offset
pub(super) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

// one step of an element path: a key or an array index
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

// "fractions[1].rates[0]" -> [Key(fractions), Index(1), Key(rates), Index(0)]
fn parse_path(path: &str) -> Option<Vec<Step<'_>>> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        steps.push(Step::Key(key));
        while let Some(stripped) = rest.strip_prefix('[') {
            let close = stripped.find(']')?;
            steps.push(Step::Index(stripped[..close].parse().ok()?));
            rest = &stripped[close + 1..];
        }
    }
    Some(steps)
}

// byte offset of the value at `path`, or of its deepest ancestor present in the text
pub(super) fn locate(text: &str, path: &str) -> Option<usize> {
    let root = toml::de::DeValue::Table(toml::de::DeTable::parse(text).ok()?.into_inner());
    let mut offset = None;
    let mut value = &root;
    for step in parse_path(path)? {
        let next = match step {
            Step::Key(k) => value.get(k),
            Step::Index(i) => value.get(i),
        };
        match next {
            Some(v) => {
                offset = Some(v.span().start);
                value = v.get_ref();
            }
            None => break,
        }
    }
    offset
}

// path of the deepest element whose key or value covers `offset`; every child is searched,
// since the span of a `[[table]]` array element does not cover its body
pub(super) fn element_at(text: &str, offset: usize) -> Option<String> {
    fn walk(value: &toml::de::DeValue<'_>, offset: usize, path: &str) -> Option<String> {
        let children: Vec<(String, bool, &toml::de::DeValue<'_>)> = match value {
            toml::de::DeValue::Table(t) => t
                .iter()
                .map(|(k, v)| {
                    let name = if path.is_empty() {
                        k.get_ref().to_string()
                    } else {
                        format!("{path}.{}", k.get_ref())
                    };
                    let hit = k.span().contains(&offset) || v.span().contains(&offset);
                    (name, hit, v.get_ref())
                })
                .collect(),
            toml::de::DeValue::Array(a) => a
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    (
                        format!("{path}[{i}]"),
                        v.span().contains(&offset),
                        v.get_ref(),
                    )
                })
                .collect(),
            _ => Vec::new(),
        };
        for (name, hit, child) in children {
            if let Some(deeper) = walk(child, offset, &name) {
                return Some(deeper);
            }
            if hit {
                return Some(name);
            }
        }
        None
    }
    let (doc, _) = toml::de::DeTable::parse_recoverable(text);
    walk(&toml::de::DeValue::Table(doc.into_inner()), offset, "")
}
