//! Joins the blocks of `vorocage voronoi --block K/N` (text or table rows,
//! each block's in index order) into the rows of all points in input order:
//! the file one run without blocks writes, byte for byte, since every cell
//! is computed the same to the last bit in any block.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::{self, BufRead, Write};
use std::path::{Path, PathBuf};

/// One block file: what its header says, and its rows still to be read.
struct Block {
    path: PathBuf,
    index: usize,
    count: usize,
    rows: usize,
    total: usize,
    /// The header's end: "of {input} ({dim}D, {geometry})".
    source: String,
    columns: String,
    lines: io::Lines<io::BufReader<std::fs::File>>,
    /// Line number of the last line read.
    line: usize,
    read: usize,
    /// Index of the last row read.
    last: Option<usize>,
    /// Fields of a row: 3 for text, 3 + the count for the table.
    table: Option<bool>,
}

/// Writes the rows of the blocks `paths` in index order to `out`, with the
/// header of a run without blocks. Refused (nothing written) unless the
/// blocks are blocks 1..N of one N-block run of one input, each once; then
/// refused while writing (the caller's output is atomic) when a row is out
/// of order, a block holds another number of rows than its header says, or
/// an index is missing or repeated.
pub fn merge_blocks(paths: &[PathBuf], out: &mut dyn Write) -> Result<(), String> {
    let mut blocks = paths
        .iter()
        .map(|p| Block::open(p))
        .collect::<Result<Vec<Block>, String>>()?;
    blocks.sort_by_key(|b| b.index);
    let first = &blocks[0];
    let (count, total) = (first.count, first.total);
    for b in &blocks {
        if (b.count, b.total, &b.source, &b.columns)
            != (count, total, &first.source, &first.columns)
        {
            return Err(format!(
                "{} and {} are blocks of different runs ({} blocks of {} cells {} against {} blocks of {} cells {})",
                first.path.display(),
                b.path.display(),
                first.count,
                first.total,
                first.source,
                b.count,
                b.total,
                b.source
            ));
        }
    }
    for pair in blocks.windows(2) {
        if pair[0].index == pair[1].index {
            return Err(format!(
                "{} and {} are both block {} of {count}",
                pair[0].path.display(),
                pair[1].path.display(),
                pair[0].index
            ));
        }
    }
    let present: Vec<usize> = blocks.iter().map(|b| b.index).collect();
    let missing: Vec<String> = (1..=count)
        .filter(|k| !present.contains(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "missing of the {count} blocks: {} (given: {})",
            missing.join(", "),
            present
                .iter()
                .map(|k| k.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let io = |e: io::Error| format!("cannot write the joined cells: {e}");
    writeln!(out, "# vorocage voronoi: {total} cells {}", first.source).map_err(io)?;
    writeln!(out, "{}", first.columns).map_err(io)?;
    // The next row of every block, smallest index first.
    let mut heap = BinaryHeap::new();
    for (k, b) in blocks.iter_mut().enumerate() {
        if let Some((index, row)) = b.next_row()? {
            heap.push(Reverse((index, k, row)));
        }
    }
    let kinds: Vec<(bool, &PathBuf)> = blocks
        .iter()
        .filter_map(|b| b.table.map(|t| (t, &b.path)))
        .collect();
    if let Some(w) = kinds.windows(2).find(|w| w[0].0 != w[1].0) {
        return Err(format!(
            "{} and {} hold rows of different formats (text and table)",
            w[0].1.display(),
            w[1].1.display()
        ));
    }
    let mut expected = 0;
    while let Some(Reverse((index, k, row))) = heap.pop() {
        let b = &blocks[k];
        if index != expected {
            return Err(match index < expected {
                true => format!("{}: line {}: cell {index} again", b.path.display(), b.line),
                false => format!(
                    "no block holds cell {expected} (the next is {index}, {} line {})",
                    b.path.display(),
                    b.line
                ),
            });
        }
        out.write_all(row.as_bytes()).map_err(io)?;
        out.write_all(b"\n").map_err(io)?;
        expected += 1;
        if let Some((index, row)) = blocks[k].next_row()? {
            heap.push(Reverse((index, k, row)));
        }
    }
    for b in &blocks {
        if b.read != b.rows {
            return Err(format!(
                "{}: {} rows, but its header says {}",
                b.path.display(),
                b.read,
                b.rows
            ));
        }
    }
    if expected != total {
        return Err(format!("the blocks hold {expected} of the {total} cells"));
    }
    out.flush().map_err(io)
}

impl Block {
    fn open(path: &Path) -> Result<Block, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut lines = io::BufReader::new(file).lines();
        let mut next = |what: &str| -> Result<String, String> {
            match lines.next() {
                Some(Ok(line)) => Ok(line),
                Some(Err(e)) => Err(format!("{}: {e}", path.display())),
                None => Err(format!("{}: ends before its {what}", path.display())),
            }
        };
        let head = next("header")?;
        let bad = || {
            format!(
                "{}: line 1 ({head:?}) is not the header of a block of `vorocage voronoi --block K/N` (text or table)",
                path.display()
            )
        };
        // "# vorocage voronoi: block K of N: M of the T cells of ..."
        let rest = head
            .strip_prefix("# vorocage voronoi: block ")
            .ok_or_else(bad)?;
        let (k, rest) = rest.split_once(" of ").ok_or_else(bad)?;
        let (n, rest) = rest.split_once(": ").ok_or_else(bad)?;
        let (m, rest) = rest.split_once(" of the ").ok_or_else(bad)?;
        let (t, source) = rest.split_once(" cells ").ok_or_else(bad)?;
        let number = |x: &str| x.parse::<usize>().map_err(|_| bad());
        let columns = next("column line")?;
        Ok(Block {
            path: path.to_path_buf(),
            index: number(k)?,
            count: number(n)?,
            rows: number(m)?,
            total: number(t)?,
            source: source.to_string(),
            columns,
            lines,
            line: 2,
            read: 0,
            last: None,
            table: None,
        })
    }

    /// The next row and its index, checked to follow the previous one and
    /// to have the fields of the block's first row.
    fn next_row(&mut self) -> Result<Option<(usize, String)>, String> {
        let Some(line) = self.lines.next() else {
            return Ok(None);
        };
        self.line += 1;
        let line = line.map_err(|e| format!("{}: line {}: {e}", self.path.display(), self.line))?;
        let fields: Vec<&str> = line.split_ascii_whitespace().collect();
        let bad = |why: &str| {
            format!(
                "{}: line {} ({line:?}): {why}",
                self.path.display(),
                self.line
            )
        };
        let index: usize = fields
            .first()
            .and_then(|f| f.parse().ok())
            .ok_or_else(|| bad("not a row of cells"))?;
        let count: usize = fields
            .get(2)
            .and_then(|f| f.parse().ok())
            .ok_or_else(|| bad("not a row of cells"))?;
        if self.last.is_some_and(|last| index <= last) {
            return Err(bad("rows out of index order"));
        }
        self.last = Some(index);
        let table = fields.len() == 3 + count && count > 0;
        if !(fields.len() == 3 || table) {
            return Err(bad("not a row of cells"));
        }
        match self.table {
            Some(t) if t != table && count > 0 => {
                return Err(bad("rows of the text and the table format mixed"))
            }
            _ => self.table = self.table.or((count > 0).then_some(table)),
        }
        self.read += 1;
        Ok(Some((index, line)))
    }
}
