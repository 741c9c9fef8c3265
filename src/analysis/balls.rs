//! Collective jamming of a packing, ball by ball. The packing as a whole is
//! too large for the dense verified test ([`super::rigidity`]), so balls
//! are cut from it as clusters are grown: around a sphere, the spheres
//! within [`BALL_SHELLS`] - 1 contacts of it (shells 0 .. K-1, the shells a
//! cluster reports) are free and every other sphere is held. The verdicts
//! compare a packing's interior with the clusters' directly.

use super::jamming::diagnose;
use super::rigidity::{collective, CollectiveCounts};
use crate::analysis::tuning::{BALL_CENTRES, BALL_SHELLS};
use crate::geom::neighbours::Boundary;
use crate::geom::vector::Vec3;
use crate::geom::Dim;

/// The verdicts on the balls around up to [`BALL_CENTRES`] of the
/// `analysed` spheres that are not rattlers of the whole sample (a ball
/// around a rattler says nothing), evenly spread over their order, in the
/// contact network `contacts` of all `positions`. Spheres outside
/// `analysed` (a finite sample's edge) are never free.
pub fn ball_verdicts(
    contacts: &[Vec<u32>],
    positions: &[Vec3],
    boundary: &Boundary,
    analysed: &[usize],
    rattler: &[bool],
) -> CollectiveCounts {
    let n = positions.len();
    let mut analysable = vec![false; n];
    analysed.iter().for_each(|&i| analysable[i] = true);
    let centres: Vec<usize> = analysed.iter().copied().filter(|&i| !rattler[i]).collect();
    // The bonds are minimum images (a small box's ball can meet a sphere
    // through two images): b - a less a box vector, rounded by a few ulps
    // of the largest coordinate (the box vector is no longer than twice
    // b - a when it is not zero), far inside this slack; a tilted box's
    // fractional coordinates take a few operations more.
    let largest = positions
        .iter()
        .flatten()
        .fold(0.0f64, |a, &x| a.max(x.abs()));
    let ulps = match boundary {
        Boundary::Tilted(_) => 1024.0,
        _ => 64.0,
    };
    let slack = ulps * f64::EPSILON * (largest + 1.0);
    let mut local = vec![u32::MAX; n];
    let mut counts = CollectiveCounts::default();
    let m = centres.len().min(BALL_CENTRES);
    for k in 0..m {
        let centre = centres[k * centres.len() / m];
        // The free spheres: breadth first from the centre.
        let mut members = vec![centre];
        local[centre] = 0;
        let mut free = 1;
        let mut start = 0;
        for _ in 1..BALL_SHELLS {
            let end = members.len();
            for a in start..end {
                for &j in &contacts[members[a]] {
                    let j = j as usize;
                    if local[j] == u32::MAX && analysable[j] {
                        local[j] = members.len() as u32;
                        members.push(j);
                    }
                }
            }
            start = end;
            free = members.len();
        }
        // Their neighbours, held.
        for a in 0..free {
            for &j in &contacts[members[a]] {
                let j = j as usize;
                if local[j] == u32::MAX {
                    local[j] = members.len() as u32;
                    members.push(j);
                }
            }
        }
        let net: Vec<Vec<u32>> = members
            .iter()
            .map(|&i| {
                contacts[i]
                    .iter()
                    .map(|&j| local[j as usize])
                    .filter(|&l| l != u32::MAX)
                    .collect()
            })
            .collect();
        let held: Vec<bool> = (0..members.len()).map(|a| a >= free).collect();
        let bond =
            |a: usize, b: usize| boundary.min_image(&positions[members[a]], &positions[members[b]]);
        let d = diagnose(Dim::Three, &net, bond, &held, false);
        counts.add(collective(Dim::Three, &net, bond, slack, &held, &d));
        members.iter().for_each(|&i| local[i] = u32::MAX);
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::contacts::{gaps, network};
    use crate::lattice::Cubic;

    fn verdicts(p: &[Vec3], side: f64) -> CollectiveCounts {
        let boundary = Boundary::Box([side; 3]);
        let c = network(&gaps(p, &[], &boundary, 1e-9), 1e-9);
        let all: Vec<usize> = (0..p.len()).collect();
        ball_verdicts(&c, p, &boundary, &all, &vec![false; p.len()])
    }

    /// Balls of fcc (also in a box smaller than the ball) and of simple
    /// cubic crystals (chains of contacts from held sphere to held sphere
    /// along the axes) are jammed; with the
    /// neighbours of sphere 0 on one side taken away, the ball around it
    /// is not (it can move away from the rest), while others still are.
    #[test]
    fn crystal_balls_are_jammed_and_one_with_a_side_open_is_not() {
        let a = std::f64::consts::SQRT_2;
        let fcc = Cubic::FaceCentred.block(5, a);
        let counts = verdicts(&fcc, 5.0 * a);
        assert_eq!(counts.jammed as usize, BALL_CENTRES, "{counts:?}");
        // A box so small that a ball meets spheres through two images.
        let small = Cubic::FaceCentred.block(3, a);
        assert_eq!(verdicts(&small, 3.0 * a).jammed as usize, BALL_CENTRES);
        let sc = Cubic::Simple.block(8, 1.0);
        assert_eq!(verdicts(&sc, 8.0).jammed as usize, BALL_CENTRES);
        let boundary = Boundary::Box([5.0 * a; 3]);
        let open: Vec<Vec3> = fcc
            .iter()
            .enumerate()
            .filter(|&(i, q)| {
                let u = boundary.min_image(&fcc[0], q);
                i == 0 || !(u[0] > 0.1 && u[0] < 1.0 && u[0].hypot(u[1]).hypot(u[2]) < 1.1)
            })
            .map(|(_, q)| *q)
            .collect();
        assert_eq!(open.len(), fcc.len() - 4);
        let counts = verdicts(&open, 5.0 * a);
        assert!(
            counts.locally_unjammed >= 1 && counts.jammed >= 1,
            "{counts:?}"
        );
    }
}
