//! Lattice blocks: the degenerate inputs every test and check leans on.

/// Cubic lattices with their basis in units of the cube side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cubic {
    Simple,
    BodyCentred,
    FaceCentred,
}

impl Cubic {
    pub fn basis(self) -> &'static [[f64; 3]] {
        match self {
            Cubic::Simple => &[[0.0, 0.0, 0.0]],
            Cubic::BodyCentred => &[[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]],
            Cubic::FaceCentred => &[
                [0.0, 0.0, 0.0],
                [0.5, 0.5, 0.0],
                [0.5, 0.0, 0.5],
                [0.0, 0.5, 0.5],
            ],
        }
    }

    /// Exact Voronoi cell volume for cube side `a`.
    pub fn cell_volume(self, a: f64) -> f64 {
        a * a * a / self.basis().len() as f64
    }

    /// Voronoi neighbours of a lattice site (facets of positive area).
    pub fn neighbour_count(self) -> usize {
        match self {
            Cubic::Simple => 6,
            Cubic::BodyCentred => 14,
            Cubic::FaceCentred => 12,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Cubic::Simple => "simple cubic",
            Cubic::BodyCentred => "bcc",
            Cubic::FaceCentred => "fcc",
        }
    }

    /// `cells`^3 unit cells of side `a`, points in [0, cells * a)^3.
    pub fn block(self, cells: usize, a: f64) -> Vec<[f64; 3]> {
        let mut points = Vec::new();
        for i in 0..cells {
            for j in 0..cells {
                for k in 0..cells {
                    for b in self.basis() {
                        points.push([
                            (i as f64 + b[0]) * a,
                            (j as f64 + b[1]) * a,
                            (k as f64 + b[2]) * a,
                        ]);
                    }
                }
            }
        }
        points
    }
}

/// A square grid of `n` x `n` points, spacing `a`.
pub fn square_grid(n: usize, a: f64) -> Vec<[f64; 2]> {
    (0..n * n)
        .map(|k| [(k % n) as f64 * a, (k / n) as f64 * a])
        .collect()
}

/// A triangular lattice of `n` rows of `n` points, nearest-neighbour distance
/// `a` (rows offset by a / 2, spaced a sqrt(3) / 2).
pub fn triangular_lattice(n: usize, a: f64) -> Vec<[f64; 2]> {
    let h = a * 3f64.sqrt() / 2.0;
    (0..n * n)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            let shift = if j % 2 == 1 { 0.5 * a } else { 0.0 };
            [i as f64 * a + shift, j as f64 * h]
        })
        .collect()
}
