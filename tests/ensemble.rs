//! `vorocage ensemble` and `vorocage merge` as a user runs them: results are
//! the same on any number of threads, after an interruption, and from
//! merged shards; bad arguments are refused.

mod common;

use common::{fresh_dir, vorocage_in as vorocage};
use std::path::Path;
use std::process::{Command, Stdio};

fn run_ok(dir: &Path, args: &[&str]) -> String {
    let (ok, out, err) = vorocage(dir, args);
    assert!(ok, "vorocage {args:?} failed: {err}");
    out
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

const PARK: [&str; 8] = [
    "ensemble",
    "--method",
    "park",
    "--clusters",
    "60",
    "--seed",
    "9",
    "--shells",
];

#[test]
fn one_and_two_threads_give_identical_results() {
    let dir = fresh_dir("ensemble-threads");
    for (threads, out) in [("1", "one.json"), ("2", "two.json")] {
        let mut args = PARK.to_vec();
        args.extend(["2", "--threads", threads, "--out", out]);
        run_ok(&dir, &args);
    }
    assert_eq!(read(&dir, "one.json"), read(&dir, "two.json"));
    // The logs hold the same records, in whatever order they finished.
    let sorted = |name: &str| {
        let mut lines: Vec<String> = read(&dir, name).lines().map(String::from).collect();
        lines.sort();
        lines
    };
    assert_eq!(sorted("one.jsonl"), sorted("two.jsonl"));
    assert_eq!(sorted("one.jsonl").len(), 61, "a header and 60 records");
}

#[test]
fn a_torn_log_resumes_to_the_same_result() {
    let dir = fresh_dir("ensemble-torn");
    let mut args = PARK.to_vec();
    args.extend(["2", "--out", "full.json"]);
    let table = run_ok(&dir, &args);
    assert!(table.contains("Nc, Phi_c"), "{table}");
    // Keep the header, 25 records and half of the next line, as an
    // interruption would leave them.
    let log = read(&dir, "full.jsonl");
    let lines: Vec<&str> = log.lines().collect();
    let mut torn: String = lines[..26].iter().map(|l| format!("{l}\n")).collect();
    torn.push_str(&lines[26][..lines[26].len() / 2]);
    std::fs::write(dir.join("torn.jsonl"), torn).unwrap();
    let mut args = PARK.to_vec();
    args.extend(["2", "--out", "torn.json"]);
    run_ok(&dir, &args);
    assert_eq!(read(&dir, "full.json"), read(&dir, "torn.json"));
    assert_eq!(read(&dir, "torn.jsonl").lines().count(), 61);
}

/// A rerun says how many clusters it reused; a log of another results
/// generation is refused with the way to start afresh.
#[test]
fn reuse_is_reported_and_stale_logs_refused() {
    let dir = fresh_dir("ensemble-reuse");
    let mut args = PARK.to_vec();
    args.extend(["2", "--out", "p.json"]);
    let first = run_ok(&dir, &args);
    assert!(!first.contains("reused"), "{first}");
    let again = run_ok(&dir, &args);
    assert!(
        again.contains("60 clusters reused from the log") && again.contains(", 0 grown"),
        "{again}"
    );
    let log = read(&dir, "p.jsonl");
    let (header, records) = log.split_once('\n').unwrap();
    let mut old: serde_json::Value = serde_json::from_str(header).unwrap();
    assert_eq!(old["version"], env!("CARGO_PKG_VERSION"));
    old["results"] = serde_json::json!(old["results"].as_u64().unwrap() - 1);
    old["version"] = serde_json::json!("0.0.1");
    std::fs::write(dir.join("p.jsonl"), format!("{old}\n{records}")).unwrap();
    let (ok, _, err) = vorocage(&dir, &args);
    assert!(!ok);
    assert!(
        err.contains("written by vorocage 0.0.1, whose clusters differ")
            && err.contains("start afresh"),
        "{err}"
    );
}

#[test]
fn a_killed_run_resumes_to_the_same_result() {
    let dir = fresh_dir("ensemble-killed");
    let args = [
        "ensemble",
        "--method",
        "park",
        "--clusters",
        "300",
        "--threads",
        "1",
        "--out",
        "killed.json",
    ];
    let mut child = Command::new(env!("CARGO_BIN_EXE_vorocage"))
        .current_dir(&dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let log = dir.join("killed.jsonl");
    let start = std::time::Instant::now();
    loop {
        let lines = std::fs::read_to_string(&log).map_or(0, |t| t.lines().count());
        if lines > 20 || start.elapsed().as_secs() > 120 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let done = read(&dir, "killed.jsonl").lines().count() - 1;
    assert!(
        !status.success() && done < 300,
        "the run was interrupted after {done} clusters"
    );
    assert!(
        !dir.join("killed.json").exists(),
        "no result before the run finished"
    );
    run_ok(&dir, &args);
    let whole = [
        "ensemble",
        "--method",
        "park",
        "--clusters",
        "300",
        "--out",
        "whole.json",
    ];
    run_ok(&dir, &whole);
    assert_eq!(read(&dir, "killed.json"), read(&dir, "whole.json"));
}

#[test]
fn merged_shards_give_the_unsplit_result() {
    let dir = fresh_dir("ensemble-shards");
    let base = [
        "ensemble",
        "--method",
        "cage",
        "--dim",
        "2",
        "--clusters",
        "50",
        "--seed",
        "3",
    ];
    let mut whole = base.to_vec();
    whole.extend(["--out", "whole.json"]);
    run_ok(&dir, &whole);
    let mut logs = Vec::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let out = format!("part{k}.json");
        let mut args = base.to_vec();
        args.extend(["--shard", &shard, "--out", &out]);
        run_ok(&dir, &args);
        logs.push(format!("part{k}.jsonl"));
    }
    // Merging an incomplete set is refused.
    let (ok, _, err) = vorocage(&dir, &["merge", &logs[0], &logs[1], "--out", "merged.json"]);
    assert!(!ok && err.contains("of the 50 clusters"), "{err}");
    let mut args = vec!["merge"];
    args.extend(logs.iter().map(String::as_str));
    args.extend(["--out", "merged.json"]);
    run_ok(&dir, &args);
    assert_eq!(read(&dir, "whole.json"), read(&dir, "merged.json"));
    // A log of another run does not merge, nor resume.
    let mut other = vec![
        "ensemble",
        "--method",
        "cage",
        "--dim",
        "2",
        "--clusters",
        "50",
        "--seed",
        "4",
    ];
    other.extend(["--shard", "1/3", "--out", "part1.json"]);
    let (ok, _, err) = vorocage(&dir, &other);
    assert!(
        !ok && err.contains("part1.jsonl") && err.contains("different run"),
        "{err}"
    );
}

/// Drop and roll and MCM, like cage and park: the same on one and two
/// threads, and their first clusters written as extended XYZ.
#[test]
fn droproll_and_mcm_are_reproducible_and_saved_as_xyz() {
    let dir = fresh_dir("ensemble-methods");
    for (method, extra) in [
        ("droproll", vec!["--drops", "150"]),
        ("mcm", vec!["--gas", "150", "--shells", "2"]),
    ] {
        for threads in ["1", "2"] {
            let out = format!("{method}-{threads}.json");
            let mut args = vec![
                "ensemble",
                "--method",
                method,
                "--clusters",
                "6",
                "--threads",
                threads,
            ];
            args.extend(&extra);
            args.extend(["--save-clusters", "2", "--out", &out]);
            let table = run_ok(&dir, &args);
            assert!(table.contains("Nc, Phi_c"), "{table}");
            assert_eq!(
                method == "mcm",
                table.contains("contact number against the contact tolerance")
            );
        }
        assert_eq!(
            read(&dir, &format!("{method}-1.json")),
            read(&dir, &format!("{method}-2.json"))
        );
        let xyz = read(&dir, &format!("{method}-1-clusters.xyz"));
        let mut lines = xyz.lines();
        for frame in 0..2 {
            let n: usize = lines.next().unwrap().parse().unwrap();
            let comment = lines.next().unwrap();
            assert!(comment.starts_with("Properties=species:S:1:pos:R:3:radius:R:1:shell:I:1"));
            assert!(comment.contains(&format!("cluster={frame}")), "{comment}");
            let rows: Vec<&str> = lines.by_ref().take(n).collect();
            assert_eq!(rows.len(), n);
            assert_eq!(rows[0], "X 0 0 0 0.5 0", "the central sphere first");
            assert!(rows.iter().all(|r| r.split_whitespace().count() == 6));
            assert!(rows.iter().any(|r| r.ends_with(" 2")), "shells are written");
        }
        assert!(lines.next().is_none());
    }
}

#[test]
fn bad_arguments_are_refused_with_a_clear_error() {
    let dir = fresh_dir("ensemble-bad");
    for (args, expect) in [
        (
            vec!["ensemble", "--method", "cage", "--clusters", "0"],
            "'--clusters <CLUSTERS>': must be at least 1, got 0",
        ),
        (vec!["ensemble", "--method", "bogus"], "bogus"),
        (
            vec!["ensemble", "--method", "cage", "--shells", "0"],
            "--shells",
        ),
        (
            vec!["ensemble", "--method", "cage", "--shard", "0/4"],
            "K/N",
        ),
        (
            vec!["ensemble", "--method", "cage", "--shard", "2of4"],
            "K/N",
        ),
        (vec!["ensemble", "--method", "cage", "--dim", "4"], "--dim"),
        (
            vec!["ensemble", "--method", "cage", "--threads", "0"],
            "--threads",
        ),
        (vec!["merge", "--out", "x.json"], "LOGS"),
        (
            vec!["ensemble", "--method", "mcm", "--step", "0.7"],
            "--step",
        ),
        (
            vec!["ensemble", "--method", "mcm", "--contact-tol", "1.5"],
            "--contact-tol",
        ),
        (
            vec!["ensemble", "--method", "droproll", "--drops", "0"],
            "--drops",
        ),
        (
            vec!["ensemble", "--method", "cage", "--drops", "10"],
            "--drops applies to --method droproll, not cage",
        ),
        (
            vec!["ensemble", "--method", "park", "--contact-tol", "0.01"],
            "--contact-tol applies to --method mcm, not park",
        ),
    ] {
        let (ok, _, err) = vorocage(&dir, &args);
        assert!(!ok, "{args:?} was accepted");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
    // A corrupt log names the file and the line.
    std::fs::write(dir.join("bad.jsonl"), "not json\n").unwrap();
    let (ok, _, err) = vorocage(&dir, &["ensemble", "--method", "cage", "--out", "bad.json"]);
    assert!(!ok && err.contains("bad.jsonl, line 1"), "{err}");
}
