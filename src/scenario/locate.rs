//! Finds the line of a field in the scenario text, so that errors can name it.

use toml::de::{DeTable, DeValue};

/// One step of a field path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// A table key.
    Key(String),
    /// An array index, from 0.
    Index(usize),
}

/// Splits `truck.parts[2].mass_kg` into segments.
pub(crate) fn parse_path(path: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(Seg::Key(rest[..i].to_string()));
            }
            rest = &rest[i..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let end = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(n) = stripped[..end].parse() {
                    out.push(Seg::Index(n));
                }
                rest = stripped.get(end + 1..).unwrap_or("");
            }
        } else {
            out.push(Seg::Key(rest.to_string()));
        }
    }
    out
}

#[cfg(test)]
/// Renders segments back as a dotted path.
pub(crate) fn format_path(segs: &[Seg]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// The 1-based line where the deepest existing prefix of `path` is written in `text`.
pub(crate) fn line_of(text: &str, path: &[Seg]) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    line_in(doc.get_ref(), text, path)
}

/// [`line_of`] in a document parsed once (`doc` is `text` parsed), for many fields.
pub(crate) fn line_in(doc: &DeTable<'_>, text: &str, path: &[Seg]) -> Option<usize> {
    let mut best: Option<std::ops::Range<usize>> = None;
    let mut table: Option<&DeTable> = Some(doc);
    let mut value: Option<&DeValue> = None;
    for seg in path {
        match (seg, table, value) {
            (Seg::Key(k), Some(t), _) => {
                let Some((key, v)) = t
                    .iter()
                    .find(|(key, _)| key.get_ref().as_ref() == k.as_str())
                else {
                    break;
                };
                best = Some(key.span());
                table = match v.get_ref() {
                    DeValue::Table(t) => Some(t),
                    _ => None,
                };
                value = Some(v.get_ref());
            }
            (Seg::Index(i), _, Some(DeValue::Array(a))) => {
                let Some(v) = a.get(*i) else { break };
                best = Some(v.span());
                table = match v.get_ref() {
                    DeValue::Table(t) => Some(t),
                    _ => None,
                };
                value = Some(v.get_ref());
            }
            _ => break,
        }
    }
    let start = best?.start;
    Some(text[..start.min(text.len())].matches('\n').count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip() {
        let p = parse_path("truck.parts[2].mass_kg");
        assert_eq!(
            p,
            vec![
                Seg::Key("truck".into()),
                Seg::Key("parts".into()),
                Seg::Index(2),
                Seg::Key("mass_kg".into())
            ]
        );
        assert_eq!(format_path(&p), "truck.parts[2].mass_kg");
    }

    #[test]
    fn finds_lines_of_keys_and_array_tables() {
        let text =
            "name = \"x\"\n[soil]\nn = 0.8\n\n[[parts]]\nmass_kg = 1\n[[parts]]\nmass_kg = 2\n";
        assert_eq!(line_of(text, &parse_path("soil.n")), Some(3));
        assert_eq!(line_of(text, &parse_path("parts[1].mass_kg")), Some(8));
        assert_eq!(line_of(text, &parse_path("parts[0]")), Some(5));
        assert_eq!(line_of(text, &parse_path("soil.missing")), Some(2));
        assert_eq!(line_of(text, &parse_path("nothing")), None);
    }
}
