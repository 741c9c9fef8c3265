//! The readable summary table of an ensemble.

use crate::analysis::packing::{CellKind, FramesPooled, PackingSummary, MAX_KINDS};
use crate::analysis::rdf::RadialDistribution;
use crate::analysis::stats::{Estimate, LEVEL};
use crate::analysis::summary::{ShellSummary, Summary};
use crate::analysis::tuning::{BALL_CENTRES, BALL_SHELLS};
use crate::cluster::mcm::{Mcm, Protocol};
use crate::cluster::{Method, MethodConfig};
use crate::ensemble::{contact_tol, EnsembleResult};
use crate::geom::Dim;
use std::fmt::Write;

/// `mean ± error` with `digits` decimals; "-" when nothing was measured.
pub fn show(e: &Option<Estimate>, digits: usize) -> String {
    match e {
        Some(e) if e.error.is_finite() => format!("{:.*} ± {:.*}", digits, e.mean, digits, e.error),
        Some(e) => format!("{:.*}", digits, e.mean),
        None => "-".into(),
    }
}

/// The bootstrap interval `[lo, hi]` of an estimate, "-" without one.
pub fn interval(e: &Option<Estimate>, digits: usize) -> String {
    match e.and_then(|e| e.interval) {
        Some([lo, hi]) => format!("[{lo:.digits$}, {hi:.digits$}]"),
        None => "-".into(),
    }
}

/// The table of a trajectory's frames: a line per frame, then the frames
/// pooled (mean ± standard error over frames).
pub fn frames_table(
    name: &str,
    frames: &[usize],
    summaries: &[PackingSummary],
    pooled: &FramesPooled,
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{name}: {} frames; per frame, errors over spheres; pooled, over frames",
        frames.len()
    );
    let _ = writeln!(
        out,
        "{:<10} {:>10} {:>18} {:>18} {:>18} {:>16} {:>16} {:>9}",
        "frame", "phi", "contacts", "phi (mean)", "phi (ratio)", "Q6", "rattlers", "overlaps"
    );
    let phi = |x: Option<f64>| x.map_or("-".into(), |p| format!("{p:.5}"));
    for (k, s) in frames.iter().zip(summaries) {
        let _ = writeln!(
            out,
            "{:<10} {:>10} {:>18} {:>18} {:>18} {:>16} {:>16} {:>9}",
            k,
            phi(s.phi_global),
            show(&s.all.contacts, 3),
            show(&s.all.phi_mean, 4),
            show(&s.all.phi_ratio, 4),
            show(&s.all.q6, 4),
            show(&s.all.jamming.rattler_fraction, 4),
            s.overlaps.pairs
        );
    }
    let p = pooled;
    let _ = writeln!(
        out,
        "{:<10} {:>10} {:>18} {:>18} {:>18} {:>16} {:>16} {:>9}",
        "pooled",
        p.phi_global
            .map_or("-".into(), |e| format!("{:.5}", e.mean)),
        show(&p.contacts, 3),
        show(&p.phi_mean, 4),
        show(&p.phi_ratio, 4),
        show(&p.q6, 4),
        show(&p.rattler_fraction, 4),
        p.overlapping_pairs
            .map_or("-".into(), |e| format!("{:.1}", e.mean))
    );
    let _ = writeln!(
        out,
        "pooled: non-rattler contact number {}, locally jammed {}, phi (global) {}",
        show(&p.nonrattler_contacts, 3),
        show(&p.locally_jammed, 4),
        show(&p.phi_global, 5)
    );
    if p.beta_surface.or(p.k_gamma).is_some() {
        let _ = writeln!(
            out,
            "pooled: mean beta of W1^{{0,2}} {}, of W0^{{2,0}} {}, k of the k-Gamma law {}",
            show(&p.beta_surface, 4),
            show(&p.beta_volume, 4),
            show(&p.k_gamma, 2)
        );
    }
    if p.phi_global
        .or(p.contacts)
        .is_some_and(|e| e.interval.is_some())
    {
        let _ = writeln!(
            out,
            "pooled, {:.0} % bootstrap intervals over frames: phi (global) {}, contacts {}, phi (mean) {}, rattlers {}",
            100.0 * LEVEL,
            interval(&p.phi_global, 5),
            interval(&p.contacts, 3),
            interval(&p.phi_mean, 4),
            interval(&p.rattler_fraction, 4)
        );
    }
    out
}

/// The table of a packing's analysis.
pub fn packing_table(name: &str, format: &str, s: &PackingSummary) -> String {
    let mut out = String::new();
    let _ = match s.margin {
        Some(m) => writeln!(
            out,
            "{name} ({format}, finite): {} spheres, {} analysed, {} left out within {m} diameters of the edge",
            s.spheres, s.analysed, s.excluded
        ),
        None => writeln!(out, "{name} ({format}, periodic): {} spheres", s.spheres),
    };
    if let Some(phi) = s.phi_global {
        let _ = writeln!(out, "global volume fraction {phi:.6}");
    }
    out += &sizes_and_kinds(s);
    out += &packing_means(s);
    out += &packing_shape(s);
    out += &packing_jamming(s);
    out
}

/// The spheres' sizes, the kinds of cells, and each kind's means.
fn sizes_and_kinds(s: &PackingSummary) -> String {
    let mut out = String::new();
    let cells = cell_kind(s.cells);
    if let Some(z) = &s.sizes {
        let kinds = match z.distinct {
            1 => "one size".to_string(),
            k if k as usize <= MAX_KINDS => format!("{k} sizes"),
            _ => "continuous sizes".to_string(),
        };
        let _ = writeln!(
            out,
            "unequal spheres ({kinds}): diameters {:.4} to {:.4} of the mean, polydispersity {:.4}; local phi = v_i / V_i over {cells} cells; gaps relative to each pair's mean diameter",
            z.smallest, z.largest, z.polydispersity
        );
    } else if s.cells == CellKind::Laguerre {
        let _ = writeln!(
            out,
            "local phi over Laguerre cells (of equal spheres: the Voronoi cells)"
        );
    }
    if s.hidden > 0 {
        let _ = writeln!(
            out,
            "{} spheres have no Laguerre cell (hidden by larger ones) and are left out of the cell statistics",
            s.hidden
        );
    }
    for k in &s.species {
        let _ = writeln!(
            out,
            "spheres of size {:.4}: {} analysed, contacts {}, phi (mean) {}, rattlers {}, {cells} neighbours {}",
            k.size,
            k.analysed,
            show(&k.contacts, 3),
            show(&k.phi_mean, 4),
            show(&k.rattler_fraction, 4),
            show(&k.neighbours, 3)
        );
    }
    for p in &s.partial_rdf {
        if let Some((r, g)) = first_peak(&p.rdf) {
            let _ = writeln!(
                out,
                "g({:.4}, {:.4}): first peak {g:.2} at r = {r:.3} (contact at {:.4})",
                p.a,
                p.b,
                0.5 * (p.a + p.b)
            );
        }
    }
    out
}

/// Overlaps, and the means over all spheres with their intervals.
fn packing_means(s: &PackingSummary) -> String {
    let mut out = String::new();
    let cells = cell_kind(s.cells);
    let o = &s.overlaps;
    if o.pairs > 0 {
        let _ = writeln!(
            out,
            "overlapping pairs {}: deepest {:.3e}, mean {:.3e} of a diameter (counted as contacts)",
            o.pairs, o.largest, o.mean
        );
    }
    let _ = writeln!(
        out,
        "{:<14} {:>16} {:>16} {:>18} {:>18} {:>16} {:>16} {:>9}",
        "", "analysed", "contacts", "phi (mean)", "phi (ratio)", "Q4", "Q6", "unbounded"
    );
    let a = &s.all;
    let _ = writeln!(
        out,
        "{:<14} {:>16} {:>16} {:>18} {:>18} {:>16} {:>16} {:>9}",
        "all spheres",
        a.spheres.map_or(0.0, |e| e.count),
        show(&a.contacts, 3),
        show(&a.phi_mean, 4),
        show(&a.phi_ratio, 4),
        show(&a.q4, 4),
        show(&a.q6, 4),
        a.unbounded
    );
    let _ = writeln!(
        out,
        "{cells} neighbours {}; fcc-like {:.4}, hcp-like {:.4} ((Q4, Q6) within {} of the reference); contacts: gaps below {:e}; errors over spheres",
        show(&s.voronoi_neighbours, 3),
        s.crystalline.fcc,
        s.crystalline.hcp,
        s.crystalline.distance,
        s.contact_tol
    );
    if let Some(b) = s.bootstrap {
        let _ = writeln!(
            out,
            "{:.0} % bootstrap intervals ({} resamples over spheres): contacts {}, phi (mean) {}, phi (ratio) {}, Q4 {}, Q6 {}",
            100.0 * LEVEL,
            b.resamples,
            interval(&a.contacts, 3),
            interval(&a.phi_mean, 4),
            interval(&a.phi_ratio, 4),
            interval(&a.q4, 4),
            interval(&a.q6, 4)
        );
    }
    out
}

/// The jamming diagnostics at the contact tolerance and against it.
fn packing_jamming(s: &PackingSummary) -> String {
    let mut out = String::new();
    let a = &s.all;
    let j = &a.jamming;
    let _ = writeln!(
        out,
        "jamming at {:e}: rattlers {}, non-rattler contact number {}, locally jammed {} of non-rattlers; Maxwell: {} contacts for {} degrees of freedom ({})",
        s.contact_tol,
        show(&j.rattler_fraction, 4),
        show(&j.nonrattler_contacts, 3),
        show(&j.locally_jammed, 4),
        s.constraints,
        s.freedoms,
        if s.constraints >= s.freedoms { "not hypostatic" } else { "hypostatic: not jammed" }
    );
    let _ = writeln!(
        out,
        "balls of {BALL_SHELLS} shells around up to {BALL_CENTRES} non-rattlers, the rest held: {}",
        s.balls
    );
    let _ = writeln!(out, "contact number against the contact tolerance:");
    let _ = writeln!(
        out,
        "  {:>8} {:>16} {:>16} {:>16} {:>16}",
        "", "contacts", "non-rattlers", "rattlers", "locally jammed"
    );
    for p in &s.contact_curve {
        let _ = writeln!(
            out,
            "  {:>8.1e} {:>16} {:>16} {:>16} {:>16}",
            p.tolerance,
            show(&p.all, 3),
            show(&p.jamming.nonrattler_contacts, 3),
            show(&p.jamming.rattler_fraction, 4),
            show(&p.jamming.locally_jammed, 4)
        );
    }
    out
}

/// The cells' name.
fn cell_kind(kind: CellKind) -> &'static str {
    match kind {
        CellKind::Voronoi => "Voronoi",
        CellKind::Laguerre => "Laguerre",
    }
}

/// A packing's mean beta of both tensors and its k-Gamma law, as a line
/// (none for an analysis saved before they were measured).
fn packing_shape(s: &PackingSummary) -> String {
    let a = &s.all;
    if a.beta_surface.is_none() && a.k_gamma.is_none() {
        return String::new();
    }
    let law = match a.k_gamma {
        Some(f) => format!(
            "k = (<V> - V_min)^2 / Var V = {} {} (<V> {:.6} d^3, V_min {:.6} d^3)",
            show(&Some(f.k), 2),
            interval(&Some(f.k), 2),
            f.mean_volume,
            f.v_min
        ),
        None => "no k-Gamma law (unequal spheres)".into(),
    };
    format!(
        "cell shapes: mean beta (least / largest eigenvalue) of W1^{{0,2}} {}, of W0^{{2,0}} {}; {law}\n",
        show(&a.beta_surface, 4),
        show(&a.beta_volume, 4)
    )
}

/// The highest bin of g(r) and where it is: the first peak of a dense
/// packing (None when g is empty).
fn first_peak(rdf: &RadialDistribution) -> Option<(f64, f64)> {
    rdf.r
        .iter()
        .zip(&rdf.g)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(&r, &g)| (r, g))
}

/// The counting columns a method has: unbounded cells for all, spheres
/// left uncageable for cage, free surfaces too small to sample for the
/// sampled methods (cage and park).
fn counted(method: Method) -> (bool, bool) {
    (
        method == Method::Cage,
        matches!(method, Method::Cage | Method::Park),
    )
}

/// A row of the summary table; counts per cluster.
fn row(label: &str, s: &ShellSummary, method: Method, clusters: u64) -> String {
    let per_cluster = |n: u64| format!("{:.2}", n as f64 / clusters.max(1) as f64);
    let mut out = format!(
        "{label:<14} {:>16} {:>16} {:>18} {:>18} {:>16} {:>16} {:>10}",
        show(&s.spheres, 2),
        show(&s.contacts, 3),
        show(&s.phi_mean, 4),
        show(&s.phi_ratio, 4),
        show(&s.q4, 4),
        show(&s.q6, 4),
        per_cluster(s.unbounded),
    );
    let (uncageable, too_small) = counted(method);
    if uncageable {
        let _ = write!(out, " {:>10}", per_cluster(s.uncageable));
    }
    if too_small {
        let _ = write!(out, " {:>10}", per_cluster(s.too_small));
    }
    out
}

fn shell_label(shell: &str) -> String {
    match shell {
        "all" => "all reported shells".into(),
        "0" => "central".into(),
        k => format!("shell {k}"),
    }
}

/// The summary table: one row for all reported shells pooled (N, Phi) and
/// one per shell (Nc, Phi_c for the central sphere; N1, Phi_1; ...), then
/// the intervals, the cell shapes, the jamming diagnostics and (MCM) the
/// contact number against the tolerance.
pub fn summary_table(result: &EnsembleResult) -> String {
    let mut out = means_rows(result);
    out += &interval_rows(result);
    out += &notes(result);
    out += &shape_rows(&result.summary);
    out += &jamming_rows(result);
    if matches!(result.config.method, MethodConfig::Mcm(_)) {
        out += &curve_rows(result);
    }
    out
}

/// The bond-order columns' names: Q4, Q6 in 3D, psi4, psi6 in 2D.
fn order_names(dim: Dim) -> (&'static str, &'static str) {
    if dim == Dim::Three {
        ("Q4", "Q6")
    } else {
        ("psi4", "psi6")
    }
}

/// The pooled and per-shell rows whichever runs were kept, the ensemble
/// named in the header, and what the rows mean.
fn means_rows(result: &EnsembleResult) -> String {
    let c = &result.config;
    let s = &result.summary;
    let (q4, q6) = order_names(c.dim);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} clusters, {}D: {} clusters, seed {}, shells 0..{} reported ({} grown); {} spheres per cluster",
        c.method.kind().name(),
        c.dim,
        s.clusters,
        c.seed,
        c.shells - 1,
        c.shells,
        show(&s.spheres_per_cluster, 1),
    );
    let _ = write!(
        out,
        "{:<14} {:>16} {:>16} {:>18} {:>18} {:>16} {:>16} {:>10}",
        "", "spheres", "contacts", "phi (mean)", "phi (ratio)", q4, q6, "unbounded"
    );
    let (uncageable, too_small) = counted(c.method.kind());
    if uncageable {
        let _ = write!(out, " {:>10}", "uncageable");
    }
    if too_small {
        let _ = write!(out, " {:>10}", "too small");
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{}",
        row("N, Phi", &s.all, c.method.kind(), s.clusters)
    );
    for shell in &s.shells {
        let label = match shell.shell.as_str() {
            "0" => "Nc, Phi_c".to_string(),
            k => format!("N{k}, Phi_{k}"),
        };
        let _ = writeln!(out, "{}", row(&label, shell, c.method.kind(), s.clusters));
    }
    let _ = writeln!(
        out,
        "rows: N_k, Phi_k = contact number and local volume fraction of shell k (Nc, Phi_c: the central sphere; N, Phi: all reported shells); spheres: per cluster"
    );
    let _ = writeln!(
        out,
        "contacts: gaps below {:e}; phi (mean) = mean of v/V_i, phi (ratio) = n v / sum V_i, over bounded cells; {}: per cluster; errors are standard errors over clusters",
        contact_tol(c),
        match (uncageable, too_small) {
            (true, _) => "unbounded cells, spheres left uncageable, free surfaces too small to sample",
            (false, true) => "unbounded cells, free surfaces too small to sample",
            _ => "unbounded cells",
        }
    );
    out
}

/// The bootstrap intervals of the means, per shell and pooled.
fn interval_rows(result: &EnsembleResult) -> String {
    let s = &result.summary;
    let mut out = String::new();
    let Some(b) = s.bootstrap else {
        return out;
    };
    let _ = writeln!(
        out,
        "{:.0} % bootstrap intervals ({} resamples over clusters, seed {}): {:>18} {:>18} {:>18} {:>18}",
        100.0 * LEVEL,
        b.resamples,
        b.seed,
        "contacts",
        "phi (mean)",
        "phi (ratio)",
        order_names(result.config.dim).1
    );
    for shell in std::iter::once(&s.all).chain(&s.shells) {
        let _ = writeln!(
            out,
            "{:>57} {:>18} {:>18} {:>18} {:>18}",
            shell_label(&shell.shell),
            interval(&shell.contacts, 3),
            interval(&shell.phi_mean, 4),
            interval(&shell.phi_ratio, 4),
            interval(&shell.q6, 4)
        );
    }
    out
}

/// Mean beta of W1^{0,2} and W0^{2,0} and k of the k-Gamma law, per shell
/// and pooled (nothing for results saved before they were measured).
fn shape_rows(s: &Summary) -> String {
    let mut out = String::new();
    let shells = || std::iter::once(&s.all).chain(&s.shells);
    if shells().all(|x| x.beta_surface.is_none() && x.k_gamma.is_none()) {
        return out;
    }
    let _ = writeln!(
        out,
        "{:<57} {:>18} {:>18} {:>16} {:>18}",
        "cell shapes (beta = least / largest eigenvalue), k-Gamma:",
        "beta of W1^{0,2}",
        "beta of W0^{2,0}",
        "k",
        "k's interval"
    );
    let k = |x: &ShellSummary| x.k_gamma.map(|f| f.k);
    for shell in shells() {
        let _ = writeln!(
            out,
            "{:>57} {:>18} {:>18} {:>16} {:>18}",
            shell_label(&shell.shell),
            show(&shell.beta_surface, 4),
            show(&shell.beta_volume, 4),
            show(&k(shell), 2),
            interval(&k(shell), 2)
        );
    }
    if let Some(fit) = s.inner_k_gamma {
        let _ = writeln!(
            out,
            "{:>57} {:>18} {:>18} {:>16} {:>18}",
            "shells 0 and 1",
            "",
            "",
            show(&Some(fit.k), 2),
            interval(&Some(fit.k), 2)
        );
    }
    out
}

/// Spheres given up, and (MCM) the runs whose relaxation could not be
/// completed.
fn notes(result: &EnsembleResult) -> String {
    let (c, s) = (&result.config, &result.summary);
    let mut out = String::new();
    if s.unsettled > 0 {
        let _ = writeln!(
            out,
            "{} dropped spheres did not settle and were not kept",
            s.unsettled
        );
    }
    if let MethodConfig::Mcm(Mcm { params: m, .. }) = &c.method {
        let _ = writeln!(
            out,
            "protocol {}: {} of {} runs met a relaxation that could not be completed{}",
            serde_json::to_value(m.protocol)
                .map_or(String::new(), |v| v.as_str().unwrap_or("").to_string()),
            s.stuck,
            s.clusters,
            match m.protocol {
                Protocol::Paper | Protocol::PaperFire =>
                    " (their last contraction undone; the others stopped by the radius rule)",
                _ => " (undone, the step halved)",
            }
        );
    }
    out
}

/// Rattlers, non-rattler contacts and locally jammed spheres per shell;
/// Maxwell's count and the collective verdicts per cluster.
fn jamming_rows(result: &EnsembleResult) -> String {
    let (c, s) = (&result.config, &result.summary);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "jamming at {:e} (spheres beyond shell {} held): {:>16} {:>16} {:>16}",
        contact_tol(c),
        c.shells - 1,
        "rattlers",
        "non-rattler z",
        "locally jammed"
    );
    for shell in std::iter::once(&s.all).chain(&s.shells) {
        let j = &shell.jamming;
        let _ = writeln!(
            out,
            "{:>57} {:>16} {:>16} {:>16}",
            shell_label(&shell.shell),
            show(&j.rattler_fraction, 4),
            show(&j.nonrattler_contacts, 3),
            show(&j.locally_jammed, 4)
        );
    }
    let _ = writeln!(
        out,
        "Maxwell's count (contacts less degrees of freedom of the free spheres) {} per cluster; {} of {} clusters hypostatic; {} spheres loose inside the clusters",
        show(&s.excess, 1),
        s.hypostatic,
        s.clusters,
        s.loose
    );
    let _ = writeln!(
        out,
        "clusters (no set of non-rattlers can move, outer spheres held): {}",
        s.collective
    );
    out
}

/// The contact number against the contact tolerance, per shell and pooled.
fn curve_rows(result: &EnsembleResult) -> String {
    let s = &result.summary;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "contact number against the contact tolerance (shells fixed at {:e}; non-rattler z, rattlers and hypostatic clusters over all reported shells):",
        contact_tol(&result.config)
    );
    let _ = write!(
        out,
        "{:>10} {:>16} {:>16} {:>16} {:>11}",
        "tolerance", "all", "non-rattler z", "rattlers", "hypostatic"
    );
    for k in 0..s.shells.len() {
        let _ = write!(
            out,
            " {:>16}",
            if k == 0 {
                "central".to_string()
            } else {
                format!("shell {k}")
            }
        );
    }
    let _ = writeln!(out);
    for point in &s.contact_curve {
        let _ = write!(
            out,
            "{:>10.1e} {:>16} {:>16} {:>16} {:>11}",
            point.tolerance,
            show(&point.all, 3),
            show(&point.jamming.nonrattler_contacts, 3),
            show(&point.jamming.rattler_fraction, 4),
            point.hypostatic
        );
        for e in &point.shells {
            let _ = write!(out, " {:>16}", show(e, 3));
        }
        let _ = writeln!(out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::packing::analyse;
    use crate::ensemble::{cluster_record, default_config, result};
    use crate::lattice::Cubic;

    /// The ensemble's table names the method as the command line does and
    /// has a row of cell shapes per shell, pooled, and for shells 0 and 1.
    #[test]
    fn the_ensemble_table_names_the_method_and_shows_the_shapes() {
        let config = default_config(Method::DropRoll, Dim::Three, 3, Some(4));
        let records: Vec<_> = (0..4)
            .map(|j| cluster_record(&config, j).unwrap())
            .collect();
        let table = summary_table(&result(&config, &records, 20));
        assert!(
            table.starts_with("droproll clusters, 3D: 4 clusters"),
            "{table}"
        );
        let shapes: Vec<&str> = table
            .lines()
            .skip_while(|l| !l.starts_with("cell shapes"))
            .take(6)
            .collect();
        assert!(shapes[0].contains("beta of W1^{0,2}"), "{table}");
        for (line, label) in shapes[1..].iter().zip([
            "all reported shells",
            "central",
            "shell 1",
            "shell 2",
            "shells 0 and 1",
        ]) {
            assert_eq!(line.trim_start().split("  ").next(), Some(label), "{line}");
            assert!(line.contains(" ± "), "{line}");
        }
    }

    /// A lattice's cells are all alike: beta 1 and no spread of volumes.
    #[test]
    fn the_packing_table_shows_the_shapes() {
        let points = Cubic::BodyCentred.block(3, 2.0 / 3f64.sqrt());
        let s = analyse(&points, Some([6.0 / 3f64.sqrt(); 3]), 1e-9, 2.0, None).unwrap();
        let table = packing_table("bcc", "xyz", &s);
        let line = table
            .lines()
            .find(|l| l.starts_with("cell shapes"))
            .unwrap();
        assert!(
            line.contains("W1^{0,2} 1.0000 ± 0.0000, of W0^{2,0} 1.0000 ± 0.0000"),
            "{line}"
        );
    }
}
