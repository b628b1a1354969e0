//! Walls in a field and a field that moves with the bounds: nothing crosses a wall, a closed box
//! with walls keeps its total, a roof keeps the heat under it, and bounds that only moved move
//! the values by whole cells without blurring them or allocating.

use bevy::prelude::*;

use super::{AirSpec, FieldEdges, FieldSpec, Fields};

/// A closed `w × h` world of unit cells with field "heat" (ambient 0, conductivity `d`).
fn world(w: f32, h: f32, d: f32) -> Fields {
    let mut fields = Fields::default();
    fields.set_world(Rect::new(0.0, 0.0, w, h), 1.0).unwrap();
    let heat = FieldSpec::new("heat")
        .with_conductivity(d)
        .with_edges(FieldEdges::Closed);
    fields.add(heat).unwrap();
    fields
}

/// Makes the cells inside `wall` walls of field "heat" (as the blocking colliders do each tick).
fn wall(fields: &mut Fields, wall: Rect) {
    let f = fields.get_mut("heat").unwrap();
    f.open_walls();
    f.wall_in(wall, |p, _| wall.contains(p));
}

/// The heat in the cells whose centres lie in `area`.
fn heat_in(fields: &Fields, area: Rect) -> f64 {
    let f = fields.get("heat").unwrap();
    let cols = f.geometry().cols as usize;
    let centre = |i: usize| Vec2::new((i % cols) as f32 + 0.5, (i / cols) as f32 + 0.5);
    let cells = f.values().iter().enumerate();
    cells
        .filter(|(i, _)| area.contains(centre(*i)))
        .map(|(_, &v)| v as f64)
        .sum()
}

#[test]
fn diffusion_does_not_cross_a_wall_and_keeps_the_total() {
    let mut fields = world(40.0, 20.0, 8.0);
    wall(&mut fields, Rect::new(19.0, 0.0, 21.0, 20.0));
    let heat = fields.get_mut("heat").unwrap();
    heat.deposit(Vec2::new(10.5, 10.5), 500.0);
    let left = Rect::new(0.0, 0.0, 19.0, 20.0);
    for _ in 0..600 {
        fields.step(1.0 / 60.0);
    }
    let right = heat_in(&fields, Rect::new(21.0, 0.0, 40.0, 20.0));
    assert_eq!(right, 0.0, "heat crossed the wall");
    let kept = heat_in(&fields, left);
    assert!(
        (kept - 500.0).abs() < 1e-2,
        "the left side holds {kept} of 500"
    );
    // Without the wall the heat does reach the right side: the test can fail.
    let mut open = world(40.0, 20.0, 8.0);
    open.get_mut("heat")
        .unwrap()
        .deposit(Vec2::new(10.5, 10.5), 500.0);
    for _ in 0..600 {
        open.step(1.0 / 60.0);
    }
    assert!(heat_in(&open, Rect::new(21.0, 0.0, 40.0, 20.0)) > 1.0);
}

#[test]
fn the_wind_carries_nothing_through_a_wall() {
    let mut fields = world(40.0, 20.0, 0.0);
    fields.set_wind(Vec2::new(20.0, 0.0)).unwrap();
    wall(&mut fields, Rect::new(25.0, 0.0, 27.0, 20.0));
    let heat = fields.get_mut("heat").unwrap();
    for y in 0..20 {
        heat.deposit(Vec2::new(5.5, y as f32 + 0.5), 10.0);
    }
    for _ in 0..120 {
        fields.step(1.0 / 60.0);
    }
    let beyond = heat_in(&fields, Rect::new(27.0, 0.0, 40.0, 20.0));
    let before = heat_in(&fields, Rect::new(15.0, 0.0, 25.0, 20.0));
    assert_eq!(beyond, 0.0, "the wind carried heat through the wall");
    assert!(before > 50.0, "the heat piled up before the wall: {before}");
}

#[test]
fn a_roof_keeps_the_heat_under_it() {
    // Heat from a fire at the bottom rises with the air; a roof above it holds it in.
    let run = |roof: bool| {
        let mut fields = world(60.0, 60.0, 2.0);
        let air = AirSpec::still().lifted_by("heat", 2.0, 1.0);
        fields.set_air(air).unwrap();
        let mut total = 0.0;
        for _ in 0..300 {
            if roof {
                wall(&mut fields, Rect::new(10.0, 20.0, 50.0, 22.0));
            }
            let heat = fields.get_mut("heat").unwrap();
            heat.deposit(Vec2::new(30.0, 5.0), 2.0);
            total += 2.0;
            fields.step(1.0 / 60.0);
        }
        let whole = fields.get("heat").unwrap().total();
        assert!((whole - total).abs() < 1e-2 * total, "{whole} of {total}");
        heat_in(&fields, Rect::new(0.0, 0.0, 60.0, 20.0)) / total
    };
    let (open, roofed) = (run(false), run(true));
    println!("heat below the roof's height: open {open:.3}, roofed {roofed:.3}");
    assert!(roofed > 0.95, "under the roof: {roofed}");
    assert!(open < 0.7, "without the roof the heat rises out: {open}");
}

#[test]
fn bounds_that_move_move_the_values_by_whole_cells_in_place() {
    let mut fields = world(30.0, 20.0, 0.0);
    fields
        .get_mut("heat")
        .unwrap()
        .deposit(Vec2::new(10.5, 10.5), 7.0);
    fields.step(1.0 / 60.0);
    let before = fields.get("heat").unwrap().values().as_ptr();
    // 3.2 cells right and 1.9 up: the cells move 3 and 2; the value stays at its world place.
    fields
        .set_world(Rect::new(3.2, 1.9, 33.2, 21.9), 1.0)
        .unwrap();
    let f = fields.get("heat").unwrap();
    assert_eq!(f.geometry().origin, Vec2::new(3.0, 2.0));
    assert_eq!((f.geometry().cols, f.geometry().rows), (30, 20));
    assert_eq!(
        f.sample(Vec2::new(10.5, 10.5)),
        7.0,
        "the value moved or blurred"
    );
    assert_eq!(f.total(), 7.0);
    // Both buffers are the field's own, swapped: nothing was allocated.
    let after = fields.get("heat").unwrap().values().as_ptr();
    fields
        .set_world(Rect::new(5.0, 2.0, 35.0, 22.0), 1.0)
        .unwrap();
    let again = fields.get("heat").unwrap().values().as_ptr();
    assert_ne!(before, after);
    assert_eq!(before, again, "the two buffers alternate");
    // Moved out of the bounds, the value is gone; cells come in at ambient.
    fields
        .set_world(Rect::new(40.0, 2.0, 70.0, 22.0), 1.0)
        .unwrap();
    assert_eq!(fields.get("heat").unwrap().total(), 0.0);
}

#[test]
fn the_gradient_of_a_ramp_is_its_slope() {
    let mut fields = world(20.0, 10.0, 0.0);
    let f = fields.get_mut("heat").unwrap();
    let cols = f.geometry().cols as usize;
    for (i, v) in f.values_mut().iter_mut().enumerate() {
        let (x, y) = ((i % cols) as f32 + 0.5, (i / cols) as f32 + 0.5);
        *v = 3.0 * x - 2.0 * y;
    }
    let g = fields.get("heat").unwrap().gradient(Vec2::new(7.3, 4.6));
    assert!((g - Vec2::new(3.0, -2.0)).length() < 1e-4, "{g}");
}

#[test]
fn a_wind_longer_than_the_grid_in_one_tick_does_not_jump_a_wall() {
    let mut fields = world(40.0, 20.0, 0.0);
    // 400 cells a tick: ten times the grid's width.
    fields.set_wind(Vec2::new(24_000.0, 0.0)).unwrap();
    wall(&mut fields, Rect::new(25.0, 0.0, 26.0, 20.0));
    let heat = fields.get_mut("heat").unwrap();
    heat.deposit(Vec2::new(5.5, 10.5), 10.0);
    fields.step(1.0 / 60.0);
    assert_eq!(heat_in(&fields, Rect::new(26.0, 0.0, 40.0, 20.0)), 0.0);
    let kept = heat_in(&fields, Rect::new(0.0, 0.0, 25.0, 20.0));
    assert!(
        (kept - 10.0).abs() < 1e-4,
        "stopped before the wall: {kept}"
    );
}
