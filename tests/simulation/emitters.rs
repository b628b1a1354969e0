//! Emitters: rates, bursts, prefill, random streams.

use super::*;

pub(crate) fn emitter_app(rate: f32) -> App {
    let mut app = app(1);
    let mut p = Preset::new("e", 100_000);
    p.template.lifetime = UniformF32::constant(1000.0);
    p.emitter = Some((
        Emitter::new(
            EmitterShape::Point {
                spread: Vec2::splat(0.1),
            },
            rate,
        ),
        Vec2::ZERO,
    ));
    p.spawn_in(app.world_mut());
    app
}

#[test]
fn emission_over_ten_seconds_matches_the_rate() {
    for rate in [400.0f32, 33.3, 7.5] {
        let mut app = emitter_app(rate);
        tick(&mut app, 600);
        let spawned = pool(&app, "e").counters().spawned as f32;
        let expected = rate * 10.0;
        assert!(
            (spawned - expected).abs() <= 0.01 * expected,
            "rate {rate}: spawned {spawned}, expected {expected}"
        );
    }
}

#[test]
fn first_tick_emits_no_startup_burst() {
    // Two seconds of simulated time pass before the emitter exists: it must not catch up on
    // them, only emit for the tick it is alive in.
    let mut app = app(1);
    tick(&mut app, 120);
    let mut p = Preset::new("e", 100_000);
    p.emitter = Some((
        Emitter::new(EmitterShape::Point { spread: Vec2::ZERO }, 600.0),
        Vec2::ZERO,
    ));
    p.spawn_in(app.world_mut());
    tick(&mut app, 1);
    assert_eq!(
        pool(&app, "e").counters().spawned,
        10,
        "600/s for one 1/60 s tick"
    );
}

#[test]
fn bursts_and_prefill() {
    let mut app = app(3);
    let mut p = Preset::new("b", 50);
    p.template.lifetime = UniformF32::constant(100.0);
    p.emitter = Some((
        Emitter::new(EmitterShape::Point { spread: Vec2::ZERO }, 0.0),
        Vec2::ZERO,
    ));
    p.spawn_in(app.world_mut());
    let mut q = app.world_mut().query::<&mut Emitter>();
    q.single_mut(app.world_mut()).unwrap().burst(7);
    tick(&mut app, 3);
    assert_eq!(pool(&app, "b").len(), 7);

    let mut app = common::app(3);
    presets::thesis::soup("s", THESIS_BOUNDS, 123, Color::WHITE).spawn_in(app.world_mut());
    tick(&mut app, 5);
    assert_eq!(pool(&app, "s").len(), 123);
}

#[test]
fn negative_rate_is_an_error() {
    let e = Emitter::try_new(EmitterShape::Point { spread: Vec2::ZERO }, -1.0).unwrap_err();
    assert!(e.to_string().contains("Emitter::rate"), "{e}");
    let e = Emitter::try_new(EmitterShape::Point { spread: Vec2::ZERO }, f32::NAN).unwrap_err();
    assert!(
        e.to_string().contains("Emitter::rate must be finite"),
        "{e}"
    );
}

#[test]
fn presets_have_the_thesis_parameters() {
    let f = presets::thesis::fire();
    assert_eq!(f.capacity, 5000);
    let (e, pos) = f.emitter.unwrap();
    assert_eq!((e.rate, pos), (400.0, Vec2::new(0.0, -0.8)));
    assert_eq!(f.template.lifetime, UniformF32::new(3.0, 10.0));
    assert_eq!(f.template.size, UniformF32::new(0.01, 0.03));
    let r = presets::thesis::rain(THESIS_BOUNDS);
    assert_eq!(r.acceleration.unwrap().0, Vec2::new(0.0, -0.8));
    assert_eq!(r.template.velocity_y, UniformF32::new(-1.0, -0.7));
    let s = presets::thesis::snow(THESIS_BOUNDS);
    assert_eq!(s.emitter.unwrap().0.rate, 50.0);
    assert_eq!(s.template.lifetime, UniformF32::constant(30.0));
    assert_eq!(
        presets::thesis::steam().template.lifetime,
        UniformF32::new(1.0, 3.0)
    );
}

#[test]
fn rates_beyond_the_bound_are_refused_naming_the_field_and_value() {
    let shape = EmitterShape::Point { spread: Vec2::ZERO };
    for rate in [1e12f32, f32::MAX, f32::INFINITY] {
        let e = Emitter::try_new(shape, rate).unwrap_err().to_string();
        assert!(e.contains("Emitter::rate"), "{e}");
        assert!(e.contains(&format!("{}", rate as f64)), "{e}");
    }
    assert!(Emitter::try_new(shape, Emitter::MAX_RATE).is_ok());
}

#[test]
fn emission_is_bounded_by_the_room_and_counts_the_rest_as_dropped() {
    // The highest rate into a pool of 10: 16.7 million a tick are wanted, 10 fit; the rest are
    // dropped without being drawn (a loop over them would take minutes), and the books balance.
    let mut app = common::app(1);
    let mut p = Preset::new("full", 10);
    p.template.lifetime = UniformF32::constant(1000.0);
    p.emitter = Some((
        Emitter::new(
            EmitterShape::Point { spread: Vec2::ZERO },
            Emitter::MAX_RATE,
        ),
        Vec2::ZERO,
    ));
    p.spawn_in(app.world_mut());
    let mut q = app.world_mut().query::<&mut Emitter>();
    q.single_mut(app.world_mut()).unwrap().burst(u32::MAX);
    tick(&mut app, 3);
    let c = *pool(&app, "full").counters();
    assert_eq!(c.spawned, 10);
    let wanted = 3.0 * Emitter::MAX_RATE as f64 / 60.0 + u32::MAX as f64;
    // The accumulator is an f32: at 16.7 million a tick it is exact to a few particles.
    assert!(
        (c.dropped as f64 - (wanted - 10.0)).abs() < 1e-6 * wanted,
        "dropped {}",
        c.dropped
    );
}
