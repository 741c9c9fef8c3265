//! Property tests: random and grid-snapped point sets, where degeneracies
//! (coplanar, cospherical, collinear subsets) are common.

use proptest::prelude::*;
use vorocage::delaunay::Delaunay3;
use vorocage::voronoi::{periodic_cells, planar_cells, Voronoi3};

/// Points in [0, 1)^3, snapped to a grid of `grid` steps when `grid > 0`, with
/// duplicates removed.
fn point_set(max: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    (
        prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 4..max),
        prop_oneof![Just(0u32), 2u32..6, Just(8u32)],
    )
        .prop_map(|(mut points, grid)| {
            if grid > 0 {
                let g = grid as f64;
                for p in &mut points {
                    *p = p.map(|x| (x * g).floor() / g);
                }
            }
            points.sort_by(|a, b| a.partial_cmp(b).unwrap());
            points.dedup();
            points
        })
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(96)
}

proptest! {
    // PROPTEST_CASES=N runs more cases (e.g. before a release).
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn triangulations_are_delaunay(points in point_set(2000)) {
        match Delaunay3::new(points.clone()) {
            Ok(dt) => prop_assert_eq!(dt.validate(), Ok(())),
            // Snapping can leave too few, or only coplanar, points.
            Err(e) => prop_assert!(points.len() < 4 || e.to_string().contains("lie ")),
        }
    }

    #[test]
    fn facets_agree_from_both_sides(points in point_set(600)) {
        if let Ok(dt) = Delaunay3::new(points.clone()) {
            let all: Vec<u32> = (0..points.len() as u32).collect();
            let cells = Voronoi3::new(&dt).cells(&all);
            for (i, cell) in cells.iter().enumerate() {
                if let Some(v) = cell.volume {
                    prop_assert!(v > 0.0);
                }
                // A facet's area is computed from rounded circumcentres: its
                // error is relative to the cell's facets, not to itself (exact
                // arithmetic decides only whether it is zero), or, in a cell
                // whose other facets are unbounded, to the squared edge (the
                // scale of `EXACT_CHECK_BELOW`). Grid points that are
                // cospherical in decimals but not in binary give facets of
                // about 1e-18 that are exactly not zero.
                let largest = cell.facets.iter().map(|f| f.area).filter(|a| a.is_finite()).fold(0.0, f64::max);
                for f in &cell.facets {
                    let d = [0, 1, 2].map(|k| points[f.neighbour as usize][k] - points[i][k]);
                    let edge2 = d.iter().map(|x| x * x).sum::<f64>();
                    let back = cells[f.neighbour as usize]
                        .facets
                        .iter()
                        .find(|g| g.neighbour == i as u32);
                    prop_assert!(back.is_some(), "{} -> {} one-sided", i, f.neighbour);
                    let b = back.unwrap().area;
                    prop_assert!(
                        b == f.area || (b - f.area).abs() <= (1e-9 * largest).max(1e-10 * edge2),
                        "{} <-> {}: {} vs {}", i, f.neighbour, f.area, b
                    );
                }
            }
        }
    }

    #[test]
    fn periodic_volumes_sum_to_the_box(points in point_set(400), side in 0.5f64..4.0) {
        let scaled: Vec<[f64; 3]> = points.iter().map(|p| p.map(|x| x * side)).collect();
        let mut unique = scaled.clone();
        unique.sort_by(|a, b| a.partial_cmp(b).unwrap());
        unique.dedup();
        prop_assume!(unique.len() == scaled.len());
        let result = periodic_cells(&scaled, side).unwrap();
        let total: f64 = result.cells.iter().map(|c| c.volume.unwrap()).sum();
        prop_assert!((total - side.powi(3)).abs() <= 1e-12 * side.powi(3),
            "sum {} vs {}", total, side.powi(3));
        // Facet areas agree from both sides: total over all facets is even.
        let facets: usize = result.cells.iter().map(|c| c.facets.len()).sum();
        prop_assert_eq!(facets % 2, 0);
    }

    #[test]
    fn planar_cells_of_a_grid_subset(points in prop::collection::vec((0u8..12, 0u8..12), 3..100)) {
        let mut p: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x as f64, y as f64]).collect();
        p.sort_by(|a, b| a.partial_cmp(b).unwrap());
        p.dedup();
        if let Ok(cells) = planar_cells(&p) {
            for c in &cells {
                if let Some(a) = c.volume { prop_assert!(a > 0.0); }
            }
        }
    }
}
