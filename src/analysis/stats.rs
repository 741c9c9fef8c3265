//! Ensemble statistics: ratio means with cluster-level standard errors, and
//! histograms.
//!
//! Spheres of one cluster are correlated, so errors are never taken over
//! spheres as if independent. A pooled mean over spheres is a ratio
//! R = sum_c x_c / sum_c y_c of per-cluster sums (x: the quantity, y: how
//! many spheres carry it); its standard error over C clusters is the
//! delta-method one, SE^2 = C / (C - 1) sum_c (x_c - R y_c)^2 / (sum_c y_c)^2.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A mean with its standard error, how many values (spheres) went into it
/// and from how many clusters; with a bootstrap, its percentile interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub mean: f64,
    pub error: f64,
    pub count: f64,
    pub clusters: u64,
    /// The [`LEVEL`] percentile bootstrap interval of the mean.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval: Option<[f64; 2]>,
}

/// Coverage of the bootstrap intervals.
pub const LEVEL: f64 = 0.95;

/// Percentile bootstrap: `resamples` resamples with replacement of the
/// units (clusters, or spheres or frames of a packing), drawn from one
/// seeded stream each (resample k from stream k): every quantity of a
/// summary is resampled over the same sets (drawn once for all of them,
/// [`intervals`]), and the intervals are reproducible on any number of
/// threads.
/// Where distributions are skewed (rattler fractions, counts near zero),
/// the interval is not the mean ± 1.96 errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bootstrap {
    pub resamples: u32,
    pub seed: u64,
}

/// What a user would pick: 1000 resamples, enough for the 2.5 and 97.5
/// percentiles to move by a fraction of the interval between seeds.
pub const USUAL_RESAMPLES: u32 = 1000;

impl Bootstrap {
    /// [`USUAL_RESAMPLES`] resamples from `seed`.
    pub fn usual(seed: u64) -> Bootstrap {
        Bootstrap {
            resamples: USUAL_RESAMPLES,
            seed,
        }
    }
}

/// Accumulates per-cluster (x, y) sums for a ratio mean.
#[derive(Clone, Debug, Default)]
pub struct Ratio {
    pairs: Vec<(f64, f64)>,
}

impl Ratio {
    pub fn add(&mut self, x: f64, y: f64) {
        self.pairs.push((x, y));
    }

    /// `None` when nothing was counted.
    pub fn estimate(&self) -> Option<Estimate> {
        let (sx, sy) = self
            .pairs
            .iter()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        if !(sy > 0.0) {
            return None;
        }
        let r = sx / sy;
        let c = self.pairs.len() as f64;
        let error = if self.pairs.len() > 1 {
            let s: f64 = self.pairs.iter().map(|(x, y)| (x - r * y).powi(2)).sum();
            (c / (c - 1.0) * s).sqrt() / sy
        } else {
            f64::NAN
        };
        Some(Estimate {
            mean: r,
            error,
            count: sy,
            clusters: self.pairs.len() as u64,
            interval: None,
        })
    }

    /// [`Ratio::estimate`] with the bootstrap interval, when asked for.
    pub fn estimate_with(&self, bootstrap: Option<Bootstrap>) -> Option<Estimate> {
        let ([e], _) = estimates_with(bootstrap, [self], &[]);
        e
    }
}

impl Resampled for Ratio {
    fn units(&self) -> usize {
        self.pairs.len()
    }

    fn statistic(&self, picks: &[u32]) -> Option<f64> {
        let (mut sx, mut sy) = (0.0, 0.0);
        for &i in picks {
            let (x, y) = self.pairs[i as usize];
            sx += x;
            sy += y;
        }
        (sy > 0.0).then(|| sx / sy)
    }
}

/// A quantity a bootstrap resamples: a statistic of its units, taken over
/// units picked by index (with repeats).
pub trait Resampled: Sync {
    fn units(&self) -> usize;
    /// None where the resample leaves it undefined (nothing counted).
    fn statistic(&self, picks: &[u32]) -> Option<f64>;
}

/// The percentile intervals of `quantities` over the same resamples: the
/// picks of resample k are drawn once from stream k of the seed for every
/// quantity of that many units. They are the picks each quantity would
/// draw alone, so each interval is the one it would have alone, at the
/// cost of drawing them once. None for fewer than two units.
pub fn intervals(b: Option<Bootstrap>, quantities: &[&dyn Resampled]) -> Vec<Option<[f64; 2]>> {
    let mut out = vec![None; quantities.len()];
    let Some(b) = b.filter(|b| b.resamples > 0) else {
        return out;
    };
    let mut sizes: Vec<usize> = quantities.iter().map(|q| q.units()).collect();
    sizes.sort_unstable();
    sizes.dedup();
    for c in sizes.into_iter().filter(|&c| c >= 2) {
        let members: Vec<usize> = (0..quantities.len())
            .filter(|&q| quantities[q].units() == c)
            .collect();
        // Resample k from stream k of the seed: the same on any number of
        // threads.
        let statistics: Vec<Vec<Option<f64>>> = (0..b.resamples as u64)
            .into_par_iter()
            .map_init(Vec::new, |picks: &mut Vec<u32>, k| {
                let mut rng = ChaCha8Rng::seed_from_u64(b.seed);
                rng.set_stream(k);
                picks.clear();
                picks.extend((0..c).map(|_| rng.random_range(0..c) as u32));
                members
                    .iter()
                    .map(|&q| quantities[q].statistic(picks))
                    .collect()
            })
            .collect();
        for (m, &q) in members.iter().enumerate() {
            out[q] = percentiles(statistics.iter().filter_map(|s| s[m]).collect());
        }
    }
    out
}

/// The [`LEVEL`] percentile interval of a statistic's resampled values.
fn percentiles(mut values: Vec<f64>) -> Option<[f64; 2]> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    Some([at((1.0 - LEVEL) / 2.0), at((1.0 + LEVEL) / 2.0)])
}

/// The estimates of `ratios` with their intervals, and the intervals of
/// `others`, all over the same resamples ([`intervals`]).
pub fn estimates_with<const N: usize>(
    bootstrap: Option<Bootstrap>,
    ratios: [&Ratio; N],
    others: &[&dyn Resampled],
) -> ([Option<Estimate>; N], Vec<Option<[f64; 2]>>) {
    let all: Vec<&dyn Resampled> = ratios
        .iter()
        .map(|&r| r as &dyn Resampled)
        .chain(others.iter().copied())
        .collect();
    let mut found = intervals(bootstrap, &all);
    let rest = found.split_off(N);
    let estimates = std::array::from_fn(|k| {
        ratios[k].estimate().map(|e| Estimate {
            interval: found[k],
            ..e
        })
    });
    (estimates, rest)
}

/// `v / x` of an estimate of x (a volume fraction from a mean cell volume),
/// its error carried through the inverse, its interval's ends swapped.
pub fn inverse(v: f64, e: Estimate) -> Estimate {
    Estimate {
        mean: v / e.mean,
        error: v * e.error / (e.mean * e.mean),
        interval: e.interval.map(|[lo, hi]| [v / hi, v / lo]),
        ..e
    }
}

/// Counts of values in equal bins over [lo, hi); values outside are counted
/// apart.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    pub lo: f64,
    pub width: f64,
    pub counts: Vec<u64>,
    pub below: u64,
    pub above: u64,
}

impl Histogram {
    pub fn new(lo: f64, hi: f64, bins: usize) -> Histogram {
        Histogram {
            lo,
            width: (hi - lo) / bins as f64,
            counts: vec![0; bins],
            below: 0,
            above: 0,
        }
    }

    pub fn add(&mut self, x: f64) {
        let bin = ((x - self.lo) / self.width).floor();
        if bin < 0.0 {
            self.below += 1;
        } else if bin >= self.counts.len() as f64 {
            self.above += 1;
        } else {
            self.counts[bin as usize] += 1;
        }
    }
}

/// Counts of small non-negative integers (contact numbers): `counts[k]` is
/// how often k occurred.
pub fn integer_histogram(values: impl IntoIterator<Item = u32>) -> Vec<u64> {
    let mut counts = Vec::new();
    for v in values {
        let v = v as usize;
        if counts.len() <= v {
            counts.resize(v + 1, 0);
        }
        counts[v] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Intervals are reproducible (also on other thread counts), hold the
    /// mean, come close to mean ± 1.96 errors for a symmetric
    /// distribution and lean to the long tail of a skewed one.
    #[test]
    fn bootstrap_intervals() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut even, mut skewed) = (Ratio::default(), Ratio::default());
        for _ in 0..400 {
            let u: f64 = rng.random();
            even.add(u, 1.0);
            // Exponential, squared: a long right tail.
            skewed.add((-u.ln()).powi(2), 1.0);
        }
        let b = Bootstrap::usual(9);
        let e = even.estimate_with(Some(b)).unwrap();
        let [lo, hi] = e.interval.unwrap();
        assert!(lo < e.mean && e.mean < hi);
        for (end, normal) in [(lo, e.mean - 1.96 * e.error), (hi, e.mean + 1.96 * e.error)] {
            assert!((end - normal).abs() < 0.15 * (hi - lo), "{end} {normal}");
        }
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        assert_eq!(one.install(|| even.estimate_with(Some(b))), Some(e));
        let s = skewed.estimate_with(Some(b)).unwrap();
        let [lo, hi] = s.interval.unwrap();
        assert!(hi - s.mean > s.mean - lo, "{lo} {} {hi}", s.mean);
        assert_eq!(even.estimate_with(None).unwrap().interval, None);
        let mut single = Ratio::default();
        single.add(1.0, 1.0);
        assert_eq!(single.estimate_with(Some(b)).unwrap().interval, None);
    }

    /// Drawing the picks once for all quantities gives each the interval
    /// it gets from a bootstrap of its own, to the bit: here one written
    /// out plainly, each quantity drawing its own picks from stream k.
    #[test]
    fn shared_resamples_give_each_quantity_its_own_interval() {
        let own = |r: &Ratio, b: Bootstrap| {
            let c = r.pairs.len();
            let mut ratios: Vec<f64> = (0..b.resamples as u64)
                .filter_map(|k| {
                    let mut rng = ChaCha8Rng::seed_from_u64(b.seed);
                    rng.set_stream(k);
                    let (mut sx, mut sy) = (0.0, 0.0);
                    for _ in 0..c {
                        let (x, y) = r.pairs[rng.random_range(0..c)];
                        sx += x;
                        sy += y;
                    }
                    (sy > 0.0).then(|| sx / sy)
                })
                .collect();
            ratios.sort_by(f64::total_cmp);
            let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q).round() as usize];
            [at((1.0 - LEVEL) / 2.0), at((1.0 + LEVEL) / 2.0)]
        };
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        // Two quantities of 300 units, one of 120 (drawn apart), one of 1.
        let mut ratios = vec![Ratio::default(); 4];
        for (r, units) in ratios.iter_mut().zip([300, 300, 120, 1]) {
            for _ in 0..units {
                let y: f64 = rng.random_range(0.0..3.0);
                r.add(y * rng.random::<f64>(), y);
            }
        }
        let b = Bootstrap {
            resamples: 200,
            seed: 11,
        };
        let [a, c, d, e] = [&ratios[0], &ratios[1], &ratios[2], &ratios[3]];
        let (shared, none) = estimates_with(Some(b), [a, c, d, e], &[]);
        assert!(none.is_empty());
        for (r, e) in ratios[..3].iter().zip(&shared) {
            assert_eq!(e.unwrap().interval, Some(own(r, b)));
        }
        assert_eq!(shared[3].unwrap().interval, None);
        assert_eq!(a.estimate_with(Some(b)), shared[0]);
    }

    #[test]
    fn ratio_of_equal_clusters_has_the_plain_error() {
        // One sphere per cluster: the ratio is the plain mean and its error
        // the plain standard error.
        let values = [1.0, 2.0, 4.0, 5.0];
        let mut r = Ratio::default();
        for v in values {
            r.add(v, 1.0);
        }
        let e = r.estimate().unwrap();
        assert_eq!(e.mean, 3.0);
        let sd = (values.iter().map(|v| (v - 3.0f64).powi(2)).sum::<f64>() / 3.0).sqrt();
        assert!((e.error - sd / 2.0).abs() < 1e-15);
        assert_eq!(e.count, 4.0);
        assert!(Ratio::default().estimate().is_none());
    }

    #[test]
    fn histograms_bin_and_count_outliers() {
        let mut h = Histogram::new(0.0, 1.0, 4);
        for x in [-0.1, 0.0, 0.24, 0.25, 0.99, 1.0] {
            h.add(x);
        }
        assert_eq!(h.counts, vec![2, 1, 0, 1]);
        assert_eq!((h.below, h.above), (1, 1));
        assert_eq!(integer_histogram([2, 0, 2, 5]), vec![1, 0, 2, 0, 0, 1]);
    }
}
