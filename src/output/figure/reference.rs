//! Published reference points for the tire figures, read from a small CSV.
//!
//! The format is that of `assets/reference/published_rows.csv` (embedded as
//! [`PUBLISHED_ROWS_CSV`]): `#` comment lines, a header naming the columns with their units,
//! then one row per point. `tire` (`front` or `rear`) and `load_kn` are required; the other
//! columns are optional, and an empty cell means "not published".

use super::table::CsvText;
use super::FigureError;

/// The two published rows of MODEL.md section 7.
pub const PUBLISHED_ROWS_CSV: &str = include_str!("../../../assets/reference/published_rows.csv");

/// Which tire of the figure a reference row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TireSide {
    Front,
    Rear,
}

/// One reference point, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceRow {
    pub tire: TireSide,
    pub load_n: f64,
    pub contact_length_m: Option<f64>,
    pub contact_width_m: Option<f64>,
    pub deflection_m: Option<f64>,
    pub sinkage_m: Option<f64>,
    pub rolling_resistance_n: Option<f64>,
    pub coefficient: Option<f64>,
}

/// The columns read, with the factor to SI.
const OPTIONAL: [(&str, f64); 6] = [
    ("contact_length_m", 1.0),
    ("contact_width_m", 1.0),
    ("deflection_m", 1.0),
    ("sinkage_m", 1.0),
    ("rolling_resistance_kn", 1e3),
    ("coefficient", 1.0),
];

/// Parses reference rows; `origin` (a path or "built-in") names the source in errors.
pub fn parse(origin: &str, text: &str) -> Result<Vec<ReferenceRow>, FigureError> {
    let csv = CsvText::new(origin, text)?;
    let err = |line: usize, reason: String| csv.err(line, reason);
    let (header_line, header) = (csv.header_line, csv.header);
    let col = |name: &str| csv.col(name);
    let (Some(tire_col), Some(load_col)) = (col("tire"), col("load_kn")) else {
        return Err(err(
            header_line,
            format!("the header needs the columns `tire` and `load_kn` (found: {header})"),
        ));
    };
    let mut rows = Vec::new();
    for &(n, line) in &csv.rows {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        csv.check_cells(n, cells.len())?;
        let number = |name: &str, cell: &str| -> Result<f64, FigureError> {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
                _ => Err(err(
                    n,
                    format!("`{name}` = `{cell}` is not a finite number >= 0"),
                )),
            }
        };
        let tire = match cells[tire_col].to_ascii_lowercase().as_str() {
            "front" => TireSide::Front,
            "rear" => TireSide::Rear,
            other => {
                return Err(err(
                    n,
                    format!("`tire` = `{other}`: expected `front` or `rear`"),
                ))
            }
        };
        let mut opt = [None; 6];
        for (slot, (name, factor)) in opt.iter_mut().zip(OPTIONAL) {
            if let Some(i) = col(name) {
                if !cells[i].is_empty() {
                    *slot = Some(number(name, cells[i])? * factor);
                }
            }
        }
        let load_kn = number("load_kn", cells[load_col])?;
        if load_kn == 0.0 {
            return Err(err(n, "`load_kn` must be > 0".into()));
        }
        rows.push(ReferenceRow {
            tire,
            load_n: load_kn * 1e3,
            contact_length_m: opt[0],
            contact_width_m: opt[1],
            deflection_m: opt[2],
            sinkage_m: opt[3],
            rolling_resistance_n: opt[4],
            coefficient: opt[5],
        });
    }
    Ok(rows)
}

/// The built-in published rows.
pub fn published_rows() -> Result<Vec<ReferenceRow>, FigureError> {
    parse("built-in published_rows.csv", PUBLISHED_ROWS_CSV)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_rows_are_those_of_model_md() {
        let rows = published_rows().unwrap();
        assert_eq!(rows.len(), 2);
        let f = &rows[0];
        assert_eq!(f.tire, TireSide::Front);
        assert_eq!(f.load_n, 11e3);
        assert_eq!(f.contact_length_m, Some(0.3212));
        assert_eq!(f.rolling_resistance_n, Some(1419.7));
        assert_eq!(f.coefficient, Some(0.1291));
        let r = &rows[1];
        assert_eq!(r.tire, TireSide::Rear);
        assert_eq!(r.load_n, 23e3);
        assert_eq!(r.sinkage_m, Some(0.0823));
        assert_eq!(r.rolling_resistance_n, Some(3117.0));
    }

    #[test]
    fn missing_columns_and_cells_are_allowed() {
        let rows = parse("t", "tire,load_kn,coefficient\nrear,9,\n").unwrap();
        assert_eq!(rows[0].coefficient, None);
        assert_eq!(rows[0].sinkage_m, None);
    }

    #[test]
    fn bad_rows_name_the_line_and_column() {
        let e = parse("x.csv", "# c\ntire,load_kn\nfront,abc\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.csv, line 3") && e.contains("load_kn"), "{e}");
        let e = parse("x.csv", "tire,load\n").unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("`load_kn`"), "{e}");
        let e = parse("x.csv", "tire,load_kn\nmiddle,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("front") && e.contains("middle"), "{e}");
        let e = parse("x.csv", "tire,load_kn\nfront,3,4\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("3 cells"), "{e}");
    }
}
