//! The main world's side of the renderer: how the particles are drawn
//! ([`ParticleRenderSettings`]) and what drawing them cost ([`ParticleRenderStats`]). Every
//! phase reads or writes these; they import nothing of the renderer.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use bevy::prelude::*;

/// Particles drawn and particle draw calls issued, counted by the draw command in the render
/// world, and the CPU time of extraction and upload, readable from the main world (also
/// published as the [`DRAWS`](super::DRAWS), [`INSTANCES`](super::INSTANCES),
/// [`EXTRACT_MS`](super::EXTRACT_MS) and [`PREPARE_MS`](super::PREPARE_MS) diagnostics).
#[derive(Resource, Clone, Default, Debug)]
pub struct ParticleRenderStats(Arc<RenderCounters>);

#[derive(Default, Debug)]
struct RenderCounters {
    draws: AtomicU64,
    instances: AtomicU64,
    last_draws: AtomicU64,
    last_instances: AtomicU64,
    frames: AtomicU64,
    /// Nanoseconds of the last frame's extraction and upload, and their sums since the start.
    last_extract_ns: AtomicU64,
    last_prepare_ns: AtomicU64,
    total_extract_ns: AtomicU64,
    total_prepare_ns: AtomicU64,
    /// Bytes of particle data the last frame uploaded, and instances it uploaded.
    last_upload_bytes: AtomicU64,
    last_upload_instances: AtomicU64,
}

/// A phase of the renderer's CPU side that [`ParticleRenderStats`] times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderPhase {
    /// Copying the pools into instance data (the render world's `ExtractSchedule`).
    Extract,
    /// Uploading the instances to the GPU buffer (`PrepareResources`).
    Prepare,
}

impl ParticleRenderStats {
    /// Particle draw calls issued in the last rendered frame (one per view with particles).
    pub fn draws(&self) -> u64 {
        self.0.last_draws.load(Ordering::Relaxed)
    }

    /// Particles drawn in the last rendered frame (summed over views).
    pub fn instances(&self) -> u64 {
        self.0.last_instances.load(Ordering::Relaxed)
    }

    /// Frames the renderer has completed.
    pub fn frames(&self) -> u64 {
        self.0.frames.load(Ordering::Relaxed)
    }

    /// Milliseconds `phase` took in the last rendered frame.
    pub fn last_ms(&self, phase: RenderPhase) -> f64 {
        let (last, _) = self.phase(phase);
        last.load(Ordering::Relaxed) as f64 * 1e-6
    }

    /// Mean milliseconds a frame of `phase` since the renderer started.
    pub fn mean_ms(&self, phase: RenderPhase) -> f64 {
        let (_, total) = self.phase(phase);
        let frames = self.frames().max(1);
        total.load(Ordering::Relaxed) as f64 * 1e-6 / frames as f64
    }

    fn phase(&self, phase: RenderPhase) -> (&AtomicU64, &AtomicU64) {
        let c = &self.0;
        match phase {
            RenderPhase::Extract => (&c.last_extract_ns, &c.total_extract_ns),
            RenderPhase::Prepare => (&c.last_prepare_ns, &c.total_prepare_ns),
        }
    }

    /// Records that `phase` took `elapsed` this frame.
    pub(crate) fn record_phase(&self, phase: RenderPhase, elapsed: core::time::Duration) {
        let ns = elapsed.as_nanos().min(u64::MAX as u128) as u64;
        let (last, total) = self.phase(phase);
        last.store(ns, Ordering::Relaxed);
        total.fetch_add(ns, Ordering::Relaxed);
    }

    /// Bytes of particle data the last prepared frame wrote to the GPU (0 when it wrote none).
    pub fn last_upload_bytes(&self) -> u64 {
        self.0.last_upload_bytes.load(Ordering::Relaxed)
    }

    /// Particles the last prepared frame wrote to the GPU (drawn or not: a frame with no camera
    /// uploads them too).
    pub fn last_upload_instances(&self) -> u64 {
        self.0.last_upload_instances.load(Ordering::Relaxed)
    }

    /// Records this frame's upload.
    pub(crate) fn record_upload(&self, instances: u64, bytes: u64) {
        self.0.last_upload_bytes.store(bytes, Ordering::Relaxed);
        self.0
            .last_upload_instances
            .store(instances, Ordering::Relaxed);
    }

    pub(crate) fn record_draw(&self, instances: u32) {
        self.0.draws.fetch_add(1, Ordering::Relaxed);
        self.0
            .instances
            .fetch_add(instances as u64, Ordering::Relaxed);
    }

    /// Ends a frame: the counts so far become "last frame".
    pub(crate) fn end_frame(&self) {
        let c = &self.0;
        c.last_draws
            .store(c.draws.swap(0, Ordering::Relaxed), Ordering::Relaxed);
        c.last_instances
            .store(c.instances.swap(0, Ordering::Relaxed), Ordering::Relaxed);
        c.frames.fetch_add(1, Ordering::Relaxed);
    }
}

/// How the particles are drawn.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct ParticleRenderSettings {
    /// The base z of the particles among other 2D items (sprites, meshes): each system is drawn
    /// at this plus its [`ParticleLayer`](crate::sim::ParticleLayer)'s z.
    pub z: f32,
    /// Draw each particle where it was `1 − overstep` of a tick ago, `overstep` being
    /// `Time<Fixed>::overstep_fraction()`: between its last two ticks' positions, so a 60 Hz
    /// simulation moves smoothly on a 144 Hz display (the picture is at most one tick behind
    /// the simulation). The position is taken back along the particle's velocity, which is the
    /// last tick's step for a particle moving freely and within `a·dt²/2` of it under a force
    /// (a fraction of a pixel at game speeds); it costs no memory. A particle is never drawn
    /// before its birth place. On by default when the simulation runs in `FixedUpdate`
    /// ([`IpsPlugin`](crate::IpsPlugin) turns it off for any other schedule, whose ticks are
    /// frames).
    pub interpolate: bool,
}

impl Default for ParticleRenderSettings {
    fn default() -> Self {
        Self {
            z: 0.0,
            interpolate: true,
        }
    }
}

impl ParticleRenderSettings {
    /// How far back in time, in seconds, this frame draws the particles: `(1 − overstep) · dt`
    /// with interpolation on, else 0. `fixed` is the simulation's clock.
    pub fn lag(&self, fixed: &Time<Fixed>) -> f32 {
        if !self.interpolate {
            return 0.0;
        }
        let dt = fixed.timestep().as_secs_f32();
        ((1.0 - fixed.overstep_fraction()) * dt).clamp(0.0, dt)
    }
}
