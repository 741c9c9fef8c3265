//! The local rules, caging and parking (see the design notes, "The
//! methods"): around each sphere of the current outer shell, touching
//! spheres are added one at a time at uniformly random free positions until
//! the rule is met: caged (the contact directions are in no closed
//! hemisphere) or saturated (no free surface left, decided exactly by
//! [`FreeSurface`], in 2D by [`FreeArcs`]). A sphere whose free surface
//! runs out before it is caged is flagged uncageable.

use super::grid::NearGrid;
use super::{contact_directions, random_unit, Cluster, ClusterMethod, Outcome};
use crate::cluster::tuning::QUICK_DRAWS;
use crate::geom::vector::{norm2, sub, Vec3};
use crate::geom::Dim;
use crate::surface::{caged, FreeSurface};
use rand_chacha::ChaCha8Rng;

/// The local growth rule: cage or park.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    Cage,
    Park,
}

impl ClusterMethod for Rule {
    fn grow(&self, dim: Dim, shells: u32, rng: &mut ChaCha8Rng, grown: &dyn Fn(u32)) -> Cluster {
        grow_reporting(*self, dim, shells, rng, grown)
    }
}

/// Grows a cluster in `dim` (3 or 2) dimensions by `rule` to `shells`
/// shells (shell `shells` is the last one added; it closes the cells of the
/// one inside it).
pub fn grow(rule: Rule, dim: Dim, shells: u32, rng: &mut ChaCha8Rng) -> Cluster {
    grow_reporting(rule, dim, shells, rng, &|_| {})
}

/// [`grow`], calling `grown(k)` as shell k is complete.
pub fn grow_reporting(
    rule: Rule,
    dim: Dim,
    shells: u32,
    rng: &mut ChaCha8Rng,
    grown: &dyn Fn(u32),
) -> Cluster {
    assert!(
        dim == Dim::Two || dim == Dim::Three,
        "clusters are 2D or 3D"
    );
    let mut cluster = Cluster {
        dim,
        centres: vec![[0.0; 3]],
        built_shell: vec![0],
        outcomes: Vec::new(),
        unsettled: 0,
        stuck: false,
    };
    let mut grid = NearGrid::of(&cluster.centres);
    for shell in 0..shells {
        let frontier: Vec<u32> = (0..cluster.centres.len() as u32)
            .filter(|&i| cluster.built_shell[i as usize] == shell)
            .collect();
        for i in frontier {
            let outcome = grow_around(&mut cluster, &mut grid, i, rule, shell + 1, rng);
            cluster.outcomes.push((i, outcome));
        }
        grown(shell + 1);
    }
    cluster
}

fn grow_around(
    cluster: &mut Cluster,
    grid: &mut NearGrid,
    i: u32,
    rule: Rule,
    shell: u32,
    rng: &mut ChaCha8Rng,
) -> Outcome {
    let centre = cluster.centres[i as usize];
    loop {
        let near: Vec<Vec3> = grid
            .near(&cluster.centres, &centre, 4.0 + 1e-9)
            .into_iter()
            .filter(|&j| j != i)
            .map(|j| cluster.centres[j as usize])
            .collect();
        if rule == Rule::Cage && caged(cluster.dim, &contact_directions(&centre, &near)) {
            return Outcome::Done;
        }
        let direction = match quick_draw(cluster.dim, &centre, &near, rng) {
            Some(x) => x,
            None => {
                // None when saturated, else the sampler's draw.
                let surface = FreeSurface::new(cluster.dim, &centre, &near);
                let free = (!surface.saturated()).then(|| surface.sample_unsaturated(rng));
                match free {
                    None if rule == Rule::Park => return Outcome::Done,
                    None => return Outcome::Uncageable,
                    Some(None) => return Outcome::TooSmallToSample,
                    Some(Some(x)) => x,
                }
            }
        };
        let added = [0, 1, 2].map(|k| centre[k] + direction[k]);
        grid.insert(cluster.centres.len() as u32, &added);
        cluster.centres.push(added);
        cluster.built_shell.push(shell);
    }
}

/// A uniform random unit vector that places a free touching sphere, from a
/// few plain draws; `None` if they all overlap.
fn quick_draw(dim: Dim, centre: &Vec3, near: &[Vec3], rng: &mut ChaCha8Rng) -> Option<Vec3> {
    for _ in 0..QUICK_DRAWS {
        let x = random_unit(dim, rng);
        let p = [0, 1, 2].map(|k| centre[k] + x[k]);
        if near.iter().all(|q| norm2(&sub(&p, q)) >= 1.0) {
            return Some(x);
        }
    }
    None
}

#[cfg(test)]
mod tests {

    use super::*;
    use crate::analysis::contacts::contact_shells;
    use crate::cluster::CONTACT_GAP;
    use rand::SeedableRng;

    fn rng(stream: u64) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::seed_from_u64(11);
        r.set_stream(stream);
        r
    }

    fn no_overlaps(c: &Cluster) {
        for i in 0..c.centres.len() {
            for j in 0..i {
                let d = norm2(&sub(&c.centres[i], &c.centres[j])).sqrt();
                assert!(d >= 1.0 - 1e-12, "spheres {i} and {j} at {d}");
            }
        }
    }

    fn caged_at(c: &Cluster, i: usize) -> bool {
        caged(c.dim, &contact_directions(&c.centres[i], &c.centres))
    }

    fn saturated(c: &Cluster, i: usize) -> bool {
        FreeSurface::new(c.dim, &c.centres[i], &c.centres).saturated()
    }

    #[test]
    fn cage_clusters_are_caged_and_do_not_overlap() {
        for (dim, stream) in [
            (Dim::Three, 0),
            (Dim::Three, 1),
            (Dim::Three, 2),
            (Dim::Three, 3),
            (Dim::Two, 0),
            (Dim::Two, 1),
            (Dim::Two, 2),
        ] {
            let c = grow(Rule::Cage, dim, 3, &mut rng(stream));
            no_overlaps(&c);
            assert!(c.centres.iter().all(|p| dim == Dim::Three || p[2] == 0.0));
            for &(i, outcome) in &c.outcomes {
                let i = i as usize;
                match outcome {
                    Outcome::Done => assert!(caged_at(&c, i), "sphere {i} reported caged"),
                    Outcome::Uncageable => assert!(!caged_at(&c, i) && saturated(&c, i)),
                    Outcome::TooSmallToSample => {}
                }
            }
            assert_eq!(
                c.outcomes[0],
                (0, Outcome::Done),
                "the central sphere is caged"
            );
            let graph = contact_shells(&c.centres, CONTACT_GAP);
            assert!(graph.iter().zip(&c.built_shell).all(|(g, b)| g <= b));
        }
    }

    #[test]
    fn parked_spheres_are_exactly_saturated_and_shells_are_graph_distances() {
        for (dim, shells, stream) in [
            (Dim::Three, 2, 0),
            (Dim::Three, 2, 1),
            (Dim::Three, 2, 2),
            (Dim::Two, 3, 0),
            (Dim::Two, 3, 1),
        ] {
            let c = grow(Rule::Park, dim, shells, &mut rng(stream));
            no_overlaps(&c);
            for &(i, outcome) in &c.outcomes {
                assert_eq!(
                    outcome == Outcome::Done,
                    saturated(&c, i as usize),
                    "sphere {i}"
                );
            }
            // A saturated sphere takes no later contact, so construction and
            // contact-graph shells agree.
            assert_eq!(contact_shells(&c.centres, CONTACT_GAP), c.built_shell);
        }
    }

    #[test]
    fn a_seed_and_stream_fix_the_cluster() {
        let a = grow(Rule::Cage, Dim::Three, 2, &mut rng(7));
        let b = grow(Rule::Cage, Dim::Three, 2, &mut rng(7));
        assert_eq!(a.centres, b.centres);
        let c = grow(Rule::Cage, Dim::Three, 2, &mut rng(8));
        assert_ne!(a.centres, c.centres);
    }
}
