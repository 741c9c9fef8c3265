//! Insertion order: a biased randomized insertion order (BRIO) whose rounds
//! are each sorted along a Hilbert curve, so that consecutive points are close
//! (short walks, warm caches) while the rounds keep the randomness that bounds
//! the expected work.

use crate::delaunay::tuning::{ORDER_PARALLEL_FROM, ROUND_RATIO, SMALLEST_ROUND};
use crate::geom::hilbert::hilbert_keys;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// The insertion order of `points`: a permutation of 0..n, fixed by `seed`.
pub fn brio_hilbert(points: &[[f64; 3]], seed: u64) -> Vec<u32> {
    let keys = hilbert_keys(points);
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    sort_rounds(&mut order, &keys);
    order
}

fn sort_rounds(order: &mut [u32], keys: &[u64]) {
    let n = order.len();
    let split = if n > SMALLEST_ROUND {
        n / ROUND_RATIO
    } else {
        0
    };
    if split > 0 {
        sort_rounds(&mut order[..split], keys);
    }
    // Ties broken by index: the order is the same whichever sort runs.
    let round = &mut order[split..];
    if round.len() >= ORDER_PARALLEL_FROM {
        round.par_sort_unstable_by_key(|&i| (keys[i as usize], i));
    } else {
        round.sort_unstable_by_key(|&i| (keys[i as usize], i));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_a_seeded_permutation() {
        let points: Vec<[f64; 3]> = (0..1000)
            .map(|i| {
                let t = i as f64;
                [(t * 0.37).sin(), (t * 0.91).cos(), (t * 0.13).sin()]
            })
            .collect();
        let a = brio_hilbert(&points, 7);
        let mut sorted = a.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..1000).collect::<Vec<u32>>());
        assert_eq!(a, brio_hilbert(&points, 7));
        assert_ne!(a, brio_hilbert(&points, 8));
    }
}
