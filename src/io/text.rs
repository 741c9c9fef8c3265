//! Text as the readers take it. A file that is not text of the expected
//! kind is refused at its first block, not after it has been read whole:
//! a NUL byte (binary data) or a line longer than any format here writes
//! ([`MAX_LINE`]). Quotes of the input in messages are cut to
//! [`QUOTE_CHARS`] characters, so that a message stays a line.

use crate::io::tuning::{MAX_LINE, QUOTE_CHARS, TEXT_BLOCK};
use std::io::{BufRead, Read};
use std::path::Path;

/// Why bytes are not text of a line-oriented format.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum NotText {
    #[error("binary data (NUL byte at offset {offset})")]
    Binary { offset: u64 },
    #[error("a line longer than {limit} bytes (the longest a text format here has is far shorter)", limit = MAX_LINE)]
    LineTooLong,
    #[error("not UTF-8 text")]
    NotUtf8,
}

/// A fault in a text file: what, and on which line (from 1).
#[derive(Debug, thiserror::Error)]
pub enum TextError {
    #[error("cannot read: {0}")]
    Read(#[from] std::io::Error),
    #[error("{problem}")]
    NotText { line: usize, problem: NotText },
}

impl TextError {
    /// The line to blame, when one is.
    pub fn line(&self) -> Option<usize> {
        match self {
            TextError::Read(_) => None,
            TextError::NotText { line, .. } => Some(*line),
        }
    }
}

/// Checks bytes read in order: no NUL, and (when `limit_lines`) no line
/// longer than [`MAX_LINE`]. It carries the line count and the length of
/// the line still open from one block to the next.
#[derive(Clone, Debug)]
pub struct TextCheck {
    limit_lines: bool,
    /// Lines finished so far, and bytes consumed.
    lines: usize,
    offset: u64,
    open_line: usize,
}

impl TextCheck {
    /// A check starting at line `first_line` (from 1) and byte `offset`.
    pub fn new(limit_lines: bool, first_line: usize, offset: u64) -> TextCheck {
        TextCheck {
            limit_lines,
            lines: first_line - 1,
            offset,
            open_line: 0,
        }
    }

    /// Checks the next bytes; the error names the line of the fault.
    pub fn feed(&mut self, bytes: &[u8]) -> Result<(), TextError> {
        let fault = |lines: usize, problem| TextError::NotText {
            line: lines + 1,
            problem,
        };
        if let Some(k) = bytes.iter().position(|&b| b == 0) {
            let before = bytes[..k].iter().filter(|&&b| b == b'\n').count();
            let offset = self.offset + k as u64;
            return Err(fault(self.lines + before, NotText::Binary { offset }));
        }
        for piece in bytes.split_inclusive(|&b| b == b'\n') {
            self.open_line += piece.len();
            if self.limit_lines && self.open_line > MAX_LINE + 1 {
                return Err(fault(self.lines, NotText::LineTooLong));
            }
            if piece.ends_with(b"\n") {
                self.lines += 1;
                self.open_line = 0;
            }
        }
        self.offset += bytes.len() as u64;
        Ok(())
    }
}

/// Reads a whole text file, checked as it is read ([`TextCheck`]), so that
/// a binary or line-less file is refused after its first block. Lines are
/// not limited when the file starts with `{` (JSON, which may be one line).
pub fn read_text(path: &Path) -> Result<String, TextError> {
    let mut file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    let mut check: Option<TextCheck> = None;
    loop {
        let start = bytes.len();
        let got = (&mut file)
            .take(TEXT_BLOCK as u64)
            .read_to_end(&mut bytes)?;
        if got == 0 {
            break;
        }
        let check = check.get_or_insert_with(|| {
            let json = bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{');
            TextCheck::new(!json, 1, 0)
        });
        check.feed(&bytes[start..])?;
    }
    String::from_utf8(bytes).map_err(|e| {
        let before = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        TextError::NotText {
            line: 1 + before.iter().filter(|&&b| b == b'\n').count(),
            problem: NotText::NotUtf8,
        }
    })
}

/// The lines of a text file read one at a time, each checked as
/// [`read_text`] checks (never more than [`MAX_LINE`] bytes held), without
/// their line ends.
pub struct CheckedLines<R> {
    reader: R,
    check: TextCheck,
    line: usize,
}

impl CheckedLines<std::io::BufReader<std::fs::File>> {
    pub fn open(path: &Path) -> Result<Self, TextError> {
        Ok(CheckedLines {
            reader: std::io::BufReader::new(std::fs::File::open(path)?),
            check: TextCheck::new(true, 1, 0),
            line: 0,
        })
    }
}

impl<R: std::io::BufRead> Iterator for CheckedLines<R> {
    type Item = Result<String, TextError>;
    fn next(&mut self) -> Option<Self::Item> {
        let mut bytes = Vec::new();
        let next = (&mut self.reader)
            .take(MAX_LINE as u64 + 2)
            .read_until(b'\n', &mut bytes);
        match next {
            Err(e) => return Some(Err(e.into())),
            Ok(0) => return None,
            Ok(_) => {}
        }
        self.line += 1;
        if let Err(e) = self.check.feed(&bytes) {
            return Some(Err(e));
        }
        let line = self.line;
        Some(
            String::from_utf8(bytes)
                .map(|t| t.trim_end_matches(['\n', '\r']).to_string())
                .map_err(|_| TextError::NotText {
                    line,
                    problem: NotText::NotUtf8,
                }),
        )
    }
}

/// The first `count` lines of a text file (fewer when it has fewer),
/// reading no more than they need ([`CheckedLines`]).
pub fn head_lines(path: &Path, count: usize) -> Result<Vec<String>, TextError> {
    CheckedLines::open(path)?.take(count).collect()
}

/// `text` as a message quotes it: whole when short, else its first
/// [`QUOTE_CHARS`] characters and how long it was.
pub fn quote(text: &str) -> String {
    match text.char_indices().nth(QUOTE_CHARS) {
        None => format!("{text:?}"),
        Some((cut, _)) => format!("{:?}... ({} bytes)", &text[..cut], text.len()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_and_long_lines_are_named_where_they_are() {
        let mut c = TextCheck::new(true, 1, 0);
        c.feed(b"1 2 3\n4 5").unwrap();
        let e = c.feed(b" 6\n7 \0 9\n").unwrap_err();
        assert_eq!(e.line(), Some(3));
        assert_eq!(e.to_string(), "binary data (NUL byte at offset 14)");
        let mut c = TextCheck::new(true, 10, 0);
        let long = vec![b'7'; MAX_LINE / 2];
        c.feed(b"x\n").unwrap();
        c.feed(&long).unwrap();
        let e = c.feed(&long).map(|_| c.feed(b"77")).unwrap().unwrap_err();
        assert_eq!(e.line(), Some(11));
        assert!(matches!(
            e,
            TextError::NotText {
                problem: NotText::LineTooLong,
                ..
            }
        ));
        // A line of exactly the limit, and JSON on one long line, pass.
        let mut c = TextCheck::new(true, 1, 0);
        c.feed(&vec![b'7'; MAX_LINE]).unwrap();
        c.feed(b"\n").unwrap();
        TextCheck::new(false, 1, 0)
            .feed(&vec![b'7'; 2 * MAX_LINE])
            .unwrap();
    }

    #[test]
    fn quotes_are_cut() {
        assert_eq!(quote("1 2 x"), "\"1 2 x\"");
        let long = "é".repeat(200);
        let q = quote(&long);
        assert!(q.starts_with(&format!("\"{}\"...", "é".repeat(QUOTE_CHARS))));
        assert!(q.ends_with("(400 bytes)"), "{q}");
    }

    #[test]
    fn files_are_refused_at_their_first_block() {
        let dir = std::env::temp_dir().join(format!("vorocage-text-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let nul = dir.join("zeros.txt");
        let file = std::fs::File::create(&nul).unwrap();
        file.set_len(1 << 30).unwrap();
        let e = read_text(&nul).unwrap_err();
        assert_eq!(
            format!("{}:{}: {e}", "z", e.line().unwrap()),
            "z:1: binary data (NUL byte at offset 0)"
        );
        assert!(head_lines(&nul, 2).is_err());
        let ok = dir.join("ok.txt");
        std::fs::write(&ok, "a\r\nb\nc").unwrap();
        assert_eq!(read_text(&ok).unwrap(), "a\r\nb\nc");
        assert_eq!(head_lines(&ok, 2).unwrap(), ["a", "b"]);
        assert_eq!(head_lines(&ok, 5).unwrap(), ["a", "b", "c"]);
        let bad = dir.join("latin1.txt");
        std::fs::write(&bad, b"1 2 3\n\xe9 4 5\n").unwrap();
        let e = read_text(&bad).unwrap_err();
        assert_eq!(
            (e.line(), e.to_string()),
            (Some(2), "not UTF-8 text".into())
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
