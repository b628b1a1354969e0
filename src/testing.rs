//! Hooks for tests, benchmarks and headless runners (feature `testing`): windowless apps run tick
//! by tick, the renderer's packing and its CPU copy of the shader, the mask generator, and the
//! maths the tests check the crate against. Not a game's API: it may change in any release.

pub use crate::math::par::{CHUNK, PARALLEL_MIN};
pub use crate::math::rng::{CounterRng, stream_rng};
pub use crate::math::{CellGeometry, MAX_AXIS_CELLS, MAX_CELLS};
pub use crate::plugin::headless::{headless_app, headless_app_on_threads, run_ticks};
#[cfg(feature = "render")]
pub use crate::render::extract::{DrawOrderScratch, extract_particles_from};
#[cfg(feature = "render")]
pub use crate::render::mirror::DrawnParticle;
#[cfg(feature = "render")]
pub use crate::render::world::{DrawGroup, ExtractedParticles, ParticleInstance};

/// The particle masks: the generator of the committed PNGs, and the PNGs.
#[cfg(feature = "render")]
pub mod masks {
    pub use crate::render::textures::{
        MASK_SIZE, SNOWFLAKE_PNG, SOFT_CIRCLE_PNG, decode, mask_png, snowflake, soft_circle,
    };
}
