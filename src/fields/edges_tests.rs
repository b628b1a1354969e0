//! The edges under the air: closed edges keep a field's total under any wind, with or without
//! an updraft and walls, and what the wind pushes against them piles up there; ambient edges
//! let it go and bring in ambient air; pending deposits survive a change of parameters.

use bevy::prelude::*;

use super::{AirSpec, FieldEdges, FieldSpec, Fields};

/// A 32 × 32 world of unit cells with a non-spreading field "smoke" at ambient `ambient`, in a
/// wind of 5 cells a second to the right, the air lifted by the field when `lift`, a column of
/// walls at x = 16..17 from y = 0 to 8 when `walls`.
fn windy(edges: FieldEdges, ambient: f32, lift: bool, walls: bool) -> Fields {
    let mut fields = Fields::default();
    fields
        .set_world(Rect::new(0.0, 0.0, 32.0, 32.0), 1.0)
        .unwrap();
    let smoke = FieldSpec::new("smoke")
        .with_ambient(ambient)
        .with_edges(edges);
    fields.add(smoke).unwrap();
    let mut air = AirSpec::still();
    air.wind = Vec2::new(5.0, 0.0);
    if lift {
        air = air.lifted_by("smoke", 0.5, 1.0);
    }
    fields.set_air(air).unwrap();
    if walls {
        let f = fields.get_mut("smoke").unwrap();
        f.open_walls();
        let wall = Rect::new(16.0, 0.0, 17.0, 8.0);
        f.wall_in(wall, |p, _| wall.contains(p));
    }
    fields
}

/// The field's excess over its ambient, in all and in the last column.
fn excess(fields: &Fields) -> (f64, f64) {
    let f = fields.get("smoke").unwrap();
    let a = f.spec().ambient as f64;
    let cols = f.geometry().cols as usize;
    let cells = f.values().iter().enumerate();
    let all = cells.clone().map(|(_, &v)| v as f64 - a).sum();
    let last = cells
        .filter(|(i, _)| i % cols == cols - 1)
        .map(|(_, &v)| v as f64 - a)
        .sum();
    (all, last)
}

#[test]
fn closed_edges_keep_the_total_under_any_air_and_the_wind_piles_it_at_the_far_edge() {
    for (lift, walls, ambient) in [
        (false, false, 0.0),
        (true, false, 0.0),
        (false, true, 0.0),
        (true, true, 20.0),
    ] {
        let mut fields = windy(FieldEdges::Closed, ambient, lift, walls);
        let f = fields.get_mut("smoke").unwrap();
        // 100 units at the upwind edge, 100 at the downwind edge, 100 in the middle.
        for x in [0.5, 31.5, 12.5] {
            f.deposit(Vec2::new(x, 20.5), 100.0);
        }
        fields.step(0.0);
        let (start, _) = excess(&fields);
        for _ in 0..1200 {
            fields.step(1.0 / 60.0);
        }
        let (end, edge) = excess(&fields);
        let case = format!("lift {lift}, walls {walls}, ambient {ambient}");
        assert!(
            (end - start).abs() <= 1e-4 * start,
            "{case}: {start} became {end}"
        );
        assert!(
            (start - 300.0).abs() < 1e-3,
            "{case}: deposited {start} of 300"
        );
        assert!(
            edge >= 0.99 * end,
            "{case}: the wind pushed {edge} of {end} against the far edge"
        );
    }
}

#[test]
fn ambient_edges_let_the_wind_carry_it_out_and_bring_ambient_air_in() {
    let mut fields = windy(FieldEdges::Ambient, 5.0, false, false);
    let f = fields.get_mut("smoke").unwrap();
    f.deposit(Vec2::new(0.5, 20.5), 100.0);
    fields.step(0.0);
    let mut last = excess(&fields).0;
    for _ in 0..1200 {
        fields.step(1.0 / 60.0);
        let now = excess(&fields).0;
        assert!(now <= last + 1e-3, "the field grew from {last} to {now}");
        last = now;
    }
    assert!(
        last.abs() < 1e-3,
        "{last} is left after the wind blew it out"
    );
    let f = fields.get("smoke").unwrap();
    assert!(f.values().iter().all(|&v| (v - 5.0).abs() < 1e-4));
}

#[test]
fn a_change_of_parameters_keeps_the_pending_deposits() {
    let mut fields = windy(FieldEdges::Closed, 0.0, false, false);
    fields
        .get_mut("smoke")
        .unwrap()
        .deposit(Vec2::new(8.5, 8.5), 50.0);
    let spec = fields.get("smoke").unwrap().spec().clone();
    fields.replace(spec.clone().with_relaxation(0.5)).unwrap();
    // New cells: the field is remade and resampled, and the deposit still lands.
    fields
        .get_mut("smoke")
        .unwrap()
        .deposit(Vec2::new(8.5, 8.5), 50.0);
    fields.replace(spec.with_cell_size(2.0)).unwrap();
    fields.step(0.0);
    let total = fields.get("smoke").unwrap().total();
    assert!((total - 100.0).abs() < 1e-3, "{total} of 100 deposited");
}
