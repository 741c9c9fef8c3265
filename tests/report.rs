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
    run(&[
        "report",
        "--out",
        "r",
        "--clusters",
        "10",
        "--from",
        "p.json",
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
        3,
        "cage in the means', the intervals' and the jamming table"
    );
    assert!(md.contains("bootstrap intervals") && md.contains("| cage | ["));
    for m in ["| mcm (trap) | ", "| packing | "] {
        assert!(md.contains(m), "jamming row {m}");
    }
    let figures: [(&str, &[&str]); 7] = [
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
            ],
        ),
        ("rdf", &["cage", "packing"]),
        (
            "q4q6",
            &["cage", "mcm", "packing", "fcc", "hcp", "icosahedral", "bcc"],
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
