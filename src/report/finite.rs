//! The rule that every number a command writes is finite.
//!
//! `serde_json` writes NaN and infinities as `null`, so a bad number would reach a user looking
//! like "not applicable". [`ensure_finite`] walks any serialisable record before it is written
//! and names the first non-finite number by its key path (`wheels[3].flexing_resistance_n`), so
//! the command can refuse instead. `null` in our output means only "not applicable" (an `Option`
//! that is `None`), never a broken number.

use std::fmt;

use serde::ser::{self, Serialize};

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
    let mut walker = Walker { path: Vec::new() };
    match value.serialize(&mut walker) {
        Ok(()) => Ok(()),
        Err(WalkError::NonFinite(e)) => Err(e),
        // A serialiser error of the record itself says nothing about finiteness.
        Err(WalkError::Custom(_)) => Ok(()),
    }
}

#[derive(Debug)]
enum WalkError {
    NonFinite(NonFiniteError),
    Custom(String),
}

impl fmt::Display for WalkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WalkError::NonFinite(e) => e.fmt(f),
            WalkError::Custom(s) => f.write_str(s),
        }
    }
}

impl std::error::Error for WalkError {}

impl ser::Error for WalkError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        WalkError::Custom(msg.to_string())
    }
}

enum Seg {
    Key(String),
    Index(usize),
}

struct Walker {
    path: Vec<Seg>,
}

impl Walker {
    fn path_text(&self) -> String {
        let mut s = String::new();
        for seg in &self.path {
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
        if s.is_empty() {
            s.push_str("(value)");
        }
        s
    }

    fn float(&mut self, v: f64) -> Result<(), WalkError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(WalkError::NonFinite(NonFiniteError {
                path: self.path_text(),
                value: format!("{v}"),
            }))
        }
    }

    fn nested<T: Serialize + ?Sized>(&mut self, seg: Seg, value: &T) -> Result<(), WalkError> {
        self.path.push(seg);
        let r = value.serialize(&mut *self);
        self.path.pop();
        r
    }
}

/// One compound value being walked; `next` counts sequence elements.
struct Compound<'a> {
    walker: &'a mut Walker,
    next: usize,
}

impl Compound<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WalkError> {
        let i = self.next;
        self.next += 1;
        self.walker.nested(Seg::Index(i), value)
    }
}

macro_rules! ignore_scalars {
    ($($name:ident: $ty:ty),* $(,)?) => {
        $(fn $name(self, _v: $ty) -> Result<(), WalkError> { Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut Walker {
    type Ok = ();
    type Error = WalkError;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    ignore_scalars!(
        serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_char: char, serialize_str: &str, serialize_bytes: &[u8],
    );

    fn serialize_f32(self, v: f32) -> Result<(), WalkError> {
        self.float(v as f64)
    }
    fn serialize_f64(self, v: f64) -> Result<(), WalkError> {
        self.float(v)
    }
    fn serialize_none(self) -> Result<(), WalkError> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), WalkError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), WalkError> {
        Ok(())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<(), WalkError> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
    ) -> Result<(), WalkError> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<(), WalkError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), WalkError> {
        self.nested(Seg::Key(variant.to_string()), value)
    }
    fn serialize_seq(self, _len: Option<usize>) -> Result<Compound<'a>, WalkError> {
        Ok(Compound {
            walker: self,
            next: 0,
        })
    }
    fn serialize_tuple(self, _len: usize) -> Result<Compound<'a>, WalkError> {
        Ok(Compound {
            walker: self,
            next: 0,
        })
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        _len: usize,
    ) -> Result<Compound<'a>, WalkError> {
        Ok(Compound {
            walker: self,
            next: 0,
        })
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Compound<'a>, WalkError> {
        self.path.push(Seg::Key(variant.to_string()));
        Ok(Compound {
            walker: self,
            next: 0,
        })
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Compound<'a>, WalkError> {
        Ok(Compound {
            walker: self,
            next: 0,
        })
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<Compound<'a>, WalkError> {
        Ok(Compound {
            walker: self,
            next: 0,
        })
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Compound<'a>, WalkError> {
        self.path.push(Seg::Key(variant.to_string()));
        Ok(Compound {
            walker: self,
            next: 0,
        })
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = WalkError;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WalkError> {
        self.element(value)
    }
    fn end(self) -> Result<(), WalkError> {
        Ok(())
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = WalkError;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WalkError> {
        self.element(value)
    }
    fn end(self) -> Result<(), WalkError> {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = WalkError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WalkError> {
        self.element(value)
    }
    fn end(self) -> Result<(), WalkError> {
        Ok(())
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = WalkError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WalkError> {
        self.element(value)
    }
    fn end(self) -> Result<(), WalkError> {
        self.walker.path.pop();
        Ok(())
    }
}

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = WalkError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), WalkError> {
        // Keys are names; a float key (never used by our records) is checked all the same.
        let text = key_text(key);
        self.walker.path.push(Seg::Key(text));
        let r = key.serialize(&mut *self.walker);
        self.walker.path.pop();
        r
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WalkError> {
        let i = self.next;
        self.next += 1;
        // The key's text was only kept for its own check; name values by position in the map
        // unless the key was a plain string (the usual case), which `serialize_entry` handles.
        self.walker.nested(Seg::Index(i), value)
    }
    fn serialize_entry<K: Serialize + ?Sized, V: Serialize + ?Sized>(
        &mut self,
        key: &K,
        value: &V,
    ) -> Result<(), WalkError> {
        self.serialize_key(key)?;
        self.next += 1;
        self.walker.nested(Seg::Key(key_text(key)), value)
    }
    fn end(self) -> Result<(), WalkError> {
        Ok(())
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = WalkError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), WalkError> {
        self.walker.nested(Seg::Key(key.to_string()), value)
    }
    fn end(self) -> Result<(), WalkError> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = WalkError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), WalkError> {
        self.walker.nested(Seg::Key(key.to_string()), value)
    }
    fn end(self) -> Result<(), WalkError> {
        self.walker.path.pop();
        Ok(())
    }
}

/// A map key as text for the path (string keys as they are, others through JSON).
fn key_text<K: Serialize + ?Sized>(key: &K) -> String {
    match serde_json::to_value(key) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(v) => v.to_string(),
        Err(_) => "?".to_string(),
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
