//! [`ReactionBuffer`]: where rules write kills, life losses and spawns during `Interact`, applied
//! together in `Apply`.

use bevy::prelude::*;

/// Identifies a rule in the buffer (and in the statistics).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RuleId(pub u16);

impl RuleId {
    /// The id no rule has: what [`ReactionBuffer::rule`] gives when every id is taken.
    pub const NONE: RuleId = RuleId(u16::MAX);
}

/// What a reaction does to one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReactionEffect {
    /// It dies; with `into`, a particle of that system (registry index) appears in its place.
    Kill {
        /// The system it turns into.
        into: Option<usize>,
    },
    /// It loses `amount` seconds of life; at 0 it dies and, with `into`, turns into that system.
    LoseLife {
        /// Seconds.
        amount: f32,
        /// The system it turns into at 0 life.
        into: Option<usize>,
    },
}

/// One reaction of one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reaction {
    /// The particle's system (registry index).
    pub system: usize,
    /// Its index in the pool this tick.
    pub index: u32,
    /// The rule that caused it.
    pub rule: RuleId,
    /// What happens.
    pub effect: ReactionEffect,
    /// The partner side of a consuming pair: applied like any reaction, but the rule's reaction
    /// is counted once, on the subject's side.
    pub pair_partner: bool,
}

/// A particle to create that no particle turns into (e.g. a user rule's sparks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSpawn {
    /// The system (registry index).
    pub system: usize,
    /// Where.
    pub position: Vec2,
    /// The rule that caused it.
    pub rule: RuleId,
}

/// The reactions written during `Interact` by the built-in rules and by user rule systems.
///
/// Nothing is applied until `Apply`, so every rule reads the same state. Then a particle reacts
/// to one rule: the first in rank order (built-in rules in their order, then user rules by name)
/// decides what happens to it, whatever the others wrote, and the order of writing does not
/// matter: the result is the same whatever order the rule systems ran in. Indices are this
/// tick's pool indices (as in the [`ContactSet`](crate::detect::ContactSet)).
#[derive(Resource, Debug, Default)]
pub struct ReactionBuffer {
    pub(crate) reactions: Vec<Reaction>,
    pub(crate) spawns: Vec<FreeSpawn>,
    pub(crate) names: Vec<String>,
    pub(crate) builtin: usize,
    pub(crate) detected: Vec<u64>,
    pub(crate) notify: Vec<bool>,
    pub(crate) notices: Vec<Notice>,
}

/// A reaction the game is told about (a rule that notifies), recorded where it happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Notice {
    pub rule: RuleId,
    /// The reacting particle's system (registry index).
    pub system: usize,
    /// Its position.
    pub position: Vec2,
    /// Whether it died.
    pub died: bool,
    /// The system it turned into.
    pub into: Option<usize>,
}

impl ReactionBuffer {
    /// The id of the rule called `name`, registering it on first use. User rule systems call
    /// this with their own name (statistics count reactions by it).
    ///
    /// Ids are 16 bits: past [`MAX_RULES`](Self::MAX_RULES) names a new name gets
    /// [`RuleId::NONE`], which `Apply` refuses (counted in
    /// [`ReactionCounts::refused`](super::ReactionCounts::refused)).
    pub fn rule(&mut self, name: &str) -> RuleId {
        if let Some(i) = self.names.iter().position(|n| n == name) {
            return RuleId(i as u16);
        }
        if self.names.len() >= Self::MAX_RULES {
            return RuleId::NONE;
        }
        self.names.push(name.to_string());
        RuleId((self.names.len() - 1) as u16)
    }

    /// The most rule names the buffer registers (every id but [`RuleId::NONE`]).
    pub const MAX_RULES: usize = u16::MAX as usize;

    /// Drops every reaction and spawn that names a system past `systems`, a target past it, or a
    /// rule id that was never registered (a game's rule system can write any numbers); returns
    /// how many were dropped. The rest of the tick is applied as usual.
    pub(crate) fn refuse_bad(&mut self, systems: usize) -> u64 {
        let rules = self.names.len();
        let good_rule = |r: RuleId| (r.0 as usize) < rules;
        let good_into = |into: Option<usize>| into.is_none_or(|t| t < systems);
        let before = self.reactions.len() + self.spawns.len();
        self.reactions.retain(|r| {
            let into = match r.effect {
                ReactionEffect::Kill { into } | ReactionEffect::LoseLife { into, .. } => into,
            };
            r.system < systems && good_rule(r.rule) && good_into(into)
        });
        self.spawns
            .retain(|f| f.system < systems && good_rule(f.rule));
        let detected = self.detected.len().min(rules);
        self.detected.truncate(detected);
        (before - self.reactions.len() - self.spawns.len()) as u64
    }

    /// Makes the reactions of rule `id` notify the game (or stop), like
    /// [`ReactionRule::notify`](super::ReactionRule::notify) for a user rule: its kills, life
    /// losses and spawns become [`IpsReaction`](super::IpsReaction) messages.
    pub fn set_notify(&mut self, id: RuleId, on: bool) {
        let i = id.0 as usize;
        if self.notify.len() <= i {
            self.notify.resize(i + 1, false);
        }
        self.notify[i] = on;
    }

    /// Whether rule `id` notifies the game.
    pub fn notifies(&self, id: RuleId) -> bool {
        self.notify.get(id.0 as usize).copied().unwrap_or(false)
    }

    /// Records a reaction the game is told about (a detect-only reaction of a notifying rule,
    /// which the buffer only counts).
    pub(crate) fn notice(&mut self, rule: RuleId, system: usize, position: Vec2) {
        self.notices.push(Notice {
            rule,
            system,
            position,
            died: false,
            into: None,
        });
    }

    /// The name of rule `id` (empty for an id that was never registered).
    pub fn rule_name(&self, id: RuleId) -> &str {
        self.names.get(id.0 as usize).map_or("", String::as_str)
    }

    /// Particle `index` of `system` dies.
    pub fn kill(&mut self, system: usize, index: u32, rule: RuleId) {
        self.push(system, index, rule, ReactionEffect::Kill { into: None });
    }

    /// Particle `index` of `system` dies and a particle of `into` appears at its position.
    pub fn turn_into(&mut self, system: usize, index: u32, into: usize, rule: RuleId) {
        self.push(
            system,
            index,
            rule,
            ReactionEffect::Kill { into: Some(into) },
        );
    }

    /// Particle `index` of `system` loses `amount` seconds of life (turning into `into` at 0).
    pub fn lose_life(
        &mut self,
        system: usize,
        index: u32,
        amount: f32,
        into: Option<usize>,
        rule: RuleId,
    ) {
        self.push(
            system,
            index,
            rule,
            ReactionEffect::LoseLife { amount, into },
        );
    }

    /// Queues one reaction.
    pub fn push(&mut self, system: usize, index: u32, rule: RuleId, effect: ReactionEffect) {
        self.reactions.push(Reaction {
            system,
            index,
            rule,
            effect,
            pair_partner: false,
        });
    }

    /// Queues the partner side of a consuming pair (not counted as a reaction of its own).
    pub(crate) fn push_partner(
        &mut self,
        system: usize,
        index: u32,
        rule: RuleId,
        effect: ReactionEffect,
    ) {
        self.reactions.push(Reaction {
            system,
            index,
            rule,
            effect,
            pair_partner: true,
        });
    }

    /// A new particle of `system` at `position`, drawn from its template.
    pub fn spawn(&mut self, system: usize, position: Vec2, rule: RuleId) {
        self.spawns.push(FreeSpawn {
            system,
            position,
            rule,
        });
    }

    /// Counts one firing of a detect-only rule.
    pub fn detected(&mut self, rule: RuleId) {
        self.detected_n(rule, 1);
    }

    /// Counts `n` firings of a detect-only rule.
    pub fn detected_n(&mut self, rule: RuleId, n: u64) {
        let i = rule.0 as usize;
        if self.detected.len() <= i {
            self.detected.resize(i + 1, 0);
        }
        self.detected[i] += n;
    }

    /// Reactions queued so far this tick.
    pub fn reactions(&self) -> &[Reaction] {
        &self.reactions
    }

    /// The order in which rules win, into `rank` (by rule id): built-in rules by index, then
    /// user rules by name. `user` is scratch; both are kept by the caller between ticks.
    pub(crate) fn ranks_into(&self, rank: &mut Vec<u32>, user: &mut Vec<usize>) {
        user.clear();
        user.extend(self.builtin..self.names.len());
        user.sort_by(|a, b| self.names[*a].cmp(&self.names[*b]));
        rank.clear();
        rank.extend(0..self.builtin.min(self.names.len()) as u32);
        rank.resize(self.names.len(), 0);
        for (k, &i) in user.iter().enumerate() {
            rank[i] = (self.builtin + k) as u32;
        }
    }
}
