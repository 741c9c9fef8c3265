//! The contact network at a tolerance, and shells as distances in it.
//!
//! Spheres have diameter 1; the gap of a pair is r - 1, so an overlap is a
//! negative gap and always a contact (soft-sphere and DEM data carry
//! small overlaps; relaxed MCM clusters, overlaps below 1e-10). Spheres of
//! unequal sizes s_i (diameters relative to the unit of length): the gap
//! is r / s_ij - 1 with s_ij = (s_i + s_j) / 2 the contact distance, so a
//! tolerance means the same fraction of every pair's contact distance.

use crate::geom::neighbours::{within_in, Boundary};
use crate::geom::vector::{norm2, Vec3};

/// For every sphere, the others with a gap of at most `widest`, and the
/// gap (minimum image in a periodic box); `sizes` empty for spheres of
/// diameter 1.
pub fn gaps(p: &[Vec3], sizes: &[f64], boundary: &Boundary, widest: f64) -> Vec<Vec<(u32, f64)>> {
    let largest = sizes.iter().copied().fold(1.0f64, f64::max);
    // The grid's reach a little beyond, so that rounding loses no pair.
    within_in(p, boundary, largest * (1.0 + widest) + 1e-9)
        .iter()
        .enumerate()
        .map(|(i, js)| {
            js.iter()
                .map(|&j| {
                    let r = norm2(&boundary.min_image(&p[i], &p[j])).sqrt();
                    let gap = if sizes.is_empty() {
                        r - 1.0
                    } else {
                        r / (0.5 * (sizes[i] + sizes[j])) - 1.0
                    };
                    (j as u32, gap)
                })
                .filter(|&(_, g)| g <= widest)
                .collect()
        })
        .collect()
}

/// The contacts at tolerance `tol`: the pairs with a gap of at most `tol`.
pub fn network(gaps: &[Vec<(u32, f64)>], tol: f64) -> Vec<Vec<u32>> {
    gaps.iter()
        .map(|row| {
            row.iter()
                .filter(|&&(_, g)| g <= tol)
                .map(|&(j, _)| j)
                .collect()
        })
        .collect()
}

/// Shells as contact-graph distances from sphere 0 (`u32::MAX` when not
/// connected).
pub fn shells(network: &[Vec<u32>]) -> Vec<u32> {
    let mut shell = vec![u32::MAX; network.len()];
    if network.is_empty() {
        return shell;
    }
    shell[0] = 0;
    let mut queue = std::collections::VecDeque::from([0usize]);
    while let Some(i) = queue.pop_front() {
        for &j in &network[i] {
            let j = j as usize;
            if shell[j] == u32::MAX {
                shell[j] = shell[i] + 1;
                queue.push_back(j);
            }
        }
    }
    shell
}

/// Shells of a cluster, contacts being gaps of at most `gap`.
pub fn contact_shells(centres: &[Vec3], gap: f64) -> Vec<u32> {
    shells(&network(&gaps(centres, &[], &Boundary::Open, gap), gap))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlaps_are_contacts_and_shells_follow_the_graph() {
        // 0 - 1 overlapping by 0.2, 1 - 2 touching, 3 apart by 0.05.
        let p = [[0.0; 3], [0.8, 0.0, 0.0], [1.8, 0.0, 0.0], [1.8, 1.05, 0.0]];
        let g = gaps(&p, &[], &Boundary::Open, 0.1);
        assert_eq!(g[0].len(), 1);
        assert!((g[0][0].1 + 0.2).abs() < 1e-12);
        assert_eq!(shells(&network(&g, 1e-9)), vec![0, 1, 2, u32::MAX]);
        assert_eq!(shells(&network(&g, 0.06)), vec![0, 1, 2, 3]);
    }

    #[test]
    fn unequal_spheres_gap_by_their_mean_diameter() {
        // Diameters 2 and 1 at 1.5: touching; a third of diameter 1 at 2.1
        // from the first: a gap of 0.1 of the contact distance 1.5.
        let p = [[0.0; 3], [1.5, 0.0, 0.0], [-1.65, 0.0, 0.0]];
        let g = gaps(&p, &[2.0, 1.0, 1.0], &Boundary::Open, 0.2);
        assert_eq!(g[0].len(), 2);
        assert!(
            g[0][0].1.abs() < 1e-12 && (g[0][1].1 - 0.1).abs() < 1e-12,
            "{g:?}"
        );
        // Equal sizes of 1 are the unit diameter: the same gaps.
        let q = [[0.0; 3], [1.05, 0.0, 0.0]];
        let open = Boundary::Open;
        assert_eq!(gaps(&q, &[1.0, 1.0], &open, 0.1), gaps(&q, &[], &open, 0.1));
    }
}
