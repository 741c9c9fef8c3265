//! Dense random packings in a periodic cube, two ways to the jamming
//! point ([`Protocol`]), both minimising the harmonic overlap energy
//! ([`crate::relax`]) with the box fixed and the diameters changed:
//!
//! - From above ([`from_above`], the default): one over-compressed state
//!   at a moderate pressure, minimised to force balance, then the
//!   pressure stepped down decade by decade, each new diameter chosen from
//!   the measured pressure (linear in phi - phi_J for harmonic contacts),
//!   until the largest overlap is below a tenth of the smallest contact
//!   tolerance analysed; the overlaps left are then removed by shrinking
//!   the diameter by the largest of them, so the packing is the force
//!   network of a jammed state with every force-bearing contact within
//!   that overlap of touching.
//! - Step halving (the modified mechanical contraction method, the design
//!   notes' "Modified MCM packing"): the diameters grow and each growth
//!   step is relaxed; when a step cannot be relaxed (the energy stops at a
//!   plateau above zero: jammed) the box is enlarged by that step and the
//!   step halved, for a fixed number of such rounds. The volume fraction
//!   climbs to a plateau, and the packing returned is the last relaxed
//!   state: hard spheres within the overlap tolerance, their contacts
//!   within about the last step of touching.
//!
//! Spheres of unequal sizes ([`Sizes`]) follow the same protocols: every
//! diameter is its relative size times the common diameter.

pub mod from_above;

use crate::geom::neighbours::{min_image, pairs};
use crate::geom::vector::{norm2, Vec3};
use crate::relax::{contact, minimise, Outcome, RelaxParams, Relaxation, System};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The spheres' sizes, relative to their mean diameter.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum Sizes {
    #[default]
    Equal,
    /// Diameters log-normal: ln d has standard deviation `sigma`.
    Lognormal { sigma: f64 },
    /// Two sizes: a number fraction `fraction` of spheres `ratio` times
    /// the diameter of the others (the first spheres are the large ones).
    Bidisperse { ratio: f64, fraction: f64 },
    /// One diameter per sphere, as given (in any unit).
    Given { diameters: Vec<f64> },
}

/// Why sizes cannot make a packing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SizeError {
    #[error("the log-normal sigma must be positive and at most 1, got {0}")]
    Sigma(f64),
    #[error("the bidisperse size ratio must be at least 1 (large to small), got {0}")]
    Ratio(f64),
    #[error("the bidisperse fraction of large spheres must be within 0 and 1, got {0}")]
    Fraction(f64),
    #[error("diameter {index} (counting from 0) must be positive, got {value}")]
    Diameter { index: usize, value: f64 },
    #[error("{given} diameters given for {spheres} spheres")]
    Count { given: usize, spheres: usize },
    #[error("the largest sphere, {largest:.3} mean diameters, needs at least {needed} spheres to fit the periodic box (the pair list's reach must stay below half the box), not {spheres}")]
    TooFew {
        largest: f64,
        needed: usize,
        spheres: usize,
    },
}

impl Sizes {
    /// Every sphere's diameter relative to the mean (empty for equal
    /// spheres), drawn from its own stream of the seed so that the random
    /// start is the same whatever the sizes.
    pub fn relative(&self, n: usize, seed: u64) -> Result<Vec<f64>, SizeError> {
        let raw: Vec<f64> = match self {
            Sizes::Equal => return Ok(Vec::new()),
            &Sizes::Lognormal { sigma } => {
                if !(sigma > 0.0 && sigma <= 1.0) {
                    return Err(SizeError::Sigma(sigma));
                }
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(1);
                (0..n)
                    .map(|_| (sigma * standard_normal(&mut rng)).exp())
                    .collect()
            }
            &Sizes::Bidisperse { ratio, fraction } => {
                if !(ratio.is_finite() && ratio >= 1.0) {
                    return Err(SizeError::Ratio(ratio));
                }
                if !(0.0..=1.0).contains(&fraction) {
                    return Err(SizeError::Fraction(fraction));
                }
                let large = (fraction * n as f64).round() as usize;
                (0..n)
                    .map(|i| if i < large { ratio } else { 1.0 })
                    .collect()
            }
            Sizes::Given { diameters } => {
                if diameters.len() != n {
                    return Err(SizeError::Count {
                        given: diameters.len(),
                        spheres: n,
                    });
                }
                if let Some((index, &value)) = diameters
                    .iter()
                    .enumerate()
                    .find(|(_, d)| !(d.is_finite() && **d > 0.0))
                {
                    return Err(SizeError::Diameter { index, value });
                }
                diameters.clone()
            }
        };
        let mean = raw.iter().sum::<f64>() / n as f64;
        Ok(raw.iter().map(|d| d / mean).collect())
    }
}

/// A standard normal deviate (Box-Muller, one of the pair): 1 - u lies in
/// (0, 1], so the log is finite.
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.random(), rng.random());
    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Fewest spheres whose periodic cube keeps the pair list's largest reach,
/// (largest size + skin) diameters, below half the box at any density up
/// to 0.74 (equal spheres: [`MIN_SPHERES`]).
fn fewest_spheres(sizes: &[f64]) -> usize {
    if sizes.is_empty() {
        return MIN_SPHERES;
    }
    let n = sizes.len() as f64;
    let largest = sizes.iter().copied().fold(0.0, f64::max);
    let cubes = sizes.iter().map(|s| s.powi(3)).sum::<f64>() / n;
    // d / side = (6 phi / (pi n <s^3>))^(1/3); reach = d (largest + skin).
    let reach = largest + crate::relax::tuning::SKIN;
    let needed = 8.0 * reach.powi(3) * 6.0 * 0.74 / (std::f64::consts::PI * cubes);
    (needed.ceil() as usize).max(MIN_SPHERES)
}

/// How a packing reaches its jamming point (see the module notes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// Over-compressed, then the pressure stepped down to near zero.
    #[default]
    FromAbove,
    /// Growth steps from below, the step halved at each jammed one.
    Halving,
}

impl Protocol {
    pub const ALL: [Protocol; 2] = [Protocol::FromAbove, Protocol::Halving];

    pub fn name(&self) -> &'static str {
        match self {
            Protocol::FromAbove => "from-above",
            Protocol::Halving => "halving",
        }
    }

    /// What made packings saved before protocols were named.
    fn unnamed() -> Protocol {
        Protocol::Halving
    }
}

impl std::str::FromStr for Protocol {
    type Err = String;

    fn from_str(s: &str) -> Result<Protocol, String> {
        Protocol::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("no packing protocol {s:?} (from-above or halving)"))
    }
}

/// The protocol from above's parameters, each with the reason for its
/// default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FromAbove {
    /// Volume fraction of the first over-compressed state. Default 0.66:
    /// about 0.02 above where random packings of equal spheres jam (0.64),
    /// a pressure of about 1e-2 of the contact stiffness (p is about
    /// 0.6 (phi - phi_J) there), where a minimisation converges fast.
    pub phi: f64,
    /// Raised by this while the state reached relaxes instead (sizes that
    /// jam denser). Default 0.02: one such pressure at a time.
    pub raise: f64,
    /// Pressure aimed at from one state to the next, relative to the
    /// last. Default 0.1, a decade: the landing is then 90 % of the way
    /// to jamming, and an estimate of the distance that is off by less
    /// than a tenth still lands jammed.
    pub ratio: f64,
    /// The last state's largest overlap, relative to the pair's contact
    /// distance. Default 1e-7: a decade below the smallest contact
    /// tolerance analysed (1e-6), so that once the overlaps are removed
    /// the whole force network counts as contacts there.
    pub overlap: f64,
    /// When a minimisation stops: relaxed (a landing below jamming), or
    /// forces balanced to `balance` of the mean contact force, with no
    /// plateau rule (`window` 0: above jamming the energy settles long
    /// before the forces balance). The balance is the halving's 1e-4: a
    /// residual force of b times the mean contact force f moves the
    /// contacts by about b f / sqrt(k) along a mode of stiffness k, and
    /// the softest modes stiffen like the pressure (k ~ p ~ f), so the
    /// contacts err by about b sqrt(p): 1e-8 at the last pressure, a
    /// decade below its overlaps.
    pub relax: RelaxParams,
}

impl Default for FromAbove {
    fn default() -> FromAbove {
        FromAbove {
            phi: 0.66,
            raise: 0.02,
            ratio: 0.1,
            overlap: 1e-7,
            relax: RelaxParams {
                window: 0,
                ..RelaxParams::default()
            },
        }
    }
}

/// The parameters, each with the reason for its default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackingParams {
    pub spheres: usize,
    pub seed: u64,
    /// How the jamming point is reached (packings saved before protocols
    /// were named: halving).
    #[serde(default = "Protocol::unnamed")]
    pub protocol: Protocol,
    /// The protocol from above's parameters.
    #[serde(default)]
    pub from_above: FromAbove,
    /// The size distribution (default: equal spheres).
    #[serde(default)]
    pub sizes: Sizes,
    /// Volume fraction of the random start (sequential random insertion,
    /// no overlaps). Default 0.05: far below where insertion slows down.
    pub initial_phi: f64,
    /// Halving: first relative growth of the diameter per step. Default 0.01: the
    /// overlaps a step makes are at most 1 % of a diameter, so no two
    /// spheres can pass through each other while they are removed.
    pub growth: f64,
    /// Halving: when a relaxation stops: overlap tolerance, force balance
    /// of a jammed plateau, iteration bound ([`RelaxParams`]'s defaults).
    pub relax: RelaxParams,
    /// Halving: rounds of box enlargement (each halves the growth step). Default 16:
    /// the last growth step is 0.01 / 2^16, about 1.5e-7 of a diameter, so
    /// spheres that touch in the jammed state are within that of contact in
    /// the packing, below the smallest contact tolerance analysed (1e-6).
    pub rounds: u32,
}

impl PackingParams {
    pub fn new(spheres: usize, seed: u64) -> PackingParams {
        PackingParams {
            spheres,
            seed,
            protocol: Protocol::default(),
            from_above: FromAbove::default(),
            sizes: Sizes::Equal,
            initial_phi: 0.05,
            growth: 0.01,
            relax: RelaxParams::default(),
            rounds: 16,
        }
    }
}

/// Fewest spheres a packing takes: the pair list's reach (1.15 diameters)
/// must stay below half the box at any density up to 0.74.
pub const MIN_SPHERES: usize = 32;

/// Spheres of a packing when none are asked for: 1000 take about ten
/// seconds on one core, their volume fraction about 0.001 below that of
/// 10 000 (README, "Packings").
pub const DEFAULT_SPHERES: usize = 1000;

/// The schema of the packing document (`vorocage packing --out`).
pub const SCHEMA: &str = "vorocage-packing/1";

/// One point of the volume fraction against the diameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub diameter: f64,
    pub side: f64,
    pub phi: f64,
}

/// One relaxation of the protocol: where, how it ended, at what cost.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    pub phi: f64,
    pub outcome: Outcome,
    pub iterations: u64,
    /// Energy per sphere at the end (U = sum (1 - r/d)^2).
    pub energy: f64,
    /// From above: the pressure at the end ([`from_above::Contacts`]) and
    /// the jamming density it points to on its own
    /// (its `jamming_diameter`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_j: Option<f64>,
}

/// Where a run stands after a round, for a progress line: the volume
/// fraction of its last relaxed (halving) or force-balanced (from above)
/// state, and from above that state's pressure and the jamming density
/// it points to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Round {
    pub round: u32,
    pub phi: f64,
    pub pressure: Option<f64>,
    pub phi_j: Option<f64>,
}

/// A finished packing: positions in [0, side)^3, all spheres of `diameter`
/// or, for unequal sizes, of `diameters` (whose mean is `diameter`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    pub params: PackingParams,
    pub side: f64,
    pub diameter: f64,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub diameters: Vec<f64>,
    pub phi: f64,
    /// Largest overlap left, relative to the pair's contact distance.
    pub max_overlap: f64,
    pub positions: Vec<Vec3>,
    /// The volume fraction against the diameter: every relaxed state
    /// (halving), every balanced one and the last (from above).
    pub curve: Vec<CurvePoint>,
    /// Growth steps (halving) or states minimised (from above).
    pub growth_steps: u64,
    /// FIRE iterations over all relaxations.
    pub iterations: u64,
    /// Relaxations that reached the iteration bound (counted as jammed).
    pub unconverged: u64,
    /// Energy per sphere of the last jammed state (U = sum (1 - r/d)^2).
    pub jammed_energy: f64,
    /// From above: the pressure of the last state, before its overlaps
    /// were removed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
    /// Every relaxation in order.
    pub steps: Vec<Step>,
}

/// The volume fraction of n spheres of mean cubed size `cubes` times d^3.
fn phi_of(n: usize, cubes: f64, d: f64, side: f64) -> f64 {
    n as f64 * std::f64::consts::PI / 6.0 * d.powi(3) * cubes / side.powi(3)
}

/// Where a packing run stands between two growth steps: all that the
/// protocol carries from one step to the next (a relaxation starts from
/// the positions alone), so that a run resumed from it ends exactly as the
/// uninterrupted run, to the last bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    pub params: PackingParams,
    /// Growth rounds done (jammed steps met).
    pub round: u32,
    positions: Vec<Vec3>,
    side: f64,
    diameter: f64,
    growth: f64,
    /// The last relaxed state: what the packing will be.
    good: Vec<Vec3>,
    good_side: f64,
    good_diameter: f64,
    curve: Vec<CurvePoint>,
    growth_steps: u64,
    iterations: u64,
    unconverged: u64,
    jammed_energy: f64,
    steps: Vec<Step>,
    /// From above: the share of the aimed step taken next (halved after
    /// each landing below jamming, 1 after one above), and whether the
    /// last state is reached.
    #[serde(default = "one")]
    step_share: f64,
    #[serde(default)]
    finished: bool,
    /// From above: the force-balanced state before the last one (none
    /// yet: empty), whose difference with it predicts the next.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    before: Vec<Vec3>,
    #[serde(default)]
    before_diameter: f64,
}

fn one() -> f64 {
    1.0
}

impl Progress {
    /// The random start of `params`, before the first growth step.
    pub fn start(params: &PackingParams) -> Result<Progress, SizeError> {
        let n = params.spheres;
        let sizes = params.sizes.relative(n, params.seed)?;
        let needed = fewest_spheres(&sizes);
        if n < needed {
            let largest = sizes.iter().copied().fold(1.0, f64::max);
            return Err(SizeError::TooFew {
                largest,
                needed,
                spheres: n,
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        // Unit number density: side n^(1/3).
        let side = (n as f64).cbrt();
        let cubes = mean_cube(&sizes);
        let d = (6.0 * params.initial_phi / (std::f64::consts::PI * cubes)).cbrt();
        let positions = random_start(n, side, d, &sizes, &mut rng);
        Ok(Progress {
            params: params.clone(),
            round: 0,
            good: positions.clone(),
            positions,
            side,
            diameter: d,
            growth: params.growth,
            good_side: side,
            good_diameter: d,
            curve: vec![CurvePoint {
                diameter: d,
                side,
                phi: phi_of(n, cubes, d, side),
            }],
            growth_steps: 0,
            iterations: 0,
            unconverged: 0,
            jammed_energy: 0.0,
            steps: Vec::new(),
            step_share: 1.0,
            finished: false,
            before: Vec::new(),
            before_diameter: 0.0,
        })
    }

    /// The saved form: JSON tagged with [`PROGRESS_SCHEMA`] (numbers
    /// written so that they read back to the same bits).
    pub fn to_json(&self) -> String {
        serde_json::json!({"schema": PROGRESS_SCHEMA, "progress": self}).to_string()
    }

    /// Reads [`to_json`](Self::to_json)'s form back, checking that it is
    /// whole: as many positions as spheres, all finite, in a box of
    /// positive size.
    pub fn from_json(text: &str) -> Result<Progress, String> {
        #[derive(Deserialize)]
        struct Saved {
            schema: String,
            progress: Progress,
        }
        let saved: Saved = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if saved.schema != PROGRESS_SCHEMA {
            return Err(format!(
                "schema {:?}, expected {PROGRESS_SCHEMA:?}",
                saved.schema
            ));
        }
        let p = saved.progress;
        let n = p.params.spheres;
        let finite = |q: &[Vec3]| q.iter().flatten().all(|x| x.is_finite());
        let positive = [
            p.side,
            p.diameter,
            p.good_side,
            p.good_diameter,
            p.growth,
            p.step_share,
        ]
        .iter()
        .all(|&x| x.is_finite() && x > 0.0);
        for (what, q) in [("positions", &p.positions), ("relaxed positions", &p.good)] {
            if q.len() != n {
                return Err(format!("{what} of {} spheres, not {n}", q.len()));
            }
        }
        if !(p.before.is_empty() || p.before.len() == n && p.before_diameter > 0.0) {
            return Err(format!(
                "earlier positions of {} spheres, not {n}",
                p.before.len()
            ));
        }
        if !(finite(&p.positions) && finite(&p.good) && finite(&p.before) && positive) {
            return Err("a position or size that is not finite and positive".into());
        }
        Ok(p)
    }

    /// Whether the run has done all its rounds (halving) or reached its
    /// last state (from above).
    pub fn is_done(&self) -> bool {
        match self.params.protocol {
            Protocol::Halving => self.round >= self.params.rounds,
            Protocol::FromAbove => self.finished,
        }
    }

    fn keep(&mut self) {
        self.good.clone_from(&self.positions);
        (self.good_side, self.good_diameter) = (self.side, self.diameter);
    }

    fn restore(&mut self) {
        self.positions.clone_from(&self.good);
        (self.side, self.diameter) = (self.good_side, self.good_diameter);
    }
}

/// The schema tag of saved [`Progress`].
pub const PROGRESS_SCHEMA: &str = "vorocage-packing-progress/1";

/// The mean cube of the relative sizes (1 for equal spheres).
fn mean_cube(sizes: &[f64]) -> f64 {
    if sizes.is_empty() {
        1.0
    } else {
        sizes.iter().map(|s| s.powi(3)).sum::<f64>() / sizes.len() as f64
    }
}

/// Makes a packing; `on_round(round, phi)` reports progress.
pub fn pack(params: &PackingParams, on_round: &dyn Fn(u32, f64)) -> Result<Packing, SizeError> {
    resume_with(
        Progress::start(params)?,
        &|r: &Round| on_round(r.round, r.phi),
        &mut |_| {},
    )
}

/// Runs a packing on from `progress`, handing `save` the progress after
/// every relaxation (to keep, for a later resume: [`ProgressFile`]) and
/// `on_round` each round.
pub fn resume_with(
    mut progress: Progress,
    on_round: &dyn Fn(&Round),
    save: &mut dyn FnMut(&Progress),
) -> Result<Packing, SizeError> {
    let params = progress.params.clone();
    let n = params.spheres;
    let sizes = params.sizes.relative(n, params.seed)?;
    match params.protocol {
        Protocol::Halving => halving(&mut progress, &sizes, on_round, save),
        Protocol::FromAbove => from_above::run(&mut progress, &sizes, on_round, save),
    }
    let Progress {
        good: positions,
        good_side: side,
        good_diameter: d,
        ..
    } = progress;
    let max_overlap = max_overlap(&positions, side, d, &sizes);
    let pressure = progress
        .steps
        .iter()
        .rev()
        .find(|s| s.outcome != Outcome::Relaxed)
        .and_then(|s| s.pressure);
    Ok(Packing {
        params,
        side,
        diameter: d,
        diameters: sizes.iter().map(|s| d * s).collect(),
        phi: phi_of(n, mean_cube(&sizes), d, side),
        max_overlap,
        positions,
        curve: progress.curve,
        growth_steps: progress.growth_steps,
        iterations: progress.iterations,
        unconverged: progress.unconverged,
        jammed_energy: progress.jammed_energy,
        pressure,
        steps: progress.steps,
    })
}

/// Why saved progress cannot be resumed.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not the saved progress of a packing ({reason}); remove it to start afresh", path.display())]
    NotProgress { path: PathBuf, reason: String },
    #[error("{}: the progress of another packing (its spheres, seed, sizes or protocol differ from this one's); remove it to start afresh", path.display())]
    Other { path: PathBuf },
    #[error(transparent)]
    Sizes(#[from] SizeError),
}

/// The file a packing run keeps its progress in, and the policy of its
/// use: a run resumes from it only when it holds the progress of the same
/// parameters (anything else there is refused, never overwritten, so that
/// no run is lost by a mistyped parameter), and saves to it no more often
/// than its cost allows ([`ProgressFile::offer`]).
pub struct ProgressFile {
    path: PathBuf,
    last: std::time::Instant,
    /// The time the last save took.
    cost: std::time::Duration,
}

impl ProgressFile {
    /// A save at most this often: a run stopped loses at most this much
    /// and the relaxation under way.
    pub const EVERY: std::time::Duration = std::time::Duration::from_secs(60);
    /// And at most this share of the run's time: a save of 1e6 spheres
    /// (113 MB of JSON) takes about 1.6 s, so on a slow disk the interval
    /// grows instead of the run's time.
    pub const SHARE: f64 = 0.01;

    pub fn new(path: &Path) -> ProgressFile {
        ProgressFile {
            path: path.to_path_buf(),
            last: std::time::Instant::now(),
            cost: std::time::Duration::ZERO,
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The saved progress of an interrupted run of `params`, if the file
    /// holds one; an error if it is unreadable or of another packing.
    pub fn saved(&self, params: &PackingParams) -> Result<Option<Progress>, ResumeError> {
        let path = self.path.clone();
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => return Err(ResumeError::Read { path, source }),
        };
        let progress = Progress::from_json(&text).map_err(|reason| ResumeError::NotProgress {
            path: path.clone(),
            reason,
        })?;
        if progress.params != *params {
            return Err(ResumeError::Other { path });
        }
        Ok(Some(progress))
    }

    /// Where a run of `params` starts: its saved progress, else its
    /// random start; and whether it resumes.
    pub fn start(&self, params: &PackingParams) -> Result<(Progress, bool), ResumeError> {
        Ok(match self.saved(params)? {
            Some(p) => (p, true),
            None => (Progress::start(params)?, false),
        })
    }

    /// Saves `progress` if [`EVERY`](Self::EVERY) has passed since the last
    /// save and the last save's cost is within [`SHARE`](Self::SHARE) of
    /// the time since; a finished run is not saved (its result is).
    pub fn offer(&mut self, progress: &Progress) -> std::io::Result<()> {
        let since = self.last.elapsed();
        if progress.is_done()
            || since < Self::EVERY
            || self.cost.as_secs_f64() > Self::SHARE * since.as_secs_f64()
        {
            return Ok(());
        }
        let start = std::time::Instant::now();
        let written = crate::io::atomic::write_atomic(&self.path, progress.to_json().as_bytes());
        self.last = std::time::Instant::now();
        self.cost = self.last - start;
        written
    }

    /// Removes the file once the run's result is written.
    pub fn remove(&self) -> std::io::Result<()> {
        match std::fs::remove_file(&self.path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
            _ => Ok(()),
        }
    }
}

/// Minimises the current positions at the current size and records the
/// step; the relaxation's outcome.
fn relax(s: &mut Progress, sizes: &[f64], params: &RelaxParams) -> Relaxation {
    let system = System {
        sizes,
        ..System::spheres(Some([s.side; 3]), s.diameter)
    };
    let r = minimise(&mut s.positions, &system, params);
    s.iterations += r.iterations;
    s.steps.push(Step {
        phi: phi_of(s.params.spheres, mean_cube(sizes), s.diameter, s.side),
        outcome: r.outcome,
        iterations: r.iterations,
        energy: r.energy,
        pressure: None,
        phi_j: None,
    });
    s.unconverged += (r.outcome == Outcome::Unconverged) as u64;
    if r.outcome != Outcome::Relaxed {
        s.jammed_energy = r.energy;
    }
    r
}

/// The step-halving protocol, on to its last round.
fn halving(
    progress: &mut Progress,
    sizes: &[f64],
    on_round: &dyn Fn(&Round),
    save: &mut dyn FnMut(&Progress),
) {
    let params = progress.params.relax;
    let relaxed = |s: &mut Progress| relax(s, sizes, &params).outcome == Outcome::Relaxed;
    let phi = |s: &Progress| phi_of(s.params.spheres, mean_cube(sizes), s.diameter, s.side);
    while !progress.is_done() {
        let s = &mut *progress;
        s.diameter *= 1.0 + s.growth;
        s.growth_steps += 1;
        if relaxed(s) {
            s.keep();
            s.curve.push(CurvePoint {
                diameter: s.diameter,
                side: s.side,
                phi: phi(s),
            });
        } else {
            // Jammed: enlarge the box by the step that failed, halve the step.
            s.round += 1;
            let scale = 1.0 + s.growth;
            for q in s.positions.iter_mut() {
                *q = q.map(|x| x * scale);
            }
            s.side *= scale;
            s.growth *= 0.5;
            if relaxed(s) {
                s.keep();
            } else {
                s.restore();
            }
            on_round(&Round {
                round: s.round,
                phi: phi(s),
                pressure: None,
                phi_j: None,
            });
        }
        save(progress);
    }
}

/// Random sequential insertion of n non-overlapping spheres (of diameters
/// d times `sizes`, when not empty).
fn random_start(n: usize, side: f64, d: f64, sizes: &[f64], rng: &mut ChaCha8Rng) -> Vec<Vec3> {
    let largest = sizes.iter().copied().fold(1.0, f64::max);
    let mut grid = PeriodicGrid::new(side, d * largest);
    let mut p: Vec<Vec3> = Vec::with_capacity(n);
    while p.len() < n {
        let q = [0, 1, 2].map(|_| rng.random::<f64>() * side);
        let i = p.len();
        if grid.near(&q).iter().all(|&j| {
            let dij = contact(d, sizes, i, j);
            distance2(&q, &p[j], side) >= dij * dij
        }) {
            grid.insert(&q, p.len());
            p.push(q);
        }
    }
    p
}

/// Minimum-image squared distance.
pub fn distance2(a: &Vec3, b: &Vec3, side: f64) -> f64 {
    norm2(&min_image(a, b, Some([side; 3])))
}

/// The largest overlap left, relative to the pair's contact distance (d,
/// or d times the pair's mean size).
pub fn max_overlap(p: &[Vec3], side: f64, d: f64, sizes: &[f64]) -> f64 {
    let largest = sizes.iter().copied().fold(1.0, f64::max);
    pairs(p, Some([side; 3]), d * largest)
        .iter()
        .map(|&(i, j)| {
            let dij = contact(d, sizes, i, j);
            (dij - distance2(&p[i], &p[j], side).sqrt()) / dij
        })
        .fold(0.0, f64::max)
}

/// Cells of side at least `reach` over the periodic cube, filled as the
/// random start inserts spheres; with fewer than three per side every
/// sphere is everyone's neighbour.
struct PeriodicGrid {
    per_side: usize,
    side: f64,
    cells: Vec<Vec<usize>>,
}

impl PeriodicGrid {
    fn new(side: f64, reach: f64) -> PeriodicGrid {
        let per_side = ((side / reach).floor() as usize).max(1);
        let per_side = if per_side < 3 { 1 } else { per_side };
        PeriodicGrid {
            per_side,
            side,
            cells: vec![Vec::new(); per_side.pow(3)],
        }
    }

    fn coords(&self, q: &Vec3) -> [usize; 3] {
        q.map(|x| {
            ((x.rem_euclid(self.side) / self.side * self.per_side as f64) as usize)
                .min(self.per_side - 1)
        })
    }

    fn insert(&mut self, q: &Vec3, i: usize) {
        let c = self.coords(q);
        let m = self.per_side;
        self.cells[(c[0] * m + c[1]) * m + c[2]].push(i);
    }

    fn near(&self, q: &Vec3) -> Vec<usize> {
        let m = self.per_side;
        if m == 1 {
            return self.cells[0].clone();
        }
        let c = self.coords(q);
        let mut out = Vec::new();
        for dx in [m - 1, 0, 1] {
            for dy in [m - 1, 0, 1] {
                for dz in [m - 1, 0, 1] {
                    let k = (((c[0] + dx) % m) * m + (c[1] + dy) % m) * m + (c[2] + dz) % m;
                    out.extend_from_slice(&self.cells[k]);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_packing_climbs_to_a_plateau_without_overlap() {
        let params = PackingParams {
            rounds: 8,
            protocol: Protocol::Halving,
            ..PackingParams::new(100, 3)
        };
        let packing = pack(&params, &|_, _| {}).unwrap();
        assert!(
            packing.max_overlap <= params.relax.overlap * 1.000001,
            "{}",
            packing.max_overlap
        );
        assert!(
            packing.phi > 0.5 && packing.phi < 0.7405,
            "phi {}",
            packing.phi
        );
        let curve = &packing.curve;
        assert!(curve.windows(2).all(|w| w[1].diameter > w[0].diameter));
        assert!(curve.first().unwrap().phi < 0.06);
        assert!(packing
            .positions
            .iter()
            .all(|q| q.iter().all(|&x| (0.0..packing.side).contains(&x))));
        assert_eq!(
            pack(&params, &|_, _| {}).unwrap(),
            packing,
            "a seed fixes the packing"
        );
    }

    /// The progress file resumes the same parameters only, refuses what
    /// is not progress, and saves nothing within a minute of its start nor
    /// a finished run.
    #[test]
    fn the_progress_file_resumes_its_own_packing_only() {
        let dir = std::env::temp_dir().join(format!("vorocage-progress-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.progress.json");
        let mut file = ProgressFile::new(&path);
        let params = PackingParams::new(64, 5);
        let (start, resumed) = file.start(&params).unwrap();
        assert!(!resumed && start == Progress::start(&params).unwrap());
        file.offer(&start).unwrap();
        assert!(!path.exists(), "saved within a minute of the start");
        std::fs::write(&path, start.to_json()).unwrap();
        let (again, resumed) = file.start(&params).unwrap();
        assert!(resumed && again == start);
        let other = PackingParams::new(64, 6);
        assert!(matches!(file.start(&other), Err(ResumeError::Other { .. })));
        std::fs::write(&path, "{}").unwrap();
        assert!(matches!(
            file.start(&params),
            Err(ResumeError::NotProgress { .. })
        ));
        file.remove().unwrap();
        file.remove().unwrap();
        assert!(!path.exists());
        std::fs::remove_dir(&dir).unwrap();
    }

    /// Every saved progress of a run, through its JSON.
    fn saves(params: &PackingParams) -> (Packing, Vec<String>) {
        let mut saved = Vec::new();
        let whole = resume_with(Progress::start(params).unwrap(), &|_| {}, &mut |p| {
            saved.push(p.to_json())
        })
        .unwrap();
        (whole, saved)
    }

    #[test]
    fn a_run_resumed_from_any_saved_step_ends_as_the_whole_run() {
        for protocol in Protocol::ALL {
            let params = PackingParams {
                rounds: 6,
                protocol,
                ..PackingParams::new(64, 5)
            };
            let (whole, saved) = saves(&params);
            assert_eq!(saved.len() as u64, whole.growth_steps);
            assert!(saved.len() >= 4, "{protocol:?}: {} saves", saved.len());
            for text in [&saved[0], &saved[saved.len() / 2], &saved[saved.len() - 2]] {
                let progress = Progress::from_json(text).unwrap();
                let resumed = resume_with(progress, &|_| {}, &mut |_| {}).unwrap();
                assert_eq!(resumed, whole, "resumed from {}", &text[..80]);
            }
        }
    }

    /// From above, each force-balanced state's pressure is about a decade
    /// below the last one's (the secant lands where it aims), the run
    /// ends once the largest overlap is below the target, and the
    /// packing is that state with its overlaps removed: the curve's last
    /// diameter, smaller by the last overlap, nothing overlapping.
    #[test]
    fn from_above_the_pressure_falls_by_decades_to_the_last_overlap() {
        let params = PackingParams::new(200, 7);
        let reported = std::cell::RefCell::new(Vec::new());
        let packing = resume_with(
            Progress::start(&params).unwrap(),
            &|r: &Round| reported.borrow_mut().push(*r),
            &mut |_| {},
        )
        .unwrap();
        let balanced: Vec<&Step> = packing
            .steps
            .iter()
            .filter(|s| s.outcome == Outcome::Jammed)
            .collect();
        assert!(balanced.len() >= 5, "{:?}", packing.steps);
        assert!((balanced[0].phi - params.from_above.phi).abs() < 1e-12);
        for w in balanced[1..].windows(2) {
            let fall = w[1].pressure.unwrap() / w[0].pressure.unwrap();
            assert!(fall > 0.02 && fall < 0.3, "{fall}: {:?}", packing.steps);
            assert!(w[1].phi < w[0].phi && w[1].phi > w[1].phi_j.unwrap());
        }
        let last = balanced.last().unwrap();
        assert_eq!(packing.pressure, last.pressure);
        assert!(packing.max_overlap < 1e-15, "{}", packing.max_overlap);
        assert!(packing.phi < last.phi && packing.phi > last.phi * (1.0 - 3e-7));
        let end = packing.curve.last().unwrap();
        assert_eq!((end.diameter, end.phi), (packing.diameter, packing.phi));
        let reported = reported.into_inner();
        assert_eq!(reported.len(), packing.steps.len());
        assert_eq!(reported.last().unwrap().pressure, last.pressure);
        assert_eq!(reported.last().unwrap().phi, packing.phi);
    }

    /// Spheres on a simple cubic lattice of spacing a, of diameter d > a:
    /// six contacts each of overlap d - a, pressure d (d - a) / a^2, and
    /// the overlaps vanish at d = a exactly.
    #[test]
    fn contacts_of_a_squeezed_lattice() {
        let (m, a, d) = (4, 1.25, 1.3);
        let mut p = Vec::new();
        for i in 0..m {
            for j in 0..m {
                for k in 0..m {
                    p.push([i, j, k].map(|x| x as f64 * a));
                }
            }
        }
        let side = m as f64 * a;
        let c = from_above::contacts(&p, side, d, &[]);
        assert!((c.pressure - d * (d - a) / (a * a)).abs() < 1e-12, "{c:?}");
        assert!((c.max_overlap - (d - a) / d).abs() < 1e-12, "{c:?}");
        assert!((c.jamming_diameter - a).abs() < 1e-12, "{c:?}");
        let loose = from_above::contacts(&p, side, 1.0, &[]);
        assert_eq!((loose.pressure, loose.max_overlap), (0.0, 0.0));
        assert_eq!(loose.jamming_diameter, 1.0);
    }

    #[test]
    fn protocols_are_named_and_read_back() {
        for p in Protocol::ALL {
            assert_eq!(p.name().parse::<Protocol>(), Ok(p));
            let text = serde_json::to_string(&p).unwrap();
            assert_eq!(text, format!("\"{}\"", p.name()));
        }
        assert!("fire"
            .parse::<Protocol>()
            .unwrap_err()
            .contains("from-above or halving"));
        assert_eq!(PackingParams::new(40, 1).protocol, Protocol::FromAbove);
        // Parameters saved before protocols were named: the halving's.
        let mut old = serde_json::to_value(PackingParams::new(40, 1)).unwrap();
        let fields = old.as_object_mut().unwrap();
        fields.remove("protocol");
        fields.remove("from_above");
        let read: PackingParams = serde_json::from_value(old).unwrap();
        assert_eq!(read.protocol, Protocol::Halving);
        assert_eq!(read.from_above, FromAbove::default());
    }

    #[test]
    fn saved_progress_is_read_back_whole_or_refused() {
        let (_, saved) = saves(&PackingParams {
            rounds: 2,
            ..PackingParams::new(40, 1)
        });
        let text = &saved[saved.len() / 2];
        let good = Progress::from_json(text).unwrap();
        assert_eq!(Progress::from_json(&good.to_json()).unwrap(), good);
        let mut short = good.clone();
        short.positions.pop();
        let mut short_relaxed = good.clone();
        short_relaxed.good.pop();
        let mut bad = good.clone();
        bad.side = 0.0;
        let mut other = serde_json::from_str::<serde_json::Value>(text).unwrap();
        other["schema"] = "vorocage-packing-progress/0".into();
        for (text, says) in [
            (short.to_json(), "positions of 39 spheres"),
            (short_relaxed.to_json(), "relaxed positions of 39 spheres"),
            (bad.to_json(), "not finite"),
            (other.to_string(), "schema"),
            (text[..text.len() / 2].to_string(), "EOF"),
        ] {
            let e = Progress::from_json(&text).unwrap_err();
            assert!(e.contains(says), "{e}");
        }
    }

    /// A bidisperse packing: the sizes as asked, no pair overlapping its
    /// own contact distance beyond the tolerance, denser than a gas.
    #[test]
    fn a_bidisperse_packing_keeps_its_sizes_apart() {
        let params = PackingParams {
            rounds: 6,
            sizes: Sizes::Bidisperse {
                ratio: 1.4,
                fraction: 0.5,
            },
            ..PackingParams::new(100, 2)
        };
        let packing = pack(&params, &|_, _| {}).unwrap();
        let ds = &packing.diameters;
        assert_eq!(ds.len(), 100);
        assert!((ds[0] / ds[99] - 1.4).abs() < 1e-12);
        assert_eq!(ds.iter().filter(|&&x| x == ds[0]).count(), 50);
        let mean = ds.iter().sum::<f64>() / 100.0;
        assert!((mean - packing.diameter).abs() < 1e-12 * mean);
        let sizes: Vec<f64> = ds.iter().map(|x| x / packing.diameter).collect();
        let (p, side, d) = (&packing.positions, packing.side, packing.diameter);
        let mut worst: f64 = 0.0;
        for i in 0..p.len() {
            for j in 0..i {
                let dij = contact(d, &sizes, i, j);
                worst = worst.max((dij - distance2(&p[i], &p[j], side).sqrt()) / dij);
            }
        }
        assert!(worst <= params.relax.overlap * 1.000001, "{worst}");
        assert_eq!(packing.max_overlap, worst.max(0.0));
        let volume: f64 = ds
            .iter()
            .map(|x| std::f64::consts::PI / 6.0 * x.powi(3))
            .sum();
        assert!((packing.phi - volume / side.powi(3)).abs() < 1e-12);
        assert!(packing.phi > 0.5 && packing.phi < 0.7, "{}", packing.phi);
    }

    #[test]
    fn sizes_are_drawn_and_checked() {
        let lognormal = Sizes::Lognormal { sigma: 0.2 };
        let s = lognormal.relative(20_000, 1).unwrap();
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        assert!((mean - 1.0).abs() < 1e-12);
        let logs: Vec<f64> = s.iter().map(|x| x.ln()).collect();
        let m = logs.iter().sum::<f64>() / logs.len() as f64;
        let sd = (logs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / logs.len() as f64).sqrt();
        assert!((sd - 0.2).abs() < 0.005, "{sd}");
        assert_eq!(lognormal.relative(100, 1), lognormal.relative(100, 1));
        assert_ne!(lognormal.relative(100, 1), lognormal.relative(100, 2));
        assert_eq!(Sizes::Equal.relative(100, 1), Ok(Vec::new()));
        let given = Sizes::Given {
            diameters: vec![2.0, 4.0],
        };
        assert_eq!(given.relative(2, 0), Ok(vec![2.0 / 3.0, 4.0 / 3.0]));
        assert_eq!(
            given.relative(3, 0),
            Err(SizeError::Count {
                given: 2,
                spheres: 3
            })
        );
        let bad = |sizes: Sizes| sizes.relative(100, 0).unwrap_err();
        assert_eq!(
            bad(Sizes::Lognormal { sigma: -1.0 }),
            SizeError::Sigma(-1.0)
        );
        assert!(matches!(
            bad(Sizes::Lognormal { sigma: f64::NAN }),
            SizeError::Sigma(_)
        ));
        assert_eq!(
            bad(Sizes::Bidisperse {
                ratio: 0.5,
                fraction: 0.5
            }),
            SizeError::Ratio(0.5)
        );
        assert_eq!(
            bad(Sizes::Bidisperse {
                ratio: 2.0,
                fraction: 1.5
            }),
            SizeError::Fraction(1.5)
        );
        let mut diameters = vec![1.0; 100];
        diameters[7] = 0.0;
        assert_eq!(
            bad(Sizes::Given { diameters }),
            SizeError::Diameter {
                index: 7,
                value: 0.0
            }
        );
        // One sphere 10 times the others needs a box that holds it.
        let mut diameters = vec![1.0; 40];
        diameters[0] = 10.0;
        let params = PackingParams {
            sizes: Sizes::Given { diameters },
            ..PackingParams::new(40, 1)
        };
        assert!(matches!(
            pack(&params, &|_, _| {}),
            Err(SizeError::TooFew { spheres: 40, .. })
        ));
    }
}
