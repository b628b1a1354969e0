//! The narrow phase and where contacts go.

use bevy::prelude::*;

/// The thesis's narrow phase: circles (centre = particle centre, radius = size/2) touch when the
/// distance of the centres is at most the sum of the radii.
#[inline(always)]
pub fn touching(pa: Vec2, ra: f32, pb: Vec2, rb: f32) -> bool {
    let d = pa - pb;
    let r = ra + rb;
    d.x * d.x + d.y * d.y <= r * r
}

/// Receives contacting pairs `(i, j)`: `i` indexes the first system, `j` the second.
pub trait ContactSink {
    /// One contacting pair.
    fn push(&mut self, i: u32, j: u32);
}

impl ContactSink for Vec<(u32, u32)> {
    #[inline]
    fn push(&mut self, i: u32, j: u32) {
        Vec::push(self, (i, j));
    }
}
