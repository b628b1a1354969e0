//! The scan against a structure-of-arrays side (the adaptive method's sorted copies): a block of
//! [`LANES`] candidates is tested with three vector loads, and its touching pairs are packed to
//! the front of one vector store, with no branch on any test. AVX-512 and AVX2 versions run where
//! the CPU has them; every version does the same float operations in the same order as
//! [`touching`], so all of them find exactly the same pairs.

use bevy::prelude::*;

use super::contact::touching;
use super::window::{LANES, Pending, Side, visit_rows};
use crate::math::CellGeometry;

/// A side's particles as separate arrays: coordinates, radii and the index each is reported as.
/// `x`, `y` and `r` run at least [`LANES`] entries past the last particle (the padding of
/// [`pad`]), so that a block starting at any particle reads whole vectors.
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
    out: &mut Vec<(u32, u32)>,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::math::simd::avx512() {
            // SAFETY: `avx512()` checked that this CPU has AVX2, POPCNT and AVX-512F.
            #[allow(unsafe_code)]
            return unsafe { x86::scan_avx512::<SAME, MAP_A>(geometry, a, b, half_b, range, out) };
        }
        if crate::math::simd::avx2() {
            // SAFETY: `avx2()` checked that this CPU has AVX2 and POPCNT.
            #[allow(unsafe_code)]
            return unsafe { x86::scan_avx2::<SAME, MAP_A>(geometry, a, b, half_b, range, out) };
        }
    }
    scan_with::<SAME, MAP_A, BASELINE>(geometry, a, b, half_b, range, out);
}

/// The kernel tiers of [`scan_with`].
const BASELINE: u8 = 0;
#[cfg(target_arch = "x86_64")]
const AVX2: u8 = 1;
#[cfg(target_arch = "x86_64")]
const AVX512: u8 = 2;

/// [`scan_lanes`] with the block kernel of `TIER` (inlined into each tier's entry point).
#[inline(always)]
fn scan_with<const SAME: bool, const MAP_A: bool, const TIER: u8>(
    geometry: &CellGeometry,
    a: Side,
    b: &LaneRuns,
    half_b: f32,
    range: core::ops::Range<usize>,
    out: &mut Vec<(u32, u32)>,
) {
    let mut pending = Pending::new();
    let lanes = &b.lanes;
    visit_rows::<SAME, MAP_A>(geometry, a, b.start, half_b, range, |p, r, id_a, from, to| {
        let mut base = from;
        while base < to {
            // The lanes past the run's end are tested too, and dropped by `valid`.
            let valid = (1u32 << (to - base).min(LANES)) - 1;
            pending.reserve(out);
            let block = Block {
                p,
                r,
                id_a,
                base,
                valid,
            };
            match TIER {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: reached only from `scan_avx512`, which runs only where the CPU has
                // AVX-512F (and the block function's features are that function's).
                #[allow(unsafe_code)]
                AVX512 => unsafe { x86::block_avx512(&block, lanes, &mut pending) },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: reached only from `scan_avx2`, likewise for AVX2.
                #[allow(unsafe_code)]
                AVX2 => unsafe { x86::block_avx2(&block, lanes, &mut pending) },
                _ => block_baseline(&block, lanes, &mut pending),
            }
            base += LANES;
        }
    });
    pending.flush(out);
}

/// One block: particle `p` (radius `r`, reported as `id_a`) against the entries
/// `base..base + LANES`, of which the lanes set in `valid` belong to the run.
struct Block {
    p: Vec2,
    r: f32,
    id_a: u32,
    base: usize,
    valid: u32,
}

impl Block {
    /// The block's entries of one of the side's arrays.
    #[inline(always)]
    fn of<'a, T>(&self, v: &'a [T]) -> &'a [T; LANES] {
        v[self.base..self.base + LANES].try_into().unwrap()
    }
}

/// The portable block kernel: each lane written, the touching ones kept.
#[inline(always)]
fn block_baseline(k: &Block, b: &Lanes, pending: &mut Pending) {
    let (x, y, r, ids) = (k.of(b.x), k.of(b.y), k.of(b.r), k.of(b.index));
    let mut mask = 0u32;
    for l in 0..LANES {
        mask |= (touching(k.p, k.r, Vec2::new(x[l], y[l]), r[l]) as u32) << l;
    }
    pending.put_masked(mask & k.valid, k.id_a, |l| ids[l]);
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
    //! The AVX2 and AVX-512 block kernels and the scans that inline them.

    use core::arch::x86_64::*;

    use super::{AVX2, AVX512, Block, LaneRuns, PACK, scan_with};
    use crate::detect::window::{LANES, Pending, Side};
    use crate::math::CellGeometry;

    const _: () = assert!(LANES == 8, "the kernels hold a block in one 256-bit vector");

    #[target_feature(enable = "avx2,popcnt,avx512f")]
    pub(super) fn scan_avx512<const SAME: bool, const MAP_A: bool>(
        geometry: &CellGeometry,
        a: Side,
        b: &LaneRuns,
        half_b: f32,
        range: core::ops::Range<usize>,
        out: &mut Vec<(u32, u32)>,
    ) {
        scan_with::<SAME, MAP_A, AVX512>(geometry, a, b, half_b, range, out);
    }

    #[target_feature(enable = "avx2,popcnt")]
    pub(super) fn scan_avx2<const SAME: bool, const MAP_A: bool>(
        geometry: &CellGeometry,
        a: Side,
        b: &LaneRuns,
        half_b: f32,
        range: core::ops::Range<usize>,
        out: &mut Vec<(u32, u32)>,
    ) {
        scan_with::<SAME, MAP_A, AVX2>(geometry, a, b, half_b, range, out);
    }

    /// The block's tests, as [`touching`](crate::detect::contact::touching) does them:
    /// `(px − x)² + (py − y)² <= (r + r_b)²`, no fused multiply-add. Returns the mask of
    /// touching lanes in the run and the block's reported indices.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn test(k: &Block, b: &super::Lanes) -> (u32, __m256i) {
        let (x, y, r, ids) = (k.of(b.x), k.of(b.y), k.of(b.r), k.of(b.index));
        // SAFETY: each array is `LANES` = 8 elements of 4 bytes, the 32 bytes a load reads.
        let (x, y, r, ids) = unsafe {
            (
                _mm256_loadu_ps(x.as_ptr()),
                _mm256_loadu_ps(y.as_ptr()),
                _mm256_loadu_ps(r.as_ptr()),
                _mm256_loadu_si256(ids.as_ptr().cast()),
            )
        };
        let dx = _mm256_sub_ps(_mm256_set1_ps(k.p.x), x);
        let dy = _mm256_sub_ps(_mm256_set1_ps(k.p.y), y);
        let d2 = _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy));
        let reach = _mm256_add_ps(_mm256_set1_ps(k.r), r);
        let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(d2, _mm256_mul_ps(reach, reach));
        (_mm256_movemask_ps(hit) as u32 & k.valid, ids)
    }

    /// The AVX-512 block: the pairs widened to 64 bits and compressed by the mask.
    #[target_feature(enable = "avx2,popcnt,avx512f")]
    #[inline]
    pub(super) fn block_avx512(k: &Block, b: &super::Lanes, pending: &mut Pending) {
        let (mask, ids) = test(k, b);
        let pairs = _mm512_or_si512(
            _mm512_slli_epi64::<32>(_mm512_cvtepu32_epi64(ids)),
            _mm512_set1_epi64(k.id_a as i64),
        );
        let kept = _mm512_maskz_compress_epi64(mask as u8, pairs);
        let room = pending.room();
        // SAFETY: `room` is 8 `u64`s, the 64 bytes the store writes.
        unsafe { _mm512_storeu_si512(room.as_mut_ptr().cast(), kept) };
        pending.kept(mask.count_ones() as usize);
    }

    /// The AVX2 block: the kept indices permuted to the front by [`PACK`], then interleaved with
    /// `a`'s index into pairs.
    #[target_feature(enable = "avx2,popcnt")]
    #[inline]
    pub(super) fn block_avx2(k: &Block, b: &super::Lanes, pending: &mut Pending) {
        let (mask, ids) = test(k, b);
        let shifts = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
        let order = _mm256_srlv_epi32(_mm256_set1_epi32(PACK[mask as usize] as i32), shifts);
        let kept = _mm256_permutevar8x32_epi32(ids, order);
        let a = _mm256_set1_epi32(k.id_a as i32);
        let (lo, hi) = (
            _mm256_unpacklo_epi32(a, kept),
            _mm256_unpackhi_epi32(a, kept),
        );
        let room = pending.room();
        // SAFETY: `room` is 8 `u64`s; the two stores write its first and second 32 bytes.
        unsafe {
            let at = room.as_mut_ptr();
            _mm256_storeu_si256(at.cast(), _mm256_permute2x128_si256::<0x20>(lo, hi));
            _mm256_storeu_si256(at.add(4).cast(), _mm256_permute2x128_si256::<0x31>(lo, hi));
        }
        pending.kept(mask.count_ones() as usize);
    }
}

#[cfg(test)]
mod tests {
    use super::{Block, LANES, Lanes, Pending, block_baseline};

    /// Every kernel keeps exactly the pairs `touching` keeps, in lane order, for every mask of
    /// valid lanes, at distances on both sides of the touching radius.
    #[test]
    fn kernels_keep_the_touching_lanes_in_order() {
        let mut x: Vec<f32> = (0..LANES).map(|l| 0.1 * l as f32).collect();
        let mut y: Vec<f32> = (0..LANES).map(|l| 0.05 * (l % 3) as f32).collect();
        let mut r: Vec<f32> = (0..LANES).map(|l| 0.02 + 0.03 * (l % 2) as f32).collect();
        let mut index: Vec<u32> = (0..LANES as u32).map(|l| 100 + 7 * l).collect();
        super::pad(&mut x, &mut y, &mut r, &mut index);
        let lanes = Lanes {
            x: &x,
            y: &y,
            r: &r,
            index: &index,
        };
        let p = bevy::math::Vec2::new(0.33, 0.04);
        for r_a in [0.0, 0.05, 0.12, 0.3] {
            for valid in 0..=255u32 {
                let block = Block {
                    p,
                    r: r_a,
                    id_a: 9,
                    base: 0,
                    valid,
                };
                let expected: Vec<(u32, u32)> = (0..LANES)
                    .filter(|&l| valid >> l & 1 == 1)
                    .filter(|&l| {
                        super::touching(p, r_a, bevy::math::Vec2::new(x[l], y[l]), r[l])
                    })
                    .map(|l| (9, index[l]))
                    .collect();
                for kernel in kernels() {
                    let mut pending = Pending::new();
                    let mut out = Vec::new();
                    kernel(&block, &lanes, &mut pending);
                    pending.flush(&mut out);
                    assert_eq!(out, expected, "radius {r_a}, valid {valid:08b}");
                }
            }
        }
    }

    type Kernel = fn(&Block, &Lanes, &mut Pending);

    /// The kernels this CPU can run.
    fn kernels() -> Vec<Kernel> {
        let mut all: Vec<Kernel> = vec![block_baseline];
        #[cfg(target_arch = "x86_64")]
        {
            #[allow(unsafe_code)]
            fn avx2(k: &Block, b: &Lanes, p: &mut Pending) {
                // SAFETY: listed only where the CPU has AVX2.
                unsafe { super::x86::block_avx2(k, b, p) }
            }
            #[allow(unsafe_code)]
            fn avx512(k: &Block, b: &Lanes, p: &mut Pending) {
                // SAFETY: listed only where the CPU has AVX-512F.
                unsafe { super::x86::block_avx512(k, b, p) }
            }
            if crate::math::simd::avx2() {
                all.push(avx2);
            }
            if crate::math::simd::avx512() {
                all.push(avx512);
            }
        }
        all
    }
}
