//! JSON that keeps NaN and ±∞.
//!
//! JSON has no literal for non-finite numbers, and `serde_json` writes them as `null`, which
//! a reader cannot tell from a missing value. Every JSON this crate and the `mstfl` command
//! write (MCAP messages, `metrics.json`, `sweep.json`, `--json`, the run manifest) therefore
//! follows one convention:
//!
//! | value | written as |
//! |---|---|
//! | finite `x` | the number, shortest round-trip form (as `serde_json`) |
//! | NaN | the string `"NaN"` ([`NAN`]) |
//! | +∞ | the string `"Infinity"` ([`INFINITY`]) |
//! | −∞ | the string `"-Infinity"` ([`NEG_INFINITY`]) |
//!
//! The spellings are JavaScript's and Python's: `float("NaN")`, `float("Infinity")`,
//! `float("-Infinity")` read them back, and `float(x)` reads a number too. A JSON schema
//! states it as [`number_schema`]: `oneOf: [number, enum ["NaN", "Infinity", "-Infinity"]]`.
//! NaN payloads and the sign of a NaN are not kept (one NaN).
//!
//! [`NonFinite`] wraps any `Serialize` value and applies the convention to every `f32`/`f64`
//! inside it, at any depth (structs, sequences, maps, `#[serde(flatten)]`); everything else is
//! passed to the inner serializer unchanged, so finite output is byte-identical to plain
//! `serde_json`. [`number`] reads a number or one of the three strings back.

use serde::ser::{self, Serialize, Serializer};
use serde_json::Value;

/// Spelling of NaN.
pub const NAN: &str = "NaN";
/// Spelling of +∞.
pub const INFINITY: &str = "Infinity";
/// Spelling of −∞.
pub const NEG_INFINITY: &str = "-Infinity";

/// The string for a non-finite `x` (`None` when `x` is finite).
pub fn non_finite_name(x: f64) -> Option<&'static str> {
    if x.is_nan() {
        Some(NAN)
    } else if x == f64::INFINITY {
        Some(INFINITY)
    } else if x == f64::NEG_INFINITY {
        Some(NEG_INFINITY)
    } else {
        None
    }
}

/// A JSON number, or one of the three strings of the convention, as `f64` (`None` for
/// anything else: `null`, another string, an object).
pub fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => match s.as_str() {
            NAN => Some(f64::NAN),
            INFINITY => Some(f64::INFINITY),
            NEG_INFINITY => Some(f64::NEG_INFINITY),
            _ => None,
        },
        _ => None,
    }
}

/// The JSON schema of a number under the convention, with a description.
pub fn number_schema(description: &str) -> Value {
    serde_json::json!({"description": description, "oneOf": [{"type": "number"}, {"enum": [NAN, INFINITY, NEG_INFINITY]}]})
}

/// Serialises like the wrapped value, with every non-finite `f32`/`f64` written as a string
/// of the convention (module docs).
pub struct NonFinite<'a, T: ?Sized>(pub &'a T);

impl<T: Serialize + ?Sized> Serialize for NonFinite<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(Wrap(s))
    }
}

/// `serde_json::to_string_pretty` under the convention.
pub fn to_string_pretty<T: Serialize + ?Sized>(v: &T) -> Result<String, serde_json::Error> {
    serde_json::to_string_pretty(&NonFinite(v))
}

/// `serde_json::to_writer` under the convention.
pub fn to_writer<W: std::io::Write, T: Serialize + ?Sized>(w: W, v: &T) -> Result<(), serde_json::Error> {
    serde_json::to_writer(w, &NonFinite(v))
}

/// `serde_json::to_value` under the convention (non-finite numbers become strings, which a
/// [`Value`] can hold).
pub fn to_value<T: Serialize + ?Sized>(v: &T) -> Result<Value, serde_json::Error> {
    serde_json::to_value(NonFinite(v))
}

/// A serializer (or one of its compound parts) that re-wraps every value it forwards.
struct Wrap<S>(S);

macro_rules! forward {
    ($($name:ident($t:ty)),* $(,)?) => {
        $(fn $name(self, v: $t) -> Result<S::Ok, S::Error> {
            self.0.$name(v)
        })*
    };
}

impl<S: Serializer> Serializer for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    type SerializeSeq = Wrap<S::SerializeSeq>;
    type SerializeTuple = Wrap<S::SerializeTuple>;
    type SerializeTupleStruct = Wrap<S::SerializeTupleStruct>;
    type SerializeTupleVariant = Wrap<S::SerializeTupleVariant>;
    type SerializeMap = Wrap<S::SerializeMap>;
    type SerializeStruct = Wrap<S::SerializeStruct>;
    type SerializeStructVariant = Wrap<S::SerializeStructVariant>;

    forward!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_i128(i128),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_u128(u128),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
    );

    fn serialize_f32(self, v: f32) -> Result<S::Ok, S::Error> {
        match non_finite_name(f64::from(v)) {
            Some(name) => self.0.serialize_str(name),
            None => self.0.serialize_f32(v),
        }
    }
    fn serialize_f64(self, v: f64) -> Result<S::Ok, S::Error> {
        match non_finite_name(v) {
            Some(name) => self.0.serialize_str(name),
            None => self.0.serialize_f64(v),
        }
    }
    fn serialize_none(self) -> Result<S::Ok, S::Error> {
        self.0.serialize_none()
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<S::Ok, S::Error> {
        self.0.serialize_some(&NonFinite(v))
    }
    fn serialize_unit(self) -> Result<S::Ok, S::Error> {
        self.0.serialize_unit()
    }
    fn serialize_unit_struct(self, name: &'static str) -> Result<S::Ok, S::Error> {
        self.0.serialize_unit_struct(name)
    }
    fn serialize_unit_variant(self, name: &'static str, index: u32, variant: &'static str) -> Result<S::Ok, S::Error> {
        self.0.serialize_unit_variant(name, index, variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, name: &'static str, v: &T) -> Result<S::Ok, S::Error> {
        self.0.serialize_newtype_struct(name, &NonFinite(v))
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(self, name: &'static str, index: u32, variant: &'static str, v: &T) -> Result<S::Ok, S::Error> {
        self.0.serialize_newtype_variant(name, index, variant, &NonFinite(v))
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Self::SerializeSeq, S::Error> {
        self.0.serialize_seq(len).map(Wrap)
    }
    fn serialize_tuple(self, len: usize) -> Result<Self::SerializeTuple, S::Error> {
        self.0.serialize_tuple(len).map(Wrap)
    }
    fn serialize_tuple_struct(self, name: &'static str, len: usize) -> Result<Self::SerializeTupleStruct, S::Error> {
        self.0.serialize_tuple_struct(name, len).map(Wrap)
    }
    fn serialize_tuple_variant(self, name: &'static str, index: u32, variant: &'static str, len: usize) -> Result<Self::SerializeTupleVariant, S::Error> {
        self.0.serialize_tuple_variant(name, index, variant, len).map(Wrap)
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Self::SerializeMap, S::Error> {
        self.0.serialize_map(len).map(Wrap)
    }
    fn serialize_struct(self, name: &'static str, len: usize) -> Result<Self::SerializeStruct, S::Error> {
        self.0.serialize_struct(name, len).map(Wrap)
    }
    fn serialize_struct_variant(self, name: &'static str, index: u32, variant: &'static str, len: usize) -> Result<Self::SerializeStructVariant, S::Error> {
        self.0.serialize_struct_variant(name, index, variant, len).map(Wrap)
    }
    fn is_human_readable(&self) -> bool {
        self.0.is_human_readable()
    }
}

impl<S: ser::SerializeSeq> ser::SerializeSeq for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), S::Error> {
        self.0.serialize_element(&NonFinite(v))
    }
    fn end(self) -> Result<S::Ok, S::Error> {
        self.0.end()
    }
}

impl<S: ser::SerializeTuple> ser::SerializeTuple for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), S::Error> {
        self.0.serialize_element(&NonFinite(v))
    }
    fn end(self) -> Result<S::Ok, S::Error> {
        self.0.end()
    }
}

impl<S: ser::SerializeTupleStruct> ser::SerializeTupleStruct for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), S::Error> {
        self.0.serialize_field(&NonFinite(v))
    }
    fn end(self) -> Result<S::Ok, S::Error> {
        self.0.end()
    }
}

impl<S: ser::SerializeTupleVariant> ser::SerializeTupleVariant for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), S::Error> {
        self.0.serialize_field(&NonFinite(v))
    }
    fn end(self) -> Result<S::Ok, S::Error> {
        self.0.end()
    }
}

impl<S: ser::SerializeMap> ser::SerializeMap for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), S::Error> {
        self.0.serialize_key(&NonFinite(k))
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), S::Error> {
        self.0.serialize_value(&NonFinite(v))
    }
    fn end(self) -> Result<S::Ok, S::Error> {
        self.0.end()
    }
}

impl<S: ser::SerializeStruct> ser::SerializeStruct for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Result<(), S::Error> {
        self.0.serialize_field(key, &NonFinite(v))
    }
    fn skip_field(&mut self, key: &'static str) -> Result<(), S::Error> {
        self.0.skip_field(key)
    }
    fn end(self) -> Result<S::Ok, S::Error> {
        self.0.end()
    }
}

impl<S: ser::SerializeStructVariant> ser::SerializeStructVariant for Wrap<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Result<(), S::Error> {
        self.0.serialize_field(key, &NonFinite(v))
    }
    fn skip_field(&mut self, key: &'static str) -> Result<(), S::Error> {
        self.0.skip_field(key)
    }
    fn end(self) -> Result<S::Ok, S::Error> {
        self.0.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;
    use std::collections::BTreeMap;

    #[derive(Serialize)]
    struct Inner {
        v: Vec<f64>,
        a: [f32; 2],
    }
    #[derive(Serialize)]
    struct Outer {
        x: f64,
        o: Option<f64>,
        #[serde(flatten)]
        inner: Inner,
        m: BTreeMap<String, (f64, u8)>,
        s: &'static str,
    }

    #[test]
    fn non_finite_values_become_strings_at_any_depth_and_finite_output_is_unchanged() {
        let mut m = BTreeMap::new();
        m.insert("k".into(), (f64::NEG_INFINITY, 3));
        let o = Outer { x: f64::NAN, o: Some(f64::INFINITY), inner: Inner { v: vec![1.5, f64::NAN, -0.0, 1e-300], a: [f32::INFINITY, 0.25] }, m, s: "NaN" };
        let got = serde_json::to_string(&NonFinite(&o)).unwrap();
        assert_eq!(got, r#"{"x":"NaN","o":"Infinity","v":[1.5,"NaN",-0.0,1e-300],"a":["Infinity",0.25],"m":{"k":["-Infinity",3]},"s":"NaN"}"#);
        // Plain serde_json loses the distinction (all three become null); finite parts agree.
        let plain = serde_json::to_string(&o).unwrap();
        assert_eq!(plain, r#"{"x":null,"o":null,"v":[1.5,null,-0.0,1e-300],"a":[null,0.25],"m":{"k":[null,3]},"s":"NaN"}"#);
        let finite = Inner { v: vec![0.1, 2.0 / 3.0, 1e21, -5e-324], a: [1.0e-7, 3.4e38] };
        assert_eq!(serde_json::to_string_pretty(&NonFinite(&finite)).unwrap(), serde_json::to_string_pretty(&finite).unwrap());
    }

    #[test]
    fn number_reads_the_convention_back() {
        let v: Value = serde_json::from_str(&serde_json::to_string(&NonFinite(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.1, f64::MAX])).unwrap()).unwrap();
        let back: Vec<f64> = v.as_array().unwrap().iter().map(|x| number(x).unwrap()).collect();
        assert!(back[0].is_nan());
        assert_eq!(&back[1..], &[f64::INFINITY, f64::NEG_INFINITY, 0.1, f64::MAX]);
        assert_eq!(number(&Value::Null), None);
        assert_eq!(number(&Value::String("nan".into())), None, "only the three exact spellings");
        assert_eq!(to_value(&f64::NAN).unwrap(), Value::String("NaN".into()));
    }
}
