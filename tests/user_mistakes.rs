//! Ordinary mistakes a user makes, each named after what it guards: two
//! runs on one output, files that are not text, boxes too small or too
//! large for what is asked of them.

mod common;

use common::{fresh_dir, vorocage_in};
use std::path::Path;

fn run(dir: &Path, args: &[&str]) -> (bool, String, String) {
    vorocage_in(dir, args)
}

/// The log's records without its header, sorted (their order follows the
/// threads).
fn records(log: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(log).unwrap();
    let mut lines: Vec<String> = text.lines().skip(1).map(String::from).collect();
    lines.sort();
    lines
}

#[test]
fn two_runs_on_one_output_leave_a_usable_log() {
    let dir = fresh_dir("two-runs");
    let args = ["ensemble", "--method", "park", "--clusters", "400"];
    let spawn = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_vorocage"))
            .current_dir(&dir)
            .args(args)
            .args(["--out", "e.json"])
            .output()
            .unwrap()
    };
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(spawn);
        let b = s.spawn(spawn);
        (a.join().unwrap(), b.join().unwrap())
    });
    // One of them ran; the other (unless the first had finished before it
    // started) was refused naming the holder.
    let refused: Vec<String> = [&a, &b]
        .iter()
        .filter(|o| !o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
        .collect();
    assert!(refused.len() <= 1);
    for e in &refused {
        assert!(
            e.contains("being written by another vorocage run (pid "),
            "{e}"
        );
        assert!(e.contains("--wait"), "{e}");
    }
    assert_eq!(records(&dir.join("e.jsonl")).len(), 400);
    let (ok, _, err) = run(&dir, &["merge", "e.jsonl", "--out", "m.json"]);
    assert!(ok, "{err}");
    let (ok, _, err) = run(&dir, &[&args[..], &["--out", "e.json"]].concat());
    assert!(ok, "{err}");
    assert!(
        err.contains("resuming: 400 of 400 clusters reused"),
        "{err}"
    );
    assert!(!dir.join("e.jsonl.lock").exists());
}

#[test]
fn a_log_written_twice_is_read_once_with_a_warning() {
    let dir = fresh_dir("written-twice");
    let args = ["ensemble", "--method", "cage", "--clusters", "20"];
    let (ok, _, err) = run(&dir, &[&args[..], &["--out", "e.json"]].concat());
    assert!(ok, "{err}");
    let fresh = std::fs::read(dir.join("e.json")).unwrap();
    // Every record appended a second time, as two unlocked runs did.
    let text = std::fs::read_to_string(dir.join("e.jsonl")).unwrap();
    let body: String = text.lines().skip(1).map(|l| format!("{l}\n")).collect();
    std::fs::write(dir.join("e.jsonl"), format!("{text}{body}")).unwrap();
    let (ok, _, err) = run(&dir, &[&args[..], &["--out", "e.json"]].concat());
    assert!(ok, "{err}");
    assert!(err.contains("20 cluster records appeared twice"), "{err}");
    assert_eq!(std::fs::read(dir.join("e.json")).unwrap(), fresh);
    let (ok, _, err) = run(&dir, &["merge", "e.jsonl", "--out", "m.json"]);
    assert!(ok && err.contains("appeared twice"), "{err}");
    // A record that differs from its first copy is still refused.
    let first = text.lines().nth(1).unwrap();
    let changed = first.replacen("\"spheres\":", "\"spheres\":1", 1);
    assert_ne!(changed, first);
    std::fs::write(dir.join("e.jsonl"), format!("{text}{changed}\n")).unwrap();
    let (ok, _, err) = run(&dir, &["merge", "e.jsonl", "--out", "m.json"]);
    assert!(
        !ok && err.contains("appears twice, with different results"),
        "{err}"
    );
}

#[test]
fn ensembles_grow_to_more_clusters_as_a_fresh_run_would() {
    let dir = fresh_dir("grow");
    let base = ["ensemble", "--method", "park", "--seed", "3"];
    fn with<'a>(base: &[&'a str], n: &'a str, out: &'a str) -> Vec<&'a str> {
        [base, &["--clusters", n, "--out", out]].concat()
    }
    assert!(run(&dir, &with(&base, "50", "g.json")).0);
    let (ok, _, err) = run(&dir, &with(&base, "60", "g.json"));
    assert!(ok, "{err}");
    assert!(err.contains("resuming: 50 of 60 clusters reused"), "{err}");
    assert!(run(&dir, &with(&base, "60", "fresh.json")).0);
    assert_eq!(
        std::fs::read(dir.join("g.json")).unwrap(),
        std::fs::read(dir.join("fresh.json")).unwrap()
    );
    assert_eq!(
        records(&dir.join("g.jsonl")),
        records(&dir.join("fresh.jsonl"))
    );
    // Fewer clusters use the log's first ones.
    assert!(run(&dir, &with(&base, "30", "fresh30.json")).0);
    let (ok, _, err) = run(&dir, &with(&base, "30", "g.json"));
    assert!(ok, "{err}");
    assert_eq!(
        std::fs::read(dir.join("g.json")).unwrap(),
        std::fs::read(dir.join("fresh30.json")).unwrap()
    );
    // Another parameter is still another run, with both remedies.
    let (ok, _, err) = run(
        &dir,
        &[
            &base[..],
            &["--clusters", "60", "--shells", "2", "--out", "g.json"],
        ]
        .concat(),
    );
    assert!(!ok);
    assert!(
        err.contains("delete the log") && err.contains("another output"),
        "{err}"
    );
}

/// A sparse gigabyte of NUL bytes, as `truncate -s 1G` makes.
fn zeros(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("z.txt");
    std::fs::File::create(&path)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    path
}

#[test]
fn binary_input_is_refused_at_once_by_every_reader() {
    let dir = fresh_dir("binary");
    zeros(&dir);
    let refusals = [
        vec!["voronoi", "z.txt"],
        vec!["voronoi", "z.txt", "--stream"],
        vec!["analyze", "z.txt", "--diameter", "1"],
        vec!["merge", "z.txt", "--out", "m.json"],
        vec!["merge-cells", "z.txt"],
        vec!["packing", "--diameters", "z.txt"],
    ];
    for args in refusals {
        let (ok, out, err) = run(&dir, &args);
        assert!(!ok, "{args:?}");
        assert!(err.contains("z.txt"), "{args:?}: {err}");
        assert!(
            err.contains("binary data (NUL byte at offset 0)"),
            "{args:?}: {err}"
        );
        assert!(err.len() < 400 && out.len() < 400, "{args:?}: {err}");
    }
}

#[test]
fn quotes_of_the_input_are_cut_short() {
    let dir = fresh_dir("long-quote");
    let long = format!("1 2 {}\n", "3".repeat(5000));
    std::fs::write(dir.join("long.txt"), format!("1 2 3\n{long}x y z\n")).unwrap();
    let (ok, _, err) = run(&dir, &["voronoi", "long.txt"]);
    assert!(!ok);
    assert!(err.contains("long.txt:2:") && err.len() < 400, "{err}");
    let line = "9 ".repeat(3000);
    std::fs::write(dir.join("wide.txt"), format!("1 2 3\n{line}\n")).unwrap();
    let (ok, _, err) = run(&dir, &["voronoi", "wide.txt"]);
    assert!(
        !ok && err.contains("wide.txt:2:") && err.contains("(6000 bytes)"),
        "{err}"
    );
    assert!(err.len() < 400, "{err}");
}

#[test]
fn boxes_out_of_the_exact_range_are_refused_before_any_work() {
    let dir = fresh_dir("tiny-box");
    std::fs::write(dir.join("b.txt"), "0 0 0\n1 0 0\n0 1 0\n0 0 1\n").unwrap();
    for side in ["1e-300", "1e-150", "1e70"] {
        let (ok, _, err) = run(&dir, &["voronoi", "b.txt", "--box", side]);
        assert!(!ok, "{side}");
        assert!(
            err.contains("box") && err.contains("exact"),
            "{side}: {err}"
        );
    }
}

/// An fcc packing as packing-generation writes it: binary records with the
/// diameters it started from (here 1, where the spheres touch at sqrt 2),
/// the box in `generation.conf` and the final density in `packing.nfo`.
fn packing_generation_files(dir: &Path, with_info: bool) {
    let a = 2.0;
    let mut bytes = Vec::new();
    for p in vorocage::lattice::Cubic::FaceCentred.block(4, a) {
        for x in [p[0], p[1], p[2], 1.0] {
            bytes.extend_from_slice(&f64::to_le_bytes(x));
        }
    }
    std::fs::write(dir.join("packing.xyzd"), bytes).unwrap();
    std::fs::write(
        dir.join("generation.conf"),
        "Particles count: 256\nPacking size: 8 8 8\n",
    )
    .unwrap();
    let fcc = std::f64::consts::PI / (3.0 * 2f64.sqrt());
    let theoretical = 1.0 - 256.0 * std::f64::consts::PI / 6.0 / 512.0;
    if with_info {
        let info = format!(
            "N: 256\n Dimensions: 8 8 8\n Theoretical Porosity: {theoretical}\nFinal Porosity: {} (Tolerance: 1.000100)\n",
            1.0 - fcc
        );
        std::fs::write(dir.join("packing.nfo"), info).unwrap();
    }
}

fn contacts_of(dir: &Path) -> (f64, String) {
    let (ok, _, err) = run(dir, &["analyze", "packing.xyzd", "--out", "a.json"]);
    assert!(ok, "{err}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("a.json")).unwrap()).unwrap();
    (
        doc["summary"]["all"]["contacts"]["mean"].as_f64().unwrap(),
        err,
    )
}

#[test]
fn packing_generation_diameters_are_scaled_by_its_packing_nfo() {
    let dir = fresh_dir("packing-nfo");
    packing_generation_files(&dir, true);
    let (z, err) = contacts_of(&dir);
    assert_eq!(z, 12.0, "{err}");
    assert!(
        err.contains("diameters scaled by 1.414214") && err.contains("packing.nfo"),
        "{err}"
    );
    // Without it the spheres do not touch, and the warning says why.
    std::fs::remove_file(dir.join("packing.nfo")).unwrap();
    let (z, err) = contacts_of(&dir);
    assert_eq!(z, 0.0);
    assert!(
        err.contains("no two spheres are within 1e-4 diameters of touching"),
        "{err}"
    );
}

#[test]
fn boxes_too_small_for_their_spheres_are_refused_not_miscounted() {
    let dir = fresh_dir("small-box");
    std::fs::write(dir.join("one.txt"), "0.5 0.5 0.5\n").unwrap();
    let (ok, _, err) = run(
        &dir,
        &["analyze", "one.txt", "--box", "1", "--diameter", "0.1"],
    );
    assert!(
        !ok && err.contains("its own image or two images of one neighbour"),
        "{err}"
    );
    let lattice = |cells: usize| -> String {
        vorocage::lattice::Cubic::Simple
            .block(cells, 1.0)
            .iter()
            .map(|p| format!("{} {} {}\n", p[0], p[1], p[2]))
            .collect()
    };
    std::fs::write(dir.join("sc2.txt"), lattice(2)).unwrap();
    let (ok, _, err) = run(
        &dir,
        &["analyze", "sc2.txt", "--box", "2", "--diameter", "1"],
    );
    assert!(
        !ok && err.contains("smallest width 2 is not more than twice the reach"),
        "{err}"
    );
    // Three cells a side are enough: the right numbers.
    std::fs::write(dir.join("sc3.txt"), lattice(3)).unwrap();
    let args = [
        "analyze",
        "sc3.txt",
        "--box",
        "3",
        "--diameter",
        "1",
        "--out",
        "a.json",
    ];
    let (ok, _, err) = run(&dir, &args);
    assert!(ok, "{err}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("a.json")).unwrap()).unwrap();
    assert_eq!(
        doc["summary"]["all"]["contacts"]["mean"].as_f64(),
        Some(6.0)
    );
    let q4 = doc["summary"]["all"]["q4"]["mean"].as_f64().unwrap();
    assert!((q4 - 0.76376).abs() < 1e-5, "{q4}");
}

#[test]
fn usage_errors_exit_2_and_input_errors_1() {
    let dir = fresh_dir("exit-codes");
    std::fs::write(dir.join("b.txt"), "0 0 0\n1 0 0\n0 1 0\n0 0 1\n").unwrap();
    let code = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_vorocage"))
            .current_dir(&dir)
            .args(args)
            .output()
            .unwrap()
            .status
            .code()
    };
    assert_eq!(code(&["voronoi", "b.txt", "--box", "1", "1"]), Some(2));
    assert_eq!(code(&["voronoi", "b.txt", "--no-such-flag"]), Some(2));
    assert_eq!(code(&["voronoi", "missing.txt"]), Some(1));
    assert_eq!(code(&["voronoi", "b.txt", "--box", "1e-300"]), Some(1));
    let (_, help, _) = run(&dir, &["--help"]);
    assert!(help.contains("Exit codes: 0 done, 1 an input or the work failed, 2 wrong arguments."));
}

#[test]
fn a_failed_report_leaves_no_folder_and_creates_no_parents() {
    let dir = fresh_dir("report-folder");
    std::fs::write(dir.join("bad.json"), "{\"a\": 1}\n").unwrap();
    let (ok, _, err) = run(&dir, &["report", "--from", "bad.json", "--out", "r"]);
    assert!(
        !ok && err.contains("bad.json: neither an ensemble result"),
        "{err}"
    );
    assert!(!dir.join("r").exists());
    let (ok, _, err) = run(&dir, &["report", "--out", "a/b/c"]);
    assert!(
        !ok && err.contains("the folder a/b does not exist"),
        "{err}"
    );
    assert!(!dir.join("a").exists());
}

#[test]
fn a_log_given_to_the_report_is_named_as_one() {
    let dir = fresh_dir("report-log");
    let (ok, _, err) = run(
        &dir,
        &[
            "ensemble",
            "--method",
            "cage",
            "--clusters",
            "2",
            "--out",
            "e.json",
        ],
    );
    assert!(ok, "{err}");
    let (ok, _, err) = run(&dir, &["report", "--from", "e.jsonl", "--out", "r"]);
    assert!(!ok, "{err}");
    assert!(
        err.contains("e.jsonl: an ensemble's log, not its result: merge it first"),
        "{err}"
    );
}

#[test]
fn two_reports_on_one_folder_are_refused() {
    let dir = fresh_dir("report-lock");
    std::fs::create_dir(dir.join("r")).unwrap();
    let held = vorocage::io::lock::OutputLock::acquire(&dir.join("r/report.md"), false).unwrap();
    let (ok, _, err) = run(&dir, &["report", "--out", "r", "--clusters", "2"]);
    assert!(!ok, "{err}");
    assert!(
        err.contains("being written by another vorocage run (pid "),
        "{err}"
    );
    drop(held);
    assert_eq!(std::fs::read_dir(dir.join("r")).unwrap().count(), 0);
}

#[test]
fn generated_files_read_as_text() {
    let dir = fresh_dir("generate-text");
    let (ok, text, err) = run(&dir, &["generate", "uniform", "--n", "3"]);
    assert!(ok, "{err}");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("# vorocage generate uniform, n 3, side 1, seed 1")
    );
    for line in lines {
        for word in line.split(' ') {
            assert!(!word.contains('e'), "{line}");
            assert!(word.parse::<f64>().is_ok(), "{line}");
        }
    }
}

#[test]
fn every_help_shows_defaults_one_way_and_an_example() {
    let dir = fresh_dir("help-texts");
    for command in [
        "voronoi",
        "verify",
        "ensemble",
        "packing",
        "analyze",
        "report",
        "merge",
        "merge-cells",
        "generate",
    ] {
        let (ok, help, err) = run(&dir, &[command, "--help"]);
        assert!(ok, "{err}");
        assert!(!help.contains("(default"), "{command}: {help}");
        assert!(!help.contains("Default:"), "{command}: {help}");
        assert!(help.contains("Example: vorocage "), "{command}: {help}");
    }
    let (_, help, _) = run(&dir, &["ensemble", "--help"]);
    assert!(!help.contains("fixed central"), "{help}");
}

#[test]
fn one_of_a_thing_is_singular() {
    let dir = fresh_dir("singular");
    std::fs::write(dir.join("one.txt"), "0.5 0.5 0.5\n").unwrap();
    let (ok, text, err) = run(&dir, &["voronoi", "one.txt", "--box", "1"]);
    assert!(ok, "{err}");
    assert!(
        text.starts_with("# vorocage voronoi: 1 cell of one.txt"),
        "{text}"
    );
    let args = [
        "ensemble",
        "--method",
        "cage",
        "--clusters",
        "1",
        "--out",
        "e.json",
    ];
    let (ok, text, err) = run(&dir, &args);
    assert!(ok, "{err}");
    assert!(text.contains("\n1 cluster in "), "{text}");
}

#[test]
fn costly_requests_are_said_before_they_start() {
    let dir = fresh_dir("costly");
    let args = [
        "ensemble",
        "--method",
        "cage",
        "--clusters",
        "1",
        "--bootstrap",
        "0",
    ];
    let (ok, _, err) = run(
        &dir,
        &[&args[..], &["--shells", "16", "--out", "a.json"]].concat(),
    );
    assert!(ok, "{err}");
    assert!(
        err.contains("warning: each cluster is expected to hold about 105 times the spheres"),
        "{err}"
    );
    let (ok, _, err) = run(
        &dir,
        &[&args[..], &["--shells", "4", "--out", "b.json"]].concat(),
    );
    assert!(ok && !err.contains("warning"), "{err}");
}

#[test]
fn naive_predicates_that_contradict_themselves_end_in_an_error_not_a_panic() {
    let dir = fresh_dir("naive");
    let (ok, _, err) = run(&dir, &["generate", "sc", "--cells", "3", "--out", "sc.txt"]);
    assert!(ok, "{err}");
    let (ok, _, err) = run(&dir, &["voronoi", "sc.txt", "--naive-predicates"]);
    assert!(!ok);
    assert!(
        err.contains("predicates' answers contradict one another"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}
