//! The work of `vorocage analyze` on one frame of a packing file, as a
//! library function: the report analyses its reference packings with it,
//! exactly as the command does.

use crate::analysis::packing::{analyse_spheres, bounds, inside_margin, PackingSummary, PerSphere};
use crate::analysis::stats::Bootstrap;
use crate::cluster::mcm::MCM_CONTACT_TOL;
use crate::io::points as input;
use crate::io::sample::{common_diameter, Sample};
use crate::voronoi::VoronoiError;
use std::path::Path;

/// How a packing is analysed (the options of `vorocage analyze`).
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyzeOptions {
    /// The periodic box, overriding the file's.
    pub sides: Option<[f64; 3]>,
    pub contact_tol: f64,
    /// The diameter, overriding the file's.
    pub diameter: Option<f64>,
    pub margin: f64,
    /// Ignore the file's box.
    pub finite: bool,
    /// Soft spheres: overlaps expected, phi above 1 accepted.
    pub soft: bool,
    pub bootstrap: Option<Bootstrap>,
}

impl Default for AnalyzeOptions {
    /// The defaults of `vorocage analyze`: contacts within 1e-4 of a
    /// diameter (the packing's and MCM clusters' tolerance), a margin of
    /// two diameters for finite samples, the usual bootstrap with seed 1.
    fn default() -> AnalyzeOptions {
        AnalyzeOptions {
            sides: None,
            contact_tol: MCM_CONTACT_TOL,
            diameter: None,
            margin: 2.0,
            finite: false,
            soft: false,
            bootstrap: Some(Bootstrap::usual(1)),
        }
    }
}

/// One frame analysed: its summary and spheres, the diameter and the box.
pub struct AnalysedFrame {
    pub summary: PackingSummary,
    pub spheres: PerSphere,
    /// The spheres' positions in the file's coordinates.
    pub file_positions: Vec<[f64; 3]>,
    pub diameter: f64,
    pub sides: Option<[f64; 3]>,
    pub format: &'static str,
}

/// Points more than a box side outside the periodic box, said in words:
/// they are wrapped into it, which is rarely what a user meant.
pub fn outside_box_warning(name: &str, points: &[[f64; 3]], sides: [f64; 3]) -> Option<String> {
    let outside = points
        .iter()
        .filter(|p| (0..3).any(|k| p[k] < -sides[k] || p[k] >= 2.0 * sides[k]))
        .count();
    (outside > 0).then(|| {
        format!(
            "{name}: {outside} of {} points lie more than a box side outside the box {sides:?}; they are wrapped into it (is the box right?)",
            points.len()
        )
    })
}

/// Analyses `sample`, a frame of the file at `path`, as `vorocage analyze`
/// does; `name` names it in messages, `warn` hears what is doubtful but
/// not wrong.
pub fn analyse_sample(
    path: &Path,
    name: &str,
    sample: Sample,
    args: &AnalyzeOptions,
    warn: &mut dyn FnMut(String),
) -> Result<AnalysedFrame, String> {
    let (contact_tol, margin) = (args.contact_tol, args.margin);
    let d = common_diameter(path, &sample, args.diameter).map_err(|e| e.to_string())?;
    let sides = match (args.sides, args.finite) {
        (Some(given), _) => Some(given),
        (None, true) => None,
        (None, false) => {
            if let Some(boundary) = &sample.partly_periodic {
                return Err(format!(
                    "{name}: {boundary}: boxes periodic in some axes only are not supported; pass --box to treat the sample as periodic in all three, or --finite to analyse it as a finite sample"
                ));
            }
            sample.sides
        }
    };
    if let Some(l) = sides {
        if l.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(format!("the box sides must be positive, got {l:?}"));
        }
        if let Some(w) = outside_box_warning(name, &sample.positions, l) {
            warn(w);
        }
    }
    let scaled: Vec<[f64; 3]> = sample.positions.iter().map(|p| p.map(|x| x / d)).collect();
    let scaled_sides = sides.map(|l| l.map(|x| x / d));
    if sides.is_none() && inside_margin(&scaled, margin).is_empty() {
        let [lo, hi] = bounds(&scaled);
        let span = [0, 1, 2].map(|k| format!("{:.3}", hi[k] - lo[k]));
        return Err(format!(
            "{name}: no sphere is {margin} diameters or more from the sample's edge (its centres span {} diameters); pass a smaller margin (--margin)",
            span.join(" x ")
        ));
    }
    let explained = |e: VoronoiError| {
        let place = |i: usize| sample.describe(path, i);
        let scaled = if d == 1.0 {
            String::new()
        } else {
            format!(" (coordinates divided by the diameter {d})")
        };
        format!(
            "{name}: {}{scaled}",
            input::explain(&e, sides.is_some(), &place)
        )
    };
    let (summary, spheres) =
        analyse_spheres(&scaled, scaled_sides, contact_tol, margin, args.bootstrap)
            .map_err(explained)?;
    let o = summary.overlaps;
    let phi = summary
        .phi_global
        .or(summary.all.phi_ratio.map(|e| e.mean))
        .unwrap_or(0.0);
    if !args.soft && phi > 1.0 {
        return Err(format!(
            "{name}: volume fraction {phi:.4} > 1: spheres of diameter {d} overlap so much that they fill more than the space ({} pairs overlap, the deepest by {:.3} diameters); is the diameter right? Say the spheres are soft (--soft; soft=True in Python) to analyse them anyway",
            o.pairs, o.largest
        ));
    }
    if !args.soft && o.largest > contact_tol {
        warn(format!(
            "{name}: {} pairs overlap, the deepest by {:.3e} diameters (mean {:.3e}), beyond the contact tolerance {contact_tol:e}; hard spheres should not overlap: they are counted as contacts (say the spheres are soft, --soft or soft=True in Python, if they are)",
            o.pairs, o.largest, o.mean
        ));
    }
    let file_positions = sample
        .positions
        .iter()
        .map(|p| [0, 1, 2].map(|k| p[k] + sample.origin[k]))
        .collect();
    Ok(AnalysedFrame {
        summary,
        spheres,
        file_positions,
        diameter: d,
        sides,
        format: sample.format,
    })
}
