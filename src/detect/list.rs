//! Where the exact scans write contacts: [`ContactList`], one pair of systems' contacts in
//! pieces (one per parallel chunk of the searching side, in chunk order), each a buffer of packed
//! pairs that the scan kernels store into directly, a vector of pairs at a time. A contact is
//! written once and never copied: the rules read the pieces in place.
//!
//! A list has a budget of pairs: all or nothing. When a pair of systems has more contacts than
//! the budget, none is listed that tick and all are counted as dropped. What is kept is then
//! the same under every exact method and on any number of threads (each finds the same
//! contacts), which a budget spent in the order of the search would not be. The chunks share
//! the budget evenly as they write; a chunk that passes its share while the whole is within
//! the budget (one dense spot) is written again in one piece, on one thread. The pieces' kept
//! buffers so hold at most twice the budget.

use super::touching::ContactSink;
use super::window::LANES;
use crate::math::par::{chunk_count, each_chunk};

/// A pair `(a, b)` packed as the pieces hold it: `a | b << 32`.
#[inline(always)]
pub(crate) fn pack(a: u32, b: u32) -> u64 {
    a as u64 | (b as u64) << 32
}

/// The pair packed by [`pack`].
#[inline(always)]
pub(crate) fn unpack(v: u64) -> (u32, u32) {
    (v as u32, (v >> 32) as u32)
}

/// One piece of a [`ContactList`]: packed pairs `buf[..len]`, the buffer kept longer than that
/// (and kept between ticks) so that a kernel can always store a whole block past the end.
///
/// A piece keeps at most `cap` pairs: the ones found past it are counted in `overflow` and
/// dropped, so a pathological layout (every particle on one spot) costs time, never an
/// allocation past the budget.
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    buf: Vec<u64>,
    len: usize,
    cap: usize,
    overflow: u64,
}

impl Default for Piece {
    fn default() -> Self {
        Self {
            buf: Vec::new(),
            len: 0,
            cap: usize::MAX,
            overflow: 0,
        }
    }
}

impl Piece {
    /// Empties the piece (its buffer stays); it will keep at most `cap` pairs.
    pub(crate) fn clear_with_cap(&mut self, cap: usize) {
        self.len = 0;
        self.cap = cap;
        self.overflow = 0;
    }

    /// The packed pairs.
    pub(crate) fn packed(&self) -> &[u64] {
        &self.buf[..self.len]
    }

    /// Pairs held.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// The pairs in order.
    pub(crate) fn pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.packed().iter().map(|&v| unpack(v))
    }

    /// A writer that appends to the piece; the count is written back when it is dropped.
    #[inline(always)]
    pub(crate) fn append(&mut self) -> Writer<'_> {
        Writer {
            len: self.len,
            piece: self,
        }
    }

    /// Bytes held.
    fn bytes(&self) -> usize {
        8 * self.buf.capacity()
    }
}

impl ContactSink for Piece {
    #[inline]
    fn push(&mut self, i: u32, j: u32) {
        self.append().push(true, i, j);
    }
}

/// Appends to a [`Piece`], the count held apart from the piece while it writes, so that the
/// compiler keeps it in a register instead of reloading it after every store into the buffer.
pub(crate) struct Writer<'a> {
    piece: &'a mut Piece,
    len: usize,
}

impl Writer<'_> {
    /// Makes room for [`LANES`] more pairs past the end.
    #[inline(always)]
    fn reserve(&mut self) {
        if self.len + LANES > self.piece.buf.len() {
            self.grow();
        }
    }

    #[cold]
    fn grow(&mut self) {
        let cap = self.piece.cap;
        if self.len >= cap {
            // Over the budget: the pairs past it are counted and written over.
            self.piece.overflow += (self.len - cap) as u64;
            self.len = cap;
            if self.len + LANES <= self.piece.buf.len() {
                return;
            }
        }
        let buf = &mut self.piece.buf;
        let size = (2 * buf.len())
            .max(self.len + LANES)
            .max(1024)
            .min(cap.saturating_add(LANES));
        buf.resize(size, 0);
    }

    /// One pair, kept if `hit` (written either way: no branch on the test).
    #[inline(always)]
    pub(crate) fn push(&mut self, hit: bool, a: u32, b: u32) {
        self.reserve();
        self.piece.buf[self.len] = pack(a, b);
        self.len += hit as usize;
    }

    /// Writes the pairs `(a, b(k))` of lanes `0..LANES`, keeping those whose bit is set in
    /// `mask`.
    #[inline(always)]
    pub(crate) fn put_masked(&mut self, mask: u32, a: u32, b: impl Fn(usize) -> u32) {
        self.reserve();
        let mut len = self.len;
        for k in 0..LANES {
            self.piece.buf[len] = pack(a, b(k));
            len += ((mask >> k) & 1) as usize;
        }
        self.len = len;
    }

    /// The next [`LANES`] slots past the end, for a kernel that stores a block's kept pairs at
    /// their start and then calls [`kept`](Self::kept) (the x86 kernels; elsewhere unused).
    #[inline(always)]
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn room(&mut self) -> &mut [u64; LANES] {
        self.reserve();
        let len = self.len;
        (&mut self.piece.buf[len..len + LANES]).try_into().unwrap()
    }

    /// Counts `n` pairs written into [`room`](Self::room).
    #[inline(always)]
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn kept(&mut self, n: usize) {
        self.len += n;
    }
}

impl Drop for Writer<'_> {
    #[inline(always)]
    fn drop(&mut self) {
        let cap = self.piece.cap;
        if self.len > cap {
            self.piece.overflow += (self.len - cap) as u64;
            self.len = cap;
        }
        self.piece.len = self.len;
    }
}

/// One pair of systems' contacts: the pieces `pieces[..used]` in order, or none and every
/// contact counted in `dropped` when there were more than the budget.
#[derive(Debug, Clone, Default)]
pub(crate) struct ContactList {
    pieces: Vec<Piece>,
    used: usize,
    dropped: u64,
}

impl ContactList {
    /// Empties the list (the pieces' buffers stay).
    pub(crate) fn clear(&mut self) {
        self.used = 0;
        self.dropped = 0;
    }

    /// The list as one piece written by `work`, if it finds at most `cap` pairs.
    pub(crate) fn fill_one(&mut self, cap: usize, work: impl FnOnce(&mut Piece)) {
        if self.pieces.is_empty() {
            self.pieces.push(Piece::default());
        }
        self.pieces[0].clear_with_cap(cap);
        work(&mut self.pieces[0]);
        self.used = 1;
        self.dropped = 0;
        self.settle(cap);
    }

    /// The list written by `work(range, piece)` over `0..n` in chunks (on the compute pool when
    /// `n` is large), one piece per chunk in order: the same pairs in the same order on any
    /// number of threads, if there are at most `cap` of them.
    pub(crate) fn fill_chunks(
        &mut self,
        n: usize,
        cap: usize,
        work: impl Fn(core::ops::Range<usize>, &mut Piece) + Sync,
    ) {
        let share = cap / chunk_count(n).max(1);
        self.used = each_chunk(n, &mut self.pieces, |r, piece| {
            piece.clear_with_cap(share);
            work(r, piece)
        });
        self.dropped = 0;
        let passed_a_share = self.pieces().iter().any(|p| p.overflow > 0);
        if passed_a_share && self.found() <= cap as u64 {
            // Within the budget, but one chunk passed its share: the same pairs in one piece.
            self.fill_one(cap, |piece| work(0..n, piece));
            return;
        }
        self.settle(cap);
    }

    /// Every contact the pieces met, kept or past a cap.
    fn found(&self) -> u64 {
        self.pieces()
            .iter()
            .map(|p| p.len as u64 + p.overflow)
            .sum()
    }

    /// All or nothing: over `cap`, the pieces are emptied and every contact is counted dropped.
    fn settle(&mut self, cap: usize) {
        let found = self.found();
        if found > cap as u64 {
            for p in &mut self.pieces[..self.used] {
                p.len = 0;
            }
            self.dropped = found;
        }
    }

    /// Contacts found and not listed (all of them, when there were more than the budget).
    pub(crate) fn overflow(&self) -> u64 {
        self.dropped
    }

    /// The pieces in order.
    pub(crate) fn pieces(&self) -> &[Piece] {
        &self.pieces[..self.used]
    }

    /// The pairs in order.
    pub(crate) fn iter(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.pieces().iter().flat_map(Piece::pairs)
    }

    /// Pairs held.
    pub(crate) fn len(&self) -> usize {
        self.pieces().iter().map(Piece::len).sum()
    }

    /// Bytes held.
    pub(crate) fn bytes(&self) -> usize {
        self.pieces.iter().map(Piece::bytes).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::{ContactList, Piece, pack, unpack};

    #[test]
    fn pieces_keep_what_was_kept_in_order_and_grow() {
        let mut p = Piece::default();
        {
            let mut w = p.append();
            for k in 0..5000u32 {
                w.push(k % 3 == 0, k, k + 1);
            }
            w.put_masked(0b1010_0001, 7, |l| 100 + l as u32);
        }
        let mut w = p.append();
        let room = w.room();
        room[0] = pack(1, 2);
        w.kept(1);
        drop(w);
        let got: Vec<(u32, u32)> = p.packed().iter().map(|&v| unpack(v)).collect();
        let mut want: Vec<(u32, u32)> = (0..5000)
            .filter(|k| k % 3 == 0)
            .map(|k| (k, k + 1))
            .collect();
        want.extend([(7, 100), (7, 105), (7, 107), (1, 2)]);
        assert_eq!(got, want);
        assert_eq!(unpack(pack(u32::MAX, 3)), (u32::MAX, 3));
    }

    #[test]
    fn a_capped_piece_keeps_the_first_pairs_and_counts_the_rest() {
        let mut list = ContactList::default();
        list.fill_one(100, |p| {
            let mut w = p.append();
            for k in 0..5000u32 {
                w.push(k % 2 == 0, k, k);
            }
            w.put_masked(u32::MAX, 9, |l| l as u32);
        });
        let lanes = super::LANES as u64;
        assert_eq!(list.len(), 0, "over the budget, nothing is listed");
        assert_eq!(list.overflow(), 2500 + lanes, "every contact counted");
        assert!(list.bytes() <= 8 * (100 + 2 * super::LANES).max(1024));
        list.fill_one(2500 + lanes as usize, |p| {
            let mut w = p.append();
            for k in 0..5000u32 {
                w.push(k % 2 == 0, k, k);
            }
            w.put_masked(u32::MAX, 9, |l| l as u32);
        });
        assert_eq!((list.len() as u64, list.overflow()), (2500 + lanes, 0));
        assert!(list.iter().take(100).eq((0..100).map(|k| (2 * k, 2 * k))));
    }

    #[test]
    fn a_dense_chunk_within_the_budget_keeps_every_pair_and_one_over_it_keeps_none() {
        // Every contact in the first chunk: it passes its share of any budget that holds them.
        let n = 4 * crate::math::par::CHUNK;
        let dense = 3000;
        let work = |r: core::ops::Range<usize>, p: &mut Piece| {
            let mut w = p.append();
            for i in r.filter(|&i| i < dense) {
                for j in 0..3u32 {
                    w.push(true, i as u32, j);
                }
            }
        };
        let mut all = ContactList::default();
        all.fill_chunks(n, usize::MAX, work);
        assert_eq!(all.len(), 3 * dense);
        for threads in [1, 2] {
            let exec = crate::math::Execution {
                serial: threads == 1,
                ..Default::default()
            };
            exec.scope(|| {
                let mut list = ContactList::default();
                list.fill_chunks(n, 3 * dense, work);
                assert_eq!(list.overflow(), 0);
                assert!(list.iter().eq(all.iter()), "every pair, in order");
                list.fill_chunks(n, 3 * dense - 1, work);
                assert_eq!((list.len(), list.overflow()), (0, 3 * dense as u64));
            });
        }
    }

    #[test]
    fn a_list_in_chunks_is_the_list_in_one_piece() {
        let work = |r: core::ops::Range<usize>, p: &mut Piece| {
            let mut w = p.append();
            for i in r {
                w.push(i % 7 < 3, i as u32, (i / 7) as u32);
            }
        };
        let n = 5 * crate::math::par::CHUNK + 123;
        let (mut chunked, mut one) = (ContactList::default(), ContactList::default());
        chunked.fill_chunks(n, usize::MAX, work);
        one.fill_one(usize::MAX, |p| work(0..n, p));
        assert!(chunked.pieces().len() > 1);
        assert_eq!(chunked.len(), one.len());
        assert!(chunked.iter().eq(one.iter()));
        chunked.clear();
        assert_eq!(chunked.iter().count(), 0);
    }
}
