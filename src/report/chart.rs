//! Figures as SVG (plotters' SVG backend: no system fonts or libraries).

use crate::check::crosscheck::Method;
use crate::check::matrix::{Row, Verdict};
use plotters::prelude::*;

/// One way of computing cells on the speed-against-accuracy chart.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedAccuracy {
    pub method: Method,
    /// Seconds per cell on the largest uniform random input (whole process).
    pub seconds_per_cell: f64,
    /// Worst per-cell relative volume error over the non-periodic families
    /// against the exact reference (CGAL, exact constructions).
    pub worst_error: f64,
    /// Families where it gave no cells (crash, hang, refusal) or wrong ones.
    pub failed: usize,
    pub families: usize,
}

/// Errors below this (exact agreement) are drawn on it.
const ERROR_FLOOR: f64 = 1e-17;

/// The points of the chart from the stability matrix.
pub fn speed_accuracy(rows: &[Row]) -> Vec<SpeedAccuracy> {
    let free: Vec<&Row> = rows
        .iter()
        .filter(|r| r.case.periodic.is_none() && r.reference == Some(Method::CgalExact))
        .collect();
    let timing_row = free
        .iter()
        .filter(|r| r.case.name.starts_with("uniform"))
        .max_by_key(|r| r.case.spec.n);
    let mut out = Vec::new();
    for method in [
        Method::Vorocage,
        Method::VorocageNaive,
        Method::CgalInexact,
        Method::VoroPlusPlus,
    ] {
        let verdicts: Vec<&Verdict> = free
            .iter()
            .filter_map(|r| {
                r.verdicts
                    .iter()
                    .find(|(m, _)| *m == method)
                    .map(|(_, v)| v)
            })
            .collect();
        if verdicts.is_empty() {
            continue;
        }
        let mut worst: f64 = 0.0;
        let mut failed = 0;
        for v in &verdicts {
            match v {
                Verdict::Ok { agreement, .. } => worst = worst.max(agreement.worst_relative_volume),
                Verdict::Wrong { agreement, .. } => {
                    worst = worst.max(agreement.worst_relative_volume);
                    failed += 1;
                }
                _ => failed += 1,
            }
        }
        let seconds = timing_row.and_then(|r| {
            r.verdicts
                .iter()
                .find(|(m, _)| *m == method)
                .and_then(|(_, v)| match v {
                    Verdict::Ok { seconds, .. } | Verdict::Wrong { seconds, .. } => {
                        Some(*seconds / r.case.spec.n as f64)
                    }
                    _ => None,
                })
        });
        if let Some(seconds_per_cell) = seconds {
            out.push(SpeedAccuracy {
                method,
                seconds_per_cell,
                worst_error: worst,
                failed,
                families: verdicts.len(),
            });
        }
    }
    out
}

/// The chart: time per cell against the worst relative volume error, log
/// scales, one point per method.
pub fn speed_accuracy_svg(points: &[SpeedAccuracy], largest: usize) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 520)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let x_lo = points
            .iter()
            .map(|p| p.seconds_per_cell)
            .fold(f64::INFINITY, f64::min)
            / 3.0;
        let x_hi = points
            .iter()
            .map(|p| p.seconds_per_cell)
            .fold(0.0, f64::max)
            * 3.0;
        let y_hi = points.iter().map(|p| p.worst_error).fold(1.0, f64::max) * 100.0;
        let mut chart = ChartBuilder::on(&root)
            .caption("Voronoi cells: speed against accuracy", ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(
                (x_lo..x_hi).log_scale(),
                (ERROR_FLOOR / 10.0..y_hi).log_scale(),
            )
            .expect("a valid chart");
        let _ = chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_labels(5)
            .y_labels(12)
            .x_desc(format!(
                "wall time per cell, uniform random {largest} points (s)"
            ))
            .y_desc(format!(
                "worst relative cell-volume error over {} families",
                points.first().map_or(0, |p| p.families)
            ))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .draw();
        let colours = [BLUE, RED, GREEN, MAGENTA];
        for (p, colour) in points.iter().zip(colours) {
            let y = p.worst_error.max(ERROR_FLOOR);
            let label = format!(
                "{}: worst {:.1e}, fails {} of {} families",
                p.method.name(),
                p.worst_error,
                p.failed,
                p.families
            );
            let _ = chart
                .draw_series([Circle::new((p.seconds_per_cell, y), 7, colour.filled())])
                .map(|s| {
                    s.label(label)
                        .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()))
                });
        }
        let _ = chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw();
        let _ = root.present();
    }
    svg
}

/// The numbers behind the chart.
pub fn speed_accuracy_csv(points: &[SpeedAccuracy]) -> String {
    let mut out =
        String::from("method,seconds_per_cell,worst_relative_error,failed_families,families\n");
    for p in points {
        out.push_str(&format!(
            "{},{:e},{:e},{},{}\n",
            p.method.name(),
            p.seconds_per_cell,
            p.worst_error,
            p.failed,
            p.families
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chart_has_a_point_and_a_legend_entry_per_method() {
        let points = vec![
            SpeedAccuracy {
                method: Method::Vorocage,
                seconds_per_cell: 1.5e-5,
                worst_error: 1.6e-14,
                failed: 0,
                families: 15,
            },
            SpeedAccuracy {
                method: Method::VoroPlusPlus,
                seconds_per_cell: 5.8e-5,
                worst_error: 1.0,
                failed: 5,
                families: 15,
            },
        ];
        let svg = speed_accuracy_svg(&points, 100_000);
        assert!(svg.starts_with("<svg"));
        assert_eq!(
            svg.matches("<circle").count(),
            4,
            "a point and a legend mark each"
        );
        assert!(svg.contains("vorocage (exact): worst 1.6e-14, fails 0 of 15 families"));
        assert!(svg.contains("wall time per cell"));
        let csv = speed_accuracy_csv(&points);
        assert_eq!(csv.lines().count(), 3);
    }
}
