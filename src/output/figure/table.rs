//! The CSV beside each figure: a header of column names with units, then one row per point
//! ([`Table`]); and [`CsvText`], the small reader the figure inputs (reference rows,
//! `frames.csv`) share.
//!
//! Numbers are written in Rust's shortest round-trip form, so that reading the CSV back gives
//! exactly the f64 that was drawn; booleans are `1`/`0`.

use super::FigureError;

/// A CSV table built column by column and checked for non-finite numbers before it is written.
#[derive(Debug, Default, Clone)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

/// One cell value.
#[derive(Debug, Clone)]
pub enum Cell<'a> {
    Num(f64),
    Bool(bool),
    Text(&'a str),
}

impl Table {
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Table {
        Table {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends one row; a NaN or infinite number is an error naming its column and row.
    pub fn push(&mut self, cells: &[Cell<'_>]) -> Result<(), FigureError> {
        debug_assert_eq!(cells.len(), self.header.len());
        let index = self.rows.len();
        let mut row = Vec::with_capacity(cells.len());
        for (i, c) in cells.iter().enumerate() {
            row.push(match c {
                Cell::Num(v) if v.is_finite() => format!("{v}"),
                Cell::Num(_) => {
                    return Err(FigureError::NotFinite {
                        what: self.header.get(i).cloned().unwrap_or_default(),
                        index,
                    })
                }
                Cell::Bool(b) => if *b { "1" } else { "0" }.to_string(),
                Cell::Text(t) => quote(t),
            });
        }
        self.rows.push(row);
        Ok(())
    }

    pub fn to_csv(&self) -> String {
        let mut out = self.header.join(",");
        out.push('\n');
        for r in &self.rows {
            out.push_str(&r.join(","));
            out.push('\n');
        }
        out
    }
}

fn quote(t: &str) -> String {
    if t.contains([',', '"', '\n']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_string()
    }
}

/// A small CSV being read (the reference rows, a render run's `frames.csv`): its header's
/// columns and its data lines, numbered from 1, with blank lines and `#` comments skipped.
/// Errors name the origin (a path or "built-in") and the line.
pub struct CsvText<'t> {
    origin: &'t str,
    pub header_line: usize,
    pub header: &'t str,
    pub cols: Vec<&'t str>,
    pub rows: Vec<(usize, &'t str)>,
}

impl<'t> CsvText<'t> {
    pub fn new(origin: &'t str, text: &'t str) -> Result<CsvText<'t>, FigureError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            return Err(FigureError::Csv {
                origin: origin.to_string(),
                line: 1,
                reason: "no header line".into(),
            });
        };
        Ok(CsvText {
            origin,
            header_line,
            header,
            cols: header.split(',').map(str::trim).collect(),
            rows: lines.collect(),
        })
    }

    /// The error for line `line` of this file.
    pub fn err(&self, line: usize, reason: String) -> FigureError {
        FigureError::Csv {
            origin: self.origin.to_string(),
            line,
            reason,
        }
    }

    /// The index of column `name`.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.cols.iter().position(|c| *c == name)
    }

    /// Checks that line `line` has as many cells as the header.
    pub fn check_cells(&self, line: usize, cells: usize) -> Result<(), FigureError> {
        if cells == self.cols.len() {
            Ok(())
        } else {
            Err(self.err(
                line,
                format!("{cells} cells, the header has {}", self.cols.len()),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_exactly() {
        let mut t = Table::new(["x_m", "ok"]);
        let x = 0.1 + 0.2;
        t.push(&[Cell::Num(x), Cell::Bool(true)]).unwrap();
        let csv = t.to_csv();
        let line = csv.lines().nth(1).unwrap();
        let back: f64 = line.split(',').next().unwrap().parse().unwrap();
        assert_eq!(back, x);
        assert!(line.ends_with(",1"));
    }

    #[test]
    fn nan_is_refused_with_its_column() {
        let mut t = Table::new(["a", "b_n"]);
        t.push(&[Cell::Num(1.0), Cell::Num(2.0)]).unwrap();
        let e = t.push(&[Cell::Num(1.0), Cell::Num(f64::NAN)]).unwrap_err();
        assert!(e.to_string().contains("b_n") && e.to_string().contains('1'));
    }

    #[test]
    fn text_with_commas_is_quoted() {
        let mut t = Table::new(["name"]);
        t.push(&[Cell::Text("a, \"b\"")]).unwrap();
        assert_eq!(t.to_csv(), "name\n\"a, \"\"b\"\"\"\n");
    }
}
