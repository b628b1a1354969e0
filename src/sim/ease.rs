//! Eases between the stops of a curve over life: each of `bevy_math`'s [`EaseFunction`]s
//! (every variant of 0.19, parameters included), checked, sampled on the CPU by `bevy_math`
//! itself, and written for the shader as two words.

use bevy::math::curve::Curve;
use bevy::math::curve::cores::{InterpolationDatum, UnevenCore, uneven_interp};
use bevy::math::curve::easing::{EaseFunction, JumpAt};

use crate::error::{IpsError, at_most, finite};

/// The most steps an [`EaseFunction::Steps`] may take (the shader holds the count as an f32).
pub const MAX_EASE_STEPS: usize = 1 << 20;

/// Checks an ease: one the shader has, `Steps` at most [`MAX_EASE_STEPS`], `Elastic`'s omega
/// finite and not 0.
pub(crate) fn validate(field: &'static str, ease: &EaseFunction) -> Result<(), IpsError> {
    if ease_words(ease).is_none() {
        return Err(IpsError::Unsupported {
            field,
            reason: "has an ease the particle shader does not have",
        });
    }
    match *ease {
        EaseFunction::Steps(n, _) => at_most(field, n as f64, MAX_EASE_STEPS as f64),
        EaseFunction::Elastic(omega) => {
            finite(field, omega as f64)?;
            if omega == 0.0 {
                return Err(IpsError::Unsupported {
                    field,
                    reason: "has an Elastic ease with omega 0 (it divides by omega)",
                });
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

/// Checks a curve's eases against its number of `stops`: none (every way between two stops
/// straight), or one for each way between two stops, each valid.
pub(crate) fn validate_all(
    field: &'static str,
    eases: &[EaseFunction],
    stops: usize,
) -> Result<(), IpsError> {
    if !eases.is_empty() && eases.len() + 1 != stops {
        return Err(IpsError::Unsupported {
            field,
            reason: "has eases only when it has one for each way between two stops (one fewer than its stops)",
        });
    }
    eases.iter().try_for_each(|e| validate(field, e))
}

/// `core` at `t`, clamped to its end stops, each way between two stops shaped by its ease
/// (from `eases`; straight where there are none).
pub(crate) fn sample_eased<T: Clone>(
    core: &UnevenCore<T>,
    eases: &[EaseFunction],
    t: f32,
    mix: impl Fn(&T, &T, f32) -> T,
) -> T {
    match uneven_interp(&core.times, t) {
        InterpolationDatum::Exact(i)
        | InterpolationDatum::LeftTail(i)
        | InterpolationDatum::RightTail(i) => core.samples[i].clone(),
        InterpolationDatum::Between(i, j, f) => {
            let f = eases.get(i).map_or(f, |e| e.sample_clamped(f));
            mix(&core.samples[i], &core.samples[j], f)
        }
    }
}

/// An ease as the crate's shader library `bevy_ips::ease` reads it (its WGSL function
/// `ease(kind, param, t)`, which a game's own shader can import too): its kind (the variant's
/// place in [`EaseFunction`], and for `Steps` its [`JumpAt`] from bit 8) and its parameter (the
/// step count or omega, f32 bits); `None` for a variant newer than the shader.
pub fn ease_words(ease: &EaseFunction) -> Option<[u32; 2]> {
    use EaseFunction as E;
    let kind = |k: u32| Some([k, 0]);
    match *ease {
        E::Steps(n, jump) => {
            let at = match jump {
                JumpAt::Start => 0,
                JumpAt::End => 1,
                JumpAt::None => 2,
                JumpAt::Both => 3,
            };
            Some([37 | (at << 8), (n as f32).to_bits()])
        }
        E::Elastic(omega) => Some([38, omega.to_bits()]),
        ref e => PLAIN
            .iter()
            .position(|p| p == e)
            .and_then(|k| kind(k as u32)),
    }
}

/// The eases without parameters, in `EaseFunction`'s order: the shader's kinds 0 to 36.
const PLAIN: [EaseFunction; 37] = {
    use EaseFunction as E;
    [
        E::Linear,
        E::QuadraticIn,
        E::QuadraticOut,
        E::QuadraticInOut,
        E::CubicIn,
        E::CubicOut,
        E::CubicInOut,
        E::QuarticIn,
        E::QuarticOut,
        E::QuarticInOut,
        E::QuinticIn,
        E::QuinticOut,
        E::QuinticInOut,
        E::SmoothStepIn,
        E::SmoothStepOut,
        E::SmoothStep,
        E::SmootherStepIn,
        E::SmootherStepOut,
        E::SmootherStep,
        E::SineIn,
        E::SineOut,
        E::SineInOut,
        E::CircularIn,
        E::CircularOut,
        E::CircularInOut,
        E::ExponentialIn,
        E::ExponentialOut,
        E::ExponentialInOut,
        E::ElasticIn,
        E::ElasticOut,
        E::ElasticInOut,
        E::BackIn,
        E::BackOut,
        E::BackInOut,
        E::BounceIn,
        E::BounceOut,
        E::BounceInOut,
    ]
};

/// The ease whose shader words are `words` (the inverse of [`ease_words`]; linear for words
/// it never writes).
#[cfg(any(test, feature = "testing"))]
pub(crate) fn ease_of_words(words: [u32; 2]) -> EaseFunction {
    let param = f32::from_bits(words[1]);
    match words[0] & 0xff {
        37 => {
            let jump = match (words[0] >> 8) & 0xff {
                0 => JumpAt::Start,
                1 => JumpAt::End,
                2 => JumpAt::None,
                _ => JumpAt::Both,
            };
            EaseFunction::Steps(param as usize, jump)
        }
        38 => EaseFunction::Elastic(param),
        k => PLAIN
            .get(k as usize)
            .copied()
            .unwrap_or(EaseFunction::Linear),
    }
}

/// Every variant of [`EaseFunction`] in `bevy_math` 0.19, with parameters for the two that take
/// them (`Steps` with each [`JumpAt`]): what the tests walk.
pub fn every_ease() -> Vec<EaseFunction> {
    let mut all = PLAIN.to_vec();
    for jump in [JumpAt::Start, JumpAt::End, JumpAt::None, JumpAt::Both] {
        all.push(EaseFunction::Steps(4, jump));
    }
    all.push(EaseFunction::Elastic(12.0));
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_ease_has_its_own_words_and_comes_back_from_them() {
        let all = every_ease();
        assert_eq!(all.len(), 42);
        let words: Vec<[u32; 2]> = all.iter().map(|e| ease_words(e).unwrap()).collect();
        for (k, w) in words.iter().enumerate() {
            assert!(!words[..k].contains(w), "{:?} shares its words", all[k]);
            assert_eq!(ease_of_words(*w), all[k]);
        }
    }

    #[test]
    fn eases_shape_the_way_between_stops_and_bad_ones_are_refused() {
        let core = UnevenCore::new([(0.0, 0.0f32), (0.5, 1.0), (1.0, 3.0)]).unwrap();
        let lerp = |a: &f32, b: &f32, f: f32| a + (b - a) * f;
        let eases = [EaseFunction::QuadraticIn, EaseFunction::Linear];
        assert_eq!(sample_eased(&core, &eases, 0.25, lerp), 0.25);
        assert_eq!(sample_eased(&core, &eases, 0.75, lerp), 2.0);
        assert_eq!(sample_eased(&core, &[], 0.25, lerp), 0.5);
        assert_eq!(sample_eased(&core, &eases, 2.0, lerp), 3.0);
        let e = validate_all("SizeOverLife", &eases[..1], 3).unwrap_err();
        assert!(e.to_string().contains("SizeOverLife"), "{e}");
        let e = validate("OpacityOverLife", &EaseFunction::Elastic(f32::NAN)).unwrap_err();
        assert!(e.to_string().contains("NaN"), "{e}");
        assert!(validate("x", &EaseFunction::Elastic(0.0)).is_err());
        assert!(validate("x", &EaseFunction::Steps(MAX_EASE_STEPS + 1, JumpAt::End)).is_err());
    }
}
