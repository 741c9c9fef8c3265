//! Point files: one point per line, whitespace-separated coordinates; `#`
//! starts a comment; blank lines are skipped.

use crate::io::text::{quote, NotText, TextCheck, TextError};
use crate::io::tuning::{PARSE_CHUNK, READ_BLOCK};
use rayon::prelude::*;
use std::path::Path;

/// What is wrong with a point file, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    #[error("{source_name}: cannot read: {message}")]
    Read {
        source_name: String,
        message: String,
    },
    #[error("{source_name}:{line}: {problem}")]
    NotText {
        source_name: String,
        line: usize,
        problem: NotText,
    },
    #[error("{source_name}:{line}: expected {expected} coordinates, found {found}: {text}")]
    WrongCount {
        source_name: String,
        line: usize,
        expected: usize,
        found: usize,
        text: String,
    },
    #[error("{source_name}:{line}: {word} is not a number: {text}")]
    NotANumber {
        source_name: String,
        line: usize,
        word: String,
        text: String,
    },
    #[error("{source_name}:{line}: coordinate {word} is not finite: {text}")]
    NotFinite {
        source_name: String,
        line: usize,
        word: String,
        text: String,
    },
    #[error("{source_name}: no points")]
    Empty { source_name: String },
}

/// Parses points of dimension `D` from `text`; `source_name` names the input
/// in errors. Large texts are parsed in parallel, in chunks of whole lines;
/// the first error in the file is the one reported.
pub fn parse_points<const D: usize>(
    text: &str,
    source_name: &str,
) -> Result<Vec<[f64; D]>, InputError> {
    parse_in_chunks(text, source_name, PARSE_CHUNK)
}

fn parse_in_chunks<const D: usize>(
    text: &str,
    source_name: &str,
    chunk_size: usize,
) -> Result<Vec<[f64; D]>, InputError> {
    let points = parse_from(text, source_name, chunk_size, 1)?;
    if points.is_empty() {
        return Err(InputError::Empty {
            source_name: source_name.to_string(),
        });
    }
    Ok(points)
}

/// The points of `text`, whose first line is line `first_line` of the
/// source, parsed in chunks in parallel.
fn parse_from<const D: usize>(
    text: &str,
    source_name: &str,
    chunk_size: usize,
    first_line: usize,
) -> Result<Vec<[f64; D]>, InputError> {
    let chunks = line_chunks(text, chunk_size);
    // The line number each chunk starts at.
    let mut first_lines: Vec<usize> = chunks
        .par_iter()
        .map(|c| c.bytes().filter(|&b| b == b'\n').count())
        .collect();
    let mut line = first_line;
    for count in &mut first_lines {
        (*count, line) = (line, line + *count);
    }
    let parsed: Vec<Result<Vec<[f64; D]>, InputError>> = chunks
        .par_iter()
        .zip(&first_lines)
        .map(|(chunk, &first)| parse_lines(chunk, first, source_name))
        .collect();
    let mut points = Vec::with_capacity(parsed.iter().flatten().map(Vec::len).sum());
    for chunk in parsed {
        points.extend(chunk?);
    }
    Ok(points)
}

/// `text` cut after a newline about every `size` bytes.
fn line_chunks(text: &str, size: usize) -> Vec<&str> {
    let mut chunks = Vec::new();
    let mut rest = text;
    while rest.len() > size {
        match rest[size..].find('\n') {
            Some(k) => {
                let (chunk, tail) = rest.split_at(size + k + 1);
                chunks.push(chunk);
                rest = tail;
            }
            None => break,
        }
    }
    chunks.push(rest);
    chunks
}

/// The points of whole lines, the first of them line `first_line`.
fn parse_lines<const D: usize>(
    text: &str,
    first_line: usize,
    source_name: &str,
) -> Result<Vec<[f64; D]>, InputError> {
    let mut points = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let line = first_line + k;
        let mut words = content.split_whitespace();
        let mut p = [0.0f64; D];
        let mut found = 0;
        for word in words.by_ref().take(D) {
            let x: f64 = word.parse().map_err(|_| InputError::NotANumber {
                source_name: source_name.to_string(),
                line,
                word: quote(word),
                text: quote(raw),
            })?;
            if !x.is_finite() {
                return Err(InputError::NotFinite {
                    source_name: source_name.to_string(),
                    line,
                    word: quote(word),
                    text: quote(raw),
                });
            }
            p[found] = x;
            found += 1;
        }
        found += words.count();
        if found != D {
            return Err(InputError::WrongCount {
                source_name: source_name.to_string(),
                line,
                expected: D,
                found,
                text: quote(raw),
            });
        }
        points.push(p);
    }
    Ok(points)
}

/// Reads and parses a point file.
pub fn read_points<const D: usize>(path: &Path) -> Result<Vec<[f64; D]>, InputError> {
    read_in_blocks(path, READ_BLOCK)
}

/// [`read_points`], `block` bytes of text read at a time.
fn read_in_blocks<const D: usize>(path: &Path, block: usize) -> Result<Vec<[f64; D]>, InputError> {
    use std::io::Read;
    let name = path.display().to_string();
    let failed = |e: std::io::Error| InputError::Read {
        source_name: name.clone(),
        message: e.to_string(),
    };
    let mut file = std::fs::File::open(path).map_err(failed)?;
    // A block of text at a time (cut after a newline), so that a file of
    // 1e8 points never sits in memory as text; each block is checked as it
    // comes, so that a binary file or one without lines is refused at once.
    let mut check = TextCheck::new(true, 1, 0);
    let mut points = Vec::new();
    let mut pending: Vec<u8> = Vec::new();
    let mut line = 1;
    loop {
        // Appended without zeroing a block first (a small file then costs
        // its own size, not a block).
        let start = pending.len();
        let got = (&mut file)
            .take(block as u64)
            .read_to_end(&mut pending)
            .map_err(failed)?;
        check
            .feed(&pending[start..])
            .map_err(|e| not_text(e, &name))?;
        let end = got == 0;
        let cut = match pending.iter().rposition(|&b| b == b'\n') {
            _ if end => pending.len(),
            Some(k) => k + 1,
            // One line longer than a block (and within the line limit the
            // check holds): read on.
            None => continue,
        };
        let text = std::str::from_utf8(&pending[..cut]).map_err(|_| InputError::Read {
            source_name: name.clone(),
            message: format!("not UTF-8 text (after line {line})"),
        })?;
        points.extend(parse_from(text, &name, PARSE_CHUNK, line)?);
        line += text.bytes().filter(|&b| b == b'\n').count();
        pending.drain(..cut);
        if end {
            break;
        }
    }
    if points.is_empty() {
        return Err(InputError::Empty { source_name: name });
    }
    Ok(points)
}

fn not_text(e: TextError, source_name: &str) -> InputError {
    match e {
        TextError::Read(e) => InputError::Read {
            source_name: source_name.to_string(),
            message: e.to_string(),
        },
        TextError::NotText { line, problem } => InputError::NotText {
            source_name: source_name.to_string(),
            line,
            problem,
        },
    }
}

/// The line number (from 1) and text of point `k` (from 0) of a point
/// file's text: found again when a message needs it, so that no line
/// numbers are kept for large inputs.
pub fn point_line(text: &str, k: usize) -> Option<(usize, &str)> {
    text.lines()
        .enumerate()
        .filter(|(_, raw)| !raw.split('#').next().unwrap_or("").trim().is_empty())
        .nth(k)
        .map(|(n, raw)| (n + 1, raw.trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_in_the_file() {
        use crate::delaunay::DelaunayError;
        use crate::voronoi::VoronoiError;
        let text = "# two\n1 2 3\n\n4 5 6 # b\n";
        assert_eq!(point_line(text, 1), Some((4, "4 5 6 # b")));
        let e = VoronoiError::Delaunay(DelaunayError::Duplicate {
            first: 0,
            second: 1,
            at: [28.0; 3],
        });
        let place = |i: usize| {
            let (line, text) = point_line(text, i).unwrap();
            format!("line {line} ({text:?})")
        };
        assert_eq!(
            e.explain(false, &place),
            "line 2 (\"1 2 3\") and line 4 (\"4 5 6 # b\") are the same point"
        );
    }

    #[test]
    fn comments_and_blank_lines() {
        let text = "# header\n1 2 3\n\n  4.5 -6 7e-1  # trailing\n";
        let p: Vec<[f64; 3]> = parse_points(text, "t").unwrap();
        assert_eq!(p, vec![[1.0, 2.0, 3.0], [4.5, -6.0, 0.7]]);
    }

    #[test]
    fn errors_name_line_and_text() {
        let e = parse_points::<3>("1 2 3\n1 2\n", "pts.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "pts.txt:2: expected 3 coordinates, found 2: \"1 2\""
        );
        let e = parse_points::<2>("1 2\n\n3 x\n", "p").unwrap_err();
        assert_eq!(e.to_string(), "p:3: \"x\" is not a number: \"3 x\"");
        let e = parse_points::<2>("1 nan\n", "p").unwrap_err();
        assert!(e
            .to_string()
            .starts_with("p:1: coordinate \"nan\" is not finite"));
        assert!(matches!(
            parse_points::<3>("# nothing\n", "p"),
            Err(InputError::Empty { .. })
        ));
    }

    #[test]
    fn chunks_keep_points_and_line_numbers() {
        let text: String = (0..50).map(|k| format!("{k} {}\n", 2 * k)).collect();
        let whole: Vec<[f64; 2]> = parse_in_chunks(&text, "p", 1 << 20).unwrap();
        for size in [1, 7, 30] {
            assert_eq!(parse_in_chunks::<2>(&text, "p", size).unwrap(), whole);
        }
        assert_eq!(whole[49], [49.0, 98.0]);
        let bad = format!("{text}1 2 3\n{text}x 1\n");
        let e = parse_in_chunks::<2>(&bad, "p", 7).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p:51: expected 2 coordinates, found 3: \"1 2 3\""
        );
    }

    /// A file read a few bytes at a time: lines cut by the blocks, a last
    /// line without newline, and an error's line number counted across
    /// blocks.
    #[test]
    fn blocks_keep_points_and_line_numbers() {
        let dir = std::env::temp_dir().join(format!("vorocage-points-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.txt");
        let text: String = (0..50).map(|k| format!("{k} {}\n", 2 * k)).collect();
        std::fs::write(&path, format!("{text}7 7")).unwrap();
        let whole: Vec<[f64; 2]> = parse_in_chunks(&format!("{text}7 7"), "p", 1 << 20).unwrap();
        for block in [1, 5, 64, 1 << 20] {
            assert_eq!(read_in_blocks::<2>(&path, block).unwrap(), whole);
        }
        std::fs::write(&path, format!("{text}1 2 3\n")).unwrap();
        let e = read_in_blocks::<2>(&path, 9).unwrap_err().to_string();
        assert!(
            e.ends_with(":51: expected 2 coordinates, found 3: \"1 2 3\""),
            "{e}"
        );
        std::fs::write(&path, "# nothing\n").unwrap();
        assert!(matches!(
            read_in_blocks::<2>(&path, 4),
            Err(InputError::Empty { .. })
        ));
    }
}
