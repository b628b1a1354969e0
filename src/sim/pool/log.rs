//! The pool's life log: the particles that died and were born since it was last read, for the
//! spawn rules (kept only while a rule reads the pool: nothing otherwise).

use bevy::prelude::*;

use super::{DeathCause, ParticlePool};

/// A particle as it died (`cause` set) or was born (`cause` `None`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LifeEvent {
    /// Its spawn serial.
    pub serial: u32,
    /// Where it was.
    pub position: Vec2,
    /// Its velocity then.
    pub velocity: Vec2,
    /// Its colour (sRGB, 8 bits a channel).
    pub color: [u8; 4],
    /// Why it died; `None` for a birth.
    pub cause: Option<DeathCause>,
}

/// What a pool logs, and the events since the last read.
#[derive(Clone, Debug, Default)]
pub(crate) struct LifeLog {
    deaths: bool,
    births: bool,
    events: Vec<LifeEvent>,
}

impl LifeLog {
    /// Keeps `event` if this log keeps its kind.
    #[inline]
    pub(super) fn record(&mut self, event: LifeEvent) {
        if (event.cause.is_some() && self.deaths) || (event.cause.is_none() && self.births) {
            self.events.push(event);
        }
    }
}

impl ParticlePool {
    /// Logs the deaths and (or) the births from now on; neither drops the log and its memory.
    pub(crate) fn set_logging(&mut self, deaths: bool, births: bool) {
        if !deaths && !births {
            self.log = None;
            return;
        }
        let log = self.log.get_or_insert_with(Box::default);
        (log.deaths, log.births) = (deaths, births);
    }

    /// Moves the events logged since the last call into `out` (cleared first), in the order
    /// they happened.
    pub(crate) fn take_events(&mut self, out: &mut Vec<LifeEvent>) {
        out.clear();
        if let Some(log) = &mut self.log {
            core::mem::swap(out, &mut log.events);
        }
    }

    /// Logs that particle `i` dies of `cause` (before it is removed).
    #[inline]
    pub(super) fn log_death(&mut self, i: usize, cause: DeathCause) {
        self.log_event(i, Some(cause));
    }

    /// Logs that particle `i` was just born.
    #[inline]
    pub(super) fn log_birth(&mut self, i: usize) {
        self.log_event(i, None);
    }

    #[inline]
    fn log_event(&mut self, i: usize, cause: Option<DeathCause>) {
        if let Some(log) = self.log.as_deref_mut() {
            log.record(LifeEvent {
                serial: self.id[i],
                position: self.position[i],
                velocity: self.velocity[i],
                color: self.color[i],
                cause,
            });
        }
    }
}
