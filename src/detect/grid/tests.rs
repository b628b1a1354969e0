//! The grid: counts and ranges against the keys, when pools are re-sorted, and its pairs against naive.

use bevy::prelude::*;
use rand::{RngExt, SeedableRng};

use super::ParticleGrid;
use crate::detect::exact::grid_contacts;
use crate::detect::naive::naive_contacts;
use crate::sim::{Particle, ParticlePool};

const BOUNDS: Rect = Rect {
    min: Vec2::new(-1.0, -0.5),
    max: Vec2::new(1.0, 0.5),
};

/// `n` particles uniformly over `BOUNDS` and a little beyond it (clamped into edge cells),
/// sizes up to `max_size`.
fn pool(n: usize, max_size: f32, seed: u64) -> ParticlePool {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut pool = ParticlePool::new(n);
    for _ in 0..n {
        let position = Vec2::new(rng.random_range(-1.1..1.1), rng.random_range(-0.6..0.6));
        pool.spawn(Particle {
            position,
            velocity: Vec2::ZERO,
            size: rng.random_range(0.0..max_size),
            life: 1.0,
            lifetime: 1.0,
            color: [255; 4],
        });
    }
    pool
}

#[test]
fn counts_and_sorted_ranges_match_the_keys() {
    let (mut a, mut b) = (pool(3000, 0.02, 1), pool(500, 0.05, 2));
    let mut grid = ParticleGrid::default();
    grid.rebuild(BOUNDS, 0.05, &mut [Some(&mut a), Some(&mut b)], true);
    assert!(grid.is_sorted());
    for (s, p) in [&a, &b].into_iter().enumerate() {
        let mut counts = vec![0u32; grid.cells()];
        for (i, pos) in p.positions().iter().enumerate() {
            let key = grid.cell_of(*pos);
            assert_eq!(grid.key(s, i), key, "the stored key is the position's");
            counts[key] += 1;
        }
        for (c, &n) in counts.iter().enumerate() {
            assert_eq!(grid.count(s, c), n);
            let range = grid.range(s, c).unwrap();
            assert_eq!(range.len(), n as usize);
            assert!(
                range.clone().all(|i| grid.key(s, i) == c),
                "cell {c} is contiguous"
            );
        }
    }
}

#[test]
fn only_a_scattered_pool_counts_as_scattered() {
    let cols = 100;
    let sorted: Vec<u32> = (0..10_000u32).map(|i| i / 3).collect();
    assert!(!super::scattered(&sorted, cols), "cell order");
    // Every particle a row or three off its place: still close.
    let drifted: Vec<u32> = sorted
        .iter()
        .enumerate()
        .map(|(i, &k)| k + (i as u32 % 4) * cols)
        .collect();
    assert!(!super::scattered(&drifted, cols), "drifted a few rows");
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(8);
    let random: Vec<u32> = (0..10_000).map(|_| rng.random_range(0..10_000)).collect();
    assert!(
        super::scattered(&random, cols),
        "emission order over the world"
    );
    assert!(!super::scattered(&[5], cols) && !super::scattered(&[], cols));
}

#[test]
fn a_scattered_pool_is_sorted_at_most_every_resort_interval() {
    use super::Order;
    let mut a = pool(5000, 0.02, 11);
    let mut grid = ParticleGrid::default();
    let keys_sorted = |grid: &ParticleGrid| grid.keys(0).is_sorted();
    grid.rebuild_with(
        BOUNDS,
        0.05,
        &mut [Some(&mut a)],
        Order::SortIfScattered { tick: 3 },
    );
    assert!(keys_sorted(&grid), "emission order is scattered: sorted");
    assert!(
        !grid.is_sorted(),
        "the cell ranges are only promised under Order::Sort"
    );
    // Another scattered pool: too soon after the last re-sort, then due again.
    for (tick, sorted) in [(4, false), (3 + crate::detect::RESORT_EVERY, true)] {
        let mut b = pool(5000, 0.02, 12);
        grid.rebuild_with(
            BOUNDS,
            0.05,
            &mut [Some(&mut b)],
            Order::SortIfScattered { tick },
        );
        assert_eq!(keys_sorted(&grid), sorted, "tick {tick}");
    }
}

#[test]
fn an_unsorted_build_counts_without_moving_particles() {
    let mut a = pool(2000, 0.02, 3);
    let before = a.positions().to_vec();
    let mut grid = ParticleGrid::default();
    grid.rebuild(BOUNDS, 0.05, &mut [Some(&mut a)], false);
    assert_eq!(a.positions(), &before[..]);
    assert!(grid.range(0, 0).is_none());
    let total: u32 = (0..grid.cells()).map(|c| grid.count(0, c)).sum();
    assert_eq!(total as usize, a.len());
}

#[test]
fn counts_follow_each_rebuild_whether_counted_at_once_or_on_first_use() {
    for at_once in [false, true] {
        let mut grid = ParticleGrid::default();
        grid.count_at_once(at_once);
        // Read after the first rebuild, then a different pool and a different cell size.
        for (seed, cell, n) in [(21, 0.05, 2000), (22, 0.05, 700), (23, 0.1, 900)] {
            let mut a = pool(n, 0.02, seed);
            grid.rebuild(BOUNDS, cell, &mut [Some(&mut a), None], false);
            let mut counts = vec![0u32; grid.cells()];
            a.positions()
                .iter()
                .for_each(|p| counts[grid.cell_of(*p)] += 1);
            let counted: Vec<u32> = (0..grid.cells()).map(|c| grid.count(0, c)).collect();
            assert_eq!(counted, counts, "seed {seed}, at once {at_once}");
            assert_eq!(grid.starts(1).len(), grid.cells() + 1);
            assert!(
                grid.starts(1).iter().all(|&s| s == 0),
                "no pool: empty cells"
            );
        }
    }
}

#[test]
fn grid_contacts_are_the_naive_pairs() {
    for (cell, seed) in [(0.01, 4), (0.05, 5), (0.3, 6)] {
        let (mut a, mut b) = (pool(1500, 0.03, seed), pool(1500, 0.06, seed + 10));
        let mut grid = ParticleGrid::default();
        grid.rebuild(BOUNDS, cell, &mut [Some(&mut a), Some(&mut b)], true);
        let mut found: Vec<(u32, u32)> = Vec::new();
        grid_contacts(&grid, 0, &a, 1, &b, &mut found);
        let mut naive: Vec<(u32, u32)> = Vec::new();
        naive_contacts(
            a.positions(),
            a.sizes(),
            b.positions(),
            b.sizes(),
            false,
            &mut naive,
        );
        found.sort_unstable();
        naive.sort_unstable();
        assert!(!naive.is_empty());
        assert_eq!(found, naive, "cell {cell}");
    }
}
