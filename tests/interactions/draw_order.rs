//! The draw order: each system's particles are drawn in spawn order whatever order the grid has
//! put its pool in, the order is kept while no pool's indices change, and it is made again when
//! one does.

use bevy_ips::render::{DrawOrderScratch, ExtractedParticles, extract_particles_from};
use bevy_ips::sim::{DeathCause, ParticlePool, Preset};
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
        ..default()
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
