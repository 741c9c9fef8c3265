//! Positions along a 3D Hilbert curve: an order that keeps points close in
//! space close in memory (insertion orders, parts, relaxation arrays).

use crate::geom::tuning::{HILBERT_BITS, HILBERT_PARALLEL_FROM};
use crate::geom::vector::bounding_box;
use rayon::prelude::*;

/// The points sorted along a Hilbert curve over their bounding box: an order
/// that keeps neighbours close in memory.
pub fn hilbert_order(points: &[[f64; 3]]) -> Vec<u32> {
    let keys = hilbert_keys(points);
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    order.par_sort_unstable_by_key(|&i| (keys[i as usize], i));
    order
}

/// Hilbert keys of the points, quantised on their bounding box.
pub fn hilbert_keys(points: &[[f64; 3]]) -> Vec<u64> {
    let [lo, hi] = bounding_box(points);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let cells = (1u64 << HILBERT_BITS) as f64;
    let scale = if extent > 0.0 {
        (cells - 1.0) / extent
    } else {
        0.0
    };
    let key = |p: &[f64; 3]| {
        let q = [0, 1, 2].map(|k| ((p[k] - lo[k]) * scale) as u32);
        hilbert_key(q, HILBERT_BITS)
    };
    if points.len() >= HILBERT_PARALLEL_FROM {
        points.par_iter().map(key).collect()
    } else {
        points.iter().map(key).collect()
    }
}

/// Position of the grid point `x` along the 3D Hilbert curve of `bits` bits
/// per axis, by Skilling's transpose method ("Programming the Hilbert curve",
/// 2004).
fn hilbert_key(mut x: [u32; 3], bits: u32) -> u64 {
    let top = 1u32 << (bits - 1);
    // Undo the excess work of the inverse transform.
    let mut q = top;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            // Without branches (the bits are random): when bit q of x[i] is
            // set, invert the low bits of x[0]; otherwise exchange them
            // between x[0] and x[i].
            let set = 0u32.wrapping_sub(u32::from(x[i] & q != 0));
            let t = (x[0] ^ x[i]) & p & !set;
            x[0] ^= (p & set) | t;
            x[i] ^= t;
        }
        q >>= 1;
    }
    // Gray encode.
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0;
    let mut q = top;
    while q > 1 {
        t ^= (q - 1) & 0u32.wrapping_sub(u32::from(x[2] & q != 0));
        q >>= 1;
    }
    for xi in &mut x {
        *xi ^= t;
    }
    // Interleave the transposed bits, x[0]'s highest first.
    (spread(x[0]) << 2) | (spread(x[1]) << 1) | spread(x[2])
}

/// The low 21 bits of `v` moved to every third bit (bit k to bit 3k).
fn spread(v: u32) -> u64 {
    let mut x = u64::from(v) & 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Walking the keys in order visits every cell of a small grid once, each
    /// step to a face neighbour: the defining property of a Hilbert curve.
    #[test]
    fn hilbert_curve_steps_between_face_neighbours() {
        let bits = 3;
        let side = 1u32 << bits;
        let mut cells: Vec<(u64, [u32; 3])> = Vec::new();
        for x in 0..side {
            for y in 0..side {
                for z in 0..side {
                    cells.push((hilbert_key([x, y, z], bits), [x, y, z]));
                }
            }
        }
        cells.sort();
        for (k, w) in cells.iter().enumerate() {
            assert_eq!(w.0, k as u64, "keys are a permutation of 0..n");
        }
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|k| w[0].1[k].abs_diff(w[1].1[k])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0].1, w[1].1);
        }
    }
}
