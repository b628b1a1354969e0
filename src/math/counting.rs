//! The one counting sort of the crate: items by cell key, stable within a cell, in O(n + cells)
//! over flat arrays. The uniform grid sorts the pools with it every tick under the grid method;
//! the adaptive method sorts copies of each pair's particles into its fine grids.

use core::ops::Range;

/// Items whose keys are written a block at a time.
pub const KEY_BLOCK: usize = 256;

/// Counts `n` items into `start` (`cells + 1` entries), so that afterwards `start[c]..start[c + 1]`
/// is where cell `c`'s items go in cell order. `keys(range, out)` writes the keys of the items
/// `range` into `out` (at most [`KEY_BLOCK`] at a time), so a caller may compute keys instead of
/// storing them.
pub(crate) fn count_cells(
    n: usize,
    cells: usize,
    keys: &impl Fn(Range<usize>, &mut [u32]),
    start: &mut Vec<u32>,
) {
    start.clear();
    start.resize(cells + 1, 0);
    let mut block = [0u32; KEY_BLOCK];
    // Local slices: the counts cannot alias the keys, so the loop keeps both in registers.
    let counts = &mut start[1..];
    for first in (0..n).step_by(KEY_BLOCK) {
        let range = first..(first + KEY_BLOCK).min(n);
        let block = &mut block[..range.len()];
        keys(range, block);
        for &k in block.iter() {
            counts[k as usize] += 1;
        }
    }
    let mut acc = 0u32;
    for v in start.iter_mut() {
        acc += *v;
        *v = acc;
    }
}

/// After [`count_cells`] with the same `keys`: writes `order[d] = i`, item `i`'s place `d` in
/// cell order (stable within a cell), and returns whether that order is the identity. `start`
/// is used as the cursor and is left as it was.
pub(crate) fn scatter_order(
    n: usize,
    keys: &impl Fn(Range<usize>, &mut [u32]),
    start: &mut [u32],
    order: &mut Vec<u32>,
) -> bool {
    order.clear();
    order.resize(n, 0);
    let mut block = [0u32; KEY_BLOCK];
    let mut identity = true;
    for first in (0..n).step_by(KEY_BLOCK) {
        let range = first..(first + KEY_BLOCK).min(n);
        let block = &mut block[..range.len()];
        keys(range.clone(), block);
        for (i, &k) in range.zip(block.iter()) {
            let d = &mut start[k as usize];
            order[*d as usize] = i as u32;
            identity &= *d as usize == i;
            *d += 1;
        }
    }
    // Each cell's cursor ended at the next cell's start: shift back by one.
    start.copy_within(..start.len() - 1, 1);
    start[0] = 0;
    identity
}

#[cfg(test)]
mod tests {
    use super::{count_cells, scatter_order};

    #[test]
    fn a_stable_sort_by_key() {
        let keys: Vec<u32> = (0..1000u32).map(|i| (i * 7919 + 3) % 13).collect();
        let by_key = |r: core::ops::Range<usize>, out: &mut [u32]| out.copy_from_slice(&keys[r]);
        let (mut start, mut order) = (Vec::new(), Vec::new());
        count_cells(keys.len(), 13, &by_key, &mut start);
        assert_eq!(start.len(), 14);
        assert!(!scatter_order(keys.len(), &by_key, &mut start, &mut order));
        let mut expected: Vec<u32> = (0..1000).collect();
        expected.sort_by_key(|&i| keys[i as usize]);
        assert_eq!(order, expected, "stable: equal keys keep their order");
        for c in 0..13 {
            let run = &order[start[c] as usize..start[c + 1] as usize];
            assert!(run.iter().all(|&i| keys[i as usize] == c as u32));
        }
        // Already in order: the identity, and said so.
        let sorted: Vec<u32> = expected.iter().map(|&i| keys[i as usize]).collect();
        let by_key = |r: core::ops::Range<usize>, out: &mut [u32]| out.copy_from_slice(&sorted[r]);
        count_cells(sorted.len(), 13, &by_key, &mut start);
        assert!(scatter_order(sorted.len(), &by_key, &mut start, &mut order));
    }
}
