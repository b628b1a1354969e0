//! The draw order: each system's particles are drawn in spawn order whatever order the grid has
//! put its pool in, the order is kept while no pool's indices change, and it is made again when
//! one does.

use bevy_ips::sim::{DeathCause, ParticlePool, Preset};
use bevy_ips::testing::{DrawOrderScratch, ExtractedParticles, extract_particles_from};
use rand::{RngExt, SeedableRng};

use super::*;

/// The drawn positions, slot by slot.
fn drawn(out: &ExtractedParticles) -> Vec<[f32; 2]> {
    out.order
        .iter()
        .map(|&i| out.instances[i as usize].position)
        .collect()
}

#[test]
fn particles_are_drawn_in_spawn_order_after_the_grid_sorts_the_pool() {
    let mut app = app_with(IpsConfig {
        seed: 2,
        method: DetectionMethod::Grid,
        ..IpsConfig::thesis()
    });
    let e = Preset::new("dots", 1000).spawn_in(app.world_mut());
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(9);
    let mut spawned = Vec::new();
    let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
    for _ in 0..600 {
        let p = Vec2::new(rng.random_range(-1.7..1.7), rng.random_range(-0.9..0.9));
        pool.spawn(still(p, 0.01));
        spawned.push(p.to_array());
    }
    tick(&mut app, 3);
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    assert!(
        pool.ids().windows(2).any(|w| w[0] > w[1]),
        "the grid did not reorder the pool: the test would prove nothing"
    );
    let (mut out, mut scratch) = (ExtractedParticles::default(), DrawOrderScratch::default());
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(out.order_changed);
    assert_eq!(out.instances.len(), spawned.len(), "every particle lives");
    assert!(drawn(&out) == spawned, "not drawn in spawn order");
    // Nothing rearranged: the order is kept, not made again.
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(
        !out.order_changed,
        "the order was made again with nothing changed"
    );
    assert!(drawn(&out) == spawned);
    // A death moves a particle: the order is made again, still in spawn order.
    let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
    let first = pool.ids().iter().position(|&id| id == 0).unwrap();
    pool.kill(first, DeathCause::Age);
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(out.order_changed);
    assert!(
        drawn(&out) == spawned[1..],
        "the oldest gone, the rest in spawn order"
    );
}

#[test]
fn a_frame_without_a_tick_packs_nothing_and_draws_the_same() {
    let mut app = app(4);
    let e = Preset::new("sparks", 500).spawn_in(app.world_mut());
    let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
    for k in 0..300 {
        let mut p = still(Vec2::new(k as f32 * 0.01 - 1.5, 0.0), 0.02);
        p.velocity = Vec2::new(0.3, 0.1);
        pool.spawn(p);
    }
    tick(&mut app, 2);
    let (mut out, mut scratch) = (ExtractedParticles::default(), DrawOrderScratch::default());
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(out.packed, "the first frame packs");
    let first = out.instances.clone();
    // The next frame, with no tick between: nothing packed, the same instances drawn as a
    // fresh extraction of the same state makes.
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(
        !out.packed,
        "a frame between ticks packed the particles again"
    );
    let (mut fresh, mut fresh_scratch) =
        (ExtractedParticles::default(), DrawOrderScratch::default());
    extract_particles_from(app.world_mut(), &mut fresh, &mut fresh_scratch);
    assert!(out.instances == first && fresh.instances == first);
    // A tick moves them: packed again.
    tick(&mut app, 1);
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(out.packed, "a frame after a tick did not pack");
    assert!(out.instances[0].position[0] > first[0].position[0]);
    // A look added, then taken away, without a tick: packed each time, in the look's colours.
    let red = ColorOverLife::new([(0.0, Color::srgb(1.0, 0.0, 0.0))]).unwrap();
    app.world_mut().entity_mut(e).insert(red);
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(out.packed, "a new curve was not drawn");
    let rgb = |out: &ExtractedParticles| {
        let c = out.drawn(0).expect("a particle").color;
        [c.red, c.green, c.blue]
    };
    assert_eq!(rgb(&out), [1.0, 0.0, 0.0]);
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(!out.packed);
    app.world_mut().entity_mut(e).remove::<ColorOverLife>();
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert!(out.packed, "a removed curve was still drawn");
    assert_eq!(rgb(&out), [1.0, 1.0, 1.0]);
}

#[test]
fn only_turned_systems_have_a_life_word_a_particle() {
    let mut app = app(5);
    let plain = Preset::new("plain", 100).spawn_in(app.world_mut());
    let turned = Preset::new("turned", 100).spawn_in(app.world_mut());
    app.world_mut()
        .entity_mut(turned)
        .insert(ParticleRotation::tumbling(2.0));
    for (e, n) in [(plain, 30), (turned, 20)] {
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        for k in 0..n {
            pool.spawn(still(Vec2::new(k as f32 * 0.02, 0.0), 0.02));
        }
    }
    tick(&mut app, 1);
    let (mut out, mut scratch) = (ExtractedParticles::default(), DrawOrderScratch::default());
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    assert_eq!(out.instances.len(), 50);
    // One table entry a system: its first particle, and whether it has life words (bit 9).
    let entries: Vec<(u32, bool)> = out
        .systems
        .iter()
        .map(|e| (e[0], e[1] & 0x200 != 0))
        .collect();
    assert_eq!(entries, [(0, false), (30, true)]);
    // Life words for the turned system's 20 particles only, each drawn at its own angle; the
    // others upright.
    assert_eq!(out.life_ranges.len(), 1);
    assert_eq!(out.life_ranges[0], 30..50);
    assert_eq!(out.lives.len(), 20);
    let angle = |i: usize| out.drawn(i).expect("a particle").angle;
    assert!((0..30).all(|i| angle(i) == 0.0));
    let angles: BTreeSet<u32> = (30..50).map(|i| angle(i).to_bits()).collect();
    assert!(angles.len() > 15, "{} distinct angles of 20", angles.len());
}
