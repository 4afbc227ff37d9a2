//! Case values as the case file gives them: a number, or the rule it follows from (an
//! opening's resistance, the tissue support), and a value with the rule it came from. What
//! each rule gives is `derived`'s. A leaf: it uses no other module of the crate.

use serde::Deserialize;
use std::fmt;

/// `resistance = 1.29e8` [Pa·s/m³], or `resistance = "characteristic"`: the opening's
/// characteristic impedance ρc/A
/// ([`Case::characteristic_impedance`](super::Case::characteristic_impedance)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resistance {
    Given(f64),
    Characteristic,
}

/// `support_stiffness = 3e6` [Pa/m], or `support_stiffness = { fraction_of_wall = f }`:
/// f E h/R², a share of the wall's own ring stiffness at the reference radius
/// ([`Case::support_stiffness`](super::Case::support_stiffness)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SupportStiffness {
    Given(f64),
    FractionOfWall(f64),
}

impl Default for SupportStiffness {
    fn default() -> Self {
        SupportStiffness::Given(0.0)
    }
}

/// A value a case derived, with the rule and the inputs it came from (for the log and the
/// report); `rule` is None when the case gave the number itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    pub value: f64,
    pub rule: Option<String>,
}

impl<'de> Deserialize<'de> for Resistance {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Resistance;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a resistance in Pa·s/m³ or \"characteristic\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Resistance, E> {
                Ok(Resistance::Given(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Resistance, E> {
                Ok(Resistance::Given(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Resistance, E> {
                match v {
                    "characteristic" => Ok(Resistance::Characteristic),
                    _ => Err(E::custom(format!(
                        "unknown resistance '{v}'; expected a number [Pa·s/m³] or \"characteristic\""
                    ))),
                }
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl<'de> Deserialize<'de> for SupportStiffness {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Fraction {
            fraction_of_wall: f64,
        }
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = SupportStiffness;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a stiffness in Pa/m or { fraction_of_wall = f }")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<SupportStiffness, E> {
                Ok(SupportStiffness::Given(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<SupportStiffness, E> {
                Ok(SupportStiffness::Given(v as f64))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<SupportStiffness, A::Error> {
                Fraction::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(|f| SupportStiffness::FractionOfWall(f.fraction_of_wall))
            }
        }
        d.deserialize_any(Visitor)
    }
}
