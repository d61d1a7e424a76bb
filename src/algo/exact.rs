//! Floating-point numbers that survive serialisation exactly, non-finite ones included.
//!
//! JSON has no NaN or infinity (serde_json writes them as `null`, which does not read back as a
//! number), yet checkpoints hold such values: the minimum of a design with no samples yet is +∞,
//! a hypervolume without a reference point is NaN. [`ExactF64`] writes Rust's shortest round-trip
//! decimal as a string in human-readable formats (`"0.1"`, `"inf"`, `"-inf"`, `"NaN"`) and the
//! native `f64` in binary ones; `#[serde(with = "crate::algo::exact")]` applies it to an `f64`
//! field.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// An `f64` that survives any serde format bit for bit. Human-readable formats get Rust's shortest
/// round-trip decimal as a string (`str::parse` is correctly rounded, unlike some JSON parsers'
/// fast paths: serde_json without its `float_roundtrip` feature can be one ulp off); binary formats
/// get the native `f64`. Deserialising also accepts plain numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactF64(pub f64);

impl Serialize for ExactF64 {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        if serializer.is_human_readable() {
            serializer.serialize_str(&format!("{:?}", self.0))
        } else {
            serializer.serialize_f64(self.0)
        }
    }
}

impl<'de> Deserialize<'de> for ExactF64 {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = ExactF64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, or a number written as a string")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ExactF64, E> {
                v.parse::<f64>()
                    .map(ExactF64)
                    .map_err(|_| E::custom(format!("not a number: {v:?}")))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<ExactF64, E> {
                Ok(ExactF64(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<ExactF64, E> {
                Ok(ExactF64(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<ExactF64, E> {
                Ok(ExactF64(v as f64))
            }
        }
        if deserializer.is_human_readable() {
            deserializer.deserialize_any(Visitor)
        } else {
            deserializer.deserialize_f64(Visitor)
        }
    }
}

/// `#[serde(with = "crate::algo::exact")]`: an `f64` field as an [`ExactF64`].
pub fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    ExactF64(*value).serialize(serializer)
}

/// `#[serde(with = "crate::algo::exact")]`: an `f64` field as an [`ExactF64`].
pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    ExactF64::deserialize(deserializer).map(|x| x.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Serialize, Deserialize)]
    struct Holder {
        #[serde(with = "super")]
        x: f64,
    }

    #[test]
    fn every_kind_of_f64_reads_back_bit_for_bit_from_json() {
        for x in [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            let text = serde_json::to_string(&Holder { x }).unwrap();
            let back: Holder = serde_json::from_str(&text).unwrap();
            assert_eq!(back.x.to_bits(), x.to_bits(), "{x:?} via {text}");
        }
        // Plain numbers (older files) are read too.
        let back: Holder = serde_json::from_str(r#"{"x": 2.5}"#).unwrap();
        assert_eq!(back.x, 2.5);
    }
}
