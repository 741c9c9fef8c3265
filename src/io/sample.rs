//! Packings users bring: plain `x y z [d]` lines, extended XYZ, LAMMPS dump
//! files, the binary `.xyzd` files of the packing-generation program
//! (little-endian f64 records x, y, z, d; the box from `--box` or from the
//! `Packing size:` line of a `generation.conf` beside the file), and the
//! JSON of `vorocage packing`.

use crate::geom::vector::Vec3;
use crate::io::text::{head_lines, quote, read_text, NotText, TextError};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A packing as read: centres, diameters when the file has them, and the
/// periodic box when there is one (positions then relative to its corner).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub positions: Vec<Vec3>,
    pub diameters: Option<Vec<f64>>,
    pub sides: Option<[f64; 3]>,
    pub format: &'static str,
    /// The line (from 1) each sphere was read from; None for binary records.
    pub lines: Option<Vec<usize>>,
    /// Frames in the file; the first is the one read.
    pub frames: usize,
    /// The file's boundary when periodic in some axes only (for example
    /// `pbc="T T F"`): `sides` is then None, and the caller decides.
    pub partly_periodic: Option<String>,
    /// Added to `positions` gives the file's coordinates (a LAMMPS box's
    /// lower corner; zero otherwise).
    pub origin: [f64; 3],
    /// A triclinic box's tilts xy, xz, yz (LAMMPS's restricted form: the
    /// box spanned by (lx, 0, 0), (xy, ly, 0), (xz, yz, lz), `sides` being
    /// lx, ly, lz); None when the box is orthorhombic.
    pub tilts: Option<[f64; 3]>,
    /// The diameters as read were scaled by this (a packing-generation
    /// `.xyzd`, whose `packing.nfo` gives the final density).
    pub scaled: Option<InfoScale>,
}

/// How a packing-generation file's diameters were scaled: that program
/// stores the diameters it started from and the final density in
/// `packing.nfo` ("Final Porosity"), and its users scale the diameters to
/// it. The factor is taken from the file's own diameters and box, so a file
/// whose diameters were already scaled gets a factor of 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InfoScale {
    pub factor: f64,
    /// The volume fraction the diameters now fill: 1 - Final Porosity.
    pub phi: f64,
}

impl Sample {
    /// Sphere `i` as the file `path` holds it, for messages: its line and
    /// the line's text, or its record and values (the file is read again:
    /// only messages need it).
    pub fn describe(&self, path: &Path, i: usize) -> String {
        match &self.lines {
            Some(lines) => {
                let text = read_text(path).unwrap_or_default();
                let t = text.lines().nth(lines[i] - 1).unwrap_or("").trim();
                format!("line {} ({})", lines[i], quote(t))
            }
            None => format!("{} ({:?})", self.place(i), self.positions[i]),
        }
    }

    /// Where sphere `i` is in the file: its line, or its record.
    pub fn place(&self, i: usize) -> String {
        match &self.lines {
            Some(lines) => format!("line {}", lines[i]),
            None if self.format == "xyzd" => format!("record {i} (counted from 0)"),
            None if self.format == "vorocage packing" => format!("packing.positions[{i}]"),
            None => format!("point {i} (counted from 0)"),
        }
    }
}

/// What is wrong with a packing file, and where (the line, from 1, when
/// one line is to blame).
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {problem}", path.display(), line.map_or(String::new(), |l| format!(":{l}")))]
pub struct SampleError {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub problem: Problem,
}

/// What is wrong in a packing file (words quoted from the file as they are).
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    #[error("cannot read: {0}")]
    Read(std::io::Error),
    #[error("{0}")]
    NotText(NotText),
    #[error("{} is not a number", quote(.0))]
    NotANumber(String),
    #[error("{} is not finite", quote(.0))]
    NotFinite(String),
    #[error("expected x y z or x y z d, found {0} values")]
    ColumnCount(usize),
    #[error("every line must have as many values as the first")]
    RaggedColumns,
    #[error("no spheres")]
    NoSpheres,
    #[error("expected the number of {0}")]
    NoCount(&'static str),
    #[error("malformed Properties={}", quote(.0))]
    BadProperties(String),
    #[error("Properties has no pos:R:3 column")]
    NoPositions,
    #[error("a Lattice must be \"ax 0 0 bx by 0 cx cy cz\" (a along x, b in the xy plane, as LAMMPS's boxes are); rotate the sample into that form")]
    SkewLattice,
    #[error("the header says {said} {what}, the file has {found}")]
    CountMismatch {
        said: usize,
        found: usize,
        what: &'static str,
    },
    #[error("expected {expected} columns{}", found.map_or(String::new(), |f| format!(", found {f}")))]
    RowWidth {
        expected: usize,
        found: Option<usize>,
    },
    #[error("no ITEM: {0}")]
    NoItem(&'static str),
    #[error("expected lo hi")]
    NotLoHi,
    #[error("no x y z, xu yu zu or xs ys zs columns")]
    NoCoordinates,
    #[error("not JSON: {0}")]
    NotJson(serde_json::Error),
    #[error("a JSON file that is not a `vorocage packing` result (schema vorocage-packing/1)")]
    NotAPacking,
    #[error("packing.{0} is not a positive number")]
    NotPositive(&'static str),
    #[error("packing.positions is not a list")]
    PositionsNotAList,
    #[error("packing.diameters is not a list of positive numbers, one per position")]
    BadDiameters,
    #[error("packing.positions[{0}] is not three finite numbers")]
    BadPosition(usize),
    #[error("{0} bytes is not a whole number of 32-byte (x, y, z, d) records")]
    RecordSize(usize),
    #[error("record {0} has a non-finite value")]
    NonFiniteRecord(usize),
}

/// A fault of the text reader as the file's error.
fn text_error(path: &Path, e: TextError) -> SampleError {
    let line = e.line();
    let problem = match e {
        TextError::Read(e) => Problem::Read(e),
        TextError::NotText { problem, .. } => Problem::NotText(problem),
    };
    error(path, line, problem)
}

fn error(path: &Path, line: Option<usize>, problem: Problem) -> SampleError {
    SampleError {
        path: path.to_path_buf(),
        line,
        problem,
    }
}

/// Reads a packing (the first frame of a trajectory), recognising its
/// format from its extension and first lines.
pub fn read_sample(path: &Path) -> Result<Sample, SampleError> {
    let file = Frames::open(path)?;
    let mut sample = file.frame(0)?;
    sample.frames = file.count();
    Ok(sample)
}

/// A packing file opened for its frames, read one at a time.
pub struct Frames {
    path: PathBuf,
    kind: Kind,
    text: String,
    /// Where each frame starts, in lines (text formats).
    starts: Vec<usize>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Columns,
    ExtendedXyz,
    Lammps,
    Xyzd,
    PackingJson,
}

/// The format of a text file from its first lines.
fn kind_of(lines: &[&str]) -> Kind {
    let first = lines.first().map_or("", |l| l.trim());
    let second = lines.get(1).copied().unwrap_or("");
    if first.starts_with("ITEM: TIMESTEP") {
        Kind::Lammps
    } else if first.starts_with('{') {
        Kind::PackingJson
    } else if first.parse::<usize>().is_ok() && !second.trim().is_empty() && !is_numbers(second) {
        Kind::ExtendedXyz
    } else {
        Kind::Columns
    }
}

/// Whether `path` is a plain point file (coordinates in columns), which
/// the fast parallel parser of [`crate::io::points`] reads; the other formats
/// go through [`Frames`]. Only the first lines are read.
pub fn is_plain_columns(path: &Path) -> Result<bool, SampleError> {
    if path.extension().is_some_and(|e| e == "xyzd") {
        return Ok(false);
    }
    let head = head_lines(path, 2).map_err(|e| text_error(path, e))?;
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    Ok(kind_of(&head) == Kind::Columns)
}

impl Frames {
    pub fn open(path: &Path) -> Result<Frames, SampleError> {
        if path.extension().is_some_and(|e| e == "xyzd") {
            return Ok(Frames {
                path: path.to_path_buf(),
                kind: Kind::Xyzd,
                text: String::new(),
                starts: vec![0],
            });
        }
        let text = read_text(path).map_err(|e| text_error(path, e))?;
        let lines: Vec<&str> = text.lines().collect();
        let (kind, starts) = match kind_of(&lines) {
            Kind::Lammps => (Kind::Lammps, lammps_frame_starts(&lines)),
            Kind::ExtendedXyz => (Kind::ExtendedXyz, xyz_frame_starts(&lines)),
            other => (other, vec![0]),
        };
        Ok(Frames {
            path: path.to_path_buf(),
            kind,
            text,
            starts,
        })
    }

    /// Frames in the file.
    pub fn count(&self) -> usize {
        self.starts.len()
    }

    /// Frame `k` (from 0).
    pub fn frame(&self, k: usize) -> Result<Sample, SampleError> {
        let path = &self.path;
        // The frame's own lines, and the line it starts at.
        let (o, end) = (self.starts[k], self.starts.get(k + 1).copied());
        let lines = || -> Vec<&str> {
            let lines = self.text.lines().skip(o);
            match end {
                Some(e) => lines.take(e - o).collect(),
                None => lines.collect(),
            }
        };
        let sample = match self.kind {
            Kind::Xyzd => read_xyzd(path),
            Kind::Columns => read_columns(path, &self.text),
            Kind::ExtendedXyz => xyz_frame(path, &lines(), o),
            Kind::Lammps => lammps_frame(path, &lines(), o),
            Kind::PackingJson => read_packing_json(path, &self.text),
        }?;
        // Every format may say "no spheres" (a count of 0, an empty list):
        // refused here once for all of them.
        if sample.positions.is_empty() {
            return Err(error(path, None, Problem::NoSpheres));
        }
        Ok(sample)
    }
}

/// Which frames of a trajectory to analyse: `all`, one frame `K`, or a
/// range `A:B` or `A:B:S` (from 0, B excluded, every S-th; A or B may be
/// left out), as Python slices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSelection {
    pub start: usize,
    pub stop: Option<usize>,
    pub step: usize,
}

/// Text that is not a frame selection.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0:?} is not a frame selection: all, K, A:B or A:B:S")]
pub struct NotAFrameSelection(pub String);

impl std::str::FromStr for FrameSelection {
    type Err = NotAFrameSelection;
    fn from_str(s: &str) -> Result<FrameSelection, NotAFrameSelection> {
        let bad = || NotAFrameSelection(s.into());
        if s == "all" {
            return Ok(FrameSelection {
                start: 0,
                stop: None,
                step: 1,
            });
        }
        let parts: Vec<&str> = s.split(':').collect();
        let number = |w: &str| -> Result<Option<usize>, NotAFrameSelection> {
            if w.is_empty() {
                Ok(None)
            } else {
                w.parse().map(Some).map_err(|_| bad())
            }
        };
        match parts.as_slice() {
            [k] => {
                let k = number(k)?.ok_or_else(bad)?;
                Ok(FrameSelection {
                    start: k,
                    stop: Some(k + 1),
                    step: 1,
                })
            }
            [a, b] | [a, b, _] => {
                let step = match parts.get(2) {
                    Some(w) => number(w)?.unwrap_or(1),
                    None => 1,
                };
                if step == 0 {
                    return Err(bad());
                }
                Ok(FrameSelection {
                    start: number(a)?.unwrap_or(0),
                    stop: number(b)?,
                    step,
                })
            }
            _ => Err(bad()),
        }
    }
}

impl FrameSelection {
    /// The selected frames of a file of `count`.
    pub fn indices(&self, count: usize) -> Vec<usize> {
        let stop = self.stop.unwrap_or(count).min(count);
        (self.start..stop).step_by(self.step).collect()
    }
}

fn is_numbers(line: &str) -> bool {
    line.split_whitespace().all(|w| w.parse::<f64>().is_ok())
}

fn number(path: &Path, line: usize, word: &str) -> Result<f64, SampleError> {
    let x: f64 = word
        .parse()
        .map_err(|_| error(path, Some(line), Problem::NotANumber(word.into())))?;
    if !x.is_finite() {
        return Err(error(path, Some(line), Problem::NotFinite(word.into())));
    }
    Ok(x)
}

/// `x y z` or `x y z d` per line; `#` comments.
fn read_columns(path: &Path, text: &str) -> Result<Sample, SampleError> {
    let mut positions = Vec::new();
    let mut diameters = Vec::new();
    let mut lines = Vec::new();
    let mut width = None;
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.len() != 3 && words.len() != 4 {
            return Err(error(path, Some(k + 1), Problem::ColumnCount(words.len())));
        }
        if *width.get_or_insert(words.len()) != words.len() {
            return Err(error(path, Some(k + 1), Problem::RaggedColumns));
        }
        let v: Vec<f64> = words
            .iter()
            .map(|w| number(path, k + 1, w))
            .collect::<Result<_, _>>()?;
        positions.push([v[0], v[1], v[2]]);
        lines.push(k + 1);
        if v.len() == 4 {
            diameters.push(v[3]);
        }
    }
    if positions.is_empty() {
        return Err(error(path, None, Problem::NoSpheres));
    }
    Ok(Sample {
        positions,
        diameters: (!diameters.is_empty()).then_some(diameters),
        sides: None,
        format: "columns",
        lines: Some(lines),
        frames: 1,
        partly_periodic: None,
        origin: [0.0; 3],
        tilts: None,
        scaled: None,
    })
}

/// An extended XYZ frame, `lines` from its count line on, the first of
/// them line `o + 1` of the file: `Properties=` names the columns (pos
/// required; radius or diameter used when present), `Lattice=` an
/// orthorhombic box, periodic unless `pbc` says otherwise.
fn xyz_frame(path: &Path, lines: &[&str], o: usize) -> Result<Sample, SampleError> {
    let n: usize = lines[0]
        .trim()
        .parse()
        .map_err(|_| error(path, Some(o + 1), Problem::NoCount("spheres")))?;
    let header = parse_key_values(lines.get(1).copied().unwrap_or(""));
    let get = |key: &str| {
        header
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(key))
            .map(|(_, v)| v.as_str())
    };
    let properties = get("Properties").unwrap_or("species:S:1:pos:R:3");
    let XyzColumns { pos, size, column } = xyz_columns(path, o + 2, properties)?;
    // Lattice="ax ay az bx by bz cx cy cz": the box vectors, taken in
    // LAMMPS's restricted form (a along x, b in the xy plane).
    let (sides, tilts) = match get("Lattice") {
        None => (None, None),
        Some(lattice) => {
            let v: Vec<f64> = lattice
                .split_whitespace()
                .map(|w| number(path, o + 2, w))
                .collect::<Result<_, _>>()?;
            if v.len() != 9 || [1, 2, 5].iter().any(|&k| v[k] != 0.0) {
                return Err(error(path, Some(o + 2), Problem::SkewLattice));
            }
            let tilts = [v[3], v[6], v[7]];
            (
                Some([v[0], v[4], v[8]]),
                tilts.iter().any(|&t| t != 0.0).then_some(tilts),
            )
        }
    };
    let pbc: Vec<bool> = get("pbc").map_or(vec![true; 3], |p| {
        p.split_whitespace()
            .map(|w| matches!(w, "T" | "t" | "True" | "true" | "1"))
            .collect()
    });
    let (sides, partly_periodic) = match (sides, pbc.iter().filter(|&&b| b).count()) {
        (Some(l), 3) => (Some(l), None),
        (_, 0) | (None, _) => (None, None),
        _ => (None, Some(format!("pbc=\"{}\"", get("pbc").unwrap_or("")))),
    };
    if lines.len() < n.saturating_add(2) {
        return Err(error(
            path,
            None,
            Problem::CountMismatch {
                said: n,
                found: lines.len().saturating_sub(2),
                what: "spheres",
            },
        ));
    }
    let mut positions = Vec::with_capacity(n);
    let mut diameters = Vec::new();
    for (k, line) in lines[2..n + 2].iter().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.len() < column {
            return Err(error(
                path,
                Some(o + k + 3),
                Problem::RowWidth {
                    expected: column,
                    found: Some(words.len()),
                },
            ));
        }
        let x = |c: usize| number(path, o + k + 3, words[c]);
        positions.push([x(pos)?, x(pos + 1)?, x(pos + 2)?]);
        if let Some((c, factor)) = size {
            diameters.push(factor * x(c)?);
        }
    }
    Ok(Sample {
        positions,
        diameters: size.map(|_| diameters),
        sides,
        format: "extended xyz",
        lines: Some((o + 3..o + n + 3).collect()),
        frames: 1,
        partly_periodic,
        origin: [0.0; 3],
        tilts,
        scaled: None,
    })
}

/// The columns of an extended XYZ frame.
struct XyzColumns {
    /// The first of the positions.
    pos: usize,
    /// The size's, with its factor to a diameter (2 for a radius, 1 for a
    /// diameter), when there is one.
    size: Option<(usize, f64)>,
    /// How many there are.
    column: usize,
}

/// The columns a `Properties=` string of name:type:count triples (line
/// `line`) gives.
fn xyz_columns(path: &Path, line: usize, properties: &str) -> Result<XyzColumns, SampleError> {
    let fields: Vec<&str> = properties.split(':').collect();
    if !fields.len().is_multiple_of(3) {
        return Err(error(
            path,
            Some(line),
            Problem::BadProperties(properties.into()),
        ));
    }
    let mut column: usize = 0;
    let (mut pos, mut size) = (None, None);
    for f in fields.chunks(3) {
        let count: usize = f[2]
            .parse()
            .map_err(|_| error(path, Some(line), Problem::BadProperties(properties.into())))?;
        match f[0].to_ascii_lowercase().as_str() {
            "pos" if count == 3 => pos = Some(column),
            "radius" if count == 1 => size = Some((column, 2.0)),
            "diameter" if count == 1 => size = Some((column, 1.0)),
            _ => {}
        }
        // A count near the largest integer would wrap the columns around.
        column = column
            .checked_add(count)
            .ok_or_else(|| error(path, Some(line), Problem::BadProperties(properties.into())))?;
    }
    let pos = pos.ok_or_else(|| error(path, Some(line), Problem::NoPositions))?;
    Ok(XyzColumns { pos, size, column })
}

/// Where the frames of an XYZ file start: each is a count line, a comment
/// and that many lines.
fn xyz_frame_starts(lines: &[&str]) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut at = 0;
    while let Some(n) = lines.get(at).and_then(|l| l.trim().parse::<usize>().ok()) {
        starts.push(at);
        // Saturating: a count near the largest integer ends the frames.
        at = at.saturating_add(n).saturating_add(2);
    }
    starts
}

/// `key=value` and `key="quoted value"` pairs.
fn parse_key_values(line: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = line.trim();
    while let Some(eq) = rest.find('=') {
        let key = rest[..eq].trim().to_string();
        rest = &rest[eq + 1..];
        let value;
        if let Some(stripped) = rest.strip_prefix('"') {
            let end = stripped.find('"').unwrap_or(stripped.len());
            value = stripped[..end].to_string();
            rest = stripped.get(end + 1..).unwrap_or("").trim_start();
        } else {
            let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
            value = rest[..end].to_string();
            rest = rest[end..].trim_start();
        }
        out.push((key, value));
    }
    out
}

/// Where the frames of a LAMMPS dump start (their `ITEM: TIMESTEP` lines).
fn lammps_frame_starts(lines: &[&str]) -> Vec<usize> {
    (0..lines.len())
        .filter(|&k| lines[k].starts_with("ITEM: TIMESTEP"))
        .collect()
}

/// A LAMMPS dump frame, `lines` from its TIMESTEP line on, the first of
/// them line `o + 1` of the file: the box from BOX BOUNDS (periodic when
/// all three are `pp`, finite when none is), positions from x y z, xu yu
/// zu or scaled xs ys zs, sizes from a radius or diameter column.
fn lammps_frame(path: &Path, lines: &[&str], o: usize) -> Result<Sample, SampleError> {
    let find = |item: &str| lines.iter().position(|l| l.starts_with(item));
    let at = find("ITEM: NUMBER OF ATOMS")
        .ok_or_else(|| error(path, None, Problem::NoItem("NUMBER OF ATOMS")))?;
    let n: usize = lines
        .get(at + 1)
        .and_then(|l| l.trim().parse().ok())
        .ok_or_else(|| error(path, Some(o + at + 2), Problem::NoCount("atoms")))?;
    let b =
        find("ITEM: BOX BOUNDS").ok_or_else(|| error(path, None, Problem::NoItem("BOX BOUNDS")))?;
    let LammpsBox {
        lo,
        sides,
        tilts,
        periodic,
        partly_periodic,
    } = lammps_box(path, lines, b, o)?;
    let [xy, xz, yz] = tilts.unwrap_or([0.0; 3]);
    let a = find("ITEM: ATOMS").ok_or_else(|| error(path, None, Problem::NoItem("ATOMS")))?;
    let names: Vec<&str> = lines[a].split_whitespace().skip(2).collect();
    let col = |name: &str| names.iter().position(|c| *c == name);
    let (xyz, scaled) = if let (Some(x), Some(y), Some(z)) = (col("x"), col("y"), col("z")) {
        ([x, y, z], false)
    } else if let (Some(x), Some(y), Some(z)) = (col("xu"), col("yu"), col("zu")) {
        ([x, y, z], false)
    } else if let (Some(x), Some(y), Some(z)) = (col("xs"), col("ys"), col("zs")) {
        ([x, y, z], true)
    } else {
        return Err(error(path, Some(o + a + 1), Problem::NoCoordinates));
    };
    let size = col("diameter")
        .map(|c| (c, 1.0))
        .or(col("radius").map(|c| (c, 2.0)));
    // The header's count is checked line by line: reserve no more than
    // the frame has lines.
    let mut positions = Vec::with_capacity(n.min(lines.len()));
    let mut diameters = Vec::new();
    for k in 0..n {
        let line_number = o + a + 2 + k;
        let words: Vec<&str> = lines
            .get(a + 1 + k)
            .ok_or_else(|| {
                error(
                    path,
                    None,
                    Problem::CountMismatch {
                        said: n,
                        found: k,
                        what: "atoms",
                    },
                )
            })?
            .split_whitespace()
            .collect();
        if words.len() < names.len() {
            return Err(error(
                path,
                Some(line_number),
                Problem::RowWidth {
                    expected: names.len(),
                    found: None,
                },
            ));
        }
        let mut v = [0.0; 3];
        for d in 0..3 {
            v[d] = number(path, line_number, words[xyz[d]])?;
        }
        let p = if scaled {
            // Fractional coordinates of the (tilted) box.
            [
                v[0] * sides[0] + v[1] * xy + v[2] * xz,
                v[1] * sides[1] + v[2] * yz,
                v[2] * sides[2],
            ]
        } else {
            [0, 1, 2].map(|d| v[d] - lo[d])
        };
        positions.push(p);
        if let Some((c, factor)) = size {
            diameters.push(factor * number(path, line_number, words[c])?);
        }
    }
    Ok(Sample {
        positions,
        diameters: size.map(|_| diameters),
        sides: periodic.then_some(sides),
        format: "lammps dump",
        lines: Some((o + a + 2..o + a + 2 + n).collect()),
        frames: 1,
        partly_periodic,
        origin: lo,
        tilts,
        scaled: None,
    })
}

/// The box of a LAMMPS dump frame.
struct LammpsBox {
    lo: [f64; 3],
    sides: [f64; 3],
    tilts: Option<[f64; 3]>,
    periodic: bool,
    /// The bounds line, when only some axes are periodic.
    partly_periodic: Option<String>,
}

/// The box of the frame `lines` (line `o + 1` of the file its first),
/// whose `ITEM: BOX BOUNDS` line is `b`.
fn lammps_box(path: &Path, lines: &[&str], b: usize, o: usize) -> Result<LammpsBox, SampleError> {
    // "ITEM: BOX BOUNDS [xy xz yz] pp pp pp": a triclinic box gives each
    // line a third number, its tilt, and bounds that hold the whole box.
    let triclinic = lines[b].contains("xy");
    let flags: Vec<&str> = lines[b]
        .split_whitespace()
        .skip(3)
        .filter(|w| !matches!(*w, "xy" | "xz" | "yz"))
        .collect();
    let periodic_axes = flags.iter().filter(|f| **f == "pp").count();
    let periodic = flags.len() == 3 && periodic_axes == 3;
    let partly_periodic =
        (periodic_axes > 0 && !periodic).then(|| format!("BOX BOUNDS {}", flags.join(" ")));
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    let mut t = [0.0; 3];
    for k in 0..3 {
        let words: Vec<&str> = lines
            .get(b + 1 + k)
            .map_or(vec![], |l| l.split_whitespace().collect());
        if words.len() < 2 + triclinic as usize {
            return Err(error(path, Some(o + b + 2 + k), Problem::NotLoHi));
        }
        lo[k] = number(path, o + b + 2 + k, words[0])?;
        hi[k] = number(path, o + b + 2 + k, words[1])?;
        if triclinic {
            t[k] = number(path, o + b + 2 + k, words[2])?;
        }
    }
    // The bounds of a tilted box reach over its tilts (LAMMPS's howto on
    // triclinic boxes): xlo = xlo_bound - min(0, xy, xz, xy + xz), and so on.
    let [xy, xz, yz] = t;
    let below = |v: &[f64]| v.iter().copied().fold(0.0, f64::min);
    let above = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    lo[0] -= below(&[xy, xz, xy + xz]);
    hi[0] -= above(&[xy, xz, xy + xz]);
    lo[1] -= below(&[yz]);
    hi[1] -= above(&[yz]);
    Ok(LammpsBox {
        lo,
        sides: [0, 1, 2].map(|k| hi[k] - lo[k]),
        tilts: (triclinic && t.iter().any(|&x| x != 0.0)).then_some(t),
        periodic,
        partly_periodic,
    })
}

/// The JSON `vorocage packing` writes: positions, the periodic cube's side
/// and the diameter.
fn read_packing_json(path: &Path, text: &str) -> Result<Sample, SampleError> {
    let bad = |problem| error(path, None, problem);
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| bad(Problem::NotJson(e)))?;
    if value["schema"] != crate::packing::SCHEMA {
        return Err(bad(Problem::NotAPacking));
    }
    let p = &value["packing"];
    let number = |key: &'static str| {
        p[key]
            .as_f64()
            .filter(|x| x.is_finite() && *x > 0.0)
            .ok_or_else(|| bad(Problem::NotPositive(key)))
    };
    let (side, diameter) = (number("side")?, number("diameter")?);
    let positions: Vec<Vec3> = p["positions"]
        .as_array()
        .ok_or_else(|| bad(Problem::PositionsNotAList))?
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let x = |k: usize| q.get(k).and_then(|v| v.as_f64()).filter(|x| x.is_finite());
            match (x(0), x(1), x(2)) {
                (Some(a), Some(b), Some(c)) => Ok([a, b, c]),
                _ => Err(bad(Problem::BadPosition(i))),
            }
        })
        .collect::<Result<_, _>>()?;
    // Unequal spheres: their diameters, one per position.
    let diameters = match p["diameters"].as_array() {
        Some(ds) if ds.len() == positions.len() => ds
            .iter()
            .map(|d| d.as_f64().filter(|x| x.is_finite() && *x > 0.0))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| bad(Problem::BadDiameters))?,
        Some(_) => return Err(bad(Problem::BadDiameters)),
        None => vec![diameter; positions.len()],
    };
    Ok(Sample {
        diameters: Some(diameters),
        positions,
        sides: Some([side; 3]),
        format: "vorocage packing",
        lines: None,
        frames: 1,
        partly_periodic: None,
        origin: [0.0; 3],
        tilts: None,
        scaled: None,
    })
}

/// Binary x, y, z, d records; the box from a `generation.conf` beside it.
fn read_xyzd(path: &Path) -> Result<Sample, SampleError> {
    let bytes = std::fs::read(path).map_err(|e| error(path, None, Problem::Read(e)))?;
    if bytes.is_empty() || bytes.len() % 32 != 0 {
        return Err(error(path, None, Problem::RecordSize(bytes.len())));
    }
    let value = |k: usize| f64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().expect("8 bytes"));
    let n = bytes.len() / 32;
    let mut positions = Vec::with_capacity(n);
    let mut diameters = Vec::with_capacity(n);
    for i in 0..n {
        let r = [
            value(4 * i),
            value(4 * i + 1),
            value(4 * i + 2),
            value(4 * i + 3),
        ];
        if r.iter().any(|x| !x.is_finite()) {
            return Err(error(path, None, Problem::NonFiniteRecord(i)));
        }
        positions.push([r[0], r[1], r[2]]);
        diameters.push(r[3]);
    }
    let conf = std::fs::read_to_string(path.with_file_name("generation.conf")).ok();
    let sides = conf
        .as_deref()
        .and_then(|t| field(t, "Packing size:"))
        .and_then(three);
    let info = std::fs::read_to_string(path.with_file_name("packing.nfo")).ok();
    let scaled = info.as_deref().and_then(|info| {
        let porosity = field(info, "Final Porosity:")?.split_whitespace().next()?;
        let phi = 1.0 - porosity.parse::<f64>().ok()?;
        let box_of_info = field(info, "Dimensions:").and_then(three);
        let [lx, ly, lz] = sides.or(box_of_info)?;
        let filled: f64 = diameters.iter().map(|d| d * d * d).sum::<f64>() * PI / 6.0;
        let factor = (phi * lx * ly * lz / filled).cbrt();
        (factor.is_finite() && factor > 0.0 && phi > 0.0 && phi < 1.0)
            .then_some(InfoScale { factor, phi })
    });
    if let Some(s) = scaled {
        diameters.iter_mut().for_each(|d| *d *= s.factor);
    }
    Ok(Sample {
        positions,
        diameters: Some(diameters),
        sides,
        format: "xyzd",
        lines: None,
        frames: 1,
        partly_periodic: None,
        origin: [0.0; 3],
        tilts: None,
        scaled,
    })
}

/// The rest of the line of `text` that starts (after blanks) with `key`.
fn field<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    text.lines().find_map(|l| l.trim_start().strip_prefix(key))
}

/// Exactly three numbers.
fn three(text: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|w| w.parse().ok())
        .collect::<Option<_>>()?;
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// What is wrong with the spheres' diameters.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DiameterError {
    #[error("the diameter given must be positive, got {0}")]
    NotPositive(f64),
    #[error("the file gives no diameters; give the diameter")]
    NoneInFile,
    #[error(
        "sphere {index} (counting from 0) has diameter {diameter}; diameters must be positive"
    )]
    Bad { index: usize, diameter: f64 },
}

/// The spheres' sizes: the unit of length (their common diameter, or the
/// mean diameter when they differ) and each diameter relative to it
/// (empty when all are equal).
#[derive(Clone, Debug, PartialEq)]
pub struct SphereSizes {
    pub unit: f64,
    pub relative: Vec<f64>,
}

/// The sizes of a sample: all of diameter `given`, else the file's; equal
/// within 1e-12 relative counts as equal.
pub fn sphere_sizes(sample: &Sample, given: Option<f64>) -> Result<SphereSizes, DiameterError> {
    if let Some(d) = given {
        if !(d.is_finite() && d > 0.0) {
            return Err(DiameterError::NotPositive(d));
        }
        return Ok(SphereSizes {
            unit: d,
            relative: Vec::new(),
        });
    }
    let ds = sample.diameters.as_ref().ok_or(DiameterError::NoneInFile)?;
    if let Some((index, &diameter)) = ds
        .iter()
        .enumerate()
        .find(|(_, d)| !(d.is_finite() && **d > 0.0))
    {
        return Err(DiameterError::Bad { index, diameter });
    }
    let first = ds[0];
    if ds.iter().all(|d| ((d - first) / first).abs() <= 1e-12) {
        return Ok(SphereSizes {
            unit: first,
            relative: Vec::new(),
        });
    }
    let unit = ds.iter().sum::<f64>() / ds.len() as f64;
    Ok(SphereSizes {
        unit,
        relative: ds.iter().map(|d| d / unit).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, bytes: &[u8]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vorocage-sample-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    #[test]
    fn every_format_gives_the_same_sample() {
        let points = [[0.5, 0.25, 0.125], [1.5, 1.75, 0.625]];
        let cols = temp(
            "a.txt",
            b"# two spheres\n0.5 0.25 0.125 1\n1.5 1.75 0.625 1\n",
        );
        let xyz = temp(
            "a.xyz",
            b"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\"\nS 0.5 0.25 0.125 0.5\nS 1.5 1.75 0.625 0.5\n",
        );
        let dump = temp(
            "a.dump",
            b"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n-1 3\n-1 3\n-1 3\nITEM: ATOMS id type x y z diameter\n1 1 -0.5 -0.75 -0.875 1\n2 1 0.5 0.75 -0.375 1\n",
        );
        let mut bin = Vec::new();
        for p in points {
            for x in [p[0], p[1], p[2], 1.0] {
                bin.extend_from_slice(&f64::to_le_bytes(x));
            }
        }
        let xyzd = temp("packing.xyzd", &bin);
        temp(
            "generation.conf",
            b"Particles count: 2\nPacking size: 4 4 4\n",
        );
        for path in [&cols, &xyz, &dump, &xyzd] {
            let s = read_sample(path).unwrap();
            assert_eq!(s.positions, points, "{}", s.format);
            assert_eq!(sphere_sizes(&s, None).unwrap().unit, 1.0);
            assert_eq!(s.sides, (path != &cols).then_some([4.0; 3]), "{}", s.format);
        }
    }

    /// Every frame of a two-frame extended XYZ file and LAMMPS dump, with
    /// line numbers counted in the whole file.
    #[test]
    fn frames_are_read_one_by_one() {
        let xyz = temp(
            "two.xyz",
            b"1\nProperties=species:S:1:pos:R:3\nA 1 2 3\n1\nProperties=species:S:1:pos:R:3\nA 4 5 6\n",
        );
        let dump = temp(
            "two.dump",
            b"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 9\n0 9\n0 9\nITEM: ATOMS id x y z\n1 1 2 3\nITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 9\n0 9\n0 9\nITEM: ATOMS id x y z\n1 4 5 oops\n",
        );
        let f = Frames::open(&xyz).unwrap();
        assert_eq!(f.count(), 2);
        assert_eq!(f.frame(1).unwrap().positions, [[4.0, 5.0, 6.0]]);
        assert_eq!(f.frame(1).unwrap().lines, Some(vec![6]));
        let f = Frames::open(&dump).unwrap();
        assert_eq!(f.count(), 2);
        assert_eq!(f.frame(0).unwrap().positions, [[1.0, 2.0, 3.0]]);
        let e = f.frame(1).unwrap_err().to_string();
        assert!(e.ends_with("two.dump:20: \"oops\" is not a number"), "{e}");
        let sel = |s: &str| s.parse::<FrameSelection>().unwrap().indices(10);
        assert_eq!(sel("all"), (0..10).collect::<Vec<_>>());
        assert_eq!(sel("3"), [3]);
        assert_eq!(sel("2:8:3"), [2, 5]);
        assert_eq!(sel(":2"), [0, 1]);
        assert_eq!(sel("8:"), [8, 9]);
        for bad in ["x", "1:2:0", "1:2:3:4", ""] {
            assert!(bad.parse::<FrameSelection>().is_err(), "{bad}");
        }
    }

    #[test]
    fn bad_files_name_the_place() {
        let p = temp("bad.txt", b"0 0 0 1\n1 1 oops 1\n");
        let e = read_sample(&p).unwrap_err();
        assert!(matches!((e.line, &e.problem), (Some(2), Problem::NotANumber(w)) if w == "oops"));
        assert!(e
            .to_string()
            .ends_with("bad.txt:2: \"oops\" is not a number"));
        let p = temp("mixed.txt", b"0 0 0 1\n2 2 2 1.5\n");
        let s = read_sample(&p).unwrap();
        let sizes = sphere_sizes(&s, None).unwrap();
        assert_eq!(sizes.unit, 1.25);
        assert_eq!(sizes.relative, [0.8, 1.2]);
        assert_eq!(sphere_sizes(&s, Some(2.0)).unwrap().relative, [0.0; 0]);
        let p = temp("negative.txt", b"0 0 0 1\n2 2 2 -1\n");
        assert_eq!(
            sphere_sizes(&read_sample(&p).unwrap(), None),
            Err(DiameterError::Bad {
                index: 1,
                diameter: -1.0
            })
        );
        let p = temp("short.xyzd", &[0u8; 40]);
        assert!(read_sample(&p).unwrap_err().to_string().contains("32-byte"));
    }
}
