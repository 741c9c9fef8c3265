//! `vorocage verify`: the built-in self-checks and, with the validation
//! programs built, the cross-checks against CGAL and voro++, the stability
//! matrix and the chart of speed against accuracy.

use crate::error::CliError;
use crate::output::emit;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vorocage::check::crosscheck::{Method, Tools};
use vorocage::check::families::Family;
use vorocage::check::matrix::{
    self, markdown, run_matrix, speed_accuracy, speed_accuracy_csv, Row,
};
use vorocage::check::verify::{self, Check};
use vorocage::report::figures::{speed_accuracy_svg, SpeedPanel};

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage verify --stability matrix.md")]
pub struct Args {
    /// Where `cgal_cells` and `voro_cells` are [default: validation/bin,
    /// when it exists]
    #[arg(long, value_name = "DIR")]
    against: Option<PathBuf>,
    /// Also run every method on every family and write the stability
    /// matrix (Markdown) here.
    #[arg(long, value_name = "FILE")]
    stability: Option<PathBuf>,
    /// Also run every method on every family and draw time per cell
    /// against the worst volume error as SVG here (CSV beside it).
    #[arg(long, value_name = "FILE")]
    chart: Option<PathBuf>,
    /// Largest random input of the cross-checks.
    #[arg(long, default_value_t = 100_000)]
    largest: usize,
    /// Seconds before a cross-checked run counts as a hang.
    #[arg(long, default_value_t = 60.0)]
    timeout: f64,
}

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    let mut checks = verify::run_builtin();
    let default_bin = PathBuf::from("validation/bin");
    let bin = args
        .against
        .clone()
        .or_else(|| default_bin.is_dir().then_some(default_bin));
    let skipped = match &bin {
        Some(dir) if !dir.is_dir() => {
            return Err(CliError::usage(format!(
                "--against {}: no such directory",
                dir.display()
            )))
        }
        Some(dir) => {
            checks.extend(cross_check(&args, dir)?);
            None
        }
        None => Some(
            "skipped: cross-checks against CGAL and voro++; build them with \
             `bash validation/build.sh` and run from the project root (or pass \
             --against DIR)",
        ),
    };
    let width = checks.iter().map(|c| c.name.len()).max().unwrap_or(0);
    for c in &checks {
        let verdict = if c.passed { "ok  " } else { "FAIL" };
        println!("{verdict} {:width$}  {}", c.name, c.figure);
    }
    let failed = checks.iter().filter(|c| !c.passed).count();
    println!("{} passed, {failed} failed", checks.len() - failed);
    if let Some(note) = skipped {
        println!("{note}");
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The cross-checks against the programs in `dir`, and the stability
/// matrix and chart when asked for.
fn cross_check(args: &Args, dir: &Path) -> Result<Vec<Check>, CliError> {
    let tools = Tools {
        vorocage: std::env::current_exe().map_err(|e| CliError::data(e.to_string()))?,
        validation_bin: Some(dir.to_path_buf()),
    };
    let methods: &[Method] = if args.stability.is_some() || args.chart.is_some() {
        &Method::ALL
    } else {
        &[
            Method::Vorocage,
            Method::CgalExact,
            Method::CgalInexact,
            Method::VoroPlusPlus,
        ]
    };
    let scratch = std::env::temp_dir().join(format!("vorocage-verify-{}", std::process::id()));
    let rows = run_matrix(
        &tools,
        &matrix::cases(args.largest),
        methods,
        std::time::Duration::from_secs_f64(args.timeout),
        &scratch,
        |name| eprintln!("cross-checking {name}"),
    )
    .map_err(|e| CliError::data(format!("{}: {e}", scratch.display())))?;
    let _ = std::fs::remove_dir_all(&scratch);
    if let Some(path) = &args.stability {
        let page = markdown(&rows, methods, "bash validation/stability.sh");
        emit(Some(path), &page)?;
    }
    if let Some(path) = &args.chart {
        chart(&rows, path)?;
    }
    Ok(verify::cross_checks(&rows))
}

/// Time per cell against the worst volume error, Voronoi and Laguerre
/// cells side by side, as SVG at `path` and CSV beside it.
fn chart(rows: &[Row], path: &Path) -> Result<(), CliError> {
    let (voronoi, laguerre) = (speed_accuracy(rows, false), speed_accuracy(rows, true));
    let timed_on = |weighted: bool, what: &str| {
        let n = rows
            .iter()
            .filter(|r| r.case.radii.is_some() == weighted && r.case.periodic.is_none())
            .filter(|r| r.case.spec.family == Family::Uniform)
            .map(|r| r.case.spec.n)
            .max()
            .unwrap_or(0);
        format!("uniform random {n} {what}")
    };
    let panels = [
        SpeedPanel {
            cells: "Voronoi",
            points: &voronoi,
            timed_on: timed_on(false, "points"),
        },
        SpeedPanel {
            cells: "Laguerre",
            points: &laguerre,
            timed_on: timed_on(true, "spheres"),
        },
    ];
    let svg = speed_accuracy_svg(&panels).map_err(|e| CliError::data(e.to_string()))?;
    emit(Some(path), &svg)?;
    emit(
        Some(&path.with_extension("csv")),
        &speed_accuracy_csv(&[("voronoi", &voronoi), ("laguerre", &laguerre)]),
    )
}
