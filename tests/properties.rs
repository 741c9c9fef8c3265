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
        facets_agree(&points)?;
    }

    #[test]
    fn periodic_volumes_sum_to_the_box(points in point_set(400), side in 0.5f64..4.0) {
        let scaled: Vec<[f64; 3]> = points.iter().map(|p| p.map(|x| x * side)).collect();
        let mut unique = scaled.clone();
        unique.sort_by(|a, b| a.partial_cmp(b).unwrap());
        unique.dedup();
        prop_assume!(unique.len() == scaled.len());
        periodic_volumes_fill(&scaled, side)?;
    }

    #[test]
    fn planar_cells_of_a_grid_subset(points in prop::collection::vec((0u8..12, 0u8..12), 3..100)) {
        let mut p: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x as f64, y as f64]).collect();
        p.sort_by(|a, b| a.partial_cmp(b).unwrap());
        p.dedup();
        // Unless all points lie on one line, the cells exist.
        let collinear = p.len() < 3 || p.iter().all(|q| {
            (p[1][0] - p[0][0]) * (q[1] - p[0][1]) == (p[1][1] - p[0][1]) * (q[0] - p[0][0])
        });
        match planar_cells(&p) {
            Ok(cells) => {
                prop_assert!(!collinear);
                for c in &cells {
                    if let Some(a) = c.volume { prop_assert!(a > 0.0); }
                }
            }
            Err(e) => prop_assert!(collinear, "{:?}: {}", p, e),
        }
    }
}

/// Every facet is seen from both of its cells, with the same area within
/// the rounding of its circumcentres.
fn facets_agree(points: &[[f64; 3]]) -> Result<(), TestCaseError> {
    if let Ok(dt) = Delaunay3::new(points.to_vec()) {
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
            let largest = cell
                .facets
                .iter()
                .map(|f| f.area)
                .filter(|a| a.is_finite())
                .fold(0.0, f64::max);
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
                    "{} <-> {}: {} vs {}",
                    i,
                    f.neighbour,
                    f.area,
                    b
                );
            }
        }
    }
    Ok(())
}

/// The periodic cells of `points` fill the box of side `side`, and every
/// facet has its twin.
fn periodic_volumes_fill(points: &[[f64; 3]], side: f64) -> Result<(), TestCaseError> {
    let result = periodic_cells(points, side).unwrap();
    let total: f64 = result.cells.iter().map(|c| c.volume.unwrap()).sum();
    prop_assert!(
        (total - side.powi(3)).abs() <= 1e-12 * side.powi(3),
        "sum {} vs {}",
        total,
        side.powi(3)
    );
    let facets: usize = result.cells.iter().map(|c| c.facets.len()).sum();
    prop_assert_eq!(facets % 2, 0);
    Ok(())
}

// The shrunk failures proptest once found, kept as named tests with their
// inputs (they are also in properties.proptest-regressions, by hash). Only
// the inputs were recorded with the first two; the grid cases are the
// facet-area failure described at the third.

/// 29 random points in a box of side 0.55, whose ghosts are rounded
/// translates: a rounding-level facet (5.1e-15, true area zero) sat just
/// above a threshold taken relative to each cell's largest facet, so one
/// side kept it and the other did not. The threshold is now relative to the
/// pair's squared distance, the same from both sides.
#[test]
fn a_rounding_facet_is_dropped_by_both_its_cells() {
    let side = 0.5511579337150642;
    let p: Vec<[f64; 3]> = [
        [
            0.0031222149116333087,
            0.21828538715924709,
            0.894617370130861,
        ],
        [0.05175639394673324, 0.11276055929978991, 0.9195367282986677],
        [0.06246185702399565, 0.4600945321858164, 0.9516561577267936],
        [0.06344922464523148, 0.1989086901833889, 0.9738728660368104],
        [0.08092572221735185, 0.45242298027270866, 0.639574232881156],
        [0.11198871267977668, 0.22358872377035463, 0.9002328453305889],
        [0.11537759576260066, 0.03839903054149852, 0.7605363907890574],
        [
            0.14091300231211457,
            0.9703763379819218,
            0.041211426521199676,
        ],
        [0.14706691869116756, 0.07388784475915461, 0.8557906221152641],
        [
            0.15034352065286047,
            0.6183337597834123,
            0.048973124322202216,
        ],
        [0.15977025139023873, 0.24602461873258782, 0.7797221774000349],
        [0.27691612235163976, 0.9063269105870395, 0.8523346652485894],
        [0.2851730804497214, 0.3763494126418098, 0.3416721852745308],
        [0.294863069151622, 0.8830959023686655, 0.027761298915549307],
        [0.29796875455895744, 0.952799730259677, 0.349726575301183],
        [0.3028411865218251, 0.7280370759887295, 0.45673140390792405],
        [
            0.32528830108832424,
            0.26341878775692984,
            0.11218845160549165,
        ],
        [0.5171155057805792, 0.4466802395570316, 0.29542455556614783],
        [0.5666276118895632, 0.6932243444688937, 0.33459462055080424],
        [0.6546495991181867, 0.9421827193439187, 0.6210588612522294],
        [0.7595485882826476, 0.7371920341779702, 0.1940923382672489],
        [0.8260092318878336, 0.728296264725136, 0.1330157626991894],
        [0.8405685834807957, 0.3594728770446791, 0.9489738926695509],
        [0.9285063010260144, 0.26822850218973343, 0.9910418962592259],
        [0.9314997536520566, 0.14521420826403855, 0.7778683912902493],
        [0.9360445202928043, 0.2524535136305623, 0.8954034731624687],
        [0.9648748989165439, 0.697732476343635, 0.18603102521076825],
        [0.9681354815716814, 0.7565055932000079, 0.10668110088728493],
        [0.9998382921896031, 0.25974136178323376, 0.908995510216822],
    ]
    .iter()
    .map(|q| q.map(|x| x * side))
    .collect();
    periodic_volumes_fill(&p, side).unwrap();
}

/// Five random points in a box of side 0.5 (rounded ghost translates): a
/// real facet of 2.5e-12 (6e-11 of the squared distance of its points) that
/// a threshold of 1e-10 |d|^2 dropped from both cells, leaving the volumes
/// 1.2e-12 short of the box.
#[test]
fn a_tiny_real_facet_with_rounded_ghosts_is_kept() {
    let side = 0.5;
    let p: Vec<[f64; 3]> = [
        [0.5143407568219949, 0.7082289700461076, 0.6225972696722384],
        [0.7464406408287417, 0.7717386031906699, 0.3750163544042043],
        [0.7747630498216832, 0.6025083981446898, 0.6771619254040596],
        [0.7843808480341757, 0.5603160536043048, 0.558701537412034],
        [0.8195101029495999, 0.7209101514080465, 0.7052926620809096],
    ]
    .iter()
    .map(|q| q.map(|x| x * side))
    .collect();
    periodic_volumes_fill(&p, side).unwrap();
}

/// Four points in a box of side 3.9, far larger than their spacing, so
/// that the cells reach across many images.
#[test]
fn four_sparse_points_in_a_large_periodic_box() {
    let side = 3.899653203169012;
    let p: Vec<[f64; 3]> = [
        [0.0, 0.5, 0.0],
        [0.625, 0.375, 0.875],
        [0.75, 0.375, 0.125],
        [0.875, 0.5, 0.75],
    ]
    .iter()
    .map(|q| q.map(|x| x * side))
    .collect();
    periodic_volumes_fill(&p, side).unwrap();
}

/// Four points in a box of side 1.2.
#[test]
fn four_points_in_a_small_periodic_box() {
    let side = 1.1965767093780189;
    let p: Vec<[f64; 3]> = [
        [0.625, 0.0, 0.75],
        [0.625, 0.875, 0.625],
        [0.75, 0.875, 0.5],
        [0.875, 0.125, 0.625],
    ]
    .iter()
    .map(|q| q.map(|x| x * side))
    .collect();
    periodic_volumes_fill(&p, side).unwrap();
}

/// Points on a grid of fifths: cospherical in decimals but not in binary,
/// so some facets are about 1e-18, exactly not zero, and their rounding
/// noise differed between the two sides (the area tolerance then had no
/// scale in such a cell).
#[test]
fn grid_of_fifths_ten_points() {
    grid_case(&[
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.4],
        [0.0, 0.4, 0.0],
        [0.2, 0.2, 0.8],
        [0.2, 0.8, 0.8],
        [0.4, 0.2, 0.4],
        [0.4, 0.4, 0.6],
        [0.4, 0.6, 0.6],
        [0.6, 0.0, 0.8],
        [0.8, 0.0, 0.0],
    ]);
}

/// The same on 22 points of the grid of fifths.
#[test]
fn grid_of_fifths_twenty_two_points() {
    grid_case(&[
        [0.0, 0.0, 0.4],
        [0.0, 0.0, 0.6],
        [0.0, 0.0, 0.8],
        [0.0, 0.2, 0.0],
        [0.0, 0.6, 0.0],
        [0.0, 0.6, 0.2],
        [0.0, 0.8, 0.0],
        [0.0, 0.8, 0.6],
        [0.2, 0.0, 0.8],
        [0.2, 0.2, 0.2],
        [0.2, 0.6, 0.8],
        [0.2, 0.8, 0.0],
        [0.2, 0.8, 0.8],
        [0.4, 0.4, 0.0],
        [0.4, 0.6, 0.8],
        [0.6, 0.0, 0.0],
        [0.6, 0.6, 0.6],
        [0.6, 0.8, 0.0],
        [0.6, 0.8, 0.4],
        [0.8, 0.0, 0.0],
        [0.8, 0.0, 0.4],
        [0.8, 0.2, 0.2],
    ]);
}

/// A grid case: a valid Delaunay triangulation whose facets agree.
fn grid_case(points: &[[f64; 3]]) {
    assert_eq!(Delaunay3::new(points.to_vec()).unwrap().validate(), Ok(()));
    facets_agree(points).unwrap();
}
