//! The one counting sort of the crate: items by cell key, stable within a cell, in O(n + cells)
//! over flat arrays of keys. The uniform grid sorts the pools with it every tick under the grid
//! method; the adaptive method sorts copies of each pair's particles into its fine grids.

/// Counts the items into `start` (`cells + 1` entries), so that afterwards
/// `start[c]..start[c + 1]` is where cell `c`'s items go in cell order.
pub(crate) fn count_cells(keys: &[u32], cells: usize, start: &mut Vec<u32>) {
    start.clear();
    start.resize(cells + 1, 0);
    // A local slice: the counts cannot alias the keys, so the loop keeps both in registers.
    let counts = &mut start[1..];
    add_counts(counts, keys);
    let mut acc = 0u32;
    for v in start.iter_mut() {
        acc += *v;
        *v = acc;
    }
}

/// `counts[k] += 1` for every key of `keys`, from eight parts of the keys at a time.
///
/// Keys close in memory are usually the same or neighbouring cells (the pools are kept near cell
/// order), so one pass in order would wait on every increment of the same counter before the
/// next; the eight parts of the array are far apart in the grid, so their increments are
/// independent and overlap.
#[inline(always)]
fn add_counts(counts: &mut [u32], keys: &[u32]) {
    const PARTS: usize = 8;
    let part = keys.len() / PARTS;
    let (body, tail) = keys.split_at(part * PARTS);
    for i in 0..part {
        for p in 0..PARTS {
            counts[body[p * part + i] as usize] += 1;
        }
    }
    for &k in tail {
        counts[k as usize] += 1;
    }
}

/// After [`count_cells`] with the same keys: writes `order[d] = i`, item `i`'s place `d` in cell
/// order (stable within a cell), and returns whether that order is the identity. `start` is used
/// as the cursor and is left as it was.
pub(crate) fn scatter_order(keys: &[u32], start: &mut [u32], order: &mut Vec<u32>) -> bool {
    order.clear();
    order.resize(keys.len(), 0);
    let mut identity = true;
    let order = &mut order[..];
    for (i, &key) in keys.iter().enumerate() {
        let d = &mut start[key as usize];
        order[*d as usize] = i as u32;
        identity &= *d as usize == i;
        *d += 1;
    }
    // Each cell's cursor ended at the next cell's start: shift back by one.
    start.copy_within(..start.len() - 1, 1);
    start[0] = 0;
    identity
}

/// The most parts [`sort_by_cell`] splits the cells into.
const MAX_PARTS: usize = 16;

/// From how many items [`sort_by_cell`] splits the work: every part reads every key, which
/// measured slower than one thread at 2 × 100,000 particles and faster at 2 × 1,000,000.
pub(crate) const SPLIT_SORT_MIN: usize = 256 * 1024;

/// Sorts the items of `keys` (all below `cells`) by cell, stable within a cell: `order[d] = i`,
/// item `i`'s place `d` in cell order, and `start` (`cells + 1` entries) the cells' starts. From
/// [`SPLIT_SORT_MIN`] items on the cells are split in ranges over the compute pool's threads:
/// each thread reads every key but counts, sums and places only the items of its own cells, so
/// it writes only its own parts of `start` and `order`. The result is the serial sort's.
pub(crate) fn sort_by_cell(keys: &[u32], cells: usize, start: &mut Vec<u32>, order: &mut Vec<u32>) {
    let n = keys.len();
    order.resize(n, 0);
    let parts = if super::par::parallel(n) && n >= SPLIT_SORT_MIN {
        super::par::threads().clamp(1, MAX_PARTS).min(cells)
    } else {
        1
    };
    if parts <= 1 {
        count_cells(keys, cells, start);
        scatter_order(keys, start, order);
        return;
    }
    // Counting part `p` owns the cells `bound(p)..bound(p + 1)`, whose ends are `start[1 + c]`;
    // every entry is written by its part, so nothing is zeroed here.
    let bound = |p: usize| p * cells / parts;
    start.truncate(cells + 1);
    start.resize(cells + 1, 0);
    start[0] = 0;
    let pool = super::par::compute_pool();
    let exec = super::exec::Execution::current();
    // Each part's cells counted and summed into ends within the part; the part's total.
    let totals = pool.scope(|scope| {
        let mut rest = &mut start[1..];
        for p in 0..parts {
            let (mine, tail) = rest.split_at_mut(bound(p + 1) - bound(p));
            rest = tail;
            let first = bound(p) as u32;
            scope.spawn(async move { exec.scope(|| count_part(keys, first, mine)) });
        }
    });
    // The ends overall.
    pool.scope(|scope| {
        let (mut rest, mut offset) = (&mut start[1..], 0u32);
        for (p, &total) in totals.iter().enumerate() {
            let (mine, tail) = rest.split_at_mut(bound(p + 1) - bound(p));
            rest = tail;
            scope.spawn(async move { mine.iter_mut().for_each(|v| *v += offset) });
            offset += total;
        }
    });
    // Placing is split by items, not cells (a system crowded into a few cells would leave one
    // thread all the work): placing part `q` owns the cells from `cut[q]`, the first whose end
    // reaches `q / parts` of the items.
    let mut cut = [cells; MAX_PARTS + 1];
    for (q, c) in cut.iter_mut().enumerate().take(parts) {
        let target = (q * n / parts) as u32;
        *c = if q == 0 {
            0
        } else {
            start[1..].partition_point(|&end| end < target)
        };
    }
    // Each placing part's first place: the start of its first cell.
    let base: [u32; MAX_PARTS + 1] = core::array::from_fn(|q| start[cut[q]]);
    pool.scope(|scope| {
        let (mut rest, mut places) = (&mut start[1..], &mut order[..]);
        for q in 0..parts {
            let (ends, tail) = rest.split_at_mut(cut[q + 1] - cut[q]);
            rest = tail;
            let (place, more) = places.split_at_mut((base[q + 1] - base[q]) as usize);
            places = more;
            let (first, base) = (cut[q] as u32, base[q]);
            scope.spawn(async move { exec.scope(|| place_part(keys, first, ends, place, base)) });
        }
    });
}

/// A part's counts: `ends[c - first]` becomes the end of cell `c`'s items among the part's
/// (the part's cells are `first..first + ends.len()`); returns how many items the part has.
fn count_part(keys: &[u32], first: u32, ends: &mut [u32]) -> u32 {
    ends.fill(0);
    for &k in keys {
        if let Some(c) = ends.get_mut(k.wrapping_sub(first) as usize) {
            *c += 1;
        }
    }
    let mut acc = 0u32;
    for v in ends.iter_mut() {
        acc += *v;
        *v = acc;
    }
    acc
}

/// A part's items into its `places` (the part's first place being `base` overall; `ends` its
/// cells' ends overall, the part's cells being `first..first + ends.len()`), from the last item
/// back so that each cell's end counts down to its start; then `ends` holds the ends again.
fn place_part(keys: &[u32], first: u32, ends: &mut [u32], places: &mut [u32], base: u32) {
    let Some(&end) = ends.last() else {
        return;
    };
    for (i, &k) in keys.iter().enumerate().rev() {
        if let Some(c) = ends.get_mut(k.wrapping_sub(first) as usize) {
            *c -= 1;
            places[(*c - base) as usize] = i as u32;
        }
    }
    // Each entry is now its cell's start, which is the end of the cell before.
    let last = ends.len() - 1;
    ends.copy_within(1.., 0);
    ends[last] = end;
}

#[cfg(test)]
mod tests {
    use super::{count_cells, scatter_order, sort_by_cell};

    /// The split sort is the serial one, on keys in order, scattered, and crowded into a few
    /// cells, past the parallel threshold.
    #[test]
    fn the_split_sort_is_the_serial_sort() {
        let n = super::SPLIT_SORT_MIN + 17;
        // One `start` for all: the split sort writes every entry, whatever it held before.
        let mut start = Vec::new();
        // In order, scattered, few cells, and nine in ten items in one of many cells (the
        // placing parts are cut by items, not cells).
        for (cells, spread, crowded) in [
            (1000usize, 1u64, false),
            (70_001, 7919, false),
            (5, 3, false),
            (70_001, 7919, true),
        ] {
            let key = |i: u64| match crowded && !i.is_multiple_of(10) {
                true => 4321,
                false => ((i * spread + i / 3) % cells as u64) as u32,
            };
            let keys: Vec<u32> = (0..n as u64).map(key).collect();
            let mut order = Vec::new();
            sort_by_cell(&keys, cells, &mut start, &mut order);
            let (mut s_start, mut s_order) = (Vec::new(), Vec::new());
            count_cells(&keys[..], cells, &mut s_start);
            scatter_order(&keys[..], &mut s_start, &mut s_order);
            assert_eq!(start, s_start, "{cells} cells");
            assert_eq!(order, s_order, "{cells} cells");
        }
    }

    #[test]
    fn a_stable_sort_by_key() {
        let keys: Vec<u32> = (0..1000u32).map(|i| (i * 7919 + 3) % 13).collect();
        let (mut start, mut order) = (Vec::new(), Vec::new());
        count_cells(&keys[..], 13, &mut start);
        assert_eq!(start.len(), 14);
        assert!(!scatter_order(&keys[..], &mut start, &mut order));
        let mut expected: Vec<u32> = (0..1000).collect();
        expected.sort_by_key(|&i| keys[i as usize]);
        assert_eq!(order, expected, "stable: equal keys keep their order");
        for c in 0..13 {
            let run = &order[start[c] as usize..start[c + 1] as usize];
            assert!(run.iter().all(|&i| keys[i as usize] == c as u32));
        }
        // Already in order: the identity, and said so.
        let sorted: Vec<u32> = expected.iter().map(|&i| keys[i as usize]).collect();
        count_cells(&sorted[..], 13, &mut start);
        assert!(scatter_order(&sorted[..], &mut start, &mut order));
    }
}
