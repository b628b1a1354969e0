//! The naive method: all pairs. The reference the exact methods are tested against.

use bevy::prelude::*;

use super::touching::{ContactSink, touching};

/// Every contacting pair between particles `a` (positions, sizes) and `b`. With `same` (a system
/// against itself) each unordered pair `i < j` is reported once.
pub fn naive_contacts(
    a_pos: &[Vec2],
    a_size: &[f32],
    b_pos: &[Vec2],
    b_size: &[f32],
    same: bool,
    out: &mut impl ContactSink,
) {
    for (i, (pa, sa)) in a_pos.iter().zip(a_size).enumerate() {
        let ra = 0.5 * sa;
        let start = if same { i + 1 } else { 0 };
        for (j, (pb, sb)) in b_pos[start..].iter().zip(&b_size[start..]).enumerate() {
            if touching(*pa, ra, *pb, 0.5 * sb) {
                out.push(i as u32, (start + j) as u32);
            }
        }
    }
}
