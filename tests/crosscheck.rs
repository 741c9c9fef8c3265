//! Cross-checks against CGAL and voro++ on every input family of the
//! stability matrix. Needs the validation programs (`bash validation/build.sh`);
//! without them the test is skipped, unless VOROCAGE_REQUIRE_REFERENCES=1
//! (as in CI) makes that a failure.

use std::path::PathBuf;
use std::time::Duration;
use vorocage::check::crosscheck::{compare, parse_table, Method, Tools};
use vorocage::check::matrix::{cases, run_matrix, Verdict};

/// The validation programs' folder, when `programs` are all built; else
/// None after saying so (a failure with VOROCAGE_REQUIRE_REFERENCES=1).
fn references(programs: &[&str], what: &str) -> Option<PathBuf> {
    let bin = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/bin");
    if programs.iter().all(|p| bin.join(p).exists()) {
        return Some(bin);
    }
    let required = std::env::var("VOROCAGE_REQUIRE_REFERENCES").is_ok_and(|v| v == "1");
    assert!(
        !required,
        "VOROCAGE_REQUIRE_REFERENCES=1 but validation/bin is not built"
    );
    // Straight to the standard error, past the test harness's capture, so
    // that a skip never reads as a pass.
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED the {what}: validation/bin is not built (bash validation/build.sh)"
    );
    None
}

/// The cell table `program args file after` prints (failing on an error
/// exit; vorocage's `--box` takes up to three values, so it goes after).
fn table_of(
    program: &std::path::Path,
    args: &[&str],
    file: &std::path::Path,
    after: &[&str],
) -> Vec<vorocage::check::crosscheck::TableCell> {
    let out = std::process::Command::new(program)
        .args(args)
        .arg(file)
        .args(after)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    parse_table(&String::from_utf8(out.stdout).unwrap()).unwrap()
}

/// A fresh folder for one test's files, named after the test and process.
fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("vorocage-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn vorocage_agrees_with_the_exact_reference_on_every_family() {
    let Some(bin) = references(
        &["cgal_cells", "voro_cells"],
        "CGAL and voro++ cross-checks",
    ) else {
        return;
    };
    let tools = Tools {
        vorocage: PathBuf::from(env!("CARGO_BIN_EXE_vorocage")),
        validation_bin: Some(bin),
    };
    let methods = [
        Method::Vorocage,
        Method::CgalExact,
        Method::CgalInexact,
        Method::VoroPlusPlus,
    ];
    let scratch = std::env::temp_dir().join(format!("vorocage-crosscheck-{}", std::process::id()));
    let rows = run_matrix(
        &tools,
        &cases(100_000),
        &methods,
        Duration::from_secs(300),
        &scratch,
        |_| {},
    )
    .unwrap();
    let _ = std::fs::remove_dir_all(&scratch);
    for row in &rows {
        assert!(row.reference.is_some(), "{}: no reference", row.case.name);
        let verdict = |m: Method| &row.verdicts.iter().find(|(k, _)| *k == m).unwrap().1;
        // 1e-12 against exact volumes; a periodic reference (CGAL's inexact
        // constructions) is itself off by about that on small cells.
        let close = match row.reference {
            Some(Method::CgalExact) => 1e-12,
            _ => 1e-11,
        };
        match verdict(Method::Vorocage) {
            Verdict::Ok { agreement, .. } => assert!(
                agreement.worst_relative_volume <= close,
                "{}: {}",
                row.case.name,
                verdict(Method::Vorocage).text()
            ),
            v => panic!("{}: {}", row.case.name, v.text()),
        }
        // voro++ agrees within its own tolerances on random points (with
        // radii, its tolerances leave slivers of faces as neighbours).
        if row.case.name.contains("uniform") && row.case.radii.is_none() {
            let v = verdict(Method::VoroPlusPlus);
            assert!(v.is_ok(), "voro++ on {}: {}", row.case.name, v.text());
        }
    }
}

/// Laguerre cells against CGAL's regular triangulation with exact
/// constructions, on weighted families: lognormal radii (sigma 0.2), radii
/// spread so wide that half the spheres are hidden, one sphere much larger
/// than the rest, a rock-salt lattice of two radii (every orthosphere
/// shared by many cells), the same perturbed by 1e-12, and fcc with equal
/// radii. Same neighbours, same hidden spheres, volumes within 1e-12.
#[test]
fn laguerre_cells_agree_with_cgals_exact_regular_triangulation() {
    use rand::{RngExt, SeedableRng};
    let Some(bin) = references(&["cgal_laguerre"], "CGAL Laguerre cross-check") else {
        return;
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let mut uniform =
        |n: usize, side: f64, radius: &mut dyn FnMut(&mut rand_chacha::ChaCha8Rng) -> f64| {
            (0..n)
                .map(|_| {
                    let p = [0, 1, 2].map(|_| side * rng.random::<f64>());
                    let r = radius(&mut rng);
                    [p[0], p[1], p[2], r]
                })
                .collect::<Vec<[f64; 4]>>()
        };
    let lognormal = uniform(4000, 11.7, &mut |rng| {
        0.5 * (0.2 * vorocage::packing::standard_normal(rng)).exp()
    });
    let wide = uniform(2000, 7.4, &mut |rng| 1.2 * rng.random::<f64>());
    let mut big = uniform(2000, 8.0, &mut |_| 0.3);
    big.push([4.0, 4.0, 4.0, 2.5]);
    let lattice = |k: usize| [k % 7, (k / 7) % 7, k / 49].map(|x| x as f64);
    let salt: Vec<[f64; 4]> = (0..343)
        .map(|k| {
            let p = lattice(k);
            let even = ((p[0] + p[1] + p[2]) as usize).is_multiple_of(2);
            let r = if even { 0.4 } else { 0.6 };
            [p[0], p[1], p[2], r]
        })
        .collect();
    let perturbed: Vec<[f64; 4]> = salt
        .iter()
        .map(|s| {
            [
                s[0] + 1e-12 * (rng.random::<f64>() - 0.5),
                s[1],
                s[2] + 1e-12 * (rng.random::<f64>() - 0.5),
                s[3],
            ]
        })
        .collect();
    let fcc: Vec<[f64; 4]> = (0..4 * 125)
        .map(|k| {
            let c = [k / 4 % 5, k / 20 % 5, k / 100].map(|x| x as f64);
            let o = [
                [0.0, 0.0, 0.0],
                [0.5, 0.5, 0.0],
                [0.5, 0.0, 0.5],
                [0.0, 0.5, 0.5],
            ][k % 4];
            [c[0] + o[0], c[1] + o[1], c[2] + o[2], 0.35]
        })
        .collect();
    let scratch = scratch_dir("laguerre");
    let mut hidden_seen = 0;
    for (name, spheres) in [
        ("lognormal", lognormal),
        ("wide", wide),
        ("one big", big),
        ("rock salt", salt),
        ("rock salt perturbed", perturbed),
        ("fcc", fcc),
    ] {
        let file = scratch.join(format!("{}.txt", name.replace(' ', "-")));
        let text: String = spheres
            .iter()
            .map(|s| format!("{:?} {:?} {:?} {:?}\n", s[0], s[1], s[2], s[3]))
            .collect();
        std::fs::write(&file, text).unwrap();
        let run = |program: &std::path::Path, args: &[&str]| table_of(program, args, &file, &[]);
        let ours = run(
            std::path::Path::new(env!("CARGO_BIN_EXE_vorocage")),
            &["voronoi", "--radii", "--format", "table"],
        );
        let cgal = run(&bin.join("cgal_laguerre"), &["--exact"]);
        let agreement = compare(&cgal, &ours, Method::Vorocage);
        assert!(
            !agreement.wrong_count
                && agreement.boundedness_mismatches == 0
                && agreement.worst_relative_volume <= 1e-12,
            "{name}: {agreement:?}"
        );
        for (i, (a, b)) in ours.iter().zip(&cgal).enumerate() {
            assert_eq!(a.neighbours, b.neighbours, "{name}: neighbours of {i}");
        }
        hidden_seen += cgal.iter().filter(|c| c.volume == Some(0.0)).count();
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(
        hidden_seen > 500,
        "the families hide spheres ({hidden_seen})"
    );
}

/// Laguerre cells in a periodic box against voro++'s `container_poly` and
/// CGAL's periodic regular triangulation: log-normal radii on random
/// points, hidden spheres and volumes the same. Both peers take images as
/// exact translates and keep faces above a relative area (1e-12); vorocage
/// rounds its images and drops facets that small, so a few slivers may
/// differ in the neighbour lists.
#[test]
fn periodic_laguerre_cells_agree_with_voro_plus_plus_and_cgal() {
    use vorocage::check::families::{generate, radii_of, to_sphere_text, Radii, Spec};
    let Some(bin) = references(
        &["voro_cells", "cgal_laguerre"],
        "periodic Laguerre cross-checks",
    ) else {
        return;
    };
    let n = 8000;
    let side = (n as f64).cbrt();
    let spec = Spec::uniform(n, side, 3);
    let points = generate(&spec);
    let radii = radii_of(Radii::LOGNORMAL, &points, 3);
    let scratch = scratch_dir("voro-poly");
    let file = scratch.join("spheres.txt");
    std::fs::write(&file, to_sphere_text(&points, &radii, "log-normal")).unwrap();
    let side_text = format!("{side:e}");
    let run = |program: &std::path::Path, args: &[&str]| {
        table_of(program, args, &file, &["--box", &side_text])
    };
    let ours = run(
        std::path::Path::new(env!("CARGO_BIN_EXE_vorocage")),
        &["voronoi", "--radii", "--format", "table"],
    );
    let voro = run(&bin.join("voro_cells"), &["--radii"]);
    let cgal = run(&bin.join("cgal_laguerre"), &[]);
    let _ = std::fs::remove_dir_all(&scratch);
    let hidden = |cells: &[vorocage::check::crosscheck::TableCell]| -> Vec<usize> {
        (0..cells.len())
            .filter(|&i| cells[i].volume == Some(0.0))
            .collect()
    };
    assert!(!hidden(&ours).is_empty(), "the radii hide some spheres");
    for (peer, cells, method) in [
        ("voro++", &voro, Method::VoroPlusPlus),
        ("CGAL", &cgal, Method::CgalInexact),
    ] {
        let agreement = compare(cells, &ours, method);
        assert!(
            !agreement.wrong_count
                && agreement.boundedness_mismatches == 0
                && agreement.worst_relative_volume <= vorocage::check::matrix::VOLUME_OK
                && agreement.neighbour_mismatches <= n / 500,
            "{peer}: {agreement:?}"
        );
        assert_eq!(hidden(&ours), hidden(cells), "{peer}");
    }
    let total: f64 = ours.iter().filter_map(|c| c.volume).sum();
    assert!((total / side.powi(3) - 1.0).abs() < 1e-12);
}

/// Voronoi and Laguerre cells in a triclinic box against voro++'s
/// `container_periodic` and `container_periodic_poly`: random points (and
/// log-normal radii) in a sheared box, the same volumes and neighbours
/// (a few slivers allowed with radii, as in the orthorhombic box).
#[test]
fn triclinic_cells_agree_with_voro_plus_plus() {
    use vorocage::check::families::{generate, radii_of, to_sphere_text, to_text, Radii};
    use vorocage::geom::triclinic::Triclinic;
    let Some(bin) = references(&["voro_cells"], "voro++ triclinic cross-check") else {
        return;
    };
    let cell = Triclinic {
        sides: [14.0, 12.0, 13.0],
        tilts: [3.0, -2.0, 1.5],
    };
    let n = 2184;
    let spec = vorocage::check::families::Spec::uniform(n, 1.0, 5);
    // Uniform fractional coordinates, mapped into the box.
    let points: Vec<[f64; 3]> = generate(&spec)
        .iter()
        .map(|s| cell.shifted(&[0.0; 3], *s))
        .collect();
    let radii = radii_of(Radii::LOGNORMAL, &points, 5);
    let scratch = scratch_dir("voro-tri");
    let numbers = |x: &[f64]| x.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>();
    let [lx, ly, lz] = numbers(&cell.sides).try_into().unwrap();
    let [xy, xz, yz] = numbers(&cell.tilts).try_into().unwrap();
    for weighted in [false, true] {
        let file = scratch.join(format!("tri-{weighted}.txt"));
        let text = if weighted {
            to_sphere_text(&points, &radii, "triclinic")
        } else {
            to_text(&points, "triclinic")
        };
        std::fs::write(&file, text).unwrap();
        let run = |program: PathBuf, args: Vec<&str>| table_of(&program, &args, &file, &[]);
        let radii_flag = if weighted { vec!["--radii"] } else { vec![] };
        let ours = run(
            PathBuf::from(env!("CARGO_BIN_EXE_vorocage")),
            [
                vec![
                    "voronoi", "--format", "table", "--box", &lx, &ly, &lz, "--tilt", &xy, &xz, &yz,
                ],
                radii_flag.clone(),
            ]
            .concat(),
        );
        let voro = run(
            bin.join("voro_cells"),
            [vec!["--cell", &lx, &ly, &lz, &xy, &xz, &yz], radii_flag].concat(),
        );
        let a = compare(&voro, &ours, Method::VoroPlusPlus);
        let slivers = if weighted { n / 500 } else { 0 };
        assert!(
            !a.wrong_count
                && a.boundedness_mismatches == 0
                && a.worst_relative_volume <= vorocage::check::matrix::VOLUME_OK
                && a.neighbour_mismatches <= slivers,
            "weighted {weighted}: {a:?}"
        );
        let total: f64 = ours.iter().filter_map(|c| c.volume).sum();
        assert!((total / cell.volume() - 1.0).abs() < 1e-12);
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
