//! The adaptive table: its pairs against naive at every density, its fine cells, and the grids it keeps.

use bevy::prelude::*;
use rand::{RngExt, SeedableRng};

use super::{AdaptiveCells, FineGrid};
use crate::detect::list::Piece;
use crate::detect::naive::naive_contacts;

/// `n` positions in a few tight clusters (the case adaptive cells are for) and sizes.
fn clustered(n: usize, seed: u64) -> Particles {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let centres = [
        Vec2::new(-0.5, 0.1),
        Vec2::new(0.3, -0.2),
        Vec2::new(0.9, 0.4),
    ];
    (0..n)
        .map(|i| {
            let c = centres[i % 3];
            let p = c + Vec2::new(rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05));
            (p, rng.random_range(0.0..0.02))
        })
        .unzip()
}

type Particles = (Vec<Vec2>, Vec<f32>);

/// Adaptive finds exactly naive's pairs between `a` and `b`, and of `a` against itself;
/// returns how many pairs naive found between `a` and `b`.
fn assert_naive_pairs(
    cells: &mut AdaptiveCells,
    bounds: Rect,
    a: &Particles,
    b: &Particles,
    case: &str,
) -> usize {
    let mut between = 0;
    for same in [false, true] {
        let (bp, bsz) = if same { (&a.0, &a.1) } else { (&b.0, &b.1) };
        let (a_max, b_max) = (crate::sim::max_of(&a.1), crate::sim::max_of(bsz));
        let sides = ((&a.0[..], &a.1[..], a_max), (0, (&bp[..], &bsz[..], b_max)));
        let g = cells
            .build(bounds, sides.0, sides.1, same)
            .expect("particles on each side");
        let mut piece = Piece::default();
        cells.scan(&g, &a.0, &a.1, 0..a.0.len(), &mut piece);
        let mut found: Vec<(u32, u32)> = piece.pairs().collect();
        let mut naive: Vec<(u32, u32)> = Vec::new();
        naive_contacts(&a.0, &a.1, bp, bsz, same, &mut naive);
        // A same-system pair may come in either order.
        for v in [&mut found, &mut naive] {
            if same {
                v.iter_mut().for_each(|p| *p = (p.0.min(p.1), p.0.max(p.1)));
            }
            v.sort_unstable();
        }
        assert_eq!(found, naive, "{case}, same {same}");
        if !same {
            between = naive.len();
            assert_naive_marks(cells, &g, a, &naive, case);
        }
    }
    between
}

/// Adaptive's marking scan (no list) of `a` on the grid `g` marks exactly the particles of
/// `a` in naive's pairs `naive` and counts them all: over the whole of `a` and over a part
/// that starts at a word boundary, as the chunks do.
fn assert_naive_marks(
    cells: &AdaptiveCells,
    g: &FineGrid,
    a: &Particles,
    naive: &[(u32, u32)],
    case: &str,
) {
    let n = a.0.len();
    for range in [0..n, (n / 2) / 64 * 64..n] {
        let mut words = vec![0u64; range.len().div_ceil(64)];
        let count = cells.touch(g, &a.0, &a.1, range.clone(), &mut words);
        let marked: Vec<u32> = (0..range.len())
            .filter(|&k| words[k / 64] >> (k % 64) & 1 == 1)
            .map(|k| (range.start + k) as u32)
            .collect();
        let inside = naive.iter().filter(|p| range.contains(&(p.0 as usize)));
        let mut expected: Vec<u32> = inside.clone().map(|p| p.0).collect();
        expected.dedup();
        assert_eq!(marked, expected, "{case}: the marks of {range:?}");
        assert_eq!(
            count,
            inside.count() as u64,
            "{case}: the count of {range:?}"
        );
    }
}

#[test]
fn adaptive_contacts_are_the_naive_pairs() {
    let bounds = Rect::new(-1.0, -0.5, 1.0, 0.5);
    let mut cells = AdaptiveCells::default();
    for seed in 0..3 {
        let (a, b) = (clustered(1200, seed), clustered(800, seed + 7));
        let found = assert_naive_pairs(&mut cells, bounds, &a, &b, &format!("seed {seed}"));
        assert!(found > 0);
    }
}

/// `n` positions uniformly over `bounds`, all of size `size`.
fn uniform(n: usize, bounds: Rect, size: f32, seed: u64) -> Particles {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let x = rng.random_range(bounds.min.x..bounds.max.x);
            (
                Vec2::new(x, rng.random_range(bounds.min.y..bounds.max.y)),
                size,
            )
        })
        .unzip()
}

#[test]
fn fine_cells_are_narrow_rows_when_dense_and_few_when_sparse() {
    let bounds = Rect::new(-1.0, -0.5, 1.0, 0.5);
    let d = 0.01;
    // 1.4 particles a d² (the dense soup): cells a quarter of d wide, rows 2.25 d tall (both
    // made a little smaller to divide the world).
    let dense = super::fine_layout(bounds, d, 28_000);
    let near = |size: f32, wanted: f32| size <= wanted && size > 0.98 * wanted;
    assert!(near(dense.cell_size, super::CELL_WIDTH * d), "{dense:?}");
    assert!(near(dense.cell_height, super::ROW_HEIGHT * d), "{dense:?}");
    assert!(dense.cell_height > dense.cell_size, "{dense:?}");
    // 0.005 a d²: at most one cell for two particles (plus the floor of 64), before the
    // columns and rows are rounded up to whole numbers (⌈a⌉⌈b⌉ < ab + ⌈a⌉ + ⌈b⌉ + 1).
    let sparse = super::fine_layout(bounds, d, 100);
    let rounding = (sparse.cols + sparse.rows + 1) as usize;
    assert!(sparse.cells() <= 100 / 2 + 64 + rounding, "{sparse:?}");
}

/// A world about one window wide: a row's run ends right where the next row's begins, so
/// a row's last block reads into the next row's run and must mask those lanes.
#[test]
fn adaptive_contacts_are_the_naive_pairs_when_rows_are_one_window_wide() {
    let bounds = Rect::new(-0.02, -0.5, 0.02, 0.5);
    let mut cells = AdaptiveCells::default();
    for seed in 0..3 {
        let a = uniform(2000, bounds, 0.02, 20 + seed);
        let b = uniform(2000, bounds, 0.015, 30 + seed);
        let found = assert_naive_pairs(&mut cells, bounds, &a, &b, &format!("seed {seed}"));
        assert!(found > 0);
    }
}

/// A kept grid whose particles all moved the same way: the windows widened by the drift span
/// three rows where a window of two would miss the contacts of particles sorted a row below.
#[test]
fn kept_grids_give_the_naive_pairs_when_windows_span_three_rows() {
    let bounds = Rect::new(-1.0, -0.5, 1.0, 0.5);
    let mut cells = AdaptiveCells::default();
    let a = uniform(9000, bounds, 0.02, 50);
    let mut b = uniform(9000, bounds, 0.015, 51);
    // A tenth of the contact distance (0.0175) a tick, upwards: after two ticks the windows
    // are 2.4 contact distances tall, taller than a row.
    let mut widest = 0.0f32;
    for tick in 0..3 {
        let found = assert_naive_pairs(&mut cells, bounds, &a, &b, &format!("tick {tick}"));
        assert!(found > 0);
        widest = widest.max(cells.searched[0].drift);
        b.0.iter_mut().for_each(|p| p.y += 0.00175);
    }
    let d = 0.0175;
    assert!(
        2.0 * (d + widest) > super::ROW_HEIGHT * d,
        "windows {} tall",
        2.0 * (d + widest) / d
    );
}

/// A kept grid gives naive's pairs tick after tick while the searched particles drift (the
/// windows widened by the drift), and is sorted again when they drift too far, jump, are
/// shuffled in their pool, or move from a position that is not a number.
#[test]
fn kept_grids_give_the_naive_pairs_as_particles_move() {
    let bounds = Rect::new(-1.0, -0.5, 1.0, 0.5);
    let mut cells = AdaptiveCells::default();
    let a = uniform(3000, bounds, 0.02, 40);
    let mut b = uniform(3000, bounds, 0.015, 41);
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(42);
    // Up to a tenth of the contact distance (0.0175) a tick on each axis.
    let step = 0.0018;
    let velocity: Vec<Vec2> = (0..b.0.len())
        .map(|_| Vec2::new(rng.random_range(-step..step), rng.random_range(-step..step)))
        .collect();
    let (mut kept, mut sorted) = (0, 0);
    for tick in 0..48 {
        for (p, v) in b.0.iter_mut().zip(&velocity) {
            *p += *v;
        }
        match tick {
            12 => b.0[5] += Vec2::new(0.4, 0.2),
            20 => {
                let order: Vec<usize> = (0..b.0.len()).map(|k| (k * 7 + 3) % 3000).collect();
                b = (order.iter().map(|&k| b.0[k]).collect(), b.1.clone());
            }
            30 => b.0[9] = Vec2::NAN,
            31 => b.0[9] = a.0[100],
            _ => {}
        }
        let found = assert_naive_pairs(&mut cells, bounds, &a, &b, &format!("tick {tick}"));
        assert!(found > 0);
        match cells.searched[0].drift > 0.0 {
            true => kept += 1,
            false => sorted += 1,
        }
    }
    assert!(kept >= 24 && sorted >= 8, "kept {kept}, sorted {sorted}");
}

#[test]
fn adaptive_contacts_are_the_naive_pairs_at_every_density() {
    let bounds = Rect::new(-1.0, -0.5, 1.0, 0.5);
    let mut cells = AdaptiveCells::default();
    // From about 0.01 to 3 contacts a particle; a system against another and against itself.
    for (k, n) in [30, 300, 3000, 9000].into_iter().enumerate() {
        let a = uniform(n, bounds, 0.02, k as u64);
        let b = uniform(n, bounds, 0.015, 10 + k as u64);
        let found = assert_naive_pairs(&mut cells, bounds, &a, &b, &format!("n {n}"));
        assert!(n < 300 || found > 0, "n {n}: no contacts to compare");
    }
}
