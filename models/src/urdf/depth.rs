//! How deep a URDF file's elements nest, found by a scan of its text before the XML parser
//! sees it: the parser recurses once per level, so a file nested a hundred thousand deep would
//! overflow the stack. Real robots nest a handful of levels (robot, link, visual, geometry,
//! box).

/// The deepest element nesting a URDF file may have.
pub const MAX_URDF_DEPTH: usize = 64;

/// The 1-based line of the first element nested deeper than `max`, if any.
///
/// Tags are counted from their `<`: `</` closes, `/>` opens and closes at once, and
/// declarations, comments, CDATA and processing instructions (`<?`, `<!`) do not count. A
/// quoted attribute value may hold `>`.
pub fn too_deep(text: &str, max: usize) -> Option<usize> {
    let b = text.as_bytes();
    let (mut depth, mut i) = (0usize, 0usize);
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        let at = i + k;
        let rest = &text[at..];
        // skip what is no element, to its end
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
            let mut end = None;
            for (j, &c) in b[at + 1..].iter().enumerate() {
                match (quote, c) {
                    (None, b'"' | b'\'') => quote = Some(c),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => {
                        end = Some(at + 1 + j);
                        break;
                    }
                    _ => {}
                }
            }
            let end = end?;
            if b[at + 1] == b'/' {
                depth = depth.saturating_sub(1);
            } else if b[end - 1] != b'/' {
                depth += 1;
                if depth > max {
                    return Some(1 + text[..at].matches('\n').count());
                }
            }
            Some(end + 1)
        };
        i = next?;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_is_shallow_and_a_file_nested_past_the_limit_is_found_at_its_line() {
        let robot = "<?xml version=\"1.0\"?>\n<!-- a > in a comment -->\n<robot name=\"r\">\n  <link name=\"a>b\">\n    <visual><geometry><box size=\"1 1 1\"/></geometry></visual>\n  </link>\n</robot>\n";
        assert_eq!(too_deep(robot, 4), None);
        assert_eq!(too_deep(robot, 3), Some(5));
        let deep = format!(
            "<robot name=\"r\">\n{}{}</robot>",
            "<a>".repeat(100_000),
            "</a>".repeat(100_000)
        );
        assert_eq!(too_deep(&deep, MAX_URDF_DEPTH), Some(2));
    }
}
