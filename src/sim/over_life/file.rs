//! A curve over life as an effect file holds it: the times, the samples and the eases apart,
//! read into the checked constructor so that no unchecked curve exists (what a file says is
//! validated on the way in, with the file's line and column), and written back the same way
//! (no `eases` for a curve without them).

use bevy::math::curve::easing::EaseFunction;

use super::{ColorOverLife, LifeColor, OpacityOverLife, SizeOverLife};
use crate::error::IpsError;

/// The stops and eases of a curve over life, as the file writes them.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, rename = "UnevenCore")]
pub(super) struct CoreFile<T> {
    times: Vec<f32>,
    samples: Vec<T>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    eases: Vec<EaseFunction>,
}

/// A curve over life's file form: a newtype around the stops, as the component is.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(rename = "CurveOverLife")]
pub(super) struct CurveFile<T>(CoreFile<T>);

impl<T: Clone> CoreFile<T> {
    /// The stops, refused when the lengths differ or the times do not ascend.
    fn stops(&self, field: &'static str) -> Result<Vec<(f32, T)>, IpsError> {
        if self.times.len() != self.samples.len() {
            return Err(IpsError::Unsupported {
                field,
                reason: "has as many times as samples only when both lists have one per stop",
            });
        }
        for t in &self.times {
            crate::error::finite(field, *t as f64)?;
        }
        for w in self.times.windows(2) {
            if w[0].partial_cmp(&w[1]) != Some(core::cmp::Ordering::Less) {
                return Err(IpsError::Unsupported {
                    field,
                    reason: "has times that do not ascend (each stop's time must be greater than the one before)",
                });
            }
        }
        Ok(self
            .times
            .iter()
            .copied()
            .zip(self.samples.iter().cloned())
            .collect())
    }
}

/// Each curve from and to its file form.
macro_rules! file_form {
    ($($t:ident: $v:ty),*) => {$(
        impl TryFrom<CurveFile<$v>> for $t {
            type Error = IpsError;

            fn try_from(file: CurveFile<$v>) -> Result<Self, IpsError> {
                let core = file.0;
                $t::new(core.stops(stringify!($t))?)?.with_eases(core.eases)
            }
        }

        impl From<$t> for CurveFile<$v> {
            fn from(curve: $t) -> Self {
                CurveFile(CoreFile {
                    times: curve.0.times,
                    samples: curve.0.samples,
                    eases: curve.1,
                })
            }
        }
    )*};
}
file_form!(ColorOverLife: LifeColor, OpacityOverLife: f32, SizeOverLife: f32);
