//! The report's section on cell shape: the mean anisotropy beta of the
//! Minkowski tensors and k of the k-Gamma law in a table, beta's
//! distributions, and the reduced cell volumes beside their fitted law.

use super::ensemble::show;
use super::figures::Series;
use super::study::{density, emit_panels, packings, trim, ReportError};
use crate::analysis::kgamma::{smallest_cell, KGamma};
use crate::analysis::stats::{Estimate, Histogram};
use crate::analysis::summary::ShellSummary;
use crate::analysis::tuning::{BETA_BINS, REDUCED_BINS, REDUCED_WIDEST};
use crate::geom::Dim;
use crate::study::Study;
use std::fmt::Write;
use std::path::Path;

/// The section: the table, the two beta figures and the volumes' figure.
pub(super) fn cell_shape(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let mut md = String::from("## Cell shape\n\n");
    md += &shape_table(study);
    md += &beta_figure(dir, study, ("beta-surface", "W1^{0,2}"), |s| {
        &s.beta_surface_histogram
    })?;
    md += &beta_figure(dir, study, ("beta-volume", "W0^{2,0}"), |s| {
        &s.beta_volume_histogram
    })?;
    md += &volumes_figure(dir, study)?;
    Ok(md)
}

/// k of a fit as an estimate, for the tables.
fn k_of(fit: &Option<KGamma>) -> Option<Estimate> {
    fit.map(|f| f.k)
}

/// Mean beta of both tensors and k, per shell and pooled, for every method
/// and packing.
fn shape_table(study: &Study) -> String {
    let mut md = format!("The anisotropy of each bounded Voronoi cell, beta = smallest / largest eigenvalue of its Minkowski tensor (1 for a cell as isotropic as a sphere), of the surface tensor W1^{{0,2}} (beta_s) and of the volume tensor W0^{{2,0}} about the cell's centroid (beta_v), averaged over the cells with standard errors over clusters (over spheres for the packings); and k = (<V> - V_min)^2 / Var V of the k-Gamma law of the cell volumes (V_min = {:.4} d^3, the regular dodecahedron around a sphere), with its standard error over the same units. Subscripts as above: c the central sphere, 1 and 2 the shells; unsubscripted, all reported shells (k: shells 0 and 1 together, as the volume figure below). See docs/cell-shape.md.\n\n", smallest_cell(Dim::Three));
    md.push_str("| method | beta_s | beta_s,c | beta_s,1 | beta_s,2 | beta_v | beta_v,c | beta_v,1 | beta_v,2 | k | k_c | k_1 | k_2 |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (name, r) in &study.ensembles {
        let s = &r.summary;
        let shell = |k: usize| s.shells.get(k);
        let beta = |f: fn(&ShellSummary) -> Option<Estimate>| {
            let per_shell: Vec<String> = (0..3).map(|k| show(&shell(k).and_then(f), 4)).collect();
            format!("{} | {}", show(&f(&s.all), 4), per_shell.join(" | "))
        };
        let k_shells: Vec<String> = (0..3)
            .map(|k| show(&shell(k).and_then(|x| k_of(&x.k_gamma)), 2))
            .collect();
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} |",
            beta(|x| x.beta_surface),
            beta(|x| x.beta_volume),
            show(&k_of(&s.inner_k_gamma), 2),
            k_shells.join(" | ")
        );
    }
    for (label, q) in packings(study) {
        let _ = writeln!(
            md,
            "| {label} | {} | - | - | - | {} | - | - | - | {} | - | - | - |",
            show(&q.all.beta_surface, 4),
            show(&q.all.beta_volume, 4),
            show(&k_of(&q.all.k_gamma), 2)
        );
    }
    md.push('\n');
    md
}

/// beta's distribution of one tensor: a panel per method (the central
/// sphere, shell 1, the packing) and per reference.
fn beta_figure(
    dir: &Path,
    study: &Study,
    (name, tensor): (&str, &str),
    histogram: fn(&ShellSummary) -> &Option<Histogram>,
) -> Result<String, ReportError> {
    let p = &study.packing_summary;
    let curve = |name: &str, s: Option<&ShellSummary>| {
        let h = s.and_then(|s| histogram(s).as_ref())?;
        Some(Series {
            name: name.to_string(),
            points: density(h),
        })
    };
    let panel = |label: &str, series: Vec<Option<Series>>| {
        let mut series: Vec<Series> = series.into_iter().flatten().collect();
        trim(&mut series);
        (!series.is_empty()).then(|| (label.to_string(), series))
    };
    let packing = || curve("packing (all spheres)", Some(&p.all));
    let panels: Vec<(String, Vec<Series>)> = study
        .ensembles
        .iter()
        .filter_map(|(name, r)| {
            let shells = &r.summary.shells;
            panel(
                name,
                vec![
                    curve("central sphere", shells.first()),
                    curve("shell 1", shells.get(1)),
                    packing(),
                ],
            )
        })
        .chain(study.references.iter().filter_map(|r| {
            let own = format!("{} (all analysed spheres)", r.label);
            panel(&r.label, vec![curve(&own, Some(&r.summary.all)), packing()])
        }))
        .collect();
    if panels.is_empty() {
        return Ok(format!(
            "No cell was measured for beta of {tensor} (results saved before it was).\n\n"
        ));
    }
    emit_panels(
        dir,
        name,
        &format!("Anisotropy beta of {tensor}"),
        (&format!("beta of {tensor}"), "probability density"),
        &panels,
        &format!("beta of the Minkowski tensor {tensor} of the central sphere's cell and of shell 1's cells, one panel per method, with the packing's over all its spheres in every panel; a panel per reference packing. Bins of {:.2}; beta = 1 is an isotropic cell (a lattice's).", 1.0 / BETA_BINS as f64),
    )
}

/// The reduced volumes x = (V - V_min) / (<V> - V_min) of the cells of
/// shells 0 and 1 (the packings: of every sphere) and the Gamma density
/// of mean 1 and shape k fitted to them, a panel each.
fn volumes_figure(dir: &Path, study: &Study) -> Result<String, ReportError> {
    let panel = |label: &str, what: &str, h: &Option<Histogram>, fit: &Option<KGamma>| {
        let (h, fit) = (h.as_ref()?, fit.as_ref()?);
        let total = (h.counts.iter().sum::<u64>() + h.below + h.above) as f64;
        let law: Vec<(f64, f64)> = fit
            .expected_counts(h, total)
            .iter()
            .zip(density(h))
            .map(|(e, (x, _))| (x, e / (total.max(1.0) * h.width)))
            .collect();
        let mut series = vec![
            Series {
                name: what.to_string(),
                points: density(h),
            },
            Series {
                name: "k-Gamma law".into(),
                points: law,
            },
        ];
        trim(&mut series);
        let k = show(&Some(fit.k), 2);
        Some(((label.to_string(), series), format!("{label} {k}")))
    };
    let fitted: Vec<((String, Vec<Series>), String)> = study
        .ensembles
        .iter()
        .filter_map(|(name, r)| {
            let s = &r.summary;
            panel(
                name,
                "shells 0 and 1",
                &s.inner_reduced_volumes,
                &s.inner_k_gamma,
            )
        })
        .chain(packings(study).into_iter().filter_map(|(label, q)| {
            panel(
                &label,
                "all analysed spheres",
                &q.reduced_volumes,
                &q.all.k_gamma,
            )
        }))
        .collect();
    let mut md = String::from("### Cell volumes\n\n");
    if fitted.is_empty() {
        md.push_str(
            "No cell volumes to fit (unequal spheres, or results saved before the fit).\n\n",
        );
        return Ok(md);
    }
    let (panels, ks): (Vec<_>, Vec<String>) = fitted.into_iter().unzip();
    let caption = format!(
        "Reduced cell volumes x = (V - V_min) / (<V> - V_min) of the cells of shells 0 and 1 per method, and of every analysed sphere of each packing, with the k-Gamma law fitted to each, the Gamma density of mean 1 and shape k = (<V> - V_min)^2 / Var V (Aste and Di Matteo 2008; bins of {:.2}, the law integrated over each). k with its standard error: {}.",
        REDUCED_WIDEST / REDUCED_BINS as f64,
        ks.join(", ")
    );
    md += &emit_panels(
        dir,
        "cell-volumes",
        "Reduced cell volumes and their k-Gamma laws",
        ("reduced volume x", "probability density"),
        &panels,
        &caption,
    )?;
    Ok(md)
}
