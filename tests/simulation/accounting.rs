//! Accounting: spawned = alive + died, by cause.

use super::*;
use crate::emitters::emitter_app;

#[test]
fn accounting_balances_every_tick() {
    let mut app = app(11);
    presets::thesis::fire()
        .with_capacity(300)
        .with_overflow(OverflowPolicy::ReplaceOldest)
        .spawn_in(app.world_mut());
    presets::thesis::rain(THESIS_BOUNDS)
        .with_capacity(100)
        .spawn_in(app.world_mut());
    let mut replaced = 0;
    run_ticks(&mut app, 300, |app| {
        let stats = app.world().resource::<IpsStats>();
        for s in &stats.systems {
            assert!(s.is_balanced(), "tick {}: {s:?}", stats.tick);
        }
        replaced = stats.system("fire").unwrap().died(DeathCause::Replaced);
    });
    assert!(replaced > 0, "the small fire pool overflowed");
    let stats = app.world().resource::<IpsStats>();
    assert!(stats.system("rain").unwrap().counters.dropped > 0);
    assert!(stats.system("rain").unwrap().died(DeathCause::Bounds) > 0);
}

#[test]
fn stats_are_published_as_diagnostics() {
    use bevy::diagnostic::{DiagnosticPath, DiagnosticsStore};
    let mut app = emitter_app(60.0);
    tick(&mut app, 3);
    let store = app.world().resource::<DiagnosticsStore>();
    let alive = store
        .get(&DiagnosticPath::new("ips/e/alive"))
        .unwrap()
        .value()
        .unwrap();
    assert_eq!(alive, 3.0);
    assert!(
        store
            .get(&bevy_ips::stats::paths::SET_MS[1])
            .unwrap()
            .value()
            .is_some()
    );
}
