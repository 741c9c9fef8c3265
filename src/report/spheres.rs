//! The per-sphere table of `analyze`: one row per sphere of the file, in
//! file order and the file's units (the analysis works with diameter 1).

use crate::analysis::packing::PerSphere;
use crate::geom::vector::Vec3;
use std::fmt::Write;

/// The columns, in order. `index` counts from 0 in file order; cell values
/// are empty (JSON: null) where no cell was computed or it is unbounded;
/// the flags are 0 or 1. `beta_surface` and `beta_volume` are the
/// anisotropy lambda_min / lambda_max of the cell's Minkowski tensors
/// W1^{0,2} and W0^{2,0}, whose eigenvalues, ascending, follow (in the
/// file's units: length^2 and length^5).
pub const COLUMNS: [&str; 24] = [
    "index",
    "x",
    "y",
    "z",
    "diameter",
    "volume",
    "phi_local",
    "contacts",
    "voronoi_neighbours",
    "q4",
    "q6",
    "q4_weighted",
    "q6_weighted",
    "rattler",
    "locally_jammed",
    "excluded",
    "beta_surface",
    "beta_volume",
    "surface_eigenvalue_1",
    "surface_eigenvalue_2",
    "surface_eigenvalue_3",
    "volume_eigenvalue_1",
    "volume_eigenvalue_2",
    "volume_eigenvalue_3",
];

/// One value of the table.
enum Value {
    Number(f64),
    Count(u64),
    Missing,
}

/// The row of sphere `i`: `file_positions` in the file's coordinates,
/// `d` the unit of length (the diameter, or the mean of unequal ones).
fn row(i: usize, file_positions: &[Vec3], d: f64, each: &PerSphere) -> [Value; 24] {
    use Value::*;
    let opt = |x: Option<f64>| x.map_or(Missing, Number);
    let flag = |b: bool| Count(b as u64);
    let p = file_positions[i];
    // Tables made before the shapes were measured have none.
    let at = |column: &[Option<[f64; 3]>], k: usize, unit: f64| {
        opt(column.get(i).copied().flatten().map(|e| e[k] * unit))
    };
    let beta = |column: &[Option<f64>]| opt(column.get(i).copied().flatten());
    let (d2, d5) = (d * d, d.powi(5));
    [
        Count(i as u64),
        Number(p[0]),
        Number(p[1]),
        Number(p[2]),
        Number(d * each.size[i]),
        opt(each.volume[i].map(|v| v * d * d * d)),
        opt(each.phi_local[i]),
        Count(each.contacts[i] as u64),
        each.voronoi_neighbours[i].map_or(Missing, |k| Count(k as u64)),
        opt(each.q4[i]),
        opt(each.q6[i]),
        opt(each.q4_weighted[i]),
        opt(each.q6_weighted[i]),
        flag(each.rattler[i]),
        flag(each.locally_jammed[i]),
        flag(each.excluded[i]),
        beta(&each.beta_surface),
        beta(&each.beta_volume),
        at(&each.surface_eigenvalues, 0, d2),
        at(&each.surface_eigenvalues, 1, d2),
        at(&each.surface_eigenvalues, 2, d2),
        at(&each.volume_eigenvalues, 0, d5),
        at(&each.volume_eigenvalues, 1, d5),
        at(&each.volume_eigenvalues, 2, d5),
    ]
}

/// The CSV header row, with a first column `frame` for trajectories.
pub fn per_sphere_header(with_frame: bool) -> String {
    let frame = if with_frame { "frame," } else { "" };
    format!("{frame}{}\n", COLUMNS.join(","))
}

/// The CSV rows of one frame (`frame` given for trajectories); numbers in
/// their shortest round-trip form.
pub fn per_sphere_rows(
    frame: Option<usize>,
    file_positions: &[Vec3],
    d: f64,
    each: &PerSphere,
) -> String {
    let mut out = String::new();
    for i in 0..file_positions.len() {
        if let Some(f) = frame {
            let _ = write!(out, "{f},");
        }
        for (k, v) in row(i, file_positions, d, each).iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            let _ = match v {
                Value::Number(x) => write!(out, "{x}"),
                Value::Count(c) => write!(out, "{c}"),
                Value::Missing => Ok(()),
            };
        }
        out.push('\n');
    }
    out
}

/// The same columns as a JSON object of arrays.
pub fn per_sphere_json(file_positions: &[Vec3], d: f64, each: &PerSphere) -> serde_json::Value {
    let mut columns: Vec<Vec<serde_json::Value>> = vec![Vec::new(); COLUMNS.len()];
    for i in 0..file_positions.len() {
        for (column, v) in columns.iter_mut().zip(row(i, file_positions, d, each)) {
            column.push(match v {
                Value::Number(x) => serde_json::json!(x),
                Value::Count(c) => serde_json::json!(c),
                Value::Missing => serde_json::Value::Null,
            });
        }
    }
    let object: serde_json::Map<String, serde_json::Value> = COLUMNS
        .iter()
        .zip(columns)
        .map(|(name, c)| (name.to_string(), serde_json::Value::Array(c)))
        .collect();
    serde_json::Value::Object(object)
}
