//! Ensemble averages over cluster records: pooled means with cluster-level
//! standard errors (see [`super::stats`]), histograms, g(r) and the
//! central spheres' (Q4, Q6) pairs.

use super::cluster::{curve_tolerances, particle_volume, ClusterRecord, ShapeSums};
use super::jamming::{JammingRatios, JammingSummary};
use super::kgamma::{reduced_histogram, smallest_cell, KGamma, KGammaSums};
use super::minkowski::beta_histogram;
pub use super::rdf::RadialDistribution;
use super::rigidity::CollectiveCounts;
use super::stats::{
    estimates_with, integer_histogram, inverse, Bootstrap, Estimate, Histogram, Ratio,
};
use crate::analysis::tuning::{BETA_BINS, PHI_BINS};
use crate::geom::Dim;
use serde::{Deserialize, Serialize};

/// Averages over one shell, or over all reported shells pooled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShellSummary {
    /// "0", "1", ... or "all".
    pub shell: String,
    /// Spheres per cluster.
    pub spheres: Option<Estimate>,
    /// Contact number per sphere.
    pub contacts: Option<Estimate>,
    /// Mean of the local volume fractions v / V_i over bounded cells.
    pub phi_mean: Option<Estimate>,
    /// Ratio (bounded cells x v) / (sum of their volumes).
    pub phi_ratio: Option<Estimate>,
    /// Mean Q4, Q6 (2D: psi4, psi6) over bounded cells, classic and
    /// facet-area weighted.
    pub q4: Option<Estimate>,
    pub q6: Option<Estimate>,
    pub q4_weighted: Option<Estimate>,
    pub q6_weighted: Option<Estimate>,
    /// Totals over the ensemble.
    pub bounded: u64,
    pub unbounded: u64,
    /// Spheres of this shell that could not be caged, and free surfaces
    /// too small to sample.
    pub uncageable: u64,
    pub too_small: u64,
    /// Rattler fraction, non-rattler contact number, locally jammed
    /// fraction (see [`super::jamming`]).
    pub jamming: JammingSummary,
    /// Mean anisotropy beta of the bounded cells' Minkowski tensors
    /// W1^{0,2} and W0^{2,0} ([`super::minkowski`]).
    #[serde(default)]
    pub beta_surface: Option<Estimate>,
    #[serde(default)]
    pub beta_volume: Option<Estimate>,
    /// The k-Gamma law of the bounded cells' volumes ([`super::kgamma`];
    /// equal spheres only).
    #[serde(default)]
    pub k_gamma: Option<KGamma>,
    /// The bounded cells' beta of W1^{0,2} and of W0^{2,0} binned over
    /// [0, 1] ([`super::minkowski::beta_bin`]).
    #[serde(default)]
    pub beta_surface_histogram: Option<Histogram>,
    #[serde(default)]
    pub beta_volume_histogram: Option<Histogram>,
}

/// The ensemble result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub clusters: u64,
    pub spheres_per_cluster: Option<Estimate>,
    /// Shells 0 .. reported - 1, and all of them pooled.
    pub shells: Vec<ShellSummary>,
    pub all: ShellSummary,
    /// counts[k]: how many central spheres (shell-1 spheres) had k contacts.
    pub central_contacts: Vec<u64>,
    pub shell1_contacts: Vec<u64>,
    /// Local phi of the central spheres, and of shells 0 and 1 together.
    pub central_phi: Histogram,
    pub inner_phi: Histogram,
    pub rdf: RadialDistribution,
    /// (Q4, Q6, weighted Q4, weighted Q6) of each bounded central sphere, in
    /// cluster order.
    pub central_order: Vec<[f64; 4]>,
    /// Spheres given up while building (drop and roll: not settled).
    pub unsettled: u64,
    /// MCM runs that ended at the sweep bound rather than by the radius rule.
    pub stuck: u64,
    /// Contact number per sphere against the contact tolerance.
    pub contact_curve: Vec<CurvePoint>,
    /// Maxwell's count per cluster (contacts less degrees of freedom of
    /// the free spheres), and the clusters where it is negative.
    pub excess: Option<Estimate>,
    pub hypostatic: u64,
    /// Clusters collectively jammed, unjammed and unresolved at the
    /// contact tolerance ([`super::rigidity`]).
    #[serde(default)]
    pub collective: CollectiveCounts,
    /// Spheres loose inside the clusters (in no shell).
    pub loose: u64,
    /// The bootstrap of the intervals, if any.
    #[serde(default)]
    pub bootstrap: Option<Bootstrap>,
    /// The k-Gamma law of the cell volumes of shells 0 and 1 together
    /// (clusters the units), and their reduced volumes
    /// (V - V_min) / (<V> - V_min) binned ([`super::kgamma`]).
    #[serde(default)]
    pub inner_k_gamma: Option<KGamma>,
    #[serde(default)]
    pub inner_reduced_volumes: Option<Histogram>,
}

/// Contact numbers at one tolerance: per reported shell, and pooled; the
/// jamming diagnostics at that tolerance likewise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub tolerance: f64,
    pub shells: Vec<Option<Estimate>>,
    pub all: Option<Estimate>,
    pub jamming_shells: Vec<JammingSummary>,
    pub jamming: JammingSummary,
    /// Clusters (a packing: 0 or 1) hypostatic at this tolerance.
    pub hypostatic: u64,
}

/// Summarises `records` (in cluster order) of clusters in `dim` dimensions;
/// with a bootstrap over clusters, the shells' means get their intervals.
pub fn summarise(dim: Dim, records: &[ClusterRecord], bootstrap: Option<Bootstrap>) -> Summary {
    let reported = records.first().map_or(0, |r| r.shells.len());
    let shells: Vec<ShellSummary> = (0..reported)
        .map(|k| shell_summary(k.to_string(), records, dim, &[k], bootstrap))
        .collect();
    let every: Vec<usize> = (0..reported).collect();
    let all = shell_summary("all".into(), records, dim, &every, bootstrap);
    let mut central_phi = Histogram::new(0.0, 1.0, PHI_BINS);
    let mut inner_phi = Histogram::new(0.0, 1.0, PHI_BINS);
    for r in records {
        if let Some(phi) = r.central_phi {
            central_phi.add(phi);
        }
        for &phi in &r.inner_phi {
            inner_phi.add(phi);
        }
    }
    let mut spheres = Ratio::default();
    for r in records {
        spheres.add(r.spheres as f64, 1.0);
    }
    let density = all.phi_ratio.map_or(f64::NAN, |e| e.mean) / particle_volume(dim);
    // The inner cells' volumes from their local phi, v / phi.
    let v = particle_volume(dim);
    let v_min = smallest_cell(dim);
    let mut inner = KGammaSums::default();
    for r in records {
        let y = r.inner_phi.iter().map(|&phi| v / phi - v_min);
        let (sum, squares) = y.fold((0.0, 0.0), |(s, q), y| (s + y, q + y * y));
        inner.add(r.inner_phi.len() as f64, sum, squares);
    }
    let inner_k_gamma = inner.estimate(v_min, bootstrap);
    let inner_reduced_volumes = inner_k_gamma.map(|fit| {
        let volumes = records
            .iter()
            .flat_map(|r| r.inner_phi.iter().map(|&phi| v / phi));
        reduced_histogram(volumes, &fit)
    });
    Summary {
        clusters: records.len() as u64,
        spheres_per_cluster: spheres.estimate(),
        central_contacts: integer_histogram(records.iter().map(|r| r.central_contacts)),
        shell1_contacts: integer_histogram(
            records
                .iter()
                .flat_map(|r| r.shell1_contacts.iter().copied()),
        ),
        central_phi,
        inner_phi,
        rdf: radial_distribution(dim, records, density),
        central_order: records.iter().filter_map(|r| r.central_order).collect(),
        unsettled: records.iter().map(|r| r.unsettled as u64).sum(),
        stuck: records.iter().map(|r| r.stuck as u64).sum(),
        contact_curve: contact_curve(records, reported),
        excess: {
            let mut e = Ratio::default();
            records.iter().for_each(|r| e.add(r.excess as f64, 1.0));
            e.estimate()
        },
        hypostatic: records.iter().filter(|r| r.excess < 0).count() as u64,
        collective: {
            let mut c = CollectiveCounts::default();
            records
                .iter()
                .filter_map(|r| r.collective)
                .for_each(|v| c.add(v));
            c
        },
        loose: records.iter().map(|r| r.loose as u64).sum(),
        bootstrap,
        shells,
        all,
        inner_k_gamma,
        inner_reduced_volumes,
    }
}

fn shell_summary(
    name: String,
    records: &[ClusterRecord],
    dim: Dim,
    ks: &[usize],
    bootstrap: Option<Bootstrap>,
) -> ShellSummary {
    let v = particle_volume(dim);
    let mut spheres = Ratio::default();
    let mut contacts = Ratio::default();
    let mut phi_mean = Ratio::default();
    let mut cell_volume = Ratio::default();
    let mut order: [Ratio; 4] = Default::default();
    let mut jamming = JammingRatios::default();
    let mut shapes = ShapeRatios::default();
    // Records written before shapes were measured have none: then no
    // shell's shape is told rather than one from some clusters only.
    let shaped = records
        .iter()
        .all(|r| ks.iter().all(|&k| r.shells[k].shape.is_some()));
    let (mut bounded, mut unbounded, mut uncageable, mut too_small) = (0, 0, 0, 0);
    for r in records {
        if shaped {
            shapes.add(r, ks);
        }
        jamming.add_shells(
            ks.iter()
                .map(|&k| (&r.shells[k].jamming, r.shells[k].spheres)),
        );
        let sum =
            |f: &dyn Fn(&super::ShellSums) -> f64| ks.iter().map(|&k| f(&r.shells[k])).sum::<f64>();
        let n = sum(&|s| s.spheres as f64);
        let b = sum(&|s| s.bounded as f64);
        spheres.add(n, 1.0);
        contacts.add(sum(&|s| s.contacts as f64), n);
        phi_mean.add(sum(&|s| s.phi), b);
        cell_volume.add(sum(&|s| s.volume), b);
        for (l, o) in order.iter_mut().enumerate() {
            o.add(sum(&|s| s.order[l]), b);
        }
        bounded += b as u64;
        unbounded += sum(&|s| s.unbounded as f64) as u64;
        uncageable += ks
            .iter()
            .map(|&k| *r.uncageable.get(k).unwrap_or(&0) as u64)
            .sum::<u64>();
        too_small += ks
            .iter()
            .map(|&k| *r.too_small.get(k).unwrap_or(&0) as u64)
            .sum::<u64>();
    }
    // Every mean over the same resampled clusters, drawn once.
    let [o4, o6, w4, w6] = &order;
    let ([spheres, contacts, phi_mean, cell_volume, q4, q6, q4_weighted, q6_weighted], k) =
        estimates_with(
            bootstrap,
            [&spheres, &contacts, &phi_mean, &cell_volume, o4, o6, w4, w6],
            &[&shapes.k_gamma],
        );
    let k_gamma = shapes
        .k_gamma
        .estimate(smallest_cell(dim), None)
        .map(|mut fit| {
            fit.k.interval = k[0];
            fit
        });
    ShellSummary {
        shell: name,
        spheres,
        contacts,
        phi_mean,
        // v / (mean cell volume), its error carried through the inverse.
        phi_ratio: cell_volume.map(|e| inverse(v, e)),
        q4,
        q6,
        q4_weighted,
        q6_weighted,
        bounded,
        unbounded,
        uncageable,
        too_small,
        jamming: jamming.summary(),
        // No bootstrap: the mean of many cells' beta is normal, and its
        // interval would cost as much as k's.
        beta_surface: shapes.beta_surface.estimate(),
        beta_volume: shapes.beta_volume.estimate(),
        k_gamma,
        beta_surface_histogram: beta_histogram_of(records, ks, |s| &s.beta_surface_counts),
        beta_volume_histogram: beta_histogram_of(records, ks, |s| &s.beta_volume_counts),
    }
}

/// The cell shapes' sums of a shell summary, a unit per cluster.
#[derive(Default)]
struct ShapeRatios {
    beta_surface: Ratio,
    beta_volume: Ratio,
    k_gamma: KGammaSums,
}

impl ShapeRatios {
    /// The shells `ks` of record `r`.
    fn add(&mut self, r: &ClusterRecord, ks: &[usize]) {
        let shape = |f: &dyn Fn(&ShapeSums) -> f64| {
            ks.iter()
                .map(|&k| r.shells[k].shape.as_ref().map_or(0.0, f))
                .sum::<f64>()
        };
        let cells = shape(&|s| s.cells as f64);
        self.beta_surface.add(shape(&|s| s.beta_surface), cells);
        self.beta_volume.add(shape(&|s| s.beta_volume), cells);
        let bounded: u32 = ks.iter().map(|&k| r.shells[k].bounded).sum();
        self.k_gamma.add(
            bounded as f64,
            shape(&|s| s.excess),
            shape(&|s| s.excess_squares),
        );
    }
}

/// The histogram of the counts `counts` picks from the shells `ks` of
/// every record; None if some record has none (written before they were
/// counted).
fn beta_histogram_of(
    records: &[ClusterRecord],
    ks: &[usize],
    counts: impl Fn(&ShapeSums) -> &Vec<u32>,
) -> Option<Histogram> {
    let mut total = vec![0u64; BETA_BINS];
    for r in records {
        for &k in ks {
            let c = counts(r.shells[k].shape.as_ref()?);
            if c.len() != BETA_BINS {
                return None;
            }
            for (t, &c) in total.iter_mut().zip(c) {
                *t += c as u64;
            }
        }
    }
    (!records.is_empty()).then(|| beta_histogram(total))
}

fn contact_curve(records: &[ClusterRecord], reported: usize) -> Vec<CurvePoint> {
    let every: Vec<usize> = (0..reported).collect();
    curve_tolerances()
        .iter()
        .enumerate()
        .map(|(t, &tolerance)| {
            let estimate = |ks: &[usize]| {
                let mut r = Ratio::default();
                for rec in records {
                    let contacts: u32 = ks.iter().map(|&k| rec.contacts_by_tol[t][k]).sum();
                    let spheres: u32 = ks.iter().map(|&k| rec.shells[k].spheres).sum();
                    r.add(contacts as f64, spheres as f64);
                }
                r.estimate()
            };
            let jamming = |ks: &[usize]| {
                let mut j = JammingRatios::default();
                for rec in records {
                    j.add_shells(
                        ks.iter()
                            .map(|&k| (&rec.jamming_by_tol[t][k], rec.shells[k].spheres)),
                    );
                }
                j.summary()
            };
            CurvePoint {
                tolerance,
                shells: (0..reported).map(|k| estimate(&[k])).collect(),
                all: estimate(&every),
                jamming_shells: (0..reported).map(|k| jamming(&[k])).collect(),
                jamming: jamming(&every),
                hypostatic: records.iter().filter(|r| r.excess_by_tol[t] < 0).count() as u64,
            }
        })
        .collect()
}

/// g(r) around the central sphere: the mean count per bin over clusters
/// and its standard error.
fn radial_distribution(dim: Dim, records: &[ClusterRecord], density: f64) -> RadialDistribution {
    let bins = records.first().map_or(0, |r| r.radial.len());
    let c = records.len() as f64;
    let counts = (0..bins).map(|b| {
        let counts: Vec<f64> = records.iter().map(|x| x.radial[b] as f64).collect();
        let mean = counts.iter().sum::<f64>() / c;
        let var = counts.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (c - 1.0).max(1.0);
        (mean, (var / c).sqrt())
    });
    RadialDistribution::from_counts(dim, density, 1.0, counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::ShellSums;

    fn record(index: u64, contacts: u32, volume: f64) -> ClusterRecord {
        let v = particle_volume(Dim::Three);
        let central = ShellSums {
            spheres: 1,
            contacts,
            bounded: 1,
            unbounded: 0,
            phi: v / volume,
            volume,
            order: [0.1, 0.5, 0.2, 0.6],
            jamming: Default::default(),
            shape: None,
        };
        ClusterRecord {
            index,
            spheres: 1 + contacts,
            shells: vec![central],
            central_contacts: contacts,
            central_phi: Some(v / volume),
            central_order: Some([0.1, 0.5, 0.2, 0.6]),
            shell1_contacts: vec![],
            inner_phi: vec![v / volume],
            radial: vec![0; 51],
            uncageable: vec![0],
            too_small: vec![0],
            unsettled: 0,
            stuck: 0,
            contacts_by_tol: vec![vec![contacts]; 11],
            jamming_by_tol: vec![vec![Default::default()]; 11],
            excess: 0,
            excess_by_tol: vec![0; 11],
            collective: None,
            loose: 0,
        }
    }

    #[test]
    fn both_kinds_of_phi_and_the_histograms() {
        let v = particle_volume(Dim::Three);
        let records = [record(0, 4, 1.0), record(1, 6, 2.0)];
        let s = summarise(Dim::Three, &records, None);
        let c = &s.shells[0];
        assert_eq!(c.contacts.unwrap().mean, 5.0);
        assert!((c.phi_mean.unwrap().mean - 0.75 * v).abs() < 1e-15);
        // The ratio is v over the mean volume 1.5: below the mean of phi.
        assert!((c.phi_ratio.unwrap().mean - v / 1.5).abs() < 1e-15);
        assert_eq!(s.central_contacts, vec![0, 0, 0, 0, 1, 0, 1]);
        assert_eq!(s.central_phi.counts.iter().sum::<u64>(), 2);
        assert_eq!(s.central_order.len(), 2);
        assert_eq!(
            s.all,
            ShellSummary {
                shell: "all".into(),
                ..c.clone()
            }
        );
    }

    /// The shells' beta counts add up over clusters and shells; records
    /// without them (written before) give no histogram.
    #[test]
    fn beta_histograms_add_the_records_counts() {
        let old = [record(0, 4, 1.0), record(1, 6, 2.0)];
        assert_eq!(
            summarise(Dim::Three, &old, None).all.beta_surface_histogram,
            None
        );
        let counted = |index, bin: usize| {
            let mut r = record(index, 4, 1.0);
            let mut counts = vec![0; BETA_BINS];
            counts[bin] = 1;
            r.shells[0].shape = Some(ShapeSums {
                cells: 1,
                beta_surface_counts: counts.clone(),
                beta_volume_counts: counts,
                ..Default::default()
            });
            r
        };
        let s = summarise(Dim::Three, &[counted(0, 40), counted(1, 49)], None);
        let h = s.shells[0].beta_volume_histogram.as_ref().unwrap();
        assert_eq!(
            (h.counts[40], h.counts[49], h.counts.iter().sum::<u64>()),
            (1, 1, 2)
        );
        assert_eq!(s.all.beta_surface_histogram.as_ref(), Some(h));
    }
}
