//! A periodic triclinic box in LAMMPS's restricted form: edge vectors
//! a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz); fractional
//! coordinates, lattice shifts, widths and the minimum image.

use super::vector::{sub, Vec3};

/// A triclinic box: its sides lx, ly, lz and tilts xy, xz, yz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triclinic {
    pub sides: [f64; 3],
    pub tilts: [f64; 3],
}

impl Triclinic {
    /// The box's volume, lx ly lz.
    pub fn volume(&self) -> f64 {
        self.sides.iter().product()
    }

    /// The fractional coordinates of `p`: p = s0 a + s1 b + s2 c.
    pub fn fractional(&self, p: &Vec3) -> Vec3 {
        let ([lx, ly, lz], [xy, xz, yz]) = (self.sides, self.tilts);
        let s2 = p[2] / lz;
        let s1 = (p[1] - yz * s2) / ly;
        let s0 = (p[0] - xy * s1 - xz * s2) / lx;
        [s0, s1, s2]
    }

    /// `p` moved by `n` lattice vectors: p + n0 a + n1 b + n2 c.
    pub fn shifted(&self, p: &Vec3, n: [f64; 3]) -> Vec3 {
        let ([lx, ly, lz], [xy, xz, yz]) = (self.sides, self.tilts);
        [
            p[0] + n[0] * lx + n[1] * xy + n[2] * xz,
            p[1] + n[1] * ly + n[2] * yz,
            p[2] + n[2] * lz,
        ]
    }

    /// The box's thickness across each pair of parallel faces (the faces
    /// s_k = 0 and s_k = 1 lie that far apart).
    pub fn thickness(&self) -> Vec3 {
        let ([lx, ly, lz], [xy, xz, yz]) = (self.sides, self.tilts);
        // The rows of the inverse of the upper triangular matrix (a b c).
        let rows = [
            [
                1.0 / lx,
                -xy / (lx * ly),
                (xy * yz - xz * ly) / (lx * ly * lz),
            ],
            [0.0, 1.0 / ly, -yz / (ly * lz)],
            [0.0, 0.0, 1.0 / lz],
        ];
        rows.map(|r| 1.0 / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt())
    }

    /// `p` wrapped into the box by whole lattice vectors.
    pub fn wrap(&self, p: &Vec3) -> Vec3 {
        let n = self.fractional(p).map(|s| -s.floor());
        self.shifted(p, n)
    }

    /// b - a under the minimum image: the fractional difference rounded to
    /// whole lattice vectors. Exact for pairs closer than half the smallest
    /// width: their fractional differences are all below 1/2.
    pub fn min_image(&self, a: &Vec3, b: &Vec3) -> Vec3 {
        let d = sub(b, a);
        let n = self.fractional(&d).map(|s| -s.round());
        self.shifted(&d, n)
    }
}
