//! The output of `vorocage voronoi`: one row per point, as text or JSON,
//! formatted in parallel and streamed (a million cells never sit in memory
//! as text).

use crate::geom::predicates::Arithmetic;
use crate::geom::vector::Vec3;
use crate::geom::Dim;
use crate::report::tuning::{PREFETCH_ROWS, ROWS_PER_TASK, TASKS_PER_BATCH};
use crate::report::words::count;
use crate::voronoi::parts::{in_batches, parts_for, PartCells, Partition};
use crate::voronoi::periodic::PeriodicPartition;
use crate::voronoi::{CellRows, Keep, VoronoiError};
use rayon::prelude::*;
use serde::Serialize;
use std::io::{self, Write};

/// What the cells were computed from, for the header and the JSON.
pub struct CellsSource<'a> {
    pub input: &'a str,
    pub dim: Dim,
    /// The sides of the periodic box (two in 2D), if periodic.
    pub periodic_box: Option<Vec<f64>>,
    /// The periodic box's tilts (2D xy; 3D xy xz yz), if tilted.
    pub tilt: Option<Vec<f64>>,
    /// Laguerre cells of spheres of their own sizes, not Voronoi cells.
    pub laguerre: bool,
}

/// How the rows are written (also the values of `vorocage voronoi
/// --format`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

impl CellsFormat {
    /// What the cells must keep for this format: the text rows only count
    /// the neighbours (a sixth of the memory of the table's rows).
    pub fn keep(self) -> Keep {
        match self {
            CellsFormat::Text => Keep::Counts,
            CellsFormat::Table | CellsFormat::Csv => Keep::Neighbours,
            CellsFormat::Json => Keep::Areas,
        }
    }
}

/// Which rows a file holds, as its header says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowsOf {
    /// Every point, in input order.
    All,
    /// Every point, part by part (`voronoi --stream`): each row carries
    /// its index.
    Parts(usize),
    /// Block `index` (1-based) of `count` (`voronoi --block K/N`), in index
    /// order: `merge-cells` joins the blocks into the rows of all points.
    Block {
        index: usize,
        count: usize,
        rows: usize,
    },
}

/// Writes the cells of `rows` to `out`. Text:
/// `index volume neighbours` per line, `inf` for an unbounded cell; the
/// table adds the neighbours' indices after the count (the table every
/// cross-checked program prints). JSON: the source, then one cell object
/// per line.
pub fn write_cells<R: CellRows + ?Sized>(
    out: &mut dyn Write,
    source: &CellsSource,
    rows: &R,
    format: CellsFormat,
) -> io::Result<()> {
    let mut writer = CellsWriter::start(out, source, rows.len(), RowsOf::All, format)?;
    writer.rows(rows)?;
    writer.finish()
}

/// Writes cells as they come (a part at a time): the header, the rows of
/// each [`rows`](Self::rows) call, the end.
pub struct CellsWriter<'w> {
    out: &'w mut dyn Write,
    format: CellsFormat,
    written: usize,
}

impl<'w> CellsWriter<'w> {
    /// Writes the header of `n` cells in all (the rows of a block are fewer).
    pub fn start(
        out: &'w mut dyn Write,
        source: &CellsSource,
        n: usize,
        of: RowsOf,
        format: CellsFormat,
    ) -> io::Result<Self> {
        match format {
            CellsFormat::Text | CellsFormat::Table => {
                let what = if source.dim == Dim::Two {
                    "area"
                } else {
                    "volume"
                };
                let geometry = match source.periodic_box.as_deref() {
                    Some([a, b]) if source.tilt.is_some() => format!(
                        "periodic parallelogram spanned by ({a}, 0) and ({}, {b})",
                        source.tilt.as_ref().map_or(0.0, |t| t[0])
                    ),
                    Some([a, b, c]) if source.tilt.is_some() => {
                        let t = source.tilt.as_deref().unwrap_or(&[0.0; 3]);
                        format!(
                            "periodic triclinic box spanned by ({a}, 0, 0), ({}, {b}, 0) and ({}, {}, {c})",
                            t[0], t[1], t[2]
                        )
                    }
                    Some([a, b, c]) if a == b && b == c => format!("periodic cube of side {a}"),
                    Some([a, b]) if a == b => format!("periodic square of side {a}"),
                    Some(sides) => {
                        let sides: Vec<String> = sides.iter().map(|x| x.to_string()).collect();
                        format!("periodic box {}", sides.join(" x "))
                    }
                    None => "free boundary".to_string(),
                };
                let kind = if source.laguerre {
                    "Laguerre cell"
                } else {
                    "cell"
                };
                let cells = match of {
                    RowsOf::All | RowsOf::Parts(_) => count(n as u64, kind),
                    RowsOf::Block { index, count, rows } => {
                        format!("block {index} of {count}: {rows} of the {n} cells")
                    }
                };
                writeln!(
                    out,
                    "# vorocage voronoi: {cells} of {} ({}D, {geometry})",
                    source.input, source.dim
                )?;
                if source.laguerre {
                    writeln!(
                        out,
                        "# a sphere whose power cell is empty has volume 0 and no neighbours"
                    )?;
                }
                if let RowsOf::Parts(count) = of {
                    writeln!(
                        out,
                        "# rows part by part ({count} spatial parts), each part's in index order"
                    )?;
                }
                writeln!(out, "# index {what} neighbours")?;
            }
            CellsFormat::Csv => writeln!(out, "index,volume,neighbour_count,neighbours")?,
            CellsFormat::Json => {
                let mut head = serde_json::json!({
                    "input": source.input,
                    "dim": source.dim,
                    "box": source.periodic_box,
                });
                if let Some(t) = &source.tilt {
                    head["tilt"] = t.clone().into();
                }
                if source.laguerre {
                    head["kind"] = "laguerre".into();
                }
                let head = head.to_string();
                // The same object with "cells" appended as the last key.
                write!(out, "{},\"cells\":[", head.trim_end_matches('}'))?;
            }
        }
        Ok(CellsWriter {
            out,
            format,
            written: 0,
        })
    }

    /// Writes the rows of `rows`, formatted in parallel.
    pub fn rows<R: CellRows + ?Sized>(&mut self, rows: &R) -> io::Result<()> {
        let n = rows.len();
        let tasks = n.div_ceil(ROWS_PER_TASK);
        let (format, before) = (self.format, self.written);
        for batch in (0..tasks).collect::<Vec<_>>().chunks(TASKS_PER_BATCH) {
            let texts: Vec<String> = batch
                .par_iter()
                .map(|&t| {
                    let rows_of_task = t * ROWS_PER_TASK..((t + 1) * ROWS_PER_TASK).min(n);
                    let mut text = String::new();
                    for r in rows_of_task {
                        // A row's start some rows ahead, its facets fewer.
                        rows.prefetch(r + 2 * PREFETCH_ROWS, false);
                        rows.prefetch(r + PREFETCH_ROWS, true);
                        format_row(&mut text, rows, r, before + r == 0, format);
                    }
                    text
                })
                .collect();
            for text in texts {
                self.out.write_all(text.as_bytes())?;
            }
        }
        self.written += n;
        Ok(())
    }

    /// Writes the end and flushes.
    pub fn finish(self) -> io::Result<()> {
        if self.format == CellsFormat::Json {
            writeln!(self.out, "\n]}}")?;
        }
        self.out.flush()
    }
}

/// Which parts of a 3D point set to write ([`write_parts`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parts {
    /// All of them, in part order, as they finish ([`parts_for`] parts).
    Streamed,
    /// Only block `index` (1-based) of `count`.
    Block { index: usize, count: usize },
}

/// Why [`write_parts`] failed.
#[derive(Debug, thiserror::Error)]
pub enum PartsError {
    #[error(transparent)]
    Cells(#[from] VoronoiError),
    #[error(transparent)]
    Write(#[from] io::Error),
}

/// Writes the 3D cells of `points` (free, or in the periodic box `sides`)
/// part by part, as `which` says: memory is bounded by the parts being
/// computed, not by the whole set, and every cell is the one a single run
/// gives, to the last bit.
pub fn write_parts(
    out: &mut dyn Write,
    source: &CellsSource,
    points: Vec<Vec3>,
    sides: Option<[f64; 3]>,
    arithmetic: Arithmetic,
    format: CellsFormat,
    which: Parts,
) -> Result<(), PartsError> {
    let n = points.len();
    let keep = format.keep();
    let count = match which {
        Parts::Streamed => parts_for(n),
        Parts::Block { count, .. } => count,
    };
    match sides {
        Some(sides) => {
            let partition = PeriodicPartition::new(points, sides, count)?;
            write_each(out, source, n, format, which, partition.len(), |k| {
                partition.cells(k, arithmetic, keep).map(|p| p.cells)
            })
        }
        None => {
            let partition = Partition::new(&points, count)?;
            write_each(out, source, n, format, which, partition.len(), |k| {
                partition.cells(k, arithmetic, keep)
            })
        }
    }
}

/// Computes the parts `which` asks for (a thread's worth at a time when
/// streaming) and writes them.
fn write_each(
    out: &mut dyn Write,
    source: &CellsSource,
    n: usize,
    format: CellsFormat,
    which: Parts,
    parts: usize,
    cells: impl Fn(usize) -> Result<PartCells, VoronoiError> + Sync,
) -> Result<(), PartsError> {
    match which {
        Parts::Block { index, count } => {
            let rows = cells(index - 1)?;
            let of = RowsOf::Block {
                index,
                count,
                rows: rows.len(),
            };
            let mut writer = CellsWriter::start(out, source, n, of, format)?;
            writer.rows(&rows)?;
            Ok(writer.finish()?)
        }
        Parts::Streamed => {
            let mut writer = CellsWriter::start(out, source, n, RowsOf::Parts(parts), format)?;
            in_batches(parts, cells, |rows| {
                writer.rows(&rows).map_err(PartsError::from)
            })?;
            Ok(writer.finish()?)
        }
    }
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

/// Row `r` of `rows` (`first` of the file, for JSON's commas).
fn format_row<R: CellRows + ?Sized>(
    text: &mut String,
    rows: &R,
    r: usize,
    first: bool,
    format: CellsFormat,
) {
    let i = rows.index(r);
    match format {
        CellsFormat::Text | CellsFormat::Table | CellsFormat::Csv => {
            let csv = format == CellsFormat::Csv;
            let gap = if csv { ',' } else { ' ' };
            let mut neighbours = NEIGHBOURS.take();
            neighbours.clear();
            let (volume, count) = if format == CellsFormat::Text {
                rows.counted(r)
            } else {
                let volume = rows.row(r, &mut |j, _| neighbours.push(j));
                (volume, neighbours.len())
            };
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
            text.push_str(int.format(count));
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
            cell.volume = rows.row(r, &mut |j, area| {
                cell.neighbours.push(j);
                cell.areas.push(area.filter(|a| a.is_finite()));
            });
            if !first {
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
            dim: Dim::Three,
            periodic_box: None,
            tilt: None,
            laguerre: false,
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
