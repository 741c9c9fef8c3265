//! A small open-addressing hash map from `u64` keys to `u32` values,
//! emptied in O(1) by bumping an epoch. Made for maps rebuilt thousands of
//! times a second with a few dozen entries each: the new faces of a cavity,
//! the cells of a star.

use crate::delaunay::tuning::INITIAL_SLOTS;

#[derive(Clone, Debug, Default)]
pub struct EpochMap {
    /// (epoch, key, value); an entry of an older epoch is empty.
    entries: Vec<(u32, u64, u32)>,
    epoch: u32,
    len: usize,
}

impl EpochMap {
    /// Empties the map.
    pub fn clear(&mut self) {
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 || self.entries.is_empty() {
            self.entries = vec![(0, 0, 0); self.entries.len().max(INITIAL_SLOTS)];
            self.epoch = 1;
        }
        self.len = 0;
    }

    #[inline]
    fn home(&self, key: u64) -> usize {
        let h = key.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        (h >> 32) as usize & (self.entries.len() - 1)
    }

    /// The value of `key` if present; otherwise stores `value` for it and
    /// returns `None`.
    #[inline]
    pub fn get_or_insert(&mut self, key: u64, value: u32) -> Option<u32> {
        let (found, value) = self.file(key, value);
        found.then_some(value)
    }

    /// Whether `key` was present, and its value: the one it had, or
    /// `value`, now stored for it. Found or stored without a branch on
    /// which (callers that pair keys up find half of them, unpredictably);
    /// only a collision loops.
    #[inline]
    pub fn file(&mut self, key: u64, value: u32) -> (bool, u32) {
        if 2 * (self.len + 1) > self.entries.len() {
            self.grow();
        }
        let mask = self.entries.len() - 1;
        let mut k = self.home(key);
        let mut e = self.entries[k];
        while e.0 == self.epoch && e.1 != key {
            k = (k + 1) & mask;
            e = self.entries[k];
        }
        let found = e.0 == self.epoch;
        let kept = if found { e.2 } else { value };
        self.entries[k] = (self.epoch, key, kept);
        self.len += usize::from(!found);
        (found, kept)
    }

    /// The value of `key`, if any (the tests look entries up; the
    /// triangulation only inserts and takes).
    #[cfg(test)]
    pub fn get(&self, key: u64) -> Option<u32> {
        if self.entries.is_empty() {
            return None;
        }
        let mask = self.entries.len() - 1;
        let mut k = self.home(key);
        loop {
            let e = self.entries[k];
            if e.0 != self.epoch {
                return None;
            }
            if e.1 == key {
                return Some(e.2);
            }
            k = (k + 1) & mask;
        }
    }

    #[cold]
    #[inline(never)]
    fn grow(&mut self) {
        if self.entries.is_empty() {
            self.clear();
            return;
        }
        let live: Vec<(u64, u32)> = self
            .entries
            .iter()
            .filter(|e| e.0 == self.epoch)
            .map(|e| (e.1, e.2))
            .collect();
        self.entries = vec![(0, 0, 0); 2 * self.entries.len()];
        self.epoch = 1;
        self.len = 0;
        for (key, value) in live {
            self.get_or_insert(key, value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_clears_and_keeps_first_values() {
        let mut m = EpochMap::default();
        m.clear();
        for k in 0..1000u64 {
            assert_eq!(m.get_or_insert(k * 7919, k as u32), None);
        }
        for k in 0..1000u64 {
            assert_eq!(m.get_or_insert(k * 7919, 0), Some(k as u32));
            assert_eq!(m.get(k * 7919), Some(k as u32));
        }
        assert_eq!(m.get(3), None);
        // Filing pairs up: the second of a key gets the first's value.
        assert_eq!(m.file(3, 30), (false, 30));
        assert_eq!(m.file(3, 31), (true, 30));
        assert_eq!(m.get(3), Some(30));
        m.clear();
        assert_eq!(m.get(7919), None);
        assert_eq!(m.get_or_insert(7919, 5), None);
    }

    #[test]
    fn epoch_wrap_empties() {
        let mut m = EpochMap::default();
        m.clear();
        m.get_or_insert(2, 2);
        m.epoch = u32::MAX;
        m.get_or_insert(1, 1);
        m.clear();
        assert_eq!(m.epoch, 1);
        assert_eq!(m.get(1), None);
        assert_eq!(m.get(2), None);
    }
}
