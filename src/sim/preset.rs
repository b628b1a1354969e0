//! [`Preset`]: a particle system ready to spawn (the system entity's components and one
//! emitter), with builder methods; the thesis's own presets are in [`presets`](super::presets).

use bevy::prelude::*;

use super::deposit::{FieldDeposit, FieldDeposits};
use super::emitter::{EmitsInto, Emitter};
use super::field_aging::{FieldAging, FieldAgings};
use super::field_push::{FieldPush, FieldPushes};
use super::look::{
    ParticleBlend, ParticleLayer, ParticleLiquid, ParticleRibbon, ParticleRotation, ParticleTexture,
};
use super::over_life::{ColorOverLife, OpacityOverLife, SizeOverLife};
use super::pool::{OverflowPolicy, ParticlePool};
use super::system::{Acceleration, CarriedByWind, Drag, EdgeBehavior, ParticleSystem};
use super::template::{ColorDist, ParticleTemplate};
use crate::error::IpsError;

/// A particle system ready to spawn: the system entity's components and, optionally, one emitter.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct Preset {
    /// Name and draw order.
    pub system: ParticleSystem,
    /// Pool capacity.
    pub capacity: usize,
    /// What a full pool does.
    pub overflow: OverflowPolicy,
    /// Spawn distributions.
    pub template: ParticleTemplate,
    /// Constant acceleration, if any.
    pub acceleration: Option<Acceleration>,
    /// Drag, if any.
    pub drag: Option<Drag>,
    /// Colour over life, if any (else the particle's own colour).
    pub color_over_life: Option<ColorOverLife>,
    /// Opacity over life, if any (else the thesis's `life / lifetime`).
    pub opacity_over_life: Option<OpacityOverLife>,
    /// Drawn size over life, if any (else the particle's size).
    pub size_over_life: Option<SizeOverLife>,
    /// Behaviour at the world edge.
    pub edge: EdgeBehavior,
    /// Alpha-mask texture.
    pub texture: ParticleTexture,
    /// How it blends with what is behind it.
    pub blend: ParticleBlend,
    /// The drawing layer (`None`: z = 0 with the others).
    pub layer: Option<ParticleLayer>,
    /// Rotation when drawn (`None`: upright).
    pub rotation: Option<ParticleRotation>,
    /// Drawn as a liquid's continuous surface (`None`: as particles).
    #[cfg_attr(feature = "effects", serde(skip_serializing_if = "Option::is_none"))]
    pub liquid: Option<ParticleLiquid>,
    /// Drawn as ribbons (`None`: as particles).
    #[cfg_attr(feature = "effects", serde(skip_serializing_if = "Option::is_none"))]
    pub ribbon: Option<ParticleRibbon>,
    /// An emitter and its position, if any.
    pub emitter: Option<(Emitter, Vec2)>,
    /// Whether its drag pulls toward the wind ([`CarriedByWind`]).
    #[cfg_attr(
        feature = "effects",
        serde(skip_serializing_if = "core::ops::Not::not")
    )]
    pub carried_by_wind: bool,
    /// The fields its particles deposit into ([`FieldDeposits`]).
    #[cfg_attr(feature = "effects", serde(skip_serializing_if = "Vec::is_empty"))]
    pub deposits: Vec<FieldDeposit>,
    /// The fields its particles wear away in ([`FieldAgings`]).
    #[cfg_attr(feature = "effects", serde(skip_serializing_if = "Vec::is_empty"))]
    pub ages_in: Vec<FieldAging>,
    /// The fields that push its particles down their gradient ([`FieldPushes`]).
    #[cfg_attr(feature = "effects", serde(skip_serializing_if = "Vec::is_empty"))]
    pub pushed_by: Vec<FieldPush>,
}

/// A system called "particles" with a pool of 1000 and everything else as [`Preset::new`] sets
/// it: what an effect file's system starts from before its fields are read.
impl Default for Preset {
    fn default() -> Self {
        Self::new("particles", 1000)
    }
}

impl Preset {
    /// A bare system called `name` with a pool of `capacity`, default template and no emitter.
    pub fn new(name: impl Into<std::borrow::Cow<'static, str>>, capacity: usize) -> Self {
        Self {
            system: ParticleSystem::new(name),
            capacity,
            overflow: OverflowPolicy::DropNew,
            template: ParticleTemplate::default(),
            acceleration: None,
            drag: None,
            color_over_life: None,
            opacity_over_life: None,
            size_over_life: None,
            edge: EdgeBehavior::Die,
            texture: ParticleTexture::SoftCircle,
            blend: ParticleBlend::Alpha,
            layer: None,
            rotation: None,
            liquid: None,
            ribbon: None,
            emitter: None,
            carried_by_wind: false,
            deposits: Vec::new(),
            ages_in: Vec::new(),
            pushed_by: Vec::new(),
        }
    }

    /// Each live particle adds `per_second` to field `field` every second (builder style; see
    /// [`FieldDeposit`]).
    pub fn with_deposit(mut self, field: impl Into<String>, per_second: f32) -> Self {
        self.deposits.push(FieldDeposit::new(field, per_second));
        self
    }

    /// Its particles lose `per_unit` seconds of life a second for each unit of field `field`
    /// above `above` (builder style; see [`FieldAging`]).
    pub fn ages_in(mut self, field: impl Into<String>, above: f32, per_unit: f32) -> Self {
        self.ages_in.push(FieldAging::new(field, above, per_unit));
        self
    }

    /// Its particles accelerate at `−strength · ∇field` down field `field`'s gradient (builder
    /// style; see [`FieldPush`]).
    pub fn pushed_by(mut self, field: impl Into<String>, strength: f32) -> Self {
        self.pushed_by.push(FieldPush::new(field, strength));
        self
    }

    /// Draws the system at `z` among the game's 2D items ([`ParticleLayer`], builder style).
    pub fn with_z(mut self, z: f32) -> Self {
        self.layer = Some(ParticleLayer { z });
        self
    }

    /// Draws the system with `blend` (e.g. [`ParticleBlend::Additive`] for fire that glows).
    pub fn with_blend(mut self, blend: ParticleBlend) -> Self {
        self.blend = blend;
        self
    }

    /// Draws the system as ribbons ([`ParticleRibbon`], builder style).
    pub fn with_ribbon(mut self, ribbon: ParticleRibbon) -> Self {
        self.ribbon = Some(ribbon);
        self
    }

    /// Draws the system as a liquid's surface ([`ParticleLiquid`], builder style).
    pub fn with_liquid(mut self, liquid: ParticleLiquid) -> Self {
        self.liquid = Some(liquid);
        self
    }

    /// Sets the pool capacity.
    pub fn with_capacity(mut self, capacity: usize) -> Self {
        self.capacity = capacity;
        self
    }

    /// Sets the emitter's rate (no effect without an emitter).
    pub fn with_rate(mut self, rate: f32) -> Self {
        if let Some((e, _)) = &mut self.emitter {
            e.rate = rate;
        }
        self
    }

    /// Moves the emitter to `position`.
    pub fn at(mut self, position: Vec2) -> Self {
        if let Some((_, p)) = &mut self.emitter {
            *p = position;
        }
        self
    }

    /// Renames the system.
    pub fn named(mut self, name: impl Into<std::borrow::Cow<'static, str>>) -> Self {
        self.system.name = name.into();
        self
    }

    /// Sets the draw order.
    pub fn with_draw_order(mut self, order: i32) -> Self {
        self.system.draw_order = order;
        self
    }

    /// Sets the particles' own colour (fixed).
    pub fn with_color(mut self, color: impl Into<Color>) -> Self {
        self.template.color = ColorDist::Fixed(color.into());
        self
    }

    /// Sets the edge behaviour.
    pub fn with_edge(mut self, edge: EdgeBehavior) -> Self {
        self.edge = edge;
        self
    }

    /// Sets the overflow policy.
    pub fn with_overflow(mut self, overflow: OverflowPolicy) -> Self {
        self.overflow = overflow;
        self
    }

    /// Spawns the system (and its emitter, tied to it by [`EmitsInto`]); returns the system
    /// entity.
    ///
    /// # Panics
    /// If the preset is invalid (see [`try_spawn`](Self::try_spawn)); the message says why.
    pub fn spawn(self, commands: &mut Commands) -> Entity {
        let name = self.system.name.clone();
        self.try_spawn(commands)
            .unwrap_or_else(|e| panic!("{e} (preset '{name}')"))
    }

    /// Checks everything but the pool's memory: the capacity, the template, the forces and the
    /// emitter.
    pub fn validate(&self) -> Result<(), IpsError> {
        crate::error::positive("ParticlePool::capacity", self.capacity as f64)?;
        crate::error::at_most(
            "ParticlePool::capacity",
            self.capacity as f64,
            ParticlePool::MAX_CAPACITY as f64,
        )?;
        self.template.validate()?;
        if let Some(a) = &self.acceleration {
            a.validate()?;
        }
        if let Some(d) = &self.drag {
            d.validate()?;
        }
        if let Some(r) = &self.rotation {
            r.validate()?;
        }
        if let Some(l) = &self.liquid {
            l.validate()?;
        }
        if let Some(r) = &self.ribbon {
            r.validate()?;
        }
        if let Some(z) = self.layer {
            crate::error::finite("ParticleLayer::z", z.z as f64)?;
        }
        for d in &self.deposits {
            d.validate()?;
        }
        for a in &self.ages_in {
            a.validate()?;
        }
        for p in &self.pushed_by {
            p.validate()?;
        }
        if let Some((e, pos)) = &self.emitter {
            e.validate()?;
            crate::error::finite("Preset::emitter position", pos.x as f64)?;
            crate::error::finite("Preset::emitter position", pos.y as f64)?;
        }
        Ok(())
    }

    /// Reserves the pool, or the reason it cannot be made (checked by [`validate`] first).
    ///
    /// [`validate`]: Self::validate
    pub fn build_pool(&self) -> Result<ParticlePool, IpsError> {
        self.validate()?;
        ParticlePool::try_new(self.capacity, self.overflow)
    }

    /// [`spawn`](Self::spawn), or an error (nothing spawned) if the preset is invalid or its pool
    /// cannot be reserved.
    pub fn try_spawn(self, commands: &mut Commands) -> Result<Entity, IpsError> {
        let pool = self.build_pool()?;
        Ok(self.spawn_with(pool, commands))
    }

    /// Spawns the system with a pool already made by [`build_pool`](Self::build_pool).
    pub fn spawn_with(self, pool: ParticlePool, commands: &mut Commands) -> Entity {
        let mut e = commands.spawn((
            self.system,
            pool,
            self.template,
            self.edge,
            self.texture,
            self.blend,
        ));
        if let Some(a) = self.acceleration {
            e.insert(a);
        }
        if let Some(d) = self.drag {
            e.insert(d);
        }
        if let Some(c) = self.color_over_life {
            e.insert(c);
        }
        if let Some(o) = self.opacity_over_life {
            e.insert(o);
        }
        if let Some(s) = self.size_over_life {
            e.insert(s);
        }
        if let Some(l) = self.layer {
            e.insert(l);
        }
        if let Some(r) = self.rotation {
            e.insert(r);
        }
        if let Some(l) = self.liquid {
            e.insert(l);
        }
        if let Some(r) = self.ribbon {
            e.insert(r);
        }
        if !self.deposits.is_empty() {
            e.insert(FieldDeposits(self.deposits));
        }
        if !self.ages_in.is_empty() {
            e.insert(FieldAgings(self.ages_in));
        }
        if !self.pushed_by.is_empty() {
            e.insert(FieldPushes(self.pushed_by));
        }
        if self.carried_by_wind {
            e.insert(CarriedByWind);
        }
        let id = e.id();
        if let Some((emitter, pos)) = self.emitter {
            commands.spawn((
                emitter,
                Transform::from_translation(pos.extend(0.0)),
                EmitsInto(id),
            ));
        }
        id
    }

    /// [`spawn`](Self::spawn) on a `World` directly.
    pub fn spawn_in(self, world: &mut World) -> Entity {
        let name = self.system.name.clone();
        let pool = self
            .build_pool()
            .unwrap_or_else(|e| panic!("{e} (preset '{name}')"));
        self.spawn_with_in(pool, world)
    }

    /// [`spawn_with`](Self::spawn_with) on a `World` directly.
    pub fn spawn_with_in(self, pool: ParticlePool, world: &mut World) -> Entity {
        let mut queue = bevy::ecs::world::CommandQueue::default();
        let id = {
            let mut commands = Commands::new(&mut queue, world);
            self.spawn_with(pool, &mut commands)
        };
        queue.apply(world);
        id
    }
}
