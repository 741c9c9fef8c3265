//! The output of `vorocage voronoi`: one row per point, as text or JSON.

use crate::voronoi::Cell;
use serde::Serialize;

/// What the cells were computed from, for the header and the JSON.
pub struct CellsSource<'a> {
    pub input: &'a str,
    pub dim: usize,
    pub periodic_box: Option<f64>,
}

/// `index volume neighbours` per line; `inf` for an unbounded cell. With
/// `lists`, the neighbours' indices follow the count (the table every
/// cross-checked program prints).
pub fn cells_text(source: &CellsSource, cells: &[Cell], lists: bool) -> String {
    let mut out = String::new();
    let what = if source.dim == 2 { "area" } else { "volume" };
    let geometry = match source.periodic_box {
        Some(l) => format!("periodic box of side {l}"),
        None => "free boundary".to_string(),
    };
    out.push_str(&format!(
        "# vorocage voronoi: {} cells of {} ({}D, {geometry})\n# index {what} neighbours\n",
        cells.len(),
        source.input,
        source.dim
    ));
    for (i, c) in cells.iter().enumerate() {
        let v = c.volume.map_or("inf".to_string(), |v| format!("{v:.17e}"));
        out.push_str(&format!("{i} {v} {}", c.facets.len()));
        if lists {
            for f in &c.facets {
                out.push_str(&format!(" {}", f.neighbour));
            }
        }
        out.push('\n');
    }
    out
}

#[derive(Serialize)]
struct CellsJson<'a> {
    input: &'a str,
    dim: usize,
    #[serde(rename = "box")]
    periodic_box: Option<f64>,
    cells: Vec<CellJson>,
}

#[derive(Serialize)]
struct CellJson {
    index: usize,
    /// Volume (area in 2D); null when unbounded.
    volume: Option<f64>,
    neighbours: Vec<u32>,
    /// Facet areas (edge lengths in 2D), in the order of `neighbours`; null
    /// for an unbounded facet.
    areas: Vec<Option<f64>>,
}

pub fn cells_json(source: &CellsSource, cells: &[Cell]) -> String {
    let doc = CellsJson {
        input: source.input,
        dim: source.dim,
        periodic_box: source.periodic_box,
        cells: cells
            .iter()
            .enumerate()
            .map(|(index, c)| CellJson {
                index,
                volume: c.volume,
                neighbours: c.facets.iter().map(|f| f.neighbour).collect(),
                areas: c
                    .facets
                    .iter()
                    .map(|f| f.area.is_finite().then_some(f.area))
                    .collect(),
            })
            .collect(),
    };
    serde_json::to_string_pretty(&doc).expect("cells serialise") + "\n"
}
