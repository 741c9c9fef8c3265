//! `vorocage verify`: built-in self-checks, each with the figure it measured.

use crate::check::crosscheck::Method;
use crate::check::matrix::{reference_of, Row};
use crate::delaunay::Delaunay3;
use crate::lattice::{square_grid, triangular_lattice, Cubic};
use crate::voronoi::{periodic_cells, periodic_laguerre_cells, planar_cells, Cell, Voronoi3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One check's outcome.
#[derive(Clone, Debug)]
pub struct Check {
    pub name: String,
    pub passed: bool,
    /// What was measured, in words and numbers.
    pub figure: String,
}

impl Check {
    fn new(name: impl Into<String>, passed: bool, figure: impl Into<String>) -> Check {
        Check {
            name: name.into(),
            passed,
            figure: figure.into(),
        }
    }
}

/// All built-in checks.
pub fn run_builtin() -> Vec<Check> {
    let mut checks = vec![
        delaunay_check("Delaunay: 20000 uniform random points", uniform(20_000, 1)),
        delaunay_check(
            "Delaunay: 3000 points snapped to a 6^3 grid",
            snapped(3000, 6, 2),
        ),
        delaunay_check(
            "Delaunay: integer points on a sphere of radius 15",
            on_sphere(15),
        ),
    ];
    for lattice in [Cubic::Simple, Cubic::BodyCentred, Cubic::FaceCentred] {
        checks.push(free_lattice_check(lattice));
        checks.push(periodic_lattice_check(lattice));
    }
    checks.push(periodic_sum_check(20_000, 3));
    checks.push(regular_check());
    checks.push(rock_salt_check());
    checks.push(laguerre_sum_check(20_000, 4));
    checks.push(planar_check());
    checks.push(errors_check());
    checks
}

/// Checks from a cross-check run: vorocage's verdict on each case.
pub fn cross_checks(rows: &[Row]) -> Vec<Check> {
    rows.iter()
        .map(|row| {
            let name = format!("cross-check: {}", row.case.name);
            let ours = row.verdicts.iter().find(|(m, _)| *m == Method::Vorocage);
            match (row.reference, ours) {
                (Some(reference), Some((_, verdict))) => {
                    // voro++'s own agreement, for the record: its tolerances
                    // are known to fail on degenerate families.
                    let voro = row
                        .verdicts
                        .iter()
                        .find(|(m, _)| {
                            *m == Method::VoroPlusPlus && reference != Method::VoroPlusPlus
                        })
                        .map_or(String::new(), |(_, v)| format!("; voro++: {}", v.text()));
                    Check::new(
                        name,
                        verdict.is_ok(),
                        format!("vs {}: {}{voro}", reference.name(), verdict.text()),
                    )
                }
                (None, _) => {
                    let method = reference_of(&row.case);
                    let why = row
                        .verdicts
                        .iter()
                        .find(|(m, _)| *m == method)
                        .map_or("not run".to_string(), |(_, v)| v.text());
                    Check::new(
                        name,
                        false,
                        format!("no reference: {} {why}", method.name()),
                    )
                }
                (_, None) => Check::new(name, false, "vorocage not run"),
            }
        })
        .collect()
}

fn uniform(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| [rng.random(), rng.random(), rng.random()])
        .collect()
}

fn snapped(n: usize, grid: u32, seed: u64) -> Vec<[f64; 3]> {
    let g = grid as f64;
    let mut p: Vec<[f64; 3]> = uniform(n, seed)
        .into_iter()
        .map(|q| q.map(|x| (x * g).floor() / g))
        .collect();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap());
    p.dedup();
    p
}

fn on_sphere(r: i64) -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    for x in -r..=r {
        for y in -r..=r {
            for z in -r..=r {
                if x * x + y * y + z * z == r * r {
                    p.push([x as f64, y as f64, z as f64]);
                }
            }
        }
    }
    p
}

fn delaunay_check(name: &str, points: Vec<[f64; 3]>) -> Check {
    let n = points.len();
    validated(name, Delaunay3::new(points), &|dt| {
        format!("{n} points, {} cells, valid", dt.mesh().live_count())
    })
}

/// The check that a triangulation was built and validates exactly; its
/// figure from `describe` when it does.
fn validated(
    name: &str,
    built: Result<Delaunay3, crate::delaunay::DelaunayError>,
    describe: &dyn Fn(&Delaunay3) -> String,
) -> Check {
    match built.map(|dt| dt.validate().map(|()| describe(&dt))) {
        Ok(Ok(figure)) => Check::new(name, true, figure),
        Ok(Err(e)) => Check::new(name, false, e.to_string()),
        Err(e) => Check::new(name, false, e.to_string()),
    }
}

/// Worst relative volume error and neighbour-count mismatches over cells.
fn lattice_figures(cells: &[crate::voronoi::Cell], lattice: Cubic, a: f64) -> (f64, usize) {
    let exact = lattice.cell_volume(a);
    let mut worst: f64 = 0.0;
    let mut wrong = 0;
    for c in cells {
        worst = worst.max(
            c.volume
                .map_or(f64::INFINITY, |v| (v - exact).abs() / exact),
        );
        wrong += usize::from(c.facets.len() != lattice.neighbour_count());
    }
    (worst, wrong)
}

fn free_lattice_check(lattice: Cubic) -> Check {
    let name = format!("{} block, interior cells", lattice.name());
    let cells = 6;
    let points = lattice.block(cells, 1.0);
    let extent = (cells - 1) as f64;
    let inner: Vec<u32> = (0..points.len() as u32)
        .filter(|&i| {
            points[i as usize]
                .iter()
                .all(|&x| (1.0..=extent - 1.0).contains(&x))
        })
        .collect();
    let dt = match Delaunay3::new(points) {
        Ok(dt) => dt,
        Err(e) => return Check::new(name, false, e.to_string()),
    };
    let result = Voronoi3::new(&dt).cells(&inner);
    let (worst, wrong) = lattice_figures(&result, lattice, 1.0);
    Check::new(
        name,
        worst <= 1e-12 && wrong == 0 && dt.validate().is_ok(),
        format!(
            "{} cells: worst relative volume error {worst:.1e}, {wrong} with other than {} neighbours",
            inner.len(),
            lattice.neighbour_count()
        ),
    )
}

fn periodic_lattice_check(lattice: Cubic) -> Check {
    let name = format!("{} periodic, all cells", lattice.name());
    let (cells, a) = (4, 0.75);
    match periodic_cells(&lattice.block(cells, a), cells as f64 * a) {
        Ok(result) => {
            let (worst, wrong) = lattice_figures(&result.cells, lattice, a);
            Check::new(
                name,
                worst <= 1e-12 && wrong == 0,
                format!(
                    "{} cells: worst relative volume error {worst:.1e}, {wrong} with other than {} neighbours",
                    result.cells.len(),
                    lattice.neighbour_count()
                ),
            )
        }
        Err(e) => Check::new(name, false, e.to_string()),
    }
}

/// `n` uniform random points in the cube [0, side)^3.
fn in_cube(n: usize, seed: u64, side: f64) -> Vec<[f64; 3]> {
    uniform(n, seed)
        .into_iter()
        .map(|p| p.map(|x| x * side))
        .collect()
}

/// The relative error of the cells' volumes summed against `volume` (NaN
/// when a cell is unbounded).
fn sum_error(cells: &[Cell], volume: f64) -> f64 {
    let total: f64 = cells.iter().map(|c| c.volume.unwrap_or(f64::NAN)).sum();
    (total - volume).abs() / volume
}

fn periodic_sum_check(n: usize, seed: u64) -> Check {
    let name = format!("periodic: {n} random points, volumes sum to the box");
    let side = 2.0;
    let points = in_cube(n, seed, side);
    match periodic_cells(&points, side) {
        Ok(result) => {
            let error = sum_error(&result.cells, side.powi(3));
            Check::new(
                name,
                error <= 1e-12,
                format!(
                    "relative error of the sum {error:.1e}, {} ghosts",
                    result.ghosts
                ),
            )
        }
        Err(e) => Check::new(name, false, e.to_string()),
    }
}

/// Radii r = 0.05 e^N(0, 0.2) at density 4000 in the unit cube: the
/// regular triangulation, validated exactly, hidden spheres included.
fn regular_check() -> Check {
    let name = "regular triangulation: 4000 spheres, lognormal radii";
    let points = uniform(4000, 5);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let weights: Vec<f64> = points
        .iter()
        .map(|_| (0.05 * (0.2 * crate::packing::standard_normal(&mut rng)).exp()).powi(2))
        .collect();
    validated(name, Delaunay3::regular(points, weights), &|dt| {
        let hidden = (0..4000).filter(|&v| dt.is_hidden(v)).count();
        format!("{hidden} hidden, {} cells, valid", dt.mesh().live_count())
    })
}

/// A periodic rock-salt crystal of radii 0.4 and 0.6 at unit spacing: the
/// radical planes of unlike neighbours lie 0.4 from the small spheres, so
/// each small sphere's cell is a cube of side 0.8 (6 neighbours), each large
/// one's the rest of its unit cell, 2 - 0.512 (6 + 12 neighbours).
fn rock_salt_check() -> Check {
    let name = "Laguerre: periodic rock salt of radii 0.4 and 0.6";
    let n = 6;
    let points: Vec<[f64; 3]> = (0..n * n * n)
        .map(|k| [k % n, (k / n) % n, k / (n * n)].map(|x| x as f64))
        .collect();
    let small = |p: &[f64; 3]| ((p[0] + p[1] + p[2]) as usize).is_multiple_of(2);
    let radii: Vec<f64> = points
        .iter()
        .map(|p| if small(p) { 0.4 } else { 0.6 })
        .collect();
    match periodic_laguerre_cells(&points, &radii, [n as f64; 3]) {
        Ok(result) => {
            let mut worst: f64 = 0.0;
            let mut wrong = 0;
            for (p, c) in points.iter().zip(&result.cells) {
                let (volume, count) = if small(p) { (0.512, 6) } else { (1.488, 18) };
                worst = worst.max((c.volume.unwrap_or(f64::NAN) - volume).abs() / volume);
                wrong += (c.facets.len() != count) as usize;
            }
            Check::new(
                name,
                worst <= 1e-12 && wrong == 0,
                format!("worst relative volume error {worst:.1e}, {wrong} wrong neighbour counts"),
            )
        }
        Err(e) => Check::new(name, false, e.to_string()),
    }
}

/// Random spheres (radii up to 0.6 spacings) in a periodic box: the
/// Laguerre cells sum to the box, and equal radii give the Voronoi cells
/// to the bit.
fn laguerre_sum_check(n: usize, seed: u64) -> Check {
    let name = format!("Laguerre: {n} random periodic spheres, volumes sum to the box");
    let side = 2.0;
    let points = in_cube(n, seed, side);
    let spacing = side / (n as f64).cbrt();
    let radii: Vec<f64> = uniform(n, seed + 1)
        .iter()
        .map(|q| 0.6 * spacing * q[0])
        .collect();
    let (laguerre, equal, voronoi) = match (
        periodic_laguerre_cells(&points, &radii, [side; 3]),
        periodic_laguerre_cells(&points, &vec![spacing; n], [side; 3]),
        periodic_cells(&points, side),
    ) {
        (Ok(l), Ok(e), Ok(v)) => (l, e, v),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
            return Check::new(name, false, e.to_string())
        }
    };
    let error = sum_error(&laguerre.cells, side.powi(3));
    let hidden = laguerre.hidden.iter().filter(|&&h| h).count();
    let same = equal.cells == voronoi.cells;
    Check::new(
        name,
        error <= 1e-12 && same,
        format!(
            "relative error of the sum {error:.1e}, {hidden} hidden; equal radii {} the Voronoi cells",
            if same { "give" } else { "do not give" }
        ),
    )
}

fn planar_check() -> Check {
    let name = "2D: square grid and triangular lattice, interior cells";
    let n = 10;
    let mut worst: f64 = 0.0;
    let mut wrong = 0;
    for (points, area, neighbours) in [
        (square_grid(n, 1.0), 1.0, 4),
        (triangular_lattice(n, 1.0), 3f64.sqrt() / 2.0, 6),
    ] {
        let cells = match planar_cells(&points) {
            Ok(c) => c,
            Err(e) => return Check::new(name, false, e.to_string()),
        };
        for j in 1..n - 1 {
            for i in 1..n - 1 {
                let c = &cells[j * n + i];
                worst = worst.max(c.volume.map_or(f64::INFINITY, |v| (v - area).abs() / area));
                wrong += usize::from(c.facets.len() != neighbours);
            }
        }
    }
    Check::new(
        name,
        worst <= 1e-12 && wrong == 0,
        format!("worst relative area error {worst:.1e}, {wrong} wrong neighbour counts"),
    )
}

fn errors_check() -> Check {
    let name = "bad input is refused: duplicates, NaN, coplanar";
    let mut p = uniform(10, 4);
    p[6] = p[2];
    let duplicate = Delaunay3::new(p).map(|_| ()).unwrap_err().to_string();
    let mut p = uniform(10, 4);
    p[3][2] = f64::NAN;
    let nan = Delaunay3::new(p).map(|_| ()).unwrap_err().to_string();
    let flat: Vec<[f64; 3]> = uniform(10, 4)
        .into_iter()
        .map(|q| [q[0], q[1], 0.0])
        .collect();
    let coplanar = Delaunay3::new(flat).map(|_| ()).unwrap_err().to_string();
    let passed = duplicate.contains("points 2 and 6")
        && nan.contains("point 3")
        && coplanar.contains("one plane");
    Check::new(name, passed, format!("{duplicate}; {nan}; {coplanar}"))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_builtin_check_passes() {
        for c in super::run_builtin() {
            assert!(c.passed, "{}: {}", c.name, c.figure);
        }
    }
}
