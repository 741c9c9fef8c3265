//! The points of any input file, for their cells: [`read_input`] detects
//! the format (plain columns by the fast parser; extended XYZ, LAMMPS
//! dumps, `.xyzd` and the packing JSON by the sample reader), takes the
//! file's periodic box unless one is given, turns diameters into radii,
//! and keeps where each point came from for messages ([`Places`]). Also
//! the reader of a file of diameters ([`read_diameters`]).

use crate::geom::Dim;
use crate::io::points::{point_line, read_points, InputError};
use crate::io::sample::{is_plain_columns, Frames, Sample, SampleError};
use crate::voronoi::{Domain, PeriodicBox, Points};
use std::path::{Path, PathBuf};

/// How an input is read: in which dimension, in which box (instead of the
/// file's), and whether the spheres' radii are wanted.
#[derive(Clone, Debug, PartialEq)]
pub struct Overrides {
    pub dim: Dim,
    /// A box replacing the file's, tilts and all (2D inputs: the only box).
    pub domain: Option<Domain>,
    /// Read the radii (a fourth column, or the file's sizes).
    pub radii: bool,
}

/// An input as read: its points, their radii when asked for, the domain
/// the cells are in (the given box, else the file's), where each point is
/// in the file, and how many frames the file holds (the first is read).
pub struct Input {
    pub points: Points,
    pub radii: Option<Vec<f64>>,
    pub domain: Domain,
    pub places: Places,
    pub frames: usize,
}

/// Where point i of an input is, told for messages: its line and text.
pub enum Places {
    /// A plain point file, its lines found again when asked.
    Columns(PathBuf),
    /// A packing file read by the sample reader.
    Sample(PathBuf, Box<Sample>),
}

impl Places {
    pub fn of(&self, i: usize) -> String {
        match self {
            Places::Columns(file) => {
                let text = std::fs::read_to_string(file).unwrap_or_default();
                match point_line(&text, i) {
                    Some((line, t)) => format!("line {line} ({t:?})"),
                    None => format!("point {i} (counted from 0)"),
                }
            }
            Places::Sample(file, sample) => sample.describe(file, i),
        }
    }
}

/// Why an input could not be read. The messages name no option; the front
/// ends add the one that helps (a box for [`ReadError::PartlyPeriodic`],
/// radii for [`ReadError::SpheresAsPoints`]).
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error(transparent)]
    Points(#[from] InputError),
    /// Four columns where three coordinates were expected: spheres, whose
    /// Laguerre cells could be asked for.
    #[error(transparent)]
    SpheresAsPoints(InputError),
    #[error(transparent)]
    Sample(#[from] SampleError),
    #[error("{name}: {boundary}: boxes periodic in some axes only are not supported")]
    PartlyPeriodic { name: String, boundary: String },
    #[error("{name}: the file gives no sphere sizes (a radius or diameter column)")]
    NoSizes { name: String },
}

/// The points of `file` as `overrides` say (2D inputs: plain columns).
pub fn read_input(file: &Path, overrides: &Overrides) -> Result<Input, ReadError> {
    let given = overrides.domain.clone();
    if overrides.dim == Dim::Two {
        return Ok(Input {
            points: Points::Planar(read_points::<2>(file)?),
            radii: None,
            domain: given.unwrap_or(Domain::Free),
            places: Places::Columns(file.to_path_buf()),
            frames: 1,
        });
    }
    if is_plain_columns(file)? {
        return read_columns(file, given, overrides.radii);
    }
    let name = file.display().to_string();
    let frames = Frames::open(file)?;
    let sample = frames.frame(0)?;
    if given.is_none() {
        if let Some(boundary) = &sample.partly_periodic {
            return Err(ReadError::PartlyPeriodic {
                name,
                boundary: boundary.clone(),
            });
        }
    }
    let radii = match (overrides.radii, &sample.diameters) {
        (false, _) => None,
        (true, Some(d)) => Some(d.iter().map(|d| 0.5 * d).collect()),
        (true, None) => return Err(ReadError::NoSizes { name }),
    };
    let domain = given.unwrap_or_else(|| match sample.sides {
        Some(sides) => Domain::Periodic(PeriodicBox {
            sides: sides.to_vec(),
            tilts: sample.tilts.map(|t| t.to_vec()),
        }),
        None => Domain::Free,
    });
    Ok(Input {
        points: Points::Spatial(sample.positions.clone()),
        radii,
        domain,
        places: Places::Sample(file.to_path_buf(), Box::new(sample)),
        frames: frames.count(),
    })
}

/// A plain 3D point file: `x y z`, or `x y z r` with radii.
fn read_columns(file: &Path, given: Option<Domain>, radii: bool) -> Result<Input, ReadError> {
    let (points, radii) = if radii {
        let rows = read_points::<4>(file)?;
        let points = rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
        (points, Some(rows.iter().map(|r| r[3]).collect()))
    } else {
        let points = read_points::<3>(file).map_err(|e| match e {
            InputError::WrongCount { found: 4, .. } => ReadError::SpheresAsPoints(e),
            e => ReadError::Points(e),
        })?;
        (points, None)
    };
    Ok(Input {
        points: Points::Spatial(points),
        radii,
        domain: given.unwrap_or(Domain::Free),
        places: Places::Columns(file.to_path_buf()),
        frames: 1,
    })
}

/// Why a file of diameters could not be read.
#[derive(Debug, thiserror::Error)]
pub enum DiametersError {
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{line}: {problem}", path.display())]
    NotText {
        path: PathBuf,
        line: usize,
        problem: crate::io::text::NotText,
    },
    #[error("{}:{line}: {} is not a positive diameter", path.display(), crate::io::text::quote(word))]
    NotADiameter {
        path: PathBuf,
        line: usize,
        word: String,
    },
    #[error("{}: no diameters", path.display())]
    Empty { path: PathBuf },
}

/// The diameters in `path` (numbers separated by white space, `#` starts a
/// comment), each checked where it stands.
pub fn read_diameters(path: &Path) -> Result<Vec<f64>, DiametersError> {
    use crate::io::text::{read_text, TextError};
    let text = read_text(path).map_err(|e| match e {
        TextError::Read(source) => DiametersError::Read {
            path: path.into(),
            source,
        },
        TextError::NotText { line, problem } => DiametersError::NotText {
            path: path.into(),
            line,
            problem,
        },
    })?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        for word in line.split_whitespace() {
            match word.parse::<f64>() {
                Ok(d) if d.is_finite() && d > 0.0 => out.push(d),
                _ => {
                    return Err(DiametersError::NotADiameter {
                        path: path.into(),
                        line: k + 1,
                        word: word.into(),
                    })
                }
            }
        }
    }
    if out.is_empty() {
        return Err(DiametersError::Empty { path: path.into() });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, text: &str) -> PathBuf {
        let path =
            std::env::temp_dir().join(format!("vorocage-input-{}-{name}", std::process::id()));
        std::fs::write(&path, text).unwrap();
        path
    }

    fn spatial(dim: Dim, radii: bool) -> Overrides {
        Overrides {
            dim,
            domain: None,
            radii,
        }
    }

    #[test]
    fn the_files_box_is_used_unless_one_is_given() {
        let xyz = temp(
            "box.xyz",
            "2\nLattice=\"4 0 0 1 5 0 0 0 6\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\"\nX 1 1 1 0.5\nX 2 2 2 0.25\n",
        );
        let input = read_input(&xyz, &spatial(Dim::Three, true)).unwrap();
        assert_eq!(input.domain.sides(), Some(&[4.0, 5.0, 6.0][..]));
        assert_eq!(input.domain.tilts(), Some(&[1.0, 0.0, 0.0][..]));
        assert_eq!(input.radii, Some(vec![0.5, 0.25]));
        assert_eq!(input.places.of(1), "line 4 (\"X 2 2 2 0.25\")");
        let given = Domain::Periodic(PeriodicBox {
            sides: vec![9.0; 3],
            tilts: None,
        });
        let overrides = Overrides {
            domain: Some(given.clone()),
            ..spatial(Dim::Three, false)
        };
        let input = read_input(&xyz, &overrides).unwrap();
        assert_eq!((input.domain, input.radii), (given, None));
        std::fs::remove_file(xyz).unwrap();
    }

    #[test]
    fn columns_are_points_or_spheres() {
        let spheres = temp("spheres.txt", "0 0 0 0.5\n1 0 0 0.25\n");
        let input = read_input(&spheres, &spatial(Dim::Three, true)).unwrap();
        assert_eq!(
            input.points,
            Points::Spatial(vec![[0.0; 3], [1.0, 0.0, 0.0]])
        );
        assert_eq!(input.places.of(1), "line 2 (\"1 0 0 0.25\")");
        assert!(matches!(
            read_input(&spheres, &spatial(Dim::Three, false)),
            Err(ReadError::SpheresAsPoints(_))
        ));
        let planar = temp("planar.txt", "0 0\n1 2\n");
        let input = read_input(&planar, &spatial(Dim::Two, false)).unwrap();
        assert_eq!(input.points, Points::Planar(vec![[0.0; 2], [1.0, 2.0]]));
        for path in [spheres, planar] {
            std::fs::remove_file(path).unwrap();
        }
    }

    #[test]
    fn diameters_are_checked_where_they_stand() {
        let good = temp("d.txt", "# sizes\n1 1.5\n2 # the last\n");
        assert_eq!(read_diameters(&good).unwrap(), vec![1.0, 1.5, 2.0]);
        let bad = temp("bad.txt", "1\n1 -2\n");
        let e = read_diameters(&bad).unwrap_err().to_string();
        assert!(e.ends_with(":2: \"-2\" is not a positive diameter"), "{e}");
        let empty = temp("empty.txt", "# none\n");
        assert!(matches!(
            read_diameters(&empty),
            Err(DiametersError::Empty { .. })
        ));
        for path in [good, bad, empty] {
            std::fs::remove_file(path).unwrap();
        }
    }
}
