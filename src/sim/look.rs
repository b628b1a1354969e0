//! How a system looks when drawn: its mask texture, its blend mode and its layer among the
//! game's 2D items. The simulation never reads these; the renderer does.

use bevy::prelude::*;

use super::template::UniformF32;
use crate::error::IpsError;
use crate::math::rng::CounterRng;

/// Declares [`ParticleTexture`] with its list in layer order: the enum, `ALL` and `layer()` come
/// from one list, so a new mask cannot get a layer that draws another one.
macro_rules! particle_textures {
    ($($(#[$doc:meta])* $variant:ident => $name:literal,)+) => {
        /// The alpha-mask texture a system's particles are drawn with (one layer of the
        /// renderer's texture array, so every system still draws in one batch).
        #[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Reflect)]
        #[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
        #[reflect(Component)]
        pub enum ParticleTexture {
            $($(#[$doc])* $variant,)+
        }

        impl ParticleTexture {
            /// Every texture, in layer order (the renderer builds its array from this list).
            pub const ALL: &'static [ParticleTexture] = &[$(ParticleTexture::$variant,)+];

            /// A short lower-case name.
            pub fn name(self) -> &'static str {
                match self {
                    $(ParticleTexture::$variant => $name,)+
                }
            }
        }
    };
}

particle_textures! {
    /// A soft round dot (fire, rain, steam, random), drawn procedurally (no texture read).
    #[default]
    SoftCircle => "soft circle",
    /// A six-armed snowflake (snow).
    Snowflake => "snowflake",
}

impl ParticleTexture {
    /// The texture-array layer of this texture: its place in [`ALL`](Self::ALL).
    pub fn layer(self) -> u32 {
        Self::ALL
            .iter()
            .position(|&t| t == self)
            .expect("ALL lists every variant (one macro makes both)") as u32
    }
}

/// How a system's particles combine with what is behind them. Alpha and additive systems share
/// one instanced draw (the renderer blends premultiplied colour, and additive is alpha 0), so
/// fire drawn as light costs no extra draw; a multiply system needs its own draw (another
/// blend state) wherever it sits among the others.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum ParticleBlend {
    /// Ordinary transparency: `colour · a + behind · (1 − a)`. The thesis's, and the default.
    #[default]
    Alpha,
    /// Light: `colour · a + behind` (fire, sparks, glows). Overlaps brighten.
    Additive,
    /// A tint: `behind · (1 − a + colour · a)` (smoke darkening, coloured glass).
    Multiply,
}

impl ParticleBlend {
    /// Every mode, for pickers.
    pub const ALL: [ParticleBlend; 3] = [
        ParticleBlend::Alpha,
        ParticleBlend::Additive,
        ParticleBlend::Multiply,
    ];

    /// A short lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            ParticleBlend::Alpha => "alpha",
            ParticleBlend::Additive => "additive",
            ParticleBlend::Multiply => "multiply",
        }
    }
}

/// Where a system is drawn among the game's 2D items: its particles are drawn at this z (plus
/// the renderer's base z), so rain can fall in front of a sprite and fire burn behind it. The
/// renderer issues one instanced draw per distinct layer in use (one in all when the systems
/// share one, as in every thesis scene); within a layer, systems draw in their draw order.
/// Without the component a system is at z = 0.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct ParticleLayer {
    /// The layer's z.
    pub z: f32,
}

/// Draws a system as a liquid: one continuous surface instead of separate dots. The
/// renderer adds each particle's soft disk (`spread` times its size across) into an offscreen
/// half-resolution target, weighted and coloured, and one full-screen pass then draws the sum
/// where it reaches `threshold`, in the particles' average colour, with a lighter rim at the
/// surface (2D metaballs). Systems with this component on the same [`ParticleLayer`] z share
/// one surface (and one offscreen pass); at most four such layers are drawn as liquids (a
/// fifth joins the fourth's pass). Everything else stays in the single batch, and an app
/// without a liquid system pays nothing. The simulation never reads it.
///
/// The offscreen target follows the first active `Camera2d` that draws to a window (lowest
/// `order`): its transform and projection. A camera of the game's on
/// [`LIQUID_RENDER_LAYER`] would see nothing of the game there.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct ParticleLiquid {
    /// The summed weight where the surface is (`> 0`, at most 4): a lone particle's disk peaks at 1,
    /// so below 1 a lone drop shows as a small round drop, above it only where drops gather.
    pub threshold: f32,
    /// The soft disk's width as a multiple of the particle's size (`> 0`, at most 6): wider joins drops
    /// further apart into one surface and rounds it more.
    pub spread: f32,
}

impl Default for ParticleLiquid {
    fn default() -> Self {
        Self {
            threshold: 0.6,
            spread: 2.5,
        }
    }
}

impl ParticleLiquid {
    /// Checks both values; the error names the field and the value.
    pub fn validate(&self) -> Result<(), IpsError> {
        let (t, s) = (self.threshold as f64, self.spread as f64);
        crate::error::positive("ParticleLiquid::threshold", t)?;
        crate::error::at_most("ParticleLiquid::threshold", t, 4.0)?;
        crate::error::positive("ParticleLiquid::spread", s)?;
        crate::error::at_most("ParticleLiquid::spread", s, 6.0)
    }
}

/// Draws a system as ribbons: the particles each emitter made (or, for a spawn rule's, each
/// particle that made them: a rocket's trail) joined in spawn order into one strip, never joining
/// two makers' particles and never a particle made by none (a reaction's product is drawn
/// joined to nothing). Each point of the strip is as wide as its particle is drawn (its size,
/// size over life) and has its colour (colour and opacity over life); the texture's u runs
/// across the strip and v along it, from the oldest end (0) to the newest (1); and each end
/// narrows to a point over `taper` of the strip's points. The system's ribbons are drawn in one
/// more draw (one per ribbon layer in use); an app without ribbons pays nothing. The simulation
/// never reads it, but the pool keeps each particle's maker (8 bytes a particle) while it is
/// there.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct ParticleRibbon {
    /// The share of a strip's points over which each end narrows to a point (`0..=0.5`; 0:
    /// square ends).
    pub taper: f32,
}

impl Default for ParticleRibbon {
    fn default() -> Self {
        Self { taper: 0.25 }
    }
}

impl ParticleRibbon {
    /// Checks the taper; the error names the field and the value.
    pub fn validate(&self) -> Result<(), IpsError> {
        crate::error::non_negative("ParticleRibbon::taper", self.taper)?;
        crate::error::at_most("ParticleRibbon::taper", self.taper as f64, 0.5)
    }
}

/// The render layer the liquid look's offscreen cameras draw ([`ParticleLiquid`]): nothing
/// else of a game should be on it.
pub const LIQUID_RENDER_LAYER: usize = 31;

/// Particles drawn turned: each starts at an angle drawn from `angle` and turns at a rate drawn
/// from `spin`. Both are drawn per particle from its spawn serial by a counter hash, so rotation
/// needs no memory in the pool, never touches the simulation's random streams (the state hash is
/// the same with or without it) and is the same on every run. Without this component particles
/// are drawn upright.
///
/// The angle is `angle + spin · age`, the age drawn as a half float (the renderer's 20-byte
/// instance), which holds the age in steps of up to 1/1024 of it: a particle that lives long
/// turns in steps of up to `spin · age / 1024` (0.25 s of spin from 256 s of age, 0.5 s from
/// 512 s). For particles that spin for minutes, prefer a slow spin or a shorter life.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct ParticleRotation {
    /// Angle at birth, radians counter-clockwise.
    pub angle: UniformF32,
    /// Turning rate, radians per second.
    pub spin: UniformF32,
}

impl ParticleRotation {
    /// Uniform random angles, turning at `spin` radians a second (`U(−spin, spin)`, so both
    /// ways).
    pub fn tumbling(spin: f32) -> Self {
        Self {
            angle: UniformF32::new(0.0, core::f32::consts::TAU),
            spin: UniformF32::symmetric(spin),
        }
    }

    /// Checks both ranges (finite, `min <= max`).
    pub fn validate(&self) -> Result<(), IpsError> {
        self.angle.validate("ParticleRotation::angle")?;
        self.spin.validate("ParticleRotation::spin")
    }

    /// The drawn angle, radians, of the particle with spawn serial `serial` at `age` seconds.
    /// The serial's low 16 bits pick the particle's angle and spin (the key the vertex shader
    /// gets, beside the particle's age fraction, in 4 bytes): 65,536 distinct tumbles.
    pub fn at(&self, serial: u32, age: f32) -> f32 {
        let key = serial & 0xffff;
        let pick = |r: &UniformF32, rng: &CounterRng| r.min + (r.max - r.min) * rng.uniform(key);
        pick(&self.angle, &ANGLES) + pick(&self.spin, &SPINS) * age
    }

    /// The counter draws of the angle and of the spin (for the vertex shader, which makes the
    /// same draws from the particle's key).
    #[cfg_attr(not(feature = "render"), allow(dead_code))]
    pub(crate) fn draws() -> [CounterRng; 2] {
        [ANGLES, SPINS]
    }
}

/// The key of the rotation draws (fixed: a particle's angle does not depend on the run's seed).
const ROTATION_KEY: u64 = 0x726f_7461_7469_6f6e;
const ANGLES: CounterRng = CounterRng::new(ROTATION_KEY, 0, 0);
const SPINS: CounterRng = CounterRng::new(ROTATION_KEY, 0, 1);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_texture_has_its_own_layer_in_list_order() {
        for (k, t) in ParticleTexture::ALL.iter().enumerate() {
            assert_eq!(t.layer(), k as u32, "{}", t.name());
        }
        assert_eq!(ParticleTexture::default().layer(), 0);
    }

    #[test]
    fn rotation_is_drawn_per_serial_within_its_ranges() {
        let r = ParticleRotation {
            angle: UniformF32::new(1.0, 2.0),
            spin: UniformF32::new(-3.0, 3.0),
        };
        let angles: Vec<f32> = (0..2000).map(|s| r.at(s, 0.0)).collect();
        assert!(angles.iter().all(|a| (1.0..2.0).contains(a)));
        let mean = angles.iter().sum::<f32>() / angles.len() as f32;
        // U(1, 2): mean 1.5, standard error 0.29/sqrt(2000) = 0.0065.
        assert!((mean - 1.5).abs() < 0.03, "mean {mean}");
        // The same serial, the same angle; it turns at a constant rate.
        assert_eq!(r.at(7, 0.0), angles[7]);
        let rate = r.at(7, 1.0) - r.at(7, 0.0);
        assert!((r.at(7, 2.0) - r.at(7, 0.0) - 2.0 * rate).abs() < 1e-5);
        assert!(rate.abs() <= 3.0);
    }
}
