//! How often each exact predicate's fallback decides, on the stability
//! matrix's inputs and on 1e6 uniform random points and log-normal spheres,
//! free and periodic: a Markdown table of the counts of
//! [`vorocage::geom::decided`]. Needs the counters compiled in:
//!
//!     cargo bench --features predicate-counts --bench decided
//!
//! (`DECIDED_LARGEST=N` caps the random sets, default 1e6.) The cells are
//! computed as `vorocage voronoi` computes them (in parts, all threads); the
//! counts do not depend on the number of threads.

use vorocage::check::families::{generate, radii_of, Radii, Spec};
use vorocage::check::matrix::{cases, Case};
use vorocage::geom::decided::{counts, Stage};
use vorocage::geom::predicates::Arithmetic;
use vorocage::voronoi::{cells_by_parts, laguerre_table, periodic_table, Keep};

fn cells_of(case: &Case) {
    let points = generate(&case.spec);
    let sides = case.periodic.map(|l| [l; 3]);
    let computed = match (case.radii, sides) {
        (Some(radii), _) => {
            let radii = radii_of(radii, &points, case.spec.seed);
            laguerre_table(&points, &radii, sides, Keep::Areas).map(|_| ())
        }
        (None, Some(l)) => periodic_table(points, l, Arithmetic::Exact, Keep::Areas).map(|_| ()),
        (None, None) => {
            cells_by_parts(points, Arithmetic::Exact, Keep::Areas, &mut |_| {}).map(|_| ())
        }
    };
    if let Err(e) = computed {
        eprintln!("{}: {e:?}", case.name);
    }
}

fn large(n: usize) -> Vec<Case> {
    let side = (n as f64).cbrt();
    let spec = Spec::uniform(n, side, 1);
    let spheres = Radii::Lognormal {
        radius: 0.3,
        sigma: 0.2,
    };
    let case = |name: String, periodic: Option<f64>, radii: Option<Radii>| Case {
        name,
        spec,
        periodic,
        radii,
    };
    vec![
        case(format!("uniform {n}"), None, None),
        case(format!("periodic uniform {n}"), Some(side), None),
        case(
            format!("log-normal radii (0.3, sigma 0.2), uniform {n}"),
            None,
            Some(spheres),
        ),
        case(
            format!("periodic log-normal radii (0.3, sigma 0.2), uniform {n}"),
            Some(side),
            Some(spheres),
        ),
    ]
}

fn main() {
    if counts().is_none() {
        println!("the counters are not compiled in: cargo bench --features predicate-counts --bench decided");
        return;
    }
    let largest: usize = std::env::var("DECIDED_LARGEST")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(1_000_000, |v| v as usize);
    let mut all = cases(largest.min(100_000));
    if largest > 100_000 {
        all.extend(large(largest));
    }
    let names: Vec<&str> = Stage::ALL.iter().map(|s| s.name()).collect();
    println!("| input | {} | fallbacks |", names.join(" | "));
    println!("|---|{}---|", "---|".repeat(names.len()));
    for case in &all {
        let before = counts().expect("compiled in");
        cells_of(case);
        let after = counts().expect("compiled in");
        let d: Vec<u64> = (0..after.len()).map(|k| after[k] - before[k]).collect();
        let at = |s: Stage| d[s as usize];
        // Tests that left their filter, of all in-sphere and power tests
        // (a power test with equal weights is counted as an in-sphere one).
        let tests = at(Stage::InsphereFilter)
            + at(Stage::InsphereAdaptive)
            + at(Stage::PowerFilter)
            + at(Stage::PowerExact);
        let fallbacks = at(Stage::InsphereAdaptive) + at(Stage::PowerExact);
        let cells: Vec<String> = d.iter().map(|c| c.to_string()).collect();
        println!(
            "| {} | {} | {:.2e} |",
            case.name,
            cells.join(" | "),
            fallbacks as f64 / tests.max(1) as f64
        );
    }
}
