//! Ensemble statistics: ratio means with cluster-level standard errors, and
//! histograms.
//!
//! Spheres of one cluster are correlated, so errors are never taken over
//! spheres as if independent. A pooled mean over spheres is a ratio
//! R = sum_c x_c / sum_c y_c of per-cluster sums (x: the quantity, y: how
//! many spheres carry it); its standard error over C clusters is the
//! delta-method one, SE^2 = C / (C - 1) sum_c (x_c - R y_c)^2 / (sum_c y_c)^2.

use serde::{Deserialize, Serialize};

/// A mean with its standard error, how many values (spheres) went into it
/// and from how many clusters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub mean: f64,
    pub error: f64,
    pub count: f64,
    pub clusters: u64,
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
        })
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
