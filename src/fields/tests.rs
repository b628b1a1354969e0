//! The physics of a field: conservation, the spread of a point, relaxation, stability at every
//! tick rate, order-free deposits, and bad parameters refused by name.

use bevy::prelude::*;
use rand::{RngExt, SeedableRng};

use super::{FieldEdges, FieldSpec, Fields, MAX_FIELD_CELLS};

/// A world of `n × n` cells of side 1 with one field.
fn one(spec: FieldSpec, n: f32) -> Fields {
    let mut fields = Fields::default();
    fields.set_world(Rect::new(0.0, 0.0, n, n), 1.0).unwrap();
    fields.add(spec).unwrap();
    fields
}

/// The spread of field `f` along x: Σ v·(x − x̄)² / Σ v over the cell centres.
fn variance_x(fields: &Fields, name: &str) -> f64 {
    let f = fields.get(name).unwrap();
    let cols = f.geometry().cols as usize;
    let (mut m0, mut m1, mut m2) = (0.0f64, 0.0f64, 0.0f64);
    for (i, &v) in f.values().iter().enumerate() {
        let x = (i % cols) as f64 + 0.5;
        m0 += v as f64;
        m1 += v as f64 * x;
        m2 += v as f64 * x * x;
    }
    m2 / m0 - (m1 / m0).powi(2)
}

#[test]
fn diffusion_with_closed_edges_keeps_the_total() {
    let spec = FieldSpec::new("heat")
        .with_conductivity(3.0)
        .with_edges(FieldEdges::Closed);
    let mut fields = one(spec, 64.0);
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
    let heat = fields.get_mut("heat").unwrap();
    for _ in 0..500 {
        let p = Vec2::new(rng.random_range(0.0..64.0), rng.random_range(0.0..64.0));
        heat.deposit(p, rng.random_range(0.0..10.0));
    }
    fields.step(1.0 / 60.0);
    let start = fields.get("heat").unwrap().total();
    for _ in 0..600 {
        fields.step(1.0 / 60.0);
    }
    let end = fields.get("heat").unwrap().total();
    assert!((end - start).abs() <= 1e-5 * start, "{start} became {end}");
}

#[test]
fn a_point_deposit_spreads_with_variance_two_d_t() {
    let d = 4.0;
    let spec = FieldSpec::new("smoke")
        .with_conductivity(d)
        .with_edges(FieldEdges::Closed);
    let mut fields = one(spec, 200.0);
    fields
        .get_mut("smoke")
        .unwrap()
        .deposit(Vec2::new(100.5, 100.5), 1000.0);
    let (hz, seconds) = (60.0f32, 5.0f32);
    fields.step(0.0);
    for _ in 0..(hz * seconds) as usize {
        fields.step(1.0 / hz);
    }
    let want = 2.0 * d as f64 * seconds as f64;
    let got = variance_x(&fields, "smoke");
    assert!(
        (got - want).abs() <= 0.05 * want,
        "variance {got}, 2·D·t = {want}"
    );
}

#[test]
fn relaxation_takes_the_difference_down_by_e_per_time_constant() {
    let spec = FieldSpec::new("heat")
        .with_relaxation(0.5)
        .with_ambient(20.0);
    let mut fields = one(spec, 8.0);
    for v in fields.get_mut("heat").unwrap().values_mut() {
        *v = 120.0;
    }
    for _ in 0..120 {
        fields.step(1.0 / 60.0);
    }
    let want = 20.0 + 100.0 * (-0.5f64 * 2.0).exp();
    let got = fields.sample("heat", Vec2::splat(4.0)).unwrap() as f64;
    assert!((got - want).abs() < 1e-3 * want, "{got} against {want}");
}

#[test]
fn ambient_edges_let_the_field_out() {
    let spec = FieldSpec::new("heat").with_conductivity(3.0);
    let mut fields = one(spec, 16.0);
    fields
        .get_mut("heat")
        .unwrap()
        .deposit(Vec2::splat(8.0), 100.0);
    fields.step(0.0);
    for _ in 0..600 {
        fields.step(1.0 / 60.0);
    }
    let left = fields.get("heat").unwrap().total();
    assert!(left < 50.0, "{left} of 100 is still in");
}

#[test]
fn diffusion_is_stable_at_every_tick_rate() {
    for hz in [30.0f32, 60.0, 120.0, 240.0] {
        for d in [0.5, 50.0, 1.0e6] {
            let spec = FieldSpec::new("heat")
                .with_conductivity(d)
                .with_edges(FieldEdges::Closed);
            let mut fields = one(spec, 32.0);
            fields
                .get_mut("heat")
                .unwrap()
                .deposit(Vec2::splat(16.0), 1000.0);
            fields.step(0.0);
            let peak = fields.get("heat").unwrap().max();
            for _ in 0..(2.0 * hz) as usize {
                fields.step(1.0 / hz);
            }
            let f = fields.get("heat").unwrap();
            // The maximum principle: no cell above the first peak or below zero.
            let ok = f
                .values()
                .iter()
                .all(|&v| v.is_finite() && v >= -1e-4 && v <= peak);
            assert!(ok, "D {d} at {hz} Hz left the bounds");
            assert!(
                (f.total() - 1000.0).abs() < 0.05,
                "D {d} at {hz} Hz: {}",
                f.total()
            );
        }
    }
}

#[test]
fn deposits_sum_to_the_same_bits_in_any_order() {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
    let points: Vec<(Vec2, f32)> = (0..2000)
        .map(|_| {
            let p = Vec2::new(rng.random_range(0.0..32.0), rng.random_range(0.0..32.0));
            (p, rng.random_range(0.0..1.0))
        })
        .collect();
    let run = |order: &mut dyn Iterator<Item = &(Vec2, f32)>| {
        let mut fields = one(FieldSpec::new("heat").with_conductivity(1.0), 32.0);
        let f = fields.get_mut("heat").unwrap();
        for &(p, a) in order {
            f.deposit(p, a);
        }
        fields.step(1.0 / 60.0);
        let bits: Vec<u32> = fields
            .get("heat")
            .unwrap()
            .values()
            .iter()
            .map(|v| v.to_bits())
            .collect();
        bits
    };
    assert_eq!(run(&mut points.iter()), run(&mut points.iter().rev()));
}

#[test]
fn bad_parameters_are_refused_naming_the_field() {
    let bad = [
        (
            FieldSpec::new("heat").with_conductivity(f32::NAN),
            "FieldSpec::conductivity",
        ),
        (
            FieldSpec::new("heat").with_conductivity(-1.0),
            "FieldSpec::conductivity",
        ),
        (
            FieldSpec::new("heat").with_relaxation(f32::INFINITY),
            "FieldSpec::relaxation",
        ),
        (
            FieldSpec::new("heat").with_ambient(f32::NAN),
            "FieldSpec::ambient",
        ),
        (
            FieldSpec::new("heat").with_cell_size(0.0),
            "FieldSpec::cell_size",
        ),
        (
            FieldSpec::new("heat").with_cell_size(1e-4),
            "FieldSpec::cell_size",
        ),
    ];
    for (spec, what) in bad {
        let mut fields = Fields::default();
        fields
            .set_world(Rect::new(0.0, 0.0, 1000.0, 1000.0), 10.0)
            .unwrap();
        let e = fields.add(spec.clone()).unwrap_err().to_string();
        assert!(
            e.contains("field 'heat'") && e.contains(what),
            "{spec:?}: {e}"
        );
        assert!(fields.is_empty());
    }
    let mut fields = one(FieldSpec::new("heat"), 10.0);
    assert!(
        fields.add(FieldSpec::new("heat")).is_err(),
        "a second field of one name"
    );
}

#[test]
fn a_world_too_large_for_a_field_is_refused_and_nothing_changes() {
    let mut fields = one(FieldSpec::new("heat").with_cell_size(1.0), 10.0);
    fields.get_mut("heat").unwrap().values_mut()[0] = 5.0;
    let side = (MAX_FIELD_CELLS as f32).sqrt() * 2.0;
    assert!(
        fields
            .set_world(Rect::new(0.0, 0.0, side, side), 1.0)
            .is_err()
    );
    assert_eq!(fields.get("heat").unwrap().values()[0], 5.0);
    assert_eq!(fields.get("heat").unwrap().values().len(), 100);
}

#[test]
fn fields_past_the_budget_of_all_of_them_are_refused_naming_it() {
    use super::MAX_TOTAL_FIELD_CELLS;
    // Each field at its own limit: the budget of all of them holds four.
    let side = (MAX_FIELD_CELLS as f32).sqrt();
    let mut fields = Fields::default();
    fields
        .set_world(Rect::new(0.0, 0.0, side, side), 1.0)
        .unwrap();
    let per = MAX_FIELD_CELLS;
    for k in 0..MAX_TOTAL_FIELD_CELLS / per {
        fields.add(FieldSpec::new(format!("f{k}"))).unwrap();
    }
    let e = fields
        .add(FieldSpec::new("one more"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("MAX_TOTAL_FIELD_CELLS"), "{e}");
    assert_eq!(fields.total_cells(), MAX_TOTAL_FIELD_CELLS);
    // A finer cell for one of them is refused the same way, and changes nothing.
    let finer = FieldSpec::new("f0").with_cell_size(0.9);
    assert!(fields.replace(finer).is_err());
    assert_eq!(fields.get("f0").unwrap().spec().cell_size, None);
    // Neither may the world grow past it.
    let grown = Rect::new(0.0, 0.0, side, side * 1.01);
    let e = fields.set_world(grown, 1.0).unwrap_err().to_string();
    assert!(e.contains("cells"), "{e}");
    assert_eq!(fields.total_cells(), MAX_TOTAL_FIELD_CELLS);
}

#[test]
fn a_moved_world_keeps_the_values_where_they_were() {
    let mut fields = one(FieldSpec::new("heat").with_ambient(1.0), 10.0);
    fields
        .set_world(Rect::new(0.0, 0.0, 20.0, 10.0), 1.0)
        .unwrap();
    let f = fields.get("heat").unwrap();
    assert_eq!(f.values().len(), 200);
    assert!(f.values().iter().all(|&v| v == 1.0));
}

#[test]
fn a_uniform_wind_moves_a_blob_by_v_t() {
    let spec = FieldSpec::new("smoke").with_edges(FieldEdges::Closed);
    let mut fields = one(spec, 200.0);
    fields.set_wind(Vec2::new(12.0, -5.0)).unwrap();
    fields
        .get_mut("smoke")
        .unwrap()
        .deposit(Vec2::new(60.5, 120.5), 1000.0);
    fields.step(0.0);
    let centroid = |fields: &Fields| {
        let f = fields.get("smoke").unwrap();
        let cols = f.geometry().cols as usize;
        let (mut m, mut c) = (0.0f64, bevy::math::DVec2::ZERO);
        for (i, &v) in f.values().iter().enumerate() {
            let p = bevy::math::DVec2::new((i % cols) as f64 + 0.5, (i / cols) as f64 + 0.5);
            m += v as f64;
            c += p * v as f64;
        }
        c / m
    };
    let start = centroid(&fields);
    for _ in 0..180 {
        fields.step(1.0 / 60.0);
    }
    let moved = centroid(&fields) - start;
    let want = bevy::math::DVec2::new(12.0 * 3.0, -5.0 * 3.0);
    assert!((moved - want).length() < 1.0, "moved {moved}, v·t = {want}");
    let total = fields.get("smoke").unwrap().total();
    assert!(
        (total - 1000.0).abs() < 1.0,
        "the blob kept its amount: {total}"
    );
}

#[test]
fn a_bad_wind_is_refused() {
    let mut fields = one(FieldSpec::new("heat"), 10.0);
    assert!(fields.set_wind(Vec2::new(f32::NAN, 0.0)).is_err());
    assert!(fields.set_wind(Vec2::new(0.0, 1e9)).is_err());
    assert_eq!(fields.wind(), Vec2::ZERO);
}
