//! Small helpers on `[f64; 3]`: enough for circumcentres and areas.

pub type Vec3 = [f64; 3];

#[inline]
pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn scale(a: &Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub fn norm2(a: &Vec3) -> f64 {
    dot(a, a)
}

#[inline]
pub fn midpoint(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        0.5 * (a[0] + b[0]),
        0.5 * (a[1] + b[1]),
        0.5 * (a[2] + b[2]),
    ]
}

/// Centre of the sphere through a, b, c, d (a non-degenerate tetrahedron).
/// Computed relative to `a`, with the adaptive-exact orientation as the
/// denominator so that flat-ish tetrahedra lose as little as possible.
pub fn circumcentre(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> Vec3 {
    let (ba, ca, da) = (sub(b, a), sub(c, a), sub(d, a));
    let det = super::predicates::orient3d_value(a, b, c, d);
    let num = add(
        &add(
            &scale(&cross(&ca, &da), norm2(&ba)),
            &scale(&cross(&da, &ba), norm2(&ca)),
        ),
        &scale(&cross(&ba, &ca), norm2(&da)),
    );
    add(a, &scale(&num, 0.5 / det))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcentre_of_unit_tetrahedron() {
        let c = circumcentre(
            &[0.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &[0.0, 1.0, 0.0],
            &[0.0, 0.0, 1.0],
        );
        assert_eq!(c, [0.5, 0.5, 0.5]);
    }
}
