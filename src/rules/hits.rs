//! The subject particles a contact rule fires for, as a bitset read straight from the contacts.

use super::ranked::ResolvedRule;
use crate::detect::ContactSet;
use crate::sim::ParticlePool;

/// Marks the subject particles of rule `r` in this tick's contacts (both sides of a
/// same-system pair) in the bitset `marks` (kept between ticks), one bit a particle however many
/// contacts it has. With `within`, only contacts whose centres are at most that far apart. The
/// contacts are read once, straight into the bits: no list of hits.
pub(super) fn mark_contact_hits<'a>(
    r: &ResolvedRule,
    within: Option<f32>,
    subject: &ParticlePool,
    pool_of: &impl Fn(usize) -> Option<&'a ParticlePool>,
    contacts: &ContactSet,
    marks: &mut Vec<u64>,
) {
    marks.clear();
    marks.resize(subject.len().div_ceil(64), 0);
    for &(p, _) in &r.partners {
        if let Some(touched) = contacts.touched(r.subject, p) {
            // Detection marked the subjects itself (no distance of the rule's own to check).
            debug_assert!(within.is_none());
            for (m, t) in marks.iter_mut().zip(touched) {
                *m |= t;
            }
            continue;
        }
        let (Some(list), Some(partner)) = (contacts.between(r.subject, p), pool_of(p)) else {
            continue;
        };
        let same = p == r.subject;
        let mut mark = |i: u32| marks[i as usize / 64] |= 1 << (i % 64);
        // `for_each`: the contacts are held in pieces, and internal iteration runs each piece
        // as a plain loop.
        list.for_each(|(i, j)| {
            if let Some(w) = within
                && subject.positions()[i as usize].distance_squared(partner.positions()[j as usize])
                    > w * w
            {
                return;
            }
            mark(i);
            if same {
                mark(j);
            }
        });
    }
}

/// The marked particles of `marks`, in index order.
pub(super) fn marked(marks: &[u64]) -> impl Iterator<Item = u32> + '_ {
    marks.iter().enumerate().flat_map(|(w, &bits)| {
        let mut bits = bits;
        core::iter::from_fn(move || {
            (bits != 0).then(|| {
                let i = (w * 64) as u32 + bits.trailing_zeros();
                bits &= bits - 1;
                i
            })
        })
    })
}
