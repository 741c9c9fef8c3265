//! The jamming point from above. Below jamming a minimisation slows down
//! without bound as the jamming density is approached (the relaxation
//! time grows like (phi_J - phi)^-2), and a jammed state can only be told
//! by waiting out its energy's plateau; above it, at a pressure p, the
//! softest modes stiffen like p (frequencies like p^(1/2)), so a
//! minimisation to force balance ends, and its end is told by the forces
//! alone. So: one state over-compressed to a moderate pressure, minimised
//! to force balance; then the diameter shrunk state by state, each time
//! to where the pressure should fall by a decade, until the largest
//! overlap is below the target; then the overlaps removed by shrinking the
//! diameter by the largest of them (every other contact is then a gap no
//! larger than that overlap).
//!
//! The next diameter comes from the measured pressure: for harmonic
//! contacts p is linear in phi - phi_J near jamming, so the last two
//! states give the distance to phi_J by a secant; so does the last state
//! alone, by the envelope theorem ([`Contacts::jamming_diameter`]). The
//! step takes the smaller of the two distances (the floor: a landing
//! below jamming relaxes, slowly, and is thrown away), and after a landing
//! below jamming half as much of it.
//!
//! Why this and not the other ways to a state at a given pressure. FIRE
//! with the box as a degree of freedom at fixed pressure (enthalpy
//! minimisation) reaches the target pressure in one minimisation, but the
//! fixed-volume minimisations here land within a few per cent of each
//! aimed pressure already (p is linear in phi), and a decade down needs no
//! exact pressure; the box variable would add a global coordinate whose
//! mass must be tuned against the particles' and whose coupling to the
//! nearly free compression mode near p = 0 slows FIRE's last decades. An
//! L-BFGS polish measured here cost twice a FIRE step per evaluation for a
//! third fewer evaluations (benches/README.md, "Packings and MCM
//! clusters"): no gain. A linear-programming finish (sequential LP on the
//! contact network) makes a hard-sphere packing exactly jammed, but the
//! force-balanced network at the last pressure already is one: the
//! shrink leaves it as contacts within the last overlap, and the
//! diagnostics (isostatic non-rattler contact number, the balls' proven
//! collective jamming) check it; an LP over a million spheres' contacts
//! would cost more than the whole protocol.

use super::{mean_cube, phi_of, relax, CurvePoint, FromAbove, Progress, Round, Step};
use crate::geom::neighbours::{min_image, pairs};
use crate::geom::vector::Vec3;
use crate::relax::{contact, Outcome};

/// The contact forces of a state of unit-stiffness harmonic contacts
/// (energy 1/2 sum of overlap^2), over its pairs in sorted order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contacts {
    /// The virial pressure d sum(overlap r) / (3 V), in units of the
    /// contact stiffness over the diameter (for the energy
    /// e/2 sum (1 - r/d)^2, p d^3 / e).
    pub pressure: f64,
    /// The largest overlap, relative to its pair's contact distance.
    pub max_overlap: f64,
    /// Where the overlaps would vanish: near jamming the energy at its
    /// minimum is A (d - d_J)^2, and its derivative in d is the sum of the
    /// overlaps times the pairs' sizes (the envelope theorem), so
    /// d - d_J = sum overlap^2 / sum overlap s_ij. The diameter itself
    /// when nothing overlaps.
    pub jamming_diameter: f64,
}

/// The smallest share of an aimed step tried after landings below
/// jamming: ten landings in a row, the step a thousandth of the first.
const MIN_STEP_SHARE: f64 = 1.0 / 1024.0;

/// The contacts of spheres at `p` in a periodic cube of `side`, of
/// diameter `d` (times `sizes`, when not empty).
pub fn contacts(p: &[Vec3], side: f64, d: f64, sizes: &[f64]) -> Contacts {
    let largest = sizes.iter().copied().fold(1.0, f64::max);
    let (mut virial, mut squares, mut weighted, mut max_overlap) = (0.0, 0.0, 0.0, 0.0f64);
    for (i, j) in pairs(p, Some([side; 3]), d * largest) {
        let dij = contact(d, sizes, i, j);
        let r = super::distance2(&p[i], &p[j], side).sqrt();
        if r < dij {
            let overlap = dij - r;
            virial += overlap * r;
            squares += overlap * overlap;
            weighted += overlap * dij / d;
            max_overlap = max_overlap.max(overlap / dij);
        }
    }
    Contacts {
        pressure: d * virial / (3.0 * side.powi(3)),
        max_overlap,
        jamming_diameter: if weighted > 0.0 {
            d - squares / weighted
        } else {
            d
        },
    }
}

/// The volume fraction of the next state: the first over-compressed one
/// (raised once for each that relaxed), then a decade down in pressure
/// from the last force-balanced state.
fn next_phi(s: &Progress, params: &FromAbove) -> f64 {
    let balanced: Vec<&Step> = s
        .steps
        .iter()
        .filter(|t| t.outcome != Outcome::Relaxed)
        .collect();
    let Some(last) = balanced.last() else {
        return params.phi + params.raise * s.steps.len() as f64;
    };
    let pressure = last.pressure.expect("recorded from above");
    let mut gap = last.phi - last.phi_j.expect("recorded from above");
    if let [.., before, _] = balanced[..] {
        let p = before.pressure.expect("recorded from above");
        if p > pressure && before.phi > last.phi {
            gap = gap.min(pressure * (before.phi - last.phi) / (p - pressure));
        }
    }
    last.phi - s.step_share * (1.0 - params.ratio) * gap
}

/// Starts the state at diameter `d` from the line through the last two
/// force-balanced states (the current positions, the last of them, when
/// there is only one). Once the contact network no longer changes the
/// positions move nearly linearly with the diameter, so the prediction's
/// forces are balanced to second order in the step and the minimisation
/// has only the curvature to remove.
fn predict(s: &mut Progress, d: f64) {
    if s.before.is_empty() {
        return;
    }
    let t = (d - s.good_diameter) / (s.good_diameter - s.before_diameter);
    let sides = Some([s.side; 3]);
    for ((q, g), b) in s.positions.iter_mut().zip(&s.good).zip(&s.before) {
        let moved = min_image(b, g, sides);
        *q = [0, 1, 2].map(|k| g[k] + t * moved[k]);
    }
}

/// The protocol from above, on to its last state, whose overlaps it
/// removes.
pub(super) fn run(
    progress: &mut Progress,
    sizes: &[f64],
    on_round: &dyn Fn(&Round),
    save: &mut dyn FnMut(&Progress),
) {
    let params = progress.params.from_above;
    let (n, cubes) = (progress.params.spheres, mean_cube(sizes));
    while !progress.finished {
        let s = &mut *progress;
        let target = next_phi(s, &params);
        let d = s.diameter * (target / phi_of(n, cubes, s.diameter, s.side)).cbrt();
        predict(s, d);
        s.diameter = d;
        s.growth_steps += 1;
        let outcome = relax(s, sizes, &params.relax).outcome;
        let c = contacts(&s.positions, s.side, s.diameter, sizes);
        let step = s.steps.last_mut().expect("just recorded");
        step.pressure = Some(c.pressure);
        step.phi_j = Some(step.phi * (c.jamming_diameter / s.diameter).powi(3));
        let balanced_before = s
            .steps
            .iter()
            .rev()
            .skip(1)
            .any(|t| t.outcome != Outcome::Relaxed);
        if outcome != Outcome::Relaxed {
            if balanced_before {
                s.before.clone_from(&s.good);
                s.before_diameter = s.good_diameter;
            }
            s.step_share = 1.0;
            s.finished = c.max_overlap <= params.overlap;
            if s.finished {
                s.diameter *= 1.0 - c.max_overlap;
            }
            s.keep();
        } else if balanced_before {
            // Landed below jamming: back to the last balanced state, and
            // half the step. Should that state be jammed only to within
            // the steps left, it is the last one.
            s.restore();
            s.step_share *= 0.5;
            if s.step_share < MIN_STEP_SHARE {
                let c = contacts(&s.positions, s.side, s.diameter, sizes);
                s.diameter *= 1.0 - c.max_overlap;
                s.finished = true;
                s.keep();
            }
        } else {
            s.keep();
        }
        s.curve.push(CurvePoint {
            diameter: s.good_diameter,
            side: s.good_side,
            phi: phi_of(n, cubes, s.good_diameter, s.good_side),
        });
        s.round += 1;
        let last = s.steps.iter().rev().find(|t| t.outcome != Outcome::Relaxed);
        on_round(&Round {
            round: s.round,
            phi: phi_of(n, cubes, s.good_diameter, s.good_side),
            pressure: last.and_then(|t| t.pressure),
            phi_j: last.and_then(|t| t.phi_j),
        });
        save(progress);
    }
}
