//! Jamming diagnostics of a contact network (the design notes, "Jamming
//! diagnostics"): rattlers, the non-rattler contact number, local jamming
//! and Maxwell's constraint count, for clusters (their boundary held) and
//! packings alike.
//!
//! - A *rattler* has fewer than d + 1 contacts with non-rattlers; removing
//!   one can leave a neighbour short, so they are removed until none is.
//!   Spheres *held* (a cluster's outer shells, a sample's edge) are never
//!   removed: they stand for the rest of the packing, as a wall would.
//! - A non-rattler is *locally jammed* (Donev et al.) when it cannot move
//!   with all others fixed: its contact directions to non-rattlers lie in
//!   no closed hemisphere, decided exactly by the caging test
//!   ([`crate::surface::hull`]) on the bond vectors.
//! - Maxwell's count: a rigid network needs at least as many contacts
//!   among the free non-rattlers (and from them to held spheres) as they
//!   have degrees of freedom, d per sphere less the d translations of a
//!   periodic box. Fewer (*hypostatic*) cannot be jammed; this is a
//!   necessary condition, with local jamming of every non-rattler the other.

use super::stats::{Estimate, Ratio};
use crate::geom::vector::Vec3;
use crate::geom::Dim;
use crate::surface::caged;
use serde::{Deserialize, Serialize};

/// The diagnostics at one contact tolerance.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    pub rattler: Vec<bool>,
    /// Contacts with non-rattlers (rattlers: with anything, before removal).
    pub contacts: Vec<u32>,
    /// Non-rattlers that are locally jammed (false for rattlers and held).
    pub locally_jammed: Vec<bool>,
    /// Contacts that constrain free non-rattlers, and their degrees of
    /// freedom (Maxwell's count).
    pub constraints: u64,
    pub freedoms: u64,
}

impl Diagnosis {
    /// Contacts minus degrees of freedom: negative is hypostatic.
    pub fn excess(&self) -> i64 {
        self.constraints as i64 - self.freedoms as i64
    }
}

/// Diagnoses the network `contacts` (symmetric: j in `contacts[i]` iff i
/// in `contacts[j]`) of spheres in `dim` dimensions; `bond(i, j)` is the
/// vector from i to j, `held[i]` marks spheres never removed, `periodic`
/// takes the box's translations off the degrees of freedom.
pub fn diagnose(
    dim: Dim,
    contacts: &[Vec<u32>],
    bond: impl Fn(usize, usize) -> Vec3,
    held: &[bool],
    periodic: bool,
) -> Diagnosis {
    let n = contacts.len();
    let needed = dim.count() as u32 + 1;
    let mut count: Vec<u32> = contacts.iter().map(|c| c.len() as u32).collect();
    let mut rattler = vec![false; n];
    let mut queue: Vec<usize> = (0..n).filter(|&i| !held[i] && count[i] < needed).collect();
    for &i in &queue {
        rattler[i] = true;
    }
    while let Some(i) = queue.pop() {
        for &j in &contacts[i] {
            let j = j as usize;
            count[j] -= 1;
            if !held[j] && !rattler[j] && count[j] < needed {
                rattler[j] = true;
                queue.push(j);
            }
        }
    }
    let mut locally_jammed = vec![false; n];
    let (mut constraints, mut free) = (0u64, 0u64);
    for i in 0..n {
        if rattler[i] {
            count[i] = contacts[i].len() as u32;
            continue;
        }
        let kept = contacts[i]
            .iter()
            .map(|&j| j as usize)
            .filter(|&j| !rattler[j]);
        if held[i] {
            continue;
        }
        free += 1;
        let bonds: Vec<Vec3> = kept.clone().map(|j| bond(i, j)).collect();
        // Each contact between two free spheres is seen from both ends.
        constraints += kept.map(|j| if held[j] { 2 } else { 1 }).sum::<u64>();
        locally_jammed[i] = caged(dim, &bonds);
    }
    let translations = if periodic && free > 0 {
        dim.count() as u64
    } else {
        0
    };
    Diagnosis {
        rattler,
        contacts: count,
        locally_jammed,
        constraints: constraints / 2,
        freedoms: dim.count() as u64 * free - translations,
    }
}

/// Sums over the spheres of one shell (or a packing) that the summary
/// turns into fractions and means.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JammingSums {
    pub rattlers: u32,
    /// Over the non-rattlers: their contacts with non-rattlers, and how
    /// many are locally jammed.
    pub contacts: u32,
    pub locally_jammed: u32,
}

impl JammingSums {
    /// Adds sphere i of `d`.
    pub fn add(&mut self, d: &Diagnosis, i: usize) {
        if d.rattler[i] {
            self.rattlers += 1;
        } else {
            self.contacts += d.contacts[i];
            self.locally_jammed += d.locally_jammed[i] as u32;
        }
    }
}

/// Ensemble (or packing) averages of the diagnostics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JammingSummary {
    /// Rattlers per sphere.
    pub rattler_fraction: Option<Estimate>,
    /// Contacts with non-rattlers per non-rattler.
    pub nonrattler_contacts: Option<Estimate>,
    /// Locally jammed non-rattlers per non-rattler.
    pub locally_jammed: Option<Estimate>,
}

/// Accumulates (sums, spheres) of clusters (or of single spheres).
#[derive(Clone, Debug, Default)]
pub struct JammingRatios {
    rattlers: Ratio,
    contacts: Ratio,
    jammed: Ratio,
}

impl JammingRatios {
    /// Adds one cluster (or sphere): the sums of some shells, each with
    /// its number of spheres.
    pub fn add_shells<'a>(&mut self, shells: impl Iterator<Item = (&'a JammingSums, u32)>) {
        let (mut total, mut spheres) = (JammingSums::default(), 0u32);
        for (s, n) in shells {
            total.rattlers += s.rattlers;
            total.contacts += s.contacts;
            total.locally_jammed += s.locally_jammed;
            spheres += n;
        }
        let nonrattlers = (spheres - total.rattlers) as f64;
        self.rattlers.add(total.rattlers as f64, spheres as f64);
        self.contacts.add(total.contacts as f64, nonrattlers);
        self.jammed.add(total.locally_jammed as f64, nonrattlers);
    }

    pub fn summary(&self) -> JammingSummary {
        JammingSummary {
            rattler_fraction: self.rattlers.estimate(),
            nonrattler_contacts: self.contacts.estimate(),
            locally_jammed: self.jammed.estimate(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::neighbours::{min_image, within};
    use crate::geom::vector::{norm2, sub};
    use crate::lattice::Cubic;

    /// Contacts: gaps r - 1 up to `tol` (overlaps count).
    fn network(p: &[Vec3], sides: Option<[f64; 3]>, tol: f64) -> Vec<Vec<u32>> {
        within(p, sides, 1.0 + tol + 1e-9)
            .iter()
            .enumerate()
            .map(|(i, js)| {
                js.iter()
                    .filter(|&&j| norm2(&min_image(&p[i], &p[j], sides)).sqrt() - 1.0 <= tol)
                    .map(|&j| j as u32)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn an_fcc_crystal_is_jammed_everywhere() {
        let a = std::f64::consts::SQRT_2;
        let p = Cubic::FaceCentred.block(4, a);
        let sides = Some([4.0 * a; 3]);
        let c = network(&p, sides, 1e-9);
        let d = diagnose(
            Dim::Three,
            &c,
            |i, j| min_image(&p[i], &p[j], sides),
            &vec![false; p.len()],
            true,
        );
        assert!(d.rattler.iter().all(|&r| !r));
        assert!(d.contacts.iter().all(|&k| k == 12));
        assert!(d.locally_jammed.iter().all(|&j| j));
        // 6 contacts a sphere against 3 freedoms: twice isostatic.
        assert_eq!(d.constraints, 6 * p.len() as u64);
        assert_eq!(d.freedoms, 3 * p.len() as u64 - 3);
    }

    /// A sphere R touching only S inside a held cage: R is a rattler, and
    /// with it gone S keeps 3 contacts, too few, so S is one too.
    #[test]
    fn rattlers_are_removed_until_none_is_left() {
        let s = [0.0, 0.0, 0.0];
        let r = [0.0, 0.0, 1.0];
        let t = 1.0 / 3f64.sqrt();
        let held = [
            [t, t, -t],
            [-t, t, -t],
            [0.0, -2.0 * t, -t].map(|x| x * 0.87),
        ];
        let mut p = vec![s, r];
        p.extend(held);
        // S touches R and the three held spheres; R touches S only.
        let c: Vec<Vec<u32>> = vec![vec![1, 2, 3, 4], vec![0], vec![0], vec![0], vec![0]];
        let bond = |i: usize, j: usize| sub(&p[j], &p[i]);
        let pinned = [false, false, true, true, true];
        let d = diagnose(Dim::Three, &c, bond, &pinned, false);
        assert_eq!(d.rattler, vec![true, true, false, false, false]);
        assert_eq!(d.freedoms, 0);
        // With a fourth held sphere opposite, S stays (4 contacts) and is
        // caged: the directions surround it.
        let mut p4 = p.clone();
        p4.push([0.0, 0.0, 1.0]);
        p4[1] = [5.0, 5.0, 5.0];
        let c4: Vec<Vec<u32>> = vec![vec![2, 3, 4, 5], vec![], vec![0], vec![0], vec![0], vec![0]];
        let bond4 = |i: usize, j: usize| sub(&p4[j], &p4[i]);
        let d4 = diagnose(
            Dim::Three,
            &c4,
            bond4,
            &[false, false, true, true, true, true],
            false,
        );
        assert_eq!(d4.rattler, vec![false, true, false, false, false, false]);
        assert!(d4.locally_jammed[0]);
        assert_eq!((d4.constraints, d4.freedoms), (4, 3));
    }

    /// Four contacts all on one side: not a rattler by count, but not
    /// locally jammed (a closed hemisphere holds them).
    #[test]
    fn four_contacts_on_one_side_are_not_locally_jammed() {
        let dirs = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 0.0],
        ];
        let mut p = vec![[0.0; 3]];
        p.extend(dirs);
        let c: Vec<Vec<u32>> = vec![vec![1, 2, 3, 4], vec![0], vec![0], vec![0], vec![0]];
        let bond = |i: usize, j: usize| sub(&p[j], &p[i]);
        let d = diagnose(
            Dim::Three,
            &c,
            bond,
            &[false, true, true, true, true],
            false,
        );
        assert!(!d.rattler[0] && !d.locally_jammed[0]);
    }

    /// The diamond lattice: 4 contacts a sphere in tetrahedral directions,
    /// so no rattler and every sphere locally jammed, yet 2 contacts a
    /// sphere against 3 freedoms: hypostatic (it is floppy), which only
    /// Maxwell's count catches. The 2D honeycomb likewise.
    #[test]
    fn diamond_and_honeycomb_are_locally_jammed_but_hypostatic() {
        let a = 4.0 / 3f64.sqrt(); // nearest neighbours at a sqrt(3) / 4 = 1
        let fcc = Cubic::FaceCentred.block(3, a);
        let mut p = fcc.clone();
        p.extend(fcc.iter().map(|q| q.map(|x| x + 0.25 * a)));
        let sides = Some([3.0 * a; 3]);
        let c = network(&p, sides, 1e-9);
        let bond = |i: usize, j: usize| min_image(&p[i], &p[j], sides);
        let d = diagnose(Dim::Three, &c, bond, &vec![false; p.len()], true);
        assert!(d.contacts.iter().all(|&k| k == 4));
        assert!(d.rattler.iter().all(|&r| !r));
        assert!(d.locally_jammed.iter().all(|&j| j));
        assert_eq!(d.excess(), 2 * p.len() as i64 - (3 * p.len() as i64 - 3));
        assert!(d.excess() < 0);

        // Honeycomb: two disks per cell of the triangular lattice of side
        // sqrt(3), in a periodic box of 6 x 4 cells (rectangular, 2 cells
        // of the rectangle per row pair).
        let s3 = 3f64.sqrt();
        let mut h: Vec<Vec3> = Vec::new();
        for i in 0..6 {
            for j in 0..4 {
                let (x, y) = (i as f64 * s3, j as f64 * 3.0);
                for q in [[0.0, 0.0], [0.5 * s3, 0.5], [0.5 * s3, 1.5], [0.0, 2.0]] {
                    h.push([x + q[0], y + q[1], 0.0]);
                }
            }
        }
        let sides = Some([6.0 * s3, 12.0, 1e3]);
        let c = network(&h, sides, 1e-9);
        let bond = |i: usize, j: usize| min_image(&h[i], &h[j], sides);
        let d = diagnose(Dim::Two, &c, bond, &vec![false; h.len()], true);
        assert!(d.contacts.iter().all(|&k| k == 3), "{:?}", d.contacts);
        assert!(d.rattler.iter().all(|&r| !r));
        assert!(d.locally_jammed.iter().all(|&j| j));
        assert_eq!(
            d.excess(),
            3 * h.len() as i64 / 2 - (2 * h.len() as i64 - 2)
        );
    }
}
