//! The contact budget (`IpsConfig::max_listed_contacts`) reached by one dense spot: every exact
//! method, serial and in parallel chunks, keeps the same contacts and ends in one state hash.

use bevy_ips::Execution;
use bevy_ips::sim::state_hash;

use super::*;

/// Particles of "a" (past the parallel threshold, so the search runs in several chunks) and
/// of "b", spread thin over the thesis world, plus `DENSE` of each on one spot: one chunk of
/// the search holds nearly every contact.
const SPREAD_A: usize = 40_000;
const SPREAD_B: usize = 1_500;
const DENSE: usize = 500;

fn dense_spot(method: DetectionMethod, cap: usize, serial: bool) -> (u64, u64, u64) {
    let mut app = app_with(IpsConfig {
        seed: 2,
        method,
        max_listed_contacts: cap,
        ..IpsConfig::thesis()
    });
    app.insert_resource(Execution {
        serial,
        ..default()
    });
    let mut rng = stream_rng(11, 0, 1);
    for (name, spread) in [("a", SPREAD_A), ("b", SPREAD_B)] {
        let e = Preset::new(name, spread + DENSE).spawn_in(app.world_mut());
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        for _ in 0..spread {
            let p = Vec2::new(
                rng.random_range(THESIS_BOUNDS.min.x..THESIS_BOUNDS.max.x),
                rng.random_range(THESIS_BOUNDS.min.y..THESIS_BOUNDS.max.y),
            );
            pool.spawn(still(p, 0.002));
        }
        for _ in 0..DENSE {
            let p = Vec2::new(0.3, 0.2) + Vec2::splat(rng.random_range(-0.001..0.001));
            pool.spawn(still(p, 0.01));
        }
    }
    app.world_mut()
        .resource_mut::<ReactionRules>()
        .extend([ReactionRule::annihilate("a", "b")]);
    // The first tick's contacts and those past the budget, then the state a tick later.
    tick(&mut app, 1);
    let set = app.world().resource::<ContactSet>();
    let (found, overflow) = (set.total(), set.overflow());
    tick(&mut app, 1);
    (state_hash(app.world_mut()), found, overflow)
}

#[test]
fn a_dense_spot_under_a_reached_budget_gives_naive_s_state_on_every_method_and_thread_count() {
    // The first tick's contacts, uncapped: the dense spot's DENSE² and a few from the spread.
    let (free, found, _) = dense_spot(DetectionMethod::Naive, usize::MAX, true);
    assert!(
        found as usize > DENSE * DENSE,
        "the dense spot touches ({found})"
    );
    // A budget that holds every contact (but not in a chunk's even share), and one that does not.
    let within = DENSE * DENSE + DENSE * DENSE / 2;
    for (cap, over) in [(within, false), (DENSE * DENSE / 2, true)] {
        let (want, _, dropped) = dense_spot(DetectionMethod::Naive, cap, true);
        assert_eq!(dropped > 0, over, "naive under a cap of {cap}");
        if !over {
            assert_eq!(
                want, free,
                "a budget that holds every contact changes nothing"
            );
        }
        for method in [DetectionMethod::Grid, DetectionMethod::Adaptive] {
            for serial in [true, false] {
                let (hash, _, d) = dense_spot(method, cap, serial);
                assert_eq!(
                    (hash, d),
                    (want, dropped),
                    "{method:?}, serial {serial}, cap {cap}: naive's state and count"
                );
            }
        }
    }
}
