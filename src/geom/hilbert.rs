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
    let grid = grid_of(points);
    // Keys of LANES points at a time: one point's key is a chain of
    // dependent bit operations, and independent lanes fill the pipeline.
    let keys = |chunk: &[[f64; 3]]| {
        let mut x = [[0u32; LANES]; 3];
        for (l, p) in chunk.iter().enumerate() {
            let g = grid(p);
            for k in 0..3 {
                x[k][l] = g[k];
            }
        }
        hilbert_keys_of(x, HILBERT_BITS)
            .into_iter()
            .take(chunk.len())
    };
    if points.len() >= HILBERT_PARALLEL_FROM {
        points.par_chunks(LANES).flat_map_iter(keys).collect()
    } else {
        points.chunks(LANES).flat_map(keys).collect()
    }
}

/// The grid point of each point: its bounding box's longest side cut into
/// 2^HILBERT_BITS cells.
fn grid_of(points: &[[f64; 3]]) -> impl Fn(&[f64; 3]) -> [u32; 3] + Sync {
    let [lo, hi] = bounding_box(points);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let cells = (1u64 << HILBERT_BITS) as f64;
    let scale = if extent > 0.0 {
        (cells - 1.0) / extent
    } else {
        0.0
    };
    move |p| [0, 1, 2].map(|k| ((p[k] - lo[k]) * scale) as u32)
}

/// Points whose keys are computed together.
const LANES: usize = 8;

/// Positions of the grid points `x[.][l]` along the 3D Hilbert curve of
/// `bits` bits per axis, by Skilling's transpose method ("Programming the
/// Hilbert curve", 2004), lane by lane.
// Lanes are indexed across rows x[0] and x[i] at once.
#[allow(clippy::needless_range_loop)]
fn hilbert_keys_of<const L: usize>(mut x: [[u32; L]; 3], bits: u32) -> [u64; L] {
    let top = 1u32 << (bits - 1);
    // Undo the excess work of the inverse transform.
    let mut q = top;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            for l in 0..L {
                // Without branches (the bits are random): when bit q of
                // x[i] is set, invert the low bits of x[0]; otherwise
                // exchange them between x[0] and x[i].
                let set = 0u32.wrapping_sub(u32::from(x[i][l] & q != 0));
                let t = (x[0][l] ^ x[i][l]) & p & !set;
                x[0][l] ^= (p & set) | t;
                x[i][l] ^= t;
            }
        }
        q >>= 1;
    }
    // Gray encode.
    let mut t = [0u32; L];
    for l in 0..L {
        x[1][l] ^= x[0][l];
        x[2][l] ^= x[1][l];
        let mut q = top;
        while q > 1 {
            t[l] ^= (q - 1) & 0u32.wrapping_sub(u32::from(x[2][l] & q != 0));
            q >>= 1;
        }
    }
    // Interleave the transposed bits, x[0]'s highest first.
    std::array::from_fn(|l| {
        let [a, b, c] = [0, 1, 2].map(|k| spread(x[k][l] ^ t[l]));
        (a << 2) | (b << 1) | c
    })
}

/// The Hilbert key of one grid point.
#[cfg(test)]
fn hilbert_key(x: [u32; 3], bits: u32) -> u64 {
    hilbert_keys_of(x.map(|v| [v]), bits)[0]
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

    /// Lanes are independent: eight points at once (and the short last
    /// chunk of a set) get the keys they get one by one.
    #[test]
    fn lanes_give_the_single_keys() {
        let points: Vec<[f64; 3]> = (0..13)
            .map(|i| {
                let t = i as f64;
                [t.sin(), (2.0 * t).cos(), (0.37 * t).fract()]
            })
            .collect();
        let grid = grid_of(&points);
        let single: Vec<u64> = points
            .iter()
            .map(|p| hilbert_key(grid(p), HILBERT_BITS))
            .collect();
        assert_eq!(hilbert_keys(&points), single);
    }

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
