//! A [`RateCurve`] as an effect file holds it: its list of stops, or with eases a struct of
//! the stops and the eases; read into the checked constructor.

use bevy::math::curve::easing::EaseFunction;
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::RateCurve;
use crate::error::IpsError;

/// The stops, and the eases when there are any.
pub(super) struct RateCurveFile {
    stops: Vec<(f32, f32)>,
    eases: Vec<EaseFunction>,
}

/// The struct form, `(stops: [...], eases: [...])`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "RateCurve")]
struct Eased {
    stops: Vec<(f32, f32)>,
    #[serde(default)]
    eases: Vec<EaseFunction>,
}

impl Serialize for RateCurveFile {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.eases.is_empty() {
            return self.stops.serialize(s);
        }
        Eased {
            stops: self.stops.clone(),
            eases: self.eases.clone(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for RateCurveFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(Either)
    }
}

/// Reads either form.
struct Either;

impl<'de> Visitor<'de> for Either {
    type Value = RateCurveFile;

    fn expecting(&self, f: &mut core::fmt::Formatter) -> core::fmt::Result {
        f.write_str("a list of (value, factor) stops, or (stops: [...], eases: [...])")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RateCurveFile, A::Error> {
        let mut stops = Vec::new();
        while let Some(stop) = seq.next_element::<(f32, f32)>()? {
            stops.push(stop);
        }
        Ok(RateCurveFile {
            stops,
            eases: Vec::new(),
        })
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RateCurveFile, A::Error> {
        let eased = Eased::deserialize(de::value::MapAccessDeserializer::new(map))?;
        Ok(RateCurveFile {
            stops: eased.stops,
            eases: eased.eases,
        })
    }
}

impl TryFrom<RateCurveFile> for RateCurve {
    type Error = IpsError;

    fn try_from(file: RateCurveFile) -> Result<Self, IpsError> {
        RateCurve::new(file.stops)?.with_eases(file.eases)
    }
}

impl From<RateCurve> for RateCurveFile {
    fn from(curve: RateCurve) -> Self {
        RateCurveFile {
            stops: curve.stops().collect(),
            eases: curve.eases,
        }
    }
}
