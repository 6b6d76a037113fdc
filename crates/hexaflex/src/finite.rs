//! The last check before a result leaves the program: no number in it is NaN or infinite.
//!
//! Every command's result is a `serde::Serialize` value (its JSON shape); the `hexaflex` command
//! and the Python package check it here before they show it. [`check`] walks it
//! with a serializer that writes nothing and fails at the first non-finite `f32` or `f64`,
//! naming its path in the JSON shape (`frequencies[2].mean_hz`). JSON has no NaN (serde_json
//! would write `null`, silently) and a text table would print `NaN`: either is a wrong answer
//! presented as a result, so the command refuses instead. Text already formatted (the report's
//! tables, a figure's coordinates) is checked by [`shows_non_finite`].
//!
//! Written by hand: serde_json cannot be asked to fail on non-finite numbers, and a
//! serializer that only visits is short.

use std::fmt::Display;

use serde::Serialize;
use serde::ser;

/// The error: the path of the first non-finite number and its value, on one line.
#[derive(Debug)]
pub struct NonFinite(String);

impl Display for NonFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NonFinite {}

impl ser::Error for NonFinite {
    fn custom<T: Display>(msg: T) -> Self {
        Self(msg.to_string())
    }
}

/// Whether `text` shows a non-finite number as Rust formats one (`NaN`, `inf`, `−inf`): a
/// whole word, so that "information" does not count.
pub fn shows_non_finite(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_alphanumeric())
        .any(|w| w == "NaN" || w == "inf")
}

/// Fails, naming the quantity, if any number in `value` is NaN or infinite.
pub fn check<T: Serialize + ?Sized>(value: &T) -> Result<(), NonFinite> {
    let mut visitor = Visitor { path: Vec::new() };
    value.serialize(&mut visitor).map_err(|e| {
        NonFinite(format!(
            "the result is not a finite number: {e} (a model value is outside the range this computation can represent)"
        ))
    })
}

/// One step of the path to a value.
enum Step {
    Key(String),
    Index(usize),
}

struct Visitor {
    path: Vec<Step>,
}

impl Visitor {
    fn path(&self) -> String {
        let mut out = String::new();
        for s in &self.path {
            match s {
                Step::Key(k) => {
                    if !out.is_empty() {
                        out.push('.');
                    }
                    out.push_str(k);
                }
                Step::Index(i) => out.push_str(&format!("[{i}]")),
            }
        }
        if out.is_empty() {
            out.push_str("value");
        }
        out
    }

    fn number(&self, v: f64) -> Result<(), NonFinite> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(NonFinite(format!("`{}` is {v}", self.path())))
        }
    }

    fn nested<T: Serialize + ?Sized>(&mut self, step: Step, v: &T) -> Result<(), NonFinite> {
        self.path.push(step);
        let r = v.serialize(&mut *self);
        self.path.pop();
        r
    }
}

/// A map key as text (keys are strings or numbers in every result shape).
fn key_text<T: Serialize + ?Sized>(key: &T) -> String {
    match serde_json::to_value(key) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(v) => v.to_string(),
        Err(_) => "?".to_string(),
    }
}

/// A sequence, tuple or struct being visited: the next index, or the key of the next value.
struct Compound<'a> {
    visitor: &'a mut Visitor,
    index: usize,
    key: Option<String>,
}

impl<'a> ser::Serializer for &'a mut Visitor {
    type Ok = ();
    type Error = NonFinite;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    fn serialize_bool(self, _: bool) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_i8(self, _: i8) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_i16(self, _: i16) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_i32(self, _: i32) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_i64(self, _: i64) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_u8(self, _: u8) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_u16(self, _: u16) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_u32(self, _: u32) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_u64(self, _: u64) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> Result<(), NonFinite> {
        self.number(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), NonFinite> {
        self.number(v)
    }
    fn serialize_char(self, _: char) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_none(self) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), NonFinite> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<(), NonFinite> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), NonFinite> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), NonFinite> {
        self.nested(Step::Key(variant.to_string()), v)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, NonFinite> {
        Ok(Compound {
            visitor: self,
            index: 0,
            key: None,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Compound<'a>, NonFinite> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        len: usize,
    ) -> Result<Compound<'a>, NonFinite> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        len: usize,
    ) -> Result<Compound<'a>, NonFinite> {
        self.serialize_seq(Some(len))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, NonFinite> {
        self.serialize_seq(None)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, NonFinite> {
        self.serialize_seq(None)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, NonFinite> {
        self.serialize_seq(None)
    }
}

impl Compound<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), NonFinite> {
        let i = self.index;
        self.index += 1;
        self.visitor.nested(Step::Index(i), v)
    }
    fn field<T: Serialize + ?Sized>(&mut self, key: &str, v: &T) -> Result<(), NonFinite> {
        self.visitor.nested(Step::Key(key.to_string()), v)
    }
}

macro_rules! sequence {
    ($trait:ident, $method:ident) => {
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = NonFinite;
            fn $method<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), NonFinite> {
                self.element(v)
            }
            fn end(self) -> Result<(), NonFinite> {
                Ok(())
            }
        }
    };
}

sequence!(SerializeSeq, serialize_element);
sequence!(SerializeTuple, serialize_element);
sequence!(SerializeTupleStruct, serialize_field);
sequence!(SerializeTupleVariant, serialize_field);

macro_rules! structure {
    ($trait:ident) => {
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = NonFinite;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                v: &T,
            ) -> Result<(), NonFinite> {
                self.field(key, v)
            }
            fn end(self) -> Result<(), NonFinite> {
                Ok(())
            }
        }
    };
}

structure!(SerializeStruct);
structure!(SerializeStructVariant);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = NonFinite;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), NonFinite> {
        self.key = Some(key_text(key));
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), NonFinite> {
        let key = self.key.take().unwrap_or_default();
        self.field(&key, v)
    }
    fn end(self) -> Result<(), NonFinite> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Mode {
        mode: usize,
        mean_hz: f64,
    }

    #[derive(Serialize)]
    struct Report {
        name: String,
        frequencies: Vec<Mode>,
        extra: std::collections::BTreeMap<String, [f64; 2]>,
        nothing: Option<f64>,
    }

    fn report(bad: Option<f64>, extra: f64) -> Report {
        Report {
            name: "x".into(),
            frequencies: vec![
                Mode {
                    mode: 1,
                    mean_hz: 1.0,
                },
                Mode {
                    mode: 2,
                    mean_hz: bad.unwrap_or(2.0),
                },
            ],
            extra: [("p5".to_string(), [0.0, extra])].into_iter().collect(),
            nothing: None,
        }
    }

    #[test]
    fn finite_results_pass_and_the_first_bad_number_is_named() {
        assert!(check(&report(None, 3.0)).is_ok());
        let e = check(&report(Some(f64::NAN), 3.0)).unwrap_err().to_string();
        assert!(e.contains("`frequencies[1].mean_hz` is NaN"), "{e}");
        let e = check(&report(None, f64::NEG_INFINITY))
            .unwrap_err()
            .to_string();
        assert!(e.contains("`extra.p5[1]` is -inf"), "{e}");
    }
}
