//! The block kernels against `touching`, every tier.

use super::{BASELINE, LANES, Lanes, Piece, Probe, Sink, block_mask};
use crate::detect::list::unpack;
use bevy::math::Vec2;

/// Every tier's kernels keep exactly the lanes `touching` keeps, in lane order: the mask of a
/// block for every run length and start, at distances on both sides of the touching radius,
/// and the pairs written for every mask.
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
        let probe = Probe {
            x: p.x,
            y: p.y,
            r: r_a,
        };
        for base in 0..LANES {
            for run in 0..=LANES {
                let expected: u32 = (0..run)
                    .filter(|&l| {
                        let j = base + l;
                        super::touching(p, r_a, Vec2::new(x[j], y[j]), r[j])
                    })
                    .map(|l| 1 << l)
                    .sum();
                for (tier, kernels) in tiers() {
                    let mask = (kernels.mask)(probe, base, run, &lanes);
                    assert_eq!(mask, expected, "tier {tier}, radius {r_a}, {base}+{run}");
                }
                if run == LANES {
                    kept += expected.count_ones();
                    dropped += LANES as u32 - expected.count_ones();
                }
            }
        }
    }
    // Both outcomes were exercised.
    assert!(kept > 0 && dropped > 0, "kept {kept}, dropped {dropped}");
    for base in [0, 3, LANES] {
        for mask in 0..1u32 << LANES {
            let expected: Vec<(u32, u32)> = (0..LANES)
                .filter(|&l| mask >> l & 1 == 1)
                .map(|l| (9, index[base + l]))
                .collect();
            for (tier, kernels) in tiers() {
                let mut piece = Piece::default();
                (kernels.put)(9, base, mask, &lanes, &mut piece);
                let out: Vec<(u32, u32)> = piece.packed().iter().map(|&v| unpack(v)).collect();
                assert_eq!(out, expected, "tier {tier}, mask {mask:b}");
            }
        }
    }
}

/// One tier's block test and pair writer.
struct Kernels {
    mask: fn(Probe, usize, usize, &Lanes) -> u32,
    put: fn(u32, usize, u32, &Lanes, &mut Piece),
}

/// The tiers this CPU can run.
fn tiers() -> Vec<(&'static str, Kernels)> {
    let mut all = vec![(
        "baseline",
        Kernels {
            mask: block_mask::<BASELINE>,
            put: |id, base, mask, b, piece| piece.append().hits::<BASELINE>(id, base, mask, b),
        },
    )];
    #[cfg(target_arch = "x86_64")]
    {
        #[allow(unsafe_code)]
        fn mask(p: Probe, base: usize, run: usize, b: &Lanes) -> u32 {
            // SAFETY: listed only where the CPU has AVX2; `base + LANES` is within the
            // test's padded arrays.
            unsafe { super::x86::mask_avx2(p, base, b) & ((1u32 << run) - 1) }
        }
        #[allow(unsafe_code)]
        fn put(id: u32, base: usize, m: u32, b: &Lanes, piece: &mut Piece) {
            // SAFETY: as for `mask`.
            unsafe { super::x86::put_avx2(id, base, m, b, &mut piece.append()) }
        }
        if crate::math::simd::avx2() {
            all.push(("avx2", Kernels { mask, put }));
        }
    }
    all
}
