//! The dimension of a problem: spheres in 3D, disks in 2D. Files carry it
//! as the number 3 or 2.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(into = "usize", try_from = "usize")]
pub enum Dim {
    Two,
    Three,
}

/// A number of dimensions other than 2 and 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the dimension must be 2 or 3, got {0}")]
pub struct NotADim(pub usize);

impl Dim {
    /// The number of coordinates.
    pub const fn count(self) -> usize {
        match self {
            Dim::Two => 2,
            Dim::Three => 3,
        }
    }
}

impl From<Dim> for usize {
    fn from(d: Dim) -> usize {
        d.count()
    }
}

impl TryFrom<usize> for Dim {
    type Error = NotADim;
    fn try_from(n: usize) -> Result<Dim, NotADim> {
        match n {
            2 => Ok(Dim::Two),
            3 => Ok(Dim::Three),
            _ => Err(NotADim(n)),
        }
    }
}

/// A dimension that is not the number 2 or 3, as written.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DimError {
    #[error("2 or 3, got {0:?}")]
    NotANumber(String),
    #[error("2 or 3, got {0}")]
    Other(usize),
}

/// Read as its number ("3" or "2"), as the command line gives it.
impl std::str::FromStr for Dim {
    type Err = DimError;
    fn from_str(s: &str) -> Result<Dim, DimError> {
        let n: usize = s
            .trim()
            .parse()
            .map_err(|_| DimError::NotANumber(s.into()))?;
        Dim::try_from(n).map_err(|NotADim(n)| DimError::Other(n))
    }
}

/// Written as its number, as files and tables carry it.
impl std::fmt::Display for Dim {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}", self.count())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dimensions_are_written_as_numbers() {
        assert_eq!(serde_json::to_string(&Dim::Three).unwrap(), "3");
        assert_eq!(serde_json::from_str::<Dim>("2").unwrap(), Dim::Two);
        assert!(serde_json::from_str::<Dim>("4").is_err());
        assert_eq!(Dim::try_from(1), Err(NotADim(1)));
        assert_eq!(format!("{}D", Dim::Two), "2D");
        assert_eq!("3".parse::<Dim>(), Ok(Dim::Three));
        assert!("4".parse::<Dim>().is_err());
    }
}
