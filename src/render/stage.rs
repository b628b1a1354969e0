//! Packing straight into the upload: the extraction writes each particle's instance into the
//! GPU queue's staging memory (`write_buffer_with`), so a frame's particle data is written once,
//! where the GPU copies it from, with no array of instances in between and no copy of one.

use bevy::render::render_resource::BufferSize;
use bevy::render::renderer::RenderDevice;
use wgpu_types::WriteOnly;

use super::pack::{Look, pack_range};
use super::world::{ParticleGpu, ParticleInstance};
use crate::math::Execution;
use crate::math::par::{CHUNK, compute_pool, parallel};
use crate::sim::ParticlePool;

/// Instances a task packs into its own small array before copying them to the staging memory
/// (5 KiB: it stays in the first-level cache).
const BATCH: usize = 256;

/// Bytes of one parallel piece of the staging memory: [`CHUNK`] instances.
const PIECE: usize = CHUNK * size_of::<ParticleInstance>();

/// One system's particles to pack: its pool and how it is drawn.
pub(super) struct Job<'a> {
    pub pool: &'a ParticlePool,
    pub look: Look<'a>,
}

impl ParticleGpu {
    /// Makes room for `capacity` instances (a new buffer only when that grows) and gives the
    /// size of the first `live`, to open their staging memory with `write_buffer_with`; `None`
    /// when there is nothing to write.
    pub(super) fn stage(
        &mut self,
        device: &RenderDevice,
        (live, capacity): (usize, usize),
    ) -> Option<BufferSize> {
        let size = BufferSize::new((live * size_of::<ParticleInstance>()) as u64)?;
        self.reserve(device, capacity.max(live));
        Some(size)
    }
}

/// Packs every job's particles, in job order, into `out` (the staging bytes, exactly as many
/// as the jobs' particles take): [`CHUNK`]-instance pieces on the compute pool (each piece an
/// array, so that it can be sent to another thread), the rest on this one.
pub(super) fn pack_jobs(jobs: &[Job], out: WriteOnly<'_, [u8]>) {
    let mut starts = Vec::with_capacity(jobs.len() + 1);
    starts.push(0);
    for job in jobs {
        starts.push(starts[starts.len() - 1] + job.pool.len());
    }
    let starts = &starts[..];
    if !parallel(starts[jobs.len()]) {
        pack_span(jobs, starts, 0, out);
        return;
    }
    let (pieces, rest) = out.into_chunks::<PIECE>();
    let whole = pieces.len();
    let exec = Execution::current();
    compute_pool().scope(|scope| {
        for (k, piece) in pieces.into_iter().enumerate() {
            let first = k * CHUNK;
            scope.spawn(async move { exec.scope(|| pack_span(jobs, starts, first, piece.into())) });
        }
        exec.scope(|| pack_span(jobs, starts, whole * CHUNK, rest));
    });
}

/// Packs the instances from `first` on (counted over all jobs; `starts[j]` is job `j`'s first)
/// into `out`, as many as it holds, a batch at a time.
fn pack_span(jobs: &[Job], starts: &[usize], first: usize, mut out: WriteOnly<'_, [u8]>) {
    let size = size_of::<ParticleInstance>();
    let n = out.len() / size;
    let mut batch = [ParticleInstance::default(); BATCH];
    let mut j = starts.partition_point(|&s| s <= first).saturating_sub(1);
    let mut done = 0;
    while done < n {
        let m = BATCH.min(n - done);
        let mut filled = 0;
        while filled < m {
            let g = first + done + filled;
            while starts[j + 1] <= g {
                j += 1;
            }
            let take = (m - filled).min(starts[j + 1] - g);
            let job = &jobs[j];
            let slots = &mut batch[filled..filled + take];
            pack_range(job.pool, &job.look, g - starts[j], slots);
            filled += take;
        }
        out.slice(done * size..(done + m) * size)
            .copy_from_slice(bytemuck::cast_slice(&batch[..m]));
        done += m;
    }
}
