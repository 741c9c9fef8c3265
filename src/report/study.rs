//! `vorocage report`: a gathered [`Study`] (every cluster method in 3D and
//! a periodic packing) written as `report.md` with SVG figures and the CSV
//! of each figure beside it. Nothing here runs or grows anything.

use super::ensemble::{interval, show};
use super::figures::{
    cluster_svg, csv, error_points_svg, panels_svg, svg, ErrorPoint, Figure, PlotError, Series,
    SeriesLabelPosition,
};
use crate::analysis::bond_order::REFERENCES;
use crate::analysis::fit::{least_squares, least_squares_through, Line};
use crate::analysis::packing::PackingSummary;
use crate::analysis::stats::Histogram;
use crate::analysis::summary::ShellSummary;
use crate::cluster::MethodConfig;
use crate::ensemble::EnsembleResult;
use crate::geom::Dim;
use crate::report::write_atomic;
use crate::study::Named;
use crate::study::Study;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Draw { path: PathBuf, source: PlotError },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes a figure's SVG, drawn by `draw`, to `path`.
fn write_svg(path: &Path, draw: Result<String, PlotError>) -> Result<(), ReportError> {
    let svg = draw.map_err(|source| ReportError::Draw {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomic(path, svg.as_bytes()).map_err(io(path))
}

/// Named series for drawing.
fn series_of(named: &[Named]) -> Vec<Series> {
    named
        .iter()
        .map(|(name, points)| Series {
            name: name.clone(),
            points: points.clone(),
        })
        .collect()
}

/// Normalised histogram as a density curve (bin centres).
pub(super) fn density(h: &Histogram) -> Vec<(f64, f64)> {
    let total: u64 = h.counts.iter().sum::<u64>() + h.below + h.above;
    h.counts
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            (
                h.lo + (k as f64 + 0.5) * h.width,
                c as f64 / (total.max(1) as f64 * h.width),
            )
        })
        .collect()
}

/// Only the bins where some series has weight, so curves are readable.
pub(super) fn trim(series: &mut [Series]) {
    let used = |x: f64| {
        series
            .iter()
            .any(|s| s.points.iter().any(|p| p.0 == x && p.1 > 0.0))
    };
    let xs: Vec<f64> = series
        .first()
        .map(|s| s.points.iter().map(|p| p.0).collect())
        .unwrap_or_default();
    let (lo, hi) = xs
        .iter()
        .filter(|&&x| used(x))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    for s in series.iter_mut() {
        s.points.retain(|p| p.0 >= lo && p.0 <= hi);
    }
}

fn fractions(counts: &[u64]) -> Vec<(f64, f64)> {
    let total: u64 = counts.iter().sum();
    counts
        .iter()
        .enumerate()
        .map(|(k, &c)| (k as f64, c as f64 / total.max(1) as f64))
        .collect()
}

/// Writes a figure and its CSV, and returns the Markdown that shows it.
fn emit(
    dir: &Path,
    name: &str,
    figure: &Figure,
    series: &[Series],
    caption: &str,
) -> Result<String, ReportError> {
    let path = dir.join(format!("{name}.svg"));
    write_svg(&path, svg(figure, series))?;
    let data = dir.join(format!("{name}.csv"));
    write_atomic(
        &data,
        csv(figure.x_label, figure.y_label, series).as_bytes(),
    )
    .map_err(io(&data))?;
    Ok(format!(
        "![{caption}]({name}.svg)\n\n{caption} Numbers: [{name}.csv]({name}.csv).\n\n"
    ))
}

/// Writes a panel figure and its CSV (series named "panel: series").
pub(super) fn emit_panels(
    dir: &Path,
    name: &str,
    title: &str,
    (x_label, y_label): (&str, &str),
    panels: &[(String, Vec<Series>)],
    caption: &str,
) -> Result<String, ReportError> {
    let path = dir.join(format!("{name}.svg"));
    write_svg(&path, panels_svg(title, x_label, y_label, panels))?;
    let flat: Vec<Series> = panels
        .iter()
        .flat_map(|(panel, series)| {
            series.iter().map(move |s| Series {
                name: format!("{panel}: {}", s.name),
                points: s.points.clone(),
            })
        })
        .collect();
    let data = dir.join(format!("{name}.csv"));
    write_atomic(&data, csv(x_label, y_label, &flat).as_bytes()).map_err(io(&data))?;
    Ok(format!(
        "![{caption}]({name}.svg)\n\n{caption} Numbers: [{name}.csv]({name}.csv).\n\n"
    ))
}

/// The section on volume fraction against contact number: a point per
/// method (all reported shells) and per packing, the least-squares line
/// through the packings and the one through the user's point, read off at
/// each method's contact number; the figure, its CSV and the fits' CSV.
#[expect(
    clippy::too_many_lines,
    reason = "one section whose figure, CSV and table of fits are drawn from the same points and lines"
)]
fn phi_contacts(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let mut md = String::from("## Volume fraction against contact number\n\n");
    let point = |name: &str, s: &ShellSummary, packing: bool| {
        let (z, phi) = (s.contacts?, s.phi_mean?);
        Some(ErrorPoint {
            name: name.to_string(),
            x: z.mean,
            x_error: z.error.max(0.0),
            y: phi.mean,
            y_error: phi.error.max(0.0),
            packing,
        })
    };
    let methods: Vec<ErrorPoint> = study
        .ensembles
        .iter()
        .filter_map(|(name, r)| point(name, &r.summary.all, false))
        .collect();
    let packs: Vec<ErrorPoint> = packings(study)
        .iter()
        .filter_map(|(label, q)| point(label, &q.all, true))
        .collect();
    let xy: Vec<(f64, f64)> = packs.iter().map(|p| (p.x, p.y)).collect();
    let packs_errors: Vec<f64> = packs.iter().map(|p| p.x_error).collect();
    let mut fits: Vec<(String, Line)> = Vec::new();
    if let Some(line) = least_squares(&xy) {
        fits.push(("least squares through the packings".into(), line));
    }
    if let Some(fixed) = study.fit_through {
        if let Some(line) = least_squares_through(&xy, fixed) {
            fits.push((
                format!("through ({}, {}) and the packings", fixed.0, fixed.1),
                line,
            ));
        }
    }
    let equation = |l: &Line| {
        let sign = if l.slope < 0.0 { '-' } else { '+' };
        format!("Phi = {:.4} {sign} {:.4} z", l.intercept, l.slope.abs())
    };
    let lines: Vec<(String, f64, f64)> = fits
        .iter()
        .map(|(name, l)| (format!("{name}: {}", equation(l)), l.intercept, l.slope))
        .collect();
    let all: Vec<ErrorPoint> = methods.into_iter().chain(packs).collect();
    let marks: Vec<(String, (f64, f64))> = study
        .fit_through
        .iter()
        .map(|&(z, phi)| (format!("({z}, {phi})"), (z, phi)))
        .collect();
    let svg = error_points_svg(
        "Mean local volume fraction against mean contact number",
        "contact number z",
        "mean local phi",
        &all,
        &lines,
        &marks,
    );
    let path = dir.join("phi-contacts.svg");
    write_svg(&path, svg)?;
    let mut points_csv = String::from("name,kind,contacts,contacts_error,phi,phi_error\n");
    for q in &all {
        let kind = if q.packing { "packing" } else { "method" };
        let _ = writeln!(
            points_csv,
            "{},{kind},{},{},{},{}",
            q.name, q.x, q.x_error, q.y, q.y_error
        );
    }
    let data = dir.join("phi-contacts.csv");
    write_atomic(&data, points_csv.as_bytes()).map_err(io(&data))?;
    let mut fits_csv = String::from("line,slope,intercept,method,contacts,phi_at_contacts\n");
    let mut readings = Vec::new();
    for (name, l) in &fits {
        for q in all.iter().filter(|q| !q.packing) {
            let _ = writeln!(
                fits_csv,
                "{name},{},{},{},{},{}",
                l.slope,
                l.intercept,
                q.name,
                q.x,
                l.at(q.x)
            );
        }
        let values: Vec<String> = all
            .iter()
            .filter(|q| !q.packing)
            .map(|q| format!("{} {:.4} at z = {:.3}", q.name, l.at(q.x), q.x))
            .collect();
        readings.push(format!("{name}, {}: {}", equation(l), values.join(", ")));
    }
    let data = dir.join("phi-contacts-fits.csv");
    write_atomic(&data, fits_csv.as_bytes()).map_err(io(&data))?;
    // Two packings whose contact numbers differ by less than twice their
    // combined errors do not determine a slope: say so beside the line.
    let spread = xy.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max)
        - xy.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let noise = packs_errors.iter().map(|e| e * e).sum::<f64>().sqrt();
    let caution = if xy.len() >= 2 && spread < 2.0 * noise {
        format!(" The packings' contact numbers span {spread:.3}, less than twice their combined standard error ({noise:.3}): the least-squares line through them is not determined by them, only a line through a given point is.")
    } else {
        String::new()
    };
    let fitted = if readings.is_empty() {
        " With a single packing there is no line to fit: give reference packings (--reference) for one, and --fit-through Z:PHI for the line through a point.".to_string()
    } else {
        format!(
            " Read off the lines at each method's contact number: {}.{caution}",
            readings.join("; ")
        )
    };
    let caption = format!(
        "Mean local volume fraction (mean of v/V_i) against mean contact number, over all reported shells for each method (circles) and over all analysed spheres for each packing (squares), with standard errors.{fitted}"
    );
    let _ = write!(
        md,
        "![{caption}](phi-contacts.svg)\n\n{caption} Numbers: [phi-contacts.csv](phi-contacts.csv), [phi-contacts-fits.csv](phi-contacts-fits.csv).\n\n"
    );
    if !fits.is_empty() {
        md.push_str("| method | z | Phi |");
        for (name, _) in &fits {
            let _ = write!(md, " Phi from the line {name} |");
        }
        md.push_str("\n|---|---|---|");
        md.push_str(&"---|".repeat(fits.len()));
        md.push('\n');
        for q in all.iter().filter(|q| !q.packing) {
            let _ = write!(md, "| {} | {:.3} | {:.4} |", q.name, q.x, q.y);
            for (_, l) in &fits {
                let _ = write!(md, " {:.4} |", l.at(q.x));
            }
            md.push('\n');
        }
        md.push('\n');
    }
    Ok(md)
}

/// The table of the ensembles' means: contact numbers and local volume
/// fractions per shell (rows ended with a newline, the header first).
fn means_table(ensembles: &[(String, EnsembleResult)]) -> String {
    let mut md = String::from("| method | clusters | N | Nc | N1 | N2 | Phi (mean) | Phi_c | Phi_1 | Phi_2 | Phi (ratio) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (name, r) in ensembles {
        let s = &r.summary;
        let shell = |k: usize| s.shells.get(k);
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.clusters,
            show(&s.all.contacts, 3),
            show(&shell(0).and_then(|x| x.contacts), 3),
            show(&shell(1).and_then(|x| x.contacts), 3),
            show(&shell(2).and_then(|x| x.contacts), 3),
            show(&s.all.phi_mean, 4),
            show(&shell(0).and_then(|x| x.phi_mean), 4),
            show(&shell(1).and_then(|x| x.phi_mean), 4),
            show(&shell(2).and_then(|x| x.phi_mean), 4),
            show(&s.all.phi_ratio, 4),
        );
    }
    md
}

/// The simulated packing and the references, by label.
pub(super) fn packings(study: &Study) -> Vec<(String, &PackingSummary)> {
    std::iter::once(("packing".to_string(), &study.packing_summary))
        .chain(
            study
                .references
                .iter()
                .map(|r| (r.label.clone(), &r.summary)),
        )
        .collect()
}

/// Rattlers | non-rattler z | locally jammed, as table cells.
fn jamming_columns(j: &crate::analysis::jamming::JammingSummary) -> String {
    format!(
        "{} | {} | {}",
        show(&j.rattler_fraction, 4),
        show(&j.nonrattler_contacts, 3),
        show(&j.locally_jammed, 4)
    )
}

/// Writes `report.md` and its figures into `dir`; returns the report's
/// path. It only presents: everything measured is in the `Study`.
pub fn write_report(dir: &Path, study: &Study) -> Result<PathBuf, ReportError> {
    let mut md = tables(study);
    md += &jamming(study);
    md += &phi_contacts(dir, study)?;
    md += &distributions(dir, study)?;
    md += &packing_figures(dir, study)?;
    md += &cost_and_clusters(dir, study)?;
    let path = dir.join("report.md");
    write_atomic(&path, md.as_bytes()).map_err(io(&path))?;
    Ok(path)
}

/// The header, the tables of means and intervals (the references', the 2D ones).
fn tables(study: &Study) -> String {
    let p = &study.packing_summary;
    let mut md = String::new();
    md.push_str("# Cluster ensembles and a periodic packing\n\n");
    let _ = write!(
        md,
        "Generated by `vorocage report`. Lengths are in sphere diameters: the clusters are grown with diameter 1, and the packing (diameter {:.6} in a box of side {:.6}) is scaled by 1/{:.6}. N is a contact number: N_c of the central sphere, N_k of the spheres of shell k (contact-graph distance k from the central sphere), N of all reported shells together; Phi, Phi_c and Phi_k are their local volume fractions, v/V_i with v the sphere's volume and V_i its Voronoi cell's. Errors are standard errors over clusters (over spheres for the packing). Contacts: gaps below 1e-9 for cage, park and drop and roll (placed in contact), below 1e-4 for mcm and the packing. Phi (mean) is the mean of v/V_i, Phi (ratio) is n v / sum V_i.\n\n",
        study.packing.diameter,
        study.packing.side,
        study.packing.diameter
    );
    md += &means_table(&study.ensembles);
    let _ = writeln!(
        md,
        "| packing ({} spheres, periodic) | - | {} | - | - | - | {} | - | - | - | {} |",
        p.spheres,
        show(&p.all.contacts, 3),
        show(&p.all.phi_mean, 4),
        show(&p.all.phi_ratio, 4)
    );
    for r in &study.references {
        let q = &r.summary;
        let _ = writeln!(
            md,
            "| {} ({} spheres, {} analysed) | - | {} | - | - | - | {} | - | - | - | {} |",
            r.label,
            q.spheres,
            q.analysed,
            show(&q.all.contacts, 3),
            show(&q.all.phi_mean, 4),
            show(&q.all.phi_ratio, 4)
        );
    }
    md.push('\n');
    for r in &study.references {
        let _ = writeln!(
            md,
            "Reference {}: {}, analysed as `vorocage analyze` does (contacts: gaps below {:e}{}).\n",
            r.label,
            r.source,
            r.summary.contact_tol,
            r.summary
                .margin
                .map_or(String::new(), |m| format!("; finite: spheres within {m} diameters of the edge left out"))
        );
    }
    md.push_str("95 % percentile bootstrap intervals of the same means (1000 resamples over clusters; the packing's over spheres), beside the standard errors above: where a distribution is skewed, they are not the mean ± 1.96 errors.\n\n| method | N | Nc | N1 | N2 | Phi (mean) | Phi_c | Phi_1 | Phi_2 | Phi (ratio) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (name, r) in &study.ensembles {
        let s = &r.summary;
        let shell = |k: usize| s.shells.get(k);
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            interval(&s.all.contacts, 3),
            interval(&shell(0).and_then(|x| x.contacts), 3),
            interval(&shell(1).and_then(|x| x.contacts), 3),
            interval(&shell(2).and_then(|x| x.contacts), 3),
            interval(&s.all.phi_mean, 4),
            interval(&shell(0).and_then(|x| x.phi_mean), 4),
            interval(&shell(1).and_then(|x| x.phi_mean), 4),
            interval(&shell(2).and_then(|x| x.phi_mean), 4),
            interval(&s.all.phi_ratio, 4),
        );
    }
    for (label, q) in packings(study) {
        let _ = writeln!(
            md,
            "| {label} | {} | - | - | - | {} | - | - | - | {} |",
            interval(&q.all.contacts, 3),
            interval(&q.all.phi_mean, 4),
            interval(&q.all.phi_ratio, 4)
        );
    }
    md.push('\n');
    let _ = writeln!(
        md,
        "The packing: global volume fraction {:.5}, {} Voronoi neighbours per sphere, fcc-like {:.3}, hcp-like {:.3}.\n",
        p.phi_global.unwrap_or(f64::NAN),
        show(&p.voronoi_neighbours, 2),
        p.crystalline.fcc,
        p.crystalline.hcp
    );
    if !study.ensembles_2d.is_empty() {
        md.push_str("## Disks (2D)\n\n");
        md.push_str("The same methods on disks of diameter 1: the central disk's contact number N_c, shell k's N_k, and their local area fractions Phi; contacts as in 3D.\n\n");
        md += &means_table(&study.ensembles_2d);
        md.push('\n');
    }
    md
}

/// The jamming table.
fn jamming(study: &Study) -> String {
    let mut md = String::new();
    md.push_str("## Jamming\n\n");
    md.push_str("Over all reported shells, with the spheres beyond them held in place (the packing: every sphere, periodic), at each method's contact tolerance. A rattler has fewer than d + 1 contacts with non-rattlers (removed until none is left); a locally jammed sphere's contact directions lie in no closed hemisphere; a hypostatic cluster has fewer contacts than its free spheres have degrees of freedom (Maxwell), so it cannot be rigid. A collectively jammed cluster is one where no set of its non-rattlers can move with the outer spheres held (proven by a verified self-stress, or disproven by a sphere that moves alone or a component with too few contacts; unresolved otherwise); a packing is judged by balls of three shells around up to 100 of its non-rattlers, the rest held. A jammed packing of frictionless spheres has few rattlers, a non-rattler contact number of 2d = 6 and every non-rattler locally jammed.\n\n");
    md.push_str("| method | rattlers | non-rattler z | locally jammed | hypostatic clusters | collectively jammed (unresolved) |\n|---|---|---|---|---|---|\n");
    for (name, r) in &study.ensembles {
        let j = &r.summary.all.jamming;
        let label = match &r.config.method {
            MethodConfig::Mcm(m) => format!("{name} ({})", m.params.protocol.name()),
            _ => name.clone(),
        };
        let _ = writeln!(
            md,
            "| {label} | {} | {} of {} | {} ({}) |",
            jamming_columns(j),
            r.summary.hypostatic,
            r.summary.clusters,
            r.summary.collective.jammed,
            r.summary.collective.unresolved
        );
    }
    for (label, q) in packings(study) {
        let _ = writeln!(
            md,
            "| {label} | {} | {} | balls: {} ({}) of {} |",
            jamming_columns(&q.all.jamming),
            if q.constraints < q.freedoms {
                "hypostatic"
            } else {
                "no"
            },
            q.balls.jammed,
            q.balls.unresolved,
            q.balls.total()
        );
    }
    md.push('\n');

    md
}

/// The contact-number, local-phi, cell-shape, g(r) and (Q4, Q6) figures.
fn distributions(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let mut md = contact_numbers(dir, study)?;
    md += &local_phi(dir, study)?;
    md += &super::shape::cell_shape(dir, study)?;
    md += &radial_distribution(dir, study)?;
    md += &bond_order(dir, study)?;
    Ok(md)
}

/// The contact-number distributions, a panel per method and reference.
fn contact_numbers(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let p = &study.packing_summary;
    let mut md = String::new();
    md.push_str("## Contact numbers\n\n");
    let packing_contacts = || Series {
        name: "packing (all spheres)".into(),
        points: fractions(&p.contact_counts),
    };
    let mut panels: Vec<(String, Vec<Series>)> = study
        .ensembles
        .iter()
        .map(|(name, r)| {
            let series = vec![
                Series {
                    name: "central sphere".into(),
                    points: fractions(&r.summary.central_contacts),
                },
                Series {
                    name: "shell 1".into(),
                    points: fractions(&r.summary.shell1_contacts),
                },
                packing_contacts(),
            ];
            (name.clone(), series)
        })
        .collect();
    for r in &study.references {
        panels.push((
            r.label.clone(),
            vec![
                Series {
                    name: format!("{} (all analysed spheres)", r.label),
                    points: fractions(&r.summary.contact_counts),
                },
                packing_contacts(),
            ],
        ));
    }
    md += &emit_panels(
        dir,
        "contacts",
        "Contact-number distributions",
        ("contact number", "fraction of spheres"),
        &panels,
        "Distribution of the contact number of the central sphere and of shell-1 spheres, one panel per method, with the packing's over all its spheres in every panel (park and drop and roll share the parked first shell, so their central-sphere curves are the same); a panel per reference packing, over its analysed spheres.",
    )?;

    Ok(md)
}

/// The local-phi distributions, a panel per method and reference.
fn local_phi(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let p = &study.packing_summary;
    let mut md = String::new();
    md.push_str("## Local volume fractions\n\n");
    let mut panels: Vec<(String, Vec<Series>)> = study
        .ensembles
        .iter()
        .map(|(name, r)| {
            let mut series = vec![
                Series {
                    name: "central sphere".into(),
                    points: density(&r.summary.central_phi),
                },
                Series {
                    name: "shells 0 and 1".into(),
                    points: density(&r.summary.inner_phi),
                },
                Series {
                    name: "packing (all spheres)".into(),
                    points: density(&p.phi),
                },
            ];
            trim(&mut series);
            (name.clone(), series)
        })
        .collect();
    for r in &study.references {
        let mut series = vec![
            Series {
                name: format!("{} (all analysed spheres)", r.label),
                points: density(&r.summary.phi),
            },
            Series {
                name: "packing (all spheres)".into(),
                points: density(&p.phi),
            },
        ];
        trim(&mut series);
        panels.push((r.label.clone(), series));
    }
    md += &emit_panels(
        dir,
        "phi",
        "Local volume fraction distributions",
        ("local phi = v / V", "probability density"),
        &panels,
        "Local phi of the central sphere, and of the central sphere and shell 1 together, one panel per method, with the packing's distribution over all its spheres in every panel; a panel per reference packing.",
    )?;

    Ok(md)
}

/// g(r) around the central spheres and of the packings.
fn radial_distribution(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let mut md = String::new();
    md.push_str("## Radial distribution\n\n");
    let mut s = each(study, &|r| {
        r.summary
            .rdf
            .r
            .iter()
            .copied()
            .zip(r.summary.rdf.g.iter().copied())
            .filter(|p| p.0 <= 3.0)
            .collect()
    });
    for (label, q) in packings(study) {
        s.push(Series {
            name: label,
            points: q
                .rdf
                .r
                .iter()
                .copied()
                .zip(q.rdf.g.iter().copied())
                .filter(|x| x.0 <= 3.0)
                .collect(),
        });
    }
    let peaks: Vec<String> = s
        .iter()
        .map(|x| {
            format!(
                "{} {:.1}",
                x.name,
                x.points.iter().map(|p| p.1).fold(0.0, f64::max)
            )
        })
        .collect();
    let figure = Figure {
        y_max: Some(4.0),
        ..line(
            "g(r) around the central sphere (contact peak clipped at 4)",
            "r (diameters)",
            "g(r)",
        )
    };
    let caption = format!(
        "g(r) around the central sphere (bins of 0.02 centred on multiples of 0.02, normalised by each ensemble's number density), and the packing's (and each reference's) g(r) from every sphere analysed. The contact peak at r = 1 is clipped; its heights: {}.",
        peaks.join(", ")
    );
    md += &emit(dir, "rdf", &figure, &s, &caption)?;

    Ok(md)
}

/// The (Q4, Q6) scatter of the central spheres over the packings'.
fn bond_order(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let mut md = String::new();
    md.push_str("## Bond order\n\n");
    // The packings' many points first, faint, under the ensembles'.
    let mut s: Vec<Series> = packings(study)
        .into_iter()
        .map(|(label, q)| Series {
            name: label,
            points: q.order.iter().map(|o| (o[0], o[1])).collect(),
        })
        .collect();
    s.extend(each(study, &|r| {
        r.summary
            .central_order
            .iter()
            .map(|o| (o[0], o[1]))
            .collect()
    }));
    let marks: Vec<(String, (f64, f64))> = REFERENCES
        .iter()
        .map(|(n, q)| (n.to_string(), (q[0], q[1])))
        .collect();
    let figure = Figure {
        title: "Q4 and Q6 over Voronoi neighbours",
        x_label: "Q4",
        y_label: "Q6",
        log_x: false,
        scatter: true,
        marks,
        y_max: None,
        legend: SeriesLabelPosition::UpperRight,
        background: 1 + study.references.len(),
    };
    md += &emit(dir, "q4q6", &figure, &s, "(Q4, Q6) of each central sphere per method and, faint underneath, of every sphere of the packing (grey) and of each reference; crosses mark the fcc, hcp, icosahedral and bcc neighbourhoods.")?;

    Ok(md)
}

/// The packing's figures: phi against radius, contacts against the tolerance.
fn packing_figures(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let p = &study.packing_summary;
    let mut md = String::new();
    md.push_str("## The packing\n\n");
    let s = vec![Series {
        name: "modified MCM".into(),
        points: study
            .packing
            .curve
            .iter()
            .map(|c| (0.5 * c.diameter, c.phi))
            .collect(),
    }];
    let figure = Figure {
        legend: SeriesLabelPosition::LowerRight,
        ..line(
            "Volume fraction against radius (modified MCM)",
            "sphere radius (box units)",
            "volume fraction",
        )
    };
    md += &emit(
        dir,
        "packing-phi",
        &figure,
        &s,
        "The volume fraction of the packing as the radii grow; it climbs to a plateau (the last points, where the box was enlarged and the growth step halved).",
    )?;
    let mcm = study.ensembles.iter().find(|(n, _)| n == "mcm");
    let curve = |points: &[crate::analysis::summary::CurvePoint], nonrattlers: bool| {
        points
            .iter()
            .filter_map(|c| {
                let e = if nonrattlers {
                    c.jamming.nonrattler_contacts
                } else {
                    c.all
                };
                e.map(|e| (c.tolerance, e.mean))
            })
            .collect::<Vec<_>>()
    };
    let mut s: Vec<Series> = Vec::new();
    if let Some((_, r)) = mcm {
        s.push(Series {
            name: "mcm clusters, shells 0-2".into(),
            points: curve(&r.summary.contact_curve, false),
        });
        s.push(Series {
            name: "mcm clusters, non-rattlers".into(),
            points: curve(&r.summary.contact_curve, true),
        });
    }
    s.push(Series {
        name: "packing".into(),
        points: curve(&p.contact_curve, false),
    });
    s.push(Series {
        name: "packing, non-rattlers".into(),
        points: curve(&p.contact_curve, true),
    });
    let figure = Figure {
        title: "Contact number against the contact tolerance",
        x_label: "gap tolerance (diameters)",
        y_label: "contacts per sphere",
        log_x: true,
        scatter: false,
        marks: vec![],
        y_max: None,
        legend: SeriesLabelPosition::UpperRight,
        background: 0,
    };
    md += &emit(
        dir,
        "contact-curve",
        &figure,
        &s,
        "Contact number against the gap counted as contact, for MCM clusters and the packing, over all spheres and over non-rattlers (rattlers found again at each tolerance); isostatic jammed packings have 6 non-rattler contacts at the smallest gaps.",
    )?;

    Ok(md)
}

/// Error against time, and one cluster per method.
fn cost_and_clusters(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let mut md = String::new();
    md.push_str("## Cost of accuracy\n\n");
    let s = series_of(&study.error_time);
    let figure = Figure {
        log_x: true,
        ..line(
            "Standard error of Phi_c against wall time",
            "wall time on one core (s)",
            "standard error of Phi_c",
        )
    };
    md += &emit(dir, "error-time", &figure, &s, "The standard error of the central sphere's mean local phi over the first n clusters (n = 5, 10, 20, 50, 100, 200, at most the ensemble's size; mcm at most 50) against the time it took to grow and measure them one after another on one core: it falls as 1/sqrt(time) at a rate set by each method's cost per cluster.")?;

    md.push_str("## One cluster per method\n\n");
    md.push_str("Cluster 0 of each ensemble seen from +z, coloured by shell (contact-graph distance from the central sphere); the grey shell closes the cells of the one inside it. 3D clusters are cut through the central sphere and their lower half drawn from above, far spheres first; 2D clusters (the same method on disks) with the Voronoi cells of the reported shells.\n\n");
    for c in &study.pictures {
        let title = if c.dim == Dim::Three {
            format!(
                "{}, 3D: cluster 0, the half z <= 0 seen from above",
                c.method
            )
        } else {
            format!("{}, 2D: cluster 0 with its Voronoi cells", c.method)
        };
        let svg = cluster_svg(
            &title,
            &c.centres,
            &c.shells,
            c.reported + 1,
            c.polygons.as_deref(),
        );
        let file = format!("cluster-{}-{}d", c.method, c.dim);
        let path = dir.join(format!("{file}.svg"));
        write_svg(&path, svg)?;
        let mut rows = String::from("x,y,z,shell\n");
        for (p, s) in c.centres.iter().zip(&c.shells) {
            let _ = writeln!(rows, "{},{},{},{}", p[0], p[1], p[2], *s as i64);
        }
        let data = dir.join(format!("{file}.csv"));
        write_atomic(&data, rows.as_bytes()).map_err(io(&data))?;
        let _ = writeln!(md, "![{title}]({file}.svg)\n");
    }
    Ok(md)
}

/// A series per 3D ensemble, of `f` of its result.
fn each(study: &Study, f: &dyn Fn(&EnsembleResult) -> Vec<(f64, f64)>) -> Vec<Series> {
    study
        .ensembles
        .iter()
        .map(|(name, r)| Series {
            name: name.clone(),
            points: f(r),
        })
        .collect()
}

/// A line figure with the defaults.
fn line<'a>(title: &'a str, x: &'a str, y: &'a str) -> Figure<'a> {
    Figure {
        title,
        x_label: x,
        y_label: y,
        log_x: false,
        scatter: false,
        marks: vec![],
        y_max: None,
        legend: SeriesLabelPosition::UpperRight,
        background: 0,
    }
}
