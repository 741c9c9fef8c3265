//! The radial distribution function g(r): its bins and its one
//! normalisation, shared by clusters (around the central sphere) and
//! packings (around every analysed sphere).

use crate::analysis::tuning::RDF_BIN;
use crate::geom::Dim;
use serde::{Deserialize, Serialize};

/// The bin of distance `r`: the nearest multiple of [`RDF_BIN`].
pub fn bin_of(r: f64) -> usize {
    (r / RDF_BIN + 0.5) as usize
}

/// The volume (2D: area) of bin `b`: the shell between its edges,
/// (b -+ 1/2) x RDF_BIN (the first bin starts at 0).
pub fn bin_volume(dim: Dim, b: usize) -> f64 {
    let centre = b as f64 * RDF_BIN;
    let (lo, hi) = ((centre - 0.5 * RDF_BIN).max(0.0), centre + 0.5 * RDF_BIN);
    if dim == Dim::Three {
        4.0 / 3.0 * std::f64::consts::PI * (hi.powi(3) - lo.powi(3))
    } else {
        std::f64::consts::PI * (hi * hi - lo * lo)
    }
}

/// g(r): the neighbours counted per bin around the centres, divided by
/// their number, the bin's shell volume (area) and the number density.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RadialDistribution {
    pub bin_width: f64,
    /// Number density used (spheres per unit volume, in diameters).
    pub density: f64,
    /// Bin centres, g and its standard error.
    pub r: Vec<f64>,
    pub g: Vec<f64>,
    pub error: Vec<f64>,
}

impl RadialDistribution {
    /// g(r) from each bin's count of neighbours around `centres` centres
    /// and the count's standard error, in `dim` dimensions at `density`.
    pub fn from_counts(
        dim: Dim,
        density: f64,
        centres: f64,
        counts: impl IntoIterator<Item = (f64, f64)>,
    ) -> RadialDistribution {
        let (mut r, mut g, mut error) = (Vec::new(), Vec::new(), Vec::new());
        for (b, (count, count_error)) in counts.into_iter().enumerate() {
            let norm = centres * bin_volume(dim, b) * density;
            r.push(b as f64 * RDF_BIN);
            g.push(count / norm);
            error.push(count_error / norm);
        }
        RadialDistribution {
            bin_width: RDF_BIN,
            density,
            r,
            g,
            error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An ideal gas has g = 1: a count equal to the density times the bin's
    /// volume, in 3D and 2D.
    #[test]
    fn an_ideal_gas_has_g_one() {
        for dim in [Dim::Three, Dim::Two] {
            let density = 0.7;
            let counts = (0..50).map(|b| (3.0 * density * bin_volume(dim, b), 0.0));
            let rdf = RadialDistribution::from_counts(dim, density, 3.0, counts);
            assert!(rdf.g.iter().all(|g| (g - 1.0).abs() < 1e-12));
            assert_eq!(rdf.r[1], RDF_BIN);
        }
    }

    #[test]
    fn bins_are_centred_on_multiples_of_the_width() {
        assert_eq!(bin_of(1.0), (1.0 / RDF_BIN).round() as usize);
        assert_eq!(bin_of(0.5 * RDF_BIN - 1e-12), 0);
        assert_eq!(bin_of(0.5 * RDF_BIN + 1e-12), 1);
    }
}
