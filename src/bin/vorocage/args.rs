//! The value parsers and argument checks several commands share: whole
//! numbers with a floor, number pairs, size distributions, boxes, blocks
//! and threads. Value parsers return clap's `String` messages.

use crate::error::CliError;
use vorocage::analysis::packing::CellKind;
use vorocage::check::families::Radii;
use vorocage::ensemble::NotKOfN;
use vorocage::packing::Sizes;

/// A whole number of at least `MIN`, refused with a message that says so
/// (clap's ranges print their upper bound, 2^64 - 1).
pub fn at_least<const MIN: u64, T: TryFrom<u64>>(s: &str) -> Result<T, String> {
    let n: u64 = s
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number"))?;
    if n < MIN {
        return Err(format!("must be at least {MIN}, got {n}"));
    }
    T::try_from(n).map_err(|_| format!("{n} is too large"))
}

/// `A:B`, two numbers (spaces around each allowed).
fn number_pair(s: &str) -> Option<(f64, f64)> {
    let (a, b) = s.split_once(':')?;
    Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
}

/// `Z:PHI`, a point of the phi-contacts plane.
pub fn point(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("{s:?} is not Z:PHI (for example 4:0.55)");
    let (z, phi) = number_pair(s).ok_or_else(bad)?;
    if !(z.is_finite() && phi.is_finite()) {
        return Err(bad());
    }
    Ok((z, phi))
}

/// `lognormal:SIGMA`.
pub fn lognormal(s: &str) -> Result<Sizes, String> {
    let bad = || format!("{s:?} is not lognormal:SIGMA (for example lognormal:0.2)");
    let sigma = s.strip_prefix("lognormal:").ok_or_else(bad)?;
    let sigma: f64 = sigma.trim().parse().map_err(|_| bad())?;
    let sizes = Sizes::Lognormal { sigma };
    sizes.relative(1, 0).map_err(|e| e.to_string())?;
    Ok(sizes)
}

/// `RATIO:FRACTION`.
pub fn bidisperse(s: &str) -> Result<Sizes, String> {
    let (ratio, fraction) = number_pair(s)
        .ok_or_else(|| format!("{s:?} is not RATIO:FRACTION (for example 1.4:0.5)"))?;
    let sizes = Sizes::Bidisperse { ratio, fraction };
    sizes.relative(1, 0).map_err(|e| e.to_string())?;
    Ok(sizes)
}

/// `MEDIAN:SIGMA` of `generate --radii`.
pub fn lognormal_radii(s: &str) -> Result<Radii, String> {
    let (radius, sigma) =
        number_pair(s).ok_or_else(|| format!("expected MEDIAN:SIGMA (numbers), got {s:?}"))?;
    if !(radius.is_finite() && radius > 0.0 && sigma.is_finite() && sigma >= 0.0) {
        return Err(format!(
            "the median radius must be positive and sigma at least 0, got {s:?}"
        ));
    }
    Ok(Radii::Lognormal { radius, sigma })
}

/// `voronoi` or `laguerre`.
pub fn cell_kind(s: &str) -> Result<CellKind, String> {
    s.parse()
        .map_err(|_| format!("{s:?} is neither voronoi nor laguerre"))
}

/// Block K of N, 1-based as job arrays count.
#[derive(Clone, Copy, Debug)]
pub struct Block {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Block {
    type Err = NotKOfN;
    fn from_str(s: &str) -> Result<Block, NotKOfN> {
        let (index, count) = vorocage::ensemble::k_of_n(s, "block")?;
        Ok(Block {
            index: index as usize,
            count: count as usize,
        })
    }
}

/// The sides of `--box`: one (a cube) or three, finite and positive.
pub fn box_sides(given: &[f64]) -> Result<[f64; 3], CliError> {
    let sides = match given {
        [l] => [*l; 3],
        [a, b, c] => [*a, *b, *c],
        _ => return Err(CliError::usage("--box takes one side or three")),
    };
    positive_sides(&sides)?;
    Ok(sides)
}

/// The sides of `--box` in 2D: one (a square) or two, finite and positive.
pub fn planar_sides(given: &[f64]) -> Result<[f64; 2], CliError> {
    let sides = match given {
        [l] => [*l; 2],
        [a, b] => [*a, *b],
        _ => return Err(CliError::usage("--box with --dim 2 takes one side or two")),
    };
    positive_sides(&sides)?;
    Ok(sides)
}

fn positive_sides(sides: &[f64]) -> Result<(), CliError> {
    match sides.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        Some(bad) => Err(CliError::usage(format!(
            "--box: sides must be finite and positive, got {bad}"
        ))),
        None => Ok(()),
    }
}

/// The three tilts of `--tilt` (clap takes exactly three).
pub fn three(tilts: &[f64]) -> [f64; 3] {
    [tilts[0], tilts[1], tilts[2]]
}

/// `--threads`, or all cores.
pub fn threads_or_all(threads: Option<u16>) -> usize {
    threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |t| t as usize,
    )
}
