//! The one column table: any serialisable record (a frame, a solve) as `(column, cell)` pairs,
//! so that a CSV speaks the same vocabulary as the JSON it sits beside. The column names are the
//! JSON keys, by these rules (applied recursively, in the record's own key order):
//!
//! - A key at the top is its own column: `stability_margin_m`, `rollover`.
//! - A nested object's keys are joined to its key with `_`: `pose.theta1_deg` is
//!   `pose_theta1_deg`.
//! - A list of objects that all carry a string `name` (the wheels) gives each object's keys
//!   prefixed by its name instead of the list's key; the `name` itself is no column:
//!   `wheels[0].normal_load_n` of the wheel named `front_left` is `front_left_normal_load_n`.
//! - A list of numbers is a vector in the truck frame: its components are named `x`, `y`, `z`
//!   (`0`, `1`, `2`, ... when longer than three), placed before the unit, which is the last
//!   `_` part of the key: `cog_m` is `cog_x_m`, `cog_y_m`, `cog_z_m`; `weight_point_m` is
//!   `weight_point_x_m`, `weight_point_y_m`. (A key without `_` gets the component at its end.)
//! - Any other list (strings such as the warnings or the event kinds, an empty list, objects
//!   without a `name`) is one text cell: its items joined with `|` (objects and lists among them
//!   as compact JSON).
//! - `null` (not applicable) is an empty cell; numbers print as Rust prints an `f64` (the
//!   shortest text that reads back to the same number, no exponent); booleans as `true`/`false`.
//!
//! A record whose columns would repeat a name, or that holds a non-finite number, is refused.
//! [`CsvColumns`] writes such records as CSV: the header once, from the first record, and every
//! later record must give the same columns in the same order.

use serde::Serialize;

use crate::report::tree::{to_tree, Node, TreeError};

/// A record that cannot become one row of the table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ColumnsError {
    #[error("a table row must be a record with named fields, not {found}")]
    NotARecord { found: &'static str },
    #[error("column `{column}` would appear twice in one row")]
    DuplicateColumn { column: String },
    #[error(transparent)]
    NonFinite(#[from] crate::report::NonFiniteError),
    #[error(transparent)]
    Serialise(#[from] TreeError),
    #[error("row {row} has {found}, where the header (from the first row) has {expected}")]
    ColumnsDiffer {
        /// Data row, counted from 0.
        row: usize,
        /// The header's column at the first difference (or `no more columns`).
        expected: String,
        found: String,
    },
}

/// One cell of the table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// `null`: not applicable.
    Empty,
    Bool(bool),
    /// A number, already in its printed form.
    Number(String),
    Text(String),
}

impl Cell {
    /// The cell as CSV: text always in double quotes (inner quotes doubled), so that a text
    /// cell is never mistaken for a number; everything else bare.
    pub fn to_csv(&self) -> String {
        match self {
            Cell::Empty => String::new(),
            Cell::Bool(b) => b.to_string(),
            Cell::Number(n) => n.clone(),
            Cell::Text(t) => format!("\"{}\"", t.replace('"', "\"\"")),
        }
    }
}

/// `record` as `(column name, cell)` pairs, by the rules of the module documentation.
pub fn flatten<T: Serialize + ?Sized>(record: &T) -> Result<Vec<(String, Cell)>, ColumnsError> {
    let node = to_tree(record)?;
    crate::report::finite::check_tree(&node)?;
    flatten_tree(node)
}

/// [`flatten`] of a record already turned into a tree ([`to_tree`]) whose numbers the caller
/// has checked ([`crate::report::finite::check_tree`]): one serialisation serves a caller that
/// writes the same record as JSON too (`frames.json` beside `frames.csv`).
pub fn flatten_tree(node: Node) -> Result<Vec<(String, Cell)>, ColumnsError> {
    let Node::Object(fields) = node else {
        return Err(ColumnsError::NotARecord { found: node.kind() });
    };
    let mut out = Vec::new();
    for (key, value) in fields {
        push(&mut out, key, value);
    }
    let mut seen = std::collections::HashSet::new();
    for (name, _) in &out {
        if !seen.insert(name.as_str()) {
            return Err(ColumnsError::DuplicateColumn {
                column: name.clone(),
            });
        }
    }
    Ok(out)
}

/// Just the column names of `record`.
pub fn column_names<T: Serialize + ?Sized>(record: &T) -> Result<Vec<String>, ColumnsError> {
    Ok(flatten(record)?.into_iter().map(|(n, _)| n).collect())
}

fn push(out: &mut Vec<(String, Cell)>, name: String, value: Node) {
    match value {
        Node::Null => out.push((name, Cell::Empty)),
        Node::Bool(b) => out.push((name, Cell::Bool(b))),
        n @ (Node::Int(_) | Node::Float(_)) => out.push((name, Cell::Number(n.number_text()))),
        Node::String(s) => out.push((name, Cell::Text(s))),
        Node::Object(fields) => {
            for (key, v) in fields {
                push(out, format!("{name}_{key}"), v);
            }
        }
        Node::Array(items) if !items.is_empty() && items.iter().all(Node::is_number) => {
            let n = items.len();
            for (i, v) in items.into_iter().enumerate() {
                push(out, component_name(&name, i, n), v);
            }
        }
        Node::Array(items) if !items.is_empty() && items.iter().all(|v| v.name().is_some()) => {
            for item in items {
                let Node::Object(fields) = item else {
                    continue;
                };
                let prefix = fields
                    .iter()
                    .find_map(|(k, v)| match (k.as_str(), v) {
                        ("name", Node::String(s)) => Some(s.clone()),
                        _ => None,
                    })
                    .unwrap_or_default();
                for (key, v) in fields {
                    if key != "name" {
                        push(out, format!("{prefix}_{key}"), v);
                    }
                }
            }
        }
        Node::Array(items) => {
            let joined: Vec<String> = items.iter().map(Node::item_text).collect();
            out.push((name, Cell::Text(joined.join("|"))));
        }
    }
}

/// Component `i` of an `n`-vector stored under `key`: the axis before the unit suffix.
fn component_name(key: &str, i: usize, n: usize) -> String {
    let axis = if n <= 3 {
        ["x", "y", "z"][i].to_string()
    } else {
        i.to_string()
    };
    match key.rsplit_once('_') {
        Some((stem, unit)) if !stem.is_empty() => format!("{stem}_{axis}_{unit}"),
        _ => format!("{key}_{axis}"),
    }
}

/// Writes records as CSV lines: the header from the first, then one line per record.
#[derive(Debug, Default)]
pub struct CsvColumns {
    header: Option<Vec<String>>,
    rows: usize,
}

impl CsvColumns {
    pub fn new() -> Self {
        Self::default()
    }

    /// The text to append for `record`: the header line first (for the first record only),
    /// then its row, each ending in `\n`. A record whose columns differ from the header's is
    /// refused, naming the first difference.
    pub fn lines<T: Serialize + ?Sized>(&mut self, record: &T) -> Result<String, ColumnsError> {
        self.cell_lines(flatten(record)?)
    }

    /// [`Self::lines`] of a record already turned into a checked tree (see [`flatten_tree`]).
    pub fn tree_lines(&mut self, node: Node) -> Result<String, ColumnsError> {
        self.cell_lines(flatten_tree(node)?)
    }

    fn cell_lines(&mut self, cells: Vec<(String, Cell)>) -> Result<String, ColumnsError> {
        let mut text = String::new();
        match &self.header {
            None => {
                let names: Vec<String> = cells.iter().map(|(n, _)| n.clone()).collect();
                text.push_str(&names.join(","));
                text.push('\n');
                self.header = Some(names);
            }
            Some(header) => {
                let found = cells.iter().map(|(n, _)| n.as_str());
                let mut expected = header.iter().map(String::as_str);
                let mut found = found.map(Some).chain(std::iter::repeat(None));
                loop {
                    match (expected.next(), found.next().flatten()) {
                        (None, None) => break,
                        (e, f) if e == f => {}
                        (e, f) => {
                            let show = |c: Option<&str>| {
                                c.map_or("no more columns".to_string(), |c| format!("column `{c}`"))
                            };
                            return Err(ColumnsError::ColumnsDiffer {
                                row: self.rows,
                                expected: show(e),
                                found: show(f),
                            });
                        }
                    }
                }
            }
        }
        let row: Vec<String> = cells.iter().map(|(_, c)| c.to_csv()).collect();
        text.push_str(&row.join(","));
        text.push('\n');
        self.rows += 1;
        Ok(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Pose {
        theta1_deg: f64,
        ext_m: f64,
    }

    #[derive(Serialize)]
    struct Wheel {
        name: &'static str,
        load_n: f64,
        in_contact: bool,
    }

    #[derive(Serialize)]
    struct Rec {
        frame: usize,
        pose: Pose,
        wheels: Vec<Wheel>,
        ratio: Option<f64>,
        cog_m: [f64; 3],
        warnings: Vec<String>,
        tag: &'static str,
    }

    fn rec(ratio: Option<f64>) -> Rec {
        Rec {
            frame: 7,
            pose: Pose {
                theta1_deg: 12.5,
                ext_m: 1.0,
            },
            wheels: vec![
                Wheel {
                    name: "front_left",
                    load_n: 1.0e-7,
                    in_contact: true,
                },
                Wheel {
                    name: "rear",
                    load_n: 2.0,
                    in_contact: false,
                },
            ],
            ratio,
            cog_m: [0.5, -0.25, 1.75],
            warnings: vec!["deep, soft".into(), "say \"hi\"".into()],
            tag: "a",
        }
    }

    #[test]
    fn a_small_record_flattens_by_the_documented_rules() {
        let cells = flatten(&rec(None)).unwrap();
        let got: Vec<(&str, String)> = cells
            .iter()
            .map(|(n, c)| (n.as_str(), c.to_csv()))
            .collect();
        let want = [
            ("frame", "7"),
            ("pose_theta1_deg", "12.5"),
            ("pose_ext_m", "1"),
            ("front_left_load_n", "0.0000001"),
            ("front_left_in_contact", "true"),
            ("rear_load_n", "2"),
            ("rear_in_contact", "false"),
            ("ratio", ""),
            ("cog_x_m", "0.5"),
            ("cog_y_m", "-0.25"),
            ("cog_z_m", "1.75"),
            ("warnings", "\"deep, soft|say \"\"hi\"\"\""),
            ("tag", "\"a\""),
        ];
        let want: Vec<(&str, String)> = want.iter().map(|(n, c)| (*n, c.to_string())).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn vector_components_go_before_the_unit() {
        assert_eq!(component_name("weight_point_m", 1, 2), "weight_point_y_m");
        assert_eq!(component_name("v", 2, 3), "v_z");
        assert_eq!(component_name("samples_s", 4, 6), "samples_4_s");
    }

    #[test]
    fn csv_has_one_header_and_refuses_a_row_with_other_columns() {
        let mut csv = CsvColumns::new();
        let first = csv.lines(&rec(Some(2.0))).unwrap();
        let mut lines = first.lines();
        assert!(lines.next().unwrap().starts_with("frame,pose_theta1_deg,"));
        assert!(lines.next().unwrap().starts_with("7,12.5,1,"));
        let second = csv.lines(&rec(None)).unwrap();
        assert_eq!(second.lines().count(), 1, "no second header: {second}");
        let mut short = rec(None);
        short.wheels.pop();
        let e = csv.lines(&short).unwrap_err().to_string();
        assert!(e.contains("row 2") && e.contains("`rear_load_n`"), "{e}");
    }

    #[test]
    fn repeated_names_non_finite_numbers_and_bare_values_are_refused() {
        let mut twice = rec(None);
        twice.wheels[1].name = "front_left";
        let e = flatten(&twice).unwrap_err();
        assert_eq!(
            e,
            ColumnsError::DuplicateColumn {
                column: "front_left_load_n".into()
            }
        );
        let e = flatten(&rec(Some(f64::NAN))).unwrap_err().to_string();
        assert!(e.contains("ratio"), "{e}");
        assert!(matches!(
            flatten(&[1.0, 2.0]),
            Err(ColumnsError::NotARecord { .. })
        ));
    }

    #[test]
    fn objects_without_a_name_and_flattened_records_keep_their_order() {
        #[derive(Serialize)]
        struct Warning {
            code: &'static str,
            wheel: Option<&'static str>,
        }
        #[derive(Serialize)]
        struct Inner {
            b: u8,
            a: u8,
        }
        #[derive(Serialize)]
        struct Outer {
            z: u8,
            #[serde(flatten)]
            inner: Inner,
            warnings: Vec<Warning>,
        }
        let rec = Outer {
            z: 1,
            inner: Inner { b: 2, a: 3 },
            warnings: vec![
                Warning {
                    code: "deep",
                    wheel: Some("rear"),
                },
                Warning {
                    code: "soft",
                    wheel: None,
                },
            ],
        };
        let cells = flatten(&rec).unwrap();
        let names: Vec<&str> = cells.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["z", "b", "a", "warnings"]);
        assert_eq!(
            cells[3].1,
            Cell::Text(r#"{"code":"deep","wheel":"rear"}|{"code":"soft","wheel":null}"#.into())
        );
    }
}
