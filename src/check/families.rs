//! Test inputs by family: what the cross-checks and the stability matrix run
//! on. Every family is fixed by its parameters and seed.

use crate::cluster::local::{grow, Rule};
use crate::geom::Dim;
use crate::lattice::Cubic;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A family of point sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Uniform random in the cube [0, side)^3.
    Uniform,
    /// Simple cubic lattice block, spacing `side / cells`.
    Sc,
    /// Body-centred cubic lattice block.
    Bcc,
    /// Face-centred cubic lattice block.
    Fcc,
    /// Uniform random directions on the sphere of radius side / 2 around the
    /// cube's centre (cospherical up to rounding), plus the centre.
    Sphere,
    /// Uniform random points, each with a twin 1e-15 x side away.
    NearDuplicates,
    /// The sphere centres of a cluster grown by caging to three shells
    /// (unit diameter; `n`, `cells`, `side` unused).
    CageCluster,
}

/// Parameters of a generated set.
#[derive(Clone, Copy, Debug)]
pub struct Spec {
    pub family: Family,
    /// Number of points (random families).
    pub n: usize,
    /// Unit cells per side (lattices).
    pub cells: usize,
    pub side: f64,
    /// Each coordinate moved by a uniform random amount in [-perturb, perturb].
    pub perturb: f64,
    pub seed: u64,
}

impl Family {
    /// The name the command line gives the family.
    pub fn name(self) -> &'static str {
        match self {
            Family::Uniform => "uniform",
            Family::Sc => "sc",
            Family::Bcc => "bcc",
            Family::Fcc => "fcc",
            Family::Sphere => "sphere",
            Family::NearDuplicates => "near-duplicates",
            Family::CageCluster => "cage-cluster",
        }
    }

    fn is_lattice(self) -> bool {
        matches!(self, Family::Sc | Family::Bcc | Family::Fcc)
    }
}

impl Spec {
    /// The parameters that fix the set, as a header line reads them:
    /// `uniform, n 20000, side 1, seed 1`; only those the family uses.
    pub fn describe(&self) -> String {
        let mut text = self.family.name().to_string();
        match self.family {
            Family::CageCluster => {}
            f if f.is_lattice() => text += &format!(", cells {}, side {}", self.cells, self.side),
            _ => text += &format!(", n {}, side {}", self.n, self.side),
        }
        if self.perturb > 0.0 {
            text += &format!(", perturb {}", self.perturb);
        }
        if !self.family.is_lattice() || self.perturb > 0.0 {
            text += &format!(", seed {}", self.seed);
        }
        text
    }

    /// `n` uniform random points in the cube [0, side)^3.
    pub fn uniform(n: usize, side: f64, seed: u64) -> Spec {
        Spec {
            family: Family::Uniform,
            n,
            cells: 0,
            side,
            perturb: 0.0,
            seed,
        }
    }
}

pub fn generate(spec: &Spec) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let side = spec.side;
    let mut points: Vec<[f64; 3]> = match spec.family {
        Family::Uniform => (0..spec.n).map(|_| uniform(&mut rng, side)).collect(),
        Family::Sc | Family::Bcc | Family::Fcc => {
            let lattice = match spec.family {
                Family::Sc => Cubic::Simple,
                Family::Bcc => Cubic::BodyCentred,
                _ => Cubic::FaceCentred,
            };
            lattice.block(spec.cells, side / spec.cells as f64)
        }
        Family::Sphere => {
            let mut p = vec![[0.5 * side; 3]];
            while p.len() < spec.n.max(2) {
                let v = [0, 1, 2].map(|_| 2.0 * rng.random::<f64>() - 1.0);
                let r2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                if r2 > 1e-4 && r2 <= 1.0 {
                    let s = 0.5 * side / r2.sqrt();
                    p.push(v.map(|x| 0.5 * side + s * x));
                }
            }
            p
        }
        Family::CageCluster => grow(Rule::Cage, Dim::Three, 3, &mut rng).centres,
        Family::NearDuplicates => {
            let mut p = Vec::with_capacity(2 * spec.n);
            for _ in 0..spec.n {
                let q = uniform(&mut rng, side);
                p.push(q);
                p.push([q[0] + 1e-15 * side, q[1], q[2]]);
            }
            p
        }
    };
    if spec.perturb > 0.0 {
        for p in &mut points {
            for x in p.iter_mut() {
                *x += spec.perturb * (2.0 * rng.random::<f64>() - 1.0);
            }
        }
    }
    points
}

fn uniform(rng: &mut ChaCha8Rng, side: f64) -> [f64; 3] {
    [0, 1, 2].map(|_| side * rng.random::<f64>())
}

/// The points as a point file, coordinates as the shortest decimals that
/// read back exactly.
pub fn to_text(points: &[[f64; 3]], header: &str) -> String {
    let mut out = format!("# {header}\n");
    for p in points {
        out.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    out
}

/// How the spheres of a weighted family get their radii (Laguerre cells).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Radii {
    /// Every sphere of this radius: must give the Voronoi cells.
    Equal(f64),
    /// `radius` times exp(sigma z), z a standard normal deviate.
    Lognormal { radius: f64, sigma: f64 },
    /// Uniform in [0, largest): many spheres hidden.
    Uniform { largest: f64 },
    /// Rock salt on a lattice of unit spacing: `small` where the sum of the
    /// rounded coordinates is even, `large` where odd.
    Parity { small: f64, large: f64 },
    /// The first sphere `big`, the others `rest`.
    OneBig { big: f64, rest: f64 },
}

impl Radii {
    /// The rule as a header line reads it: `radii log-normal 0.4:0.2`.
    pub fn describe(&self) -> String {
        match *self {
            Radii::Equal(r) => format!("radii equal {r}"),
            Radii::Lognormal { radius, sigma } => format!("radii log-normal {radius}:{sigma}"),
            Radii::Uniform { largest } => format!("radii uniform below {largest}"),
            Radii::Parity { small, large } => format!("radii parity {small}:{large}"),
            Radii::OneBig { big, rest } => format!("radii one {big}, the rest {rest}"),
        }
    }

    /// The log-normal radii of the matrix and the cross-checks: 0.4
    /// exp(0.2 z) at unit density (spheres may overlap).
    pub const LOGNORMAL: Radii = Radii::Lognormal {
        radius: 0.4,
        sigma: 0.2,
    };
}

/// The radii of `points` (from stream 1 of `seed`, so the points are
/// those of the unweighted family).
pub fn radii_of(radii: Radii, points: &[[f64; 3]], seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    points
        .iter()
        .enumerate()
        .map(|(i, p)| match radii {
            Radii::Equal(r) => r,
            Radii::Lognormal { radius, sigma } => {
                radius * (sigma * crate::packing::standard_normal(&mut rng)).exp()
            }
            Radii::Uniform { largest } => largest * rng.random::<f64>(),
            Radii::Parity { small, large } => {
                let sum: f64 = p.iter().map(|x| x.round()).sum();
                if (sum as i64).rem_euclid(2) == 0 {
                    small
                } else {
                    large
                }
            }
            Radii::OneBig { big, rest } => {
                if i == 0 {
                    big
                } else {
                    rest
                }
            }
        })
        .collect()
}

/// Spheres as an `x y z r` file, printed so they read back exactly.
pub fn to_sphere_text(points: &[[f64; 3]], radii: &[f64], header: &str) -> String {
    let mut out = format!("# {header}\n");
    for (p, r) in points.iter().zip(radii) {
        out.push_str(&format!("{} {} {} {r}\n", p[0], p[1], p[2]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(family: Family) -> Spec {
        Spec {
            family,
            n: 100,
            cells: 3,
            side: 2.0,
            perturb: 0.0,
            seed: 1,
        }
    }

    #[test]
    fn families_have_their_shape() {
        assert_eq!(generate(&spec(Family::Uniform)).len(), 100);
        assert_eq!(generate(&spec(Family::Fcc)).len(), 4 * 27);
        let sphere = generate(&spec(Family::Sphere));
        for p in &sphere[1..] {
            let r = ((p[0] - 1.0).powi(2) + (p[1] - 1.0).powi(2) + (p[2] - 1.0).powi(2)).sqrt();
            assert!((r - 1.0).abs() < 1e-15);
        }
        let twins = generate(&spec(Family::NearDuplicates));
        assert_eq!(twins.len(), 200);
        assert!(twins[0] != twins[1] && (twins[0][0] - twins[1][0]).abs() < 1e-14);
    }

    #[test]
    fn radii_follow_their_rule() {
        let points = generate(&Spec {
            side: 3.0,
            ..spec(Family::Sc)
        });
        let salt = radii_of(
            Radii::Parity {
                small: 0.4,
                large: 0.6,
            },
            &points,
            1,
        );
        for (p, r) in points.iter().zip(&salt) {
            let odd = (p[0] + p[1] + p[2]) as i64 % 2 == 1;
            assert_eq!(*r, if odd { 0.6 } else { 0.4 });
        }
        let lognormal = Radii::Lognormal {
            radius: 0.5,
            sigma: 0.2,
        };
        let r = radii_of(lognormal, &generate(&spec(Family::Uniform)), 1);
        assert!(r.iter().all(|&x| x > 0.0 && x.is_finite()));
        assert_eq!(r, radii_of(lognormal, &generate(&spec(Family::Uniform)), 1));
        let big = radii_of(
            Radii::OneBig {
                big: 2.0,
                rest: 0.3,
            },
            &points,
            1,
        );
        assert_eq!((big[0], big[1]), (2.0, 0.3));
    }

    #[test]
    fn text_reads_back_exactly() {
        let points = generate(&spec(Family::Uniform));
        let back: Vec<[f64; 3]> =
            crate::io::points::parse_points(&to_text(&points, "t"), "t").unwrap();
        assert_eq!(back, points);
    }

    #[test]
    fn headers_name_what_fixes_the_set_and_numbers_read_back() {
        assert_eq!(
            Spec::uniform(20000, 1.0, 1).describe(),
            "uniform, n 20000, side 1, seed 1"
        );
        assert_eq!(spec(Family::Sc).describe(), "sc, cells 3, side 2");
        let shaken = Spec {
            perturb: 0.01,
            ..spec(Family::Fcc)
        };
        assert_eq!(
            shaken.describe(),
            "fcc, cells 3, side 2, perturb 0.01, seed 1"
        );
        assert_eq!(Radii::LOGNORMAL.describe(), "radii log-normal 0.4:0.2");
        let points = [[0.0, 4.02485663664848, 0.1 + 0.2], [1e-17, 2.5e300, -3.0]];
        let text = to_text(&points, "h");
        assert_eq!(
            text.lines().nth(1).unwrap(),
            "0 4.02485663664848 0.30000000000000004"
        );
        let back: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(' ').map(|w| w.parse().unwrap()).collect())
            .collect();
        assert_eq!(back, points.map(|p| p.to_vec()));
    }
}
