//! `"auto"` or a number: the scene values the solver can pick itself.

use serde::{Deserialize, Serialize};

/// A number, or `"auto"` to let the solver pick it from the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OrAuto {
    /// Picked when the model is built (rule documented at the field).
    Auto,
    /// This value, SI units.
    Value(f64),
}

impl From<f64> for OrAuto {
    fn from(v: f64) -> Self {
        OrAuto::Value(v)
    }
}

impl OrAuto {
    /// The number, if one was given.
    pub fn value(self) -> Option<f64> {
        match self {
            OrAuto::Auto => None,
            OrAuto::Value(v) => Some(v),
        }
    }
}

impl Serialize for OrAuto {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            OrAuto::Auto => s.serialize_str("auto"),
            OrAuto::Value(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for OrAuto {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = OrAuto;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or \"auto\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<OrAuto, E> {
                Ok(OrAuto::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<OrAuto, E> {
                Ok(OrAuto::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<OrAuto, E> {
                Ok(OrAuto::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<OrAuto, E> {
                if v == "auto" {
                    Ok(OrAuto::Auto)
                } else {
                    Err(E::custom(format!("expected a number or \"auto\", found \"{v}\"")))
                }
            }
        }
        d.deserialize_any(Visitor)
    }
}
