//! `vorocage packing` and `vorocage analyze` as a user runs them.

mod common;

use common::{fresh_dir, vorocage_in as vorocage};
use std::path::Path;

fn json(dir: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
}

/// `vorocage packing --n N --seed S --out p.json` in `dir`: what it
/// printed, the packing's JSON, its box side, diameter and positions.
fn packed(dir: &Path, n: &str, seed: &str) -> (String, serde_json::Value, f64, f64, Vec<[f64; 3]>) {
    let (ok, out, err) = vorocage(
        dir,
        &["packing", "--n", n, "--seed", seed, "--out", "p.json"],
    );
    assert!(ok, "{err}");
    let p = json(dir, "p.json")["packing"].clone();
    let side = p["side"].as_f64().unwrap();
    let d = p["diameter"].as_f64().unwrap();
    let positions: Vec<[f64; 3]> = p["positions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| [0, 1, 2].map(|k| q[k].as_f64().unwrap()))
        .collect();
    (out, p, side, d, positions)
}

/// A packing from `vorocage packing`: no overlap beyond the tolerance, a
/// climbing curve, cells that fill the box, so that the ratio phi (the
/// harmonic mean of local phi) is the global volume fraction and the plain
/// mean is larger; and the same numbers from its LAMMPS-dump conversion.
#[test]
fn a_generated_packing_analysed_from_two_formats() {
    let dir = fresh_dir("packing-generated");
    let (out, p, side, d, positions) = packed(&dir, "150", "4");
    assert!(out.contains("phi = "), "{out}");
    assert_eq!(positions.len(), 150);
    let tolerance = p["params"]["relax"]["overlap"].as_f64().unwrap();
    for i in 0..positions.len() {
        for j in 0..i {
            let r2: f64 = (0..3)
                .map(|k| {
                    let x = positions[i][k] - positions[j][k];
                    (x - side * (x / side).round()).powi(2)
                })
                .sum();
            assert!(
                r2.sqrt() >= d * (1.0 - tolerance) * (1.0 - 1e-12),
                "{i} {j}"
            );
        }
    }
    let curve = p["curve"].as_array().unwrap();
    let phi_of = |c: &serde_json::Value| c["phi"].as_f64().unwrap();
    assert!(phi_of(&curve[0]) < 0.06 && phi_of(curve.last().unwrap()) > 0.55);
    let phi = p["phi"].as_f64().unwrap();

    // Cells fill the box.
    let cells = vorocage::voronoi::periodic_cells(&positions, side).unwrap();
    let total: f64 = cells.cells.iter().map(|c| c.volume.unwrap()).sum();
    assert!(
        (total / side.powi(3) - 1.0).abs() < 1e-12,
        "volumes sum to {total}"
    );

    let (ok, table, err) = vorocage(&dir, &["analyze", "p.xyz", "--out", "a.json"]);
    assert!(ok, "{err}");
    assert!(table.contains("global volume fraction"), "{table}");
    let a = json(&dir, "a.json");
    let s = &a["summary"];
    assert!((s["phi_global"].as_f64().unwrap() - phi).abs() < 1e-12);
    let ratio = s["all"]["phi_ratio"]["mean"].as_f64().unwrap();
    let mean = s["all"]["phi_mean"]["mean"].as_f64().unwrap();
    assert!(
        (ratio - phi).abs() < 1e-12,
        "harmonic mean {ratio} vs global {phi}"
    );
    assert!(mean > ratio);
    // The balls' verdicts: one per ball.
    let b = &s["balls"];
    let verdicts = [
        "jammed",
        "locally_unjammed",
        "underconstrained",
        "unresolved",
        "all_rattlers",
    ];
    let total: u64 = verdicts.iter().map(|v| b[v].as_u64().unwrap()).sum();
    assert_eq!(total, 100, "{b}");
    assert!(table.contains("collectively jammed (proven)"), "{table}");

    // The same packing as a LAMMPS dump (same number strings).
    let xyz = std::fs::read_to_string(dir.join("p.xyz")).unwrap();
    let mut lines = xyz.lines();
    let n = lines.next().unwrap();
    let header = lines.next().unwrap();
    let l = header
        .split('"')
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap();
    let mut dump = format!(
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp pp\n0 {l}\n0 {l}\n0 {l}\nITEM: ATOMS id type x y z radius\n"
    );
    for (i, row) in lines.enumerate() {
        let w: Vec<&str> = row.split_whitespace().collect();
        dump.push_str(&format!(
            "{} 1 {} {} {} {}\n",
            i + 1,
            w[1],
            w[2],
            w[3],
            w[4]
        ));
    }
    std::fs::write(dir.join("p.dump"), dump).unwrap();
    let (ok, _, err) = vorocage(&dir, &["analyze", "p.dump", "--out", "b.json"]);
    assert!(ok, "{err}");
    assert_eq!(json(&dir, "b.json")["summary"], *s);
    assert_eq!(json(&dir, "b.json")["source"]["format"], "lammps dump");

    // The packing's own JSON, read by analyze; and voronoi reads every
    // format with the file's box: the same cells from the extended XYZ and
    // from plain columns with --box.
    let (ok, _, err) = vorocage(&dir, &["analyze", "p.json", "--out", "c.json"]);
    assert!(ok, "{err}");
    assert_eq!(json(&dir, "c.json")["summary"], *s);
    let columns: String = xyz
        .lines()
        .skip(2)
        .map(|row| {
            let w: Vec<&str> = row.split_whitespace().collect();
            format!("{} {} {}\n", w[1], w[2], w[3])
        })
        .collect();
    std::fs::write(dir.join("p.txt"), columns).unwrap();
    let (ok, from_xyz, err) = vorocage(&dir, &["voronoi", "p.xyz"]);
    assert!(ok, "{err}");
    let (ok, from_columns, err) = vorocage(&dir, &["voronoi", "p.txt", "--box", l]);
    assert!(ok, "{err}");
    let rows = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|r| !r.starts_with('#'))
            .map(String::from)
            .collect()
    };
    assert_eq!(rows(&from_xyz), rows(&from_columns));
    assert_eq!(rows(&from_xyz).len(), 150);
}

#[test]
fn analyze_refuses_what_it_cannot_read() {
    let dir = fresh_dir("packing-bad");
    std::fs::write(
        dir.join("negative.txt"),
        "0 0 0 1\n3 0 0 -1.2\n0 3 0 1\n0 0 3 1\n3 3 3 1\n",
    )
    .unwrap();
    std::fs::write(dir.join("sizes.txt"), "1.0 1.4\n1.2 zero\n").unwrap();
    std::fs::write(dir.join("bare.txt"), "0 0 0\n3 0 0\n0 3 0\n0 0 3\n3 3 3\n").unwrap();
    std::fs::write(dir.join("broken.txt"), "0 0 0 1\n1 x 0 1\n").unwrap();
    for (args, expect) in [
        (
            vec!["analyze", "negative.txt"],
            "sphere 1 (counting from 0) has diameter -1.2",
        ),
        (
            vec!["analyze", "negative.txt", "--cells", "power"],
            "neither voronoi nor laguerre",
        ),
        (
            vec!["packing", "--bidisperse", "0.5:0.5"],
            "ratio must be at least 1",
        ),
        (vec!["packing", "--bidisperse", "1.4"], "RATIO:FRACTION"),
        (vec!["packing", "--dist", "gauss:0.2"], "lognormal:SIGMA"),
        (vec!["packing", "--dist", "lognormal:3"], "at most 1"),
        (
            vec!["packing", "--diameters", "sizes.txt"],
            "sizes.txt:2: \"zero\"",
        ),
        (
            vec![
                "packing",
                "--dist",
                "lognormal:0.1",
                "--bidisperse",
                "1.4:0.5",
            ],
            "cannot be used with",
        ),
        (vec!["analyze", "bare.txt"], "--diameter"),
        (vec!["analyze", "broken.txt"], "broken.txt:2"),
        (vec!["analyze", "missing.txt"], "missing.txt"),
        (
            vec!["analyze", "bare.txt", "--diameter", "1", "--box", "1", "2"],
            "one side or three",
        ),
        (
            vec![
                "analyze",
                "bare.txt",
                "--diameter",
                "1",
                "--contact-tol",
                "2",
            ],
            "--contact-tol",
        ),
    ] {
        let (ok, _, err) = vorocage(&dir, &args);
        assert!(!ok, "{args:?} was accepted");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

/// A soft packing squeezed past jamming (phi 0.70, overlaps of a few per
/// cent of a diameter): every overlapping pair is a contact, so the contact
/// number is the brute-force count of pairs closer than d (1 + tol); the
/// overlaps are reported, warned about for hard spheres and not for
/// `--soft`; a diameter that fills more than the space is refused.
#[test]
fn overlapping_spheres_are_contacts_and_reported() {
    use rand::{RngExt, SeedableRng};
    use vorocage::relax::{minimise, RelaxParams, System};
    let dir = fresh_dir("packing-overlaps");
    let (n, side) = (300usize, 6.0f64);
    let d = (0.70 * 6.0 / std::f64::consts::PI * side.powi(3) / n as f64).cbrt();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut p: Vec<[f64; 3]> = (0..n)
        .map(|_| [0, 1, 2].map(|_| rng.random::<f64>() * side))
        .collect();
    let r = minimise(
        &mut p,
        &System::spheres(Some([side; 3]), d),
        &RelaxParams::default(),
    );
    assert!(r.max_overlap > 1e-3, "{r:?}");
    let text: String = p
        .iter()
        .map(|q| format!("{} {} {}\n", q[0], q[1], q[2]))
        .collect();
    std::fs::write(dir.join("soft.txt"), text).unwrap();
    let tol = 1e-4;
    let (mut contacts, mut overlapping, mut deepest) = (0usize, 0u64, 0.0f64);
    for i in 0..n {
        for j in 0..i {
            let r = (0..3)
                .map(|k| {
                    let x = p[i][k] - p[j][k];
                    (x - side * (x / side).round()).powi(2)
                })
                .sum::<f64>()
                .sqrt();
            if r - d <= tol * d {
                contacts += 2;
            }
            if r < d {
                overlapping += 1;
                deepest = deepest.max(1.0 - r / d);
            }
        }
    }
    let (l, dd) = (side.to_string(), d.to_string());
    let base = ["analyze", "soft.txt", "--box", &l, "--diameter", &dd];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        vorocage(&dir, &args)
    };
    let (ok, _, err) = run(&["--out", "hard.json"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("pairs overlap") && err.contains("--soft"),
        "{err}"
    );
    let s = &json(&dir, "hard.json")["summary"];
    let mean = s["all"]["contacts"]["mean"].as_f64().unwrap();
    assert!((mean - contacts as f64 / n as f64).abs() < 1e-12, "{mean}");
    assert_eq!(s["overlaps"]["pairs"].as_u64().unwrap(), overlapping);
    assert!((s["overlaps"]["largest"].as_f64().unwrap() - deepest).abs() < 1e-12);
    let (ok, _, err) = run(&["--soft"]);
    assert!(ok && !err.contains("overlap"), "{err}");
    let big = (1.5 * d).to_string();
    let mut args = base.to_vec();
    args[5] = &big;
    let (ok, _, err) = vorocage(&dir, &args);
    assert!(
        !ok && err.contains("volume fraction") && err.contains("--soft"),
        "{err}"
    );
    args.push("--soft");
    let (ok, _, err) = vorocage(&dir, &args);
    assert!(ok, "{err}");
}

/// What cannot be analysed as asked says why, with a non-zero exit: a
/// margin that leaves no sphere, a box periodic in some axes only; and
/// errors quote the file's own lines, not the rescaled coordinates.
#[test]
fn empty_results_partial_boxes_and_places_are_told() {
    let dir = fresh_dir("packing-told");
    let files = [
        ("small.txt", "0 0 0 1\n3 0 0 1\n0 3 0 1\n0 0 3 1\n3 3 3 1\n"),
        (
            "slab.xyz",
            "5\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T F\"\nA 0.5 0.5 0.5 0.5\nA 2.5 0.5 0.5 0.5\nA 0.5 2.5 0.5 0.5\nA 0.5 0.5 2.5 0.5\nA 2.5 2.5 2.5 0.5\n",
        ),
        (
            "dup.txt",
            "# spheres of diameter 0.01\n0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n0.2818 0.1 0.3\n0.05 0.05 0.05\n0.2818 0.1 0.3\n",
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    for (args, expect) in [
        (vec!["analyze", "small.txt"], vec!["no sphere", "--margin"]),
        (
            vec!["analyze", "slab.xyz"],
            vec!["pbc=\"T T F\"", "--finite"],
        ),
        (
            vec!["analyze", "dup.txt", "--diameter", "0.01", "--margin", "0"],
            vec!["line 6 (\"0.2818 0.1 0.3\") and line 8 (\"0.2818 0.1 0.3\") are the same point"],
        ),
    ] {
        let (ok, _, err) = vorocage(&dir, &args);
        assert!(!ok, "{args:?} was accepted");
        for e in expect {
            assert!(err.contains(e), "{args:?}: {err}");
        }
    }
    let (ok, _, err) = vorocage(&dir, &["analyze", "slab.xyz", "--finite", "--margin", "0"]);
    assert!(ok, "{err}");
}

/// `--per-sphere` on the packing-generation `.xyzd` of a generated packing:
/// one row per sphere with the documented columns, the cell volumes filling
/// the box, the contacts averaging to the summary's; on a two-frame LAMMPS
/// dump with `--frames all`: a frame column, both frames, pooled in the
/// JSON. The CSV is read back by Python's csv module (CI has python3).
#[test]
fn per_sphere_tables_from_xyzd_and_a_trajectory() {
    let dir = fresh_dir("packing-spheres");
    let (_, p, side, d, positions) = packed(&dir, "120", "2");
    let mut bin = Vec::new();
    for q in &positions {
        for x in [q[0], q[1], q[2], d] {
            bin.extend_from_slice(&x.to_le_bytes());
        }
    }
    std::fs::write(dir.join("packing.xyzd"), bin).unwrap();
    std::fs::write(
        dir.join("generation.conf"),
        format!("Particles count: 120\nPacking size: {side} {side} {side}\n"),
    )
    .unwrap();
    let (ok, _, err) = vorocage(
        &dir,
        &[
            "analyze",
            "packing.xyzd",
            "--per-sphere",
            "s.csv",
            "--out",
            "s.json",
        ],
    );
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, vorocage::report::spheres::COLUMNS);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 120);
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let total: f64 = rows
        .iter()
        .map(|r| r[column("volume")].parse::<f64>().unwrap())
        .sum();
    assert!((total / side.powi(3) - 1.0).abs() < 1e-12, "{total}");
    let contacts: f64 = rows
        .iter()
        .map(|r| r[column("contacts")].parse::<f64>().unwrap())
        .sum::<f64>()
        / 120.0;
    let s = json(&dir, "s.json");
    assert!((contacts - s["summary"]["all"]["contacts"]["mean"].as_f64().unwrap()).abs() < 1e-12);
    assert_eq!(s["spheres"]["x"][7].as_f64().unwrap(), positions[7][0]);

    // A two-frame LAMMPS dump: the packing, then the same shifted by a
    // quarter box (the same cells, moved).
    let mut dump = String::new();
    for (step, shift) in [(0, 0.0), (100, 0.25 * side)] {
        dump.push_str(&format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n120\nITEM: BOX BOUNDS pp pp pp\n0 {side}\n0 {side}\n0 {side}\nITEM: ATOMS id type x y z diameter\n"
        ));
        for (i, q) in positions.iter().enumerate() {
            let x = (q[0] + shift) % side;
            dump.push_str(&format!("{} 1 {x} {} {} {d}\n", i + 1, q[1], q[2]));
        }
    }
    std::fs::write(dir.join("two.dump"), dump).unwrap();
    let (ok, table, err) = vorocage(
        &dir,
        &[
            "analyze",
            "two.dump",
            "--frames",
            "all",
            "--per-sphere",
            "t.csv",
            "--out",
            "t.json",
        ],
    );
    assert!(ok, "{err}");
    assert!(
        table.contains("2 frames") && table.contains("pooled"),
        "{table}"
    );
    let t = json(&dir, "t.json");
    assert_eq!(t["frames"].as_array().unwrap().len(), 2);
    assert_eq!(t["pooled"]["frames"], 2);
    let phi = t["pooled"]["phi_global"]["mean"].as_f64().unwrap();
    assert!((phi - p["phi"].as_f64().unwrap()).abs() < 1e-12);
    let csv = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 240);
    assert!(csv.starts_with("frame,index,x,"));
    let (ok, _, err) = vorocage(&dir, &["analyze", "two.dump"]);
    assert!(ok && err.contains("2 frames; only the first"), "{err}");

    // Python's csv module reads both tables with the documented columns.
    let script = "import csv, sys\nfor name, n in (('s.csv', 120), ('t.csv', 240)):\n    rows = list(csv.DictReader(open(name)))\n    assert len(rows) == n, (name, len(rows))\n    assert float(rows[0]['phi_local']) > 0 and rows[0]['rattler'] in ('0', '1')\nprint('ok')\n";
    match std::process::Command::new("python3")
        .current_dir(&dir)
        .args(["-c", script])
        .output()
    {
        Ok(out) => assert_eq!(
            String::from_utf8_lossy(&out.stdout).trim(),
            "ok",
            "{}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => {
            assert!(
                std::env::var_os("VOROCAGE_REQUIRE_REFERENCES").is_none(),
                "python3 is required here: {e}"
            );
            eprintln!("skipped the Python csv check: python3 not found ({e})");
        }
    }
}

/// A bidisperse packing as a user makes it, and its analysis: Laguerre
/// cells tile the box (the ratio phi is the global one), both sizes in the
/// per-sphere table, the partial g(r) peaked at each pair's contact; the
/// same sizes from a file of diameters give the same packing.
#[test]
fn a_bidisperse_packing_analysed_on_laguerre_cells() {
    let dir = fresh_dir("packing-bidisperse");
    let run = |args: &[&str]| {
        let (ok, out, err) = vorocage(&dir, args);
        assert!(ok, "{args:?}: {err}");
        out
    };
    let args = [
        "packing",
        "--n",
        "120",
        "--seed",
        "2",
        "--bidisperse",
        "1.4:0.5",
    ];
    let out = run(&[&args[..], &["--out", "b.json"]].concat());
    assert!(
        out.contains("diameters from 0.8333 to 1.1667 of the mean"),
        "{out}"
    );
    let p = json(&dir, "b.json")["packing"].clone();
    let ds: Vec<f64> = p["diameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(ds.len(), 120);
    let phi = p["phi"].as_f64().unwrap();

    let table = run(&[
        "analyze",
        "b.xyz",
        "--out",
        "a.json",
        "--per-sphere",
        "s.csv",
    ]);
    assert!(
        table.contains("unequal spheres (2 sizes)") && table.contains("Laguerre neighbours"),
        "{table}"
    );
    let s = json(&dir, "a.json")["summary"].clone();
    assert_eq!(s["cells"], "laguerre");
    assert!((s["phi_global"].as_f64().unwrap() - phi).abs() < 1e-12);
    let ratio = s["all"]["phi_ratio"]["mean"].as_f64().unwrap();
    assert!((ratio - phi).abs() < 1e-12, "{ratio} {phi}");
    let partial = s["partial_rdf"].as_array().unwrap();
    assert_eq!(partial.len(), 3);
    for g in partial {
        let contact = 0.5 * (g["a"].as_f64().unwrap() + g["b"].as_f64().unwrap());
        let rdf = &g["rdf"];
        let (r, values) = (rdf["r"].as_array().unwrap(), rdf["g"].as_array().unwrap());
        let peak = (0..r.len())
            .max_by(|&i, &j| {
                values[i]
                    .as_f64()
                    .unwrap()
                    .total_cmp(&values[j].as_f64().unwrap())
            })
            .unwrap();
        let width = rdf["bin_width"].as_f64().unwrap();
        assert!((r[peak].as_f64().unwrap() - contact).abs() <= width, "{g}");
    }
    let csv = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    let mut sizes: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap())
        .collect();
    sizes.sort_unstable();
    sizes.dedup();
    assert_eq!(sizes.len(), 2, "{sizes:?}");

    // The packing's JSON reads the same; Voronoi cells on request.
    let from_json = run(&["analyze", "b.json", "--out", "j.json"]);
    assert!(
        from_json.contains("unequal spheres (2 sizes)"),
        "{from_json}"
    );
    assert_eq!(json(&dir, "j.json")["summary"]["all"], s["all"]);
    run(&["analyze", "b.xyz", "--cells", "voronoi", "--out", "v.json"]);
    let v = json(&dir, "v.json")["summary"].clone();
    assert_eq!(v["cells"], "voronoi");
    assert!((v["all"]["phi_ratio"]["mean"].as_f64().unwrap() - phi).abs() < 1e-12);
    assert_ne!(v["all"]["phi_mean"], s["all"]["phi_mean"]);

    // The same sizes, given one per sphere.
    let text: String = (0..120)
        .map(|i| if i < 60 { "1.4\n" } else { "1 # small\n" })
        .collect();
    std::fs::write(dir.join("d.txt"), text).unwrap();
    run(&[
        "packing",
        "--diameters",
        "d.txt",
        "--seed",
        "2",
        "--out",
        "g.json",
    ]);
    let g = json(&dir, "g.json")["packing"].clone();
    assert_eq!(g["positions"], p["positions"]);
    assert_eq!(g["diameters"], p["diameters"]);
    let (ok, _, err) = vorocage(&dir, &["packing", "--diameters", "d.txt", "--n", "100"]);
    assert!(
        !ok && err.contains("--n 100, but --diameters gives 120"),
        "{err}"
    );
}

/// A run stopped after some relaxations resumes from the progress it
/// saved beside its result (here the library's save half way, in the
/// form the command writes) to the same files as a run never
/// stopped, and then removes it; the progress of another packing is
/// refused, naming the file.
#[test]
fn an_interrupted_packing_resumes_to_the_same_files() {
    use vorocage::packing::{resume_with, PackingParams, Progress};
    let dir = fresh_dir("packing-resume");
    packed(&dir, "100", "4");
    let whole = std::fs::read(dir.join("p.json")).unwrap();
    let xyz = std::fs::read(dir.join("p.xyz")).unwrap();
    let mut saves = Vec::new();
    let params = PackingParams::new(100, 4);
    resume_with(Progress::start(&params).unwrap(), &|_| {}, &mut |p| {
        saves.push(p.to_json())
    })
    .unwrap();
    assert!(saves.len() >= 4, "{} saves", saves.len());
    let saved = dir.join("p.progress.json");
    std::fs::write(&saved, &saves[saves.len() / 2]).unwrap();
    std::fs::remove_file(dir.join("p.json")).unwrap();
    let (ok, _, err) = vorocage(
        &dir,
        &["packing", "--n", "100", "--seed", "4", "--out", "p.json"],
    );
    assert!(ok, "{err}");
    assert!(
        err.contains("resuming from") && err.contains("p.progress.json"),
        "{err}"
    );
    assert_eq!(std::fs::read(dir.join("p.json")).unwrap(), whole);
    assert_eq!(std::fs::read(dir.join("p.xyz")).unwrap(), xyz);
    assert!(
        !saved.exists(),
        "the progress is removed once the packing is written"
    );

    // A second run on the same progress file is refused while one holds it.
    let lock = vorocage::io::lock::OutputLock::acquire(&saved, false).unwrap();
    let (ok, _, err) = vorocage(
        &dir,
        &["packing", "--n", "100", "--seed", "4", "--out", "p.json"],
    );
    assert!(
        !ok && err.contains("p.progress.json is being written by another vorocage run"),
        "{err}"
    );
    drop(lock);

    let progress = Progress::start(&params).unwrap();
    std::fs::write(&saved, progress.to_json()).unwrap();
    for (args, says) in [
        (vec!["--seed", "5"], "the progress of another packing"),
        (
            vec!["--n", "101", "--seed", "4"],
            "the progress of another packing",
        ),
    ] {
        let args = [vec!["packing", "--out", "p.json"], args].concat();
        let (ok, _, err) = vorocage(&dir, &args);
        assert!(
            !ok && err.contains("p.progress.json") && err.contains(says),
            "{err}"
        );
    }
    std::fs::write(&saved, "{\"schema\":").unwrap();
    let (ok, _, err) = vorocage(
        &dir,
        &["packing", "--n", "100", "--seed", "4", "--out", "p.json"],
    );
    assert!(
        !ok && err.contains("not the saved progress of a packing"),
        "{err}"
    );
}

/// The packing's jamming at gaps up to `tol`: the non-rattler contact
/// number, the rattler fraction, the Maxwell excess, whether every
/// non-rattler is locally jammed, and the balls' verdicts.
fn jamming(
    p: &vorocage::packing::Packing,
    tol: f64,
) -> (
    f64,
    f64,
    i64,
    bool,
    vorocage::analysis::rigidity::CollectiveCounts,
) {
    use vorocage::analysis::packing::jamming_of_packing;
    let unit: Vec<[f64; 3]> = p
        .positions
        .iter()
        .map(|q| q.map(|x| x / p.diameter))
        .collect();
    let sizes: Vec<f64> = p.diameters.iter().map(|x| x / p.diameter).collect();
    let (d, balls) = jamming_of_packing(&unit, &sizes, [p.side / p.diameter; 3], tol);
    let n = unit.len();
    let kept: Vec<usize> = (0..n).filter(|&i| !d.rattler[i]).collect();
    let contacts: u64 = kept.iter().map(|&i| d.contacts[i] as u64).sum();
    (
        contacts as f64 / kept.len() as f64,
        (n - kept.len()) as f64 / n as f64,
        d.excess(),
        kept.iter().all(|&i| d.locally_jammed[i]),
        balls,
    )
}

/// A packing from above is the force network of a jammed state: no
/// overlap left, isostatic among its non-rattlers at gaps up to 1e-6
/// (a contact or so more than the degrees of freedom, z near 6), few
/// rattlers (more among unequal sizes), every non-rattler locally jammed and every ball proven
/// collectively jammed; for equal spheres, two sizes and log-normal ones.
#[test]
fn packings_from_above_are_isostatic_and_proven_jammed() {
    use vorocage::packing::{pack, PackingParams, Protocol, Sizes};
    for (n, sizes) in [
        (400, Sizes::Equal),
        (
            400,
            Sizes::Bidisperse {
                ratio: 1.4,
                fraction: 0.5,
            },
        ),
        (400, Sizes::Lognormal { sigma: 0.2 }),
    ] {
        let params = PackingParams {
            sizes: sizes.clone(),
            ..PackingParams::new(n, 3)
        };
        assert_eq!(params.protocol, Protocol::FromAbove);
        let p = pack(&params, &|_, _| {}).unwrap();
        assert!(p.max_overlap < 1e-14, "{sizes:?}: {}", p.max_overlap);
        assert!(p.pressure.unwrap() < 1e-6, "{sizes:?}: {:?}", p.pressure);
        let (z, rattlers, excess, local, balls) = jamming(&p, 1e-6);
        let at = format!(
            "{sizes:?}: phi {}, z {z}, rattlers {rattlers}, excess {excess}, {balls:?}",
            p.phi
        );
        assert!((z - 6.0).abs() < 0.05, "{at}");
        assert!((1..=10).contains(&excess), "{at}");
        // Small spheres rattle more among large ones: log-normal 0.2 at
        // 400 spheres left 5.5 % (22).
        let rattling = if sizes == Sizes::Equal { 0.05 } else { 0.1 };
        assert!(rattlers <= rattling && local, "{at}");
        assert_eq!(balls.jammed, balls.total(), "{at}");
        assert!(p.phi > 0.62 && p.phi < 0.68, "{at}");
    }
}

/// A packing from above is the same to the bit on one thread and on two,
/// with enough spheres for the relaxation to run in parallel (the last
/// overlap set high, so that it takes only the first states).
#[test]
fn a_packing_from_above_is_the_same_on_one_and_two_threads() {
    use vorocage::packing::{pack, PackingParams};
    let mut params = PackingParams::new(4200, 8);
    params.from_above.overlap = 1e-3;
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| pack(&params, &|_, _| {}).unwrap())
    };
    let one = run(1);
    assert!(one.steps.len() >= 2, "{:?}", one.steps);
    assert!(run(2) == one, "the packings differ between 1 and 2 threads");
}
