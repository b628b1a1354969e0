//! Exact methods against naive: every layout, cell size and pair of systems.

use super::*;

/// A layout kind for the agreement test.
#[derive(Clone, Copy, Debug)]
enum Layout {
    Uniform,
    CellBorders,
    WorldEdges,
    Large,
    OneCell,
}

fn layout(kind: Layout, n: usize, seed: u64, cell: f32) -> ParticlePool {
    let mut rng = stream_rng(seed, kind as u64, n as u64);
    let b = THESIS_BOUNDS;
    let mut pool = ParticlePool::new(n);
    for _ in 0..n {
        let u = |rng: &mut rand::rngs::Xoshiro256PlusPlus| rng.random::<f32>();
        let (pos, size) = match kind {
            Layout::Uniform => (
                Vec2::new(
                    b.min.x + u(&mut rng) * b.width(),
                    b.min.y + u(&mut rng) * b.height(),
                ),
                0.005 + 0.03 * u(&mut rng),
            ),
            Layout::CellBorders => {
                // Exactly on grid lines, or a hair either side.
                let cx = (u(&mut rng) * 80.0).floor();
                let cy = (u(&mut rng) * 44.0).floor();
                let jitter = [0.0, 1e-6, -1e-6][(u(&mut rng) * 3.0) as usize % 3];
                (
                    b.min + Vec2::new(cx * cell + jitter, cy * cell + u(&mut rng) * cell),
                    0.02 + 0.03 * u(&mut rng),
                )
            }
            Layout::WorldEdges => (
                // Around and beyond the edges.
                Vec2::new(
                    if u(&mut rng) < 0.5 { b.min.x } else { b.max.x } + (u(&mut rng) - 0.5) * 0.3,
                    b.min.y + u(&mut rng) * b.height() + (u(&mut rng) - 0.5) * 0.5,
                ),
                0.01 + 0.04 * u(&mut rng),
            ),
            Layout::Large => (
                Vec2::new(
                    b.min.x + u(&mut rng) * b.width(),
                    b.min.y + u(&mut rng) * b.height(),
                ),
                // Some much larger than a cell.
                if u(&mut rng) < 0.1 {
                    0.2 + 0.3 * u(&mut rng)
                } else {
                    0.01
                },
            ),
            Layout::OneCell => (
                Vec2::new(
                    0.3 + u(&mut rng) * cell * 0.99,
                    -0.2 + u(&mut rng) * cell * 0.99,
                ),
                0.002 + 0.01 * u(&mut rng),
            ),
        };
        pool.spawn(still(pos, size));
    }
    pool
}

#[test]
fn every_exact_method_finds_exactly_the_naive_contacts() {
    let exact: Vec<DetectionMethod> = DetectionMethod::DETECTING
        .into_iter()
        .filter(|m| m.is_exact())
        .collect();
    let mut checked = 0;
    for kind in [
        Layout::Uniform,
        Layout::CellBorders,
        Layout::WorldEdges,
        Layout::Large,
        Layout::OneCell,
    ] {
        for seed in 0..6u64 {
            for cell in [1.0 / 24.0, 0.013, 0.2] {
                let n = if matches!(kind, Layout::OneCell) {
                    150
                } else {
                    600
                };
                let pools = [
                    layout(kind, n, seed, cell),
                    layout(kind, n / 2 + 7, seed + 100, cell),
                ];
                for (a, b) in [(0, 1), (1, 0), (0, 0), (1, 1)] {
                    let reference = contacts(DetectionMethod::Naive, &pools, a, b, cell);
                    for &m in &exact {
                        let got = contacts(m, &pools, a, b, cell);
                        assert_eq!(
                            got, reference,
                            "{m:?} on {kind:?}, seed {seed}, cell {cell}, pair ({a},{b})"
                        );
                    }
                    checked += reference.len();
                }
            }
        }
    }
    assert!(checked > 10_000, "the layouts produce contacts ({checked})");
}

#[test]
fn soup_contacts_agree_across_methods_through_the_plugin() {
    let mut counts = Vec::new();
    for m in DetectionMethod::DETECTING
        .into_iter()
        .filter(|m| m.is_exact())
    {
        let scene = bevy_ips::scenes::scene(
            "soup3",
            SceneParams {
                n: 800,
                ..default()
            },
        )
        .unwrap();
        let mut app = app_with(scene.config(IpsConfig {
            seed: 4,
            method: m,
            ..IpsConfig::thesis()
        }));
        scene.spawn_in(app.world_mut());
        tick(&mut app, 30);
        counts.push((m, app.world().resource::<IpsStats>().total_contacts));
    }
    assert!(counts[0].1 > 0);
    assert!(counts.iter().all(|c| c.1 == counts[0].1), "{counts:?}");
}

/// Detect-only rules need only which of their subjects touch: detection marks them without
/// listing the pairs (the adaptive method as it scans, the others from their lists). The
/// contacts counted and the subjects that react are those of the listed pairs, serially and in
/// parallel chunks (40,000 a system is past the parallel threshold).
#[test]
fn unlisted_pairs_mark_the_same_subjects_as_listed_ones() {
    for n in [2000, 40_000] {
        let mut seen = Vec::new();
        for m in [
            DetectionMethod::Naive,
            DetectionMethod::Grid,
            DetectionMethod::Adaptive,
        ] {
            if m == DetectionMethod::Naive && n > 2000 {
                continue;
            }
            for listed in [false, true] {
                let scene =
                    bevy_ips::scenes::scene("soup2", SceneParams { n, ..default() }).unwrap();
                let mut app = app_with(scene.config(IpsConfig {
                    seed: 9,
                    method: m,
                    ..IpsConfig::thesis()
                }));
                scene.spawn_in(app.world_mut());
                if listed {
                    let mut requests = app.world_mut().resource_mut::<ContactRequests>();
                    requests.add("red", "yellow");
                }
                tick(&mut app, 4);
                let set = app.world().resource::<ContactSet>();
                assert_eq!(set.pairs().len(), 1);
                assert_eq!(set.pairs()[0].is_listed(), listed, "{m:?}");
                assert_eq!(set.between(0, 1).is_some(), listed, "{m:?}");
                let stats = app.world().resource::<IpsStats>();
                seen.push((
                    m,
                    listed,
                    stats.total_contacts,
                    stats.reactions_of("red meets"),
                ));
            }
        }
        assert!(seen[0].2 >= seen[0].3 && seen[0].3 > 0, "{seen:?}");
        assert!(
            seen.iter().all(|s| (s.2, s.3) == (seen[0].2, seen[0].3)),
            "n {n}: {seen:?}"
        );
    }
}
