//! The analysis of a whole packing, periodic or finite, with the field names
//! of the cluster ensembles so one report reads both: local phi of every
//! sphere from its Voronoi cell, contact numbers against the tolerance,
//! Voronoi neighbours, g(r), Q4 and Q6 (classic and facet-weighted), and the
//! fraction of fcc- or hcp-like spheres. Diameters are 1.
//!
//! A finite sample (an experiment's) leaves out of the statistics every
//! sphere closer than a margin to the box that bounds the centres: their
//! cells are cut by the sample's edge.

use super::bond_order::{order_pair, REFERENCES};
use super::cluster::{curve_tolerances, particle_volume};
use super::contacts::{gaps, network};
use super::jamming::{diagnose, Diagnosis, JammingRatios, JammingSums};
use super::rdf::{self, RadialDistribution};
use super::stats::{integer_histogram, inverse, Bootstrap, Estimate, Histogram, Ratio};
use super::summary::{CurvePoint, ShellSummary};
use crate::analysis::tuning::{CRYSTAL_DISTANCE, CURVE_WIDEST, PHI_BINS, RDF_BIN};
use crate::delaunay::Delaunay3;
use crate::geom::neighbours::{min_image, within};
use crate::geom::predicates::Arithmetic;
use crate::geom::vector::{norm2, Vec3};
use crate::geom::Dim;
use crate::voronoi::{periodic_cells_with, Cell, Voronoi3, VoronoiError};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Crystallinity {
    pub distance: f64,
    pub fcc: f64,
    pub hcp: f64,
}

/// The overlapping pairs of a packing (gap below zero), in diameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Overlaps {
    pub pairs: u64,
    /// The deepest overlap and the mean over the overlapping pairs (0
    /// when none overlaps).
    pub largest: f64,
    pub mean: f64,
}

impl Overlaps {
    /// Over every pair of `gaps` (each row holds both ends' pairs).
    fn of(gaps: &[Vec<(u32, f64)>]) -> Overlaps {
        let (mut pairs, mut sum, mut largest) = (0u64, 0.0, 0.0f64);
        for (i, row) in gaps.iter().enumerate() {
            for &(j, g) in row {
                if (j as usize) > i && g < 0.0 {
                    pairs += 1;
                    sum += -g;
                    largest = largest.max(-g);
                }
            }
        }
        Overlaps {
            pairs,
            largest,
            mean: if pairs > 0 { sum / pairs as f64 } else { 0.0 },
        }
    }
}

/// The result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackingSummary {
    pub spheres: u64,
    /// Spheres in the statistics (finite samples: away from the edge).
    pub analysed: u64,
    pub excluded: u64,
    pub margin: Option<f64>,
    pub contact_tol: f64,
    /// Over all pairs of the sample; overlaps count as contacts.
    #[serde(default)]
    pub overlaps: Overlaps,
    /// Periodic: spheres x v / box volume; equals phi_ratio of `all`.
    pub phi_global: Option<f64>,
    /// The analysed spheres, as one "shell" (errors over spheres).
    pub all: ShellSummary,
    /// counts[k]: analysed spheres with k contacts at `contact_tol`.
    #[serde(default)]
    pub contact_counts: Vec<u64>,
    pub voronoi_neighbours: Option<Estimate>,
    pub phi: Histogram,
    pub rdf: RadialDistribution,
    pub contact_curve: Vec<CurvePoint>,
    /// (Q4, Q6, weighted Q4, weighted Q6) of every analysed sphere.
    pub order: Vec<[f64; 4]>,
    pub crystalline: Crystallinity,
    /// Maxwell's count at `contact_tol`: contacts among the free
    /// non-rattlers (a finite sample's edge held) and their degrees of
    /// freedom; fewer contacts than freedoms is hypostatic.
    pub constraints: u64,
    pub freedoms: u64,
    /// The bootstrap of the intervals (over spheres), if any.
    #[serde(default)]
    pub bootstrap: Option<Bootstrap>,
}

/// The jamming diagnostics of a periodic packing (diameter 1) at gaps up
/// to `tol`.
pub fn jamming_of_packing(positions: &[Vec3], sides: [f64; 3], tol: f64) -> Diagnosis {
    let sides = Some(sides);
    let contacts = network(&gaps(positions, sides, tol), tol);
    let bond = |i: usize, j: usize| min_image(&positions[i], &positions[j], sides);
    diagnose(
        Dim::Three,
        &contacts,
        bond,
        &vec![false; positions.len()],
        true,
    )
}

/// The box that bounds the centres of a finite sample: its lowest and
/// highest corners.
pub fn bounds(positions: &[Vec3]) -> [Vec3; 2] {
    let lo = [0, 1, 2].map(|k| positions.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min));
    let hi = [0, 1, 2].map(|k| {
        positions
            .iter()
            .map(|p| p[k])
            .fold(f64::NEG_INFINITY, f64::max)
    });
    [lo, hi]
}

/// The spheres of a finite sample at least `margin` from the edge of the
/// box that bounds the centres: those in its statistics.
pub fn inside_margin(positions: &[Vec3], margin: f64) -> Vec<usize> {
    let [lo, hi] = bounds(positions);
    (0..positions.len())
        .filter(|&i| {
            (0..3).all(|k| positions[i][k] >= lo[k] + margin && positions[i][k] <= hi[k] - margin)
        })
        .collect()
}

/// Every sphere's own values, in input order (diameter 1): what the
/// summary averages. Cell values are None for spheres whose cell was not
/// computed (a finite sample's edge) or is unbounded.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerSphere {
    /// Left out of the statistics (within the margin of a finite sample's
    /// edge).
    pub excluded: Vec<bool>,
    pub volume: Vec<Option<f64>>,
    pub phi_local: Vec<Option<f64>>,
    /// Contacts at the contact tolerance (overlaps included).
    pub contacts: Vec<u32>,
    pub voronoi_neighbours: Vec<Option<u32>>,
    pub q4: Vec<Option<f64>>,
    pub q6: Vec<Option<f64>>,
    pub q4_weighted: Vec<Option<f64>>,
    pub q6_weighted: Vec<Option<f64>>,
    /// The jamming diagnostics at the contact tolerance.
    pub rattler: Vec<bool>,
    pub locally_jammed: Vec<bool>,
}

impl PerSphere {
    fn new(n: usize, excluded: Vec<bool>) -> PerSphere {
        PerSphere {
            excluded,
            volume: vec![None; n],
            phi_local: vec![None; n],
            contacts: vec![0; n],
            voronoi_neighbours: vec![None; n],
            q4: vec![None; n],
            q6: vec![None; n],
            q4_weighted: vec![None; n],
            q6_weighted: vec![None; n],
            rattler: vec![false; n],
            locally_jammed: vec![false; n],
        }
    }
}

/// Analyses `positions` (diameter 1) in the periodic box `sides`, or as a
/// finite sample with `margin` when `sides` is None.
pub fn analyse(
    positions: &[Vec3],
    sides: Option<[f64; 3]>,
    contact_tol: f64,
    margin: f64,
    bootstrap: Option<Bootstrap>,
) -> Result<PackingSummary, VoronoiError> {
    Ok(analyse_spheres(positions, sides, contact_tol, margin, bootstrap)?.0)
}

/// [`analyse`], with every sphere's values; with a bootstrap over the
/// analysed spheres, the means get their intervals.
pub fn analyse_spheres(
    positions: &[Vec3],
    sides: Option<[f64; 3]>,
    contact_tol: f64,
    margin: f64,
    bootstrap: Option<Bootstrap>,
) -> Result<(PackingSummary, PerSphere), VoronoiError> {
    let n = positions.len();
    let bond = |i: usize, j: usize| min_image(&positions[i], &positions[j], sides);
    let (cells, analysed): (Vec<Cell>, Vec<usize>) = match sides {
        Some(l) => {
            let c = periodic_cells_with(positions, l, Arithmetic::Exact)?;
            (c.cells, (0..n).collect())
        }
        None => {
            let inside = inside_margin(positions, margin);
            let dt = Delaunay3::new(positions.to_vec())?;
            let voronoi = Voronoi3::new(&dt);
            let which: Vec<u32> = inside.iter().map(|&i| i as u32).collect();
            (voronoi.cells(&which), inside)
        }
    };
    let cell_of = |a: usize| match sides {
        Some(_) => &cells[analysed[a]],
        None => &cells[a],
    };
    let v = particle_volume(Dim::Three);
    let near = gaps(positions, sides, contact_tol.max(CURVE_WIDEST));
    // The sample's edge is held, as the rest of the packing would hold it.
    let mut held = vec![sides.is_none(); n];
    for &i in &analysed {
        held[i] = false;
    }
    let diagnosis = |tol: f64| {
        let bond = |i: usize, j: usize| bond(i, j);
        diagnose(
            Dim::Three,
            &network(&near, tol),
            bond,
            &held,
            sides.is_some(),
        )
    };
    let at_tol = diagnosis(contact_tol);
    let mut each = PerSphere::new(n, held.clone());
    each.contacts = near
        .iter()
        .map(|gaps| gaps.iter().filter(|&&(_, g)| g <= contact_tol).count() as u32)
        .collect();
    each.rattler.clone_from(&at_tol.rattler);
    each.locally_jammed.clone_from(&at_tol.locally_jammed);
    let by_tol: Vec<Diagnosis> = curve_tolerances().iter().map(|&t| diagnosis(t)).collect();
    let mut jamming = JammingRatios::default();
    let mut jamming_curve = vec![JammingRatios::default(); by_tol.len()];
    let one_sphere = |d: &Diagnosis, i: usize| {
        let mut s = JammingSums::default();
        s.add(d, i);
        s
    };
    let mut spheres = Ratio::default();
    let mut contacts = Ratio::default();
    let mut phi_mean = Ratio::default();
    let mut volume = Ratio::default();
    let mut order_sums: [Ratio; 4] = Default::default();
    let mut voronoi_neighbours = Ratio::default();
    let mut phi = Histogram::new(0.0, 1.0, PHI_BINS);
    let tolerances = curve_tolerances();
    let mut curve: Vec<Ratio> = vec![Ratio::default(); tolerances.len()];
    let mut order = Vec::new();
    let (mut bounded, mut unbounded) = (0, 0);
    let (mut fcc, mut hcp) = (0, 0);
    for (a, &i) in analysed.iter().enumerate() {
        let cell = cell_of(a);
        let gaps = &near[i];
        spheres.add(1.0, 1.0);
        contacts.add(each.contacts[i] as f64, 1.0);
        for (r, &t) in curve.iter_mut().zip(&tolerances) {
            r.add(gaps.iter().filter(|&&(_, g)| g <= t).count() as f64, 1.0);
        }
        jamming.add_shells(std::iter::once((&one_sphere(&at_tol, i), 1)));
        for (j, d) in jamming_curve.iter_mut().zip(&by_tol) {
            j.add_shells(std::iter::once((&one_sphere(d, i), 1)));
        }
        let Some(vol) = cell.volume else {
            unbounded += 1;
            continue;
        };
        bounded += 1;
        let local = v / vol;
        each.volume[i] = Some(vol);
        each.phi_local[i] = Some(local);
        each.voronoi_neighbours[i] = Some(cell.facets.len() as u32);
        phi_mean.add(local, 1.0);
        volume.add(vol, 1.0);
        phi.add(local);
        voronoi_neighbours.add(cell.facets.len() as f64, 1.0);
        let bonds: Vec<Vec3> = cell
            .facets
            .iter()
            .map(|f| bond(i, f.neighbour as usize))
            .collect();
        let areas: Vec<f64> = cell.facets.iter().map(|f| f.area).collect();
        let [q4, q6] = order_pair(Dim::Three, &bonds, &vec![1.0; bonds.len()]);
        let [w4, w6] = order_pair(Dim::Three, &bonds, &areas);
        for (s, q) in order_sums.iter_mut().zip([q4, q6, w4, w6]) {
            s.add(q, 1.0);
        }
        order.push([q4, q6, w4, w6]);
        each.q4[i] = Some(q4);
        each.q6[i] = Some(q6);
        each.q4_weighted[i] = Some(w4);
        each.q6_weighted[i] = Some(w6);
        let near = |r: [f64; 2]| (q4 - r[0]).hypot(q6 - r[1]) <= CRYSTAL_DISTANCE;
        fcc += near(REFERENCES[0].1) as u64;
        hcp += near(REFERENCES[1].1) as u64;
    }
    let [q4, q6, q4_weighted, q6_weighted] = order_sums.map(|o| o.estimate_with(bootstrap));
    let phi_ratio = volume.estimate_with(bootstrap).map(|e| inverse(v, e));
    let all = ShellSummary {
        shell: "all".into(),
        spheres: spheres.estimate(),
        contacts: contacts.estimate_with(bootstrap),
        phi_mean: phi_mean.estimate_with(bootstrap),
        phi_ratio,
        q4,
        q6,
        q4_weighted,
        q6_weighted,
        bounded,
        unbounded,
        uncageable: 0,
        too_small: 0,
        jamming: jamming.summary(),
    };
    let count = analysed.len() as u64;
    let box_volume = sides.map(|l| l[0] * l[1] * l[2]);
    let density = match box_volume {
        Some(vol) => n as f64 / vol,
        None => phi_ratio.map_or(f64::NAN, |e| e.mean) / v,
    };
    let reach = match sides {
        Some(l) => 0.5 * l.iter().copied().fold(f64::INFINITY, f64::min),
        None => margin,
    };
    let summary = PackingSummary {
        spheres: n as u64,
        analysed: count,
        excluded: n as u64 - count,
        margin: sides.is_none().then_some(margin),
        contact_tol,
        overlaps: Overlaps::of(&near),
        contact_counts: integer_histogram(analysed.iter().map(|&i| each.contacts[i])),
        phi_global: box_volume.map(|vol| n as f64 * v / vol),
        all,
        voronoi_neighbours: voronoi_neighbours.estimate(),
        phi,
        rdf: radial_distribution(positions, sides, &analysed, reach, density),
        contact_curve: tolerances
            .iter()
            .zip(&curve)
            .zip(jamming_curve.iter().zip(&by_tol))
            .map(|((&tolerance, r), (j, d))| CurvePoint {
                tolerance,
                shells: Vec::new(),
                all: r.estimate(),
                jamming_shells: Vec::new(),
                jamming: j.summary(),
                hypostatic: (d.excess() < 0) as u64,
            })
            .collect(),
        order,
        crystalline: Crystallinity {
            distance: CRYSTAL_DISTANCE,
            fcc: fcc as f64 / bounded.max(1) as f64,
            hcp: hcp as f64 / bounded.max(1) as f64,
        },
        constraints: at_tol.constraints,
        freedoms: at_tol.freedoms,
        bootstrap,
    };
    Ok((summary, each))
}

/// The frames of a trajectory pooled: each value's mean over the frames,
/// with the standard error over frames (frames, not spheres, are the
/// independent samples, as clusters are for ensembles).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FramesPooled {
    pub frames: u64,
    pub phi_global: Option<Estimate>,
    pub contacts: Option<Estimate>,
    pub phi_mean: Option<Estimate>,
    pub phi_ratio: Option<Estimate>,
    pub q4: Option<Estimate>,
    pub q6: Option<Estimate>,
    pub rattler_fraction: Option<Estimate>,
    pub nonrattler_contacts: Option<Estimate>,
    pub locally_jammed: Option<Estimate>,
    pub overlapping_pairs: Option<Estimate>,
}

/// Pools the summaries of the frames of one trajectory; with a bootstrap
/// over frames, the means get their intervals.
pub fn pool_frames(frames: &[PackingSummary], bootstrap: Option<Bootstrap>) -> FramesPooled {
    let over = |value: &dyn Fn(&PackingSummary) -> Option<f64>| {
        let mut r = Ratio::default();
        for s in frames {
            if let Some(x) = value(s) {
                r.add(x, 1.0);
            }
        }
        r.estimate_with(bootstrap)
    };
    let mean = |e: &Option<Estimate>| e.map(|e| e.mean);
    FramesPooled {
        frames: frames.len() as u64,
        phi_global: over(&|s| s.phi_global),
        contacts: over(&|s| mean(&s.all.contacts)),
        phi_mean: over(&|s| mean(&s.all.phi_mean)),
        phi_ratio: over(&|s| mean(&s.all.phi_ratio)),
        q4: over(&|s| mean(&s.all.q4)),
        q6: over(&|s| mean(&s.all.q6)),
        rattler_fraction: over(&|s| mean(&s.all.jamming.rattler_fraction)),
        nonrattler_contacts: over(&|s| mean(&s.all.jamming.nonrattler_contacts)),
        locally_jammed: over(&|s| mean(&s.all.jamming.locally_jammed)),
        overlapping_pairs: over(&|s| Some(s.overlaps.pairs as f64)),
    }
}

/// g(r) from the analysed spheres to all others, out to `reach`, with the
/// Poisson error of each bin's count.
fn radial_distribution(
    p: &[Vec3],
    sides: Option<[f64; 3]>,
    analysed: &[usize],
    reach: f64,
    density: f64,
) -> RadialDistribution {
    let bins = (reach / RDF_BIN).floor() as usize;
    let near = within(p, sides, reach.max(RDF_BIN));
    let mut counts = vec![0u64; bins];
    for &i in analysed {
        for &j in &near[i] {
            let bin = rdf::bin_of(norm2(&min_image(&p[i], &p[j], sides)).sqrt());
            if bin < bins {
                counts[bin] += 1;
            }
        }
    }
    let centres = analysed.len().max(1) as f64;
    let counts = counts.iter().map(|&n| (n as f64, (n as f64).sqrt()));
    RadialDistribution::from_counts(Dim::Three, density, centres, counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::Cubic;

    /// fcc and hcp crystals: every sphere at pi / (3 sqrt 2), 12 contacts at
    /// a tight tolerance, and its reference (Q4, Q6).
    #[test]
    fn fcc_and_hcp_crystals() {
        let a = std::f64::consts::SQRT_2;
        let fcc = Cubic::FaceCentred.block(4, a);
        let l = 4.0 * a;
        let (hcp, hcp_box) = hcp_block(4, 3, 2);
        for (points, sides, reference) in [
            (fcc, [l; 3], REFERENCES[0].1),
            (hcp, hcp_box, REFERENCES[1].1),
        ] {
            let s = analyse(&points, Some(sides), 1e-9, 2.0, None).unwrap();
            let phi = std::f64::consts::PI / (3.0 * 2f64.sqrt());
            assert!((s.phi_global.unwrap() - phi).abs() < 1e-12);
            assert!((s.all.phi_mean.unwrap().mean - phi).abs() < 1e-12);
            assert!(s.all.phi_mean.unwrap().error < 1e-12, "every sphere alike");
            assert_eq!(s.all.contacts.unwrap().mean, 12.0);
            assert_eq!(s.voronoi_neighbours.unwrap().mean, 12.0);
            let [q4, q6] = [s.all.q4.unwrap().mean, s.all.q6.unwrap().mean];
            assert!(
                (q4 - reference[0]).abs() < 5e-5 && (q6 - reference[1]).abs() < 5e-5,
                "{q4} {q6}"
            );
            assert_eq!(s.crystalline.fcc + s.crystalline.hcp, 1.0);
            // g(r): the 12 neighbours at distance 1.
            let one = rdf::bin_of(1.0);
            let shell = rdf::bin_volume(Dim::Three, one);
            assert!((s.rdf.g[one] * shell * s.rdf.density - 12.0).abs() < 1e-9);
        }
    }

    /// An hcp block of nx x ny x nz orthorhombic cells (4 spheres each,
    /// sides 1, sqrt 3, 2 sqrt(2/3)), nearest neighbours at 1.
    fn hcp_block(nx: usize, ny: usize, nz: usize) -> (Vec<Vec3>, [f64; 3]) {
        let (b, c) = (3f64.sqrt(), 2.0 * (2.0f64 / 3.0).sqrt());
        let basis = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5 * b, 0.0],
            [0.5, b / 6.0, 0.5 * c],
            [0.0, b * 2.0 / 3.0, 0.5 * c],
        ];
        let mut out = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    for q in basis {
                        out.push([q[0] + i as f64, q[1] + j as f64 * b, q[2] + k as f64 * c]);
                    }
                }
            }
        }
        (out, [nx as f64, ny as f64 * b, nz as f64 * c])
    }

    #[test]
    fn a_finite_sample_leaves_out_its_edge() {
        let a = std::f64::consts::SQRT_2;
        let points = Cubic::FaceCentred.block(6, a);
        let s = analyse(&points, None, 1e-9, 2.0, None).unwrap();
        assert!(s.excluded > 0 && s.analysed > 0);
        assert_eq!(s.all.unbounded, 0, "the margin keeps cut cells out");
        assert_eq!(s.all.contacts.unwrap().mean, 12.0);
    }
}
