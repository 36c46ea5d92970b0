//! The rule that every number a command writes is finite.
//!
//! `serde_json` writes NaN and infinities as `null`, so a bad number would reach a user looking
//! like "not applicable". [`ensure_finite`] walks any serialisable record before it is written
//! and names the first non-finite number by its key path (`wheels[3].flexing_resistance_n`), so
//! the command can refuse instead. `null` in our output means only "not applicable" (an `Option`
//! that is `None`), never a broken number.

use serde::Serialize;

use super::tree::Node;

/// A record held a NaN or an infinity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("internal error: `{path}` is {value} (not a finite number); nothing was written. Please report this with the scenario and the command line")]
pub struct NonFiniteError {
    /// Key path of the number, e.g. `wheels[3].flexing_resistance_n`.
    pub path: String,
    /// The value, as text (`NaN`, `inf`, `-inf`).
    pub value: String,
}

/// `Ok` when every number in `value` is finite; otherwise the first offender's key path.
pub fn ensure_finite<T: Serialize + ?Sized>(value: &T) -> Result<(), NonFiniteError> {
    match super::tree::to_tree(value) {
        Ok(node) => check_tree(&node),
        // A serialiser error of the record itself says nothing about finiteness.
        Err(_) => Ok(()),
    }
}

/// [`ensure_finite`] on a record already turned into a tree (one walk serves both the rule and
/// the column table).
pub(crate) fn check_tree(node: &Node) -> Result<(), NonFiniteError> {
    match node.first_non_finite() {
        None => Ok(()),
        Some((path, v)) => Err(NonFiniteError {
            path,
            value: format!("{v}"),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;
    use std::collections::BTreeMap;

    #[derive(Serialize)]
    struct Wheel {
        name: String,
        load_n: f64,
        margin: Option<f64>,
    }

    #[derive(Serialize)]
    struct Record {
        wheels: Vec<Wheel>,
        cog_m: [f64; 3],
        by_name: BTreeMap<String, f32>,
    }

    fn record() -> Record {
        Record {
            wheels: vec![
                Wheel {
                    name: "a".into(),
                    load_n: 1.0,
                    margin: None,
                },
                Wheel {
                    name: "b".into(),
                    load_n: 2.0,
                    margin: Some(0.5),
                },
            ],
            cog_m: [0.0, 1.0, 2.0],
            by_name: BTreeMap::from([("x".to_string(), 1.0f32)]),
        }
    }

    #[test]
    fn finite_records_pass_and_none_is_not_a_number() {
        assert_eq!(ensure_finite(&record()), Ok(()));
    }

    #[test]
    fn the_first_non_finite_number_is_named_by_its_path() {
        let mut r = record();
        r.wheels[1].margin = Some(f64::NEG_INFINITY);
        let e = ensure_finite(&r).unwrap_err();
        assert_eq!(e.path, "wheels[1].margin");
        assert_eq!(e.value, "-inf");

        let mut r = record();
        r.cog_m[2] = f64::NAN;
        assert_eq!(ensure_finite(&r).unwrap_err().path, "cog_m[2]");

        let mut r = record();
        r.by_name.insert("y".into(), f32::INFINITY);
        assert_eq!(ensure_finite(&r).unwrap_err().path, "by_name.y");
    }

    #[test]
    fn a_bare_number_is_checked_too() {
        assert_eq!(ensure_finite(&f64::NAN).unwrap_err().path, "(value)");
        assert!(ensure_finite(&[1.0f64, 2.0]).is_ok());
    }
}
