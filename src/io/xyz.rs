//! Writing spheres as extended XYZ, the format OVITO, ASE and
//! [`crate::io::sample`] read.

use std::fmt::Write;

/// Spheres at `positions` with `radii` in the periodic cube of side
/// `side`, as one extended XYZ frame; `info` (`key=value` pairs) ends the
/// comment line. Every sphere is of type `X`, a neutral type (ASE's dummy
/// atom), not an element.
pub fn cube_xyz(positions: &[[f64; 3]], radii: &[f64], side: f64, info: &str) -> String {
    let l = side;
    let mut text = format!(
        "{}\nLattice=\"{l} 0 0 0 {l} 0 0 0 {l}\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\" {info}\n",
        positions.len()
    );
    for (p, r) in positions.iter().zip(radii) {
        writeln!(text, "X {} {} {} {r}", p[0], p[1], p[2]).expect("a String takes any text");
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::sample::read_sample;

    #[test]
    fn the_sample_reader_reads_back_what_is_written() {
        let positions = [[0.5, 1.25, 2.0], [3.0, 0.1, 1e-17]];
        let text = cube_xyz(&positions, &[0.5, 0.75], 4.0, "phi=0.1 seed=3");
        let path = std::env::temp_dir().join(format!("vorocage-xyz-{}.xyz", std::process::id()));
        std::fs::write(&path, &text).unwrap();
        let sample = read_sample(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(sample.positions, positions);
        assert_eq!(sample.diameters, Some(vec![1.0, 1.5]));
        assert_eq!(sample.sides, Some([4.0; 3]));
        assert!(text
            .lines()
            .nth(1)
            .unwrap()
            .ends_with("pbc=\"T T T\" phi=0.1 seed=3"));
    }
}
