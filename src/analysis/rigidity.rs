//! Collective jamming of a contact network with its held spheres fixed:
//! can no set of non-rattlers move together without two spheres
//! overlapping? (Torquato & Stillinger's collective jamming; Donev,
//! Torquato, Stillinger & Connelly, J. Comput. Phys. 197, 139, 2004, test
//! it by a linear program.)
//!
//! Hard-sphere contacts are struts: a motion v is allowed when no contact
//! closes to first order, R v >= 0, R the rigidity matrix (a row per
//! contact: the bond u = x_j - x_i against v_j - v_i). Such a v is a real
//! motion, not only a first-order one, since |u + t dv|^2 = |u|^2 +
//! 2t u.dv + t^2 |dv|^2 never falls below |u|^2 when u.dv >= 0. So the
//! network is jammed exactly when R v >= 0 forces v = 0, which by Stiemke's
//! lemma holds exactly when R has full column rank and a self-stress
//! w > 0 (every contact pushing, R^T w = 0) exists.
//!
//! The verdict is proven, not estimated:
//! - *unjammed* when a free component has no more contacts than freedoms
//!   (too few for a positive self-stress on a full rank: Maxwell), or a
//!   non-rattler is not locally jammed (it moves alone); both are exact;
//! - *jammed* when a floating-point linear program proposes a stress w
//!   (maximising its smallest component) and a verified solve
//!   ([`super::enclosure`]) shows that the exact geometry carries a stress
//!   that is strictly positive and that d x free rows of R are independent;
//! - *unresolved* otherwise (the program finds no positive stress, or the
//!   bound cannot prove one): not claimed either way.
//!
//! Free spheres fall into components joined by contacts between free
//! non-rattlers (held spheres are fixed); each is tested on its own.
//!
//! The verified solve is dense, O((dN)^3) for N free spheres: milliseconds
//! for a cluster's fifty, hours for a packing of 1e4, which is therefore
//! tested ball by ball ([`super::balls`]).

use super::enclosure::{enclose, rounding_bound, up};
use super::jamming::Diagnosis;
use crate::geom::vector::Vec3;
use crate::geom::Dim;
use microlp::{ComparisonOp, OptimizationDirection, Problem};
use serde::{Deserialize, Serialize};

/// The verdict on a network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Collective {
    Jammed,
    /// Every free sphere is a rattler: no backbone to be jammed or not.
    AllRattlers,
    /// Unjammed: a non-rattler can move with all others fixed.
    LocallyUnjammed,
    /// Unjammed: a component has no more contacts than freedoms.
    Underconstrained,
    Unresolved,
}

/// How many networks (clusters, balls) each verdict got.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CollectiveCounts {
    pub jammed: u64,
    /// Unjammed: a non-rattler can move alone, or (all locally jammed) a
    /// component has too few contacts.
    pub locally_unjammed: u64,
    pub underconstrained: u64,
    pub unresolved: u64,
    /// Every free sphere a rattler.
    pub all_rattlers: u64,
}

impl CollectiveCounts {
    pub fn add(&mut self, v: Collective) {
        *match v {
            Collective::Jammed => &mut self.jammed,
            Collective::LocallyUnjammed => &mut self.locally_unjammed,
            Collective::Underconstrained => &mut self.underconstrained,
            Collective::Unresolved => &mut self.unresolved,
            Collective::AllRattlers => &mut self.all_rattlers,
        } += 1;
    }

    pub fn total(&self) -> u64 {
        self.jammed
            + self.locally_unjammed
            + self.underconstrained
            + self.unresolved
            + self.all_rattlers
    }
}

impl std::fmt::Display for CollectiveCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{} of {} collectively jammed (proven); unjammed (proven): {} with a non-rattler that moves alone, {} with too few contacts; unresolved {}; every free sphere a rattler {}",
            self.jammed,
            self.total(),
            self.locally_unjammed,
            self.underconstrained,
            self.unresolved,
            self.all_rattlers
        )
    }
}

/// A vector rounded once from the exact one (one subtraction of
/// coordinates) is within this of it, relatively, in each component.
const BOND_ERROR: f64 = f64::EPSILON;

/// Decides collective jamming of the free non-rattlers of the network
/// `contacts` diagnosed as `d` (its rattlers and local jamming), spheres
/// `held` fixed; `bond(i, j)` is the vector from i to j, rounded once
/// ([`BOND_ERROR`]) from one within `slack` of the exact bond in each
/// component (0 for a difference of the given coordinates).
pub fn collective(
    dim: Dim,
    contacts: &[Vec<u32>],
    bond: impl Fn(usize, usize) -> Vec3,
    slack: f64,
    held: &[bool],
    d: &Diagnosis,
) -> Collective {
    let free = |i: usize| !held[i] && !d.rattler[i];
    let n = contacts.len();
    if (0..n).any(|i| free(i) && !d.locally_jammed[i]) {
        return Collective::LocallyUnjammed;
    }
    let components = components(contacts, &free);
    if components.is_empty() {
        return Collective::AllRattlers;
    }
    let rows: Vec<Vec<(u32, u32)>> = components
        .iter()
        .map(|c| {
            c.iter()
                .flat_map(|&i| {
                    contacts[i as usize]
                        .iter()
                        .filter(move |&&j| !d.rattler[j as usize] && (held[j as usize] || i < j))
                        .map(move |&j| (i, j))
                })
                .collect()
        })
        .collect();
    let k = dim.count();
    if components
        .iter()
        .zip(&rows)
        .any(|(c, r)| r.len() <= k * c.len())
    {
        return Collective::Underconstrained;
    }
    let mut verdict = Collective::Jammed;
    for (c, r) in components.iter().zip(&rows) {
        let mut column = vec![u32::MAX; n];
        for (a, &i) in c.iter().enumerate() {
            column[i as usize] = a as u32;
        }
        let cols = k * c.len();
        let mut matrix = vec![0.0; r.len() * cols];
        let mut error = vec![0.0; r.len() * cols];
        for (row, &(i, j)) in r.iter().enumerate() {
            let u = bond(i as usize, j as usize);
            for (sphere, sign) in [(i, -1.0), (j, 1.0)] {
                let col = column[sphere as usize];
                if col != u32::MAX {
                    for (x, &ux) in u[..k].iter().enumerate() {
                        let at = row * cols + k * col as usize + x;
                        matrix[at] = sign * ux;
                        error[at] = BOND_ERROR * ux.abs() + slack;
                    }
                }
            }
        }
        if !stressed(r.len(), cols, &matrix, &error) {
            verdict = Collective::Unresolved;
        }
    }
    verdict
}

/// The components of the free spheres joined by free-free contacts, each
/// in increasing order, in the order of their smallest sphere.
fn components(contacts: &[Vec<u32>], free: &impl Fn(usize) -> bool) -> Vec<Vec<u32>> {
    let mut seen = vec![false; contacts.len()];
    let mut out = Vec::new();
    for start in 0..contacts.len() {
        if seen[start] || !free(start) {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start as u32];
        let mut component = Vec::new();
        while let Some(i) = stack.pop() {
            component.push(i);
            for &j in &contacts[i as usize] {
                if !seen[j as usize] && free(j as usize) {
                    seen[j as usize] = true;
                    stack.push(j);
                }
            }
        }
        component.sort_unstable();
        out.push(component);
    }
    out
}

/// Proves that the exact `m` x `n` rigidity matrix (row-major, m > n;
/// each entry within `r_err` of `r`'s) has full column rank and a strictly
/// positive self-stress; false when it cannot.
fn stressed(m: usize, n: usize, r: &[f64], r_err: &[f64]) -> bool {
    let Some(w) = proposed_stress(m, n, r) else {
        return false;
    };
    let Some(basis) = independent_rows(m, n, r) else {
        return false;
    };
    // The stresses off the basis stay as proposed (exact floats); those on
    // it solve R_B^T w_B = -R_N^T w_N, enclosed for the exact geometry.
    let mut on = vec![false; m];
    basis.iter().for_each(|&b| on[b] = true);
    let (mut a, mut a_err) = (vec![0.0; n * n], vec![0.0; n * n]);
    for (col, &b) in basis.iter().enumerate() {
        for x in 0..n {
            a[x * n + col] = r[b * n + x];
            a_err[x * n + col] = r_err[b * n + x];
        }
    }
    let (mut rhs, mut err) = (vec![0.0; n], vec![0.0; n]);
    for x in 0..n {
        let (mut s, mut size, mut spread, mut terms) = (0.0, 0.0, 0.0, 0);
        for row in (0..m).filter(|&row| !on[row] && r_err[row * n + x] > 0.0) {
            s -= r[row * n + x] * w[row];
            size += (r[row * n + x] * w[row]).abs();
            spread += r_err[row * n + x] * w[row];
            terms += 1;
        }
        rhs[x] = s;
        err[x] = rounding_bound(size, terms) + up(spread, terms);
    }
    let fixed_positive = (0..m).all(|row| on[row] || w[row] > 0.0);
    fixed_positive
        && enclose(n, &a, &a_err, &rhs, &err)
            .is_some_and(|(x, radius)| x.iter().all(|&v| v > radius))
}

/// A self-stress w (R^T w = 0, mean 1) maximising its smallest component,
/// from a floating-point linear program; None unless that is positive.
fn proposed_stress(m: usize, n: usize, r: &[f64]) -> Option<Vec<f64>> {
    // w = t + s, s >= 0: maximise t subject to R^T (t + s) = 0, sum w = m.
    let mut lp = Problem::new(OptimizationDirection::Maximize);
    let t = lp.add_var(1.0, (f64::NEG_INFINITY, f64::INFINITY));
    let s: Vec<_> = (0..m)
        .map(|_| lp.add_var(0.0, (0.0, f64::INFINITY)))
        .collect();
    for x in 0..n {
        let mut terms: Vec<_> = (0..m)
            .filter(|&row| r[row * n + x] != 0.0)
            .map(|row| (s[row], r[row * n + x]))
            .collect();
        let total: f64 = terms.iter().map(|&(_, c)| c).sum();
        terms.push((t, total));
        lp.add_constraint(terms.as_slice(), ComparisonOp::Eq, 0.0);
    }
    let mut norm: Vec<_> = s.iter().map(|&v| (v, 1.0)).collect();
    norm.push((t, m as f64));
    lp.add_constraint(norm.as_slice(), ComparisonOp::Eq, m as f64);
    let solution = lp.solve().ok()?.into_solution().ok()?;
    let t = solution.var_value(t);
    (t > 0.0).then(|| s.iter().map(|&v| t + solution.var_value(v)).collect())
}

/// `n` rows of `r` (m x n) that are independent in floating point, by
/// elimination with the largest pivot of each column; None if a column
/// has no pivot above rounding (then the rank is not proven full).
fn independent_rows(m: usize, n: usize, r: &[f64]) -> Option<Vec<usize>> {
    let mut work = r.to_vec();
    let scale = r.iter().fold(0.0f64, |a, &v| a.max(v.abs()));
    let mut used = vec![false; m];
    let mut basis = Vec::with_capacity(n);
    for col in 0..n {
        let pivot = (0..m)
            .filter(|&row| !used[row])
            .max_by(|&a, &b| work[a * n + col].abs().total_cmp(&work[b * n + col].abs()))?;
        let p = work[pivot * n + col];
        if p.abs() <= 1e-12 * scale {
            return None;
        }
        used[pivot] = true;
        basis.push(pivot);
        for row in (0..m).filter(|&row| !used[row]) {
            let f = work[row * n + col] / p;
            if f != 0.0 {
                for x in col..n {
                    work[row * n + x] -= f * work[pivot * n + x];
                }
            }
        }
    }
    Some(basis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::contacts::{gaps, network};
    use crate::analysis::jamming::diagnose;
    use crate::geom::neighbours::Boundary;
    use crate::geom::vector::{norm2, sub};
    use crate::lattice::Cubic;

    fn verdict(dim: Dim, p: &[Vec3], held: &[bool]) -> Collective {
        let c = network(&gaps(p, &[], &Boundary::Open, 1e-9), 1e-9);
        let bond = |i: usize, j: usize| sub(&p[j], &p[i]);
        let d = diagnose(dim, &c, bond, held, false);
        collective(dim, &c, bond, 0.0, held, &d)
    }

    /// fcc within 2.5 diameters of a sphere, those beyond 1.5 held: jammed.
    #[test]
    fn an_fcc_cluster_is_collectively_jammed() {
        let a = std::f64::consts::SQRT_2;
        let centre = [2.0 * a; 3];
        let p: Vec<Vec3> = Cubic::FaceCentred
            .block(4, a)
            .into_iter()
            .map(|q| sub(&q, &centre))
            .filter(|q| norm2(q) < 2.5 * 2.5)
            .collect();
        let held: Vec<bool> = p.iter().map(|q| norm2(q) > 1.5 * 1.5).collect();
        let free = held.iter().filter(|&&h| !h).count();
        assert!(free > 13, "{free}");
        assert_eq!(verdict(Dim::Three, &p, &held), Collective::Jammed);
    }

    #[test]
    fn a_sphere_in_a_tetrahedral_cage_is_jammed_and_on_one_side_is_not() {
        let t = 1.0 / 3f64.sqrt();
        let cage = [[t, t, t], [-t, -t, t], [-t, t, -t], [t, -t, -t]];
        let mut p = vec![[0.0; 3]];
        p.extend(cage);
        let held = [false, true, true, true, true];
        assert_eq!(verdict(Dim::Three, &p, &held), Collective::Jammed);
        // Three of them: a rattler, and nothing else is free.
        p.pop();
        assert_eq!(verdict(Dim::Three, &p, &held[..4]), Collective::AllRattlers);
        // Four on one side: it can move away from them.
        let side = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [t * 1.5f64.sqrt(), t * 1.5f64.sqrt(), 0.0],
        ];
        let mut q = vec![[0.0; 3]];
        q.extend(side);
        assert_eq!(verdict(Dim::Three, &q, &held), Collective::LocallyUnjammed);
    }

    /// A triangular patch of disks held at its rim is jammed; the
    /// honeycomb's free disks (3 contacts each, locally jammed) form a
    /// component with fewer contacts than freedoms: unjammed.
    #[test]
    fn triangular_disks_jam_and_a_honeycomb_does_not() {
        let s3 = 3f64.sqrt();
        let tri: Vec<Vec3> = (-4..=4)
            .flat_map(|i| {
                (-4..=4).map(move |j| [i as f64 + 0.5 * j as f64, 0.5 * s3 * j as f64, 0.0])
            })
            .collect();
        let held: Vec<bool> = tri.iter().map(|q| norm2(q) > 2.1 * 2.1).collect();
        assert_eq!(verdict(Dim::Two, &tri, &held), Collective::Jammed);
        // Honeycomb: the triangular lattice of side sqrt(3) with two disks
        // a cell, nearest neighbours 1 apart.
        let mut h: Vec<Vec3> = Vec::new();
        for i in -4..=4 {
            for j in -4..=4 {
                let base = [s3 * (i as f64 + 0.5 * j as f64), 1.5 * j as f64];
                h.push([base[0], base[1], 0.0]);
                h.push([base[0], base[1] + 1.0, 0.0]);
            }
        }
        let held: Vec<bool> = h.iter().map(|q| norm2(q) > 3.1 * 3.1).collect();
        assert_eq!(verdict(Dim::Two, &h, &held), Collective::Underconstrained);
    }

    /// The certificate needs both halves of Stiemke's condition.
    #[test]
    fn a_positive_stress_without_full_rank_or_full_rank_without_one_is_not_jammed() {
        let err = |r: &[f64]| r.iter().map(|v| BOND_ERROR * v.abs()).collect::<Vec<_>>();
        // Two columns; rows (1, 0), (-1, 0), (1, 0): stressed, rank 1.
        let r = [1.0, 0.0, -1.0, 0.0, 1.0, 0.0];
        assert!(!stressed(3, 2, &r, &err(&r)));
        // Rows (1, 0), (0, 1), (-1, 0): rank 2, every stress has w_2 = 0.
        let r = [1.0, 0.0, 0.0, 1.0, -1.0, 0.0];
        assert!(!stressed(3, 2, &r, &err(&r)));
        // Rows (1, 0), (0, 1), (-1, -1): w = (1, 1, 1).
        let r = [1.0, 0.0, 0.0, 1.0, -1.0, -1.0];
        assert!(stressed(3, 2, &r, &err(&r)));
    }
}
