//! `vorocage report`: the document, its figures and their numbers.

mod common;

#[test]
fn the_report_has_every_figure_with_its_series_and_numbers() {
    let dir = common::fresh_dir("report");
    let run = |args: &[&str]| {
        let (ok, _, err) = common::vorocage_in(&dir, args);
        assert!(ok, "{args:?}: {err}");
    };
    run(&["packing", "--n", "100", "--out", "p.json"]);
    // A second packing as the measured reference.
    run(&["packing", "--n", "100", "--seed", "2", "--out", "q.json"]);
    run(&[
        "report",
        "--out",
        "r",
        "--clusters",
        "10",
        "--from",
        "p.json",
        "--reference",
        "q.xyz",
        "--reference-label",
        "beads",
        "--fit-through",
        "4:0.55",
        "--dim",
        "3,2",
    ]);
    let r = dir.join("r");
    let md = std::fs::read_to_string(r.join("report.md")).unwrap();
    let methods = ["cage", "park", "droproll", "mcm"];
    for m in methods {
        assert!(md.contains(&format!("| {m} | 10 |")), "table row for {m}");
    }
    assert!(md.contains("| packing (100 spheres, periodic)"));
    // The jamming table: a row per method (mcm with its protocol) and the
    // packing's.
    assert!(md.contains("## Jamming"));
    assert_eq!(
        md.matches("| cage | ").count(),
        6,
        "cage in the tables of means (3D and 2D), intervals, phi against contacts, jamming and cell shape"
    );
    assert!(md.contains("bootstrap intervals") && md.contains("| cage | ["));
    for m in ["| mcm (piston) | ", "| packing | "] {
        assert!(md.contains(m), "jamming row {m}");
    }
    assert!(
        md.contains(" | balls: "),
        "the packing's balls in the jamming table"
    );
    let figures: [(&str, &[&str]); 10] = [
        ("error-time", &methods),
        (
            "contacts",
            &[
                "cage",
                "park",
                "droproll",
                "mcm",
                "central sphere",
                "shell 1",
                "packing (all spheres)",
                "beads (all analysed spheres)",
            ],
        ),
        (
            "phi",
            &[
                "cage",
                "mcm",
                "central sphere",
                "shells 0 and 1",
                "packing (all spheres)",
                "beads (all analysed spheres)",
            ],
        ),
        (
            "beta-surface",
            &[
                "cage",
                "mcm",
                "central sphere",
                "shell 1",
                "packing (all spheres)",
                "beads (all analysed spheres)",
            ],
        ),
        (
            "beta-volume",
            &["droproll", "shell 1", "beads (all analysed spheres)"],
        ),
        (
            "cell-volumes",
            &[
                "park",
                "packing",
                "beads",
                "shells 0 and 1",
                "all analysed spheres",
                "k-Gamma law",
            ],
        ),
        ("rdf", &["cage", "packing", "beads"]),
        (
            "q4q6",
            &[
                "cage",
                "mcm",
                "packing",
                "beads",
                "fcc",
                "hcp",
                "icosahedral",
                "bcc",
            ],
        ),
        ("packing-phi", &["modified MCM"]),
        (
            "contact-curve",
            &[
                "mcm clusters, shells 0-2",
                "mcm clusters, non-rattlers",
                "packing",
                "packing, non-rattlers",
            ],
        ),
    ];
    for (name, labels) in figures {
        assert!(md.contains(&format!("]({name}.svg)")), "{name} is shown");
        let svg = std::fs::read_to_string(r.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{name}");
        // Text elements hold their words on a line of their own.
        let texts: Vec<&str> = svg.lines().map(str::trim).collect();
        for label in labels {
            assert!(texts.contains(label), "{name}: no text {label:?}");
        }
        let marks = svg.matches("<polyline").count() + svg.matches("<circle").count();
        assert!(
            marks >= labels.len().min(2),
            "{name}: {marks} drawn series or points"
        );
        let csv = std::fs::read_to_string(r.join(format!("{name}.csv"))).unwrap();
        assert!(csv.lines().count() > 2, "{name}.csv has numbers");
    }
    // The reference in the tables; the 2D table.
    assert!(
        md.contains("| beads (100 spheres, 100 analysed) |"),
        "reference row"
    );
    assert!(md.contains("Reference beads: q.xyz (extended xyz, periodic)"));
    assert!(md.contains("## Disks (2D)"));
    // The cell-shape table: mean beta of both tensors and k for every
    // method and packing; k of each in the volumes' caption.
    assert!(md.contains("## Cell shape") && md.contains("| method | beta_s | beta_s,c |"));
    for row in ["| mcm | 0.", "| packing | 0.", "| beads | 0."] {
        assert!(md.contains(row), "cell-shape row {row}");
    }
    assert!(md.contains("k with its standard error: cage "));
    assert_eq!(md.matches("| droproll | 10 |").count(), 2, "3D and 2D rows");

    // Phi against contacts: a point per method and packing, both lines,
    // the least-squares one through the packings' own points.
    let svg = std::fs::read_to_string(r.join("phi-contacts.svg")).unwrap();
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    for label in methods.iter().chain(&["packing", "beads"]) {
        assert!(texts.contains(label), "phi-contacts: no point {label}");
    }
    let line_named = |start: &str| texts.iter().any(|t| t.starts_with(start));
    assert!(line_named("least squares through the packings: Phi = "));
    assert!(line_named("through (4, 0.55) and the packings: Phi = "));
    let points = std::fs::read_to_string(r.join("phi-contacts.csv")).unwrap();
    let packs: Vec<(f64, f64)> = points
        .lines()
        .filter(|l| l.contains(",packing,"))
        .map(|l| {
            let w: Vec<f64> = l.split(',').skip(2).map(|x| x.parse().unwrap()).collect();
            (w[0], w[2])
        })
        .collect();
    assert_eq!(packs.len(), 2);
    let slope = (packs[1].1 - packs[0].1) / (packs[1].0 - packs[0].0);
    let fits = std::fs::read_to_string(r.join("phi-contacts-fits.csv")).unwrap();
    assert_eq!(fits.lines().count(), 1 + 2 * methods.len());
    let first: Vec<&str> = fits.lines().nth(1).unwrap().split(',').collect();
    assert!(first[0].starts_with("least squares"));
    let fitted: f64 = first[1].parse().unwrap();
    assert!(
        (fitted - slope).abs() <= 1e-9 * slope.abs().max(1.0),
        "{fitted} {slope}"
    );
    assert!(md.contains("## Volume fraction against contact number"));
    assert!(
        md.contains("| method | z | Phi | Phi from the line least squares through the packings |")
    );

    // One picture per method and dimension: spheres coloured by shell; in
    // 2D the cells drawn as polygons.
    for m in methods {
        for dim in ["3d", "2d"] {
            let name = format!("cluster-{m}-{dim}");
            assert!(md.contains(&format!("]({name}.svg)")), "{name} is shown");
            let svg = std::fs::read_to_string(r.join(format!("{name}.svg"))).unwrap();
            let texts: Vec<&str> = svg.lines().map(str::trim).collect();
            for label in ["shell 0", "shell 1", "shell 2"] {
                assert!(texts.contains(&label), "{name}: no {label}");
            }
            assert!(svg.matches("<circle").count() > 10, "{name}: spheres drawn");
            assert_eq!(
                dim == "2d",
                svg.contains("<polygon"),
                "{name}: cells only in 2D"
            );
            let csv = std::fs::read_to_string(r.join(format!("{name}.csv"))).unwrap();
            assert!(csv.lines().count() > 10, "{name}.csv holds the coordinates");
        }
    }
}

/// A reference the report cannot analyse with its defaults fails before
/// any ensemble runs, saying how to give it options.
#[test]
fn a_reference_without_diameters_says_how_to_give_them() {
    let dir = common::fresh_dir("report-bad-reference");
    std::fs::write(dir.join("bare.txt"), "0 0 0\n3 0 0\n0 3 0\n0 0 3\n3 3 3\n").unwrap();
    let (ok, _, err) =
        common::vorocage_in(&dir, &["report", "--out", "r", "--reference", "bare.txt"]);
    assert!(!ok);
    assert!(
        err.contains("no diameters") && err.contains("--out FILE.json"),
        "{err}"
    );
    assert!(
        !dir.join("r").join("ensemble-cage.jsonl").exists(),
        "no ensemble ran"
    );
}
