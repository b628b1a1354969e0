//! Probabilistic triggers: frequencies match their formulas.

use super::*;

/// Runs a detect-only probabilistic rule on still particles for `ticks` and returns
/// (observed triggers, expected, variance).
fn measure(
    layout: &[(&str, Vec<Vec2>)],
    rule: ReactionRule,
    ticks: u64,
    expected_p: impl Fn(Vec2) -> f64,
) -> (f64, f64, f64) {
    let mut app = app(77);
    for (name, positions) in layout {
        let e = Preset::new(name.to_string(), positions.len().max(1)).spawn_in(app.world_mut());
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        for p in positions {
            pool.spawn(still(*p, 0.001));
        }
    }
    let subject = rule.subject.clone();
    let name = rule.name.clone();
    app.world_mut().resource_mut::<ReactionRules>().add(rule);
    app.world_mut()
        .insert_resource(DetectionMethod::Probabilistic);
    tick(&mut app, ticks);
    let positions = &layout.iter().find(|(n, _)| *n == subject).unwrap().1;
    let (mut mean, mut var) = (0.0, 0.0);
    for p in positions {
        let q = expected_p(*p);
        mean += q * ticks as f64;
        var += q * (1.0 - q) * ticks as f64;
    }
    let got = app.world().resource::<IpsStats>().reactions_of(&name) as f64;
    (got, mean, var)
}

fn cell_centre(cx: i32, cy: i32) -> Vec2 {
    let c = 1.0 / 24.0;
    THESIS_BOUNDS.min + Vec2::new((cx as f32 + 0.5) * c, (cy as f32 + 0.5) * c)
}

#[test]
fn own_cell_probability_matches_count_over_total() {
    // Cells with different mixes: subject a, partner b, bystander c.
    let mixes = [(30, 10, 0), (5, 20, 5), (12, 0, 3), (8, 8, 8), (1, 40, 0)];
    let mut a = Vec::new();
    let mut b = Vec::new();
    let mut c = Vec::new();
    for (k, &(na, nb, nc)) in mixes.iter().enumerate() {
        let centre = cell_centre(10 + 3 * k as i32, 20);
        a.extend((0..na).map(|i| centre + Vec2::new(i as f32 * 1e-4, 0.0)));
        b.extend((0..nb).map(|i| centre + Vec2::new(0.0, i as f32 * 1e-4)));
        c.extend((0..nc).map(|i| centre - Vec2::new(i as f32 * 1e-4, 0.0)));
    }
    let probability = |p: Vec2| {
        let k = mixes
            .iter()
            .enumerate()
            .find(|(k, _)| cell_centre(10 + 3 * *k as i32, 20).distance(p) < 0.01)
            .unwrap()
            .1;
        k.1 as f64 / (k.0 + k.1 + k.2) as f64
    };
    let rule = ReactionRule::probabilistic(
        "a meets b",
        "a",
        &[("b", 1.0)],
        Kernel::own_cell(),
        Outcome::Detect,
    );
    let (got, mean, var) = measure(&[("a", a), ("b", b), ("c", c)], rule, 200, probability);
    assert!(
        (got - mean).abs() <= 4.0 * var.sqrt(),
        "observed {got}, expected {mean} ± {}",
        4.0 * var.sqrt()
    );
}

#[test]
fn snow_kernel_probability_matches_the_thesis_formula() {
    // Snow flakes at (20, 30); fire and steam in the rows below and beside.
    let snow: Vec<Vec2> = (0..20)
        .map(|i| cell_centre(20, 30) + Vec2::new(i as f32 * 1e-4, 0.0))
        .collect();
    let mut fire = Vec::new();
    let mut steam = Vec::new();
    let mut rain = Vec::new();
    let placements = [
        (0, 0, 3, 1, 2),
        (0, -1, 4, 0, 0),
        (-3, -2, 6, 2, 1),
        (4, -4, 9, 0, 3),
        (1, -5, 50, 0, 0),
        (5, -1, 50, 0, 0),
    ];
    for &(dx, dy, f, s, r) in &placements {
        let c = cell_centre(20 + dx, 30 + dy);
        fire.extend((0..f).map(|i| c + Vec2::new(0.0, i as f32 * 1e-4)));
        steam.extend((0..s).map(|i| c - Vec2::new(0.0, i as f32 * 1e-4)));
        rain.extend((0..r).map(|i| c + Vec2::new(i as f32 * 1e-4, 1e-4)));
    }
    // The formula written out independently: eff = F + St/2 over the own cell, plus
    // F/r² + St/(2r²) over the 4 rows below × 9 columns; effT = all counts over the same cells.
    let (mut eff, mut eff_t) = (0.0f64, 0.0f64);
    for &(dx, dy, f, s, r) in &placements {
        let own = dx == 0 && dy == 0;
        let inside = (-4..0).contains(&dy) && dx.abs() <= 4;
        if !(own || inside) {
            continue;
        }
        let w = if own { 1.0 } else { 1.0 / (dy * dy) as f64 };
        eff += w * (f as f64 + s as f64 / 2.0);
        eff_t += (f + s + r) as f64;
    }
    eff_t += snow.len() as f64;
    let p = eff / eff_t;
    let rule = ReactionRule::probabilistic(
        "snow melts",
        "snow",
        &[("fire", 1.0), ("steam", 0.5)],
        Kernel::below(4, 4),
        Outcome::Detect,
    );
    let layout = [
        ("snow", snow),
        ("fire", fire),
        ("steam", steam),
        ("rain", rain),
    ];
    let (got, mean, var) = measure(&layout, rule, 300, |_| p);
    assert!(p > 0.05 && p < 0.95, "a useful probability: {p}");
    assert!(
        (got - mean).abs() <= 4.0 * var.sqrt(),
        "observed {got}, expected {mean} ± {}",
        4.0 * var.sqrt()
    );
}
