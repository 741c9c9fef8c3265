//! The `vorocage` command line: parse, call the library, print.

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;
use vorocage::report::cells::{cells_json, cells_text, CellsSource};
use vorocage::report::write_atomic;
use vorocage::voronoi::{periodic_cells, planar_cells, Voronoi3};
use vorocage::{delaunay::Delaunay3, input, verify};

#[derive(Parser)]
#[command(name = "vorocage", version, about = "Exact Voronoi geometry of random sphere packings")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Voronoi cells of a point file: volume and neighbour count per point.
    Voronoi {
        /// One point per line, whitespace-separated coordinates; `#` comments.
        file: PathBuf,
        /// 3 for spheres, 2 for disks.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(2..=3))]
        dim: u8,
        /// Side of a periodic cube (3D); points outside [0, L) are wrapped.
        #[arg(long = "box", value_name = "L")]
        side: Option<f64>,
        /// Write here (atomically) instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Run the built-in self-checks and print what each measured.
    Verify,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(message) => {
            eprintln!("vorocage: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, String> {
    match cli.command {
        Command::Voronoi {
            file,
            dim,
            side,
            out,
            format,
        } => {
            let name = file.display().to_string();
            let cells = match (dim, side) {
                (2, Some(_)) => return Err("--box is not supported with --dim 2 yet".into()),
                (2, None) => {
                    let points = input::read_points::<2>(&file).map_err(|e| e.to_string())?;
                    planar_cells(&points).map_err(|e| format!("{name}: {e}"))?
                }
                (_, Some(l)) => {
                    let points = input::read_points::<3>(&file).map_err(|e| e.to_string())?;
                    periodic_cells(&points, l).map_err(|e| format!("{name}: {e}"))?.cells
                }
                (_, None) => {
                    let points = input::read_points::<3>(&file).map_err(|e| e.to_string())?;
                    let n = points.len() as u32;
                    let dt = Delaunay3::new(points).map_err(|e| format!("{name}: {e}"))?;
                    Voronoi3::new(&dt).cells(&(0..n).collect::<Vec<u32>>())
                }
            };
            let source = CellsSource {
                input: &name,
                dim: dim as usize,
                periodic_box: side,
            };
            let text = match format {
                Format::Text => cells_text(&source, &cells),
                Format::Json => cells_json(&source, &cells),
            };
            match out {
                Some(path) => write_atomic(&path, text.as_bytes())
                    .map_err(|e| format!("{}: cannot write: {e}", path.display()))?,
                None => print!("{text}"),
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Verify => {
            let checks = verify::run_builtin();
            let width = checks.iter().map(|c| c.name.len()).max().unwrap_or(0);
            for c in &checks {
                let verdict = if c.passed { "ok  " } else { "FAIL" };
                println!("{verdict} {:width$}  {}", c.name, c.figure);
            }
            let failed = checks.iter().filter(|c| !c.passed).count();
            println!(
                "{} passed, {failed} failed",
                checks.len() - failed
            );
            println!("skipped: cross-checks against CGAL and voro++ (not built yet)");
            Ok(if failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
    }
}
