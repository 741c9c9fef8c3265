//! Why a point set cannot be triangulated.

use crate::geom::predicates::CoordinateProblem;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DelaunayError {
    #[error("a 3D triangulation needs at least 4 points, got {0}")]
    TooFewPoints(usize),
    #[error("all {0} points lie on one line: no 3D triangulation exists")]
    Collinear(usize),
    #[error("all {0} points lie in one plane: no 3D triangulation exists")]
    Coplanar(usize),
    #[error("points {first} and {second} are duplicates (both at {at:?})")]
    Duplicate {
        first: usize,
        second: usize,
        at: [f64; 3],
    },
    /// Only with inexact predicates: their answers contradict one another.
    #[error("inserting point {0}, the predicates' answers contradict one another (its cavity is not a ball): inexact predicates fail so on degenerate input")]
    Inconsistent(usize),
    #[error("point {index} has the weight {weight}: weights must be finite")]
    BadWeight { index: usize, weight: f64 },
    #[error("point {index} has {}: {coords:?}", describe_problem(*problem))]
    BadCoordinate {
        index: usize,
        coords: [f64; 3],
        problem: CoordinateProblem,
    },
}

/// What is wrong with a coordinate, in words.
pub fn describe_problem(p: CoordinateProblem) -> &'static str {
    match p {
        CoordinateProblem::NotFinite => "a NaN or infinite coordinate",
        CoordinateProblem::TooSmall => {
            "a non-zero coordinate below 2^-142 in magnitude, where exact predicates fail"
        }
        CoordinateProblem::TooLarge => {
            "a coordinate above 2^201 in magnitude, where exact predicates fail"
        }
    }
}
