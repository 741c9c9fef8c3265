//! `vorocage generate`: a point set of a test input family.

use crate::args::lognormal_radii;
use crate::error::CliError;
use crate::output::{check_writable, emit};
use crate::values::FamilyArg;
use std::path::PathBuf;
use std::process::ExitCode;
use vorocage::check::families::{generate, radii_of, to_sphere_text, to_text, Radii, Spec};
use vorocage::DEFAULT_SEED;

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage generate fcc --cells 4 --out fcc.txt")]
pub struct Args {
    /// The input family (those of the stability matrix and the
    /// cross-checks).
    #[arg(value_enum)]
    family: FamilyArg,
    /// Points, for the random families.
    #[arg(long, default_value_t = 1000)]
    n: usize,
    /// Unit cells per side, for the lattices.
    #[arg(long, default_value_t = 5)]
    cells: usize,
    /// Side of the cube the points fill.
    #[arg(long, default_value_t = 1.0)]
    side: f64,
    /// Move each coordinate by a uniform random amount up to this.
    #[arg(long, default_value_t = 0.0)]
    perturb: f64,
    /// Seed of the random families and of the perturbation.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// Spheres with log-normal radii, `MEDIAN:SIGMA`: MEDIAN exp(SIGMA z),
    /// z a standard normal deviate from the seed (rows `x y z r`, for
    /// `voronoi --radii`).
    #[arg(long, value_name = "MEDIAN:SIGMA", value_parser = lognormal_radii)]
    radii: Option<Radii>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    let side = args.side;
    if !(side.is_finite() && side > 0.0) {
        return Err(CliError::usage(format!(
            "--side must be finite and positive, got {side}"
        )));
    }
    if let Some(path) = &args.out {
        check_writable(path)?;
    }
    let spec = Spec {
        family: args.family.into(),
        n: args.n,
        cells: args.cells,
        side,
        perturb: args.perturb,
        seed: args.seed,
    };
    let points = generate(&spec);
    let header = format!("vorocage generate {}", spec.describe());
    let text = match args.radii {
        Some(radii) => to_sphere_text(
            &points,
            &radii_of(radii, &points, args.seed),
            &format!("{header}, {}", radii.describe()),
        ),
        None => to_text(&points, &header),
    };
    emit(args.out.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
