//! [`ContactRequests`]: which pairs of systems detection finds contacts for.

use bevy::prelude::*;

/// Which pairs of systems need contacts: the rules' and any a game adds by name.
#[derive(Resource, Debug, Default, Clone)]
pub struct ContactRequests {
    /// Pairs of system names requested by game code (e.g. for a user rule system).
    pub names: Vec<(String, String)>,
    /// The rules' pairs `(a, b, listed)`: `listed` when some rule needs the pairs themselves.
    pub(crate) from_rules: Vec<(usize, usize, bool)>,
}

/// Sorts requests `(a, b, listed)` and merges those of the same pair (listed if any is).
pub(crate) fn merge_requests(requests: &mut Vec<(usize, usize, bool)>) {
    requests.sort_unstable();
    requests.dedup_by(|later, kept| {
        let same = (later.0, later.1) == (kept.0, kept.1);
        kept.2 |= same && later.2;
        same
    });
}

impl ContactRequests {
    /// Asks for contacts between the systems called `a` and `b` every tick.
    pub fn add(&mut self, a: impl Into<String>, b: impl Into<String>) {
        let pair = (a.into(), b.into());
        if !self.names.contains(&pair) {
            self.names.push(pair);
        }
    }
}
