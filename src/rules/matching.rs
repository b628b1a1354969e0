//! Who reacts this tick: the [`Claims`] that make a particle react to one rule only, and the
//! one-to-one matching of consuming rules over the tick's contact pairs.

use super::ranked::ResolvedRule;
use crate::detect::ContactSet;
use crate::sim::ParticlePool;

/// The particles that have reacted this tick, one bit each per system (registry index): a rule
/// takes a particle only if no rule before it in rank order did.
#[derive(Default)]
pub(crate) struct Claims {
    bits: Vec<Vec<u64>>,
}

impl Claims {
    /// Starts a tick for systems of `lens` particles (registry order).
    pub fn reset(&mut self, lens: impl ExactSizeIterator<Item = usize>) {
        self.bits.resize_with(lens.len(), Vec::new);
        for (bits, n) in self.bits.iter_mut().zip(lens) {
            bits.clear();
            bits.resize(n.div_ceil(64), 0);
        }
    }

    /// Whether particle `i` of `system` has reacted.
    #[inline]
    pub fn is_taken(&self, system: usize, i: u32) -> bool {
        self.bits
            .get(system)
            .and_then(|b| b.get(i as usize / 64))
            .is_none_or(|w| w & (1 << (i % 64)) != 0)
    }

    /// Takes particle `i` of `system`: `true` if it had not reacted yet.
    #[inline]
    pub fn take(&mut self, system: usize, i: u32) -> bool {
        let Some(w) = self
            .bits
            .get_mut(system)
            .and_then(|b| b.get_mut(i as usize / 64))
        else {
            return false;
        };
        let bit = 1 << (i % 64);
        let free = *w & bit == 0;
        *w |= bit;
        free
    }

    /// Bytes held.
    pub(crate) fn bytes(&self) -> usize {
        self.bits.iter().map(|b| 8 * b.capacity()).sum()
    }
}

/// A contact of a consuming rule: the two particles' spawn ranks (the canonical key) and pool
/// indices. 16 bytes a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Candidate {
    /// The subject's spawn rank in the high half, the partner's in the low half (see
    /// [`ParticlePool::spawn_rank`]).
    ranks: u64,
    /// The subject's index.
    i: u32,
    /// The partner's index.
    j: u32,
}

/// Matches the contacts of the consuming rule `r` one-to-one: partner systems in the rule's
/// order; against each, the pairs (centres at most `within` apart if set) in canonical order —
/// the subject's spawn order, then the partner's — each taken when neither particle has reacted
/// yet. Identities only, never pool indices. Calls `react(partner_system, i, j)` for every
/// matched pair. `candidates` is scratch kept between ticks.
pub(crate) fn match_pairs<'a>(
    r: &ResolvedRule,
    within: Option<f32>,
    pool_of: &impl Fn(usize) -> Option<&'a ParticlePool>,
    contacts: &ContactSet,
    (claims, candidates): (&mut Claims, &mut Vec<Candidate>),
    mut react: impl FnMut(usize, u32, u32),
) {
    let s = r.subject;
    let Some(subject) = pool_of(s) else {
        return;
    };
    for &(p, _) in &r.partners {
        let (Some(list), Some(partner)) = (contacts.between(s, p), pool_of(p)) else {
            continue;
        };
        candidates.clear();
        list.for_each(|(i, j)| {
            if let Some(w) = within
                && subject.positions()[i as usize].distance_squared(partner.positions()[j as usize])
                    > w * w
            {
                return;
            }
            let (mut i, mut j) = (i, j);
            let (mut ri, mut rj) = (
                subject.spawn_rank(i as usize),
                partner.spawn_rank(j as usize),
            );
            // A system against itself: the older particle is the subject.
            if p == s && rj < ri {
                (i, j, ri, rj) = (j, i, rj, ri);
            }
            candidates.push(Candidate {
                ranks: (ri as u64) << 32 | rj as u64,
                i,
                j,
            });
        });
        candidates.sort_unstable_by_key(|c| c.ranks);
        for c in candidates.iter() {
            if claims.is_taken(s, c.i) || claims.is_taken(p, c.j) {
                continue;
            }
            claims.take(s, c.i);
            claims.take(p, c.j);
            react(p, c.i, c.j);
        }
    }
}
