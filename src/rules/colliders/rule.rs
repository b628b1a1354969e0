//! [`ColliderRule`]: what happens to a particle that touches a game entity's collider.

use bevy::prelude::*;

use crate::error::{IpsError, non_negative, positive};
use crate::rules::owned::{CheckedRule, OwnedRules};

/// What a particle that touches a collider does.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum ColliderOutcome {
    /// Nothing happens to it: the contact is only counted (and told, with `notify`).
    Detect,
    /// It dies (rain on a roof).
    Die,
    /// It dies and a particle of the named system appears in its place (rain on the shield
    /// turns to steam).
    TurnInto(String),
    /// It loses `seconds` of life, dying at 0.
    LoseLife {
        /// Seconds of life lost per tick of contact.
        seconds: f32,
    },
    /// It is pushed out of the collider and its velocity reflected off the surface, keeping
    /// `restitution` (0..=1) of the normal component (1: a perfect bounce).
    Bounce {
        /// The fraction of the normal speed kept.
        restitution: f32,
    },
    /// It is pushed out to the surface and stops there (snow settling on a roof).
    Stop,
}

impl ColliderOutcome {
    /// Whether the outcome is a kill, life loss or transformation (applied through the
    /// [`ReactionBuffer`](crate::rules::ReactionBuffer)), rather than a change of motion.
    pub fn is_reaction(&self) -> bool {
        matches!(
            self,
            ColliderOutcome::Die | ColliderOutcome::TurnInto(_) | ColliderOutcome::LoseLife { .. }
        )
    }
}

/// A rule between a particle system and the colliders of a group: every particle of `subject`
/// that touches an [`IpsCollider`](super::IpsCollider) of `group` this tick meets `outcome`.
/// Contacts are exact (each particle–collider contact once a tick) and found through the
/// particle grid, under every method but `independent`.
///
/// Kills, life losses and transformations go through the reaction buffer like any rule's: they
/// are counted as the rule's reactions and the first rule of a particle (in rank order, collider
/// rules after the built-in ones, by name) decides. Bounces and stops change the particle's
/// motion at the start of `Apply`, before the reactions. With `notify`, every contact is an
/// [`IpsColliderHit`](super::IpsColliderHit) message and an event on the collider's entity.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct ColliderRule {
    /// Unique name (statistics, messages).
    pub name: String,
    /// The particle system whose particles hit.
    pub subject: String,
    /// The collider group they hit.
    pub group: String,
    /// What happens to the particle.
    pub outcome: ColliderOutcome,
    /// Whether every contact is told to the game.
    pub notify: bool,
    /// When false the rule is kept but does not run.
    pub enabled: bool,
}

impl ColliderRule {
    /// A rule `name`: particles of `subject` touching colliders of `group` meet `outcome`.
    pub fn new(
        name: impl Into<String>,
        subject: impl Into<String>,
        group: impl Into<String>,
        outcome: ColliderOutcome,
    ) -> Self {
        Self {
            name: name.into(),
            subject: subject.into(),
            group: group.into(),
            outcome,
            notify: false,
            enabled: true,
        }
    }

    /// Tells the game about every contact (builder style).
    pub fn notify(mut self) -> Self {
        self.notify = true;
        self
    }

    /// Checks the numbers: a life loss finite and `> 0`, a restitution in `0..=1`.
    pub fn validate(&self) -> Result<(), IpsError> {
        match self.outcome {
            ColliderOutcome::LoseLife { seconds } => {
                positive("ColliderOutcome::LoseLife::seconds", seconds as f64)
            }
            ColliderOutcome::Bounce { restitution } => {
                non_negative("ColliderOutcome::Bounce::restitution", restitution)?;
                crate::error::at_most(
                    "ColliderOutcome::Bounce::restitution",
                    restitution as f64,
                    1.0,
                )
            }
            _ => Ok(()),
        }
    }
}

/// The collider rules of the app, each with the effect it belongs to, if any.
pub type ColliderRules = OwnedRules<ColliderRule>;

impl CheckedRule for ColliderRule {
    fn check(&self) -> Result<(), IpsError> {
        self.validate()
    }
}
