//! Bond-orientational order over a sphere's Voronoi neighbours.
//!
//! 3D: Steinhardt's Q_l, from the addition theorem,
//! Q_l^2 = sum_{a,b} w_a w_b P_l(u_a . u_b) / (sum w)^2, with w = 1 (classic)
//! or w = facet area (Mickel et al. 2013). 2D: the analogue for disks,
//! psi_l = |sum_a w_a exp(i l theta_a)| / sum w.

use crate::geom::vector::{dot, norm2, Vec3};
use crate::geom::Dim;

/// Legendre polynomials P_4 and P_6.
fn legendre(l: u32, x: f64) -> f64 {
    let x2 = x * x;
    match l {
        4 => (35.0 * x2 * x2 - 30.0 * x2 + 3.0) / 8.0,
        6 => (231.0 * x2 * x2 * x2 - 315.0 * x2 * x2 + 105.0 * x2 - 5.0) / 16.0,
        _ => panic!("only l = 4 and 6 are used"),
    }
}

/// Q_l (3D) of the bonds, weighted by `weights` (all 1 for the classic form).
pub fn q_l(l: u32, bonds: &[Vec3], weights: &[f64]) -> f64 {
    let units: Vec<Vec3> = bonds
        .iter()
        .map(|b| {
            let r = norm2(b).sqrt();
            b.map(|x| x / r)
        })
        .collect();
    let total: f64 = weights.iter().sum();
    let mut sum = 0.0;
    for (a, wa) in units.iter().zip(weights) {
        for (b, wb) in units.iter().zip(weights) {
            sum += wa * wb * legendre(l, dot(a, b).clamp(-1.0, 1.0));
        }
    }
    (sum.max(0.0)).sqrt() / total
}

/// psi_l (2D) of the bonds (z ignored), weighted by `weights`.
pub fn psi_l(l: u32, bonds: &[Vec3], weights: &[f64]) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (b, w) in bonds.iter().zip(weights) {
        let t = l as f64 * b[1].atan2(b[0]);
        re += w * t.cos();
        im += w * t.sin();
    }
    re.hypot(im) / weights.iter().sum::<f64>()
}

/// (Q4, Q6) in 3D or (psi4, psi6) in 2D.
pub fn order_pair(dim: Dim, bonds: &[Vec3], weights: &[f64]) -> [f64; 2] {
    let f = if dim == Dim::Three { q_l } else { psi_l };
    [f(4, bonds, weights), f(6, bonds, weights)]
}

/// Reference (Q4, Q6) of perfect neighbourhoods, classic form.
pub const REFERENCES: [(&str, [f64; 2]); 4] = [
    ("fcc", [0.19094, 0.57452]),
    ("hcp", [0.09722, 0.48476]),
    ("icosahedral", [0.0, 0.66332]),
    ("bcc", [0.03637, 0.51069]),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::Cubic;
    use crate::voronoi::periodic_cells;

    fn close(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 5e-5 && (a[1] - b[1]).abs() < 5e-5
    }

    /// Bonds and facet areas of site 0 of a periodic lattice block, from its
    /// Voronoi cell (zero-area facets are no neighbours).
    fn lattice_bonds(lattice: Cubic) -> (Vec<Vec3>, Vec<f64>) {
        let cells = 3;
        let points = lattice.block(cells, 1.0);
        let voronoi = periodic_cells(&points, cells as f64).unwrap();
        let side = cells as f64;
        let cell = &voronoi.cells[0];
        let bonds = cell
            .facets
            .iter()
            .map(|f| {
                let q = voronoi.points[f.neighbour as usize];
                let p = voronoi.points[0];
                [0, 1, 2].map(|k| {
                    let d = q[k] - p[k];
                    d - side * (d / side).round()
                })
            })
            .collect();
        (bonds, cell.facets.iter().map(|f| f.area).collect())
    }

    #[test]
    fn lattices_give_their_reference_values() {
        let (fcc, areas) = lattice_bonds(Cubic::FaceCentred);
        assert_eq!(fcc.len(), 12, "the 6 zero-area facets are not neighbours");
        let ones = vec![1.0; 12];
        assert!(close(order_pair(Dim::Three, &fcc, &ones), REFERENCES[0].1));
        assert!(close(order_pair(Dim::Three, &fcc, &areas), REFERENCES[0].1));
        let (bcc, areas) = lattice_bonds(Cubic::BodyCentred);
        assert_eq!(bcc.len(), 14);
        assert!(close(
            order_pair(Dim::Three, &bcc, &[1.0; 14]),
            [0.03637, 0.51069]
        ));
        assert!(close(
            order_pair(Dim::Three, &bcc, &areas),
            [0.22403, 0.56694]
        ));
        let nearest: Vec<Vec3> = bcc.iter().filter(|b| norm2(b) < 0.8).copied().collect();
        assert_eq!(nearest.len(), 8);
        assert!(close(
            order_pair(Dim::Three, &nearest, &[1.0; 8]),
            [0.50918, 0.62854]
        ));
        let (sc, _) = lattice_bonds(Cubic::Simple);
        assert!(close(
            order_pair(Dim::Three, &sc, &[1.0; 6]),
            [0.76376, 0.35355]
        ));
    }

    #[test]
    fn hcp_and_icosahedral_neighbourhoods() {
        // hcp: the 6 in-plane neighbours, 3 above and 3 below, mirrored.
        let mut hcp: Vec<Vec3> = (0..6)
            .map(|k| {
                let t = k as f64 * std::f64::consts::FRAC_PI_3;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        let h = (2.0f64 / 3.0).sqrt();
        let r = 1.0 / 3.0f64.sqrt();
        for k in 0..3 {
            let t = std::f64::consts::FRAC_PI_6 + k as f64 * 2.0 * std::f64::consts::FRAC_PI_3;
            hcp.push([r * t.cos(), r * t.sin(), h]);
            hcp.push([r * t.cos(), r * t.sin(), -h]);
        }
        assert!(close(
            order_pair(Dim::Three, &hcp, &[1.0; 12]),
            REFERENCES[1].1
        ));
        let g = (1.0 + 5.0f64.sqrt()) / 2.0;
        let mut ico = Vec::new();
        for a in [1.0, -1.0] {
            for b in [g, -g] {
                ico.extend([[0.0, a, b], [a, b, 0.0], [b, 0.0, a]]);
            }
        }
        assert!(close(
            order_pair(Dim::Three, &ico, &[1.0; 12]),
            REFERENCES[2].1
        ));
    }

    #[test]
    fn planar_order() {
        let hexagon: Vec<Vec3> = (0..6)
            .map(|k| {
                let t = 0.3 + k as f64 * std::f64::consts::FRAC_PI_3;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        let [psi4, psi6] = order_pair(Dim::Two, &hexagon, &[1.0; 6]);
        assert!(psi4 < 1e-12 && (psi6 - 1.0).abs() < 1e-12);
        let square = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ];
        let [psi4, psi6] = order_pair(Dim::Two, &square, &[1.0; 4]);
        assert!((psi4 - 1.0).abs() < 1e-12 && psi6 < 1e-12);
    }
}
