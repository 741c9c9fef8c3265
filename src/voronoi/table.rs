//! Every cell of a triangulation in flat arrays: what `vorocage voronoi`
//! writes, held in about a fifth of the memory of one [`Cell`] per point
//! (no per-cell allocation, facet areas only when asked for).

use super::cells::{Cell, Facet, Scratch, StarSummary, Voronoi3};
use super::packed::Packed;
use super::sweep::Sweep;
use crate::delaunay::mesh::prefetch;
use crate::voronoi::tuning::{PIECE, STARS_BELOW};
use rayon::prelude::*;

/// What a table of cells keeps besides the volumes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keep {
    /// How many neighbours each cell has (its rows list none).
    Counts,
    /// The neighbours.
    Neighbours,
    /// The neighbours and the facets' areas.
    Areas,
}

/// Cells of a run of vertices, in the order they were computed.
pub(crate) struct Piece {
    /// The point each cell belongs to.
    points: Vec<u32>,
    /// Volume per cell; infinite when the cell is unbounded.
    volumes: Vec<f64>,
    /// Facets of cell k are `starts[k]..starts[k + 1]`.
    starts: Vec<u32>,
    /// Empty when only counts are kept.
    neighbours: Packed,
    /// Empty unless areas were asked for.
    areas: Vec<f64>,
}

/// The cells of all vertices of a triangulation.
pub struct CellTable {
    pieces: Vec<Piece>,
    /// Per point: its piece and its position in it.
    at: Vec<(u32, u32)>,
    keep: Keep,
}

/// The cells of the vertices `which` of `voronoi`'s triangulation, named
/// as `voronoi` names them: from one pass over its cells ([`Sweep`], the
/// extents of their spheres with `spheres`), or for a few vertices (the
/// cells a part computes again) star by star ([`Voronoi3::visit`], the same
/// cells to the bit). Pieces of them are made in parallel, in the order of
/// `which`, which should keep neighbours close (vertices numbered along a
/// Hilbert curve in index order). `reject(i, summary, scratch)` may refuse
/// a cell (see [`Voronoi3::spheres_around`]): the cell is left out, and
/// its vertex returned with the refusal.
pub(crate) fn pieces<F: Send>(
    voronoi: &Voronoi3,
    which: &[u32],
    keep: Keep,
    spheres: bool,
    reject: impl Fn(u32, &StarSummary, &mut Scratch) -> Option<F> + Sync,
) -> (Vec<Piece>, Vec<(u32, F)>) {
    let n = voronoi.triangulation().points().len();
    let sweep = (which.len() * STARS_BELOW >= n).then(|| {
        let mut wanted = vec![false; n];
        for &i in which {
            wanted[i as usize] = true;
        }
        Sweep::new(voronoi, &wanted, spheres)
    });
    let scratches = Scratch::per_thread();
    let done: Vec<(Piece, Vec<(u32, F)>)> = which
        .par_chunks(PIECE)
        .map(|chunk| {
            let scratch: &mut Scratch = &mut Scratch::of_thread(&scratches);
            let mut piece = Piece {
                points: Vec::with_capacity(chunk.len()),
                volumes: Vec::with_capacity(chunk.len()),
                starts: Vec::with_capacity(chunk.len() + 1),
                neighbours: Packed::default(),
                areas: Vec::with_capacity(match keep {
                    Keep::Areas => 17 * chunk.len(),
                    _ => 0,
                }),
            };
            // Random points have 15.5 neighbours on average: room for 17
            // avoids regrowing (and the heap holes regrowth leaves).
            let mut neighbours = Vec::with_capacity(match keep {
                Keep::Counts => 0,
                _ => 17 * chunk.len(),
            });
            // Facets so far, kept or only counted.
            let mut facets = 0;
            let mut left = Vec::new();
            // The current cell's facet areas.
            let mut areas = Vec::new();
            piece.starts.push(0);
            for &i in chunk {
                let start = neighbours.len();
                areas.clear();
                let mut count = 0;
                let on_facet = |j, area| {
                    count += 1;
                    if keep != Keep::Counts {
                        neighbours.push(j);
                    }
                    if keep == Keep::Areas {
                        areas.push(area);
                    }
                };
                let summary = match &sweep {
                    Some(sweep) => sweep.visit(i, scratch, on_facet),
                    None => voronoi.visit(i, scratch, on_facet),
                };
                if let Some(why) = reject(i, &summary, scratch) {
                    neighbours.truncate(start);
                    left.push((i, why));
                    continue;
                }
                if keep == Keep::Areas {
                    piece.areas.extend(&areas);
                }
                facets += count;
                piece.points.push(voronoi.name(i));
                piece.volumes.push(summary.volume.unwrap_or(f64::INFINITY));
                piece.starts.push(facets);
            }
            piece.neighbours = Packed::new(&neighbours);
            piece.areas.shrink_to_fit();
            (piece, left)
        })
        .collect();
    let mut all_left = Vec::new();
    let pieces = done
        .into_iter()
        .map(|(piece, left)| {
            all_left.extend(left);
            piece
        })
        .collect();
    (pieces, all_left)
}

impl Piece {
    /// Asks for cell `k`'s volume and start, or with `facets` its
    /// neighbours (see [`CellRows::prefetch`]).
    pub(crate) fn prefetch(&self, k: usize, facets: bool) {
        if k >= self.volumes.len() {
            return;
        }
        if !facets {
            prefetch(&self.volumes[k]);
            prefetch(&self.starts[k]);
        } else if let Some(first) = self.neighbours.at(self.starts[k] as usize) {
            prefetch(first);
        }
    }

    /// The points whose cells this piece holds, in its order.
    pub(crate) fn points(&self) -> &[u32] {
        &self.points
    }

    /// Volume of cell `k` of the piece (`None` when unbounded); calls
    /// `facet(neighbour, area)` per kept facet, areas when kept.
    pub(crate) fn row(
        &self,
        k: usize,
        keep: Keep,
        facet: &mut dyn FnMut(u32, Option<f64>),
    ) -> Option<f64> {
        if keep != Keep::Counts {
            for f in self.starts[k] as usize..self.starts[k + 1] as usize {
                facet(
                    self.neighbours.get(f),
                    (keep == Keep::Areas).then(|| self.areas[f]),
                );
            }
        }
        self.volume(k)
    }

    /// Volume (`None` when unbounded) and neighbour count of cell `k`.
    pub(crate) fn counted(&self, k: usize) -> (Option<f64>, usize) {
        (
            self.volume(k),
            (self.starts[k + 1] - self.starts[k]) as usize,
        )
    }

    fn volume(&self, k: usize) -> Option<f64> {
        let volume = self.volumes[k];
        volume.is_finite().then_some(volume)
    }
}

impl CellTable {
    /// All cells of `voronoi`'s triangulation, in parallel, keeping what
    /// `keep` says. The cells are exactly those of [`Voronoi3::cell`].
    pub fn new(voronoi: &Voronoi3, keep: Keep) -> CellTable {
        let dt = voronoi.triangulation();
        let n = dt.points().len();
        let all: Vec<u32> = (0..n as u32).collect();
        let (pieces, _) = pieces(voronoi, &all, keep, false, |_, _, _| None::<()>);
        CellTable::from_pieces(n, pieces, keep)
    }

    /// The table of `n` points whose cells are all in `pieces`, once each.
    pub(crate) fn from_pieces(n: usize, pieces: Vec<Piece>, keep: Keep) -> CellTable {
        let mut at = vec![(u32::MAX, 0); n];
        for (p, piece) in pieces.iter().enumerate() {
            for (k, &i) in piece.points.iter().enumerate() {
                assert_eq!(at[i as usize].0, u32::MAX, "point {i} has two cells");
                at[i as usize] = (p as u32, k as u32);
            }
        }
        assert!(at.iter().all(|a| a.0 != u32::MAX), "a point has no cell");
        CellTable { pieces, at, keep }
    }

    /// The cells one by one (facet areas infinite when the table holds
    /// none).
    pub fn to_cells(&self) -> Vec<Cell> {
        (0..self.len())
            .map(|i| {
                let mut facets = Vec::new();
                let volume = self.row(i, &mut |neighbour, area| {
                    facets.push(Facet {
                        neighbour,
                        area: area.unwrap_or(f64::INFINITY),
                    })
                });
                Cell { volume, facets }
            })
            .collect()
    }

    pub fn len(&self) -> usize {
        self.at.len()
    }

    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    fn piece_of(&self, i: usize) -> (&Piece, usize) {
        let (p, k) = self.at[i];
        (&self.pieces[p as usize], k as usize)
    }
}

/// Rows of cells as the writers see them: a [`CellTable`] or [`Cell`]s (2D
/// and periodic cells).
pub trait CellRows: Sync {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The index of the point of row `row` (the row itself unless the rows
    /// hold a subset, as a block does).
    fn index(&self, row: usize) -> usize {
        row
    }
    /// Volume (`None` when unbounded) of cell `i`; calls `facet(neighbour,
    /// area)` for each facet, the area `None` when the rows hold none (and
    /// no facet when they keep only counts).
    fn row(&self, i: usize, facet: &mut dyn FnMut(u32, Option<f64>)) -> Option<f64>;
    /// A hint that row `i` is read soon: rows in index order lie scattered
    /// over the pieces (computed in space order), and asking for their
    /// memory ahead overlaps the misses. `facets` asks for the facets
    /// instead of the volume and start (they are found through the start,
    /// which should have been asked for some rows before).
    fn prefetch(&self, _i: usize, _facets: bool) {}
    /// Volume and neighbour count of cell `i`, whatever the rows keep.
    fn counted(&self, i: usize) -> (Option<f64>, usize) {
        let mut count = 0;
        let volume = self.row(i, &mut |_, _| count += 1);
        (volume, count)
    }
}

impl CellRows for CellTable {
    fn len(&self) -> usize {
        self.at.len()
    }

    fn row(&self, i: usize, facet: &mut dyn FnMut(u32, Option<f64>)) -> Option<f64> {
        let (piece, k) = self.piece_of(i);
        piece.row(k, self.keep, facet)
    }

    fn prefetch(&self, i: usize, facets: bool) {
        if let Some(&(p, k)) = self.at.get(i) {
            self.pieces[p as usize].prefetch(k as usize, facets);
        }
    }

    fn counted(&self, i: usize) -> (Option<f64>, usize) {
        let (piece, k) = self.piece_of(i);
        piece.counted(k)
    }
}

impl CellRows for Vec<Cell> {
    fn len(&self) -> usize {
        Vec::len(self)
    }

    fn row(&self, i: usize, facet: &mut dyn FnMut(u32, Option<f64>)) -> Option<f64> {
        for f in &self[i].facets {
            facet(f.neighbour, Some(f.area));
        }
        self[i].volume
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::Delaunay3;
    use crate::geom::vector::{norm2, sub};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn table_holds_the_same_cells() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        // More than one piece, and a lattice block with zero-area facets.
        let mut points: Vec<[f64; 3]> = (0..2 * PIECE + 17)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect();
        for i in 0..4 {
            for j in 0..4 {
                for k in 0..4 {
                    points.push([2.0 + i as f64, j as f64, k as f64]);
                }
            }
        }
        let dt = Delaunay3::new(points).unwrap();
        let voronoi = Voronoi3::new(&dt);
        let all: Vec<u32> = (0..dt.points().len() as u32).collect();
        let cells = voronoi.cells(&all);
        for keep in [Keep::Counts, Keep::Neighbours, Keep::Areas] {
            let table = CellTable::new(&voronoi, keep);
            assert_eq!(table.len(), cells.len());
            for (i, cell) in cells.iter().enumerate() {
                assert_eq!(table.counted(i), (cell.volume, cell.facets.len()));
                let mut facets: Vec<(u32, Option<f64>)> = cell
                    .facets
                    .iter()
                    .map(|f| (f.neighbour, (keep == Keep::Areas).then_some(f.area)))
                    .collect();
                if keep == Keep::Counts {
                    facets.clear();
                }
                let mut listed = Vec::new();
                assert_eq!(
                    table.row(i, &mut |j, area| listed.push((j, area))),
                    cell.volume
                );
                assert_eq!(listed, facets);
            }
        }
        // Back to cells, and small facets counted as zero as periodic cells
        // with rounded images do.
        assert_eq!(CellTable::new(&voronoi, Keep::Areas).to_cells(), cells);
        let relative = 0.05;
        let coarse = CellTable::new(&Voronoi3::new(&dt).zero_below(relative), Keep::Areas);
        let filtered: Vec<Cell> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let mut c = c.clone();
                let pi = dt.point(i as u32);
                let height = |f: &Facet| norm2(&sub(dt.point(f.neighbour), pi)).sqrt();
                c.facets
                    .retain(|f| f.area > relative * height(f) * height(f));
                // The volume of what is left, summed as the walk sums it.
                let volume = c
                    .facets
                    .iter()
                    .fold(0.0, |v, f| v + f.area * height(f) / 6.0);
                c.volume = c.volume.map(|_| volume);
                c
            })
            .collect();
        let table = coarse;
        assert_eq!(table.to_cells(), filtered);
    }
}
