//! How a system looks when drawn: its mask texture, its blend mode and its layer among the
//! game's 2D items. The simulation never reads these; the renderer does.

use bevy::prelude::*;

/// Declares [`ParticleTexture`] with its list in layer order: the enum, `ALL` and `layer()` come
/// from one list, so a new mask cannot get a layer that draws another one.
macro_rules! particle_textures {
    ($($(#[$doc:meta])* $variant:ident => $name:literal,)+) => {
        /// The alpha-mask texture a system's particles are drawn with (one layer of the
        /// renderer's texture array, so every system still draws in one batch).
        #[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Reflect)]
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
pub struct ParticleLayer {
    /// The layer's z.
    pub z: f32,
}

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
}
