//! Cross-checks against other Voronoi codes: run each method on the same
//! point file as a separate process (so a crash or a hang is observed, not
//! suffered), read its cells, and compare them with a reference.
//!
//! Every method prints the same table, one row per point:
//! `index volume count neighbour...`, `inf` for an unbounded cell. The
//! validation programs in `validation/` print it; `vorocage voronoi --format
//! table` prints it too.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A way of computing cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// vorocage with exact predicates (the default).
    Vorocage,
    /// vorocage on naive f64 predicates: the fragile baseline.
    VorocageNaive,
    /// CGAL, exact predicates and inexact constructions (periodic: CGAL's
    /// periodic triangulation).
    CgalInexact,
    /// CGAL with exact constructions: exact volumes, rounded once.
    CgalExact,
    VoroPlusPlus,
}

impl Method {
    pub const ALL: [Method; 5] = [
        Method::Vorocage,
        Method::VorocageNaive,
        Method::CgalInexact,
        Method::CgalExact,
        Method::VoroPlusPlus,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Vorocage => "vorocage (exact)",
            Method::VorocageNaive => "vorocage (naive f64)",
            Method::CgalInexact => "CGAL (inexact constructions)",
            Method::CgalExact => "CGAL (exact constructions)",
            Method::VoroPlusPlus => "voro++",
        }
    }

    /// Whether non-periodic cells of this method reach only as far as its
    /// container walls (so hull cells are cut, not unbounded).
    fn clips_at_walls(self) -> bool {
        self == Method::VoroPlusPlus
    }
}

/// Where the programs are.
#[derive(Clone, Debug)]
pub struct Tools {
    pub vorocage: PathBuf,
    /// `validation/bin`, holding `cgal_cells` and `voro_cells`, if built.
    pub validation_bin: Option<PathBuf>,
}

impl Tools {
    /// The command for `method` on `file` (x y z r rows and Laguerre cells
    /// when `weighted`), or `None` when the method does not exist here (not
    /// built, or no such mode: naive predicates have no weights, CGAL no
    /// exact constructions in a periodic box).
    pub fn command(
        &self,
        method: Method,
        file: &Path,
        side: Option<f64>,
        weighted: bool,
    ) -> Option<Command> {
        let external = |program: &str| {
            let path = self.validation_bin.as_ref()?.join(program);
            path.exists().then(|| Command::new(path))
        };
        let cgal = if weighted {
            "cgal_laguerre"
        } else {
            "cgal_cells"
        };
        let mut cmd = match method {
            Method::Vorocage | Method::VorocageNaive => {
                let mut c = Command::new(&self.vorocage);
                c.args(["voronoi", "--format", "table"]);
                match (method == Method::VorocageNaive, weighted) {
                    (true, true) => return None,
                    (true, false) => c.arg("--naive-predicates"),
                    (false, true) => c.arg("--radii"),
                    (false, false) => &mut c,
                };
                c
            }
            Method::CgalInexact => external(cgal)?,
            Method::CgalExact => {
                if side.is_some() {
                    return None;
                }
                let mut c = external(cgal)?;
                c.arg("--exact");
                c
            }
            Method::VoroPlusPlus => {
                let mut c = external("voro_cells")?;
                if weighted {
                    c.arg("--radii");
                }
                c
            }
        };
        // The file first: vorocage's `--box` takes up to three values.
        cmd.arg(file);
        if let Some(l) = side {
            cmd.arg("--box").arg(format!("{l:e}"));
        }
        Some(cmd)
    }
}

/// A cell as the table gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct TableCell {
    pub volume: Option<f64>,
    /// Sorted.
    pub neighbours: Vec<u32>,
}

/// What running a method gave.
#[derive(Clone, Debug)]
pub enum Outcome {
    Cells {
        cells: Vec<TableCell>,
        seconds: f64,
    },
    /// It stopped with an error message of its own.
    Refused(String),
    /// It died: a signal, a panic, an abort, or output that is not a table.
    Crashed(String),
    TimedOut(f64),
    /// Not built or no such mode here.
    Unavailable,
}

/// Runs `cmd` with a time limit.
pub fn run(mut cmd: Command, limit: Duration) -> Outcome {
    let start = Instant::now();
    let mut child = match cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn() {
        Ok(c) => c,
        Err(e) => return Outcome::Crashed(format!("cannot start: {e}")),
    };
    // Drain both pipes while waiting, so a large table cannot block the child.
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if start.elapsed() > limit => {
                let _ = child.kill();
                let _ = child.wait();
                return Outcome::TimedOut(limit.as_secs_f64());
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Outcome::Crashed(e.to_string()),
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let out = out_reader.join().unwrap_or_default();
    let err = err_reader.join().unwrap_or_default();
    let last_words = err
        .lines()
        .rfind(|l| !l.starts_with("timing "))
        .unwrap_or("")
        .to_string();
    match status.code() {
        Some(0) => match parse_table(&out) {
            Ok(cells) => Outcome::Cells { cells, seconds },
            Err(e) => Outcome::Crashed(format!("unreadable output: {e}")),
        },
        // Rust panics exit with 101; everything else with a code is a refusal
        // the program chose to make.
        Some(101) => {
            // The message is the line after "thread ... panicked at ...".
            let message = err
                .lines()
                .skip_while(|l| !l.contains("panicked at"))
                .nth(1)
                .unwrap_or(&last_words);
            Outcome::Crashed(format!("panic: {message}"))
        }
        Some(code) => Outcome::Refused(format!("exit {code}: {last_words}")),
        None => Outcome::Crashed(format!("killed by a signal: {last_words}")),
    }
}

/// A line of a tool's table that is not a row of cells (line from 1).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {text:?}")]
pub struct BadRow {
    pub line: usize,
    pub text: String,
}

/// Reads `index volume count neighbour...` rows.
pub fn parse_table(text: &str) -> Result<Vec<TableCell>, BadRow> {
    let mut cells = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let bad = || BadRow {
            line: k + 1,
            text: line.into(),
        };
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.len() < 3 || words[0].parse::<usize>().map_err(|_| bad())? != cells.len() {
            return Err(bad());
        }
        let volume = match words[1] {
            "inf" => None,
            v => Some(v.parse::<f64>().map_err(|_| bad())?),
        };
        let count: usize = words[2].parse().map_err(|_| bad())?;
        let mut neighbours = words[3..]
            .iter()
            .map(|w| w.parse::<u32>().map_err(|_| bad()))
            .collect::<Result<Vec<u32>, BadRow>>()?;
        if neighbours.len() != count {
            return Err(bad());
        }
        neighbours.sort_unstable();
        cells.push(TableCell { volume, neighbours });
    }
    Ok(cells)
}

/// How a candidate's cells agree with a reference's.
#[derive(Clone, Debug, Default)]
pub struct Agreement {
    /// Cells bounded in both (and, for a clipping method, not cut by a wall).
    pub compared: usize,
    pub worst_relative_volume: f64,
    pub worst_cell: Option<usize>,
    /// Compared cells whose neighbour sets differ.
    pub neighbour_mismatches: usize,
    /// Cells bounded in one and not the other (not counted for a clipping
    /// method, whose hull cells are cut by the container).
    pub boundedness_mismatches: usize,
    /// Relative difference of the sums of compared volumes.
    pub sum_relative: f64,
    /// The cell counts differ (points dropped or added).
    pub wrong_count: bool,
}

/// Compares `candidate`'s cells, computed by `method`, with `reference`'s.
pub fn compare(reference: &[TableCell], candidate: &[TableCell], method: Method) -> Agreement {
    let mut a = Agreement {
        wrong_count: reference.len() != candidate.len(),
        ..Agreement::default()
    };
    if a.wrong_count {
        return a;
    }
    let (mut sum_reference, mut sum_candidate) = (0.0, 0.0);
    for (k, (r, c)) in reference.iter().zip(candidate).enumerate() {
        match (r.volume, c.volume) {
            (Some(vr), Some(vc)) => {
                a.compared += 1;
                sum_reference += vr;
                sum_candidate += vc;
                // Equal volumes agree (hidden spheres' empty Laguerre cells
                // too); NaN (a broken volume) counts as infinitely wrong.
                let relative = match (vc - vr).abs() / vr.abs() {
                    _ if vc == vr => 0.0,
                    r if r.is_nan() => f64::INFINITY,
                    r => r,
                };
                if relative > a.worst_relative_volume {
                    a.worst_relative_volume = relative;
                    a.worst_cell = Some(k);
                }
                a.neighbour_mismatches += usize::from(r.neighbours != c.neighbours);
            }
            (None, None) => {}
            // A container wall cuts hull cells, and may cut large bounded ones.
            _ if method.clips_at_walls() => {}
            _ => a.boundedness_mismatches += 1,
        }
    }
    if a.compared > 0 {
        a.sum_relative = (sum_candidate - sum_reference).abs() / sum_reference.abs();
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_parse_and_compare() {
        let a = parse_table("# index volume count neighbours\n0 1.0 2 2 1\n1 inf 1 0\n2 0.5 1 0\n")
            .unwrap();
        assert_eq!(a[0].neighbours, vec![1, 2]);
        assert_eq!(a[1].volume, None);
        let mut b = a.clone();
        b[2].volume = Some(0.5 * (1.0 + 1e-9));
        b[0].neighbours = vec![2];
        let agreement = compare(&a, &b, Method::CgalExact);
        assert_eq!(agreement.compared, 2);
        assert_eq!(agreement.worst_cell, Some(2));
        assert!((agreement.worst_relative_volume - 1e-9).abs() < 1e-15);
        assert_eq!(agreement.neighbour_mismatches, 1);
        assert!(
            parse_table("0 1.0 2 5\n").is_err(),
            "count must match the list"
        );
        assert!(
            parse_table("1 1.0 0\n").is_err(),
            "rows are numbered from 0"
        );
    }
}
