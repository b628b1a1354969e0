//! The world's edges, one coordinate at a time: reflected (`Bounce`) or stopped (`Stop`).

/// Reflects one coordinate off the `[min, max]` walls, branch-free: the position is mirrored back
/// inside and the velocity points inwards.
#[inline(always)]
pub(super) fn bounce_axis(p: f32, v: f32, min: f32, max: f32) -> (f32, f32) {
    let below = p < min;
    let above = p > max;
    let from_min = (2.0 * min - p).min(max);
    let from_max = (2.0 * max - p).max(min);
    let p = if below {
        from_min
    } else if above {
        from_max
    } else {
        p
    };
    let v = if below {
        v.abs()
    } else if above {
        -v.abs()
    } else {
        v
    };
    (p, v)
}

/// Stops one coordinate at the `[min, max]` walls, branch-free: the position is put back on the
/// wall it passed and the velocity's outward part removed.
#[inline(always)]
pub(super) fn stop_axis(p: f32, v: f32, min: f32, max: f32) -> (f32, f32) {
    let below = p < min;
    let above = p > max;
    let v = if below {
        v.max(0.0)
    } else if above {
        v.min(0.0)
    } else {
        v
    };
    (p.clamp(min, max), v)
}
