//! The `pic-k` key: one of the study's three fits or any positive number.

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// Coefficient K of the `pic` force model (the study's fits to three published force models
/// at 1 au).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PicK {
    /// K₁ = 3.09.
    K1,
    /// K₂ = 11.74 (default).
    K2,
    /// K₃ = 56.36.
    K3,
    /// Any other value (dimensionless).
    Value(f64),
}

impl PicK {
    /// The numeric coefficient.
    pub fn value(self) -> f64 {
        match self {
            PicK::K1 => 3.09,
            PicK::K2 => 11.74,
            PicK::K3 => 56.36,
            PicK::Value(k) => k,
        }
    }
}

impl Serialize for PicK {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PicK::K1 => s.serialize_str("K1"),
            PicK::K2 => s.serialize_str("K2"),
            PicK::K3 => s.serialize_str("K3"),
            PicK::Value(k) => s.serialize_f64(*k),
        }
    }
}

struct PicKVisitor;

impl Visitor<'_> for PicKVisitor {
    type Value = PicK;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("\"K1\", \"K2\", \"K3\" or a positive number")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<PicK, E> {
        match v {
            "K1" => Ok(PicK::K1),
            "K2" => Ok(PicK::K2),
            "K3" => Ok(PicK::K3),
            other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
        }
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<PicK, E> {
        Ok(PicK::Value(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<PicK, E> {
        Ok(PicK::Value(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<PicK, E> {
        Ok(PicK::Value(v as f64))
    }
}

impl<'de> Deserialize<'de> for PicK {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<PicK, D::Error> {
        d.deserialize_any(PicKVisitor)
    }
}
