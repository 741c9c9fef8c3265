//! How the exact decisions were taken: a count of each predicate's stages
//! (the fast filter, the exact fallback, the symbolic tie-break) and of the
//! cells' exact recomputations. Compiled in with the `predicate-counts`
//! feature only, so that the hot paths carry no counter otherwise; see
//! `benches/decided.rs`.

/// A stage that decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The in-sphere test by its semi-static f64 filter.
    InsphereFilter,
    /// The in-sphere test by `robust`'s adaptive stages.
    InsphereAdaptive,
    /// The power test with all five weights equal (the in-sphere test).
    PowerEqualWeights,
    /// The power test by its f64 filter.
    PowerFilter,
    /// The power test in exact integers.
    PowerExact,
    /// An exact tie (in-sphere or power) broken by symbolic perturbation.
    Perturbed,
    /// A facet whose area was small enough to be decided exactly.
    FacetAreaExact,
    /// A Laguerre cell so small that its volume was recomputed exactly.
    VolumeExact,
}

/// How many stages there are.
const STAGES: usize = Stage::ALL.len();

impl Stage {
    pub const ALL: [Stage; 8] = [
        Stage::InsphereFilter,
        Stage::InsphereAdaptive,
        Stage::PowerEqualWeights,
        Stage::PowerFilter,
        Stage::PowerExact,
        Stage::Perturbed,
        Stage::FacetAreaExact,
        Stage::VolumeExact,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::InsphereFilter => "in-sphere filter",
            Stage::InsphereAdaptive => "in-sphere adaptive",
            Stage::PowerEqualWeights => "power test, equal weights",
            Stage::PowerFilter => "power test filter",
            Stage::PowerExact => "power test exact",
            Stage::Perturbed => "ties perturbed",
            Stage::FacetAreaExact => "facet areas exact",
            Stage::VolumeExact => "volumes exact",
        }
    }
}

#[cfg(feature = "predicate-counts")]
static COUNTS: [std::sync::atomic::AtomicU64; STAGES] =
    [const { std::sync::atomic::AtomicU64::new(0) }; STAGES];

/// Counts one decision by `stage` (nothing without the feature).
#[inline(always)]
pub fn count(stage: Stage) {
    #[cfg(feature = "predicate-counts")]
    COUNTS[stage as usize].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    #[cfg(not(feature = "predicate-counts"))]
    let _ = stage;
}

/// The counts so far, in [`Stage::ALL`]'s order, when compiled in.
pub fn counts() -> Option<[u64; STAGES]> {
    #[cfg(feature = "predicate-counts")]
    return Some(std::array::from_fn(|k| {
        COUNTS[k].load(std::sync::atomic::Ordering::Relaxed)
    }));
    #[cfg(not(feature = "predicate-counts"))]
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_exist_only_with_the_feature() {
        let before = counts();
        count(Stage::Perturbed);
        match (before, counts()) {
            (Some(a), Some(b)) => {
                assert!(b[Stage::Perturbed as usize] > a[Stage::Perturbed as usize])
            }
            (None, None) => {}
            _ => panic!("counts appeared or vanished"),
        }
    }
}
