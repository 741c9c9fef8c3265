//! `vorocage voronoi`: the cells of a point file, written as they are
//! computed (`--stream`) or block by block (`--block`).

use crate::args::{box_sides, planar_sides, Block};
use crate::error::CliError;
use crate::output::{check_writable, warn, write_out, Failure, Phases};
use crate::values::FormatArg;
use std::path::PathBuf;
use std::process::ExitCode;
use vorocage::analyze::outside_domain_warning;
use vorocage::geom::predicates::Arithmetic;
use vorocage::geom::Dim;
use vorocage::io::{read_input, Input, Overrides, Places};
use vorocage::report::cells::{
    write_cells, write_parts, CellsFormat, CellsSource, Parts, PartsError,
};
use vorocage::voronoi::{
    compute, CellsError, CellsRequest, Domain, PeriodicBox, Points, VoronoiError,
};

#[derive(clap::Args)]
#[command(after_help = "Example: vorocage voronoi points.txt --box 10 --out cells.txt")]
pub struct Args {
    /// The points: one per line, whitespace-separated coordinates, `#`
    /// comments; or (3D) an extended XYZ file, a LAMMPS dump, a .xyzd or a
    /// packing JSON, whose box is used unless --box is given.
    file: PathBuf,
    /// 3 for spheres, 2 for disks.
    #[arg(long, default_value = "3")]
    dim: Dim,
    /// Periodic box: one side (cube, square) or three (2D two); points
    /// outside are wrapped.
    #[arg(long = "box", num_args = 1..=3, value_name = "L", allow_negative_numbers = true)]
    side: Option<Vec<f64>>,
    /// The periodic box's tilts, as LAMMPS gives them: 2D one, XY (the
    /// parallelogram spanned by (LX, 0) and (XY, LY)); 3D three, XY XZ YZ
    /// (the triclinic box spanned by (LX, 0, 0), (XY, LY, 0), (XZ, YZ, LZ)).
    #[arg(
        long,
        num_args = 1..=3,
        value_name = "T",
        requires = "side",
        allow_negative_numbers = true
    )]
    tilt: Option<Vec<f64>>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
    /// text: index volume neighbour-count; table: the neighbours too;
    /// json: facet areas too; csv: with a header row.
    #[arg(long, value_enum, default_value_t = FormatArg::Text)]
    format: FormatArg,
    /// Print the time and peak memory of each phase on standard error.
    #[arg(long)]
    timings: bool,
    /// Decide signs in plain f64 instead of exactly: a deliberately
    /// fragile baseline for the stability matrix, never for results.
    #[arg(long)]
    naive_predicates: bool,
    /// 3D: write the cells as the spatial parts finish, part by part (each
    /// part's rows in index order, every row with its index), holding a
    /// part per thread instead of all cells: for sets too large to hold.
    #[arg(long)]
    stream: bool,
    /// 3D: only block K of N (1 <= K <= N; a job array's task), the K-th of
    /// N spatial parts, its rows in index order (text or table format).
    /// `vorocage merge-cells` joins the N blocks into the file a run
    /// without blocks writes, byte for byte.
    #[arg(long, value_name = "K/N", conflicts_with = "stream")]
    block: Option<Block>,
    /// 3D: Laguerre (radical) cells of spheres of their own sizes: plain
    /// columns x y z r, or the radii of an extended XYZ, LAMMPS dump or
    /// .xyzd file. A sphere whose power cell is empty (hidden by larger
    /// neighbours) gets volume 0 and no neighbours. Free or in a periodic
    /// box, orthorhombic or tilted.
    #[arg(long, conflicts_with_all = ["stream", "block", "naive_predicates"])]
    radii: bool,
}

pub fn exec(args: Args) -> Result<ExitCode, CliError> {
    check_flags(&args)?;
    let overrides = Overrides {
        dim: args.dim,
        domain: given_domain(&args)?,
        radii: args.radii,
    };
    if let Some(path) = &args.out {
        check_writable(path)?;
    }
    let mut clock = Phases::new(args.timings);
    let name = args.file.display().to_string();
    let input = read_input(&args.file, &overrides)?;
    if input.frames > 1 {
        warn(format!(
            "{name} holds {} frames; the cells are of the first",
            input.frames
        ));
    }
    clock.done("read");
    let source = CellsSource {
        input: &name,
        dim: args.dim,
        periodic_box: input.domain.sides().map(<[f64]>::to_vec),
        tilt: input.domain.tilts().map(<[f64]>::to_vec),
        laguerre: args.radii,
    };
    let tilted = input.domain.tilts().is_some();
    if tilted && (args.stream || args.block.is_some()) {
        return Err(CliError::usage(
            "--stream and --block are for untilted boxes",
        ));
    }
    if let Some(w) = outside_domain_warning(&name, &input.points, &input.domain) {
        warn(w);
    }
    match parts(&args, &name, input.points.len())? {
        Some(parts) => {
            write_streamed(&args, &source, input, parts)?;
            clock.done("cells");
        }
        None => write_computed(&args, &source, input, &mut clock)?,
    }
    clock.done("write");
    Ok(ExitCode::SUCCESS)
}

/// The flags that do not go together, refused before any reading.
fn check_flags(args: &Args) -> Result<(), CliError> {
    let (dim, parted) = (args.dim, args.stream || args.block.is_some());
    if args.radii && dim == Dim::Two {
        return Err(CliError::usage("--radii is for 3D cells"));
    }
    if dim == Dim::Two && parted {
        return Err(CliError::usage("--stream and --block are for 3D cells"));
    }
    if let Some(t) = &args.tilt {
        if t.len() != dim.count() * (dim.count() - 1) / 2 {
            let (what, names) = match dim {
                Dim::Two => ("one tilt", ""),
                _ => ("three tilts", " XZ YZ"),
            };
            return Err(CliError::usage(format!(
                "--tilt takes {what} in {dim}D (XY{names}), got {}",
                t.len()
            )));
        }
        if let Some(bad) = t.iter().find(|x| !x.is_finite()) {
            return Err(CliError::usage(format!("--tilt must be finite, got {bad}")));
        }
        if parted {
            return Err(CliError::usage(
                "--stream and --block are for untilted boxes",
            ));
        }
    }
    if args.block.is_some() && !matches!(args.format, FormatArg::Text | FormatArg::Table) {
        return Err(CliError::usage(
            "--block writes text or table rows (the formats merge-cells joins)",
        ));
    }
    Ok(())
}

/// The box of `--box` and `--tilt`, replacing the file's: in 2D a side (a
/// square) or two, in 3D one (a cube) or three.
fn given_domain(args: &Args) -> Result<Option<Domain>, CliError> {
    let Some(given) = args.side.as_deref() else {
        return Ok(None);
    };
    let sides = match (args.dim, given) {
        (Dim::Two, [a, b, c]) => {
            return Err(CliError::usage(format!(
                "--box with --dim 2 takes one side or two, got {a} {b} {c}"
            )))
        }
        (Dim::Two, l) => planar_sides(l)?.to_vec(),
        (_, l) => box_sides(l)?.to_vec(),
    };
    Ok(Some(Domain::Periodic(PeriodicBox {
        sides,
        tilts: args.tilt.clone(),
    })))
}

/// Which parts `--stream` or `--block` asks for, if any.
fn parts(args: &Args, name: &str, points: usize) -> Result<Option<Parts>, CliError> {
    Ok(match (args.stream, args.block) {
        (_, Some(b)) if b.count > points => {
            return Err(CliError::usage(format!(
                "--block {}/{}: {name} has only {points} points",
                b.index, b.count
            )))
        }
        (_, Some(b)) => Some(Parts::Block {
            index: b.index,
            count: b.count,
        }),
        (true, None) => Some(Parts::Streamed),
        (false, None) => None,
    })
}

fn arithmetic(args: &Args) -> Arithmetic {
    if args.naive_predicates {
        Arithmetic::Naive
    } else {
        Arithmetic::Exact
    }
}

/// All cells computed, then written.
fn write_computed(
    args: &Args,
    source: &CellsSource,
    input: Input,
    clock: &mut Phases,
) -> Result<(), CliError> {
    let periodic = input.domain.is_periodic();
    let request = CellsRequest {
        points: input.points,
        radii: input.radii,
        domain: input.domain,
        keep: CellsFormat::from(args.format).keep(),
        arithmetic: arithmetic(args),
    };
    let places = input.places;
    let cells = compute(request, &mut |p| clock.done(p))
        .map_err(|e| explained(source.input, periodic, &places, e))?;
    write_out(args.out.as_deref(), |w| {
        Ok(write_cells(w, source, &*cells, args.format.into())?)
    })
}

/// The 3D cells written part by part as they finish (`--stream`), or one
/// block of them (`--block`).
fn write_streamed(
    args: &Args,
    source: &CellsSource,
    input: Input,
    parts: Parts,
) -> Result<(), CliError> {
    let Points::Spatial(points) = input.points else {
        unreachable!("--stream and --block are refused in 2D");
    };
    let (sides, places) = (input.domain.spatial_sides(), &input.places);
    write_out(args.out.as_deref(), |w| {
        write_parts(
            w,
            source,
            points,
            sides,
            arithmetic(args),
            args.format.into(),
            parts,
        )
        .map_err(|e| match e {
            PartsError::Cells(e) => {
                Failure::Said(explained(source.input, sides.is_some(), places, e.into()))
            }
            PartsError::Write(e) => Failure::Io(e),
        })
    })
}

/// A cell error told in the input's terms: its lines and their text.
fn explained(name: &str, periodic: bool, places: &Places, e: CellsError) -> CliError {
    CliError::data(match e {
        CellsError::Cells(VoronoiError::BadRadius { index, radius }) => format!(
            "{name}: {}: the radius {radius} is not a finite, non-negative number",
            places.of(index)
        ),
        CellsError::Cells(e) => format!("{name}: {}", e.explain(periodic, &|i| places.of(i))),
        e => format!("{name}: {e}"),
    })
}
