//! The bottom layer, pure functions and plain data with no Bevy systems: the uniform grid's cell
//! geometry and keys ([`CellGeometry`]), seeded randomness ([`rng`]), the run-time SIMD dispatch
//! of the hot loops ([`simd`]) and the ordered parallel-chunk helpers ([`par`]) and the counting sort ([`counting`]). It imports nothing of the
//! crate.

pub mod counting;
mod exec;
mod geometry;
pub mod par;
pub mod rng;
pub mod simd;

pub use exec::Execution;
pub(crate) use geometry::keys_into;
pub use geometry::{CellGeometry, MAX_AXIS_CELLS, MAX_CELLS};
