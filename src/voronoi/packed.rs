//! Point indices in as few bytes each as the largest of them needs: three
//! below 2^24 points. A table's neighbour lists are most of the memory of
//! all cells held for writing, and a quarter of each u32 is zeros there.

/// A read-only list of u32s, each stored in `width` little-endian bytes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Packed {
    width: usize,
    /// The values, then `4 - width` zero bytes, so that each value is read
    /// as one unaligned u32 and masked.
    bytes: Vec<u8>,
}

impl Packed {
    pub(crate) fn new(values: &[u32]) -> Packed {
        let largest = values.iter().copied().max().unwrap_or(0);
        let width = (4 - largest.leading_zeros() as usize / 8).max(1);
        let mut bytes = Vec::with_capacity(values.len() * width + 4 - width);
        for v in values {
            bytes.extend_from_slice(&v.to_le_bytes()[..width]);
        }
        bytes.resize(bytes.len() + 4 - width, 0);
        Packed { width, bytes }
    }

    #[inline]
    pub(crate) fn get(&self, k: usize) -> u32 {
        let at = k * self.width;
        let word: [u8; 4] = self.bytes[at..at + 4].try_into().expect("four bytes");
        let mask = u32::MAX >> (8 * (4 - self.width));
        u32::from_le_bytes(word) & mask
    }

    /// Where value `k` starts, for a prefetch hint.
    pub(crate) fn at(&self, k: usize) -> Option<&u8> {
        self.bytes.get(k * self.width)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_come_back_in_the_fewest_bytes() {
        for (values, width) in [
            (vec![], 1),
            (vec![0, 7, 255], 1),
            (vec![256, 3], 2),
            (vec![(1 << 24) - 1, 0, 65_536], 3),
            (vec![1 << 24, u32::MAX, 12], 4),
        ] {
            let packed = Packed::new(&values);
            assert_eq!(packed.width, width, "{values:?}");
            let back: Vec<u32> = (0..values.len()).map(|k| packed.get(k)).collect();
            assert_eq!(back, values);
            assert_eq!(packed.bytes.len(), values.len() * width + 4 - width);
        }
    }
}
