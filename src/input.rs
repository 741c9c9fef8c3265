//! Point files: one point per line, whitespace-separated coordinates; `#`
//! starts a comment; blank lines are skipped.

use std::path::Path;

/// What is wrong with a point file, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    #[error("{source_name}: cannot read: {message}")]
    Read {
        source_name: String,
        message: String,
    },
    #[error("{source_name}:{line}: expected {expected} coordinates, found {found}: {text:?}")]
    WrongCount {
        source_name: String,
        line: usize,
        expected: usize,
        found: usize,
        text: String,
    },
    #[error("{source_name}:{line}: {word:?} is not a number: {text:?}")]
    NotANumber {
        source_name: String,
        line: usize,
        word: String,
        text: String,
    },
    #[error("{source_name}:{line}: coordinate {word:?} is not finite: {text:?}")]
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
/// in errors.
pub fn parse_points<const D: usize>(
    text: &str,
    source_name: &str,
) -> Result<Vec<[f64; D]>, InputError> {
    let mut points = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let line = k + 1;
        let words: Vec<&str> = content.split_whitespace().collect();
        if words.len() != D {
            return Err(InputError::WrongCount {
                source_name: source_name.to_string(),
                line,
                expected: D,
                found: words.len(),
                text: raw.to_string(),
            });
        }
        let mut p = [0.0f64; D];
        for (x, word) in p.iter_mut().zip(&words) {
            *x = word.parse().map_err(|_| InputError::NotANumber {
                source_name: source_name.to_string(),
                line,
                word: word.to_string(),
                text: raw.to_string(),
            })?;
            if !x.is_finite() {
                return Err(InputError::NotFinite {
                    source_name: source_name.to_string(),
                    line,
                    word: word.to_string(),
                    text: raw.to_string(),
                });
            }
        }
        points.push(p);
    }
    if points.is_empty() {
        return Err(InputError::Empty {
            source_name: source_name.to_string(),
        });
    }
    Ok(points)
}

/// Reads and parses a point file.
pub fn read_points<const D: usize>(path: &Path) -> Result<Vec<[f64; D]>, InputError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| InputError::Read {
        source_name: name.clone(),
        message: e.to_string(),
    })?;
    parse_points(&text, &name)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
