//! The k-Gamma law of Voronoi cell volumes (Aste & Di Matteo, "Emergence
//! of Gamma distributions in granular materials and packing models", Phys.
//! Rev. E 77, 021309, 2008): the volumes V of the cells of equal spheres,
//! measured from the smallest cell any packing allows, V_min, follow
//!
//!   f(V) = k^k / Gamma(k) (V - V_min)^(k-1) / (<V> - V_min)^k
//!          exp(-k (V - V_min) / (<V> - V_min)),
//!
//! whose one parameter is fixed by the first two moments,
//! k = (<V> - V_min)^2 / Var V. In the reduced volume
//! x = (V - V_min) / (<V> - V_min) it is the Gamma density of shape k and
//! mean 1, the form in which the paper compares packings.
//!
//! V_min for spheres of diameter d is the regular dodecahedron circumscribed
//! about the sphere (inradius d / 2): no Voronoi cell of a packing of equal
//! spheres is smaller (the dodecahedral conjecture of L. Fejes Tóth, 1943,
//! proved by Hales & McLaughlin, J. Amer. Math. Soc. 23, 299, 2010), and
//! Aste & Di Matteo use it, 0.694 d^3. Exactly:
//! V_min = (15 + 7 sqrt 5) / 4 a^3 with edge a = 20 r / sqrt(250 + 110 sqrt 5),
//! r = d / 2: 0.693786... d^3. For disks (2D) the circumscribed regular
//! hexagon, sqrt(3) / 2 d^2 (Fejes Tóth), is the smallest cell.

use super::stats::{intervals, Bootstrap, Estimate, Histogram, Resampled};
use crate::analysis::tuning::{REDUCED_BINS, REDUCED_WIDEST};
use crate::geom::Dim;
use serde::{Deserialize, Serialize};

/// The smallest Voronoi cell of a sphere (disk) of diameter 1 among equal
/// ones: the regular dodecahedron (hexagon) of inradius 1/2.
pub fn smallest_cell(dim: Dim) -> f64 {
    let r: f64 = 0.5;
    match dim {
        Dim::Three => {
            let s5 = 5f64.sqrt();
            let edge = 20.0 * r / (250.0 + 110.0 * s5).sqrt();
            (15.0 + 7.0 * s5) / 4.0 * edge.powi(3)
        }
        Dim::Two => 2.0 * 3f64.sqrt() * r * r,
    }
}

/// The fitted law: k with its error (over the units summed: clusters, or
/// the spheres of a packing) and interval, and the moments it came from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KGamma {
    /// k = (<V> - V_min)^2 / Var V; `count` is the cells, `clusters` the
    /// units.
    pub k: Estimate,
    pub v_min: f64,
    /// <V> and the sample variance of V.
    pub mean_volume: f64,
    pub variance: f64,
}

impl KGamma {
    /// The fitted density of V.
    pub fn density(&self, v: f64) -> f64 {
        let scale = self.mean_volume - self.v_min;
        reduced_density(self.k.mean, (v - self.v_min) / scale) / scale
    }

    /// The reduced volume (V - V_min) / (<V> - V_min).
    pub fn reduced(&self, v: f64) -> f64 {
        (v - self.v_min) / (self.mean_volume - self.v_min)
    }

    /// The counts the law expects in each bin of `h`, a histogram of
    /// `total` reduced volumes (the density integrated over each bin by
    /// Simpson's rule).
    pub fn expected_counts(&self, h: &Histogram, total: f64) -> Vec<f64> {
        let k = self.k.mean;
        (0..h.counts.len())
            .map(|b| {
                let lo = h.lo + b as f64 * h.width;
                let f = |x: f64| reduced_density(k, x);
                total * h.width / 6.0 * (f(lo) + 4.0 * f(lo + 0.5 * h.width) + f(lo + h.width))
            })
            .collect()
    }
}

/// The Gamma density of shape k and mean 1 at x >= 0:
/// k^k x^(k-1) exp(-k x) / Gamma(k).
pub fn reduced_density(k: f64, x: f64) -> f64 {
    if !(x > 0.0) {
        return 0.0;
    }
    (k * k.ln() + (k - 1.0) * x.ln() - k * x - ln_gamma(k)).exp()
}

/// ln Gamma(x) for x > 0, by Lanczos' series (g = 7, nine terms: about 15
/// digits).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Per unit (a cluster's shell, or one sphere of a packing): how many
/// cells, and the sums of y = V - V_min and y^2 (about V_min, where the
/// variance loses fewer digits than about 0).
#[derive(Clone, Debug, Default)]
pub struct KGammaSums {
    units: Vec<[f64; 3]>,
}

impl KGammaSums {
    /// Adds a unit of `cells` cells with sums `sum` of y and `squares` of
    /// y^2.
    pub fn add(&mut self, cells: f64, sum: f64, squares: f64) {
        self.units.push([cells, sum, squares]);
    }

    /// k and its moments from the summed units; None with fewer than two
    /// cells or no spread. The error is the delta-method one over units
    /// (as [`super::stats::Ratio`]'s), the interval the bootstrap's over
    /// units, both when there are at least two units.
    pub fn estimate(&self, v_min: f64, bootstrap: Option<Bootstrap>) -> Option<KGamma> {
        let [n, sy, syy] = total(self.units.iter());
        let (k, mean, variance) = moments(n, sy, syy)?;
        let c = self.units.len() as f64;
        let error = if self.units.len() > 1 {
            // k = m^2 / (f q), m = sy / n, s = syy / n, q = s - m^2,
            // f = (n - 1) / n; per unit, the linear change of k.
            let (m, s) = (sy / n, syy / n);
            let q = s - m * m;
            let f = (n - 1.0) / n;
            let dm = 2.0 * m / (f * q) * (1.0 + m * m / q);
            let ds = -m * m / (f * q * q);
            let sum: f64 = self
                .units
                .iter()
                .map(|u| (dm * (u[1] - m * u[0]) + ds * (u[2] - s * u[0])).powi(2))
                .sum();
            (c / (c - 1.0) * sum).sqrt() / n
        } else {
            f64::NAN
        };
        Some(KGamma {
            k: Estimate {
                mean: k,
                error,
                count: n,
                clusters: self.units.len() as u64,
                interval: intervals(bootstrap, &[self])[0],
            },
            v_min,
            mean_volume: v_min + mean,
            variance,
        })
    }
}

impl Resampled for KGammaSums {
    fn units(&self) -> usize {
        self.units.len()
    }

    /// k over the units picked.
    fn statistic(&self, picks: &[u32]) -> Option<f64> {
        let [n, sy, syy] = total(picks.iter().map(|&i| &self.units[i as usize]));
        moments(n, sy, syy).map(|m| m.0)
    }
}

fn total<'a>(units: impl Iterator<Item = &'a [f64; 3]>) -> [f64; 3] {
    units.fold([0.0; 3], |t, u| [t[0] + u[0], t[1] + u[1], t[2] + u[2]])
}

/// (k, mean of y, sample variance) of n cells with sums sy and syy.
fn moments(n: f64, sy: f64, syy: f64) -> Option<(f64, f64, f64)> {
    if !(n >= 2.0) {
        return None;
    }
    let mean = sy / n;
    let variance = (syy / n - mean * mean) * n / (n - 1.0);
    (variance > 0.0).then(|| (mean * mean / variance, mean, variance))
}

/// The histogram of the reduced volumes of `volumes` under `fit`, over
/// [0, [`REDUCED_WIDEST`]).
pub fn reduced_histogram(volumes: impl IntoIterator<Item = f64>, fit: &KGamma) -> Histogram {
    let mut h = Histogram::new(0.0, REDUCED_WIDEST, REDUCED_BINS);
    for v in volumes {
        h.add(fit.reduced(v));
    }
    h
}

/// k of the cell volumes `volumes` (diameter 1), each cell its own unit
/// (the spheres of a packing), with the reduced histogram.
pub fn fit_volumes(
    dim: Dim,
    volumes: &[f64],
    bootstrap: Option<Bootstrap>,
) -> Option<(KGamma, Histogram)> {
    let v_min = smallest_cell(dim);
    let mut sums = KGammaSums::default();
    for &v in volumes {
        let y = v - v_min;
        sums.add(1.0, y, y * y);
    }
    let fit = sums.estimate(v_min, bootstrap)?;
    Some((fit, reduced_histogram(volumes.iter().copied(), &fit)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The dodecahedron's volume a second way: twelve pentagons of edge a,
    /// area a^2 sqrt(25 + 10 sqrt 5) / 4, at distance r = 1/2, with
    /// r = (a / 2) phi^2 / sqrt(3 - phi) (phi the golden ratio): V = 12 A r / 3;
    /// the paper's 0.694; the hexagon's sqrt 3 / 2.
    #[test]
    fn smallest_cells() {
        let v = smallest_cell(Dim::Three);
        let phi = (1.0 + 5f64.sqrt()) / 2.0;
        let a = 2.0 * 0.5 * (3.0 - phi).sqrt() / (phi * phi);
        let face = a * a * (25.0 + 10.0 * 5f64.sqrt()).sqrt() / 4.0;
        assert!((v - 12.0 * face * 0.5 / 3.0).abs() < 1e-14, "{v}");
        assert!((v - 0.694).abs() < 5e-4);
        assert!((smallest_cell(Dim::Two) - 3f64.sqrt() / 2.0).abs() < 1e-15);
    }

    #[test]
    fn ln_gamma_at_known_points() {
        for (x, g) in [
            (1.0, 1.0),
            (2.0, 1.0),
            (5.0, 24.0),
            (0.5, std::f64::consts::PI.sqrt()),
        ] {
            assert!((ln_gamma(x) - f64::ln(g)).abs() < 1e-13, "{x}");
        }
        // The reduced density integrates to 1 and has mean 1.
        let k = 12.0;
        let dx = 1e-4;
        let (mut mass, mut mean) = (0.0, 0.0);
        for i in 0..60_000 {
            let x = (i as f64 + 0.5) * dx;
            mass += reduced_density(k, x) * dx;
            mean += x * reduced_density(k, x) * dx;
        }
        assert!((mass - 1.0).abs() < 1e-9 && (mean - 1.0).abs() < 1e-9);
    }

    /// Volumes drawn from a k-Gamma law (sums of k exponentials for whole
    /// k) give back k within its error, and the bootstrap interval holds
    /// it; the histogram matches the expected counts.
    #[test]
    fn k_of_gamma_volumes() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (k, scale) = (12, 0.12);
        let v_min = smallest_cell(Dim::Three);
        let volumes: Vec<f64> = (0..20_000)
            .map(|_| {
                let y: f64 = (0..k)
                    .map(|_| -(1.0 - rng.random::<f64>()).ln())
                    .sum::<f64>();
                v_min + scale * y / k as f64
            })
            .collect();
        let (fit, h) = fit_volumes(Dim::Three, &volumes, Some(Bootstrap::usual(3))).unwrap();
        let e = fit.k;
        assert!((e.mean - k as f64).abs() < 3.0 * e.error, "{e:?}");
        // k / sqrt(n / 2) roughly, for a Gamma law's k.
        assert!(e.error > 0.05 && e.error < 0.3, "{e:?}");
        let [lo, hi] = e.interval.unwrap();
        assert!(lo < e.mean && e.mean < hi);
        assert!(
            ((hi - lo) / (2.0 * 1.96 * e.error) - 1.0).abs() < 0.2,
            "{e:?}"
        );
        assert!((fit.mean_volume - v_min - scale).abs() < 0.005);
        let expected = fit.expected_counts(&h, volumes.len() as f64);
        let peak = (0..h.counts.len()).max_by_key(|&b| h.counts[b]).unwrap();
        assert!((h.counts[peak] as f64 / expected[peak] - 1.0).abs() < 0.1);
        assert!((expected.iter().sum::<f64>() / volumes.len() as f64 - 1.0).abs() < 1e-3);
        // Equal volumes have no spread: no k.
        assert!(fit_volumes(Dim::Three, &[0.8; 10], None).is_none());
    }

    /// Units of several cells each: k of the pooled cells whatever the
    /// grouping, the error over units.
    #[test]
    fn units_pool_their_cells() {
        let ys = [0.1, 0.15, 0.08, 0.2, 0.12, 0.11];
        let mut one = KGammaSums::default();
        let mut pairs = KGammaSums::default();
        for y in ys {
            one.add(1.0, y, y * y);
        }
        for w in ys.chunks(2) {
            pairs.add(2.0, w[0] + w[1], w[0] * w[0] + w[1] * w[1]);
        }
        let (a, b) = (
            one.estimate(0.7, None).unwrap(),
            pairs.estimate(0.7, None).unwrap(),
        );
        assert!((a.k.mean - b.k.mean).abs() < 1e-12);
        assert_eq!((a.k.clusters, b.k.clusters, b.k.count), (6, 3, 6.0));
    }
}
