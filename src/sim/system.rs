//! The particle-system entity: [`ParticleSystem`] and the per-system behaviour components.

use std::borrow::Cow;

use bevy::prelude::*;

use crate::error::{IpsError, finite, non_negative};

use super::look::{ParticleBlend, ParticleTexture};
use super::pool::ParticlePool;
use super::template::ParticleTemplate;

/// Marks an entity as one particle system. Its particles live in the [`ParticlePool`] beside it;
/// its behaviour comes from the other components here ([`Acceleration`], [`Drag`],
/// [`ColorOverLife`](super::ColorOverLife), [`EdgeBehavior`], [`ParticleTexture`],
/// [`ParticleBlend`]) and its spawn distributions from its
/// [`ParticleTemplate`]. Emitters feed it through [`EmitsInto`](crate::sim::EmitsInto).
///
/// The name must be unique: reaction rules name systems.
#[derive(Component, Debug, Clone, PartialEq, Eq, Reflect)]
#[require(
    ParticlePool,
    ParticleTemplate,
    EdgeBehavior,
    ParticleTexture,
    ParticleBlend
)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
#[reflect(Component)]
pub struct ParticleSystem {
    /// Unique name, used by rules, statistics and the panel.
    pub name: Cow<'static, str>,
    /// Systems with a lower draw order are drawn first (behind the others). Ties are broken by
    /// name.
    #[cfg_attr(feature = "effects", serde(default))]
    pub draw_order: i32,
}

impl ParticleSystem {
    /// A system called `name`, drawn at order 0.
    pub fn new(name: impl Into<Cow<'static, str>>) -> Self {
        Self {
            name: name.into(),
            draw_order: 0,
        }
    }

    /// Sets the draw order (builder style).
    pub fn with_draw_order(mut self, draw_order: i32) -> Self {
        self.draw_order = draw_order;
        self
    }
}

/// Constant acceleration (e.g. gravity) in world units per second squared.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
#[reflect(Component)]
pub struct Acceleration(pub Vec2);

impl Acceleration {
    /// Checks that both components are finite.
    pub fn validate(&self) -> Result<(), IpsError> {
        finite("Acceleration.x", self.0.x as f64)?;
        finite("Acceleration.y", self.0.y as f64)
    }
}

/// Velocity drag whose coefficient depends on age: `dv = -v * k * dt` with
/// `k = lerp(old, young, life / lifetime)` per axis.
///
/// The thesis fire, `dv.x = -v.x * (3 - remaining/lifetime) * dt`, is `young = (2, 0)`,
/// `old = (3, 0)`.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
#[reflect(Component)]
pub struct Drag {
    /// Coefficient per axis for a newborn particle (per second).
    pub young: Vec2,
    /// Coefficient per axis for a particle at the end of its life (per second).
    pub old: Vec2,
}

impl Drag {
    /// Checks that every coefficient is finite and `>= 0` (a negative drag would make
    /// velocities grow without bound).
    pub fn validate(&self) -> Result<(), IpsError> {
        let fields = [
            ("Drag::young.x", self.young.x),
            ("Drag::young.y", self.young.y),
            ("Drag::old.x", self.old.x),
            ("Drag::old.y", self.old.y),
        ];
        fields
            .into_iter()
            .try_for_each(|(field, v)| non_negative(field, v))
    }
}

/// Marks a particle system whose [`Drag`] pulls its particles toward the air's velocity (the
/// fields' wind, [`Fields::wind`](crate::fields::Fields::wind)) instead of toward rest: the
/// wind carries them, as it carries smoke. Without a `Drag` it does nothing.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[reflect(Component)]
pub struct CarriedByWind;

/// What happens to a particle whose centre leaves the world bounds.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
#[reflect(Component)]
pub enum EdgeBehavior {
    /// It dies (counted as [`DeathCause::Bounds`](crate::sim::DeathCause::Bounds)). The thesis's
    /// behaviour, and the default.
    #[default]
    Die,
    /// It is reflected back inside, its velocity component mirrored.
    Bounce,
    /// It re-enters from the opposite edge. Contacts are not detected across the seam (no
    /// method wraps its search), so an effect refuses `Wrap` on a system of a contact rule;
    /// probabilistic triggers and colliders are unaffected.
    Wrap,
    /// It never dies at an edge: it lives on outside the bounds until its lifetime ends. The
    /// grid counts a particle outside in the nearest border cell, so many particles far outside
    /// crowd the border cells: their contacts are still exact, but cost more there (and a
    /// probabilistic rule sees them as in that cell).
    Keep,
    /// It stays at the edge: put back on it, its outward velocity removed. The world's edges
    /// are then the walls of a box that liquids fill and sand piles in; a system in a force rule
    /// also meets them as walls in the force pass (its pressure and friction act there).
    Stop,
}

impl EdgeBehavior {
    /// Every behaviour, for pickers.
    pub const ALL: [EdgeBehavior; 5] = [
        EdgeBehavior::Die,
        EdgeBehavior::Bounce,
        EdgeBehavior::Wrap,
        EdgeBehavior::Keep,
        EdgeBehavior::Stop,
    ];

    /// A short lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            EdgeBehavior::Die => "die",
            EdgeBehavior::Bounce => "bounce",
            EdgeBehavior::Wrap => "wrap",
            EdgeBehavior::Keep => "keep",
            EdgeBehavior::Stop => "stop",
        }
    }
}
