//! Straight lines through points: the volume fraction of packings against
//! their contact number, read off at a cluster ensemble's contact number.

use serde::{Deserialize, Serialize};

/// y = intercept + slope x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Line {
    pub slope: f64,
    pub intercept: f64,
}

impl Line {
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

/// The least-squares line through `points`; None for fewer than two
/// distinct x.
pub fn least_squares(points: &[(f64, f64)]) -> Option<Line> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if !(sxx > 0.0) {
        return None;
    }
    let slope = sxy / sxx;
    Some(Line {
        slope,
        intercept: my - slope * mx,
    })
}

/// The least-squares line through `points` constrained to pass through
/// `fixed`; None when no point has another x than `fixed`'s.
pub fn least_squares_through(points: &[(f64, f64)], fixed: (f64, f64)) -> Option<Line> {
    let (x0, y0) = fixed;
    let sxx: f64 = points.iter().map(|p| (p.0 - x0).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - x0) * (p.1 - y0)).sum();
    if !(sxx > 0.0) {
        return None;
    }
    let slope = sxy / sxx;
    Some(Line {
        slope,
        intercept: y0 - slope * x0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Through two exactly known points, both fits give the line through
    /// them; more points are fitted in the least-squares sense.
    #[test]
    fn lines_through_known_points() {
        let (a, b) = ((4.0, 0.55), (6.0, 0.64));
        let line = least_squares(&[a, b]).unwrap();
        assert!((line.slope - 0.045).abs() < 1e-15);
        assert!((line.at(4.0) - 0.55).abs() < 1e-15 && (line.at(6.0) - 0.64).abs() < 1e-15);
        let through = least_squares_through(&[b], a).unwrap();
        assert!((through.slope - line.slope).abs() < 1e-15);
        assert!((through.intercept - line.intercept).abs() < 1e-14);
        // Symmetric scatter about y = 1 + 2x.
        let pts = [(0.0, 1.1), (0.0, 0.9), (1.0, 3.2), (1.0, 2.8)];
        let l = least_squares(&pts).unwrap();
        assert!((l.slope - 2.0).abs() < 1e-12 && (l.intercept - 1.0).abs() < 1e-12);
        // Through (0, 1), the points at x = 1 average 3.
        let t = least_squares_through(&pts, (0.0, 1.0)).unwrap();
        assert!((t.slope - 2.0).abs() < 1e-12);
        assert_eq!(least_squares(&[(1.0, 2.0), (1.0, 3.0)]), None);
        assert_eq!(least_squares(&[(1.0, 2.0)]), None);
        assert_eq!(least_squares_through(&[(4.0, 1.0)], (4.0, 0.5)), None);
    }
}
