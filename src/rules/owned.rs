//! [`Owned`]: a list whose items each remember the entity (an effect) they belong to.

use core::ops::{Deref, DerefMut};

use bevy::prelude::*;

use crate::error::IpsError;

/// Items in the order added, each with its owner, if any: removing one owner's items leaves every
/// other item in its order. It reads (and its items change in place) as a slice; items are
/// added and removed only through it, so the owners stay beside their items.
#[derive(Debug, Clone)]
pub(crate) struct Owned<T> {
    items: Vec<T>,
    owners: Vec<Option<Entity>>,
}

impl<T> Default for Owned<T> {
    fn default() -> Self {
        Self {
            items: Vec::new(),
            owners: Vec::new(),
        }
    }
}

impl<T> Owned<T> {
    /// Adds `item`, belonging to `owner`.
    pub fn push(&mut self, owner: Option<Entity>, item: T) {
        self.items.push(item);
        self.owners.push(owner);
    }

    /// Removes the items that belong to `owner`.
    pub fn remove_owned(&mut self, owner: Entity) {
        let mut owners = self.owners.iter();
        self.items
            .retain(|_| owners.next().is_some_and(|o| *o != Some(owner)));
        self.owners.retain(|o| *o != Some(owner));
    }

    /// Replaces the items of `owner` with `items`, at the place of its first item (at the end
    /// if it had none): a changed effect keeps its rank among the others.
    pub fn replace_owned(&mut self, owner: Entity, items: impl IntoIterator<Item = T>) {
        let at = self.owners.iter().position(|o| *o == Some(owner));
        self.remove_owned(owner);
        let at = at.unwrap_or(self.items.len());
        let new: Vec<T> = items.into_iter().collect();
        let n = new.len();
        self.items.splice(at..at, new);
        self.owners
            .splice(at..at, core::iter::repeat_n(Some(owner), n));
    }

    /// The items that belong to `owner`, in order.
    pub fn owned(&self, owner: Entity) -> impl Iterator<Item = &T> {
        self.items
            .iter()
            .zip(&self.owners)
            .filter(move |(_, o)| **o == Some(owner))
            .map(|(item, _)| item)
    }

    /// Removes every item.
    pub fn clear(&mut self) {
        self.items.clear();
        self.owners.clear();
    }
}

impl<T> Deref for Owned<T> {
    type Target = [T];

    fn deref(&self) -> &[T] {
        &self.items
    }
}

impl<T> DerefMut for Owned<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.items
    }
}

/// A rule that checks its own numbers before it is added or replaced.
pub trait CheckedRule: Clone + Send + Sync + 'static {
    /// An error naming the field and the value, or `Ok`.
    fn check(&self) -> Result<(), IpsError>;
}

/// The rules of one kind in the app ([`ColliderRules`](crate::rules::colliders::ColliderRules),
/// [`ForceRules`](crate::rules::forces::ForceRules)), each with the entity (an effect) it
/// belongs to, if any: every rule is checked on the way in, and an effect's rules are replaced
/// at their place among the others'.
#[derive(Resource, Debug, Clone)]
pub struct OwnedRules<T> {
    rules: Owned<T>,
}

impl<T> Default for OwnedRules<T> {
    fn default() -> Self {
        Self {
            rules: Owned::default(),
        }
    }
}

impl<T: CheckedRule> OwnedRules<T> {
    /// Adds `rule`, or refuses it with an error naming the field and the value.
    pub fn add(&mut self, rule: T) -> Result<&mut Self, IpsError> {
        self.add_owned(None, rule)
    }

    /// [`add`](Self::add) a rule that belongs to `owner` (an effect entity).
    pub fn add_owned(&mut self, owner: Option<Entity>, rule: T) -> Result<&mut Self, IpsError> {
        rule.check()?;
        self.rules.push(owner, rule);
        Ok(self)
    }

    /// Removes the rules that belong to `owner`.
    pub fn remove_owned(&mut self, owner: Entity) {
        self.rules.remove_owned(owner);
    }

    /// Replaces the rules of `owner` with `rules` at the place of its first rule (last if it had
    /// none); every rule is checked first, and on an error nothing changes.
    pub fn replace_owned(&mut self, owner: Entity, rules: &[T]) -> Result<(), IpsError> {
        rules.iter().try_for_each(T::check)?;
        self.rules.replace_owned(owner, rules.iter().cloned());
        Ok(())
    }

    /// The rules that belong to `owner`, in order.
    pub fn owned(&self, owner: Entity) -> impl Iterator<Item = &T> {
        self.rules.owned(owner)
    }

    /// The rules, in the order added.
    pub fn rules(&self) -> &[T] {
        &self.rules
    }

    /// Replaces rule `index` (checked first; on error the old rule stays): the panel's edits.
    pub fn set(&mut self, index: usize, rule: T) -> Result<(), IpsError> {
        rule.check()?;
        let len = self.rules.len();
        let slot = self
            .rules
            .get_mut(index)
            .ok_or(IpsError::UnknownRule { index, len })?;
        *slot = rule;
        Ok(())
    }

    /// Removes every rule.
    pub fn clear(&mut self) {
        self.rules.clear();
    }
}

#[cfg(test)]
mod tests {
    use bevy::prelude::*;

    use super::Owned;

    #[test]
    fn removing_an_owner_keeps_the_others_in_order() {
        let (a, b) = (
            Entity::from_raw_u32(1).unwrap(),
            Entity::from_raw_u32(2).unwrap(),
        );
        let mut list = Owned::default();
        for (owner, item) in [
            (None, 0),
            (Some(a), 1),
            (Some(b), 2),
            (Some(a), 3),
            (None, 4),
        ] {
            list.push(owner, item);
        }
        assert_eq!(list.owned(a).copied().collect::<Vec<_>>(), [1, 3]);
        list.remove_owned(a);
        assert_eq!(&list[..], [0, 2, 4]);
        assert_eq!(list.owned(b).copied().collect::<Vec<_>>(), [2]);
        assert_eq!(list.owned(a).count(), 0);
        list[1] = 20;
        list.remove_owned(b);
        assert_eq!(
            &list[..],
            [0, 4],
            "an item changed in place keeps its owner"
        );
        list.replace_owned(a, [7]);
        assert_eq!(&list[..], [0, 4, 7], "an owner with no items goes last");
        list.push(None, 8);
        list.replace_owned(a, [5, 6]);
        assert_eq!(
            &list[..],
            [0, 4, 5, 6, 8],
            "replaced where its first item was"
        );
        assert_eq!(list.owned(a).copied().collect::<Vec<_>>(), [5, 6]);
        list.clear();
        assert!(list.is_empty());
    }
}
