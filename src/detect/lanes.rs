//! The scan against a structure-of-arrays side (the adaptive method's sorted copies): a block of
//! [`LANES`] candidates is tested with four vector loads, and its touching pairs are packed to
//! the front and stored as one block, with no branch on any test. An AVX2 version runs where the
//! CPU has it (an AVX-512 version, 16 lanes with compressed stores, measured no faster); both do
//! the same float operations in the same order as [`touching`], so they find exactly the same
//! pairs.

use bevy::prelude::*;

use super::contact::touching;
use super::list::{Piece, Writer};
use super::window::{LANES, Side, visit_rows};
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
    let mut touched = Touched {
        first: range.start,
        words,
        count: 0,
    };
    scan_into::<false, false, _>(geometry, a, b, half_b, range, &mut touched);
    touched.count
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

/// What a scan does with each block: lists its pairs ([`Writer`]) or marks the particles that
/// touch ([`Touched`]).
pub(crate) trait Sink {
    /// One block, with the kernels of `TIER`.
    fn block<const TIER: u8>(&mut self, k: Block, b: &Lanes);
}

impl Sink for Writer<'_> {
    #[inline(always)]
    fn block<const TIER: u8>(&mut self, k: Block, b: &Lanes) {
        match TIER {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: reached only from `scan_avx2`, which runs only where the CPU has AVX2 and
            // POPCNT (the block function's features are that function's).
            #[allow(unsafe_code)]
            AVX2 => unsafe { x86::block_avx2(k, b, self) },
            _ => block_baseline(k, b, self),
        }
    }
}

/// Marks the particles of `a` that touch: bit `i - first` of `words`; counts the contacts.
pub(crate) struct Touched<'a> {
    first: usize,
    words: &'a mut [u64],
    count: u64,
}

impl Sink for Touched<'_> {
    #[inline(always)]
    fn block<const TIER: u8>(&mut self, k: Block, b: &Lanes) {
        let mask = match TIER {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as for the writer's blocks.
            #[allow(unsafe_code)]
            AVX2 => unsafe { x86::test(k, b).0 },
            _ => mask_baseline(k, b),
        };
        self.count += mask.count_ones() as u64;
        let i = k.id_a as usize - self.first;
        self.words[i / 64] |= ((mask != 0) as u64) << (i % 64);
    }
}

/// [`scan_lanes`] with the block kernels of `TIER` (inlined into each tier's entry point).
#[inline(always)]
fn scan_with<const SAME: bool, const MAP_A: bool, const TIER: u8, S: Sink>(
    geometry: &CellGeometry,
    a: Side,
    b: &LaneRuns,
    half_b: f32,
    range: core::ops::Range<usize>,
    sink: &mut S,
) {
    // The four arrays cut to one length, so that the compiler checks a block's bounds once.
    let len = b.lanes.x.len();
    let lanes = &Lanes {
        x: &b.lanes.x[..len],
        y: &b.lanes.y[..len],
        r: &b.lanes.r[..len],
        index: &b.lanes.index[..len],
    };
    visit_rows::<SAME, MAP_A>(
        geometry,
        a,
        b.start,
        half_b,
        range,
        |p, r, id_a, from, to| {
            let mut base = from;
            while base < to {
                // The lanes past the run's end are tested too, and dropped by `valid`.
                let valid = (1u32 << (to - base).min(LANES)) - 1;
                let block = Block {
                    x: p.x,
                    y: p.y,
                    r,
                    id_a,
                    base,
                    valid,
                };
                sink.block::<TIER>(block, lanes);
                base += LANES;
            }
        },
    );
}

/// One block: the particle at `(x, y)` (radius `r`, reported as `id_a`) against the entries
/// `base..base + LANES`, of which the lanes set in `valid` belong to the run.
#[derive(Clone, Copy)]
pub(crate) struct Block {
    x: f32,
    y: f32,
    r: f32,
    id_a: u32,
    base: usize,
    valid: u32,
}

impl Block {
    /// The block's `N` entries of one of the side's arrays.
    #[inline(always)]
    fn of<T, const N: usize>(self, v: &[T]) -> &[T; N] {
        v[self.base..self.base + N].try_into().unwrap()
    }
}

/// The portable block kernel: each lane written, the touching ones kept.
#[inline(always)]
fn block_baseline(k: Block, b: &Lanes, out: &mut Writer) {
    let ids: &[_; LANES] = k.of(b.index);
    out.put_masked(mask_baseline(k, b), k.id_a, |l| ids[l]);
}

/// The portable block test: the mask of the touching lanes in the run.
#[inline(always)]
fn mask_baseline(k: Block, b: &Lanes) -> u32 {
    let (x, y, r): (&[_; LANES], &[_; LANES], &[_; LANES]) = (k.of(b.x), k.of(b.y), k.of(b.r));
    let mut mask = 0u32;
    for l in 0..LANES {
        mask |= (touching(Vec2::new(k.x, k.y), k.r, Vec2::new(x[l], y[l]), r[l]) as u32) << l;
    }
    mask & k.valid
}

/// For each 8-bit mask, the positions of its set bits in order, three bits each: the lane
/// permutation that packs a block's kept pairs to the front.
#[cfg(target_arch = "x86_64")]
const PACK: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut packed, mut n, mut lane) = (0u32, 0, 0);
        while lane < 8 {
            if mask >> lane & 1 == 1 {
                packed |= (lane as u32) << (3 * n);
                n += 1;
            }
            lane += 1;
        }
        table[mask] = packed;
        mask += 1;
    }
    table
};

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod x86 {
    //! The AVX2 block kernel and the scan that inlines it.

    use core::arch::x86_64::*;

    use super::{AVX2, Block, LaneRuns, PACK, Sink, scan_with};
    use crate::detect::list::Writer;
    use crate::detect::window::{LANES, Side};
    use crate::math::CellGeometry;

    const _: () = assert!(LANES == 8, "the kernels hold a block in one 256-bit vector");

    #[target_feature(enable = "avx2,popcnt")]
    pub(super) fn scan_avx2<const SAME: bool, const MAP_A: bool, S: Sink>(
        geometry: &CellGeometry,
        a: Side,
        b: &LaneRuns,
        half_b: f32,
        range: core::ops::Range<usize>,
        sink: &mut S,
    ) {
        scan_with::<SAME, MAP_A, AVX2, S>(geometry, a, b, half_b, range, sink);
    }

    /// The block's tests, as [`touching`](crate::detect::contact::touching) does them:
    /// `(px − x)² + (py − y)² <= (r + r_b)²`, no fused multiply-add. Returns the mask of
    /// touching lanes in the run and the block's reported indices.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn test(k: Block, b: &super::Lanes) -> (u32, __m256i) {
        let (x, y, r, ids): (&[_; LANES], &[_; LANES], &[_; LANES], &[_; LANES]) =
            (k.of(b.x), k.of(b.y), k.of(b.r), k.of(b.index));
        // SAFETY: each array is `LANES` = 8 elements of 4 bytes, the 32 bytes a load reads.
        let (x, y, r, ids) = unsafe {
            (
                _mm256_loadu_ps(x.as_ptr()),
                _mm256_loadu_ps(y.as_ptr()),
                _mm256_loadu_ps(r.as_ptr()),
                _mm256_loadu_si256(ids.as_ptr().cast()),
            )
        };
        let dx = _mm256_sub_ps(_mm256_set1_ps(k.x), x);
        let dy = _mm256_sub_ps(_mm256_set1_ps(k.y), y);
        let d2 = _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy));
        let reach = _mm256_add_ps(_mm256_set1_ps(k.r), r);
        let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(d2, _mm256_mul_ps(reach, reach));
        (_mm256_movemask_ps(hit) as u32 & k.valid, ids)
    }

    /// The AVX2 block: the kept indices permuted to the front by [`PACK`], then interleaved with
    /// `a`'s index into pairs.
    #[target_feature(enable = "avx2,popcnt")]
    #[inline]
    pub(super) fn block_avx2(k: Block, b: &super::Lanes, out: &mut Writer) {
        let (mask, ids) = test(k, b);
        let shifts = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
        let order = _mm256_srlv_epi32(_mm256_set1_epi32(PACK[mask as usize] as i32), shifts);
        let kept = _mm256_permutevar8x32_epi32(ids, order);
        let a = _mm256_set1_epi32(k.id_a as i32);
        let (lo, hi) = (
            _mm256_unpacklo_epi32(a, kept),
            _mm256_unpackhi_epi32(a, kept),
        );
        let room = out.room();
        // SAFETY: `room` is 8 `u64`s; the two stores write its first and second 32 bytes.
        unsafe {
            let at = room.as_mut_ptr();
            _mm256_storeu_si256(at.cast(), _mm256_permute2x128_si256::<0x20>(lo, hi));
            _mm256_storeu_si256(at.add(4).cast(), _mm256_permute2x128_si256::<0x31>(lo, hi));
        }
        out.kept(mask.count_ones() as usize);
    }
}

#[cfg(test)]
mod tests {
    use super::{Block, LANES, Lanes, Piece, block_baseline};
    use crate::detect::list::{Writer, unpack};
    use bevy::math::Vec2;

    /// Every kernel keeps exactly the pairs `touching` keeps, in lane order, for every mask of
    /// valid lanes, at distances on both sides of the touching radius.
    #[test]
    fn kernels_keep_the_touching_lanes_in_order() {
        let mut x: Vec<f32> = (0..2 * LANES).map(|l| 0.05 * l as f32).collect();
        let mut y: Vec<f32> = (0..2 * LANES).map(|l| 0.05 * (l % 3) as f32).collect();
        let mut r: Vec<f32> = (0..2 * LANES)
            .map(|l| 0.02 + 0.03 * (l % 2) as f32)
            .collect();
        let mut index: Vec<u32> = (0..2 * LANES as u32).map(|l| 100 + 7 * l).collect();
        super::pad(&mut x, &mut y, &mut r, &mut index);
        let lanes = Lanes {
            x: &x,
            y: &y,
            r: &r,
            index: &index,
        };
        let p = Vec2::new(0.33, 0.04);
        let (mut kept, mut dropped) = (0, 0);
        for r_a in [0.0, 0.05, 0.12, 0.3] {
            for (kernel, width) in kernels() {
                for valid in 0..1u32 << width {
                    let block = Block {
                        x: p.x,
                        y: p.y,
                        r: r_a,
                        id_a: 9,
                        base: 0,
                        valid,
                    };
                    let expected: Vec<(u32, u32)> = (0..width)
                        .filter(|&l| valid >> l & 1 == 1)
                        .filter(|&l| super::touching(p, r_a, Vec2::new(x[l], y[l]), r[l]))
                        .map(|l| (9, index[l]))
                        .collect();
                    let mut piece = Piece::default();
                    kernel(block, &lanes, &mut piece.append());
                    let out: Vec<(u32, u32)> = piece.packed().iter().map(|&v| unpack(v)).collect();
                    assert_eq!(
                        out, expected,
                        "width {width}, radius {r_a}, valid {valid:b}"
                    );
                    if valid == (1 << width) - 1 {
                        kept += out.len();
                        dropped += width - out.len();
                    }
                }
            }
        }
        // Both outcomes were exercised.
        assert!(kept > 0 && dropped > 0, "kept {kept}, dropped {dropped}");
    }

    type Kernel = fn(Block, &Lanes, &mut Writer);

    /// The kernels this CPU can run, with their widths.
    fn kernels() -> Vec<(Kernel, usize)> {
        let mut all: Vec<(Kernel, usize)> = vec![(block_baseline, LANES)];
        #[cfg(target_arch = "x86_64")]
        {
            #[allow(unsafe_code)]
            fn avx2(k: Block, b: &Lanes, p: &mut Writer) {
                // SAFETY: listed only where the CPU has AVX2.
                unsafe { super::x86::block_avx2(k, b, p) }
            }
            if crate::math::simd::avx2() {
                all.push((avx2, LANES));
            }
        }
        all
    }
}
