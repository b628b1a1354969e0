//! `fire_and_snow_heat`: the thesis's fire and snow with its chemistry run through a heat field
//! instead of kernels of fire counts. The fire warms the air; snow melts where the air is above
//! 0°, rain boils above 100°, steam condenses where it has cooled below 60°.

use super::SceneParams;
use crate::config::MethodKind;
use crate::effects::EffectSpec;
use crate::fields::{FieldEdges, FieldSpec};
use crate::rules::{Kernel, Outcome, ReactionRule};

/// The heat field's name.
pub const HEAT: &str = "heat";

/// The air's temperature far from the fire, in degrees.
pub const AMBIENT: f32 = -5.0;

/// Snow melts above this.
pub const MELTS_ABOVE: f32 = 0.0;

/// Rain boils above this.
pub const BOILS_ABOVE: f32 = 100.0;

/// Steam condenses below this.
pub const CONDENSES_BELOW: f32 = 60.0;

/// The heat each flame gives the air, per second (degrees × world units²).
pub const FLAME_HEAT: f32 = 0.01;

/// The heat field of the scene: it spreads about 0.1 units in a second and cools back to the
/// ambient with a time constant of 2 s; the edges are open air.
pub fn heat_field() -> FieldSpec {
    FieldSpec::new(HEAT)
        .with_conductivity(0.005)
        .with_relaxation(0.5)
        .with_ambient(AMBIENT)
        .with_edges(FieldEdges::Ambient)
}

/// The rules of the heat variant, every one told to the game (so that the field at each
/// reaction can be checked).
pub fn heat_rules() -> Vec<ReactionRule> {
    let to = |s: &str| Outcome::TurnInto(s.to_string());
    let mut rules = vec![
        ReactionRule::probabilistic(
            "fire dies",
            "fire",
            &[("rain", 1.0), ("snow", 1.0)],
            Kernel::own_cell(),
            Outcome::Die,
        )
        .only_for(MethodKind::Probabilistic),
        ReactionRule::on_contact("fire dies", "fire", &["rain", "snow"], Outcome::Die)
            .only_for(MethodKind::Exact),
        ReactionRule::when_field_above("snow melts", "snow", HEAT, MELTS_ABOVE, 2.0, to("rain")),
        ReactionRule::when_field_above("rain boils", "rain", HEAT, BOILS_ABOVE, 3.0, to("steam")),
        ReactionRule::when_field_below(
            "steam condenses",
            "steam",
            HEAT,
            CONDENSES_BELOW,
            1.0,
            to("rain"),
        ),
    ];
    for r in &mut rules {
        r.notify = true;
    }
    rules
}

impl EffectSpec {
    /// [`fire_and_snow`](Self::fire_and_snow) whose chemistry runs through a heat field.
    pub fn fire_and_snow_heat(params: SceneParams) -> EffectSpec {
        let base = EffectSpec::fire_and_snow(params);
        let flame = FLAME_HEAT / params.scale.max(1e-6);
        let systems = base
            .systems
            .into_iter()
            .map(|p| match &*p.system.name {
                "fire" => p.with_deposit(HEAT, flame),
                _ => p,
            })
            .collect();
        EffectSpec {
            name: "fire_and_snow_heat".into(),
            systems,
            rules: heat_rules(),
            fields: vec![heat_field()],
            ..base
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heat_scene_is_valid() {
        let scene = EffectSpec::fire_and_snow_heat(SceneParams::default());
        scene.validate().unwrap();
        assert_eq!(scene.fields.len(), 1);
    }
}
