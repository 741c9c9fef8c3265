//! The output of `vorocage voronoi`: one row per point, as text or JSON,
//! formatted in parallel and streamed (a million cells never sit in memory
//! as text).

use crate::voronoi::CellRows;
use rayon::prelude::*;
use serde::Serialize;
use std::io::{self, Write};

/// Rows formatted per parallel task, and tasks per batch written at once.
const ROWS_PER_TASK: usize = 8192;
const TASKS_PER_BATCH: usize = 16;

/// What the cells were computed from, for the header and the JSON.
pub struct CellsSource<'a> {
    pub input: &'a str,
    pub dim: usize,
    /// The sides of the periodic box, if periodic.
    /// The sides of the periodic box (two in 2D), if periodic.
    pub periodic_box: Option<Vec<f64>>,
}

/// How the rows are written (also the values of `vorocage voronoi
/// --format`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CellsFormat {
    /// index volume neighbour-count
    Text,
    /// index volume neighbour-count neighbour... (the cross-check table)
    Table,
    /// per cell: volume, neighbours, facet areas
    Json,
    /// CSV with a header row: index,volume,neighbour_count,neighbours (the
    /// neighbours' indices separated by spaces; volume empty when unbounded)
    Csv,
}

/// Writes the cells of `rows` to `out`. Text: `index volume neighbours` per
/// line, `inf` for an unbounded cell; the table adds the neighbours' indices
/// after the count (the table every cross-checked program prints). JSON: the
/// source, then one cell object per line.
pub fn write_cells<R: CellRows + ?Sized>(
    out: &mut dyn Write,
    source: &CellsSource,
    rows: &R,
    format: CellsFormat,
) -> io::Result<()> {
    let n = rows.len();
    match format {
        CellsFormat::Text | CellsFormat::Table => {
            let what = if source.dim == 2 { "area" } else { "volume" };
            let geometry = match source.periodic_box.as_deref() {
                Some([a, b, c]) if a == b && b == c => format!("periodic cube of side {a}"),
                Some([a, b]) if a == b => format!("periodic square of side {a}"),
                Some(sides) => {
                    let sides: Vec<String> = sides.iter().map(|x| x.to_string()).collect();
                    format!("periodic box {}", sides.join(" x "))
                }
                None => "free boundary".to_string(),
            };
            writeln!(
                out,
                "# vorocage voronoi: {n} cells of {} ({}D, {geometry})\n# index {what} neighbours",
                source.input, source.dim
            )?;
        }
        CellsFormat::Csv => writeln!(out, "index,volume,neighbour_count,neighbours")?,
        CellsFormat::Json => {
            let head = serde_json::json!({
                "input": source.input,
                "dim": source.dim,
                "box": source.periodic_box,
            })
            .to_string();
            // The same object with "cells" appended as the last key.
            write!(out, "{},\"cells\":[", head.trim_end_matches('}'))?;
        }
    }
    let tasks = n.div_ceil(ROWS_PER_TASK);
    for batch in (0..tasks).collect::<Vec<_>>().chunks(TASKS_PER_BATCH) {
        let texts: Vec<String> = batch
            .par_iter()
            .map(|&t| {
                let rows_of_task = t * ROWS_PER_TASK..((t + 1) * ROWS_PER_TASK).min(n);
                let mut text = String::new();
                for i in rows_of_task {
                    format_row(&mut text, rows, i, format);
                }
                text
            })
            .collect();
        for text in texts {
            out.write_all(text.as_bytes())?;
        }
    }
    if format == CellsFormat::Json {
        writeln!(out, "\n]}}")?;
    }
    out.flush()
}

thread_local! {
    /// A row's neighbours before they are written (one buffer per thread).
    static NEIGHBOURS: std::cell::Cell<Vec<u32>> = const { std::cell::Cell::new(Vec::new()) };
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

fn format_row<R: CellRows + ?Sized>(text: &mut String, rows: &R, i: usize, format: CellsFormat) {
    match format {
        CellsFormat::Text | CellsFormat::Table | CellsFormat::Csv => {
            let csv = format == CellsFormat::Csv;
            let gap = if csv { ',' } else { ' ' };
            let mut neighbours = NEIGHBOURS.take();
            neighbours.clear();
            let volume = rows.row(i, &mut |j, _| neighbours.push(j));
            let mut int = itoa::Buffer::new();
            text.push_str(int.format(i));
            text.push(gap);
            match volume {
                // The shortest decimal that reads back as the same f64.
                Some(v) => text.push_str(zmij::Buffer::new().format(v)),
                None if csv => {}
                None => text.push_str("inf"),
            }
            text.push(gap);
            text.push_str(int.format(neighbours.len()));
            if format != CellsFormat::Text {
                for (k, &j) in neighbours.iter().enumerate() {
                    text.push(if csv && k == 0 { ',' } else { ' ' });
                    text.push_str(int.format(j));
                }
                if csv && neighbours.is_empty() {
                    text.push(',');
                }
            }
            text.push('\n');
            NEIGHBOURS.set(neighbours);
        }
        CellsFormat::Json => {
            let mut cell = CellJson {
                index: i,
                volume: None,
                neighbours: Vec::new(),
                areas: Vec::new(),
            };
            cell.volume = rows.row(i, &mut |j, area| {
                cell.neighbours.push(j);
                cell.areas.push(area.filter(|a| a.is_finite()));
            });
            if i > 0 {
                text.push(',');
            }
            text.push('\n');
            text.push_str(&serde_json::to_string(&cell).expect("cells serialise"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::voronoi::{Cell, Facet};

    fn two_cells() -> Vec<Cell> {
        vec![
            Cell {
                volume: Some(0.5),
                facets: vec![Facet {
                    neighbour: 1,
                    area: 2.0,
                }],
            },
            Cell {
                volume: None,
                facets: vec![Facet {
                    neighbour: 0,
                    area: f64::INFINITY,
                }],
            },
        ]
    }

    fn written(format: CellsFormat) -> String {
        let source = CellsSource {
            input: "in.txt",
            dim: 3,
            periodic_box: None,
        };
        let mut out = Vec::new();
        write_cells(&mut out, &source, &two_cells(), format).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn text_rows() {
        let text = written(CellsFormat::Table);
        let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(rows, ["0 0.5 1 1", "1 inf 1 0"]);
    }

    #[test]
    fn csv_rows_have_a_header() {
        let text = written(CellsFormat::Csv);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "index,volume,neighbour_count,neighbours",
                "0,0.5,1,1",
                "1,,1,0"
            ]
        );
    }

    #[test]
    fn json_parses_with_nulls_for_unbounded() {
        let doc: serde_json::Value = serde_json::from_str(&written(CellsFormat::Json)).unwrap();
        assert_eq!(doc["input"], "in.txt");
        assert_eq!(doc["box"], serde_json::Value::Null);
        let cells = doc["cells"].as_array().unwrap();
        assert_eq!(cells[0]["areas"][0], 2.0);
        assert_eq!(cells[1]["volume"], serde_json::Value::Null);
        assert_eq!(cells[1]["areas"][0], serde_json::Value::Null);
    }
}
