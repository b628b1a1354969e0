//! [`ForceRule`]: how the particles of two systems (or of one system among themselves) push,
//! pull and rub on each other; [`ForceSolver`]: how hard the solver works at it.

use bevy::prelude::*;

use crate::error::{IpsError, at_most, non_negative, positive};

/// A density-based pressure (Clavet, Beaudoin and Poulin 2005, "double density relaxation"):
/// each particle's density is the sum of `(1 − r/h)²` over its neighbours within the rule's
/// radius `h`, its near-density the sum of `(1 − r/h)³`; a density above `rest_density` pushes
/// the neighbours out, one below it pulls them in (the surface tension of a liquid), and the
/// near-pressure, which only pushes, keeps particles from clumping.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct Pressure {
    /// The density the liquid keeps (the sum of `(1 − r/h)²`): about 2–4 for a radius of
    /// twice the particles' spacing.
    pub rest_density: f32,
    /// How strongly a density off the rest pushes (world units per second², times the density).
    pub stiffness: f32,
    /// How strongly the near-density pushes.
    pub near_stiffness: f32,
}

/// Viscosity: neighbours that approach each other lose part of their relative speed along the
/// line between them, `(1 − r/h)(linear·u + quadratic·u²)` a second for an approach speed `u`
/// (Clavet et al.'s radial impulses), never more than `u` itself (a pair never bounces back from
/// it).
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct Viscosity {
    /// The part proportional to the approach speed (1/s): thick liquids, honey.
    pub linear: f32,
    /// The part proportional to its square (s/world unit): stops fast impacts.
    pub quadratic: f32,
}

/// How the particles of two systems act on each other within `radius` (a system with itself:
/// both names the same). Every part is optional, so one rule can make a liquid (pressure and
/// viscosity), sand (separation and friction) or goo (pressure and cohesion), and a rule between
/// two systems makes oil float on water or water push sand. Forces are equal and opposite (the
/// masses are equal): a pair's push moves both particles by the same amount, apart.
///
/// A force rule is an interaction: an effect with only force rules runs under every exact method
/// (naive, grid, adaptive) and gives the same state under each. The probabilistic and
/// independent methods have no contacts, and force rules do not run under them.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct ForceRule {
    /// Unique name (statistics, the panel).
    pub name: String,
    /// The two systems (the same name twice for a system with itself).
    pub between: (String, String),
    /// The interaction radius `h` in world units: particles farther apart do not act on each
    /// other. For a liquid about twice the particles' spacing; for sand their diameter.
    pub radius: f32,
    /// A soft push apart of particles closer than `radius`: the share (0..=1) of the overlap
    /// removed per solver iteration, half on each side (sand, crowds, sparks that do not
    /// overlap). With `friction`, under an acceleration, the upper particle of a pair takes more
    /// of it and the lower one less, so a pile carries its weight instead of being squeezed.
    pub separation: f32,
    /// A liquid's pressure, or `None`.
    pub pressure: Option<Pressure>,
    /// A liquid's viscosity, or `None`.
    pub viscosity: Option<Viscosity>,
    /// A pull toward neighbours at mid-range, strongest at half the radius (world units per
    /// second²): surface tension, wet sand, goo.
    pub cohesion: f32,
    /// Coulomb friction between touching particles (within `radius`): their sliding speed falls
    /// by at most `friction` times what the push apart removed from their approach. Sand with
    /// friction piles at an angle and stays piled instead of spreading flat (the angle is the
    /// grains' packing's more than `friction`'s: see DESIGN.md); it also acts at the world's
    /// edges where the systems stop.
    pub friction: f32,
    /// When false the rule is kept but does not run.
    pub enabled: bool,
}

impl Default for ForceRule {
    fn default() -> Self {
        Self {
            name: String::new(),
            between: (String::new(), String::new()),
            radius: 1.0,
            separation: 0.0,
            pressure: None,
            viscosity: None,
            cohesion: 0.0,
            friction: 0.0,
            enabled: true,
        }
    }
}

/// The largest radius a force rule takes (world units): the pass's grid has a cell at least the
/// largest radius, so a radius as wide as the world would make one cell of every particle.
pub const MAX_FORCE_RADIUS: f32 = 1.0e5;

/// The largest stiffness, near-stiffness or cohesion a rule takes (world units a second²).
pub const MAX_FORCE_STIFFNESS: f32 = 1.0e9;

impl ForceRule {
    /// A rule `name` between `a` and `b` within `radius` that does nothing until its parts are
    /// set (builder style: [`separation`](Self::separation), [`pressure`](Self::pressure)…).
    pub fn new(
        name: impl Into<String>,
        a: impl Into<String>,
        b: impl Into<String>,
        radius: f32,
    ) -> Self {
        Self {
            name: name.into(),
            between: (a.into(), b.into()),
            radius,
            ..default()
        }
    }

    /// Sets the soft push apart (share of the overlap removed per iteration, 0..=1).
    pub fn separation(mut self, share: f32) -> Self {
        self.separation = share;
        self
    }

    /// Sets the pressure.
    pub fn pressure(mut self, rest_density: f32, stiffness: f32, near_stiffness: f32) -> Self {
        self.pressure = Some(Pressure {
            rest_density,
            stiffness,
            near_stiffness,
        });
        self
    }

    /// Sets the viscosity.
    pub fn viscosity(mut self, linear: f32, quadratic: f32) -> Self {
        self.viscosity = Some(Viscosity { linear, quadratic });
        self
    }

    /// Sets the cohesion.
    pub fn cohesion(mut self, strength: f32) -> Self {
        self.cohesion = strength;
        self
    }

    /// Sets the friction coefficient.
    pub fn friction(mut self, coefficient: f32) -> Self {
        self.friction = coefficient;
        self
    }

    /// The rule in units `k` times smaller (every length `k` times larger): the radius, the
    /// pushes (world units a second²) and the quadratic viscosity (seconds a world unit).
    pub fn scaled(mut self, k: f32) -> Self {
        self.radius *= k;
        self.cohesion *= k;
        if let Some(p) = &mut self.pressure {
            p.stiffness *= k;
            p.near_stiffness *= k;
        }
        if let Some(v) = &mut self.viscosity {
            v.quadratic /= k;
        }
        self
    }

    /// Whether the rule acts between one system's particles.
    pub fn is_self(&self) -> bool {
        self.between.0 == self.between.1
    }

    /// Checks every number (finite and in range), with an error naming the field and the value.
    pub fn validate(&self) -> Result<(), IpsError> {
        positive("ForceRule::radius", self.radius as f64)?;
        at_most(
            "ForceRule::radius",
            self.radius as f64,
            MAX_FORCE_RADIUS as f64,
        )?;
        unit("ForceRule::separation", self.separation)?;
        stiffness("ForceRule::cohesion", self.cohesion)?;
        non_negative("ForceRule::friction", self.friction)?;
        at_most("ForceRule::friction", self.friction as f64, 10.0)?;
        if let Some(p) = &self.pressure {
            positive("Pressure::rest_density", p.rest_density as f64)?;
            at_most("Pressure::rest_density", p.rest_density as f64, 1.0e3)?;
            stiffness("Pressure::stiffness", p.stiffness)?;
            stiffness("Pressure::near_stiffness", p.near_stiffness)?;
        }
        if let Some(v) = &self.viscosity {
            non_negative("Viscosity::linear", v.linear)?;
            at_most("Viscosity::linear", v.linear as f64, 1.0e6)?;
            non_negative("Viscosity::quadratic", v.quadratic)?;
            at_most("Viscosity::quadratic", v.quadratic as f64, 1.0e6)?;
        }
        Ok(())
    }
}

/// A share in `0..=1`.
fn unit(field: &'static str, v: f32) -> Result<(), IpsError> {
    non_negative(field, v)?;
    at_most(field, v as f64, 1.0)
}

/// A stiffness: finite, `>= 0`, at most [`MAX_FORCE_STIFFNESS`].
fn stiffness(field: &'static str, v: f32) -> Result<(), IpsError> {
    non_negative(field, v)?;
    at_most(field, v as f64, MAX_FORCE_STIFFNESS as f64)
}

/// How the force solver runs: its substeps (the least and the most) and iterations a tick and
/// the most neighbours a particle sums. One value for the app (a resource); an effect that
/// carries one sets it.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Resource)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct ForceSolver {
    /// Relaxation iterations a tick (1..=8): each recomputes the densities and the pushes from
    /// the positions the last one left, so more iterations compress a liquid less.
    pub iterations: u32,
    /// The least substeps a tick (1..=8): the pass steps the particles taking part over the
    /// tick in this many equal steps or more, each with its own neighbours, viscosity and
    /// `iterations`. A substep costs about what a tick's search, viscosity and relaxations do,
    /// and holds a deep liquid far stiller: a relaxation undoes a step `n²` times shorter. Their
    /// acceleration acts in each substep, so a particle with no neighbour falls along the exact
    /// parabola more closely than with one.
    pub substeps: u32,
    /// The most substeps a tick (1..=8; 4 by default): where a liquid is deep enough that one
    /// step would overshoot (at 60 Hz, a liquid at rest some 20 particles deep jitters in one
    /// step and never comes to rest), the pass takes more than `substeps`, up to this many; at
    /// or below `substeps`, the substeps are fixed and the cost never changes. See
    /// [`substeps_for`](Self::substeps_for).
    pub max_substeps: u32,
    /// The most neighbours a particle sums (4..=256), the nearest cells first, in a fixed order:
    /// a compressed blob cannot make a pass quadratic. A particle that reaches it is counted
    /// ([`ForceStats::capped`](super::ForceStats::capped)).
    pub max_neighbours: u32,
}

impl Default for ForceSolver {
    fn default() -> Self {
        Self {
            iterations: 2,
            substeps: 1,
            max_substeps: 4,
            max_neighbours: 48,
        }
    }
}

/// The stress (see [`ForceSolver::substeps_for`]) a step is held under when the solver may
/// take more substeps: above about a half a relaxation overshoots, and a liquid at rest deeper than
/// some 20 particles at 60 Hz jitters and never comes to rest.
pub const STABLE_STRESS: f32 = 0.5;

/// The most iterations [`ForceSolver`] takes.
pub const MAX_FORCE_ITERATIONS: u32 = 8;

/// The most substeps [`ForceSolver`] takes.
pub const MAX_FORCE_SUBSTEPS: u32 = 8;

/// The most neighbours a particle may sum ([`ForceSolver::max_neighbours`]).
pub const MAX_FORCE_NEIGHBOURS: u32 = 256;

impl ForceSolver {
    /// The substeps for a tick after one whose stiffest particle met `stress` (in the tick's
    /// units: how far its pair pressures would push two neighbours apart that came a unit of
    /// their distance closer, over one step of the whole tick). The stress of a step falls with
    /// the square of its length, so `n` steps keep it at [`STABLE_STRESS`] where one step would
    /// meet `n²` times that: between `substeps` and `max_substeps`.
    pub fn substeps_for(&self, stress: f32) -> u32 {
        let least = self.substeps.max(1);
        let most = self.max_substeps.max(least);
        // Not above the stable stress (a NaN included): the least.
        if most == least || stress.partial_cmp(&STABLE_STRESS) != Some(core::cmp::Ordering::Greater)
        {
            return least;
        }
        let n = (stress / STABLE_STRESS).sqrt().ceil() as u32;
        n.clamp(least, most)
    }

    /// Checks the numbers, with an error naming the field and the value.
    pub fn validate(&self) -> Result<(), IpsError> {
        let it = self.iterations as f64;
        positive("ForceSolver::iterations", it)?;
        at_most("ForceSolver::iterations", it, MAX_FORCE_ITERATIONS as f64)?;
        let sub = self.substeps as f64;
        positive("ForceSolver::substeps", sub)?;
        at_most("ForceSolver::substeps", sub, MAX_FORCE_SUBSTEPS as f64)?;
        let most = self.max_substeps as f64;
        positive("ForceSolver::max_substeps", most)?;
        at_most("ForceSolver::max_substeps", most, MAX_FORCE_SUBSTEPS as f64)?;
        let n = self.max_neighbours as f64;
        if n < 4.0 {
            return Err(IpsError::NotPositive {
                field: "ForceSolver::max_neighbours (at least 4)",
                value: n,
            });
        }
        at_most(
            "ForceSolver::max_neighbours",
            n,
            MAX_FORCE_NEIGHBOURS as f64,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The substeps grow with the square root of the stress past [`STABLE_STRESS`], between
    /// the least and the most; with the most not above the least, they are fixed.
    #[test]
    fn substeps_follow_the_stress_between_the_least_and_the_most() {
        let s = STABLE_STRESS;
        let solver = ForceSolver {
            substeps: 1,
            max_substeps: 4,
            ..default()
        };
        let taken = [0.0, s, 1.01 * s, 4.0 * s, 4.01 * s, 100.0 * s, f32::NAN];
        let n: Vec<u32> = taken.iter().map(|&x| solver.substeps_for(x)).collect();
        assert_eq!(n, [1, 1, 2, 2, 3, 4, 1]);
        let least = ForceSolver {
            substeps: 3,
            ..solver
        };
        assert_eq!(least.substeps_for(0.0), 3);
        assert_eq!(least.substeps_for(100.0 * s), 4);
        let fixed = ForceSolver {
            substeps: 2,
            max_substeps: 1,
            ..solver
        };
        assert_eq!(fixed.substeps_for(100.0 * s), 2);
    }
}
