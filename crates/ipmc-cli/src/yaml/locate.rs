//! Finding a dotted field path (`model.fin.length_m`, `obstacles[2].radius_m`) in YAML text
//! by walking its indentation, so checks done after parsing can name the field's line.

/// One step of a dotted field path.
#[derive(Debug, PartialEq)]
pub(super) enum Segment {
    Key(String),
    Index(usize),
}

pub(super) fn split_path(field_path: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    for part in field_path.split('.').filter(|p| !p.is_empty()) {
        let mut rest = part;
        if let Some(open) = rest.find('[') {
            if open > 0 {
                out.push(Segment::Key(rest[..open].to_string()));
            }
            rest = &rest[open..];
            while let Some(inner) = rest.strip_prefix('[') {
                let Some(close) = inner.find(']') else { break };
                if let Ok(i) = inner[..close].parse() {
                    out.push(Segment::Index(i));
                }
                rest = &inner[close + 1..];
            }
        } else {
            out.push(Segment::Key(rest.to_string()));
        }
    }
    out
}

/// A significant (non-blank, non-comment) line of YAML, possibly a virtual one made from
/// the text after a `- ` list marker.
#[derive(Debug, Clone)]
pub(super) struct SrcLine<'a> {
    /// 1-based line number.
    pub(super) number: usize,
    /// 0-based column of `content`.
    pub(super) indent: usize,
    pub(super) content: &'a str,
}

pub(super) fn significant_lines(text: &str) -> Vec<SrcLine<'_>> {
    text.lines()
        .enumerate()
        .filter_map(|(i, raw)| {
            let trimmed = raw.trim_start_matches(' ');
            if trimmed.trim().is_empty() || trimmed.starts_with('#') || trimmed.starts_with("---") {
                return None;
            }
            Some(SrcLine {
                number: i + 1,
                indent: raw.len() - trimmed.len(),
                content: trimmed,
            })
        })
        .collect()
}

/// The key of a `key: value` or `key:` line, without quotes.
pub(super) fn line_key(content: &str) -> Option<&str> {
    let colon = content
        .char_indices()
        .find(|&(i, c)| {
            c == ':'
                && content[i + 1..]
                    .chars()
                    .next()
                    .is_none_or(char::is_whitespace)
        })
        .map(|(i, _)| i)?;
    Some(
        content[..colon]
            .trim()
            .trim_matches(|c| c == '"' || c == '\''),
    )
}

/// Splits a `- item` line into the text of the item as a virtual line.
pub(super) fn strip_dash<'a>(line: &SrcLine<'a>) -> Option<SrcLine<'a>> {
    let rest = line.content.strip_prefix('-')?;
    if !(rest.is_empty() || rest.starts_with(' ')) {
        return None;
    }
    let item = rest.trim_start_matches(' ');
    Some(SrcLine {
        number: line.number,
        indent: line.indent + (line.content.len() - item.len()),
        content: item,
    })
}

/// Finds the 1-based (line, column) of a dotted field path by walking the indentation.
/// Returns the deepest enclosing field found when the full path is not in the text.
pub fn locate_field(text: &str, field_path: &str) -> Option<(usize, usize)> {
    walk(text, field_path).found
}

/// Where a walk down a field path ended.
pub(super) struct Walk<'a> {
    /// Position of the deepest segment found.
    found: Option<(usize, usize)>,
    /// Whether every segment was found.
    complete: bool,
    /// The lines of the value of the last segment found.
    block: Vec<SrcLine<'a>>,
}

/// Positions of every `key:` directly inside the mapping at `parent_path` (empty: the top
/// level), in text order; more than one means the key is duplicated.
pub(super) fn key_occurrences(text: &str, parent_path: &str, key: &str) -> Vec<(usize, usize)> {
    let w = walk(text, parent_path);
    if !w.complete {
        return Vec::new();
    }
    let Some(top) = w.block.iter().map(|l| l.indent).min() else {
        return Vec::new();
    };
    w.block
        .iter()
        .filter(|l| l.indent == top && line_key(l.content) == Some(key))
        .map(|l| (l.number, l.indent + 1))
        .collect()
}

/// The first `key:` anywhere inside the value of `parent_path` (empty: the whole file),
/// as 1-based (line, column).
pub(super) fn key_below(text: &str, parent_path: &str, key: &str) -> Option<(usize, usize)> {
    let w = walk(text, parent_path);
    if !w.complete {
        return None;
    }
    w.block.iter().find_map(|l| {
        let item = strip_dash(l).unwrap_or_else(|| l.clone());
        (line_key(item.content) == Some(key)).then_some((item.number, item.indent + 1))
    })
}

pub(super) fn walk<'a>(text: &'a str, field_path: &str) -> Walk<'a> {
    let mut block: Vec<SrcLine<'a>> = significant_lines(text);
    let mut found: Option<(usize, usize)> = None;
    let segments = split_path(field_path);
    let total = segments.len();
    let mut done = 0;
    for segment in segments {
        let Some(top) = block.iter().map(|l| l.indent).min() else {
            break;
        };
        match segment {
            Segment::Key(key) => {
                let Some(pos) = block
                    .iter()
                    .position(|l| l.indent == top && line_key(l.content) == Some(key.as_str()))
                else {
                    break;
                };
                let key_line = &block[pos];
                found = Some((key_line.number, key_line.indent + 1));
                let key_indent = key_line.indent;
                // A list under a key may sit at the key's own indentation.
                let child: Vec<SrcLine<'a>> = block[pos + 1..]
                    .iter()
                    .take_while(|l| {
                        l.indent > key_indent || (l.indent == key_indent && strip_dash(l).is_some())
                    })
                    .cloned()
                    .collect();
                block = child;
            }
            Segment::Index(index) => {
                let items: Vec<usize> = block
                    .iter()
                    .enumerate()
                    .filter(|(_, l)| l.indent == top && strip_dash(l).is_some())
                    .map(|(i, _)| i)
                    .collect();
                let Some(&start) = items.get(index) else {
                    break;
                };
                let dash = block[start].clone();
                found = Some((dash.number, dash.indent + 1));
                let mut child = Vec::new();
                if let Some(item) = strip_dash(&dash) {
                    if !item.content.is_empty() {
                        child.push(item);
                    }
                }
                child.extend(
                    block[start + 1..]
                        .iter()
                        .take_while(|l| l.indent > dash.indent)
                        .cloned(),
                );
                block = child;
            }
        }
        done += 1;
    }
    Walk {
        found,
        complete: done == total,
        block,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::yaml::tests::GOOD;

    #[test]
    fn locate_walks_keys_and_list_items() {
        assert_eq!(locate_field(GOOD, "model"), Some((2, 1)));
        assert_eq!(locate_field(GOOD, "model.fin.width_m"), Some((5, 5)));
        assert_eq!(locate_field(GOOD, "obstacles[0].radius_m"), Some((8, 5)));
        assert_eq!(locate_field(GOOD, "obstacles[1].x_m"), Some((9, 5)));
        assert_eq!(locate_field(GOOD, "obstacles[1]"), Some((9, 3)));
        // Absent field: the deepest enclosing one that is present.
        assert_eq!(locate_field(GOOD, "model.fin.segments"), Some((3, 3)));
        assert_eq!(locate_field(GOOD, "nothing"), None);
        // A key of the same name at another depth is not confused with the wanted one.
        let nested = "a:\n  width_m: 1\nb:\n  c:\n    width_m: 2\n";
        assert_eq!(locate_field(nested, "b.c.width_m"), Some((5, 5)));
        assert_eq!(locate_field(nested, "b.width_m"), Some((3, 1)));
    }

    #[test]
    fn locate_handles_unindented_lists_and_nested_items() {
        let text = "map:\n  obstacles:\n  - name: rock\n    polygon:\n      - [0, 0]\n      - [1, 0]\n  - name: wall\n    radius_m: 3\n";
        assert_eq!(
            locate_field(text, "map.obstacles[1].radius_m"),
            Some((8, 5))
        );
        assert_eq!(
            locate_field(text, "map.obstacles[0].polygon[1]"),
            Some((6, 7))
        );
    }
}
