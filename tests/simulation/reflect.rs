//! Reflection for tools: what an inspector (e.g. bevy-inspector-egui) needs to edit the crate's
//! components and resources live.

use bevy::ecs::reflect::{ReflectComponent, ReflectResource};
use bevy::reflect::GetPath;

use super::*;

#[test]
fn an_inspector_finds_and_edits_components_and_resources() {
    let mut app = app(0);
    let rain = presets::thesis::rain(THESIS_BOUNDS).spawn_in(app.world_mut());
    let registry = app.world().resource::<AppTypeRegistry>().clone();
    let registry = registry.read();
    let components = [
        "ParticleSystem",
        "ParticleTemplate",
        "Emitter",
        "OneShot",
        "Acceleration",
        "Drag",
        "EdgeBehavior",
        "ParticleTexture",
        "ParticleBlend",
        "ParticleLayer",
        "ParticleRotation",
        "ColorOverLife",
        "OpacityOverLife",
        "SizeOverLife",
        "IpsCollider",
        "BoundsFollow",
    ];
    for name in components {
        let ty = registry
            .get_with_short_type_path(name)
            .unwrap_or_else(|| panic!("{name} is not registered"));
        assert!(
            ty.data::<ReflectComponent>().is_some(),
            "{name}: no ReflectComponent"
        );
    }
    for name in ["IpsConfig", "DetectionMethod", "IpsTick", "TickBudget"] {
        let ty = registry
            .get_with_short_type_path(name)
            .unwrap_or_else(|| panic!("{name} is not registered"));
        assert!(
            ty.data::<ReflectResource>().is_some(),
            "{name}: no ReflectResource"
        );
    }
    // Turn the rain's gravity up through reflection, as an inspector's field does.
    let acceleration = registry
        .get_with_short_type_path("Acceleration")
        .and_then(|t| t.data::<ReflectComponent>())
        .unwrap()
        .clone();
    drop(registry);
    let mut entity = app.world_mut().entity_mut(rain);
    let mut value = acceleration
        .reflect_mut(&mut entity)
        .expect("the rain has gravity");
    *value
        .reflect_path_mut("0.y")
        .unwrap()
        .try_downcast_mut::<f32>()
        .unwrap() = -2.0;
    assert_eq!(app.world().get::<Acceleration>(rain).unwrap().0.y, -2.0);
}
