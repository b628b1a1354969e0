//! Telling the game about reactions: an [`IpsReaction`] message and an [`IpsReactionEvent`] on
//! the particle system's entity for every reaction of a rule that notifies
//! ([`ReactionRule::notify`](super::ReactionRule::notify)).

use std::sync::Arc;

use bevy::prelude::*;

use super::buffer::{Notice, ReactionBuffer, RuleId};
use super::ranked::ReactionRules;
use crate::fields::Fields;
use crate::schedule::IpsTick;
use crate::sim::ParticleSystemRegistry;

/// One reaction of a rule that notifies, sent in `Apply` of the tick it happened in: read it
/// with a `MessageReader<IpsReaction>` in any schedule (Bevy keeps the messages of fixed ticks
/// until the frame's `Update` has seen them). There is one message per reaction the rule's
/// statistics count: a consuming pair is one reaction (the subject's), a detect-only rule one
/// per firing particle.
#[derive(Message, Debug, Clone, PartialEq)]
pub struct IpsReaction {
    /// The rule.
    pub rule: RuleId,
    /// Its name (shared, cheap to clone).
    pub rule_name: Arc<str>,
    /// The particle system whose particle reacted (its entity).
    pub system: Entity,
    /// The partner system, when the rule has exactly one (the other side of a contact).
    pub partner: Option<Entity>,
    /// Where it happened, in world units: the reacting particle's position.
    pub position: Vec2,
    /// Whether the particle died (a kill, or a life loss that reached zero).
    pub died: bool,
    /// The system it turned into, if it did.
    pub into: Option<Entity>,
    /// The simulation tick ([`IpsTick`] before it advanced).
    pub tick: u64,
}

/// The observer form of [`IpsReaction`], triggered on the reacting particle system's entity:
/// `commands.entity(fire).observe(|r: On<IpsReactionEvent>| ...)`, or a global observer.
#[derive(EntityEvent, Debug, Clone, PartialEq)]
pub struct IpsReactionEvent {
    /// The particle system's entity.
    pub entity: Entity,
    /// The reaction.
    pub reaction: IpsReaction,
}

/// Names and single partners of the rules, kept between ticks.
#[derive(Default)]
pub(crate) struct Told {
    names: Vec<Arc<str>>,
    partners: Vec<Option<usize>>,
}

/// `Apply`, after the reactions: the tick's notices release into the fields what their rules
/// release, and those of rules that notify become messages and observer events.
pub(crate) fn tell_reactions(
    inputs: TellInputs,
    mut buffer: ResMut<ReactionBuffer>,
    mut told: Local<Told>,
    mut messages: MessageWriter<IpsReaction>,
    mut commands: Commands,
    mut fields: Option<ResMut<Fields>>,
) {
    if buffer.notices.is_empty() {
        return;
    }
    let TellInputs {
        tick,
        registry,
        rules,
    } = inputs;
    let buffer = &mut *buffer;
    refresh(&mut told, buffer, &rules);
    let entity = |s: usize| registry.entries().get(s).map(|e| e.entity);
    for n in buffer.notices.drain(..) {
        // Built-in rules come first in the buffer, in `ReactionRules` order; the game's own
        // rules after them release nothing and notify when they asked to.
        let rule = rules.rules().get(n.rule.0 as usize);
        if let (Some(r), Some(fields)) = (rule, fields.as_deref_mut())
            && !r.releases.is_empty()
        {
            super::release::release(fields, &r.releases, n.position);
        }
        if rule.is_some_and(|r| !r.notify) {
            continue;
        }
        let Some(reaction) = message(n, &told, tick.0, &entity) else {
            continue;
        };
        commands.trigger(IpsReactionEvent {
            entity: reaction.system,
            reaction: reaction.clone(),
        });
        messages.write(reaction);
    }
}

/// What telling the reactions reads: the tick, the systems and the rules.
#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct TellInputs<'w> {
    tick: Res<'w, IpsTick>,
    registry: Res<'w, ParticleSystemRegistry>,
    rules: Res<'w, ReactionRules>,
}

/// The names (as shared strings) and the single partner system of every rule in the buffer.
fn refresh(told: &mut Told, buffer: &ReactionBuffer, rules: &ReactionRules) {
    if told.names.len() != buffer.names.len()
        || told
            .names
            .iter()
            .zip(&buffer.names)
            .any(|(a, b)| **a != **b)
    {
        told.names = buffer.names.iter().map(|n| Arc::from(n.as_str())).collect();
    }
    told.partners.clear();
    told.partners.resize(buffer.names.len(), None);
    for (id, _, r) in rules.resolved() {
        if let ([(p, _)], Some(slot)) = (&r.partners[..], told.partners.get_mut(id)) {
            *slot = Some(*p);
        }
    }
}

/// The message of notice `n`; `None` if its system is gone.
fn message(
    n: Notice,
    told: &Told,
    tick: u64,
    entity: &impl Fn(usize) -> Option<Entity>,
) -> Option<IpsReaction> {
    let k = n.rule.0 as usize;
    Some(IpsReaction {
        rule: n.rule,
        rule_name: told.names.get(k)?.clone(),
        system: entity(n.system)?,
        partner: told.partners.get(k).copied().flatten().and_then(entity),
        position: n.position,
        died: n.died,
        into: n.into.and_then(entity),
        tick,
    })
}
