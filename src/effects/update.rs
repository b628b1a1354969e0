//! A reload's changes to a system that stays: only the settings the file changed are written,
//! so a live edit of another stays.

use bevy::prelude::*;

use super::apply::emitter_of;
use super::instance::PartOfEffect;
use crate::sim::{
    Acceleration, CarriedByWind, ColorOverLife, Drag, EmitsInto, Emitter, FieldAgings,
    FieldDeposits, FieldPushes, OpacityOverLife, ParticlePool, ParticleTemplate, Preset,
    SizeOverLife,
};

/// Writes into `live` each listed field whose value in `new` differs from `before`.
macro_rules! merge_fields {
    ($live:expr, $before:expr, $new:expr; $($field:ident),*) => {
        $(
            if $before.$field != $new.$field {
                $live.$field = $new.$field.clone();
            }
        )*
    };
}

/// Inserts `value`, or removes the component when it is `None`.
fn set_optional<T: Component + Clone>(world: &mut World, e: Entity, value: &Option<T>) {
    match value {
        Some(v) => {
            world.entity_mut(e).insert(v.clone());
        }
        None => {
            world.entity_mut(e).remove::<T>();
        }
    }
}

/// Writes the settings of `p` that differ from `before` (all when `None`) on system `e`.
pub(super) fn update_particle_system(
    world: &mut World,
    effect: Entity,
    e: Entity,
    p: &Preset,
    before: Option<&Preset>,
) {
    macro_rules! changed {
        ($field:ident) => {
            before.is_none_or(|b| b.$field != p.$field)
        };
    }
    update_pool(world, e, p, before);
    if changed!(system) {
        world.entity_mut(e).insert(p.system.clone());
    }
    if changed!(template) {
        match (before, world.get_mut::<ParticleTemplate>(e)) {
            // Only the template's fields the file changed: a live edit of another stays.
            (Some(b), Some(mut live)) => {
                merge_fields!(live, b.template, p.template; velocity_x, velocity_y, size, lifetime, color);
            }
            _ => {
                world.entity_mut(e).insert(p.template);
            }
        }
    }
    if changed!(edge) {
        world.entity_mut(e).insert(p.edge);
    }
    if changed!(texture) {
        world.entity_mut(e).insert(p.texture);
    }
    if changed!(blend) {
        world.entity_mut(e).insert(p.blend);
    }
    if changed!(acceleration) {
        set_optional::<Acceleration>(world, e, &p.acceleration);
    }
    if changed!(drag) {
        set_optional::<Drag>(world, e, &p.drag);
    }
    if changed!(color_over_life) {
        set_optional::<ColorOverLife>(world, e, &p.color_over_life);
    }
    if changed!(opacity_over_life) {
        set_optional::<OpacityOverLife>(world, e, &p.opacity_over_life);
    }
    if changed!(size_over_life) {
        set_optional::<SizeOverLife>(world, e, &p.size_over_life);
    }
    if changed!(layer) {
        set_optional(world, e, &p.layer);
    }
    if changed!(rotation) {
        set_optional(world, e, &p.rotation);
    }
    if changed!(liquid) {
        set_optional(world, e, &p.liquid);
    }
    if changed!(ribbon) {
        set_optional(world, e, &p.ribbon);
    }
    update_field_settings(world, e, p, before);
    let emitter_changed = before.is_none_or(|b| match (&b.emitter, &p.emitter) {
        (Some((x, xp)), Some((y, yp))) => {
            !x.same_settings(y) || x.queued() != y.queued() || xp != yp
        }
        (None, None) => false,
        _ => true,
    });
    if emitter_changed {
        let before = before.and_then(|b| b.emitter.as_ref());
        update_emitter(world, effect, e, before, p.emitter.as_ref());
    }
}

/// What system `e` does in the air and the fields (carried by the wind, ageing, pushes,
/// deposits), where `p` differs from `before`.
fn update_field_settings(world: &mut World, e: Entity, p: &Preset, before: Option<&Preset>) {
    macro_rules! changed {
        ($field:ident) => {
            before.is_none_or(|b| b.$field != p.$field)
        };
    }
    if changed!(carried_by_wind) {
        set_optional(world, e, &p.carried_by_wind.then_some(CarriedByWind));
    }
    if changed!(ages_in) {
        let agings = (!p.ages_in.is_empty()).then(|| FieldAgings(p.ages_in.clone()));
        set_optional(world, e, &agings);
    }
    if changed!(pushed_by) {
        let pushes = (!p.pushed_by.is_empty()).then(|| FieldPushes(p.pushed_by.clone()));
        set_optional(world, e, &pushes);
    }
    if changed!(deposits) {
        let deposits = (!p.deposits.is_empty()).then(|| FieldDeposits(p.deposits.clone()));
        set_optional(world, e, &deposits);
    }
}

/// The pool's capacity (reserved by `prepare`, so not refused) and overflow policy, where they
/// changed.
fn update_pool(world: &mut World, e: Entity, p: &Preset, before: Option<&Preset>) {
    let Some(mut pool) = world.get_mut::<ParticlePool>(e) else {
        return;
    };
    if before.is_none_or(|b| b.capacity != p.capacity) {
        if let Err(e) = pool.set_capacity(p.capacity) {
            error!("{e} (the capacity stays as it was)");
        }
        pool.drop_over_capacity();
    }
    if before.is_none_or(|b| b.overflow != p.overflow) {
        pool.set_overflow(p.overflow);
    }
}

/// Gives system `e` of `effect` the emitter `wanted` (changing the one it has in place).
/// `before` is the file's last version of it: only the settings that differ from it are written,
/// so that a live edit of another stays (all of them without one).
fn update_emitter(
    world: &mut World,
    effect: Entity,
    e: Entity,
    before: Option<&(Emitter, Vec2)>,
    wanted: Option<&(Emitter, Vec2)>,
) {
    let current = emitter_of(world, effect, e);
    match (current, wanted) {
        (Some(em), Some((settings, pos))) => {
            let mut entity = world.entity_mut(em);
            if let Some(mut emitter) = entity.get_mut::<Emitter>() {
                match before {
                    Some((b, _)) => {
                        merge_fields!(
                            emitter, b, settings;
                            rate, shape, template, enabled, prefill, velocity, direction,
                            inherit_velocity, per_distance, space
                        );
                    }
                    None => emitter.set_settings(settings),
                }
                // A burst the file changed is queued, to go out on the next tick.
                if before.is_none_or(|(b, _)| b.queued() != settings.queued()) {
                    emitter.burst(settings.queued());
                }
            }
            let moved = before.is_none_or(|(_, b)| b != pos);
            if let Some(mut t) = entity.get_mut::<Transform>()
                && moved
            {
                t.translation = pos.extend(t.translation.z);
            }
        }
        (None, Some((settings, pos))) => {
            world.spawn((
                settings.clone(),
                Transform::from_translation(pos.extend(0.0)),
                EmitsInto(e),
                ChildOf(effect),
                PartOfEffect(effect),
            ));
        }
        (Some(em), None) => {
            world.despawn(em);
        }
        (None, None) => {}
    }
}
