//! [`RateCurve`]: a field trigger's rate as a curve of the field's value (snow that melts the
//! faster the warmer it is), a `bevy_math` curve over the value.

use bevy::math::curve::cores::UnevenCore;
use bevy::prelude::*;

use crate::error::{IpsError, at_most, finite, non_negative};
use crate::fields::MAX_FIELD_RATE;
use crate::sim::{MAX_STOPS, sample_eased, validate_all};
use bevy::math::curve::easing::EaseFunction;

#[cfg(feature = "effects")]
mod file;

/// The factor on a [field trigger](super::Trigger::Field)'s `per_second` at each value of the
/// field: straight lines between `(value, factor)` stops, the end stops' factors beyond them.
/// A rule with `per_second` 4 and stops `(0, 0)`, `(10, 1)` fires at 2 a second where the field
/// is 5 and at 4 wherever it is 10 or more. Built checked: at least one stop (one is a constant),
/// values finite and ascending, factors finite and `0..=`[`MAX_FIELD_RATE`].
///
/// Each way between two stops can be eased instead ([`with_eases`](Self::with_eases): any
/// `bevy_math` [`EaseFunction`], as the curves over life take).
///
/// In an effect file it is the list of stops, `by_value: Some([(0.0, 0.0), (10.0, 1.0)])`, or
/// with eases `by_value: Some((stops: [(0.0, 0.0), (10.0, 1.0)], eases: [CubicIn]))`.
#[derive(Debug, Clone, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "effects",
    serde(try_from = "file::RateCurveFile", into = "file::RateCurveFile")
)]
pub struct RateCurve {
    /// The curve; a single stop is held as two (a constant), and said back as one.
    core: UnevenCore<f32>,
    single: bool,
    /// The ease of each way between two stops, or none (straight).
    eases: Vec<EaseFunction>,
}

impl RateCurve {
    /// The curve through `stops` (`(value, factor)`, values ascending); refused naming
    /// `RateCurve` and the bad number.
    pub fn new(stops: impl IntoIterator<Item = (f32, f32)>) -> Result<Self, IpsError> {
        const FIELD: &str = "RateCurve";
        let mut stops: Vec<(f32, f32)> = stops.into_iter().collect();
        at_most(FIELD, stops.len() as f64, MAX_STOPS as f64)?;
        for &(value, factor) in &stops {
            finite(FIELD, value as f64)?;
            non_negative(FIELD, factor)?;
            at_most(FIELD, factor as f64, MAX_FIELD_RATE as f64)?;
        }
        if stops.windows(2).any(|w| w[0].0 >= w[1].0) {
            return Err(IpsError::Unsupported {
                field: FIELD,
                reason: "has values that do not ascend (each stop's value must be greater than the one before)",
            });
        }
        let single = stops.len() == 1;
        match stops.as_slice() {
            [] => {
                return Err(IpsError::Unsupported {
                    field: FIELD,
                    reason: "has no stop (a curve needs one at least)",
                });
            }
            [(v, f)] => stops = vec![(*v, *f), (*v + 1.0, *f)],
            _ => {}
        }
        UnevenCore::new(stops)
            .map(|core| Self {
                core,
                single,
                eases: Vec::new(),
            })
            .map_err(|_| IpsError::Unsupported {
                field: FIELD,
                reason: "could not be built from its stops",
            })
    }

    /// The curve with `eases`, one for each way between two stops (builder style); refused,
    /// naming `RateCurve`, when there are not one fewer than the stops or an ease is bad.
    pub fn with_eases(
        mut self,
        eases: impl IntoIterator<Item = EaseFunction>,
    ) -> Result<Self, IpsError> {
        let eases: Vec<EaseFunction> = eases.into_iter().collect();
        let stops = if self.single {
            1
        } else {
            self.core.times.len()
        };
        validate_all("RateCurve", &eases, stops)?;
        self.eases = eases;
        Ok(self)
    }

    /// The eases of the ways between two stops (empty: straight).
    pub fn eases(&self) -> &[EaseFunction] {
        &self.eases
    }

    /// The factor where the field's value is `value`.
    pub fn at(&self, value: f32) -> f32 {
        sample_eased(&self.core, &self.eases, value, |a: &f32, b: &f32, t| {
            a + (b - a) * t
        })
    }

    /// The stops, `(value, factor)`, as they were given.
    pub fn stops(&self) -> impl Iterator<Item = (f32, f32)> + '_ {
        let n = if self.single {
            1
        } else {
            self.core.times.len()
        };
        self.core
            .times
            .iter()
            .copied()
            .zip(self.core.samples.iter().copied())
            .take(n)
    }
}

impl PartialEq for RateCurve {
    fn eq(&self, other: &Self) -> bool {
        self.stops().eq(other.stops()) && self.eases == other.eases
    }
}

/// A field trigger's rate in one tick: `per_second`, times the curve at the value when it has
/// one, over `dt` seconds.
#[derive(Clone, Copy)]
pub(super) struct FieldRate<'a> {
    pub per_second: f32,
    pub by_value: Option<&'a RateCurve>,
    pub dt: f64,
}

impl FieldRate<'_> {
    /// The chance of firing this tick at `factor` times the rate: `1 − e^(−rate·dt)`.
    pub fn probability(&self, factor: f32) -> f32 {
        let rate = (self.per_second as f64 * factor as f64).min(MAX_FIELD_RATE as f64);
        (1.0 - (-rate * self.dt).exp()) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_factor_is_straight_between_stops_and_flat_beyond() {
        let c = RateCurve::new([(0.0, 0.0), (10.0, 1.0), (20.0, 3.0)]).unwrap();
        assert_eq!(c.at(-5.0), 0.0);
        assert_eq!(c.at(5.0), 0.5);
        assert_eq!(c.at(15.0), 2.0);
        assert_eq!(c.at(99.0), 3.0);
        let one = RateCurve::new([(4.0, 0.25)]).unwrap();
        assert_eq!((one.at(-1e9), one.at(1e9)), (0.25, 0.25));
    }

    #[test]
    fn bad_stops_are_refused_by_name() {
        for stops in [
            vec![],
            vec![(1.0, 1.0), (1.0, 2.0)],
            vec![(2.0, 1.0), (1.0, 2.0)],
            vec![(f32::NAN, 1.0)],
            vec![(0.0, -1.0)],
            vec![(0.0, f32::INFINITY)],
        ] {
            let e = RateCurve::new(stops.clone()).unwrap_err().to_string();
            assert!(e.contains("RateCurve"), "{stops:?}: {e}");
        }
    }
}

#[cfg(all(test, feature = "effects"))]
mod file_tests {
    use super::*;

    #[test]
    fn a_file_writes_the_stops_and_reads_them_checked() {
        let c = RateCurve::new([(0.0, 0.0), (10.0, 1.0)]).unwrap();
        let text = ron::to_string(&c).unwrap();
        assert_eq!(text, "[(0.0,0.0),(10.0,1.0)]");
        assert_eq!(ron::from_str::<RateCurve>(&text).unwrap(), c);
        let one = RateCurve::new([(4.0, 0.25)]).unwrap();
        assert_eq!(
            ron::to_string(&one).unwrap(),
            "[(4.0,0.25)]",
            "one stop saves as one"
        );
        let e = ron::from_str::<RateCurve>("[(10.0, 1.0), (0.0, 0.0)]").unwrap_err();
        assert!(e.to_string().contains("RateCurve"), "{e}");
    }

    #[test]
    fn an_eased_curve_is_written_with_its_eases_and_read_back() {
        let c = RateCurve::new([(0.0, 0.0), (10.0, 1.0), (20.0, 2.0)])
            .and_then(|c| {
                c.with_eases([
                    EaseFunction::QuadraticIn,
                    EaseFunction::Steps(2, bevy::math::curve::easing::JumpAt::End),
                ])
            })
            .unwrap();
        // Half way up the first way, eased: a quarter.
        assert_eq!(c.at(5.0), 0.25);
        assert_eq!(c.at(17.0), 1.5);
        let text = ron::to_string(&c).unwrap();
        assert!(text.contains("eases:[QuadraticIn,Steps(2,End)]"), "{text}");
        assert_eq!(ron::from_str::<RateCurve>(&text).unwrap(), c);
        let back = ron::from_str::<RateCurve>("(stops: [(0.0, 0.0), (1.0, 1.0)], eases: [SineIn])");
        assert_eq!(back.unwrap().eases(), &[EaseFunction::SineIn]);
        for bad in [
            "(stops: [(0.0, 0.0), (1.0, 1.0)], eases: [SineIn, SineOut])",
            "(stops: [(0.0, 0.0), (1.0, 1.0)], eases: [Elastic(0.0)])",
        ] {
            let e = ron::from_str::<RateCurve>(bad).unwrap_err();
            assert!(e.to_string().contains("RateCurve"), "{bad}: {e}");
        }
        let e = ron::from_str::<RateCurve>("(stops: [], wobble: 1)").unwrap_err();
        assert!(e.to_string().contains("wobble"), "{e}");
    }
}
