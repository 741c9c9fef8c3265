//! Every reader of users' files, fed random bytes and mutations of real
//! files of its format: it must answer (points, or an error), never panic,
//! and never allocate beyond what the bytes justify. The mutations aim at
//! what breaks readers: numbers swapped for huge, negative or non-finite
//! ones (counts in headers above all), bytes flipped, lines cut or doubled,
//! NUL bytes.
//!
//! CI runs a few dozen cases per reader; a long run sets
//! `VOROCAGE_FUZZ_CASES` (for example 200000, several minutes a reader on
//! one core) and `VOROCAGE_FUZZ_SEEDS` (seed files by name, comma-separated)
//! to fuzz some formats only. Failures found are kept below as named
//! regression tests.

mod common;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::path::{Path, PathBuf};
use vorocage::ensemble;
use vorocage::io::{points, sample};
use vorocage::report::blocks::merge_blocks;

fn cases() -> u32 {
    std::env::var("VOROCAGE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(48)
}

/// Real files of every format, small enough to mutate.
fn seeds() -> Vec<(&'static str, Vec<u8>)> {
    let mut xyzd = Vec::new();
    for p in [[0.5, 0.25, 0.125], [1.5, 1.75, 0.625], [3.0, 2.0, 1.0]] {
        for x in [p[0], p[1], p[2], 1.0] {
            xyzd.extend_from_slice(&f64::to_le_bytes(x));
        }
    }
    vec![
        ("plain.txt", b"# three\n0.5 0.25 0.125\n1.5 1.75 0.625\n3 2 1\n2 2 2\n".to_vec()),
        ("columns.txt", b"0.5 0.25 0.125 1\n1.5 1.75 0.625 1\n3 2 1 1\n".to_vec()),
        (
            "frames.xyz",
            b"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\"\nS 0.5 0.25 0.125 0.5\nS 1.5 1.75 0.625 0.5\n1\nProperties=species:S:1:pos:R:3\nA 1 2 3\n".to_vec(),
        ),
        (
            "a.dump",
            b"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS xy xz yz pp pp pp\n-1 3 0.1\n-1 3 0\n-1 3 0\nITEM: ATOMS id type x y z diameter\n1 1 -0.5 -0.75 -0.875 1\n2 1 0.5 0.75 -0.375 1\n".to_vec(),
        ),
        ("packing.xyzd", xyzd),
        (
            "p.json",
            br#"{"schema": "vorocage-packing/1", "packing": {"side": 4, "diameter": 1, "positions": [[0.5, 0.25, 0.125], [1.5, 1.75, 0.625]], "diameters": [1, 1]}}"#.to_vec(),
        ),
    ]
}

/// A mutation of `seed`: each step picks one kind of damage.
fn mutated(seed: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    let step = (0u8..7, any::<u32>(), any::<u8>(), 0usize..6);
    proptest::collection::vec(step, 1..6).prop_map(move |steps| {
        let mut b = seed.clone();
        let extreme = [
            "18446744073709551615",
            "18446744073709551614",
            "-1",
            "1e308",
            "nan",
            "0",
        ];
        for (kind, at, byte, which) in steps {
            let at = if b.is_empty() {
                0
            } else {
                at as usize % b.len()
            };
            match kind {
                0 => {
                    if let Some(x) = b.get_mut(at) {
                        *x = byte
                    }
                }
                1 => b.insert(at, byte),
                2 => b.truncate(at),
                // A number where a number was: counts, sizes, coordinates.
                3 => {
                    let end = b[at..]
                        .iter()
                        .position(|c| !c.is_ascii_digit() && *c != b'.')
                        .map_or(b.len(), |k| at + k);
                    b.splice(at..end, extreme[which].bytes());
                }
                // A line repeated, or a NUL.
                4 => {
                    let line: Vec<u8> = b[at..]
                        .iter()
                        .take_while(|&&c| c != b'\n')
                        .copied()
                        .collect();
                    b.splice(at..at, line.into_iter().chain([b'\n']));
                }
                5 => b.insert(at, 0),
                _ => b.extend_from_slice(extreme[which].as_bytes()),
            }
        }
        b
    })
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Runs `read` on random bytes and on mutations of `seed`, written to the
/// file `name` in `dir`.
fn fuzz_file(dir: &Path, name: &str, seed: Vec<u8>, read: &impl Fn(&Path)) {
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..512),
        mutated(seed),
    ];
    runner
        .run(&strategy, |bytes| {
            read(&write(dir, name, &bytes));
            Ok(())
        })
        .unwrap_or_else(|e| panic!("on a mutated {name}: {e}"));
}

/// [`fuzz_file`] for every seed named by `names`, in a folder of their own.
fn fuzz(label: &str, names: &[&str], read: impl Fn(&Path)) {
    let dir = common::fresh_dir(&format!("fuzz-{label}"));
    write(
        &dir,
        "generation.conf",
        b"Particles count: 3\nPacking size: 4 4 4\n",
    );
    // A long run may fuzz some seeds only, one process each.
    let only = std::env::var("VOROCAGE_FUZZ_SEEDS").ok();
    let chosen = |n: &str| only.as_deref().is_none_or(|o| o.split(',').any(|x| x == n));
    for (name, seed) in seeds()
        .into_iter()
        .filter(|(n, _)| names.contains(n) && chosen(n))
    {
        fuzz_file(&dir, name, seed, &read);
    }
}

const TEXT_FORMATS: [&str; 5] = ["plain.txt", "columns.txt", "frames.xyz", "a.dump", "p.json"];

#[test]
fn the_point_reader_never_panics() {
    fuzz("points", &["plain.txt", "columns.txt"], |path| {
        let _ = points::read_points::<3>(path);
        let _ = points::read_points::<2>(path);
    });
}

#[test]
fn the_sample_readers_never_panic() {
    let all: Vec<&str> = TEXT_FORMATS
        .iter()
        .copied()
        .chain(["packing.xyzd"])
        .collect();
    fuzz("samples", &all, |path| {
        if let Ok(frames) = sample::Frames::open(path) {
            for k in 0..frames.count() {
                if let Ok(s) = frames.frame(k) {
                    let _ = sample::sphere_sizes(&s, None);
                    if !s.positions.is_empty() {
                        let _ = s.describe(path, 0);
                    }
                }
            }
        }
    });
}

/// An ensemble log of two cage clusters, for the log reader's seeds.
fn log_seed(dir: &Path) -> Vec<u8> {
    let config = ensemble::default_config(
        vorocage::cluster::Method::Cage,
        vorocage::geom::Dim::Three,
        2,
        Some(2),
    );
    let log = dir.join("seed.jsonl");
    ensemble::run(&config, &log, 1, &|| {}).unwrap();
    std::fs::read(&log).unwrap()
}

#[test]
fn the_log_reader_never_panics() {
    let dir = common::fresh_dir("fuzz-log");
    let seed = log_seed(&dir);
    fuzz_file(&dir, "e.jsonl", seed, &|log| {
        let _ = ensemble::merge(&[log.to_path_buf()]);
    });
}

#[test]
fn the_block_reader_never_panics() {
    let dir = common::fresh_dir("fuzz-blocks");
    let seed = b"# vorocage voronoi: block 1 of 1: 3 of the 3 cells of p.txt\n# index volume neighbours\n0 0.5 14\n1 0.5 14\n2 0.25 12\n".to_vec();
    fuzz_file(&dir, "b.txt", seed, &|block| {
        let _ = merge_blocks(&[block.to_path_buf()], &mut std::io::sink());
    });
}

/// Regression: an extended XYZ count of 2^64 - 2 wrapped the line count
/// it was checked against.
#[test]
fn an_xyz_count_near_the_largest_integer_is_an_error() {
    let dir = common::fresh_dir("fuzz-xyz-count");
    let path = write(
        &dir,
        "c.xyz",
        b"18446744073709551614\nProperties=species:S:1:pos:R:3\nA 1 2 3\n",
    );
    assert!(sample::read_sample(&path).is_err());
}

/// Regression: a block header claiming 2^32 blocks listed every missing one.
#[test]
fn a_block_count_near_the_largest_integer_is_an_error() {
    let dir = common::fresh_dir("fuzz-block-count");
    let block = write(
        &dir,
        "b.txt",
        b"# vorocage voronoi: block 1 of 4294967296: 1 of the 1 cells of p.txt\n# index volume neighbours\n0 0.5 14\n",
    );
    let e = merge_blocks(&[block], &mut std::io::sink()).unwrap_err();
    assert!(
        e.to_string()
            .contains("missing of the 4294967296 blocks: 2, 3,"),
        "{e}"
    );
}

/// Regression: an extended XYZ count of 0 on a file of one line sliced past
/// its end (the bound once checked with a saturating subtraction).
#[test]
fn an_xyz_count_of_zero_on_one_line_is_an_error() {
    let dir = common::fresh_dir("fuzz-xyz-zero");
    let path = write(&dir, "c.xyz", b"0\nProperties=species:S:1:pos:R:3");
    let _ = sample::Frames::open(&path).map(|f| f.frame(0));
    let path = write(&dir, "d.xyz", b"0\n");
    assert!(sample::read_sample(&path).is_err());
}

/// Regression: a frame of no spheres (a count of 0) reached the sizes,
/// which read its first diameter.
#[test]
fn a_frame_of_no_spheres_is_an_error() {
    let dir = common::fresh_dir("fuzz-no-spheres");
    let path = write(
        &dir,
        "e.xyz",
        b"0\nProperties=species:S:1:pos:R:3:radius:R:1\n",
    );
    let e = sample::read_sample(&path).unwrap_err();
    assert!(e.to_string().ends_with("no spheres"), "{e}");
}

/// Regression: a Properties column count near 2^64 wrapped the column
/// index around, past the row.
#[test]
fn a_properties_count_near_the_largest_integer_is_an_error() {
    let dir = common::fresh_dir("fuzz-properties");
    let path = write(
        &dir,
        "p.xyz",
        b"1\nProperties=species:S:18446744073709551614:pos:R:3\nA 1 2 3\n",
    );
    let e = sample::read_sample(&path).unwrap_err();
    assert!(e.to_string().contains("malformed Properties="), "{e}");
}
