//! The force rules resolved for one tick: the systems that take part and, for each pair of them,
//! the settings of the rule between them.

use bevy::prelude::*;

use super::rule::ForceRule;

/// How much farther than its radius a pair with friction rubs.
pub(crate) const FRICTION_REACH: f32 = 1.25;

/// One pair's settings, as the passes read them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Pair {
    /// The radius `h`.
    pub h: f32,
    /// `1 / h`.
    pub inv_h: f32,
    /// How far the pair's neighbours are listed: `h`, or with friction [`FRICTION_REACH`]
    /// times it (grains at rest touch at about `h`, where the push apart ends: their friction
    /// must still hold them).
    pub list: f32,
    /// The share of the overlap removed per iteration.
    pub separation: f32,
    /// Whether the pair has a pressure (and its density counts).
    pub pressure: bool,
    /// Twice the rest density (the pair's pressure reads the sum of both densities).
    pub rest2: f32,
    /// Stiffness.
    pub k: f32,
    /// Near-stiffness.
    pub k_near: f32,
    /// Whether the pair has a viscosity.
    pub viscous: bool,
    /// Linear viscosity.
    pub linear: f32,
    /// Quadratic viscosity.
    pub quadratic: f32,
    /// Cohesion.
    pub cohesion: f32,
    /// Friction.
    pub friction: f32,
}

impl Pair {
    fn of(rule: &ForceRule) -> Self {
        let p = rule.pressure.unwrap_or(super::Pressure {
            rest_density: 1.0,
            stiffness: 0.0,
            near_stiffness: 0.0,
        });
        let v = rule.viscosity.unwrap_or(super::Viscosity {
            linear: 0.0,
            quadratic: 0.0,
        });
        Self {
            h: rule.radius,
            inv_h: 1.0 / rule.radius,
            list: if rule.friction > 0.0 {
                FRICTION_REACH * rule.radius
            } else {
                rule.radius
            },
            separation: rule.separation,
            pressure: rule.pressure.is_some(),
            rest2: 2.0 * p.rest_density,
            k: p.stiffness,
            k_near: p.near_stiffness,
            viscous: rule.viscosity.is_some(),
            linear: v.linear,
            quadratic: v.quadratic,
            cohesion: rule.cohesion,
            friction: rule.friction,
        }
    }
}

/// The systems in force rules (registry indices, in registry order) and the pair table.
#[derive(Debug, Default)]
pub(crate) struct Pairs {
    /// Registry index of each taking part, ascending.
    pub systems: Vec<usize>,
    /// `table[a * systems.len() + b]`: the rule between the `a`-th and `b`-th (symmetric).
    pub table: Vec<Option<Pair>>,
    /// Per system taking part: the largest radius of its rules.
    pub reach: Vec<f32>,
    /// Per system taking part: the rest density of its own pressure (0: none), for the
    /// compression the statistics report.
    pub rest: Vec<f32>,
    /// The largest radius of all.
    pub h_max: f32,
    /// Whether any pair has a pressure, a viscosity, a friction.
    pub any_pressure: bool,
    /// See [`any_pressure`](Self::any_pressure).
    pub any_viscosity: bool,
    /// See [`any_pressure`](Self::any_pressure).
    pub any_friction: bool,
}

impl Pairs {
    /// Resolves the enabled `rules` by name with `index_of` (registry order). A rule naming a
    /// system that is not there is skipped and returned by name (for a warning); a second rule
    /// on a pair is skipped likewise: the first (in rule order) acts.
    pub fn resolve<'r>(
        &mut self,
        rules: impl Iterator<Item = &'r ForceRule> + Clone,
        index_of: impl Fn(&str) -> Option<usize>,
        skipped: &mut Vec<String>,
    ) {
        let found = |r: &ForceRule| Some((index_of(&r.between.0)?, index_of(&r.between.1)?));
        self.systems.clear();
        for r in rules.clone() {
            match found(r) {
                Some((a, b)) => self.systems.extend([a, b]),
                None => skipped.push(r.name.clone()),
            }
        }
        self.systems.sort_unstable();
        self.systems.dedup();
        let s = self.systems.len();
        self.table.clear();
        self.table.resize(s * s, None);
        self.reach.clear();
        self.reach.resize(s, 0.0);
        self.rest.clear();
        self.rest.resize(s, 0.0);
        self.h_max = 0.0;
        for r in rules {
            let Some((a, b)) = found(r) else { continue };
            let local = |i| self.systems.binary_search(&i).unwrap_or(0);
            let (a, b) = (local(a), local(b));
            if self.table[a * s + b].is_some() {
                skipped.push(r.name.clone());
                continue;
            }
            let pair = Pair::of(r);
            self.table[a * s + b] = Some(pair);
            self.table[b * s + a] = Some(pair);
            for x in [a, b] {
                self.reach[x] = self.reach[x].max(pair.list);
            }
            if a == b && pair.pressure {
                self.rest[a] = pair.rest2 / 2.0;
            }
            self.h_max = self.h_max.max(pair.list);
            self.any_pressure |= pair.pressure;
            self.any_viscosity |= pair.viscous;
            self.any_friction |= pair.friction > 0.0;
        }
    }

    /// The rule between the `a`-th and the `b`-th system.
    #[inline(always)]
    pub fn get(&self, a: u16, b: u16) -> Option<&Pair> {
        self.table[a as usize * self.systems.len() + b as usize].as_ref()
    }

    /// Whether no rule resolved.
    pub fn is_empty(&self) -> bool {
        self.h_max <= 0.0
    }

    /// Clears the flags before a [`resolve`](Self::resolve).
    pub fn reset(&mut self) {
        self.any_pressure = false;
        self.any_viscosity = false;
        self.any_friction = false;
    }
}

/// The world's edges where particles stop, and the mirror particles they give a particle near
/// them: a wall acts like a neighbour at the particle's mirror image, so a liquid keeps its
/// density at the floor and sand rubs on it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Walls {
    /// The bounds.
    pub bounds: Rect,
}

impl Walls {
    /// For each wall within `h` of `p`: the distance to the mirror image (twice the distance to
    /// the wall, at least 0) and the unit direction toward it.
    #[inline]
    pub fn near(&self, p: Vec2, h: f32, mut f: impl FnMut(f32, Vec2)) {
        let b = self.bounds;
        let sides = [
            (p.x - b.min.x, Vec2::NEG_X),
            (b.max.x - p.x, Vec2::X),
            (p.y - b.min.y, Vec2::NEG_Y),
            (b.max.y - p.y, Vec2::Y),
        ];
        for (gap, n) in sides {
            let r = 2.0 * gap.max(0.0);
            if r < h {
                f(r, n);
            }
        }
    }
}
