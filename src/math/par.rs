//! The one way the crate splits work over Bevy's compute task pool: fixed chunks of
//! [`CHUNK`] items, in parallel only from [`PARALLEL_MIN`] items on, results joined in chunk
//! order. The result never depends on the chunking: per-chunk outputs are appended in order, and
//! the work inside a chunk is keyed by item index, never by thread.

use core::ops::Range;

use bevy::tasks::ComputeTaskPool;

use super::exec::Execution;

/// Items per parallel chunk.
pub const CHUNK: usize = 16 * 1024;

/// Below this many items, work runs on the calling thread (a task costs more than it saves).
pub const PARALLEL_MIN: usize = 2 * CHUNK;

/// Bevy's compute pool, started with Bevy's defaults if no app has started it (the crate's
/// functions also work outside an app).
pub(crate) fn compute_pool() -> &'static ComputeTaskPool {
    ComputeTaskPool::get_or_init(bevy::tasks::TaskPool::default)
}

/// The compute pool's threads.
pub(crate) fn threads() -> usize {
    compute_pool().thread_num()
}

/// Whether `n` items are worth splitting over the compute pool.
#[inline]
pub(crate) fn parallel(n: usize) -> bool {
    n >= PARALLEL_MIN && !Execution::current().serial
}

/// Runs `work(range, part)` over `0..n` and appends every part to `out` in range order: in
/// [`CHUNK`]s on the compute pool from [`PARALLEL_MIN`] items on, in one piece below. `parts`
/// holds one buffer per chunk, kept by the caller between ticks so that nothing is allocated
/// once warm.
pub(crate) fn ordered_chunks<T: Copy + Send>(
    n: usize,
    out: &mut Vec<T>,
    parts: &mut Vec<Vec<T>>,
    work: impl Fn(Range<usize>, &mut Vec<T>) + Sync,
) {
    if !parallel(n) {
        work(0..n, out);
        return;
    }
    let chunks = n.div_ceil(CHUNK);
    parts.resize_with(chunks.max(parts.len()), Vec::new);
    let exec = Execution::current();
    compute_pool().scope(|scope| {
        for (k, part) in parts.iter_mut().take(chunks).enumerate() {
            let work = &work;
            scope.spawn(async move {
                exec.scope(|| {
                    part.clear();
                    work(k * CHUNK..((k + 1) * CHUNK).min(n), part);
                })
            });
        }
    });
    for part in parts.iter().take(chunks) {
        out.extend_from_slice(part);
    }
}

/// How many parts [`each_chunk`] splits `n` items into.
pub(crate) fn chunk_count(n: usize) -> usize {
    if parallel(n) { n.div_ceil(CHUNK) } else { 1 }
}

/// Runs `work(range, part)` over `0..n`, each [`CHUNK`] into its own element of `parts` (kept
/// by the caller between ticks), on the compute pool from [`PARALLEL_MIN`] items on, in one piece
/// below; returns how many parts were written (the first ones, in range order).
pub(crate) fn each_chunk<P: Default + Send>(
    n: usize,
    parts: &mut Vec<P>,
    work: impl Fn(Range<usize>, &mut P) + Sync,
) -> usize {
    let chunks = chunk_count(n);
    parts.resize_with(chunks.max(parts.len()), P::default);
    if chunks == 1 {
        work(0..n, &mut parts[0]);
        return 1;
    }
    let work = &work;
    let exec = Execution::current();
    compute_pool().scope(|scope| {
        for (k, part) in parts.iter_mut().take(chunks).enumerate() {
            scope.spawn(
                async move { exec.scope(|| work(k * CHUNK..((k + 1) * CHUNK).min(n), part)) },
            );
        }
    });
    chunks
}

/// The sum of `work(range, words)` over [`CHUNK`]s of `0..n`, where `words` is the range's part
/// of the bitset `bits` (one bit an item; [`CHUNK`] is a multiple of 64, so the parts are whole
/// words), in parallel from [`PARALLEL_MIN`] items on.
pub(crate) fn chunked_bits(
    n: usize,
    bits: &mut [u64],
    work: impl Fn(Range<usize>, &mut [u64]) -> u64 + Sync,
) -> u64 {
    const _: () = assert!(CHUNK.is_multiple_of(64));
    let bits = &mut bits[..n.div_ceil(64)];
    if !parallel(n) {
        return work(0..n, bits);
    }
    let work = &work;
    let exec = Execution::current();
    compute_pool()
        .scope(|scope| {
            for (k, words) in bits.chunks_mut(CHUNK / 64).enumerate() {
                scope.spawn(async move {
                    exec.scope(|| work(k * CHUNK..((k + 1) * CHUNK).min(n), words))
                });
            }
        })
        .into_iter()
        .sum()
}

/// Runs `work(first, chunk)` over [`CHUNK`]-sized pieces of `out` (`first`: the index of the
/// piece's first item), on the compute pool from [`PARALLEL_MIN`] items on, in one piece below.
pub(crate) fn for_chunks_mut<T: Send>(out: &mut [T], work: impl Fn(usize, &mut [T]) + Sync) {
    for_rows_mut_by(out, 1, CHUNK, work);
}

/// Runs `work(first, rows)` over pieces of `chunk` rows of `stride` items each of `out`
/// (`first`: the index of the piece's first row), in parallel from two pieces on: for work heavy
/// enough a row (a neighbour sum) that a few thousand rows outweigh a task.
pub(crate) fn for_rows_mut_by<T: Send>(
    out: &mut [T],
    stride: usize,
    chunk: usize,
    work: impl Fn(usize, &mut [T]) + Sync,
) {
    let chunk = chunk.max(1);
    let rows = out.len().checked_div(stride).unwrap_or(0);
    if stride == 0 || rows < 2 * chunk || Execution::current().serial {
        work(0, out);
        return;
    }
    let work = &work;
    let exec = Execution::current();
    compute_pool().scope(|scope| {
        for (k, piece) in out.chunks_mut(chunk * stride).enumerate() {
            scope.spawn(async move { exec.scope(|| work(k * chunk, piece)) });
        }
    });
}

/// Runs `work(first, a, b, c)` over the same [`CHUNK`]-sized pieces of three slices of one
/// length (`first`: the index of the pieces' first item), on the compute pool from
/// [`PARALLEL_MIN`] items on, in one piece below; returns the largest of the pieces' results
/// (by `f32::max`, which skips NaN: a piece that must be noticed returns infinity).
pub(crate) fn for_chunks_zip<A: Send, B: Send, C: Send>(
    (a, b, c): (&mut [A], &mut [B], &mut [C]),
    work: impl Fn(usize, &mut [A], &mut [B], &mut [C]) -> f32 + Sync,
) -> f32 {
    assert!(
        a.len() == b.len() && b.len() == c.len(),
        "slices of one length"
    );
    if !parallel(a.len()) {
        return work(0, a, b, c);
    }
    let work = &work;
    let exec = Execution::current();
    compute_pool()
        .scope(|scope| {
            let pieces = a
                .chunks_mut(CHUNK)
                .zip(b.chunks_mut(CHUNK))
                .zip(c.chunks_mut(CHUNK));
            for (k, ((a, b), c)) in pieces.enumerate() {
                scope.spawn(async move { exec.scope(|| work(k * CHUNK, a, b, c)) });
            }
        })
        .into_iter()
        .fold(0.0, f32::max)
}

/// The sum of `work(range)` over [`CHUNK`]s of `0..n`, in parallel from [`PARALLEL_MIN`] items
/// on.
pub(crate) fn chunked_sum(n: usize, work: impl Fn(Range<usize>) -> u64 + Sync) -> u64 {
    if !parallel(n) {
        return work(0..n);
    }
    let work = &work;
    let exec = Execution::current();
    compute_pool()
        .scope(|scope| {
            for k in 0..n.div_ceil(CHUNK) {
                scope
                    .spawn(async move { exec.scope(|| work(k * CHUNK..((k + 1) * CHUNK).min(n))) });
            }
        })
        .into_iter()
        .sum()
}
