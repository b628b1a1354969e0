//! Reactions: rules as data ([`ReactionRule`] in [`ReactionRules`]), the [`ReactionBuffer`] every
//! rule writes into during `Interact`, and its application in `Apply`.
//!
//! # Writing a rule as a system
//! A game's own rule is an ordinary Bevy system in [`RuleSystems`], in
//! [`IpsSchedule`](crate::schedule::IpsSchedule) (inside [`IpsSystems::Interact`]). It reads
//! the [`ContactSet`](crate::detect::ContactSet) (ask for a pair with
//! [`ContactRequests::add`](crate::detect::ContactRequests::add)) or the
//! [`ParticleGrid`](crate::detect::ParticleGrid)'s counts, and the pools, and writes into the
//! [`ReactionBuffer`]; nothing changes until `Apply`, so it sees the same state as every
//! other rule:
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_ips::prelude::*;
//! use bevy_ips::detect::{ContactRequests, ContactSet};
//! use bevy_ips::rules::{ReactionBuffer, RuleSystems};
//! use bevy_ips::sim::ParticleSystemRegistry;
//!
//! /// Rain puts out fire, but only below y = 0.
//! fn rain_douses_low_fire(
//!     registry: Res<ParticleSystemRegistry>,
//!     contacts: Res<ContactSet>,
//!     pools: Query<&ParticlePool>,
//!     mut buffer: ResMut<ReactionBuffer>,
//! ) {
//!     let (Some(fire), Some(rain)) = (registry.index_of("fire"), registry.index_of("rain")) else {
//!         return;
//!     };
//!     let Some(pairs) = contacts.between(fire, rain) else { return };
//!     let fire_pool = pools.get(registry.entity(fire)).unwrap();
//!     let rule = buffer.rule("rain douses low fire");
//!     for (f, _) in pairs {
//!         if fire_pool.positions()[f as usize].y < 0.0 {
//!             buffer.kill(fire, f, rule);
//!         }
//!     }
//! }
//!
//! let mut app = App::new();
//! app.add_plugins((MinimalPlugins, IpsPlugin::default()))
//!     .add_systems(IpsSchedule, rain_douses_low_fire.in_set(RuleSystems));
//! app.world_mut().resource_mut::<ContactRequests>().add("fire", "rain");
//! ```

mod apply;
mod buffer;
mod builtin;
mod checks;
pub mod colliders;
mod counts;
mod draws;
pub mod forces;
mod hits;
mod matching;
mod notify;
mod owned;
mod probability;
mod ranked;
mod rate_curve;
mod reaction;
mod release;
pub mod spawns;
mod trigger;

pub use buffer::{FreeSpawn, Reaction, ReactionBuffer, ReactionEffect, RuleId};

pub(crate) use counts::scratch_bytes;
pub use counts::{ReactionCounts, RuleStats, TransformStats};
pub use notify::{IpsReaction, IpsReactionEvent};
pub use owned::{CheckedRule, OwnedRules};
pub use ranked::ReactionRules;
pub use rate_curve::RateCurve;
pub use reaction::{LifeLoss, Outcome, ReactionRule};
pub use release::FieldRelease;
pub use trigger::{
    Kernel, KernelTap, MAX_KERNEL_OFFSET, MAX_KERNEL_TAPS, MAX_PARTNERS, THESIS_HZ, Trigger,
};

use bevy::ecs::schedule::InternedScheduleLabel;
use bevy::prelude::*;

use crate::fields::FieldSystems;
pub use crate::schedule::RuleSystems;
use crate::schedule::{ApplySystems, IpsSystems};

/// Registers the rules, the buffer, and their application.
pub(crate) struct RulesPlugin {
    /// The schedule the simulation runs in.
    pub schedule: InternedScheduleLabel,
}

impl Plugin for RulesPlugin {
    fn build(&self, app: &mut App) {
        forces::build(app, self.schedule);
        spawns::build(app, self.schedule);
        app.init_resource::<ReactionRules>()
            .init_resource::<ReactionCounts>()
            .init_resource::<ReactionBuffer>()
            .init_resource::<builtin::RuleScratch>()
            .init_resource::<apply::ApplyScratch>()
            .init_resource::<colliders::ColliderRules>()
            .init_resource::<colliders::ColliderContacts>()
            .register_type::<colliders::IpsCollider>()
            .add_message::<IpsReaction>()
            .add_message::<colliders::IpsColliderHit>()
            .add_systems(
                self.schedule,
                (
                    builtin::prepare_rules.in_set(IpsSystems::BuildGrid),
                    builtin::run_builtin_rules.in_set(RuleSystems),
                    colliders::run_collider_rules.in_set(RuleSystems),
                    colliders::block_fields.in_set(FieldSystems::Block),
                    (
                        colliders::apply_collider_moves,
                        apply::apply_reactions,
                        notify::tell_reactions,
                    )
                        .chain()
                        .in_set(ApplySystems::Reactions),
                ),
            );
    }
}
