//! The AVX2 block kernel and the scan that inlines it.

use core::arch::x86_64::*;

use super::{AVX2, LaneRuns, Lanes, Probe, Sink, scan_with};
use crate::detect::list::Writer;
use crate::detect::window::{LANES, Side};
use crate::math::CellGeometry;

/// For each 8-bit mask, the positions of its set bits in order, three bits each: the lane
/// permutation that packs a block's kept pairs to the front.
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

/// The block's tests, as [`touching`](crate::detect::touching::touching) does them:
/// `(px − x)² + (py − y)² <= (r + r_b)²`, no fused multiply-add. Returns the mask of
/// touching lanes.
///
/// # Safety
/// The CPU has AVX2, and `base + LANES` is within each of `b`'s arrays.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn mask_avx2(p: Probe, base: usize, b: &Lanes) -> u32 {
    debug_assert!(base + LANES <= b.x.len().min(b.y.len()).min(b.r.len()));
    // SAFETY: the caller keeps the 8 floats from `base` within each array.
    let (x, y, r) = unsafe {
        (
            _mm256_loadu_ps(b.x.as_ptr().add(base)),
            _mm256_loadu_ps(b.y.as_ptr().add(base)),
            _mm256_loadu_ps(b.r.as_ptr().add(base)),
        )
    };
    let dx = _mm256_sub_ps(_mm256_set1_ps(p.x), x);
    let dy = _mm256_sub_ps(_mm256_set1_ps(p.y), y);
    let d2 = _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy));
    let reach = _mm256_add_ps(_mm256_set1_ps(p.r), r);
    let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(d2, _mm256_mul_ps(reach, reach));
    _mm256_movemask_ps(hit) as u32
}

/// The AVX2 block's pairs: the kept indices permuted to the front by [`PACK`], then
/// interleaved with `a`'s index into pairs.
///
/// # Safety
/// The CPU has AVX2 and POPCNT, and `base + LANES` is within `b.index`.
#[target_feature(enable = "avx2,popcnt")]
#[inline]
pub(super) unsafe fn put_avx2(id_a: u32, base: usize, mask: u32, b: &Lanes, out: &mut Writer) {
    debug_assert!(base + LANES <= b.index.len());
    // SAFETY: the caller keeps the 8 indices from `base` within the array.
    let ids = unsafe { _mm256_loadu_si256(b.index.as_ptr().add(base).cast()) };
    let shifts = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
    let order = _mm256_srlv_epi32(_mm256_set1_epi32(PACK[mask as usize] as i32), shifts);
    let kept = _mm256_permutevar8x32_epi32(ids, order);
    let a = _mm256_set1_epi32(id_a as i32);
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
