//! The spheres near a point while a cluster grows: a grid of cubic cells,
//! so that finding a sphere's neighbours costs the same in a cluster of a
//! hundred spheres as in one of a million, where a scan of all spheres made
//! growth quadratic in the cluster's size.

use crate::geom::vector::{norm2, sub, Vec3};
use std::collections::HashMap;

/// Side of a cell: more than the largest reach asked of [`NearGrid::near`]
/// (centres within 2 diameters, and a rounding allowance), so every point
/// within reach lies in the 27 cells around the query.
const CELL: f64 = 2.5;

/// Indices of points, by the cell each lies in.
#[derive(Default)]
pub struct NearGrid {
    cells: HashMap<[i64; 3], Vec<u32>>,
}

fn cell_of(p: &Vec3) -> [i64; 3] {
    p.map(|x| (x / CELL).floor() as i64)
}

impl NearGrid {
    /// The grid of `points`, point i under index i.
    pub fn of(points: &[Vec3]) -> NearGrid {
        let mut grid = NearGrid::default();
        for (i, p) in points.iter().enumerate() {
            grid.insert(i as u32, p);
        }
        grid
    }

    pub fn insert(&mut self, index: u32, p: &Vec3) {
        self.cells.entry(cell_of(p)).or_default().push(index);
    }

    /// The indices of the points of `points` closer than `sqrt(reach2)` to
    /// `centre` (at most [`CELL`]), in increasing order, as a scan of all
    /// points finds them.
    pub fn near(&self, points: &[Vec3], centre: &Vec3, reach2: f64) -> Vec<u32> {
        debug_assert!(reach2 < CELL * CELL);
        let c = cell_of(centre);
        let mut found = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [c[0] + dx, c[1] + dy, c[2] + dz];
                    let Some(indices) = self.cells.get(&key) else {
                        continue;
                    };
                    found.extend(
                        indices
                            .iter()
                            .filter(|&&j| norm2(&sub(&points[j as usize], centre)) < reach2),
                    );
                }
            }
        }
        found.sort_unstable();
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn finds_what_a_scan_finds_in_the_same_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let points: Vec<Vec3> = (0..3000)
            .map(|_| [0, 1, 2].map(|_| 30.0 * rng.random::<f64>() - 15.0))
            .collect();
        let grid = NearGrid::of(&points);
        // Queries on the points, on cell corners and far outside.
        let queries =
            points
                .iter()
                .take(300)
                .copied()
                .chain([[0.0; 3], [2.5, -5.0, 7.5], [100.0, 0.0, 0.0]]);
        for q in queries {
            for reach2 in [1.0, 4.0 + 1e-9] {
                let scan: Vec<u32> = (0..points.len() as u32)
                    .filter(|&j| norm2(&sub(&points[j as usize], &q)) < reach2)
                    .collect();
                assert_eq!(grid.near(&points, &q, reach2), scan);
            }
        }
    }
}
