//! The command line, run as a user would.

mod common;

use std::path::PathBuf;

fn vorocage(args: &[&str]) -> (bool, String, String) {
    common::vorocage_in(&std::env::current_dir().unwrap(), args)
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vorocage-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn bcc_block_text() -> String {
    let mut text = String::from("# bcc block, 3 x 3 x 3 cubes\n");
    for p in vorocage::lattice::Cubic::BodyCentred.block(3, 1.0) {
        text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    text
}

#[test]
fn voronoi_text_lists_volume_and_neighbours() {
    let path = temp_file("bcc.txt", &bcc_block_text());
    let (ok, out, err) = vorocage(&["voronoi", path.to_str().unwrap(), "--box", "3"]);
    assert!(ok, "{err}");
    let rows: Vec<&str> = out.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows.len(), 54);
    for row in rows {
        let cols: Vec<&str> = row.split_whitespace().collect();
        let v: f64 = cols[1].parse().unwrap();
        assert!((v - 0.5).abs() < 1e-12, "{row}");
        assert_eq!(cols[2], "14");
    }
}

#[test]
fn voronoi_json_has_neighbours_and_areas() {
    let path = temp_file("bcc2.txt", &bcc_block_text());
    let out_path = path.with_extension("json");
    let (ok, _, err) = vorocage(&[
        "voronoi",
        path.to_str().unwrap(),
        "--format",
        "json",
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    let cells = doc["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 54);
    // The body centre of the middle cube: bounded, 14 neighbours.
    let centre = cells
        .iter()
        .find(|c| {
            c["volume"]
                .as_f64()
                .is_some_and(|v| (v - 0.5).abs() < 1e-12)
        })
        .expect("a bounded interior cell");
    assert_eq!(centre["neighbours"].as_array().unwrap().len(), 14);
    assert_eq!(centre["areas"].as_array().unwrap().len(), 14);
    // A corner is unbounded: null volume.
    assert!(cells[0]["volume"].is_null());
}

#[test]
fn planar_cells_from_the_command_line() {
    let mut text = String::new();
    for p in vorocage::lattice::square_grid(4, 1.0) {
        text.push_str(&format!("{} {}\n", p[0], p[1]));
    }
    let path = temp_file("square.txt", &text);
    let (ok, out, err) = vorocage(&["voronoi", path.to_str().unwrap(), "--dim", "2"]);
    assert!(ok, "{err}");
    assert!(
        out.lines()
            .any(|l| l.starts_with("5 1.0") && l.ends_with(" 4")),
        "{out}"
    );
    assert!(out.lines().any(|l| l == "0 inf 2"), "{out}");
    // In a periodic square of side 4 every cell is a unit square.
    let (ok, out, err) = vorocage(&[
        "voronoi",
        path.to_str().unwrap(),
        "--dim",
        "2",
        "--box",
        "4",
    ]);
    assert!(ok, "{err}");
    assert!(out.starts_with("# vorocage voronoi: 16 cells"), "{out}");
    let rows: Vec<&str> = out.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows.len(), 16);
    assert!(
        rows.iter()
            .all(|r| r.split(' ').nth(1) == Some("1.0") && r.ends_with(" 4")),
        "{out}"
    );
    let (ok, _, err) = vorocage(&[
        "voronoi",
        path.to_str().unwrap(),
        "--dim",
        "2",
        "--box",
        "4",
        "4",
        "4",
    ]);
    assert!(!ok && err.contains("takes one side or two"), "{err}");
}

#[test]
fn malformed_line_is_named() {
    let path = temp_file("bad.txt", "0 0 0\n1 0 0\n0 1 0 oops\n0 0 1\n");
    let (ok, _, err) = vorocage(&["voronoi", path.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("bad.txt:3: expected 3 coordinates, found 4: \"0 1 0 oops\""),
        "{err}"
    );
}

/// Duplicates are named by their lines and the file's own text, also when
/// they meet only through the periodic box (not by a ghost image's place).
#[test]
fn duplicate_points_are_named() {
    let path = temp_file("dup.txt", "# five\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0\n");
    let (ok, _, err) = vorocage(&["voronoi", path.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("line 3 (\"1 0 0\") and line 6 (\"1 0 0\") are the same point"),
        "{err}"
    );
    let path = temp_file(
        "wrapped.txt",
        "0.1 0.1 0.1\n0.5 0.5 0.1\n0.5 0.1 0.5\n0.1 0.5 0.5\n1.1 1.1 -0.9\n",
    );
    let (ok, _, err) = vorocage(&["voronoi", path.to_str().unwrap(), "--box", "1"]);
    assert!(!ok);
    assert!(
        err.contains("line 1 (\"0.1 0.1 0.1\") and line 5 (\"1.1 1.1 -0.9\") are the same point in the periodic box"),
        "{err}"
    );
    // Disks too, and in a tilted box the image through the tilt.
    let path = temp_file("tilted.txt", "0 0\n1 0\n0 1\n1 1\n0.5 2\n");
    let (ok, _, err) = vorocage(&[
        "voronoi",
        path.to_str().unwrap(),
        "--dim",
        "2",
        "--box",
        "2",
        "2",
        "--tilt",
        "0.5",
    ]);
    assert!(
        !ok && err.contains(
            "line 1 (\"0 0\") and line 5 (\"0.5 2\") are the same point in the periodic box"
        ),
        "{err}"
    );
    let path = temp_file("dup2.txt", "0 0\n1 0\n0 1\n# again\n1 0\n");
    let (ok, _, err) = vorocage(&["voronoi", path.to_str().unwrap(), "--dim", "2"]);
    assert!(
        !ok && err.contains("line 2 (\"1 0\") and line 5 (\"1 0\") are the same point"),
        "{err}"
    );
}

/// A bad box is blamed on the box, not on a point.
#[test]
fn bad_boxes_are_named() {
    let path = temp_file(
        "box.txt",
        "0.1 0.1 0.1\n0.5 0.5 0.1\n0.5 0.1 0.5\n0.1 0.5 0.5\n",
    );
    let file = path.to_str().unwrap();
    let (ok, _, err) = vorocage(&["voronoi", file, "--box", "-1"]);
    assert!(
        !ok && err.contains("--box: sides must be finite and positive, got -1"),
        "{err}"
    );
    let (ok, _, err) = vorocage(&["voronoi", file, "--box", "1e-300"]);
    assert!(
        !ok && err.contains("box side 1e-300 is outside [2^-142, 2^196]"),
        "{err}"
    );
    let (ok, _, err) = vorocage(&["voronoi", file, "--box", "0.1"]);
    assert!(
        ok && err.contains("3 of 4 points lie more than a box side outside"),
        "{err}"
    );
}

/// A closed output pipe ends the program quietly, as Unix tools do: no
/// message, and success or the default death by SIGPIPE (what `yes` or
/// `seq` do under `| head`), never a panic.
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_vorocage"))
        .args(["generate", "uniform", "--n", "300000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 64];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(err.is_empty(), "{err}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert!(
            status.success() || status.signal() == Some(13),
            "{status:?}"
        );
    }
}

/// An output that cannot be written is refused before the work starts:
/// the work (a packing of 5000 spheres, 20 s or more here; an MCM ensemble
/// of 1000 clusters, minutes) would come first otherwise, so the refusal's
/// promptness (a bound far from both) is what shows it.
#[test]
fn a_bad_output_path_fails_before_the_work() {
    for args in [
        vec!["packing", "--n", "5000", "--out", "missing/p.json"],
        vec!["ensemble", "--method", "mcm", "--out", "missing/e.json"],
        vec!["generate", "uniform", "--out", "missing/u.txt"],
    ] {
        let start = std::time::Instant::now();
        let (ok, out, err) = vorocage(&args);
        assert!(!ok, "{args:?}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(
            err.contains("the folder missing does not exist"),
            "{args:?}: {err}"
        );
        assert!(
            start.elapsed().as_secs_f64() < 5.0,
            "{args:?} started the work"
        );
    }
}

#[test]
fn verify_passes() {
    // From a directory without validation/bin: the built-in checks only (the
    // cross-checks have their own test).
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vorocage"))
        .arg("verify")
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains(" passed, 0 failed"));
    assert!(text.contains("skipped: cross-checks"), "{text}");
}

/// Enough points to be cut into parts: the table is the same on one thread
/// and on two, with a row per point.
#[test]
fn voronoi_by_parts_is_the_same_on_any_number_of_threads() {
    let dir = common::fresh_dir("parts");
    let n = vorocage::voronoi::tuning::PARTS_FROM + 5000;
    let points = dir.join("u.txt");
    let (ok, _, err) = vorocage(&[
        "generate",
        "uniform",
        "--n",
        &n.to_string(),
        "--out",
        points.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let run = |threads: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_vorocage"))
            .env("RAYON_NUM_THREADS", threads)
            .args(["voronoi", points.to_str().unwrap(), "--format", "table"])
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let one = run("1");
    assert_eq!(one, run("2"));
    let rows = one.lines().filter(|l| !l.starts_with('#')).count();
    assert_eq!(rows, n);
}

/// `--box` takes three sides: a simple cubic block of spacing 1 in a 2 x 2 x 4
/// box has cells of volume 2; two sides are refused.
#[test]
fn voronoi_takes_a_rectangular_box() {
    let mut text = String::new();
    for k in 0..8 {
        let p = [k & 1, (k >> 1) & 1, (k >> 2) & 1].map(|c| c as f64 + 0.5);
        text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    let path = temp_file("sc-rect.txt", &text);
    let file = path.to_str().unwrap();
    let (ok, out, err) = vorocage(&["voronoi", file, "--box", "2", "2", "4"]);
    assert!(ok, "{err}");
    assert!(out.contains("periodic box 2 x 2 x 4"), "{out}");
    for row in out.lines().filter(|l| !l.starts_with('#')) {
        let v: f64 = row.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!((v - 2.0).abs() < 1e-12, "{row}");
    }
    let (ok, _, err) = vorocage(&["voronoi", file, "--box", "2", "2"]);
    assert!(!ok);
    assert!(err.contains("--box takes one side or three"), "{err}");
}

/// Four blocks of a job array, joined, are the file of one run, byte for
/// byte: free and periodic, on random points and on a lattice (cospherical
/// everywhere, the cuts on planes of points). Blocks given in another
/// order are joined the same; a missing or repeated block is refused.
#[test]
fn blocks_join_into_the_file_of_one_run() {
    let mut random = String::new();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 10.0
    };
    for _ in 0..3000 {
        random.push_str(&format!("{} {} {}\n", next(), next(), next()));
    }
    let mut lattice = String::new();
    for p in vorocage::lattice::Cubic::FaceCentred.block(6, 1.0) {
        lattice.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    for (name, text, periodic) in [
        ("random", &random, None),
        ("random", &random, Some("10")),
        ("fcc", &lattice, None),
        ("fcc", &lattice, Some("6")),
    ] {
        let input = temp_file(&format!("{name}.txt"), text);
        let input = input.to_str().unwrap();
        let mut args = vec!["voronoi", input, "--format", "table"];
        if let Some(side) = periodic {
            args.extend(["--box", side]);
        }
        let (ok, whole, err) = vorocage(&args);
        assert!(ok, "{err}");
        let mut blocks = Vec::new();
        for k in 1..=4 {
            let block = format!("{k}/4");
            let path = temp_file(&format!("{name}-{k}-{periodic:?}.txt"), "");
            let mut a = args.clone();
            a.extend(["--block", &block, "--out", path.to_str().unwrap()]);
            let (ok, _, err) = vorocage(&a);
            assert!(ok, "{err}");
            blocks.push(path.to_str().unwrap().to_string());
        }
        // Text rows count the neighbours they no longer keep: the table's
        // rows cut after the count, whole and block by block.
        let cut = |table: &str| -> Vec<String> {
            let rows = table.lines().filter(|l| !l.starts_with('#'));
            rows.map(|l| l.split(' ').take(3).collect::<Vec<_>>().join(" "))
                .collect()
        };
        let text_rows = |text: &str| -> Vec<String> {
            let rows = text.lines().filter(|l| !l.starts_with('#'));
            rows.map(String::from).collect()
        };
        let mut text_args = args.clone();
        text_args[3] = "text";
        let (ok, text, err) = vorocage(&text_args);
        assert!(ok, "{err}");
        assert_eq!(text_rows(&text), cut(&whole), "{name} {periodic:?}");
        let mut block = text_args.clone();
        block.extend(["--block", "2/4"]);
        let (ok, text, err) = vorocage(&block);
        assert!(ok, "{err}");
        let table = std::fs::read_to_string(&blocks[1]).unwrap();
        assert_eq!(text_rows(&text), cut(&table), "{name} {periodic:?}");
        let given = [&blocks[2], &blocks[0], &blocks[3], &blocks[1]];
        let mut merge = vec!["merge-cells"];
        merge.extend(given.iter().map(|b| b.as_str()));
        let (ok, joined, err) = vorocage(&merge);
        assert!(ok, "{err}");
        assert!(
            joined == whole,
            "{name} {periodic:?}: the joined blocks differ"
        );
        let (ok, _, err) = vorocage(&["merge-cells", &blocks[0], &blocks[1], &blocks[3]]);
        assert!(!ok && err.contains("missing of the 4 blocks: 3"), "{err}");
        let (ok, _, err) = vorocage(&[
            "merge-cells",
            &blocks[0],
            &blocks[1],
            &blocks[1],
            &blocks[3],
        ]);
        assert!(!ok && err.contains("both block 2 of 4"), "{err}");
    }
    // Streamed: the same rows, part by part.
    let input = temp_file("random.txt", &random);
    let (_, whole, _) = vorocage(&["voronoi", input.to_str().unwrap(), "--format", "table"]);
    let (ok, streamed, err) = vorocage(&[
        "voronoi",
        input.to_str().unwrap(),
        "--format",
        "table",
        "--stream",
    ]);
    assert!(ok, "{err}");
    let rows = |text: &str| {
        let mut rows: Vec<String> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(String::from)
            .collect();
        rows.sort_by_key(|r| r.split(' ').next().unwrap().parse::<usize>().unwrap());
        rows
    };
    assert_eq!(rows(&streamed), rows(&whole));
}

/// A triclinic box (`--box` with `--tilt XY XZ YZ`): the cells fill its
/// volume; zero tilts give the orthorhombic box's cells; a wrong number of
/// tilts is refused.
#[test]
fn tilted_boxes_are_filled_by_their_cells() {
    let text: String = (0..300)
        .map(|k| {
            let t = k as f64;
            format!(
                "{} {} {}\n",
                (t * 0.618_034).fract() * 4.0,
                (t * 0.414_214).fract() * 3.0,
                (t * 0.732_051).fract() * 5.0
            )
        })
        .collect();
    let path = temp_file("tilted3.txt", &text);
    let file = path.to_str().unwrap();
    let rows = |out: &str| -> Vec<(f64, usize)> {
        out.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| {
                let w: Vec<&str> = l.split_whitespace().collect();
                (w[1].parse().unwrap(), w[2].parse().unwrap())
            })
            .collect()
    };
    let box_of = ["--box", "4", "3", "5"];
    let mut args = vec!["voronoi", file];
    args.extend(box_of);
    let (ok, plain, err) = vorocage(&args);
    assert!(ok, "{err}");
    let mut untilted = args.clone();
    untilted.extend(["--tilt", "0", "0", "0"]);
    let (ok, zero, err) = vorocage(&untilted);
    assert!(ok, "{err}");
    for ((a, n), (b, m)) in rows(&plain).into_iter().zip(rows(&zero)) {
        assert!((a - b).abs() <= 1e-12 * a && n == m);
    }
    let mut tilted = args.clone();
    tilted.extend(["--tilt", "1.5", "-0.5", "2"]);
    let (ok, out, err) = vorocage(&tilted);
    assert!(ok, "{err}");
    assert!(
        out.starts_with("# vorocage voronoi: 300 cells of")
            && out.contains(
                "periodic triclinic box spanned by (4, 0, 0), (1.5, 3, 0) and (-0.5, 2, 5)"
            )
    );
    let total: f64 = rows(&out).iter().map(|r| r.0).sum();
    assert!((total - 60.0).abs() < 1e-10, "{total}");
    let mut wrong = args.clone();
    wrong.extend(["--tilt", "1.5"]);
    let (ok, _, err) = vorocage(&wrong);
    assert!(
        !ok && err.contains("--tilt takes three tilts in 3D"),
        "{err}"
    );
}

/// A triclinic box read from the file: a LAMMPS dump (BOX BOUNDS xy xz yz,
/// absolute and scaled coordinates) and an extended XYZ Lattice give the
/// cells of the plain columns with --box and --tilt, and analyze the same
/// cells in the tilted box.
#[test]
fn triclinic_boxes_are_read_from_lammps_and_extended_xyz() {
    let (l, t) = ([4.0, 3.0, 5.0], [1.5, -0.5, 1.0]);
    let frac: Vec<[f64; 3]> = (0..120)
        .map(|k| {
            let s = k as f64;
            [
                (s * 0.618_034).fract(),
                (s * 0.414_214).fract(),
                (s * 0.732_051).fract(),
            ]
        })
        .collect();
    let at = |f: &[f64; 3]| {
        [
            f[0] * l[0] + f[1] * t[0] + f[2] * t[1],
            f[1] * l[1] + f[2] * t[2],
            f[2] * l[2],
        ]
    };
    let columns: String = frac
        .iter()
        .map(|f| {
            let p = at(f);
            format!("{} {} {}\n", p[0], p[1], p[2])
        })
        .collect();
    // LAMMPS: the bounds hold the tilted box (xlo_bound = xlo + min(0, xy,
    // xz, xy + xz), ...), here with the box's corner at (1, 2, 3).
    let lo = [1.0, 2.0, 3.0];
    let (xmin, xmax) = (
        [0.0, t[0], t[1], t[0] + t[1]]
            .into_iter()
            .fold(0.0, f64::min),
        [0.0, t[0], t[1], t[0] + t[1]]
            .into_iter()
            .fold(0.0, f64::max),
    );
    let head = format!(
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS xy xz yz pp pp pp\n{} {} {}\n{} {} {}\n{} {} {}\n",
        frac.len(),
        lo[0] + xmin,
        lo[0] + l[0] + xmax,
        t[0],
        lo[1] + t[2].min(0.0),
        lo[1] + l[1] + t[2].max(0.0),
        t[1],
        lo[2],
        lo[2] + l[2],
        t[2]
    );
    let mut absolute = head.clone() + "ITEM: ATOMS id x y z\n";
    let mut scaled = head + "ITEM: ATOMS id xs ys zs\n";
    let mut xyz = format!(
        "{}\nLattice=\"{} 0 0 {} {} 0 {} {} {}\" Properties=species:S:1:pos:R:3 pbc=\"T T T\"\n",
        frac.len(),
        l[0],
        t[0],
        l[1],
        t[1],
        t[2],
        l[2]
    );
    for (k, f) in frac.iter().enumerate() {
        let p = at(f);
        absolute.push_str(&format!(
            "{} {} {} {}\n",
            k + 1,
            p[0] + lo[0],
            p[1] + lo[1],
            p[2] + lo[2]
        ));
        scaled.push_str(&format!("{} {} {} {}\n", k + 1, f[0], f[1], f[2]));
        xyz.push_str(&format!("X {} {} {}\n", p[0], p[1], p[2]));
    }
    let volumes = |args: &[&str]| -> Vec<f64> {
        let (ok, out, err) = vorocage(args);
        assert!(ok, "{err}");
        assert!(out.contains("periodic triclinic box"), "{out}");
        out.lines()
            .filter(|r| !r.starts_with('#'))
            .map(|r| r.split_whitespace().nth(1).unwrap().parse().unwrap())
            .collect()
    };
    let plain = temp_file("tri.txt", &columns);
    let reference = volumes(&[
        "voronoi",
        plain.to_str().unwrap(),
        "--box",
        "4",
        "3",
        "5",
        "--tilt",
        "1.5",
        "-0.5",
        "1",
    ]);
    assert!((reference.iter().sum::<f64>() - 60.0).abs() < 1e-10);
    for (name, text) in [
        ("tri.dump", &absolute),
        ("tri-s.dump", &scaled),
        ("tri.xyz", &xyz),
    ] {
        let path = temp_file(name, text);
        let got = volumes(&["voronoi", path.to_str().unwrap()]);
        for (a, b) in got.iter().zip(&reference) {
            assert!((a - b).abs() <= 1e-9 * b, "{name}: {a} against {b}");
        }
    }
    // analyze takes the tilted box: the same cells, the box in its JSON.
    let path = temp_file("tri-a.dump", &absolute);
    let csv = path.with_extension("csv");
    let json = path.with_extension("json");
    let (ok, _, err) = vorocage(&[
        "analyze",
        path.to_str().unwrap(),
        "--diameter",
        "0.3",
        "--soft",
        "--per-sphere",
        csv.to_str().unwrap(),
        "--out",
        json.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let rows = std::fs::read_to_string(&csv).unwrap();
    let analysed: Vec<f64> = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
        .collect();
    for (a, b) in analysed.iter().zip(&reference) {
        assert!((a - b).abs() <= 1e-9 * b, "{a} against {b}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(
        summary["source"]["tilts"],
        serde_json::json!([1.5, -0.5, 1.0])
    );
    let phi = summary["summary"]["phi_global"].as_f64().unwrap();
    let expected = 120.0 * std::f64::consts::PI / 6.0 * 0.3f64.powi(3) / 60.0;
    assert!((phi - expected).abs() < 1e-12, "{phi} {expected}");
}

/// `voronoi --radii`: Laguerre cells of x y z r columns and of an
/// extended XYZ file's radii, free and periodic; a hidden sphere has volume
/// 0 and no neighbours; bad radii and tilted boxes are refused by name;
/// four columns without --radii point to it.
#[test]
fn laguerre_cells_from_the_command_line() {
    // A sphere of radius 0.5 at the centre of a unit cube of spheres of
    // radius 0.3: its cell is the octahedron |x| + |y| + |z| <= 0.91.
    // The cube's corners as lines `{prefix}x y z r`.
    let corners = |prefix: &str, r: f64| -> String {
        (0..8)
            .map(|k| format!("{prefix}{} {} {} {r}\n", k & 1, (k >> 1) & 1, (k >> 2) & 1))
            .collect()
    };
    let text = format!("# x y z r\n{}0.5 0.5 0.5 0.5\n", corners("", 0.3));
    let path = temp_file("cube.xyzr", &text);
    let file = path.to_str().unwrap();
    let (ok, out, err) = vorocage(&["voronoi", file, "--radii"]);
    assert!(ok, "{err}");
    assert!(
        out.starts_with("# vorocage voronoi: 9 Laguerre cells of"),
        "{out}"
    );
    let centre: Vec<&str> = out.lines().last().unwrap().split_whitespace().collect();
    let volume: f64 = centre[1].parse().unwrap();
    assert!(
        (volume - 4.0 / 3.0 * 0.91f64.powi(3)).abs() < 1e-14,
        "{volume}"
    );
    assert_eq!(centre[2], "8");
    let (ok, json, err) = vorocage(&["voronoi", file, "--radii", "--format", "json"]);
    assert!(ok, "{err}");
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(json["kind"], "laguerre");
    assert_eq!(json["cells"].as_array().unwrap().len(), 9);

    // The centre made small among large corners, from an extended XYZ
    // file's radii: hidden.
    let xyz = format!(
        "9\nProperties=species:S:1:pos:R:3:radius:R:1\n{}Si 0.5 0.5 0.5 0\n",
        corners("Si ", 0.9)
    );
    let path = temp_file("hidden.xyz", &xyz);
    let (ok, out, err) = vorocage(&[
        "voronoi",
        path.to_str().unwrap(),
        "--radii",
        "--format",
        "table",
    ]);
    assert!(ok, "{err}");
    assert_eq!(out.lines().last().unwrap(), "8 0.0 0");

    let path = temp_file(
        "negative.txt",
        &text.replace("0.5 0.5 0.5 0.5", "0.5 0.5 0.5 -1"),
    );
    let (ok, _, err) = vorocage(&["voronoi", path.to_str().unwrap(), "--radii"]);
    assert!(!ok);
    assert!(
        err.contains("line 10 (\"0.5 0.5 0.5 -1\")") && err.contains("radius -1"),
        "{err}"
    );
    // Periodic: the cells fill the box.
    let (ok, out, err) = vorocage(&["voronoi", file, "--radii", "--box", "2"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("Laguerre cells") && out.contains("periodic cube of side 2"),
        "{out}"
    );
    let total: f64 = out
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap())
        .sum();
    assert!((total - 8.0).abs() < 1e-12, "{total}");
    // Tilted: the cells fill the box too; zero tilts give the same cells.
    let tilted = |t: [&'static str; 3]| {
        let (ok, out, err) = vorocage(&[
            "voronoi", file, "--radii", "--box", "2", "--tilt", t[0], t[1], t[2],
        ]);
        assert!(ok, "{err}");
        out
    };
    let sheared = tilted(["0.7", "-0.3", "0.4"]);
    assert!(
        sheared.contains("Laguerre cells") && sheared.contains("triclinic"),
        "{sheared}"
    );
    let volumes = |out: &str| -> Vec<f64> {
        out.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap())
            .collect()
    };
    let total: f64 = volumes(&sheared).iter().sum();
    assert!((total - 8.0).abs() < 1e-12, "{total}");
    for (a, b) in volumes(&tilted(["0", "0", "0"])).iter().zip(volumes(&out)) {
        assert!((a - b).abs() <= 1e-12 * b.max(1e-300), "{a} {b}");
    }
    let (ok, _, err) = vorocage(&["voronoi", file]);
    assert!(
        !ok && err.contains("--radii gives their Laguerre cells"),
        "{err}"
    );
}

/// `generate --radii MEDIAN:SIGMA` writes spheres `x y z r` with the
/// points of the plain family and log-normal radii, which `voronoi --radii`
/// reads; a malformed spec is refused with its text.
#[test]
fn generated_spheres_have_log_normal_radii() {
    let args = ["generate", "uniform", "--n", "4000", "--side", "15.87"];
    let (ok, plain, err) = vorocage(&args);
    assert!(ok, "{err}");
    let (ok, sphere_text, err) = vorocage(&[&args[..], &["--radii", "0.3:0.2"]].concat());
    assert!(ok, "{err}");
    let rows = |text: &str| -> Vec<Vec<f64>> {
        text.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    let (plain, spheres) = (rows(&plain), rows(&sphere_text));
    assert_eq!(plain.len(), 4000);
    assert!(plain
        .iter()
        .zip(&spheres)
        .all(|(p, s)| s.len() == 4 && p[..] == s[..3]));
    let logs: Vec<f64> = spheres.iter().map(|s| (s[3] / 0.3).ln()).collect();
    let mean = logs.iter().sum::<f64>() / logs.len() as f64;
    let sd = (logs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / logs.len() as f64).sqrt();
    assert!(mean.abs() < 0.02 && (sd - 0.2).abs() < 0.01, "{mean} {sd}");
    let file = temp_file("lognormal-spheres.txt", &sphere_text);
    let (ok, cells, err) = vorocage(&["voronoi", file.to_str().unwrap(), "--radii"]);
    assert!(ok, "{err}");
    assert!(cells.contains("4000 Laguerre cells"), "{cells}");
    let (ok, _, err) = vorocage(&["generate", "uniform", "--radii", "0.3"]);
    assert!(
        !ok && err.contains("MEDIAN:SIGMA") && err.contains("\"0.3\""),
        "{err}"
    );
}
