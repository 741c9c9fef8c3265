//! Every figure, as SVG (plotters' SVG backend: no system fonts or
//! libraries): lines, scatter and error bars with a legend, panels, the
//! cluster pictures, the speed-against-accuracy chart; and the CSV of the
//! numbers drawn.

use crate::check::matrix::SpeedAccuracy;
use plotters::coord::types::RangedCoordf64;
pub use plotters::prelude::SeriesLabelPosition;
use plotters::prelude::*;

/// A figure plotters could not draw.
#[derive(Debug, thiserror::Error)]
#[error("drawing a figure: {0}")]
pub struct PlotError(#[from] DrawingAreaErrorKind<std::io::Error>);

/// One named series of (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// How a figure is drawn.
pub struct Figure<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    /// Points instead of lines.
    pub scatter: bool,
    /// Extra labelled marks (scatter figures: reference points).
    pub marks: Vec<(String, (f64, f64))>,
    /// Upper end of the y axis, when the largest values would flatten the
    /// rest (g(r)'s contact peak); lines are clipped there.
    pub y_max: Option<f64>,
    /// Where the legend goes (where the data leave room).
    pub legend: SeriesLabelPosition,
    /// The first this many series are a background: drawn first, in faint
    /// grey (a packing's many points under the ensembles' few).
    pub background: usize,
}

/// Background series: faint, each its own light colour.
const FAINT: [RGBColor; 4] = [
    RGBColor(170, 170, 170),
    RGBColor(240, 190, 130),
    RGBColor(150, 210, 220),
    RGBColor(200, 170, 220),
];

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

fn range(values: impl Iterator<Item = f64>, log: bool, from_zero: bool) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-9);
        // Counts, densities and g(r) start at zero.
        (
            if from_zero && lo >= 0.0 {
                0.0
            } else {
                lo - pad
            },
            hi + pad,
        )
    }
}

/// Tick labels: powers of ten on log axes; on linear axes the same number
/// of decimals for every tick of the axis, enough to tell ticks about a
/// tenth of the axis apart (so that 3 and 3.5 read 3.0 and 3.5).
fn tick(x: &f64, log: bool, decimals: usize) -> String {
    if log {
        format!("{x:.0e}")
    } else {
        format!("{x:.decimals$}")
    }
}

/// The decimals [`tick`] uses on a linear axis from `lo` to `hi`.
fn decimals(lo: f64, hi: f64) -> usize {
    let step = (hi - lo).abs() / 10.0;
    if step > 0.0 && step.is_finite() {
        (-step.log10()).ceil().clamp(0.0, 8.0) as usize
    } else {
        0
    }
}

/// The axes of a linear chart: labels, no minor lines, ticks with one
/// number of decimals per axis.
fn linear_mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    (x_label, y_label): (&str, &str),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_label_formatter(&|x| tick(x, false, decimals(x0, x1)))
        .y_label_formatter(&|y| tick(y, false, decimals(y0, y1)))
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
}

/// The figure as SVG text.
pub fn svg(figure: &Figure, series: &[Series]) -> Result<String, PlotError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (800, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        let all = || {
            series
                .iter()
                .flat_map(|s| s.points.iter().copied())
                .chain(figure.marks.iter().map(|m| m.1))
        };
        let (x0, x1) = range(all().map(|p| p.0), figure.log_x, false);
        let (y0, y1) = range(
            all().map(|p| figure.y_max.map_or(p.1, |m| p.1.min(m))),
            false,
            true,
        );
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(figure.title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(64);
        // Both arms draw the same way; only the x coordinate differs.
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .light_line_style(WHITE)
                    .x_label_formatter(&|x| tick(x, figure.log_x, decimals(x0, x1)))
                    .y_label_formatter(&|y| tick(y, false, decimals(y0, y1)))
                    .x_desc(figure.x_label)
                    .y_desc(figure.y_label)
                    .draw()?;
                for (k, s) in series.iter().enumerate() {
                    let faint = k < figure.background;
                    let colour = if faint {
                        FAINT[k % FAINT.len()]
                    } else {
                        COLOURS[(k - figure.background) % COLOURS.len()]
                    };
                    let drawn = if figure.scatter {
                        let (size, alpha) = if faint { (1, 0.5) } else { (2, 0.7) };
                        chart.draw_series(
                            s.points
                                .iter()
                                .map(|&p| Circle::new(p, size, colour.mix(alpha).filled())),
                        )
                    } else {
                        chart.draw_series(LineSeries::new(
                            s.points.iter().copied(),
                            colour.stroke_width(2),
                        ))
                    };
                    drawn?.label(s.name.clone()).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 4), (x + 14, y + 4)], colour.filled())
                    });
                }
                for (name, p) in &figure.marks {
                    chart.draw_series([Cross::new(*p, 7, BLACK.stroke_width(2))])?;
                    chart.draw_series([Text::new(name.clone(), *p, ("sans-serif", 14))])?;
                }
                chart
                    .configure_series_labels()
                    .position(figure.legend.clone())
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()?;
            }};
        }
        if figure.log_x {
            draw!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?);
        } else {
            draw!(builder.build_cartesian_2d(x0..x1, y0..y1)?);
        }
        root.present()?;
    }
    Ok(out)
}

/// A point with its errors and a name, of one of two kinds (cluster
/// ensembles, packings).
pub struct ErrorPoint {
    pub name: String,
    pub x: f64,
    pub x_error: f64,
    pub y: f64,
    pub y_error: f64,
    pub packing: bool,
}

/// Points with error bars, each named beside it, and straight lines
/// y = a + b x across the plot, each in the legend with its name.
pub fn error_points_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[ErrorPoint],
    lines: &[(String, f64, f64)],
    marks: &[(String, (f64, f64))],
) -> Result<String, PlotError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (800, 560)).into_drawing_area();
        root.fill(&WHITE)?;
        let xs = points
            .iter()
            .flat_map(|p| [p.x - p.x_error, p.x + p.x_error])
            .chain(marks.iter().map(|m| m.1 .0));
        let (x0, x1) = range(xs, false, false);
        // Room on the right for the names.
        let x1 = x1 + 0.08 * (x1 - x0);
        let ys = points
            .iter()
            .flat_map(|p| [p.y - p.y_error, p.y + p.y_error])
            .chain(marks.iter().map(|m| m.1 .1));
        let (y0, y1) = range(ys, false, false);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        linear_mesh(&mut chart, (x_label, y_label), (x0, x1), (y0, y1))?;
        for (k, (name, a, b)) in lines.iter().enumerate() {
            let colour = COLOURS[(k + 4) % COLOURS.len()];
            let ends = [(x0, a + b * x0), (x1, a + b * x1)];
            chart
                .draw_series(LineSeries::new(ends, colour.stroke_width(2)))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 14, y)], colour.stroke_width(2))
                });
        }
        for p in points {
            let colour = if p.packing { COLOURS[1] } else { COLOURS[0] };
            let bar = colour.stroke_width(1);
            chart.draw_series([ErrorBar::new_vertical(
                p.x,
                p.y - p.y_error,
                p.y,
                p.y + p.y_error,
                bar,
                6,
            )])?;
            chart.draw_series([ErrorBar::new_horizontal(
                p.y,
                p.x - p.x_error,
                p.x,
                p.x + p.x_error,
                bar,
                6,
            )])?;
            let at = EmptyElement::at((p.x, p.y));
            if p.packing {
                chart.draw_series([at + Rectangle::new([(-5, -5), (5, 5)], colour.filled())])?;
            } else {
                chart.draw_series([at + Circle::new((0, 0), 5, colour.filled())])?;
            }
            chart.draw_series([Text::new(
                p.name.clone(),
                (p.x + 0.012 * (x1 - x0), p.y + 0.012 * (y1 - y0)),
                ("sans-serif", 14),
            )])?;
        }
        for (name, p) in marks {
            chart.draw_series([Cross::new(*p, 7, BLACK.stroke_width(2))])?;
            chart.draw_series([Text::new(name.clone(), *p, ("sans-serif", 14))])?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    Ok(out)
}

/// The numbers drawn: `series,x,y` rows.
pub fn csv(x_label: &str, y_label: &str, series: &[Series]) -> String {
    let mut out = format!(
        "series,{},{}\n",
        x_label.replace(',', ";"),
        y_label.replace(',', ";")
    );
    for s in series {
        for (x, y) in &s.points {
            out.push_str(&format!("{},{x},{y}\n", s.name.replace(',', ";")));
        }
    }
    out
}

/// Colour of shell k in the cluster pictures; the closing shell is grey.
fn shell_colour(k: u32, reported: u32) -> RGBColor {
    if k >= reported {
        RGBColor(200, 200, 200)
    } else {
        COLOURS[k as usize % COLOURS.len()]
    }
}

fn lighter(c: RGBColor) -> RGBColor {
    RGBColor(
        ((c.0 as u16 + 3 * 255) / 4) as u8,
        ((c.1 as u16 + 3 * 255) / 4) as u8,
        ((c.2 as u16 + 3 * 255) / 4) as u8,
    )
}

/// A cluster seen from +z: the spheres of shells 0 .. `reported` (the last
/// one, which closes the cells, in grey) as circles coloured by shell. 3D:
/// the half with z <= 0, cut through the central sphere so the shells show,
/// far spheres first, shaded with a highlight. 2D: with `polygons`, the
/// Voronoi cells of the reported shells drawn under the disks.
pub fn cluster_svg(
    title: &str,
    centres: &[[f64; 3]],
    shells: &[u32],
    reported: u32,
    polygons: Option<&[Option<Vec<[f64; 2]>>]>,
) -> Result<String, PlotError> {
    let mut out = String::new();
    {
        let canvas = SVGBackend::with_string(&mut out, (640, 720)).into_drawing_area();
        canvas.fill(&WHITE)?;
        // The legend goes in a strip below the picture, never over spheres.
        let (root, strip) = canvas.split_vertically(680);
        let shown: Vec<usize> = (0..centres.len())
            .filter(|&i| shells[i] <= reported && (polygons.is_some() || centres[i][2] <= 0.0))
            .collect();
        let reach = shown
            .iter()
            .map(|&i| centres[i][0].abs().max(centres[i][1].abs()))
            .fold(1.0, f64::max)
            + 0.6;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(-reach..reach, -reach..reach)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (diameters)")
            .y_desc("y (diameters)")
            .draw()?;
        let (px, _) = chart.plotting_area().get_pixel_range();
        let radius = 0.5 * (px.end - px.start) as f64 / (2.0 * reach);
        if let Some(polygons) = polygons {
            for &i in &shown {
                if shells[i] >= reported {
                    continue;
                }
                if let Some(Some(poly)) = polygons.get(i) {
                    let colour = shell_colour(shells[i], reported);
                    let points: Vec<(f64, f64)> = poly.iter().map(|p| (p[0], p[1])).collect();
                    chart.draw_series([Polygon::new(points.clone(), lighter(colour).filled())])?;
                    let mut ring = points;
                    ring.push(ring[0]);
                    chart.draw_series([PathElement::new(ring, colour.stroke_width(1))])?;
                }
            }
        }
        let mut order = shown.clone();
        order.sort_by(|&a, &b| centres[a][2].total_cmp(&centres[b][2]).then(a.cmp(&b)));
        let r = radius as i32;
        for &i in &order {
            let c = shell_colour(shells[i], reported);
            let at = (centres[i][0], centres[i][1]);
            chart.draw_series([Circle::new(at, r, c.filled())])?;
            if polygons.is_none() {
                // A highlight towards the upper left shades the sphere.
                let spot = (at.0 - 0.15, at.1 + 0.15);
                chart.draw_series([Circle::new(
                    spot,
                    (radius * 0.35) as i32,
                    lighter(c).filled(),
                )])?;
            }
            chart.draw_series([Circle::new(at, r, BLACK.mix(0.5).stroke_width(1))])?;
        }
        let mut x = 60;
        for k in 0..=reported {
            let c = shell_colour(k, reported);
            let name = if k == reported {
                format!("shell {k} (closes the cells)")
            } else {
                format!("shell {k}")
            };
            strip.draw(&Circle::new((x, 18), 6, c.filled()))?;
            strip.draw(&Text::new(name.clone(), (x + 12, 10), ("sans-serif", 15)))?;
            x += 30 + 8 * name.len() as i32;
        }
        canvas.present()?;
    }
    Ok(out)
}

/// One panel per entry of `panels` (title, series), in a grid, sharing the
/// axis ranges so the panels compare at a glance.
pub fn panels_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[(String, Vec<Series>)],
) -> Result<String, PlotError> {
    let mut out = String::new();
    {
        let columns = 2;
        let rows = panels.len().div_ceil(columns);
        let root =
            SVGBackend::with_string(&mut out, (900, 360 * rows as u32 + 40)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 22))?;
        let all = || {
            panels
                .iter()
                .flat_map(|p| p.1.iter())
                .flat_map(|s| s.points.iter().copied())
        };
        let (x0, x1) = range(all().map(|p| p.0), false, false);
        let (y0, y1) = range(all().map(|p| p.1), false, true);
        // A series keeps its colour in every panel, by its name.
        let mut names: Vec<&str> = Vec::new();
        for s in panels.iter().flat_map(|p| p.1.iter()) {
            if !names.contains(&s.name.as_str()) {
                names.push(&s.name);
            }
        }
        // Head room above the data for the legend.
        let y1 = y0 + 1.25 * (y1 - y0);
        for ((name, series), area) in panels.iter().zip(root.split_evenly((rows, columns))) {
            let mut chart = ChartBuilder::on(&area)
                .caption(name, ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            linear_mesh(&mut chart, (x_label, y_label), (x0, x1), (y0, y1))?;
            for s in series {
                let colour =
                    COLOURS[names.iter().position(|n| *n == s.name).unwrap_or(0) % COLOURS.len()];
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        colour.stroke_width(2),
                    ))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 4), (x + 14, y + 4)], colour.filled())
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        root.present()?;
    }
    Ok(out)
}

/// Errors below this (exact agreement) are drawn on it.
const ERROR_FLOOR: f64 = 1e-17;

/// One panel of the speed-against-accuracy chart: the cells it is about
/// ("Voronoi", "Laguerre"), its points, and the input they were timed on.
pub struct SpeedPanel<'a> {
    pub cells: &'a str,
    pub points: &'a [SpeedAccuracy],
    pub timed_on: String,
}

/// The chart: time per cell against the worst relative volume error, log
/// scales, one point per method; a panel per kind of cells, one above the
/// other.
pub fn speed_accuracy_svg(panels: &[SpeedPanel]) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let height = 520 * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (760, height)).into_drawing_area();
        root.fill(&WHITE)?;
        for (area, panel) in root
            .split_evenly((panels.len().max(1), 1))
            .iter()
            .zip(panels)
        {
            speed_accuracy_panel(area, panel)?;
        }
        root.present()?;
    }
    Ok(svg)
}

fn speed_accuracy_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    panel: &SpeedPanel,
) -> Result<(), PlotError> {
    let points = panel.points;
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
    let (x_lo, x_hi) = if x_lo < x_hi {
        (x_lo, x_hi)
    } else {
        (1e-7, 1e-3)
    };
    let y_hi = points.iter().map(|p| p.worst_error).fold(1.0, f64::max) * 100.0;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} cells: speed against accuracy", panel.cells),
            ("sans-serif", 22),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (x_lo..x_hi).log_scale(),
            (ERROR_FLOOR / 10.0..y_hi).log_scale(),
        )?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_labels(5)
        .y_labels(12)
        .x_desc(format!("wall time per cell, {} (s)", panel.timed_on))
        .y_desc(format!(
            "worst relative cell-volume error over {} families",
            points.first().map_or(0, |p| p.families)
        ))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .x_label_formatter(&|x| format!("{x:.0e}"))
        .draw()?;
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
        chart
            .draw_series([Circle::new((p.seconds_per_cell, y), 7, colour.filled())])?
            .label(label)
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::crosscheck::Method;
    use crate::check::matrix::speed_accuracy_csv;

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
        let panels = [
            SpeedPanel {
                cells: "Voronoi",
                points: &points,
                timed_on: "uniform random 100000 points".into(),
            },
            SpeedPanel {
                cells: "Laguerre",
                points: &points[..1],
                timed_on: "uniform random 10000 spheres".into(),
            },
        ];
        let svg = speed_accuracy_svg(&panels).unwrap();
        assert!(svg.starts_with("<svg"));
        assert_eq!(
            svg.matches("<circle").count(),
            6,
            "a point and a legend mark each"
        );
        assert!(svg.contains("vorocage (exact): worst 1.6e-14, fails 0 of 15 families"));
        assert!(svg.contains("Laguerre cells: speed against accuracy"));
        let csv = speed_accuracy_csv(&[("voronoi", &points), ("laguerre", &points[..1])]);
        assert_eq!(csv.lines().count(), 4);
        assert!(csv
            .lines()
            .nth(3)
            .unwrap()
            .starts_with("laguerre,vorocage (exact),"));
    }
}
