//! `Forces`: the force rules' pass over the pools, once a tick after `Integrate` and before the
//! grid is built (so the grid, the contacts, the colliders and the rules see where the forces
//! left the particles).

use std::time::Instant;

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

use super::bodies::Bodies;
use super::pairs::{Pairs, Walls};
use super::rule::ForceSolver;
use super::solid::Solids;
use super::solve::{Ctx, Density, Push, densities, friction, relax, viscosity};
use super::{ForceRules, ForceStats};
use crate::config::{DetectionMethod, IpsConfig};
use crate::rules::colliders::{ColliderRules, IpsCollider};
use crate::sim::{Acceleration, EdgeBehavior, ParticlePool, ParticleSystemRegistry};

/// The pools the pass reads and writes.
pub(super) type Pools<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static mut ParticlePool,
        &'static EdgeBehavior,
        Option<&'static Acceleration>,
    ),
>;

/// What the pass keeps between ticks.
#[derive(Resource, Debug, Default)]
pub(crate) struct ForceScratch {
    pub(crate) pairs: Pairs,
    pub(crate) bodies: Bodies,
    dens: Vec<Density>,
    push: Vec<Push>,
    dv: Vec<Vec2>,
    total: Vec<Vec2>,
    firmed: Vec<Vec2>,
    /// Per system taking part: its first particle in the copy, its edge behaviour.
    pub(super) offset: Vec<usize>,
    pub(super) edge: Vec<EdgeBehavior>,
    stops: Vec<bool>,
    /// Per system taking part: the unit vector against its acceleration (zero without one).
    up: Vec<Vec2>,
    /// Per system taking part: its acceleration (zero without one), for the substeps.
    pub(super) accel: Vec<Vec2>,
    start: Vec<Vec2>,
    pre: Vec<Vec2>,
    solids: Solids,
    fix: Vec<Vec2>,
    /// The largest stress a particle met in the last tick's relaxations: how far the pair
    /// pressures that hold it would push two of its neighbours apart, a unit of their distance
    /// closer, in one step (`h²/2 · Σ k·max(ρᵢ + ρⱼ − 2ρ₀, 0) / r` for a step `h` and radius
    /// `r`), in the tick's units (a substep's times `n²`). It grows with the weight a particle
    /// carries; past about a half, a relaxation overshoots and a deep liquid never comes to rest
    /// ([`ForceSolver::substeps_for`] takes more substeps for the next tick).
    pub(super) stress: f32,
    /// This step's share of the pressure's per-relaxation limit ([`Ctx::throw`]).
    pub(super) throw: f32,
    /// The canonical place of every copied particle.
    pub(super) place: Vec<u32>,
    skipped: Vec<String>,
    warned: Vec<String>,
}

impl ForceScratch {
    /// Bytes kept.
    pub(crate) fn bytes(&self) -> usize {
        self.bodies.bytes()
            + 12 * self.dens.capacity()
            + 16 * self.push.capacity()
            + 8 * (self.dv.capacity() + self.total.capacity() + self.firmed.capacity())
            + 8 * (self.start.capacity() + self.pre.capacity() + self.fix.capacity())
            + 4 * self.place.capacity()
    }
}

/// What the pass reads.
#[derive(SystemParam)]
pub(crate) struct ForceWorld<'w, 's> {
    exec: Option<Res<'w, crate::math::Execution>>,
    colliders: Query<'w, 's, (&'static IpsCollider, &'static GlobalTransform)>,
    collider_rules: Option<Res<'w, ColliderRules>>,
    config: Res<'w, IpsConfig>,
    method: Res<'w, DetectionMethod>,
    registry: Res<'w, ParticleSystemRegistry>,
    rules: Res<'w, ForceRules>,
    solver: Res<'w, ForceSolver>,
    time: Res<'w, Time>,
}

/// `IpsSystems::Forces`: every enabled force rule, in one pass over the systems they name.
pub(crate) fn apply_forces(
    w: ForceWorld,
    mut pools: Pools,
    mut scratch: ResMut<ForceScratch>,
    mut stats: ResMut<ForceStats>,
) {
    stats.particles = 0;
    stats.capped = 0;
    stats.neighbours = 0;
    stats.max_speed = 0.0;
    let dt = w.time.delta_secs();
    let rules = w.rules.rules().iter().filter(|r| r.enabled);
    if *w.method == DetectionMethod::Independent || dt <= 0.0 || rules.clone().next().is_none() {
        return;
    }
    let s = &mut *scratch;
    s.pairs.reset();
    s.skipped.clear();
    let registry = &*w.registry;
    s.pairs
        .resolve(rules, |name| registry.index_of(name), &mut s.skipped);
    warn_skipped(s);
    if s.pairs.is_empty() {
        return;
    }
    crate::math::Execution::of(w.exec.as_deref()).scope(|| {
        let t0 = Instant::now();
        copy_in(s, registry, &pools, dt);
        let rules = w.collider_rules.as_deref();
        s.solids
            .gather(&s.pairs, registry, rules, w.colliders.iter());
        let n = s.bodies.copied();
        if n == 0 {
            return;
        }
        stats.ms = [ms(t0.elapsed()), 0.0, 0.0, 0.0];
        super::steps::step(s, w.config.bounds, dt, &w.solver, &mut stats);
        stats.capped_total += stats.capped;
        let t2 = Instant::now();
        super::write::copy_out(s, registry, &mut pools, w.config.bounds);
        stats.particles = n;
        stats.max_speed = s.bodies.vel.iter().map(|v| v.length()).fold(0.0, f32::max);
        stats.ms[3] = ms(t2.elapsed());
    });
}

pub(super) fn ms(d: core::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Warns once per rule that names a system not there or a pair that already has a rule.
fn warn_skipped(s: &mut ForceScratch) {
    for name in &s.skipped {
        if !s.warned.contains(name) {
            warn!(
                "force rule '{name}' is skipped: a system it names is missing, or its pair has \
                 an earlier rule"
            );
            s.warned.push(name.clone());
        }
    }
}

/// Copies the particles of every system taking part into the pass.
fn copy_in(s: &mut ForceScratch, registry: &ParticleSystemRegistry, pools: &Pools, dt: f32) {
    let k = s.pairs.systems.len();
    s.offset.clear();
    s.offset.resize(k, 0);
    s.edge.clear();
    s.edge.resize(k, EdgeBehavior::Die);
    s.up.clear();
    s.up.resize(k, Vec2::ZERO);
    s.accel.clear();
    s.accel.resize(k, Vec2::ZERO);
    s.bodies.begin();
    let mut at = 0;
    for (e, pool, edge, a) in pools.iter() {
        let Some(local) = local_of(&s.pairs, registry, e) else {
            continue;
        };
        s.offset[local] = at;
        s.edge[local] = *edge;
        let a = a.map_or(Vec2::ZERO, |a| a.0);
        s.up[local] = -a.normalize_or_zero();
        s.accel[local] = a;
        // The other `a dt²/2` makes the step semi-implicit, so a relaxation that undoes it
        // also undoes its velocity (a particle at rest keeps no `a dt/2` of speed).
        s.bodies.add(local as u16, pool, 0.5 * a * dt * dt);
        at += pool.len();
    }
}

/// The place among the systems taking part of the system on entity `e`.
pub(super) fn local_of(
    pairs: &Pairs,
    registry: &ParticleSystemRegistry,
    e: Entity,
) -> Option<usize> {
    let i = registry.index_of_entity(e)?;
    pairs.systems.binary_search(&i).ok()
}

/// Viscosity, the relaxations, the velocities from the displacements, friction.
pub(super) fn solve(
    s: &mut ForceScratch,
    bounds: Rect,
    dt: f32,
    iterations: u32,
    stats: &mut ForceStats,
) {
    s.stops.clear();
    s.stops
        .extend(s.edge.iter().map(|e| matches!(e, EdgeBehavior::Stop)));
    let mut pos = core::mem::take(&mut s.bodies.pos);
    let mut vel = core::mem::take(&mut s.bodies.vel);
    // Where each particle was before this tick's step, for the friction.
    s.start.clear();
    s.start
        .extend(pos.iter().zip(&vel).map(|(p, v)| *p - *v * dt));
    let t = Instant::now();
    let mut dv = core::mem::take(&mut s.dv);
    if s.pairs.any_viscosity {
        viscosity(&ctx(s, &pos, &vel, bounds, dt), &mut dv);
        for ((p, v), dv) in pos.iter_mut().zip(vel.iter_mut()).zip(&dv) {
            *v += *dv;
            *p += *dv * dt;
        }
    }
    let t1 = Instant::now();
    relax_all(s, &mut pos, &vel, bounds, dt, iterations);
    let inv_dt = 1.0 / dt;
    for ((v, t), w) in vel.iter_mut().zip(&s.total).zip(&s.firmed) {
        *v += *t * inv_dt;
        *v = stopped_by(*v, *w * inv_dt);
    }
    s.dv = dv;
    s.bodies.pos = pos;
    s.bodies.vel = vel;
    stats.ms[1] += ms(t1 - t);
    stats.ms[2] += ms(t1.elapsed());
}

/// What the passes read, over `pos` and `vel`.
fn ctx<'a>(
    s: &'a ForceScratch,
    pos: &'a [Vec2],
    vel: &'a [Vec2],
    bounds: Rect,
    dt: f32,
) -> Ctx<'a> {
    Ctx {
        bodies: &s.bodies,
        pos,
        vel,
        pairs: &s.pairs,
        stops: &s.stops,
        up: &s.up,
        walls: Walls { bounds },
        dt,
        throw: s.throw,
    }
}

/// The relaxations: the densities and the pushes from the positions the last one left; sums
/// each particle's displacement (`total`: what becomes velocity, `firmed`: what only stops).
fn relax_all(
    s: &mut ForceScratch,
    pos: &mut [Vec2],
    vel: &[Vec2],
    bounds: Rect,
    dt: f32,
    iterations: u32,
) {
    let n = pos.len();
    s.total.clear();
    s.total.resize(n, Vec2::ZERO);
    s.firmed.clear();
    s.firmed.resize(n, Vec2::ZERO);
    let (mut dens, mut push) = (core::mem::take(&mut s.dens), core::mem::take(&mut s.push));
    let mut fix = core::mem::take(&mut s.fix);
    hold(s, pos, &mut fix);
    for _ in 0..iterations {
        s.pre.clear();
        s.pre.extend_from_slice(pos);
        let c = ctx(s, pos, vel, bounds, dt);
        if s.pairs.any_pressure {
            densities(&c, &mut dens);
        } else {
            dens.clear();
            dens.resize(n, Density::default());
        }
        s.stress = s.stress.max(relax(&c, &dens, &mut push));
        let moved = pos
            .iter_mut()
            .zip(s.total.iter_mut())
            .zip(s.firmed.iter_mut());
        for (((p, t), w), push) in moved.zip(&push) {
            *p += push.dx;
            *t += push.dx - push.firm;
            *w += push.firm;
        }
        hold(s, pos, &mut fix);
        if s.pairs.any_friction {
            // Against each contact's sliding since the tick began, with what it pressed in this
            // relaxation.
            friction(
                &ctx(s, pos, vel, bounds, dt),
                &s.start,
                &s.pre,
                false,
                &mut fix,
            );
            apply_fix(pos, &mut s.total, &fix);
        }
    }
    if s.pairs.any_friction {
        // The last relaxation's rubbing between particles can shove one along a wall: the
        // walls hold what they carry.
        friction(
            &ctx(s, pos, vel, bounds, dt),
            &s.start,
            &s.pre,
            true,
            &mut fix,
        );
        apply_fix(pos, &mut s.total, &fix);
    }
    (s.dens, s.push, s.fix) = (dens, push, fix);
}

/// Keeps the particles out of their systems' colliders along their step since the tick began;
/// the correction only stops them (`firmed`), as the world's edges do.
fn hold(s: &mut ForceScratch, pos: &mut [Vec2], fix: &mut Vec<Vec2>) {
    if s.solids.is_empty() {
        return;
    }
    s.solids.hold_out(&s.bodies, pos, &s.start, fix);
    for ((p, w), f) in pos.iter_mut().zip(s.firmed.iter_mut()).zip(fix.iter()) {
        *p += *f;
        *w += *f;
    }
}

/// Moves the particles by the friction's `fix`, which their velocities take too.
fn apply_fix(pos: &mut [Vec2], total: &mut [Vec2], fix: &[Vec2]) {
    for ((p, t), f) in pos.iter_mut().zip(total.iter_mut()).zip(fix) {
        *p += *f;
        *t += *f;
    }
}

/// Velocity `v` after the separation and the walls moved its particle at `w` a second: they
/// stop a particle moving against them (as far as they moved it) but never throw it back, so a
/// wall does not bounce a liquid and sand comes to rest.
#[inline]
fn stopped_by(v: Vec2, w: Vec2) -> Vec2 {
    let len = w.length();
    if len <= 0.0 {
        return v;
    }
    let d = w / len;
    let against = -v.dot(d);
    if against > 0.0 {
        v + d * len.min(against)
    } else {
        v
    }
}
