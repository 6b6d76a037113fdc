//! Finds the line of a key path (`legs.per_leg[2].stiffness`) in TOML text, so that errors
//! found after parsing can still point at the source. Uses `toml_edit`, which keeps spans.

use std::ops::Range;

use toml_edit::{Item, Table, Value};

/// One step of a key path.
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// Splits `a.b[3][1].c` into steps; `None` when the path is malformed.
fn steps(path: &str) -> Option<Vec<Step<'_>>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !name.is_empty() {
            out.push(Step::Key(name));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let end = stripped.find(']')?;
            out.push(Step::Index(stripped[..end].parse().ok()?));
            rest = &stripped[end + 1..];
        }
    }
    Some(out)
}

/// A place in the document: tables, values and arrays of tables are distinct types there.
#[derive(Clone, Copy)]
enum Node<'a> {
    Item(&'a Item),
    Table(&'a Table),
    Value(&'a Value),
}

/// The 1-based line where the deepest existing part of `path` is written, or `None` when the
/// text does not parse or the path is empty.
pub fn line_of_key(source: &str, path: &str) -> Option<usize> {
    let doc = toml_edit::Document::parse(source).ok()?;
    let mut node = Node::Table(doc.as_table());
    let mut span: Option<Range<usize>> = None;
    for step in steps(path)? {
        if let Node::Item(Item::Value(v)) = node {
            node = Node::Value(v);
        }
        if let Node::Item(Item::Table(t)) = node {
            node = Node::Table(t);
        }
        let next = match (step, node) {
            (Step::Key(k), Node::Table(t)) => t.get_key_value(k).map(|(key, item)| {
                span = key.span().or_else(|| item.span()).or(span.clone());
                Node::Item(item)
            }),
            (Step::Key(k), Node::Value(Value::InlineTable(t))) => {
                t.get_key_value(k).map(|(key, item)| {
                    span = key.span().or_else(|| item.span()).or(span.clone());
                    Node::Item(item)
                })
            }
            (Step::Index(i), Node::Value(Value::Array(a))) => a.get(i).map(|v| {
                span = v.span().or(span.clone());
                Node::Value(v)
            }),
            (Step::Index(i), Node::Item(Item::ArrayOfTables(a))) => a.get(i).map(|t| {
                span = t.span().or(span.clone());
                Node::Table(t)
            }),
            _ => None,
        };
        match next {
            Some(n) => node = n,
            None => break,
        }
    }
    let start = span?.start;
    Some(
        source.as_bytes()[..start.min(source.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = "name = \"x\"\n[legs]\nkind = \"axial\"\nper_leg = [\n  { stiffness = 1.0 },\n  { stiffness = 2.0 },\n]\n[platform]\ninertia = [[1, 0, 0],\n  [0, 1, 0], [0, 0, 1]]\n[[extra]]\na = 1\n[[extra]]\na = 2\n";

    #[test]
    fn finds_keys_tables_and_array_entries() {
        assert_eq!(line_of_key(SOURCE, "name"), Some(1));
        assert_eq!(line_of_key(SOURCE, "legs"), Some(2));
        assert_eq!(line_of_key(SOURCE, "legs.kind"), Some(3));
        assert_eq!(line_of_key(SOURCE, "legs.per_leg[1].stiffness"), Some(6));
        assert_eq!(line_of_key(SOURCE, "platform.inertia[1]"), Some(10));
        assert_eq!(line_of_key(SOURCE, "extra[1].a"), Some(14));
        // A key that is absent points at the deepest table that exists.
        assert_eq!(line_of_key(SOURCE, "platform.mass"), Some(8));
    }
}
