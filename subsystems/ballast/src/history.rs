//! The committed tangential histories of the last accepted step, grouped by particle.
//!
//! Each contact belongs to the group of the lowest particle index it touches (a particle pair
//! `(a, b)` with `a < b` to `a`; a particle against a main-system body to the particle). The
//! entries are stored group after group (a compressed-row list), so that the next detection,
//! which walks the pairs in ascending order, finds a contact's history by scanning the few
//! entries of its group, nearly in memory order, instead of hashing its key into a table
//! spread over the whole medium (a cache miss per contact at 10,000 particles).
//!
//! Every entry is live: when a step is accepted, the list is overwritten in place if the same
//! contacts carry force as before (the usual step of a settled medium), and rebuilt from the
//! contacts that carry force otherwise; a contact that carried none forgets its history.

use crate::ballast::{BodyRef, Committed, ContactKey};

/// No history entry (a contact new in this step).
pub const NO_SLOT: u32 = u32::MAX;

// what a rebuilt list is filled with before its entries are placed (every one is overwritten)
const PLACEHOLDER: Entry = Entry {
    group: 0,
    key: ContactKey {
        vertex_body: 0,
        vertex: 0,
        edge_body: 0,
    },
    bodies: (BodyRef::Particle(0), BodyRef::Particle(0)),
    committed: Committed {
        s: 0.0,
        edge: 0,
        stamp: 0,
    },
};

/// One committed history: its group, the contact's key and bodies, and the value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// The contact's lowest particle index.
    pub group: u32,
    /// The contact's identity.
    pub key: ContactKey,
    /// The vertex body and the edge body, by index (what the tracking of lost contacts
    /// rebuilds a contact from).
    pub bodies: (BodyRef, BodyRef),
    /// The committed value.
    pub committed: Committed,
}

/// Committed histories grouped by particle (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct CommittedHistory {
    // entries of group g: entries[start[g]..start[g + 1]], each with its group
    start: Vec<u32>,
    entries: Vec<Entry>,
}

impl CommittedHistory {
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True without entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The slot of `key` in `group`, or [`NO_SLOT`].
    #[inline]
    pub fn find(&self, group: usize, key: &ContactKey) -> u32 {
        if group >= self.start.len().saturating_sub(1) {
            return NO_SLOT;
        }
        let (lo, hi) = (self.start[group] as usize, self.start[group + 1] as usize);
        self.entries[lo..hi]
            .iter()
            .position(|e| e.key == *key)
            .map_or(NO_SLOT, |p| (lo + p) as u32)
    }

    /// The entry in `slot` (from [`Self::find`]).
    #[inline]
    pub fn get(&self, slot: u32) -> &Committed {
        &self.entries[slot as usize].committed
    }

    /// Every entry with its slot, in slot order.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// Replaces every entry by the items `0..count` that carry one, grouped for `groups`
    /// groups: `group_of(k)` is item k's group when it carries an entry, and `entry(k)` the
    /// entry itself; the entries of a group keep the order of their items. Items whose group
    /// is out of range are dropped.
    ///
    /// A counting sort straight from the items, so that no sorting scratch is allocated (the
    /// entries of a dense medium weigh megabytes): the cheap `group_of` is called twice per
    /// item (to count, then to place), the entry, with its identity to look up, once per
    /// entry.
    pub fn rebuild(
        &mut self,
        groups: usize,
        count: usize,
        group_of: impl Fn(usize) -> Option<u32>,
        entry: impl Fn(usize) -> Entry,
    ) {
        let kept = |k| group_of(k).filter(|&g| (g as usize) < groups);
        let start = &mut self.start;
        start.clear();
        start.resize(groups + 1, 0);
        for g in (0..count).filter_map(kept) {
            start[g as usize + 1] += 1;
        }
        for g in 0..groups {
            start[g + 1] += start[g];
        }
        let total = start[groups] as usize;
        crate::buffers::clear_with_room(&mut self.entries, total);
        self.entries.resize(total, PLACEHOLDER);
        // start[g] runs from the start of g's entries to their end while they are placed, and
        // is then where g + 1's start: shifted by one, the groups' starts again
        for k in 0..count {
            if let Some(g) = kept(k) {
                let at = &mut start[g as usize];
                let e = entry(k);
                debug_assert_eq!(e.group, g, "an item's entry is in the group it named");
                self.entries[*at as usize] = e;
                *at += 1;
            }
        }
        start.copy_within(0..groups, 1);
        start[0] = 0;
    }

    /// Overwrites the values in place when the items that carry one are exactly the entries:
    /// each names its slot (found at detection) and there are as many as there are entries;
    /// returns false and changes nothing otherwise (then [`Self::rebuild`] is needed). This is
    /// the common step of a settled medium, where no contact opens or closes.
    ///
    /// The slots of distinct contacts are distinct (their keys are), so as many slotted items
    /// as entries cover every entry once.
    pub fn overwrite(
        &mut self,
        count: usize,
        item: impl Fn(usize) -> Option<(u32, Committed)>,
    ) -> bool {
        let mut carried = 0;
        for k in 0..count {
            if let Some((slot, _)) = item(k) {
                if slot == NO_SLOT {
                    return false;
                }
                carried += 1;
            }
        }
        if carried != self.entries.len() {
            return false;
        }
        for k in 0..count {
            if let Some((slot, c)) = item(k) {
                self.entries[slot as usize].committed = c;
            }
        }
        true
    }

    /// True when every entry was committed by the step `stamp` (a consistency check).
    pub fn all_committed_at(&self, stamp: u64) -> bool {
        self.entries.iter().all(|e| e.committed.stamp == stamp)
    }

    /// Every entry, in key order: the form that is saved, independent of the particle order.
    pub fn sorted_by_key(&self) -> Vec<(ContactKey, Committed)> {
        let mut v: Vec<(ContactKey, Committed)> =
            self.entries.iter().map(|e| (e.key, e.committed)).collect();
        v.sort_by_key(|e| e.0);
        v
    }

    /// The history of a saved list: `body_of` maps a stable id to the body it names now (a
    /// particle by index, or a main-system body); an entry whose bodies are not both known,
    /// or that touches no particle, is dropped.
    pub fn from_saved(
        saved: &[(ContactKey, Committed)],
        body_of: impl Fn(u64) -> Option<BodyRef>,
        groups: usize,
    ) -> Self {
        let pending: Vec<Entry> = saved
            .iter()
            .filter_map(|&(key, committed)| {
                let v = body_of(key.vertex_body)?;
                let e = body_of(key.edge_body)?;
                let group = match (v, e) {
                    (BodyRef::Particle(a), BodyRef::Particle(b)) => a.min(b),
                    (BodyRef::Particle(a), _) | (_, BodyRef::Particle(a)) => a,
                    _ => return None,
                };
                Some(Entry {
                    group,
                    key,
                    bodies: (v, e),
                    committed,
                })
            })
            .collect();
        let mut h = Self::default();
        h.rebuild(
            groups,
            pending.len(),
            |k| Some(pending[k].group),
            |k| pending[k],
        );
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    // an entry of group g between particles v and e (ids equal to indices)
    fn entry(g: u32, k: ContactKey, c: Committed) -> Entry {
        Entry {
            group: g,
            key: k,
            bodies: (BodyRef::Particle(g), BodyRef::Particle(g + 1)),
            committed: c,
        }
    }

    fn key(v: u64, vertex: u16, e: u64) -> ContactKey {
        ContactKey {
            vertex_body: v,
            vertex,
            edge_body: e,
        }
    }

    fn committed(s: f64) -> Committed {
        Committed {
            s,
            edge: 1,
            stamp: 3,
        }
    }

    #[test]
    fn every_rebuilt_entry_is_found_in_its_group_and_nowhere_else() {
        let pending: Vec<Entry> = vec![
            entry(2, key(2, 0, 5), committed(1.0)),
            entry(0, key(7, 1, 0), committed(2.0)),
            entry(2, key(9, 3, 2), committed(3.0)),
            entry(4, key(4, 2, u64::MAX), committed(4.0)),
        ];
        let mut h = CommittedHistory::default();
        h.rebuild(5, pending.len(), |k| Some(pending[k].group), |k| pending[k]);
        assert_eq!(h.len(), 4);
        for p in &pending {
            let slot = h.find(p.group as usize, &p.key);
            assert_ne!(slot, NO_SLOT);
            assert_eq!(h.get(slot), &p.committed);
            for other in (0..5usize).filter(|&o| o != p.group as usize) {
                assert_eq!(h.find(other, &p.key), NO_SLOT);
            }
        }
        // beyond the groups (a particle added since) there is nothing
        assert_eq!(h.find(9, &key(2, 0, 5)), NO_SLOT);
    }

    #[test]
    fn overwriting_in_place_needs_every_entry_and_no_new_one() {
        let pending: Vec<Entry> = vec![
            entry(0, key(1, 0, 2), committed(1.0)),
            entry(1, key(2, 0, 3), committed(2.0)),
        ];
        let mut h = CommittedHistory::default();
        h.rebuild(2, pending.len(), |k| Some(pending[k].group), |k| pending[k]);
        let slots = [h.find(0, &key(1, 0, 2)), h.find(1, &key(2, 0, 3))];
        // a new contact (no slot) or a missing one: no overwrite
        assert!(!h.overwrite(2, |k| Some((
            if k == 0 { slots[0] } else { NO_SLOT },
            committed(9.0)
        ))));
        assert!(!h.overwrite(1, |_| Some((slots[0], committed(9.0)))));
        assert_eq!(h.get(slots[0]).s, 1.0, "nothing changed");
        // the same contacts, in another order, with new values
        assert!(h.overwrite(3, |k| match k {
            0 => Some((slots[1], committed(5.0))),
            1 => None,
            _ => Some((slots[0], committed(4.0))),
        }));
        assert_eq!(h.get(h.find(0, &key(1, 0, 2))).s, 4.0);
        assert_eq!(h.get(h.find(1, &key(2, 0, 3))).s, 5.0);
    }

    #[test]
    fn a_group_keeps_the_order_of_its_pending_entries() {
        let pending: Vec<Entry> = vec![
            entry(1, key(5, 0, 1), committed(1.0)),
            entry(0, key(0, 0, 3), committed(2.0)),
            entry(1, key(1, 0, 5), committed(3.0)),
        ];
        let mut h = CommittedHistory::default();
        h.rebuild(2, pending.len(), |k| Some(pending[k].group), |k| pending[k]);
        assert_eq!(h.find(0, &key(0, 0, 3)), 0);
        assert_eq!(h.find(1, &key(5, 0, 1)), 1);
        assert_eq!(h.find(1, &key(1, 0, 5)), 2);
    }

    #[test]
    fn a_saved_history_loads_back_into_the_groups_of_the_current_indices() {
        // ids 10, 11, 12 sit at indices 2, 0, 1; u64::MAX is a main-system body
        let index_of: HashMap<u64, u32> = [(10, 2), (11, 0), (12, 1)].into_iter().collect();
        let body_of = |id: u64| match index_of.get(&id) {
            Some(&i) => Some(BodyRef::Particle(i)),
            None if id == u64::MAX => Some(BodyRef::Body(0)),
            None => None,
        };
        let saved = vec![
            (key(10, 0, 12), committed(1.0)),
            (key(u64::MAX, 2, 10), committed(2.0)),
            (key(99, 0, u64::MAX), committed(3.0)),
        ];
        let h = CommittedHistory::from_saved(&saved, body_of, 3);
        assert_eq!(h.len(), 2, "the entry of no particle is dropped");
        assert_ne!(h.find(1, &key(10, 0, 12)), NO_SLOT);
        assert_ne!(h.find(2, &key(u64::MAX, 2, 10)), NO_SLOT);
        assert_eq!(h.sorted_by_key(), saved[..2].to_vec());
    }
}
