//! Curves over a particle's life for how it is drawn: colour (a gradient with any number of
//! stops, mixed in linear RGB), opacity and drawn size. Each is a `bevy_math` curve over the age
//! fraction `t = 1 − life/lifetime` (0 at birth, 1 at death), held as its `UnevenCore` (the
//! stops, public and reflected, so an inspector can edit them) and sampled clamped, with an
//! optional [`EaseFunction`] for each way between two stops (straight where there is none).
//! They change only the picture: detection and the state hash use the pool's own size and
//! colour.

use bevy::math::StableInterpolate;
use bevy::math::curve::cores::UnevenCore;
use bevy::math::curve::easing::EaseFunction;
use bevy::prelude::*;

#[cfg(feature = "effects")]
mod file;

use crate::error::IpsError;

/// A colour stop's value: `tint + base · own`, in linear RGB with alpha, where `own` is the
/// particle's own (spawned) colour. [`LifeColor::OWN`] is the particle's colour, a `Color` is
/// that colour whatever the particle's, and mixes between them fade one into the other.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct LifeColor {
    /// The colour added, linear.
    pub tint: LinearRgba,
    /// How much of the particle's own colour is added.
    pub base: f32,
}

impl LifeColor {
    /// The particle's own colour.
    pub const OWN: LifeColor = LifeColor {
        tint: LinearRgba::NONE,
        base: 1.0,
    };

    /// The drawn colour of a particle whose own colour is `own`.
    pub fn apply(&self, own: LinearRgba) -> LinearRgba {
        self.tint + own * self.base
    }

    fn validate(&self) -> Result<(), IpsError> {
        let t = self.tint;
        [t.red, t.green, t.blue, t.alpha, self.base]
            .into_iter()
            .try_for_each(|v| crate::error::finite("ColorOverLife stop colour", v as f64))
    }
}

impl<C: Into<Color>> From<C> for LifeColor {
    fn from(color: C) -> Self {
        LifeColor {
            tint: color.into().to_linear(),
            base: 0.0,
        }
    }
}

impl StableInterpolate for LifeColor {
    fn interpolate_stable(&self, other: &Self, t: f32) -> Self {
        LifeColor {
            tint: self.tint.interpolate_stable(&other.tint, t),
            base: self.base.interpolate_stable(&other.base, t),
        }
    }
}

/// The most stops a curve over life may have (a gradient needs a handful; the renderer samples
/// every curve of every drawn particle).
pub const MAX_STOPS: usize = 256;

/// The curve core through `stops` (time in `0..=1`, values accepted by `check`); one stop is a
/// constant.
fn core_of<T: Clone>(
    field: &'static str,
    stops: Vec<(f32, T)>,
    check: impl Fn(&T) -> Result<(), IpsError>,
) -> Result<UnevenCore<T>, IpsError> {
    let Some(first) = stops.first().cloned() else {
        return Err(IpsError::Unsupported {
            field,
            reason: "has no stop (a curve needs one at least)",
        });
    };
    crate::error::at_most(field, stops.len() as f64, MAX_STOPS as f64)?;
    for (t, v) in &stops {
        crate::error::non_negative(field, *t)?;
        crate::error::at_most(field, *t as f64, 1.0)?;
        check(v)?;
    }
    let stops = if stops.len() == 1 {
        vec![(0.0, first.1.clone()), (1.0, first.1)]
    } else {
        stops
    };
    UnevenCore::new(stops).map_err(|_| IpsError::Unsupported {
        field,
        reason: "has all its stops at one time",
    })
}

/// `core` at `t`, clamped to its first and last stops, each way between two stops eased by
/// its ease in `eases` (straight without).
fn sample<T: StableInterpolate + Clone>(core: &UnevenCore<T>, eases: &[EaseFunction], t: f32) -> T {
    super::ease::sample_eased(core, eases, t, T::interpolate_stable)
}

/// Whether `core` holds what sampling needs: 2 to [`MAX_STOPS`] stops, as many samples as times,
/// and finite times in strictly ascending order. The fields are public (an inspector or a game
/// may write them), so whoever samples a curve it did not build checks this first.
fn core_is_valid<T>(core: &UnevenCore<T>, eases: &[EaseFunction]) -> bool {
    let n = core.times.len();
    (2..=MAX_STOPS).contains(&n)
        && core.samples.len() == n
        && core.times.iter().all(|t| t.is_finite())
        && core.times.windows(2).all(|w| w[0] < w[1])
        && super::ease::validate_all("", eases, n).is_ok()
}

/// The drawn colour over life: a gradient of [`LifeColor`] stops mixed in linear RGB. Without
/// this component a particle is drawn in its own colour.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "effects",
    serde(
        try_from = "file::CurveFile<LifeColor>",
        into = "file::CurveFile<LifeColor>"
    )
)]
pub struct ColorOverLife(
    /// The stops.
    pub UnevenCore<LifeColor>,
    /// The ease of each way between two stops (one fewer than the stops), or none: straight.
    pub Vec<EaseFunction>,
);

impl ColorOverLife {
    /// A gradient through `stops` (age fraction in `0..=1`, a colour or [`LifeColor::OWN`]); one
    /// stop is a constant colour. Refused: no stop, a time outside `0..=1`, a non-finite colour.
    pub fn new<C: Into<LifeColor>>(
        stops: impl IntoIterator<Item = (f32, C)>,
    ) -> Result<Self, IpsError> {
        let stops = stops.into_iter().map(|(t, c)| (t, c.into())).collect();
        core_of("ColorOverLife", stops, LifeColor::validate).map(|c| Self(c, Vec::new()))
    }

    /// From the particle's own colour at birth to `old` at death.
    pub fn fade_to(old: impl Into<Color>) -> Self {
        let stops = [(0.0, LifeColor::OWN), (1.0, old.into().into())];
        Self::new(stops).expect("two stops at 0 and 1")
    }

    /// `n` (at least 2) evenly spaced stops of `f(t)`: a gradient that follows a formula.
    pub fn from_fn(n: usize, f: impl Fn(f32) -> LifeColor) -> Result<Self, IpsError> {
        let n = n.max(2);
        Self::new((0..n).map(|k| {
            let t = k as f32 / (n - 1) as f32;
            (t, f(t))
        }))
    }

    /// The drawn colour at age fraction `t` of a particle whose own colour is `own`.
    pub fn at(&self, own: LinearRgba, t: f32) -> LinearRgba {
        sample(&self.0, &self.1, t).apply(own)
    }
}

/// A scalar curve over life; see [`OpacityOverLife`] and [`SizeOverLife`].
fn scalar_curve(
    field: &'static str,
    stops: impl IntoIterator<Item = (f32, f32)>,
) -> Result<UnevenCore<f32>, IpsError> {
    core_of(field, stops.into_iter().collect(), |v| {
        crate::error::non_negative(field, *v)
    })
}

/// The opacity over life (times the colour's alpha). Without this component it is the thesis's
/// `life / lifetime`, i.e. `1 − t`.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "effects",
    serde(try_from = "file::CurveFile<f32>", into = "file::CurveFile<f32>")
)]
pub struct OpacityOverLife(
    /// The stops.
    pub UnevenCore<f32>,
    /// The ease of each way between two stops (one fewer than the stops), or none: straight.
    pub Vec<EaseFunction>,
);

impl OpacityOverLife {
    /// Through `stops` (age fraction in `0..=1`, opacity `>= 0`).
    pub fn new(stops: impl IntoIterator<Item = (f32, f32)>) -> Result<Self, IpsError> {
        scalar_curve("OpacityOverLife", stops).map(|c| Self(c, Vec::new()))
    }

    /// The opacity at age fraction `t`.
    pub fn at(&self, t: f32) -> f32 {
        sample(&self.0, &self.1, t)
    }
}

/// The drawn size over life, as a factor of the particle's size (detection keeps the size).
/// Without this component the factor is 1.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "effects",
    serde(try_from = "file::CurveFile<f32>", into = "file::CurveFile<f32>")
)]
pub struct SizeOverLife(
    /// The stops.
    pub UnevenCore<f32>,
    /// The ease of each way between two stops (one fewer than the stops), or none: straight.
    pub Vec<EaseFunction>,
);

impl SizeOverLife {
    /// Through `stops` (age fraction in `0..=1`, factor `>= 0`).
    pub fn new(stops: impl IntoIterator<Item = (f32, f32)>) -> Result<Self, IpsError> {
        scalar_curve("SizeOverLife", stops).map(|c| Self(c, Vec::new()))
    }

    /// The size factor at age fraction `t`.
    pub fn at(&self, t: f32) -> f32 {
        sample(&self.0, &self.1, t)
    }
}

/// Whether each curve can be sampled (see `core_is_valid`): the renderer draws a system whose
/// curve was broken by a direct write as if it had no such curve.
macro_rules! validity {
    ($($t:ty),*) => {$(
        impl $t {
            /// Whether the stops are fit to sample: 2 to [`MAX_STOPS`] of them, as many samples
            /// as times, finite times strictly ascending, and no eases or one valid ease for
            /// each way between two stops. Always true of a curve built by `new` or read from a
            /// file; a direct write to the public fields can break it.
            pub fn is_valid(&self) -> bool {
                core_is_valid(&self.0, &self.1)
            }

            /// The curve with `eases`, one for each way between two stops (builder style);
            /// refused, naming the curve, when there are not one fewer than the stops or an
            /// ease is bad (see [`EaseFunction`]: `Elastic`'s omega finite and not 0, `Steps`
            /// at most [`MAX_EASE_STEPS`](crate::sim::MAX_EASE_STEPS)).
            pub fn with_eases(
                mut self,
                eases: impl IntoIterator<Item = EaseFunction>,
            ) -> Result<Self, IpsError> {
                let eases: Vec<EaseFunction> = eases.into_iter().collect();
                super::ease::validate_all(stringify!($t), &eases, self.0.times.len())?;
                self.1 = eases;
                Ok(self)
            }
        }
    )*};
}
validity!(ColorOverLife, OpacityOverLife, SizeOverLife);

/// Curves over life are equal when their stops are (`UnevenCore` has no `PartialEq`): what a
/// reloaded effect compares to know whether a curve changed.
macro_rules! stops_eq {
    ($($t:ty),*) => {$(
        impl PartialEq for $t {
            fn eq(&self, other: &Self) -> bool {
                self.0.times == other.0.times
                    && self.0.samples == other.0.samples
                    && self.1 == other.1
            }
        }
    )*};
}
stops_eq!(ColorOverLife, OpacityOverLife, SizeOverLife);

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: LinearRgba, b: LinearRgba) -> bool {
        (a.to_vec4() - b.to_vec4()).abs().max_element() < 1e-6
    }

    #[test]
    fn a_gradient_mixes_its_stops_in_linear_light() {
        let red = LinearRgba::RED;
        let blue = LinearRgba::BLUE;
        let white = LinearRgba::WHITE;
        let g = ColorOverLife::new([(0.0, red), (0.5, blue), (1.0, white)]).unwrap();
        let own = LinearRgba::GREEN;
        assert!(close(g.at(own, 0.0), red));
        assert!(close(g.at(own, 0.25), red.mix(&blue, 0.5)));
        assert!(close(g.at(own, 0.75), blue.mix(&white, 0.5)));
        // Clamped outside 0..1.
        assert!(close(g.at(own, 2.0), white));
        // Mixed in linear: the half-way red–blue is 0.5 linear, not 0.5 sRGB.
        assert!((g.at(own, 0.25).red - 0.5).abs() < 1e-6);
    }

    #[test]
    fn the_own_stop_is_the_particles_colour() {
        let g = ColorOverLife::fade_to(Color::BLACK);
        let own = LinearRgba::new(0.2, 0.4, 0.8, 1.0);
        assert!(close(g.at(own, 0.0), own));
        assert!(close(g.at(own, 0.5), own * 0.5 + LinearRgba::BLACK * 0.5));
        assert!(close(g.at(own, 1.0), LinearRgba::BLACK));
    }

    #[test]
    fn one_stop_is_a_constant_and_bad_stops_are_refused_by_field() {
        let c = OpacityOverLife::new([(0.3, 0.7)]).unwrap();
        assert_eq!((c.at(0.0), c.at(1.0)), (0.7, 0.7));
        let s = SizeOverLife::new([(0.0, 1.0), (1.0, 3.0)]).unwrap();
        assert_eq!(s.at(0.5), 2.0);
        let none: [(f32, f32); 0] = [];
        let errors = [
            OpacityOverLife::new(none).unwrap_err(),
            OpacityOverLife::new([(1.5, 1.0)]).unwrap_err(),
            SizeOverLife::new([(0.0, -1.0)]).unwrap_err(),
            ColorOverLife::new([(0.0, Color::srgb(f32::NAN, 0.0, 0.0))]).unwrap_err(),
            OpacityOverLife::new([(0.5, 1.0), (0.5, 0.0)]).unwrap_err(),
        ];
        let text: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
        assert!(text[0].contains("OpacityOverLife") && text[0].contains("no stop"));
        assert!(text[1].contains("OpacityOverLife") && text[1].contains("1.5"));
        assert!(text[2].contains("SizeOverLife") && text[2].contains("-1"));
        assert!(text[3].contains("ColorOverLife") && text[3].contains("NaN"));
        assert!(text[4].contains("one time"), "{}", text[4]);
    }
}
