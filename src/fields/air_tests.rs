//! The air's physics: heat lifts it (a hot blob rises, a cold one sinks, still air moves
//! nothing), the updraft stays within `lift · excess / drag` at every tick rate, and bad
//! parameters are refused by name.

use bevy::prelude::*;

use super::{AirSpec, FieldEdges, FieldSpec, Fields};

/// A closed 100 × 100 world of unit cells with a field "heat" at ambient 20, lifted by `lift`.
fn lifted(lift: f32) -> Fields {
    let mut fields = Fields::default();
    fields
        .set_world(Rect::new(0.0, 0.0, 100.0, 100.0), 1.0)
        .unwrap();
    let heat = FieldSpec::new("heat")
        .with_ambient(20.0)
        .with_edges(FieldEdges::Closed);
    fields.add(heat).unwrap();
    fields
        .set_air(AirSpec::still().lifted_by("heat", lift, 1.0))
        .unwrap();
    fields
}

/// The centroid of the field's excess over its ambient.
fn centroid(fields: &Fields) -> Vec2 {
    let f = fields.get("heat").unwrap();
    let cols = f.geometry().cols as usize;
    let (mut m, mut c) = (0.0f64, bevy::math::DVec2::ZERO);
    for (i, &v) in f.values().iter().enumerate() {
        let excess = (v - f.spec().ambient) as f64;
        let p = bevy::math::DVec2::new((i % cols) as f64 + 0.5, (i / cols) as f64 + 0.5);
        m += excess;
        c += p * excess;
    }
    (c / m).as_vec2()
}

/// The centroid of a blob of `amount` at (50.5, 50.5) before and after 2 s at 60 Hz; the
/// closed box keeps the blob's amount as the air carries it.
fn blob_moves(lift: f32, amount: f32) -> (Vec2, Vec2) {
    let mut fields = lifted(lift);
    let heat = fields.get_mut("heat").unwrap();
    heat.deposit(Vec2::new(50.5, 50.5), amount);
    fields.step(0.0);
    let (start, total) = (centroid(&fields), fields.get("heat").unwrap().total());
    for _ in 0..120 {
        fields.step(1.0 / 60.0);
    }
    let kept = fields.get("heat").unwrap().total();
    assert!((kept - total).abs() < 0.01, "{total} became {kept}");
    (start, centroid(&fields))
}

#[test]
fn heat_lifts_the_air_and_the_air_carries_the_heat_up() {
    let (start, end) = blob_moves(0.02, 500.0);
    let rise = end - start;
    assert!(rise.y > 2.0 && rise.y < 40.0, "the hot blob rose by {rise}");
    assert!(rise.x.abs() < 0.01, "straight up: {rise}");
}

#[test]
fn cold_air_sinks_and_still_air_moves_nothing() {
    let (start, end) = blob_moves(0.02, -500.0);
    assert!(
        end.y < start.y - 2.0,
        "the cold blob sank from {start} to {end}"
    );
    let (start, end) = blob_moves(0.0, 500.0);
    assert!((end - start).length() < 1e-3, "no lift: {start} to {end}");
}

#[test]
fn the_updraft_is_bounded_by_lift_times_excess_over_drag_at_every_rate() {
    for hz in [30.0f32, 60.0, 120.0, 240.0] {
        let mut fields = lifted(0.5);
        let mut hottest = 0.0f32;
        for _ in 0..(hz * 3.0) as usize {
            let heat = fields.get_mut("heat").unwrap();
            heat.deposit(Vec2::new(50.0, 10.0), 2000.0 / hz);
            fields.step(1.0 / hz);
            hottest = hottest.max(fields.get("heat").unwrap().max() - 20.0);
        }
        let up = fields.updraft().expect("the heat lifts the air");
        let fastest = up.values().iter().fold(0.0f32, |m, &v| m.max(v.abs()));
        assert!(up.values().iter().all(|v| v.is_finite()), "{hz} Hz");
        assert!(fastest > 0.0, "{hz} Hz: the air moved");
        assert!(
            fastest <= 0.5 * hottest / 1.0 * 1.0001,
            "{hz} Hz: updraft {fastest} beyond lift · excess / drag = {}",
            0.5 * hottest
        );
        let heat = fields.get("heat").unwrap();
        assert!(
            heat.values()
                .iter()
                .all(|v| v.is_finite() && *v >= 20.0 - 1e-3)
        );
    }
}

#[test]
fn bad_air_is_refused_naming_the_parameter() {
    let mut fields = lifted(0.1);
    let bad = [
        (
            AirSpec::still().with_wind(Vec2::new(f32::NAN, 0.0)),
            "AirSpec::wind.x",
        ),
        (
            AirSpec::still().lifted_by("heat", -1.0, 1.0),
            "AirSpec::lift",
        ),
        (
            AirSpec::still().lifted_by("heat", 1.0, f32::INFINITY),
            "AirSpec::drag",
        ),
        (
            AirSpec::still().lifted_by("", 1.0, 1.0),
            "AirSpec::lift_field",
        ),
    ];
    for (air, name) in bad {
        let e = fields.set_air(air).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    assert_eq!(fields.air().lift, 0.1, "the last good air is kept");
}

#[test]
fn a_lifting_field_that_goes_away_leaves_still_updraft() {
    let mut fields = lifted(0.1);
    fields
        .get_mut("heat")
        .unwrap()
        .deposit(Vec2::splat(50.0), 100.0);
    fields.step(0.1);
    assert!(fields.updraft().is_some());
    assert!(fields.remove("heat"));
    fields.step(0.1);
    assert!(fields.updraft().is_none());
    assert_eq!(fields.air_velocity(Vec2::splat(50.0)), Vec2::ZERO);
}
