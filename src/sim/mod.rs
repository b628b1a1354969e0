//! The simulation: particle pools, particle systems and their behaviour, emitters, integration,
//! the system registry and the state hash. Knows nothing of rendering or
//! detection.

mod burst;
mod cell_keys;
mod deposit;
mod ease;
mod emitter;
mod field_aging;
mod field_push;
mod hash;
mod integrate;
mod look;
mod over_life;
mod pool;
mod preset;
pub mod presets;
mod registry;
mod system;
mod template;
mod units;

pub use burst::{BurstQueue, IpsBurst, IpsCommandsExt};
pub use cell_keys::CellKeying;
pub use deposit::{FieldDeposit, FieldDeposits};
#[cfg(any(test, feature = "testing"))]
pub(crate) use ease::ease_of_words;
pub use ease::{MAX_EASE_STEPS, ease_words, every_ease};
pub(crate) use ease::{sample_eased, validate_all};
pub use emitter::{
    EmitDirection, EmitsInto, Emitter, EmitterShape, Emitters, OneShot, SimulationSpace,
};
pub(crate) use emitter::{despawn_spent, emit_particles};
pub use field_aging::{FieldAging, FieldAgings};
pub use field_push::{FieldPush, FieldPushes};
pub use hash::{state_hash, state_hash_hex};
pub use integrate::{Motion, integrate_pool};
pub use look::{
    LIQUID_RENDER_LAYER, ParticleBlend, ParticleLayer, ParticleLiquid, ParticleRibbon,
    ParticleRotation, ParticleTexture,
};
pub use over_life::{ColorOverLife, LifeColor, MAX_STOPS, OpacityOverLife, SizeOverLife};
#[cfg(test)]
pub(crate) use pool::emitter_strand;
#[cfg(test)]
pub(crate) use pool::max_of;
pub use pool::{
    AnchorMove, DeathCause, LifeEvent, MAX_ANCHORS, OverflowPolicy, Particle, ParticlePool,
    PoolCounters, Pose, SpawnOrderScratch, SpawnResult,
};
pub(crate) use pool::{NO_STRAND, PoolScratch, parent_strand};
pub use preset::Preset;
pub(crate) use registry::update_registry;
pub use registry::{ParticleSystemRegistry, RegistryEntry};

pub use system::{Acceleration, CarriedByWind, Drag, EdgeBehavior, ParticleSystem};
pub use template::{ColorDist, ParticleTemplate, UniformF32, from_rgba8, to_rgba8};
pub use units::check_scale;

use bevy::ecs::schedule::InternedScheduleLabel;
use bevy::prelude::*;

use crate::fields::FieldSystems;
use crate::schedule::IpsSystems;

/// Registers the simulation systems: the registry refresh and emission in `Emit`, integration in
/// `Integrate`.
pub(crate) struct SimPlugin {
    /// The schedule the simulation runs in.
    pub schedule: InternedScheduleLabel,
}

impl Plugin for SimPlugin {
    fn build(&self, app: &mut App) {
        let config = app
            .world()
            .get_resource::<crate::config::IpsConfig>()
            .cloned()
            .unwrap_or_default();
        app.insert_resource(crate::config::LastGoodConfig(config))
            .init_resource::<ParticleSystemRegistry>()
            .init_resource::<CellKeying>()
            .init_resource::<BurstQueue>()
            .register_type::<OneShot>()
            .register_type::<ParticleLayer>()
            .register_type::<ParticleBlend>()
            .register_type::<ParticleTexture>()
            .register_type::<ParticleRotation>()
            .register_type::<ParticleLiquid>()
            .register_type::<ParticleRibbon>()
            .register_type::<ColorOverLife>()
            .register_type::<OpacityOverLife>()
            .register_type::<SizeOverLife>()
            .register_type::<crate::config::BoundsFollow>()
            .register_type::<ParticleSystem>()
            .register_type::<Emitter>()
            .register_type::<ParticleTemplate>()
            .register_type::<Acceleration>()
            .register_type::<Drag>()
            .register_type::<FieldDeposits>()
            .register_type::<FieldAgings>()
            .register_type::<FieldPushes>()
            .register_type::<CarriedByWind>()
            .register_type::<EdgeBehavior>()
            .add_systems(
                self.schedule,
                (
                    (
                        crate::config::follow_bounds,
                        crate::config::guard_config,
                        registry::update_registry,
                        pool::keep_ribbon_strands,
                        emitter::emit_particles,
                        burst::emit_bursts,
                        emitter::despawn_spent,
                    )
                        .chain()
                        .in_set(IpsSystems::Emit),
                    (
                        field_aging::age_in_fields,
                        field_push::push_by_fields,
                        integrate::integrate_particles,
                    )
                        .chain()
                        .in_set(IpsSystems::Integrate)
                        // The particles read the fields where this tick's bounds put them.
                        .after(FieldSystems::Block)
                        .before(FieldSystems::Deposit),
                    deposit::deposit_into_fields.in_set(FieldSystems::Deposit),
                ),
            )
            .add_systems(
                PostUpdate,
                emitter::draw_local_anchors.after(bevy::transform::TransformSystems::Propagate),
            );
    }
}
