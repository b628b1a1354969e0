//! The scan against a structure-of-arrays side (the adaptive method's sorted copies): a block of
//! [`LANES`] candidates is tested with three vector loads, and its touching pairs are packed to
//! the front and stored as one block (or only counted and marked), with no branch on any test.
//! An AVX2 version runs where the CPU has it (an AVX-512 version, 16 lanes with compressed
//! stores, measured no faster); both do the same float operations in the same order as
//! [`touching`], so they find exactly the same pairs.

use bevy::prelude::*;

use super::list::{Piece, Writer};
use super::touching::touching;
use super::window::{LANES, Side, each_row_window, each_window, scan_window};
use crate::math::CellGeometry;

/// A side's particles as separate arrays: coordinates, radii and the index each is reported as.
/// Each runs at least [`LANES`] entries past the last particle (the padding of [`pad`]), so that
/// a block starting at any particle reads whole vectors.
#[derive(Clone, Copy)]
pub(crate) struct Lanes<'a> {
    pub x: &'a [f32],
    pub y: &'a [f32],
    pub r: &'a [f32],
    /// The reported index of each particle (also padded).
    pub index: &'a [u32],
}

/// A cell-sorted [`Lanes`] side: `start[c]..start[c + 1]` is cell `c`'s run.
pub(crate) struct LaneRuns<'a> {
    /// Cell starts (`cells + 1` entries).
    pub start: &'a [u32],
    /// The particles in cell order.
    pub lanes: Lanes<'a>,
}

/// Appends the padding [`Lanes`] needs to arrays of coordinates or radii (NaN, which touches
/// nothing) and of indices (0).
pub(crate) fn pad(x: &mut Vec<f32>, y: &mut Vec<f32>, r: &mut Vec<f32>, index: &mut Vec<u32>) {
    for v in [x, y, r] {
        v.extend([f32::NAN; LANES]);
    }
    index.extend([0; LANES]);
}

/// The contacts of the particles `range` of side `a` against the cell runs `b` on `geometry`,
/// where `half_b` bounds `b`'s radii: `(a's index, b's index)`, `a`'s mapped through its `index`
/// with `MAP_A`. `SAME`: one layout against itself, each unordered pair once.
pub(crate) fn scan_lanes<const SAME: bool, const MAP_A: bool>(
    geometry: &CellGeometry,
    a: Side,
    b: &LaneRuns,
    half_b: f32,
    range: core::ops::Range<usize>,
    out: &mut Piece,
) {
    scan_into::<SAME, MAP_A, _>(geometry, a, b, half_b, range, &mut out.append());
}

/// Which of the particles `range` of side `a` (reported as their positions in it) touch any of
/// `b`: bit `i - range.start` of `words` is set for each that does (`words` starts zeroed and
/// covers the range). Returns the number of contacts, as [`scan_lanes`] would list them.
pub(crate) fn touch_lanes(
    geometry: &CellGeometry,
    a: Side,
    b: &LaneRuns,
    half_b: f32,
    range: core::ops::Range<usize>,
    words: &mut [u64],
) -> u64 {
    let n = range.len();
    let mut touched = Touched {
        first: range.start,
        words,
        count: 0,
        any: 0,
        bits: 0,
    };
    scan_into::<false, false, _>(geometry, a, b, half_b, range, &mut touched);
    touched.finish(n)
}

/// Runs the scan with the widest block kernel the CPU has.
#[inline(always)]
fn scan_into<const SAME: bool, const MAP_A: bool, S: Sink>(
    geometry: &CellGeometry,
    a: Side,
    b: &LaneRuns,
    half_b: f32,
    range: core::ops::Range<usize>,
    sink: &mut S,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::math::simd::avx2() {
            // SAFETY: `avx2()` checked that this CPU has AVX2 and POPCNT.
            #[allow(unsafe_code)]
            return unsafe {
                x86::scan_avx2::<SAME, MAP_A, S>(geometry, a, b, half_b, range, sink)
            };
        }
    }
    scan_with::<SAME, MAP_A, BASELINE, S>(geometry, a, b, half_b, range, sink);
}

/// The kernel tiers of [`scan_with`].
const BASELINE: u8 = 0;
#[cfg(target_arch = "x86_64")]
const AVX2: u8 = 1;

/// What a scan does with each block's touching lanes: lists the pairs ([`Writer`]) or marks the
/// particles that touch ([`Touched`]).
pub(crate) trait Sink {
    /// Whether a row's run of at most two blocks is tested as two whole blocks, without a loop.
    const TWO_BLOCKS: bool;

    /// The block of particle `id_a` against the entries `base..base + LANES` of `b`: `mask`, its
    /// touching lanes in the run, with the kernels of `TIER`.
    fn hits<const TIER: u8>(&mut self, id_a: u32, base: usize, mask: u32, b: &Lanes);

    /// After the last block of particle `id_a`.
    #[inline(always)]
    fn done(&mut self, _id_a: u32) {}
}

impl Sink for Writer<'_> {
    const TWO_BLOCKS: bool = false;

    #[inline(always)]
    fn hits<const TIER: u8>(&mut self, id_a: u32, base: usize, mask: u32, b: &Lanes) {
        match TIER {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: reached only from `scan_avx2`, which runs only where the CPU has AVX2 and
            // POPCNT (the function's features are that function's), and with `base + LANES`
            // within `b` (see `scan_with`).
            #[allow(unsafe_code)]
            AVX2 => unsafe { x86::put_avx2(id_a, base, mask, b, self) },
            _ => {
                let ids: &[u32; LANES] = b.index[base..base + LANES].try_into().unwrap();
                self.put_masked(mask, id_a, |l| ids[l]);
            }
        }
    }
}

/// Marks the particles of `a` that touch: bit `i - first` of `words`; counts the contacts. The
/// particles come in order, one after the other: a particle's blocks are or-ed into `any`, and
/// the bits of the word under way gathered in `bits` and stored when the word is full (memory
/// is written once a word, not once a block).
pub(crate) struct Touched<'a> {
    first: usize,
    words: &'a mut [u64],
    count: u64,
    any: u32,
    bits: u64,
}

impl Touched<'_> {
    /// Stores the last word's bits, after `n` particles; returns the number of contacts.
    fn finish(self, n: usize) -> u64 {
        if self.bits != 0 {
            self.words[(n - 1) / 64] |= self.bits;
        }
        self.count
    }
}

impl Sink for Touched<'_> {
    const TWO_BLOCKS: bool = true;

    #[inline(always)]
    fn hits<const TIER: u8>(&mut self, _id_a: u32, _base: usize, mask: u32, _b: &Lanes) {
        self.count += mask.count_ones() as u64;
        self.any |= mask;
    }

    #[inline(always)]
    fn done(&mut self, id_a: u32) {
        let i = id_a as usize - self.first;
        self.bits |= ((self.any != 0) as u64) << (i % 64);
        self.any = 0;
        if i % 64 == 63 {
            self.words[i / 64] |= self.bits;
            self.bits = 0;
        }
    }
}

/// [`scan_lanes`] with the block kernels of `TIER` (inlined into each tier's entry point): for
/// each particle, the rows of its window, each run tested in blocks of [`LANES`].
#[inline(always)]
fn scan_with<const SAME: bool, const MAP_A: bool, const TIER: u8, S: Sink>(
    geometry: &CellGeometry,
    a: Side,
    b: &LaneRuns,
    half_b: f32,
    range: core::ops::Range<usize>,
    sink: &mut S,
) {
    let blocks = Blocks::new(b, geometry);
    let probe = |p: Vec2, r: f32| Probe { x: p.x, y: p.y, r };
    if SAME {
        each_window::<true>(geometry, a, half_b, range, |i, w, p, r| {
            let id_a = if MAP_A { a.index[i] } else { i as u32 };
            scan_window::<true>(i, w, blocks.cols, b.start, |from, to| {
                blocks.run::<TIER, S>(sink, id_a, probe(p, r), from, to, false)
            });
            sink.done(id_a);
        });
        return;
    }
    each_row_window(geometry, a, half_b, range, |i, first, width, rows, p, r| {
        let id_a = if MAP_A { a.index[i] } else { i as u32 };
        blocks.rows::<TIER, S>(sink, id_a, probe(p, r), first, width, rows);
        sink.done(id_a);
    });
}

/// The side a scan tests against, its arrays cut to one length `len`: a block starting below
/// `last` reads within them (the padding of [`pad`] puts every run's end there or before).
struct Blocks<'a> {
    lanes: Lanes<'a>,
    start: &'a [u32],
    len: usize,
    last: usize,
    cols: usize,
}

impl<'a> Blocks<'a> {
    #[inline(always)]
    fn new(b: &'a LaneRuns, geometry: &CellGeometry) -> Self {
        let len = b.lanes.x.len().min(b.lanes.y.len()).min(b.lanes.r.len());
        let len = len.min(b.lanes.index.len());
        let lanes = Lanes {
            x: &b.lanes.x[..len],
            y: &b.lanes.y[..len],
            r: &b.lanes.r[..len],
            index: &b.lanes.index[..len],
        };
        let last = (len + 1).saturating_sub(LANES);
        debug_assert!(
            b.start.last().is_none_or(|&end| end as usize <= last),
            "the side is padded past its last run"
        );
        assert!(
            b.start.len() > geometry.cells(),
            "a start a cell and one past"
        );
        let cols = geometry.cols as usize;
        Self {
            lanes,
            start: b.start,
            len,
            last,
            cols,
        }
    }

    /// The run `from..to` in blocks; `free`: the lanes past `to` need no mask.
    #[inline(always)]
    fn run<const TIER: u8, S: Sink>(
        &self,
        sink: &mut S,
        id_a: u32,
        p: Probe,
        from: usize,
        to: usize,
        free: bool,
    ) {
        let lanes = &self.lanes;
        let to = to.min(self.last);
        let mut base = from;
        while base < to {
            let mask = match free {
                true => block_all::<TIER>(p, base, lanes),
                false => block_mask::<TIER>(p, base, to - base, lanes),
            };
            sink.hits::<TIER>(id_a, base, mask, lanes);
            base += LANES;
        }
    }

    /// The start of cell `c`'s run. The row windows' cells are within the grid (`row_windows`
    /// clamps them, and a window's last column is not left of its first), so `c` is at most
    /// `cells`: within the starts, as [`Blocks::new`] checks.
    #[inline(always)]
    fn at(&self, c: usize) -> usize {
        debug_assert!(c < self.start.len(), "cell {c} of {}", self.start.len() - 1);
        // SAFETY: `c <= cells < self.start.len()` (above).
        #[allow(unsafe_code)]
        unsafe {
            *self.start.get_unchecked(c) as usize
        }
    }

    /// Every row of a window of `rows` rows of `width` cells from cell `first`: the run from its
    /// first cell to past its last. The entries after a run, up to the next row's run, are
    /// outside the window (they cannot touch), so a block may test them unmasked when it ends
    /// before that run.
    #[inline(always)]
    fn rows<const TIER: u8, S: Sink>(
        &self,
        sink: &mut S,
        id_a: u32,
        p: Probe,
        first: usize,
        width: usize,
        rows: usize,
    ) {
        let (cols, len, lanes) = (self.cols, self.len, &self.lanes);
        // One row's run `from..to`, the next row's run starting at `next`.
        let row_run = |sink: &mut S, from: usize, to: usize, next: usize| {
            // Two whole blocks when they hold the run and end before the next row's run (and
            // within the arrays, whatever the starts say).
            if S::TWO_BLOCKS && to <= from + 2 * LANES && from + 2 * LANES <= next.min(len) {
                sink.hits::<TIER>(id_a, from, block_all::<TIER>(p, from, lanes), lanes);
                let second = from + LANES;
                sink.hits::<TIER>(id_a, second, block_all::<TIER>(p, second, lanes), lanes);
            } else {
                self.run::<TIER, S>(sink, id_a, p, from, to, to + LANES <= next);
            }
        };
        let mut row = first;
        let mut from = self.at(row);
        if rows == 2 {
            // The usual window: two rows, in straight code.
            let (to, next) = (self.at(row + width), self.at(row + cols));
            row_run(sink, from, to, next);
            row_run(sink, next, self.at(row + cols + width), len);
        } else {
            for y in 1..=rows {
                let to = self.at(row + width);
                let next = match y < rows {
                    true => self.at(row + cols),
                    false => len,
                };
                row_run(sink, from, to, next);
                (from, row) = (next, row + cols);
            }
        }
    }
}

/// The particle a scan is testing: its centre and radius.
#[derive(Clone, Copy)]
struct Probe {
    x: f32,
    y: f32,
    r: f32,
}

/// The lanes of the block of entries `base..base + LANES` of `b` that touch `p`, of the first
/// `run` (the rest belong to other cells), with the kernels of `TIER`. `base + LANES` is within
/// `b`'s arrays.
#[inline(always)]
fn block_mask<const TIER: u8>(p: Probe, base: usize, run: usize, b: &Lanes) -> u32 {
    block_all::<TIER>(p, base, b) & ((1u32 << run.min(LANES)) - 1)
}

/// The lanes of the block of entries `base..base + LANES` of `b` that touch `p`, all of them,
/// with the kernels of `TIER`. `base + LANES` is within `b`'s arrays.
#[inline(always)]
fn block_all<const TIER: u8>(p: Probe, base: usize, b: &Lanes) -> u32 {
    match TIER {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as for the writer's blocks; the caller keeps `base + LANES` within `b`.
        #[allow(unsafe_code)]
        AVX2 => unsafe { x86::mask_avx2(p, base, b) },
        _ => mask_baseline(p, base, b),
    }
}

/// The portable block test: the mask of the touching lanes.
#[inline(always)]
fn mask_baseline(p: Probe, base: usize, b: &Lanes) -> u32 {
    let at = |v: &[f32]| -> [f32; LANES] { v[base..base + LANES].try_into().unwrap() };
    let (x, y, r) = (at(b.x), at(b.y), at(b.r));
    let mut mask = 0u32;
    for l in 0..LANES {
        mask |= (touching(Vec2::new(p.x, p.y), p.r, Vec2::new(x[l], y[l]), r[l]) as u32) << l;
    }
    mask
}

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod x86;

#[cfg(test)]
mod tests;
