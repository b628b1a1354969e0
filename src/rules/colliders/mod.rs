//! Game entities in the chemistry: an [`IpsCollider`] (a circle or a rotated rectangle at the
//! entity's `GlobalTransform`) that [`ColliderRule`]s name by group, with outcomes for the
//! particle (die, turn into another system, lose life, bounce, stop) and a message or an event
//! on the entity for the game. Contacts are exact and found through the particle grid: each
//! collider is listed in the cells its box (widened by the particles' largest radius) covers,
//! and each particle tests only the colliders of its own cell, so many colliders cost little.

mod block;
mod rule;
mod run;
mod shape;

pub(crate) use block::block_fields;
pub use rule::{ColliderOutcome, ColliderRule, ColliderRules};
pub use run::{ColliderContacts, IpsColliderHit, IpsColliderHitEvent};
pub(crate) use run::{apply_collider_moves, run_collider_rules};
pub(crate) use shape::Placed;
pub use shape::{ColliderShape, IpsCollider};
