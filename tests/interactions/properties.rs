//! Property tests of contact detection: over random layouts — uniform, clustered into a few
//! cells, on cell edges and corners, outside the bounds, coincident points, mixed sizes, in thin
//! bands along the world's four edges — every exact method finds naive's pair set; above naive's
//! reach (up to 100k a system, where the searches split over the compute pool) adaptive finds the
//! grid's.

use proptest::prelude::*;

use super::*;

/// Layout kinds.
const KINDS: u8 = 7;

/// A pool of `n` still particles of layout `kind` (see the module docs), sizes scaled by
/// `size_scale`.
fn layout(kind: u8, n: usize, seed: u64, cell: f32, size_scale: f32) -> ParticlePool {
    let mut rng = stream_rng(seed, kind as u64, n as u64);
    let b = THESIS_BOUNDS;
    let mut u = move || rng.random::<f32>();
    let anywhere = |u: &mut dyn FnMut() -> f32| {
        Vec2::new(b.min.x + u() * b.width(), b.min.y + u() * b.height())
    };
    // Clusters and coincident groups grow with `n`, so the density stays that of 1500.
    let spread = 0.06 * (n as f32 / 1500.0).sqrt().max(1.0);
    let points = (n / 20).max(5);
    let mut pool = ParticlePool::new(n);
    for k in 0..n {
        let (pos, size) = match kind {
            0 => (anywhere(&mut u), 0.005 + 0.03 * u()),
            1 => {
                // Three tight clusters, a few cells each.
                let c = [
                    Vec2::new(-0.7, 0.2),
                    Vec2::new(0.1, -0.3),
                    Vec2::new(1.2, 0.6),
                ][k % 3];
                (c + (Vec2::new(u(), u()) - 0.5) * spread, 0.002 + 0.01 * u())
            }
            2 => {
                // On grid lines and corners, or a hair either side.
                let (cx, cy) = ((u() * 80.0).floor(), (u() * 44.0).floor());
                let jitter =
                    |u: &mut dyn FnMut() -> f32| [0.0, 1e-6, -1e-6][(u() * 3.0) as usize % 3];
                let corner = u() < 0.5;
                let y = if corner { cy * cell } else { (cy + u()) * cell };
                let p = b.min + Vec2::new(cx * cell + jitter(&mut u), y + jitter(&mut u));
                (p, 0.01 + 0.03 * u())
            }
            3 => {
                // Around and beyond every edge.
                let p = anywhere(&mut u) * (1.0 + 0.4 * u());
                (p, 0.01 + 0.03 * u())
            }
            4 => {
                // Coincident: about twenty particles at each of a lattice of exact points.
                let q = k % points;
                let (col, row) = ((q % 100) as f32, (q / 100) as f32);
                (b.min + Vec2::new(col + 0.5, row + 0.5) * 0.03, 0.005)
            }
            5 => {
                // Mostly small, a few far larger than a cell.
                let size = if u() < 0.05 { 0.2 + 0.3 * u() } else { 0.005 };
                (anywhere(&mut u), size)
            }
            _ => {
                // In thin bands along the world's four edges (no method detects contacts across
                // a wrap seam: effects refuse `Wrap` on the systems of a contact rule).
                let side = (u() * 4.0) as u32;
                let t = u();
                let d = 0.02 * u();
                let p = match side {
                    0 => Vec2::new(b.min.x + d, b.min.y + t * b.height()),
                    1 => Vec2::new(b.max.x - d, b.min.y + t * b.height()),
                    2 => Vec2::new(b.min.x + t * b.width(), b.min.y + d),
                    _ => Vec2::new(b.min.x + t * b.width(), b.max.y - d),
                };
                (p, 0.005 + 0.02 * u())
            }
        };
        pool.spawn(still(pos, size * size_scale));
    }
    pool
}

const CELLS: [f32; 3] = [1.0 / 24.0, 0.013, 0.2];

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn exact_methods_find_the_naive_pairs(
        kind in 0..KINDS,
        na in 1usize..1500,
        nb in 1usize..800,
        seed in any::<u64>(),
        cell in 0..CELLS.len(),
    ) {
        let cell = CELLS[cell];
        let pools = [layout(kind, na, seed, cell, 1.0), layout(kind, nb, seed ^ 1, cell, 1.0)];
        for (a, b) in [(0, 1), (1, 0), (0, 0)] {
            let naive = contacts(DetectionMethod::Naive, &pools, a, b, cell);
            for m in [DetectionMethod::Grid, DetectionMethod::Adaptive] {
                prop_assert_eq!(&contacts(m, &pools, a, b, cell), &naive, "{:?} ({}, {})", m, a, b);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// A searched side above the parallel threshold against a small one: naive still reaches.
    #[test]
    fn the_parallel_searches_find_the_naive_pairs(
        kind in 0..KINDS,
        na in 33_000usize..40_000,
        nb in 1usize..300,
        seed in any::<u64>(),
    ) {
        let cell = 1.0 / 24.0;
        let pools = [layout(kind, na, seed, cell, 0.5), layout(kind, nb, seed ^ 1, cell, 0.5)];
        let naive = contacts(DetectionMethod::Naive, &pools, 0, 1, cell);
        for m in [DetectionMethod::Grid, DetectionMethod::Adaptive] {
            prop_assert_eq!(&contacts(m, &pools, 0, 1, cell), &naive, "{:?}", m);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    /// Up to 100k a side, beyond naive's reach: adaptive against the grid (itself checked
    /// against naive above).
    #[test]
    fn large_layouts_agree_between_grid_and_adaptive(
        kind in 0..KINDS,
        na in 50_000usize..100_000,
        nb in 50_000usize..100_000,
        seed in any::<u64>(),
    ) {
        let cell = 1.0 / 24.0;
        let pools = [layout(kind, na, seed, cell, 0.2), layout(kind, nb, seed ^ 1, cell, 0.2)];
        for (a, b) in [(0, 1), (1, 1)] {
            let grid = contacts(DetectionMethod::Grid, &pools, a, b, cell);
            let adaptive = contacts(DetectionMethod::Adaptive, &pools, a, b, cell);
            prop_assert_eq!(adaptive, grid, "({}, {})", a, b);
        }
    }
}
