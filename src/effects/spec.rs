//! [`EffectSpec`]: the effect format — a whole interdependent effect, its particle systems with
//! their emitters, looks and curves, its reaction rules, its colliders and their rules, and its
//! world (bounds, cell, method) — as one value that a file reads into, code builds, and the
//! plugin spawns; and its checks ([`EffectSpec::validate`]).

use bevy::prelude::*;

use crate::config::DetectionMethod;
use crate::error::IpsError;
use crate::rules::colliders::{ColliderRule, IpsCollider};
use crate::rules::forces::{ForceRule, ForceSolver};
use crate::rules::spawns::SpawnRule;
use crate::rules::{Outcome, ReactionRule, Trigger};
use crate::sim::{EdgeBehavior, Preset};

/// An effect: the world it needs, the particle systems it spawns, their rules, and the game
/// entities (colliders) that take part.
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct EffectSpec {
    /// The effect's name, as the runner takes it.
    pub name: std::borrow::Cow<'static, str>,
    /// The world bounds the effect is laid out in (put them in [`IpsConfig::bounds`](crate::IpsConfig::bounds)).
    pub bounds: Rect,
    /// The systems, with their emitters.
    pub systems: Vec<Preset>,
    /// The reaction rules: an exact and a probabilistic variant of the effect's chemistry, each
    /// marked with [`ReactionRule::only_for`].
    #[cfg_attr(feature = "effects", serde(default))]
    pub rules: Vec<ReactionRule>,
    /// Game entities that particles hit, each with its place.
    #[cfg_attr(feature = "effects", serde(default))]
    pub colliders: Vec<(IpsCollider, Transform)>,
    /// What the colliders do to particles.
    #[cfg_attr(feature = "effects", serde(default))]
    pub collider_rules: Vec<ColliderRule>,
    /// How the effect's particles push each other (liquids, sand, crowds).
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub forces: Vec<ForceRule>,
    /// The force solver's settings the effect is made for (`None`: the app's are left as they
    /// are).
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub force_solver: Option<ForceSolver>,
    /// What the effect's particles make when they die or are born (fireworks, splashes).
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub spawns: Vec<SpawnRule>,
    /// The grid cell the effect is made for (`None`: the config's).
    #[cfg_attr(feature = "effects", serde(default))]
    pub cell_size: Option<f32>,
    /// The detection method the effect is made for (`None`: [`default_method`](Self::default_method)
    /// decides); an effect spawned with its world sets it.
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub method: Option<DetectionMethod>,
    /// Systems of other effects (or of the game) that this effect's rules name: a rule may name
    /// a system only if the effect has it or lists it here, so a misspelt name is still an error.
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub uses: Vec<std::borrow::Cow<'static, str>>,
    /// Fields the effect's systems deposit into and its rules read (added to [`Fields`] when
    /// it spawns, at their ambient values, replacing fields of the same names).
    ///
    /// [`Fields`]: crate::fields::Fields
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub fields: Vec<crate::fields::FieldSpec>,
    /// The air the effect's fields and wind-carried systems move in (its wind, and the field
    /// that lifts it); `None`: the world's air is left as it is.
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub air: Option<crate::fields::AirSpec>,
}

impl EffectSpec {
    /// Whether the effect has interactions: reaction rules, force rules, or colliders with
    /// rules. Colliders run under every method, `independent` included (tested against each
    /// particle without a grid there); force rules under every method but `independent`.
    pub fn interacts(&self) -> bool {
        !self.rules.is_empty()
            || !self.forces.is_empty()
            || (!self.colliders.is_empty() && !self.collider_rules.is_empty())
    }

    /// Whether `method` makes sense for this effect (an effect without interactions only runs
    /// `independent`).
    pub fn supports(&self, method: DetectionMethod) -> Result<(), String> {
        if !self.interacts() && method != DetectionMethod::Independent {
            return Err(format!(
                "effect '{}' has no interactions; only method 'independent' applies",
                self.name
            ));
        }
        Ok(())
    }

    /// The method an effect runs with when none is asked for: its [`method`](Self::method), else
    /// `grid`, or `independent` for an effect without reaction or force rules (its colliders
    /// still run).
    pub fn default_method(&self) -> DetectionMethod {
        if let Some(m) = self.method {
            return m;
        }
        if self.rules.is_empty() && self.forces.is_empty() {
            DetectionMethod::Independent
        } else {
            DetectionMethod::Grid
        }
    }
}

impl EffectSpec {
    /// Checks everything a spawn would, without spawning: each system's settings and unique
    /// name, each rule and the systems it names, each collider rule, the bounds and the cell.
    pub fn validate(&self) -> Result<(), IpsError> {
        let b = self.bounds;
        let finite = [b.min.x, b.min.y, b.max.x, b.max.y]
            .iter()
            .all(|v| v.is_finite());
        if !finite || b.min.x >= b.max.x || b.min.y >= b.max.y {
            return Err(IpsError::EmptyBounds);
        }
        if let Some(c) = self.cell_size {
            crate::error::positive("cell_size", c as f64)?;
        }
        let counts = [
            ("systems", self.systems.len(), MAX_SYSTEMS),
            ("rules", self.rules.len(), MAX_RULES),
            ("colliders", self.colliders.len(), MAX_COLLIDERS),
            ("collider_rules", self.collider_rules.len(), MAX_RULES),
            ("forces", self.forces.len(), MAX_RULES),
            ("spawns", self.spawns.len(), MAX_RULES),
            ("uses", self.uses.len(), MAX_SYSTEMS),
        ];
        for (field, n, max) in counts {
            crate::error::at_most(field, n as f64, max as f64)?;
        }
        crate::error::at_most(
            "fields",
            self.fields.len() as f64,
            crate::fields::MAX_FIELDS as f64,
        )?;
        for f in &self.fields {
            f.validate()?;
        }
        if let Some(air) = &self.air {
            air.validate()?;
        }
        let mut names: Vec<&str> = Vec::new();
        for p in &self.systems {
            p.validate()?;
            let name = &*p.system.name;
            if names.contains(&name) {
                return Err(IpsError::DuplicateSystem { name: name.into() });
            }
            names.push(name);
        }
        names.extend(self.uses.iter().map(|u| &**u));
        let known = |context: &str, name: &str| {
            if names.contains(&name) {
                Ok(())
            } else {
                Err(IpsError::UnknownSystem {
                    context: context.to_string(),
                    name: name.to_string(),
                })
            }
        };
        for r in &self.rules {
            r.validate()?;
            let context = format!("rule '{}'", r.name);
            known(&context, &r.subject)?;
            for (partner, _) in &r.partners {
                known(&context, partner)?;
            }
            for outcome in [Some(&r.outcome), r.partner_outcome.as_ref()]
                .into_iter()
                .flatten()
            {
                if let Some(target) = target_of(outcome) {
                    known(&context, target)?;
                }
            }
        }
        for r in &self.collider_rules {
            r.validate()?;
            known(&format!("collider rule '{}'", r.name), &r.subject)?;
        }
        self.check_forces(&known)?;
        self.check_spawns(&known)?;
        self.check_wrap()
    }

    /// Each spawn rule's numbers and the two systems it names.
    fn check_spawns(
        &self,
        known: &impl Fn(&str, &str) -> Result<(), IpsError>,
    ) -> Result<(), IpsError> {
        for r in &self.spawns {
            r.validate()?;
            let context = format!("spawn rule '{}'", r.name);
            known(&context, &r.from)?;
            known(&context, &r.emit)?;
        }
        Ok(())
    }

    /// Each force rule's numbers and names, and at most one rule a pair of systems.
    fn check_forces(
        &self,
        known: &impl Fn(&str, &str) -> Result<(), IpsError>,
    ) -> Result<(), IpsError> {
        if let Some(s) = &self.force_solver {
            s.validate()?;
        }
        let mut pairs: Vec<(&str, &str)> = Vec::new();
        for r in &self.forces {
            r.validate()?;
            let context = format!("force rule '{}'", r.name);
            known(&context, &r.between.0)?;
            known(&context, &r.between.1)?;
            let (a, b) = (r.between.0.as_str(), r.between.1.as_str());
            let pair = if a <= b { (a, b) } else { (b, a) };
            if pairs.contains(&pair) {
                return Err(IpsError::Unsupported {
                    field: "ForceRule::between",
                    reason: "names a pair of systems that an earlier force rule has: one rule a \
                             pair (its parts combine pressure, separation, friction...)",
                });
            }
            pairs.push(pair);
        }
        Ok(())
    }

    /// Contacts are not detected across the seam of a wrapping world, so a system that wraps
    /// cannot take part in a contact rule (it would miss every contact across the edge).
    fn check_wrap(&self) -> Result<(), IpsError> {
        let wraps = |name: &str| {
            self.systems
                .iter()
                .any(|p| p.system.name == name && p.edge == EdgeBehavior::Wrap)
        };
        for r in &self.rules {
            let contact = matches!(r.trigger, Trigger::Contact { .. });
            let mut names = core::iter::once(&r.subject).chain(r.partners.iter().map(|p| &p.0));
            if contact && names.any(|n| wraps(n)) {
                return Err(IpsError::Unsupported {
                    field: "EdgeBehavior::Wrap",
                    reason: "is on a system of a contact rule: contacts are not detected across \
                             the wrap seam (use Bounce or Keep, or a probabilistic trigger)",
                });
            }
        }
        Ok(())
    }
}

/// The most particle systems an effect file may have.
pub const MAX_SYSTEMS: usize = 1024;

/// The most reaction rules (and collider rules) an effect file may have: rule ids are 16 bits
/// and shared by every effect and the game's rules.
pub const MAX_RULES: usize = 4096;

/// The most colliders an effect file may have.
pub const MAX_COLLIDERS: usize = 65_536;

/// The system an outcome turns particles into, if any.
fn target_of(outcome: &Outcome) -> Option<&str> {
    match outcome {
        Outcome::TurnInto(t) => Some(t),
        Outcome::LoseLife { then: Some(t), .. } => Some(t),
        _ => None,
    }
}
