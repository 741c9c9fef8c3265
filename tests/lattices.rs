//! Lattices, exact and perturbed, free and periodic: the degenerate cases
//! where Voronoi codes fail.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vorocage::delaunay::Delaunay3;
use vorocage::lattice::{square_grid, triangular_lattice, Cubic};
use vorocage::voronoi::{periodic_cells, planar_cells, Voronoi3};

const LATTICES: [Cubic; 3] = [Cubic::Simple, Cubic::BodyCentred, Cubic::FaceCentred];

/// Indices of points at least `margin` inside the block [0, extent]^3.
fn interior(points: &[[f64; 3]], extent: f64, margin: f64) -> Vec<u32> {
    (0..points.len() as u32)
        .filter(|&i| {
            points[i as usize]
                .iter()
                .all(|&x| x >= margin && x <= extent - margin)
        })
        .collect()
}

fn perturbed(points: &[[f64; 3]], size: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    points
        .iter()
        .map(|p| p.map(|x| x + size * (2.0 * rng.random::<f64>() - 1.0)))
        .collect()
}

#[test]
fn interior_lattice_cells_are_exact() {
    for lattice in LATTICES {
        let a = 1.0;
        let cells = 5;
        let points = lattice.block(cells, a);
        let dt = Delaunay3::new(points.clone()).unwrap();
        dt.validate().unwrap();
        let voronoi = Voronoi3::new(&dt);
        let inner = interior(&points, (cells - 1) as f64 * a, 1.0);
        assert!(!inner.is_empty());
        for (i, cell) in inner.iter().zip(voronoi.cells(&inner)) {
            let v = cell.volume.expect("interior cells are bounded");
            assert!(
                (v - lattice.cell_volume(a)).abs() <= 1e-12 * lattice.cell_volume(a),
                "{} cell {i}: volume {v}",
                lattice.name()
            );
            assert_eq!(
                cell.facets.len(),
                lattice.neighbour_count(),
                "{} cell {i}: {:?}",
                lattice.name(),
                cell.facets
            );
        }
    }
}

#[test]
fn lattices_perturbed_by_1e_12_keep_their_volumes() {
    for lattice in LATTICES {
        let points = perturbed(&lattice.block(5, 1.0), 1e-12, 3);
        let dt = Delaunay3::new(points.clone()).unwrap();
        dt.validate().unwrap();
        let voronoi = Voronoi3::new(&dt);
        let inner = interior(&points, 4.0, 1.0 - 1e-9);
        for cell in voronoi.cells(&inner) {
            let v = cell.volume.unwrap();
            assert!(
                (v - lattice.cell_volume(1.0)).abs() < 1e-9,
                "{}: {v}",
                lattice.name()
            );
        }
    }
}

#[test]
fn periodic_lattices_are_exact_everywhere() {
    for lattice in LATTICES {
        let cells = 4;
        let a = 0.75;
        let side = cells as f64 * a;
        let result = periodic_cells(&lattice.block(cells, a), side).unwrap();
        let mut total = 0.0;
        for (i, cell) in result.cells.iter().enumerate() {
            let v = cell.volume.unwrap();
            total += v;
            assert!(
                (v - lattice.cell_volume(a)).abs() <= 1e-12 * lattice.cell_volume(a),
                "{} cell {i}: {v}",
                lattice.name()
            );
            assert_eq!(
                cell.facets.len(),
                lattice.neighbour_count(),
                "{} cell {i}",
                lattice.name()
            );
        }
        assert!((total - side.powi(3)).abs() <= 1e-12 * side.powi(3));
    }
}

#[test]
fn periodic_perturbed_lattices() {
    for lattice in LATTICES {
        let points = perturbed(&lattice.block(3, 1.0), 1e-12, 5);
        let result = periodic_cells(&points, 3.0).unwrap();
        for cell in &result.cells {
            assert!((cell.volume.unwrap() - lattice.cell_volume(1.0)).abs() < 1e-9);
        }
    }
}

#[test]
fn planar_lattices_are_exact() {
    let n = 8;
    let square = planar_cells(&square_grid(n, 0.5)).unwrap();
    for j in 1..n - 1 {
        for i in 1..n - 1 {
            let c = &square[j * n + i];
            assert!((c.volume.unwrap() - 0.25).abs() < 1e-15, "{c:?}");
            assert_eq!(c.facets.len(), 4, "{c:?}");
        }
    }
    assert!(square[0].volume.is_none());

    let tri = planar_cells(&triangular_lattice(n, 1.0)).unwrap();
    let hexagon = 3f64.sqrt() / 2.0;
    for j in 1..n - 1 {
        for i in 1..n - 1 {
            let c = &tri[j * n + i];
            assert!((c.volume.unwrap() - hexagon).abs() < 1e-14, "{c:?}");
            assert_eq!(c.facets.len(), 6);
        }
    }
}
