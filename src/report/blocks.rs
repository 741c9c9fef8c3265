//! Joins the blocks of `vorocage voronoi --block K/N` (text or table rows,
//! each block's in index order) into the rows of all points in input order:
//! the file one run without blocks writes, byte for byte, since every cell
//! is computed the same to the last bit in any block.

use crate::io::text::{CheckedLines, NotText, TextError};
use crate::report::words;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Why blocks could not be joined (files by path, lines from 1).
#[derive(Debug, thiserror::Error)]
pub enum BlockError {
    #[error("{}: {source}", path.display())]
    Read { path: PathBuf, source: io::Error },
    #[error("{}:{line}: {problem}", path.display())]
    NotText {
        path: PathBuf,
        line: usize,
        problem: NotText,
    },
    #[error("{}: ends before its {what}", path.display())]
    Truncated { path: PathBuf, what: &'static str },
    #[error("{}: line 1 ({}) is not the header of a block of `vorocage voronoi --block K/N` (text or table)", path.display(), crate::io::text::quote(header))]
    NotABlock { path: PathBuf, header: String },
    #[error("{} and {} are blocks of different runs ({} blocks of {} cells {} against {} blocks of {} cells {})", first.path.display(), other.path.display(), first.count, first.total, first.source, other.count, other.total, other.source)]
    OtherRun {
        first: Box<BlockHeader>,
        other: Box<BlockHeader>,
    },
    #[error("{} and {} are both block {index} of {count}", first.display(), second.display())]
    SameBlock {
        first: PathBuf,
        second: PathBuf,
        index: usize,
        count: usize,
    },
    #[error(
        "missing of the {count} blocks: {} (given: {})",
        list_missing(missing),
        list(given)
    )]
    Missing {
        count: usize,
        missing: Vec<usize>,
        given: Vec<usize>,
    },
    #[error("{} and {} hold rows of different formats (text and table)", first.display(), second.display())]
    MixedFiles { first: PathBuf, second: PathBuf },
    #[error("{}: line {line} ({}): {problem}", path.display(), crate::io::text::quote(text))]
    BadRow {
        path: PathBuf,
        line: usize,
        text: String,
        problem: RowProblem,
    },
    #[error("{}: line {line}: cell {index} again", path.display())]
    Repeated {
        path: PathBuf,
        line: usize,
        index: usize,
    },
    #[error("no block holds cell {expected} (the next is {next}, {} line {line})", path.display())]
    Gap {
        expected: usize,
        next: usize,
        path: PathBuf,
        line: usize,
    },
    #[error("{}: {read} rows, but its header says {rows}", path.display())]
    RowCount {
        path: PathBuf,
        read: usize,
        rows: usize,
    },
    #[error("the blocks hold {found} of the {total} cells")]
    CellCount { found: usize, total: usize },
    #[error("cannot write the joined cells: {0}")]
    Write(io::Error),
}

/// What is wrong with a row of a block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RowProblem {
    #[error("not a row of cells")]
    NotARow,
    #[error("rows out of index order")]
    OutOfOrder,
    #[error("rows of the text and the table format mixed")]
    MixedFormats,
}

/// The most missing blocks a message lists.
const MISSING_LISTED: usize = 20;

fn list(indices: &[usize]) -> String {
    let text: Vec<String> = indices.iter().map(|k| k.to_string()).collect();
    text.join(", ")
}

/// The missing blocks, "..." when there may be more than are listed.
fn list_missing(indices: &[usize]) -> String {
    let more = if indices.len() == MISSING_LISTED {
        ", ..."
    } else {
        ""
    };
    format!("{}{more}", list(indices))
}

/// What a block's header says.
#[derive(Clone, Debug)]
pub struct BlockHeader {
    pub path: PathBuf,
    pub index: usize,
    pub count: usize,
    pub rows: usize,
    pub total: usize,
    /// The header's end: "of {input} ({dim}D, {geometry})".
    pub source: String,
    pub columns: String,
}

/// One block file: what its header says, and its rows still to be read.
struct Block {
    header: BlockHeader,
    lines: CheckedLines<io::BufReader<std::fs::File>>,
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
pub fn merge_blocks(paths: &[PathBuf], out: &mut dyn Write) -> Result<(), BlockError> {
    let mut blocks = paths
        .iter()
        .map(|p| Block::open(p))
        .collect::<Result<Vec<Block>, BlockError>>()?;
    blocks.sort_by_key(|b| b.header.index);
    check_set(&blocks)?;
    let first = &blocks[0].header;
    let total = first.total;
    let cells = words::count(total as u64, "cell");
    writeln!(out, "# vorocage voronoi: {cells} {}", first.source).map_err(BlockError::Write)?;
    writeln!(out, "{}", first.columns).map_err(BlockError::Write)?;
    // The next row of every block, smallest index first.
    let mut heap = BinaryHeap::new();
    for (k, b) in blocks.iter_mut().enumerate() {
        if let Some((index, row)) = b.next_row()? {
            heap.push(Reverse((index, k, row)));
        }
    }
    let kinds: Vec<(bool, &PathBuf)> = blocks
        .iter()
        .filter_map(|b| b.table.map(|t| (t, &b.header.path)))
        .collect();
    if let Some(w) = kinds.windows(2).find(|w| w[0].0 != w[1].0) {
        return Err(BlockError::MixedFiles {
            first: w[0].1.clone(),
            second: w[1].1.clone(),
        });
    }
    let mut expected = 0;
    while let Some(Reverse((index, k, row))) = heap.pop() {
        let b = &blocks[k];
        if index != expected {
            let (path, line) = (b.header.path.clone(), b.line);
            return Err(if index < expected {
                BlockError::Repeated { path, line, index }
            } else {
                BlockError::Gap {
                    expected,
                    next: index,
                    path,
                    line,
                }
            });
        }
        out.write_all(row.as_bytes()).map_err(BlockError::Write)?;
        out.write_all(b"\n").map_err(BlockError::Write)?;
        expected += 1;
        if let Some((index, row)) = blocks[k].next_row()? {
            heap.push(Reverse((index, k, row)));
        }
    }
    for b in &blocks {
        if b.read != b.header.rows {
            return Err(BlockError::RowCount {
                path: b.header.path.clone(),
                read: b.read,
                rows: b.header.rows,
            });
        }
    }
    if expected != total {
        return Err(BlockError::CellCount {
            found: expected,
            total,
        });
    }
    out.flush().map_err(BlockError::Write)
}

/// That `blocks` (sorted by index) are those of one run, each once, and
/// none missing.
fn check_set(blocks: &[Block]) -> Result<(), BlockError> {
    let first = &blocks[0].header;
    let (count, total) = (first.count, first.total);
    for b in blocks {
        let h = &b.header;
        if (h.count, h.total, &h.source, &h.columns)
            != (count, total, &first.source, &first.columns)
        {
            return Err(BlockError::OtherRun {
                first: Box::new(first.clone()),
                other: Box::new(h.clone()),
            });
        }
    }
    for pair in blocks.windows(2) {
        if pair[0].header.index == pair[1].header.index {
            return Err(BlockError::SameBlock {
                first: pair[0].header.path.clone(),
                second: pair[1].header.path.clone(),
                index: pair[0].header.index,
                count,
            });
        }
    }
    let given: Vec<usize> = blocks.iter().map(|b| b.header.index).collect();
    // Listed up to a few (a header may claim any count): never more than
    // the given blocks and the list are looked at.
    let missing: Vec<usize> = (1..=count)
        .filter(|k| given.binary_search(k).is_err())
        .take(MISSING_LISTED)
        .collect();
    if !missing.is_empty() {
        return Err(BlockError::Missing {
            count,
            missing,
            given,
        });
    }
    Ok(())
}

fn text_error(path: &Path, e: TextError) -> BlockError {
    let path = path.to_path_buf();
    match e {
        TextError::Read(source) => BlockError::Read { path, source },
        TextError::NotText { line, problem } => BlockError::NotText {
            path,
            line,
            problem,
        },
    }
}

impl Block {
    fn open(path: &Path) -> Result<Block, BlockError> {
        let mut lines = CheckedLines::open(path).map_err(|e| text_error(path, e))?;
        let mut next = |what: &'static str| match lines.next() {
            Some(Ok(line)) => Ok(line),
            Some(Err(e)) => Err(text_error(path, e)),
            None => Err(BlockError::Truncated {
                path: path.to_path_buf(),
                what,
            }),
        };
        let head = next("header")?;
        let bad = || BlockError::NotABlock {
            path: path.to_path_buf(),
            header: head.clone(),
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
            header: BlockHeader {
                path: path.to_path_buf(),
                index: number(k)?,
                count: number(n)?,
                rows: number(m)?,
                total: number(t)?,
                source: source.to_string(),
                columns,
            },
            lines,
            line: 2,
            read: 0,
            last: None,
            table: None,
        })
    }

    /// The next row and its index, checked to follow the previous one and
    /// to have the fields of the block's first row.
    fn next_row(&mut self) -> Result<Option<(usize, String)>, BlockError> {
        let Some(line) = self.lines.next() else {
            return Ok(None);
        };
        self.line += 1;
        let line = line.map_err(|e| text_error(&self.header.path, e))?;
        let fields: Vec<&str> = line.split_ascii_whitespace().collect();
        let bad = |problem| BlockError::BadRow {
            path: self.header.path.clone(),
            line: self.line,
            text: line.clone(),
            problem,
        };
        let index: usize = fields
            .first()
            .and_then(|f| f.parse().ok())
            .ok_or_else(|| bad(RowProblem::NotARow))?;
        let count: usize = fields
            .get(2)
            .and_then(|f| f.parse().ok())
            .ok_or_else(|| bad(RowProblem::NotARow))?;
        if self.last.is_some_and(|last| index <= last) {
            return Err(bad(RowProblem::OutOfOrder));
        }
        self.last = Some(index);
        let table = fields.len() == 3 + count && count > 0;
        if !(fields.len() == 3 || table) {
            return Err(bad(RowProblem::NotARow));
        }
        match self.table {
            Some(t) if t != table && count > 0 => return Err(bad(RowProblem::MixedFormats)),
            _ => self.table = self.table.or((count > 0).then_some(table)),
        }
        self.read += 1;
        Ok(Some((index, line)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(dir: &Path, name: &str, k: usize, rows: &[&str], says: usize) -> PathBuf {
        let path = dir.join(name);
        let mut text = format!(
            "# vorocage voronoi: block {k} of 2: {says} of the 3 cells of x.txt (3D, free)\n# index volume neighbours\n"
        );
        for r in rows {
            text.push_str(r);
            text.push('\n');
        }
        std::fs::write(&path, text).unwrap();
        path
    }

    /// Two blocks interleave by index into the rows of one run; a row out
    /// of order, a header that miscounts, a cell no block holds and a
    /// stranger file are each refused by their variant.
    #[test]
    fn blocks_join_and_faults_are_told_by_variant() {
        let dir = std::env::temp_dir().join(format!("vorocage-blocks-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = block(&dir, "a.txt", 1, &["0 0.5 4", "2 0.25 4"], 2);
        let b = block(&dir, "b.txt", 2, &["1 0.75 4"], 1);
        let mut out = Vec::new();
        merge_blocks(&[b.clone(), a.clone()], &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "# vorocage voronoi: 3 cells of x.txt (3D, free)\n# index volume neighbours\n0 0.5 4\n1 0.75 4\n2 0.25 4\n"
        );
        let join = |paths: &[PathBuf]| merge_blocks(paths, &mut Vec::new()).unwrap_err();
        let disordered = block(&dir, "c.txt", 1, &["0 0.5 4", "0 0.25 4"], 2);
        assert!(matches!(
            join(&[disordered, b.clone()]),
            BlockError::BadRow {
                line: 4,
                problem: RowProblem::OutOfOrder,
                ..
            }
        ));
        let miscounted = block(&dir, "d.txt", 1, &["0 0.5 4", "2 0.25 4"], 3);
        assert!(matches!(
            join(&[miscounted, b.clone()]),
            BlockError::RowCount {
                read: 2,
                rows: 3,
                ..
            }
        ));
        let short = block(&dir, "e.txt", 1, &["0 0.5 4"], 1);
        assert!(matches!(
            join(&[short, b.clone()]),
            BlockError::CellCount { found: 2, total: 3 }
        ));
        let gap = block(&dir, "f.txt", 2, &["2 0.75 4"], 1);
        let first = block(&dir, "g.txt", 1, &["0 0.5 4"], 1);
        assert!(matches!(
            join(&[first, gap]),
            BlockError::Gap {
                expected: 1,
                next: 2,
                ..
            }
        ));
        let stranger = dir.join("h.txt");
        std::fs::write(&stranger, "0 0 0\n").unwrap();
        assert!(matches!(join(&[stranger, b]), BlockError::NotABlock { .. }));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
