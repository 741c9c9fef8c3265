//! What one cluster contributes to an ensemble: per reported shell, the
//! contact numbers, local volume fractions and bond order, plus the values
//! the histograms and g(r) need. Shells are contact-graph distances; only
//! the cells of the reported shells are computed.

use super::bond_order::order_pair;
use super::contacts::{gaps, network, shells};
use super::jamming::{diagnose, Diagnosis, JammingSums};
use super::kgamma::smallest_cell;
use super::minkowski::{beta_bin, voronoi_shape2, voronoi_shape3};
use super::rdf;
use super::rigidity::{collective, Collective};
use crate::analysis::tuning::{BETA_BINS, CURVE_WIDEST, RDF_BIN};
use crate::delaunay::Delaunay3;
use crate::geom::vector::{norm2, sub, Vec3};
use crate::geom::Dim;
use crate::voronoi::{planar_cells, Cell, Voronoi3, VoronoiError};
use serde::{Deserialize, Serialize};

/// The contact tolerances of the contact-number curve: 1e-6 to 1e-1 in
/// steps of half a decade.
pub fn curve_tolerances() -> Vec<f64> {
    (0..=10)
        .map(|k| 10f64.powf(-6.0 + 0.5 * k as f64))
        .collect()
}

/// Sums over the spheres of one shell of one cluster.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShellSums {
    pub spheres: u32,
    /// Sum of the contact numbers.
    pub contacts: u32,
    /// Spheres with a bounded Voronoi cell, and without.
    pub bounded: u32,
    pub unbounded: u32,
    /// Over bounded cells: sum of local phi, and of cell volumes (areas).
    pub phi: f64,
    pub volume: f64,
    /// Over bounded cells: sums of Q4, Q6, and their facet-weighted forms
    /// (psi4, psi6 in 2D).
    pub order: [f64; 4],
    /// Rattlers, non-rattler contacts and locally jammed spheres.
    pub jamming: JammingSums,
    /// The cells' shapes and the moments of their volumes (None in records
    /// written before they were measured).
    #[serde(default)]
    pub shape: Option<ShapeSums>,
}

/// Over the bounded cells of one shell of one cluster: the sums the cell
/// shape and the k-Gamma law need.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShapeSums {
    /// Cells whose tensors were measured, and the sums of their beta of
    /// W1^{0,2} and of W0^{2,0} ([`super::minkowski`]).
    pub cells: u32,
    pub beta_surface: f64,
    pub beta_volume: f64,
    /// Sums of y = V - V_min and of y^2 ([`super::kgamma`]).
    pub excess: f64,
    pub excess_squares: f64,
    /// The cells' beta of W1^{0,2} and of W0^{2,0} counted in
    /// [`BETA_BINS`] bins over [0, 1] ([`beta_bin`]); empty in records
    /// written before they were counted.
    #[serde(default)]
    pub beta_surface_counts: Vec<u32>,
    #[serde(default)]
    pub beta_volume_counts: Vec<u32>,
}

/// One cluster's measurements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClusterRecord {
    pub index: u64,
    pub spheres: u32,
    /// Shells 0 .. reported - 1.
    pub shells: Vec<ShellSums>,
    pub central_contacts: u32,
    pub central_phi: Option<f64>,
    /// Q4, Q6, weighted Q4, weighted Q6 of the central sphere.
    pub central_order: Option<[f64; 4]>,
    pub shell1_contacts: Vec<u32>,
    /// Local phi of the bounded cells of shells 0 and 1.
    pub inner_phi: Vec<f64>,
    /// Spheres other than the central one per bin of distance from it
    /// (bin k centred on k x [`RDF_BIN`]), out to `reported + 1` diameters.
    pub radial: Vec<u32>,
    /// Per shell grown around: spheres that could not be caged, and free
    /// surfaces too small to sample.
    pub uncageable: Vec<u32>,
    pub too_small: Vec<u32>,
    /// Spheres given up while building the cluster (drop and roll: not
    /// settled within the event bound).
    #[serde(default)]
    pub unsettled: u32,
    /// MCM: 1 when the run ended because a relaxation reached the sweep
    /// bound (its contraction undone) rather than by the radius rule.
    #[serde(default)]
    pub stuck: u32,
    /// Per tolerance of [`curve_tolerances`], per reported shell: the sum
    /// of the contact numbers counting gaps up to that tolerance (shells as
    /// at `contact_tol`).
    pub contacts_by_tol: Vec<Vec<u32>>,
    /// The same tolerances, per reported shell: the jamming diagnostics.
    pub jamming_by_tol: Vec<Vec<JammingSums>>,
    /// Maxwell's count of the free spheres (contacts less degrees of
    /// freedom; negative: hypostatic), at `contact_tol` and per tolerance.
    pub excess: i64,
    pub excess_by_tol: Vec<i64>,
    /// Collective jamming of the free non-rattlers at `contact_tol`
    /// ([`super::rigidity`]); None only in records made by hand.
    pub collective: Option<Collective>,
    /// Spheres in no shell (no contact path to the central one) but no
    /// farther out than the reported shells: loose inside the cluster.
    pub loose: u32,
}

/// Volume of a sphere of diameter 1 (3D) or area of such a disk (2D).
pub fn particle_volume(dim: Dim) -> f64 {
    if dim == Dim::Three {
        std::f64::consts::PI / 6.0
    } else {
        std::f64::consts::PI / 4.0
    }
}

/// Measures a cluster (`dim` 3 or 2; 2D centres have z = 0) on its shells
/// 0 .. `reported` - 1, contacts being gaps within `contact_tol`.
///
/// The jamming diagnostics hold the spheres beyond the reported shells in
/// place, as the rest of a packing would (the closing shell, and spheres
/// in no shell lying farther out than the reported ones).
#[expect(
    clippy::too_many_lines,
    reason = "a cluster's record assembled field by field from one set of cells; to be split when the analysis reads cells through one engine call"
)]
pub fn measure(
    index: u64,
    dim: Dim,
    centres: &[Vec3],
    reported: u32,
    contact_tol: f64,
) -> Result<ClusterRecord, VoronoiError> {
    let tolerances = curve_tolerances();
    // Every gap the contact curve counts, overlaps included (negative).
    let near = gaps(
        centres,
        &[],
        &crate::geom::neighbours::Boundary::Open,
        contact_tol.max(CURVE_WIDEST),
    );
    let contacts_at = network(&near, contact_tol);
    let shell = shells(&contacts_at);
    let inside: Vec<u32> = (0..centres.len() as u32)
        .filter(|&i| shell[i as usize] < reported)
        .collect();
    let reach = inside
        .iter()
        .map(|&i| norm2(&centres[i as usize]))
        .fold(0.0, f64::max);
    let unconnected_within = |i: usize| shell[i] == u32::MAX && norm2(&centres[i]) <= reach;
    let held: Vec<bool> = (0..centres.len())
        .map(|i| shell[i] >= reported && !unconnected_within(i))
        .collect();
    let bond = |i: usize, j: usize| sub(&centres[j], &centres[i]);
    let diagnosis = |net: &[Vec<u32>]| diagnose(dim, net, bond, &held, false);
    let at_tol = diagnosis(&contacts_at);
    let by_tol: Vec<Diagnosis> = tolerances
        .iter()
        .map(|&t| diagnosis(&network(&near, t)))
        .collect();
    let cells = cells_of(dim, centres, &inside)?;
    let v = particle_volume(dim);
    let v_min = smallest_cell(dim);
    let fresh = ShellSums {
        shape: Some(ShapeSums {
            beta_surface_counts: vec![0; BETA_BINS],
            beta_volume_counts: vec![0; BETA_BINS],
            ..Default::default()
        }),
        ..Default::default()
    };
    let mut shells = vec![fresh; reported as usize];
    let mut record = ClusterRecord {
        index,
        spheres: centres.len() as u32,
        shells: Vec::new(),
        central_contacts: 0,
        central_phi: None,
        central_order: None,
        shell1_contacts: Vec::new(),
        inner_phi: Vec::new(),
        radial: radial_counts(centres, reported),
        uncageable: Vec::new(),
        too_small: Vec::new(),
        unsettled: 0,
        stuck: 0,
        contacts_by_tol: vec![vec![0; reported as usize]; tolerances.len()],
        jamming_by_tol: vec![vec![JammingSums::default(); reported as usize]; tolerances.len()],
        excess: at_tol.excess(),
        excess_by_tol: by_tol.iter().map(|d| d.excess()).collect(),
        collective: Some(collective(dim, &contacts_at, bond, 0.0, &held, &at_tol)),
        loose: (0..centres.len())
            .filter(|&i| unconnected_within(i))
            .count() as u32,
    };
    for (&i, cell) in inside.iter().zip(&cells) {
        let k = shell[i as usize];
        let p = &centres[i as usize];
        let gaps = &near[i as usize];
        let contacts = contacts_at[i as usize].len() as u32;
        for (t, (&tol, d)) in tolerances.iter().zip(&by_tol).enumerate() {
            record.contacts_by_tol[t][k as usize] +=
                gaps.iter().filter(|&&(_, g)| g <= tol).count() as u32;
            record.jamming_by_tol[t][k as usize].add(d, i as usize);
        }
        let sums = &mut shells[k as usize];
        sums.spheres += 1;
        sums.contacts += contacts;
        sums.jamming.add(&at_tol, i as usize);
        let measured = cell.volume.map(|volume| {
            let bonds: Vec<Vec3> = cell
                .facets
                .iter()
                .map(|f| sub(&centres[f.neighbour as usize], p))
                .collect();
            let areas: Vec<f64> = cell.facets.iter().map(|f| f.area).collect();
            let [q4, q6] = order_pair(dim, &bonds, &vec![1.0; bonds.len()]);
            let [w4, w6] = order_pair(dim, &bonds, &areas);
            let beta = match dim {
                Dim::Three => voronoi_shape3(&bonds).map(|s| [s.beta_surface(), s.beta_volume()]),
                Dim::Two => voronoi_shape2(&bonds).map(|s| [s.beta_surface(), s.beta_volume()]),
            };
            (volume, v / volume, [q4, q6, w4, w6], beta)
        });
        match measured {
            Some((volume, phi, order, beta)) => {
                sums.bounded += 1;
                sums.volume += volume;
                sums.phi += phi;
                let shape = sums.shape.as_mut().expect("set above");
                let y = volume - v_min;
                shape.excess += y;
                shape.excess_squares += y * y;
                if let Some([bs, bv]) = beta {
                    shape.cells += 1;
                    shape.beta_surface += bs;
                    shape.beta_volume += bv;
                    shape.beta_surface_counts[beta_bin(bs)] += 1;
                    shape.beta_volume_counts[beta_bin(bv)] += 1;
                }
                for (s, q) in sums.order.iter_mut().zip(order) {
                    *s += q;
                }
                if k <= 1 {
                    record.inner_phi.push(phi);
                }
                if i == 0 {
                    record.central_phi = Some(phi);
                    record.central_order = Some(order);
                }
            }
            None => sums.unbounded += 1,
        }
        match k {
            0 => record.central_contacts = contacts,
            1 => record.shell1_contacts.push(contacts),
            _ => {}
        }
    }
    record.shells = shells;
    Ok(record)
}

/// The Voronoi cells of `which` among all `centres`.
fn cells_of(dim: Dim, centres: &[Vec3], which: &[u32]) -> Result<Vec<Cell>, VoronoiError> {
    if dim == Dim::Three {
        let dt = Delaunay3::new(centres.to_vec())?;
        let mut scratch = Default::default();
        let voronoi = Voronoi3::new(&dt);
        Ok(which
            .iter()
            .map(|&i| voronoi.cell(i, &mut scratch))
            .collect())
    } else {
        let flat: Vec<[f64; 2]> = centres.iter().map(|p| [p[0], p[1]]).collect();
        let all = planar_cells(&flat)?;
        Ok(which.iter().map(|&i| all[i as usize].clone()).collect())
    }
}

fn radial_counts(centres: &[Vec3], reported: u32) -> Vec<u32> {
    let bins = ((reported as f64 + 1.0) / RDF_BIN).round() as usize;
    let mut counts = vec![0; bins];
    for p in &centres[1..] {
        let bin = rdf::bin_of(norm2(p).sqrt());
        if bin < bins {
            counts[bin] += 1;
        }
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::Cubic;

    /// An fcc block around its central site: the central sphere has 12
    /// contacts, phi = pi / (3 sqrt 2) and the fcc bond order.
    #[test]
    fn fcc_block_around_a_site() {
        let a = std::f64::consts::SQRT_2; // nearest neighbours at distance 1
        let mut points = Cubic::FaceCentred.block(6, a);
        let centre = [3.0 * a; 3];
        points.sort_by(|p, q| norm2(&sub(p, &centre)).total_cmp(&norm2(&sub(q, &centre))));
        let centred: Vec<Vec3> = points.iter().map(|p| sub(p, &centre)).collect();
        assert_eq!(centred[0], [0.0; 3]);
        let r = measure(0, Dim::Three, &centred, 2, 1e-9).unwrap();
        assert_eq!(r.central_contacts, 12);
        let phi = std::f64::consts::PI / (3.0 * 2f64.sqrt());
        assert!((r.central_phi.unwrap() - phi).abs() < 1e-12);
        let order = r.central_order.unwrap();
        assert!((order[0] - 0.19094).abs() < 5e-5 && (order[1] - 0.57452).abs() < 5e-5);
        assert_eq!(r.shells[1].spheres, 12);
        assert_eq!(r.shells[1].contacts, 12 * 12);
        assert_eq!(r.shells[1].unbounded, 0);
        assert!((r.shells[1].phi / 12.0 - phi).abs() < 1e-12);
        // Rhombic dodecahedra: isotropic, of volume 1 / sqrt 2.
        let shape = r.shells[1].shape.clone().unwrap();
        assert_eq!(shape.cells, 12);
        // beta = 1 is counted in the last bin.
        assert_eq!(shape.beta_surface_counts[BETA_BINS - 1], 12);
        assert_eq!(shape.beta_volume_counts.iter().sum::<u32>(), 12);
        assert!((shape.beta_surface / 12.0 - 1.0).abs() < 1e-12);
        assert!((shape.beta_volume / 12.0 - 1.0).abs() < 1e-12);
        let y = 2f64.sqrt() / 2.0 - smallest_cell(Dim::Three);
        assert!((shape.excess - 12.0 * y).abs() < 1e-12);
        // g(r): the 12 contacts in the one bin centred on distance 1.
        let one = rdf::bin_of(1.0);
        assert_eq!(r.radial[one], 12);
        assert_eq!(r.radial[..one].iter().sum::<u32>(), 0);
    }

    /// A triangular lattice patch: 6 contacts, phi = pi / (2 sqrt 3), psi6 = 1.
    #[test]
    fn triangular_patch_in_2d() {
        let mut points: Vec<Vec3> = crate::lattice::triangular_lattice(12, 1.0)
            .iter()
            .map(|p| [p[0], p[1], 0.0])
            .collect();
        let centre = points[points.len() / 2 + 6];
        points.sort_by(|p, q| norm2(&sub(p, &centre)).total_cmp(&norm2(&sub(q, &centre))));
        let centred: Vec<Vec3> = points.iter().map(|p| sub(p, &centre)).collect();
        let r = measure(0, Dim::Two, &centred, 2, 1e-9).unwrap();
        assert_eq!(r.central_contacts, 6);
        let phi = std::f64::consts::PI / (2.0 * 3f64.sqrt());
        assert!((r.central_phi.unwrap() - phi).abs() < 1e-12);
        let order = r.central_order.unwrap();
        assert!(
            order[0] < 1e-9 && (order[1] - 1.0).abs() < 1e-9,
            "{order:?}"
        );
        // The regular hexagon, the smallest cell a disk can have.
        let shape = r.shells[0].shape.clone().unwrap();
        assert!(
            (shape.beta_surface - 1.0).abs() < 1e-12 && (shape.beta_volume - 1.0).abs() < 1e-12
        );
        assert!(shape.excess.abs() < 1e-15);
    }
}
