//! Pools: spawning, killing, overflow, capacity.

use super::*;

#[test]
fn spawn_and_swap_remove_kill() {
    let mut pool = ParticlePool::new(4);
    for i in 0..3 {
        assert_eq!(
            pool.spawn(still(Vec2::splat(i as f32), 0.01)),
            SpawnResult::Spawned(i)
        );
    }
    pool.kill(0, DeathCause::Age);
    // The last particle moved into slot 0.
    assert_eq!(pool.len(), 2);
    assert_eq!(pool.positions()[0], Vec2::splat(2.0));
    assert_eq!(pool.positions()[1], Vec2::splat(1.0));
    assert_eq!(pool.counters().died_of(DeathCause::Age), 1);
    assert_eq!(pool.counters().spawned, 3);
}

#[test]
fn drop_new_counts_every_dropped_spawn() {
    let mut pool = ParticlePool::new(2);
    for i in 0..5 {
        pool.spawn(still(Vec2::splat(i as f32), 0.01));
    }
    assert_eq!(pool.len(), 2);
    assert_eq!(pool.counters().dropped, 3);
    assert_eq!(pool.counters().spawned, 2);
    // The first two are kept: nothing was overwritten.
    assert_eq!(pool.positions(), &[Vec2::ZERO, Vec2::ONE]);
}

#[test]
fn replace_oldest_overwrites_the_oldest_and_counts_it() {
    let mut pool = ParticlePool::try_new(3, OverflowPolicy::ReplaceOldest).unwrap();
    for (i, life) in [5.0, 1.0, 3.0].into_iter().enumerate() {
        let mut p = still(Vec2::splat(i as f32), 0.01);
        p.lifetime = 10.0;
        p.life = life;
        pool.spawn(p);
    }
    // Index 1 has the largest age (10 - 1).
    assert_eq!(
        pool.spawn(still(Vec2::splat(9.0), 0.01)),
        SpawnResult::Replaced(1)
    );
    assert_eq!(pool.positions()[1], Vec2::splat(9.0));
    let c = pool.counters();
    assert_eq!(c.died_of(DeathCause::Replaced), 1);
    assert_eq!(c.spawned, 4);
    assert_eq!(c.spawned, pool.len() as u64 + c.died_total());
}

#[test]
fn invalid_particles_are_rejected_and_counted() {
    let mut pool = ParticlePool::new(4);
    assert_eq!(
        pool.spawn(still(Vec2::new(f32::NAN, 0.0), 0.01)),
        SpawnResult::Rejected
    );
    let mut p = still(Vec2::ZERO, 0.01);
    p.lifetime = 0.0;
    assert_eq!(pool.spawn(p), SpawnResult::Rejected);
    assert_eq!(pool.len(), 0);
    assert_eq!(pool.counters().rejected, 2);
}

#[test]
fn capacity_changes_keep_live_particles() {
    let mut pool = ParticlePool::new(10);
    for i in 0..8 {
        pool.spawn(still(Vec2::splat(i as f32), 0.01));
    }
    pool.set_capacity(3).unwrap();
    assert_eq!(pool.len(), 8, "shrinking never loses live particles");
    assert_eq!(pool.spawn(still(Vec2::ZERO, 0.01)), SpawnResult::Dropped);
    pool.set_capacity(20).unwrap();
    for _ in 0..12 {
        assert!(matches!(
            pool.spawn(still(Vec2::ZERO, 0.01)),
            SpawnResult::Spawned(_)
        ));
    }
    assert_eq!(pool.len(), 20);
    assert!(pool.set_capacity(0).is_err());
}

#[test]
fn zero_capacity_is_an_error_naming_the_field() {
    let e = ParticlePool::try_new(0, OverflowPolicy::DropNew).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bevy_ips: ParticlePool::capacity must be finite and greater than zero, got 0"
    );
}
