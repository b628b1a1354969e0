//! Cell keys carried by the pools: the key of a particle is computed where its position is
//! already in registers, so the integrator writes it as it moves the particle ([`CellKeying`]
//! says for which grid) and the grid takes the keys instead of reading every position again.
//! Whatever moves, spawns or removes particles afterwards makes the keys stale, and the grid then
//! computes them itself.

use bevy::prelude::*;

use crate::math::CellGeometry;

/// The grid the integrator writes cell keys for, or `None` for no keys. Detection sets it to the
/// geometry of the grid it built, so the next tick's keys are ready for the next grid.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq)]
pub struct CellKeying(pub Option<CellGeometry>);

/// The cell keys a pool carries between `Integrate` and `BuildGrid`, valid for `geometry` while
/// it is `Some` (every change to positions or to the particle set clears it).
#[derive(Debug, Clone, Default)]
pub(crate) struct CellKeys {
    pub geometry: Option<CellGeometry>,
    pub keys: Vec<u32>,
}
