//! The stability matrix: every input family against every way of computing
//! cells, each run as its own process and judged against the exact
//! reference (CGAL with exact constructions; in a periodic box, where CGAL has
//! no exact-construction mode, CGAL's periodic triangulation). Weighted
//! families (spheres with radii) compare Laguerre cells against CGAL's
//! regular triangulation with exact constructions.

use crate::check::crosscheck::{compare, run, Agreement, Method, Outcome, TableCell, Tools};
use crate::check::families::{generate, radii_of, to_sphere_text, to_text, Family, Radii, Spec};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Per-cell relative volume difference up to which a method counts as right.
/// Between rounding (1e-16) and the error of a wrong cell (1e-3 and up);
/// voro++'s absolute tolerances give about 1e-11 at unit spacing.
pub const VOLUME_OK: f64 = 1e-9;

/// An input of the matrix.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub spec: Spec,
    /// Side of the periodic box, if periodic.
    pub periodic: Option<f64>,
    /// Radii of a weighted family (Laguerre cells), if any.
    pub radii: Option<Radii>,
}

fn spec(family: Family, n: usize, cells: usize, side: f64, perturb: f64) -> Spec {
    Spec {
        family,
        n,
        cells,
        side,
        perturb,
        seed: 1,
    }
}

/// The families, at a typical spacing near 1 (voro++'s tolerances are
/// absolute). `largest` bounds the number of random points.
pub fn cases(largest: usize) -> Vec<Case> {
    let mut out = Vec::new();
    let mut add = |name: String, spec: Spec, periodic: Option<f64>| {
        out.push(Case {
            name,
            spec,
            periodic,
            radii: None,
        })
    };
    for n in [1_000usize, 10_000, 100_000] {
        if n <= largest {
            let side = (n as f64).cbrt();
            add(
                format!("uniform {n}"),
                spec(Family::Uniform, n, 0, side, 0.0),
                None,
            );
        }
    }
    let n = 10_000.min(largest);
    let side = (n as f64).cbrt();
    add(
        format!("periodic uniform {n}"),
        spec(Family::Uniform, n, 0, side, 0.0),
        Some(side),
    );
    for (family, cells) in [(Family::Sc, 8), (Family::Bcc, 6), (Family::Fcc, 6)] {
        let name = format!("{family:?}").to_lowercase();
        let side = cells as f64;
        add(
            format!("{name} {cells}^3"),
            spec(family, 0, cells, side, 0.0),
            None,
        );
        for perturb in [1e-12, 1e-9] {
            add(
                format!("{name} {cells}^3 perturbed {perturb:e}"),
                spec(family, 0, cells, side, perturb),
                None,
            );
        }
        add(
            format!("periodic {name} {cells}^3"),
            spec(family, 0, cells, side, 0.0),
            Some(side),
        );
    }
    add(
        "sphere 1000 + centre".into(),
        spec(Family::Sphere, 1000, 0, 10.0, 0.0),
        None,
    );
    add(
        "cage cluster, 3 shells".into(),
        spec(Family::CageCluster, 0, 0, 1.0, 0.0),
        None,
    );
    add(
        "near duplicates 2x500, 1e-15 apart".into(),
        spec(Family::NearDuplicates, 500, 0, 8.0, 0.0),
        None,
    );
    out.extend(weighted_cases(largest));
    out
}

/// The weighted families: equal radii on the lattices (the Voronoi rows'
/// cells), rock salt (radii 0.4 and 0.6 at unit spacing: every
/// orthosphere shared by many cells) exact and perturbed, log-normal radii
/// on random points, radii spread so wide that many spheres are hidden,
/// one sphere much larger than the rest.
fn weighted_cases(largest: usize) -> Vec<Case> {
    let mut out = Vec::new();
    let mut add_in = |name: String, spec: Spec, radii: Radii, periodic: Option<f64>| {
        out.push(Case {
            name,
            spec,
            periodic,
            radii: Some(radii),
        })
    };
    let mut add = |name: String, spec: Spec, radii: Radii| add_in(name, spec, radii, None);
    for (family, cells) in [(Family::Sc, 8), (Family::Bcc, 6), (Family::Fcc, 6)] {
        let name = format!("{family:?}").to_lowercase();
        add(
            format!("{name} {cells}^3, equal radii 0.3"),
            spec(family, 0, cells, cells as f64, 0.0),
            Radii::Equal(0.3),
        );
    }
    let salt = Radii::Parity {
        small: 0.4,
        large: 0.6,
    };
    add(
        "rock salt 8^3".into(),
        spec(Family::Sc, 0, 8, 8.0, 0.0),
        salt,
    );
    for perturb in [1e-12, 1e-9] {
        add(
            format!("rock salt 8^3 perturbed {perturb:e}"),
            spec(Family::Sc, 0, 8, 8.0, perturb),
            salt,
        );
    }
    let n = 10_000.min(largest);
    let side = (n as f64).cbrt();
    add(
        format!("log-normal radii (sigma 0.2), uniform {n}"),
        spec(Family::Uniform, n, 0, side, 0.0),
        Radii::LOGNORMAL,
    );
    add(
        "radii uniform in [0, 1.2), uniform 2000".into(),
        spec(Family::Uniform, 2000, 0, 2000f64.cbrt(), 0.0),
        Radii::Uniform { largest: 1.2 },
    );
    add(
        "one radius 2.5 among 2000 of 0.3".into(),
        spec(Family::Uniform, 2000, 0, 2000f64.cbrt(), 0.0),
        Radii::OneBig {
            big: 2.5,
            rest: 0.3,
        },
    );
    // Periodic, against CGAL's periodic regular triangulation.
    add_in(
        "periodic rock salt 8^3".into(),
        spec(Family::Sc, 0, 8, 8.0, 0.0),
        salt,
        Some(8.0),
    );
    add_in(
        format!("periodic log-normal radii (sigma 0.2), uniform {n}"),
        spec(Family::Uniform, n, 0, side, 0.0),
        Radii::LOGNORMAL,
        Some(side),
    );
    out
}

/// One entry of the matrix.
#[derive(Clone, Debug)]
pub enum Verdict {
    Ok {
        agreement: Agreement,
        seconds: f64,
    },
    Wrong {
        agreement: Agreement,
        seconds: f64,
    },
    Refused(String),
    Crashed(String),
    TimedOut(f64),
    Unavailable,
    /// There was no reference to judge by.
    Unjudged {
        seconds: f64,
    },
}

impl Verdict {
    pub fn is_ok(&self) -> bool {
        matches!(self, Verdict::Ok { .. })
    }

    /// A short cell text for the matrix.
    pub fn text(&self) -> String {
        let figures = |a: &Agreement| {
            let mut parts = vec![format!("worst {:.1e}", a.worst_relative_volume)];
            if a.neighbour_mismatches > 0 {
                parts.push(format!("{} neighbour sets differ", a.neighbour_mismatches));
            }
            if a.boundedness_mismatches > 0 {
                parts.push(format!("{} bounded/unbounded", a.boundedness_mismatches));
            }
            if a.wrong_count {
                parts.push("cells missing".into());
            }
            parts.join(", ")
        };
        match self {
            Verdict::Ok { agreement, seconds } => {
                format!("ok ({}; {seconds:.2} s)", figures(agreement))
            }
            Verdict::Wrong { agreement, seconds } => {
                format!("**wrong** ({}; {seconds:.2} s)", figures(agreement))
            }
            Verdict::Refused(m) => format!("refused: {}", one_line(m)),
            Verdict::Crashed(m) => format!("**crash**: {}", one_line(m)),
            Verdict::TimedOut(s) => format!("**hang** (killed after {s:.0} s)"),
            Verdict::Unavailable => "n/a".into(),
            Verdict::Unjudged { seconds } => format!("ran ({seconds:.2} s), no reference"),
        }
    }
}

fn one_line(message: &str) -> String {
    let m: String = message.chars().take(90).collect();
    m.replace('|', "/")
}

/// Whether an agreement is right: the same cells, neighbours and
/// boundedness, volumes within [`VOLUME_OK`].
pub fn agrees(a: &Agreement) -> bool {
    !a.wrong_count
        && a.neighbour_mismatches == 0
        && a.boundedness_mismatches == 0
        && a.worst_relative_volume <= VOLUME_OK
}

/// A row of the matrix.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: Case,
    pub reference: Option<Method>,
    pub verdicts: Vec<(Method, Verdict)>,
}

/// The reference method of a case (for weighted ones CGAL's regular
/// triangulation, periodic or with exact constructions).
pub fn reference_of(case: &Case) -> Method {
    if case.periodic.is_some() {
        Method::CgalInexact
    } else {
        Method::CgalExact
    }
}

/// Runs `methods` on every case, point files in `scratch`.
pub fn run_matrix(
    tools: &Tools,
    cases: &[Case],
    methods: &[Method],
    limit: Duration,
    scratch: &Path,
    mut progress: impl FnMut(&str),
) -> std::io::Result<Vec<Row>> {
    std::fs::create_dir_all(scratch)?;
    let mut rows = Vec::new();
    for (k, case) in cases.iter().enumerate() {
        progress(&case.name);
        let file: PathBuf = scratch.join(format!("case{k}.txt"));
        let points = generate(&case.spec);
        let text = match case.radii {
            Some(radii) => to_sphere_text(
                &points,
                &radii_of(radii, &points, case.spec.seed),
                &case.name,
            ),
            None => to_text(&points, &case.name),
        };
        std::fs::write(&file, text)?;
        let reference_method = reference_of(case);
        let weighted = case.radii.is_some();
        let outcome_of = |m: Method| match tools.command(m, &file, case.periodic, weighted) {
            Some(cmd) => run(cmd, limit),
            None => Outcome::Unavailable,
        };
        let reference_outcome = outcome_of(reference_method);
        let reference: Option<&[TableCell]> = match &reference_outcome {
            Outcome::Cells { cells, .. } => Some(cells),
            _ => None,
        };
        let mut verdicts = Vec::new();
        for &m in methods {
            let outcome = if m == reference_method {
                reference_outcome.clone()
            } else {
                outcome_of(m)
            };
            verdicts.push((m, judge(outcome, reference, m)));
        }
        let _ = std::fs::remove_file(&file);
        rows.push(Row {
            case: case.clone(),
            reference: reference.map(|_| reference_method),
            verdicts,
        });
    }
    Ok(rows)
}

fn judge(outcome: Outcome, reference: Option<&[TableCell]>, method: Method) -> Verdict {
    match outcome {
        Outcome::Cells { cells, seconds } => match reference {
            Some(r) => {
                let agreement = compare(r, &cells, method);
                if agrees(&agreement) {
                    Verdict::Ok { agreement, seconds }
                } else {
                    Verdict::Wrong { agreement, seconds }
                }
            }
            None => Verdict::Unjudged { seconds },
        },
        Outcome::Refused(m) => Verdict::Refused(m),
        Outcome::Crashed(m) => Verdict::Crashed(m),
        Outcome::TimedOut(s) => Verdict::TimedOut(s),
        Outcome::Unavailable => Verdict::Unavailable,
    }
}

/// The matrix as a Markdown page.
pub fn markdown(rows: &[Row], methods: &[Method], command: &str) -> String {
    let mut out = String::from("# Stability matrix\n\n");
    out.push_str(&format!(
        "Generated by `{command}`; do not edit by hand.\n\n\
         Each entry: the verdict against the reference, the largest per-cell \
         relative volume difference (`worst`), disagreements in neighbour sets \
         (after zero-area facets are dropped) and in boundedness, and the \
         whole-process time. `ok` means the same cells and neighbours and \
         volumes within {VOLUME_OK:e}. The reference is CGAL with exact \
         constructions (exact volumes rounded once), or in a periodic box \
         CGAL's periodic triangulation; voro++ cuts hull cells at its \
         container walls, so only cells it closes are compared.\n\n"
    ));
    out.push_str("| input |");
    for m in methods {
        out.push_str(&format!(" {} |", m.name()));
    }
    out.push_str("\n|---|");
    for _ in methods {
        out.push_str("---|");
    }
    out.push('\n');
    for row in rows {
        out.push_str(&format!("| {} |", row.case.name));
        for (m, v) in &row.verdicts {
            let mark = if Some(*m) == row.reference {
                " (reference)"
            } else {
                ""
            };
            out.push_str(&format!(" {}{mark} |", v.text()));
        }
        out.push('\n');
    }
    out
}

/// One way of computing cells on the speed-against-accuracy chart.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedAccuracy {
    pub method: Method,
    /// Seconds per cell on the largest uniform random input (whole process).
    pub seconds_per_cell: f64,
    /// Worst per-cell relative volume error over the non-periodic families
    /// against the exact reference (CGAL, exact constructions).
    pub worst_error: f64,
    /// Families where it gave no cells (crash, hang, refusal) or wrong ones.
    pub failed: usize,
    pub families: usize,
}

/// The points of the chart from the stability matrix: over the Voronoi
/// families, or the weighted ones (Laguerre cells), timed on the largest
/// uniform random input of each.
pub fn speed_accuracy(rows: &[Row], weighted: bool) -> Vec<SpeedAccuracy> {
    let free: Vec<&Row> = rows
        .iter()
        .filter(|r| {
            r.case.periodic.is_none()
                && r.reference == Some(Method::CgalExact)
                && r.case.radii.is_some() == weighted
        })
        .collect();
    let timing_row = free
        .iter()
        .filter(|r| r.case.spec.family == Family::Uniform)
        .max_by_key(|r| r.case.spec.n);
    let mut out = Vec::new();
    for method in [
        Method::Vorocage,
        Method::VorocageNaive,
        Method::CgalInexact,
        Method::VoroPlusPlus,
    ] {
        let verdicts: Vec<&Verdict> = free
            .iter()
            .filter_map(|r| {
                r.verdicts
                    .iter()
                    .find(|(m, _)| *m == method)
                    .map(|(_, v)| v)
            })
            .collect();
        if verdicts.is_empty() {
            continue;
        }
        let mut worst: f64 = 0.0;
        let mut failed = 0;
        for v in &verdicts {
            match v {
                Verdict::Ok { agreement, .. } => worst = worst.max(agreement.worst_relative_volume),
                Verdict::Wrong { agreement, .. } => {
                    worst = worst.max(agreement.worst_relative_volume);
                    failed += 1;
                }
                _ => failed += 1,
            }
        }
        let seconds = timing_row.and_then(|r| {
            r.verdicts
                .iter()
                .find(|(m, _)| *m == method)
                .and_then(|(_, v)| match v {
                    Verdict::Ok { seconds, .. } | Verdict::Wrong { seconds, .. } => {
                        Some(*seconds / r.case.spec.n as f64)
                    }
                    _ => None,
                })
        });
        if let Some(seconds_per_cell) = seconds {
            out.push(SpeedAccuracy {
                method,
                seconds_per_cell,
                worst_error: worst,
                failed,
                families: verdicts.len(),
            });
        }
    }
    out
}

/// The numbers behind the chart: a row per method of each kind of cells.
pub fn speed_accuracy_csv(panels: &[(&str, &[SpeedAccuracy])]) -> String {
    let mut out = String::from(
        "cells,method,seconds_per_cell,worst_relative_error,failed_families,families\n",
    );
    for (cells, points) in panels {
        for p in *points {
            out.push_str(&format!(
                "{cells},{},{:e},{:e},{},{}\n",
                p.method.name(),
                p.seconds_per_cell,
                p.worst_error,
                p.failed,
                p.families
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn families_are_all_there() {
        let names: Vec<String> = cases(100_000).into_iter().map(|c| c.name).collect();
        for expected in [
            "uniform 100000",
            "periodic uniform 10000",
            "fcc 6^3 perturbed 1e-12",
            "bcc 6^3 perturbed 1e-9",
            "periodic sc 8^3",
            "sphere 1000 + centre",
            "cage cluster, 3 shells",
            "near duplicates 2x500, 1e-15 apart",
        ] {
            assert!(names.iter().any(|n| n == expected), "{expected} missing");
        }
        assert!(!cases(10_000).iter().any(|c| c.name == "uniform 100000"));
        let weighted: Vec<String> = cases(100_000)
            .into_iter()
            .filter(|c| c.radii.is_some())
            .map(|c| c.name)
            .collect();
        for expected in [
            "fcc 6^3, equal radii 0.3",
            "rock salt 8^3 perturbed 1e-12",
            "log-normal radii (sigma 0.2), uniform 10000",
            "one radius 2.5 among 2000 of 0.3",
        ] {
            assert!(weighted.iter().any(|n| n == expected), "{expected} missing");
        }
    }

    #[test]
    fn a_wrong_volume_is_wrong() {
        let mut a = Agreement::default();
        assert!(agrees(&a));
        a.worst_relative_volume = 2.0 * VOLUME_OK;
        assert!(!agrees(&a));
        a.worst_relative_volume = f64::INFINITY;
        assert!(!agrees(&a));
    }
}
