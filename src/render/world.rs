//! The render world's types, in one module that every phase imports and that imports none of
//! them: what extraction makes ([`ExtractedParticles`], its [`DrawGroup`]s and
//! [`ParticleInstance`]s), what preparation keeps on the GPU ([`ParticleGpu`], the masks, the
//! views' bind groups) and the draw groups' entities. The phases' code is in their own files:
//! extract → (pack, stage, order, looks, images) and prepare, queue and draw read what these
//! hold.

use bevy::camera::visibility::RenderLayers;
use bevy::prelude::*;
use bevy::render::render_resource::{
    BindGroup, Buffer, BufferId, BufferUsages, RawBufferVec, TextureViewId,
};
use bytemuck::{Pod, Zeroable};

/// One particle as the GPU sees it: 20 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct ParticleInstance {
    /// Centre at the last tick, world units.
    pub position: [f32; 2],
    /// Velocity, world units a second: x in bits 0–15, y in bits 16–31, each f16.
    pub velocity: u32,
    /// Bits 0–15: drawn size as f16; bits 16–31: age in seconds as f16.
    pub size_age: u32,
    /// sRGB colour (8 bits a channel), alpha = opacity; for a system with life words, the
    /// particle's own alpha (the shader applies the opacity over life).
    pub color: [u8; 4],
}

/// One draw: the instances of consecutive systems that share a z, render layers, blend state
/// (alpha and additive share one; multiply has its own), liquid layer and whether they are
/// ribbons.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawGroup {
    /// Its z among the 2D items (the renderer's base z plus the systems' layer).
    pub z: f32,
    /// The render layers its systems are on (cameras that see none of them skip it).
    pub layers: RenderLayers,
    /// Drawn with the multiply blend state.
    pub multiply: bool,
    /// The liquid layer its systems are drawn in (their disks summed by that layer's offscreen
    /// camera, not in the game's views), if they are liquids.
    pub liquid: Option<u8>,
    /// Drawn as ribbons: a segment (two triangles) from each drawn slot to the next.
    pub ribbon: bool,
    /// Its instances.
    pub range: core::ops::Range<u32>,
}

/// The instances of this frame, the order they are drawn in, and the total pool capacity (the
/// GPU buffers' size).
#[derive(Resource, Default)]
pub struct ExtractedParticles {
    /// Every live particle: systems by layer z (then registry order), each system's particles
    /// in its pool's order.
    pub instances: Vec<ParticleInstance>,
    /// The drawing order: for each drawn slot, the index in `instances` of the particle drawn
    /// there (each system's particles in spawn order; a ribbon system's by strand, each in
    /// spawn order). Then, for each ribbon system one after another, a chain word per slot
    /// (how many slots of its strand are before it, bits 0–15, and after it, bits 16–31); the
    /// system's entry's last word says where its own start. Kept between frames.
    pub order: Vec<u32>,
    /// Whether `order` changed this frame (a pool's indices changed, or the systems drawn).
    pub order_changed: bool,
    /// The draws: one per run of systems with the same z and render layers, as ranges of
    /// drawn slots.
    pub groups: Vec<DrawGroup>,
    /// Sum of the pools' capacities.
    pub capacity: usize,
    /// The particles extracted this frame.
    pub live: usize,
    /// Whether they were packed straight into the upload's staging memory (then `instances`
    /// is empty); otherwise they are in `instances`, for the preparation to upload.
    pub staged: bool,
    /// The per-system table, one entry a drawn system in data order: the index of its first
    /// particle, its look bits (bits 0–7 its mask's texture layer, then flags: bit 8
    /// additive, bit 9 life words, bits 10–14 what its record holds: rotation, flipbook, colour,
    /// opacity and size curves; bit 15 ribbons, with the taper in bits 16–31), the offset of
    /// its record in `records`, and for a liquid its spread (f32 bits), for ribbons where their
    /// chain words start after the order. Made every frame (a few bytes); uploaded
    /// with the instances.
    pub systems: Vec<[u32; 4]>,
    /// The systems' records (rotation draws, flipbook, curve stops), one after another.
    pub records: Vec<u32>,
    /// The life words (bits 0–15 the age fraction, bits 16–31 the rotation key) of the
    /// particles of systems that have them (a rotation, an image or a curve), those systems one
    /// after another; `life_ranges` says which particles (data indices) they are.
    pub lives: Vec<u32>,
    /// The data indices whose life words `lives` holds, in its order.
    pub life_ranges: Vec<core::ops::Range<u32>>,
    /// Whether the instances were packed this frame. False when nothing drawn changed since
    /// the last frame (no tick ran, nothing was edited): what was uploaded then still holds.
    pub packed: bool,
    /// How far behind the simulation this frame is drawn, seconds (the vertex shader draws
    /// each particle that far back along its velocity): see
    /// [`ParticleRenderSettings::interpolate`](super::ParticleRenderSettings::interpolate).
    pub lag: f32,
}

/// The mask array's handle.
#[derive(Resource, Clone)]
pub struct ParticleMasks(pub Handle<Image>);

/// The GPU side: the persistent particle and order buffers, and the bind groups.
#[derive(Resource)]
pub struct ParticleGpu {
    /// The instances (a storage buffer, in pool order); its GPU buffer is sized to the total
    /// pool capacity and reallocated only when that grows.
    pub instances: RawBufferVec<ParticleInstance>,
    /// The drawing order (a storage buffer: for each drawn slot, the instance drawn there),
    /// written only when it changed.
    pub order: RawBufferVec<u32>,
    /// The order changed since it was last written.
    pub(crate) order_stale: bool,
    /// The per-system table (four words a drawn system: first particle, look, record offset,
    /// padding; then the records), written with the instances.
    pub systems: RawBufferVec<u32>,
    /// The particles' life words (a storage buffer, in pool order, sized like the instances'),
    /// written for the particles of systems that have them.
    pub lives: RawBufferVec<u32>,
    /// The frame's uniform (its lag, the only thing a frame between ticks uploads), made once.
    pub frame: Option<Buffer>,
    /// Group 2: the five buffers, made again when a storage buffer is reallocated.
    pub data: Option<BindGroup>,
    pub(crate) data_buffers: Option<[BufferId; 4]>,
    /// Instances written this frame.
    pub count: u32,
    /// This frame's draws (z, render layers, instance range), as extracted.
    pub groups: Vec<DrawGroup>,
    /// The masks bind group, made once the texture is on the GPU (and again when the array is
    /// rebuilt for the game's images).
    pub masks: Option<BindGroup>,
    /// The texture view the masks bind group was made for.
    pub(crate) masks_view: Option<TextureViewId>,
    /// Buffer reallocations so far.
    pub reallocations: u64,
    pub(crate) reserved: usize,
}

impl Default for ParticleGpu {
    fn default() -> Self {
        Self {
            instances: RawBufferVec::new(BufferUsages::STORAGE),
            order: RawBufferVec::new(BufferUsages::STORAGE),
            order_stale: true,
            systems: RawBufferVec::new(BufferUsages::STORAGE),
            lives: RawBufferVec::new(BufferUsages::STORAGE),
            frame: None,
            data: None,
            data_buffers: None,
            count: 0,
            groups: Vec::new(),
            masks: None,
            masks_view: None,
            reallocations: 0,
            reserved: 0,
        }
    }
}

/// A view's bind group for group 0.
#[derive(Component)]
pub struct ParticleViewBindGroup(pub BindGroup);

/// At most this many draw groups a frame (distinct layers in use); systems past it are drawn
/// with the last group's item, at its z.
pub const MAX_GROUPS: usize = 64;

/// The render-world entities the draw groups' phase items point at: entity `k` carries
/// [`GroupIndex`] `k`.
#[derive(Resource)]
pub struct ParticleBatchEntities(pub Vec<Entity>);

/// Which draw group a phase item draws.
#[derive(Component, Clone, Copy, Debug)]
pub struct GroupIndex(pub usize);
