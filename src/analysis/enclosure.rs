//! A verified enclosure of the solution of a dense linear system in
//! floating point (Rump's approach): with X an approximate inverse of A, a
//! proven bound beta < 1 on |I - X A| shows A nonsingular, and then
//! |x - x~|_inf <= |X r|_inf / (1 - beta) for the residual r = b - A x~.
//! Every rounding of the bound's own computation is covered by the
//! standard inner-product bound gamma_k = k u / (1 - k u) (Higham, §3.1),
//! so the enclosure holds for the exact A and b, not for their rounded
//! values, and for every A and b within the given input errors.

/// Unit roundoff of f64 (round to nearest).
const U: f64 = f64::EPSILON / 2.0;

/// gamma_k, rounded up (k u is exact; the division's rounding is covered
/// by the factor).
fn gamma(k: usize) -> f64 {
    let ku = k as f64 * U;
    ku / (1.0 - ku) * (1.0 + 4.0 * U)
}

/// An upper bound of the exact value of a sum of `k` non-negative terms
/// (products or sums of floats) computed as `s` in floating point; the
/// absolute part covers products that underflowed.
pub fn up(s: f64, k: usize) -> f64 {
    s * (1.0 + 2.0 * gamma(k + 2)) + (k + 2) as f64 * f64::MIN_POSITIVE
}

/// A bound on the rounding error of a floating-point sum of `terms`
/// products whose absolute values sum (in floating point) to `size`.
pub fn rounding_bound(size: f64, terms: usize) -> f64 {
    gamma(terms + 1) * up(size, terms)
}

/// The inverse of the row-major `n` x `n` matrix `a` by Gauss-Jordan
/// elimination with partial pivoting, or None if a pivot is zero.
fn inverse(n: usize, a: &[f64]) -> Option<Vec<f64>> {
    let w = 2 * n;
    let mut m = vec![0.0; n * w];
    for i in 0..n {
        m[i * w..i * w + n].copy_from_slice(&a[i * n..(i + 1) * n]);
        m[i * w + n + i] = 1.0;
    }
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| m[i * w + c].abs().total_cmp(&m[j * w + c].abs()))?;
        if m[p * w + c] == 0.0 || !m[p * w + c].is_finite() {
            return None;
        }
        if p != c {
            for k in 0..w {
                m.swap(p * w + k, c * w + k);
            }
        }
        let pivot = m[c * w + c];
        for k in 0..w {
            m[c * w + k] /= pivot;
        }
        for i in 0..n {
            let f = m[i * w + c];
            if i == c || f == 0.0 {
                continue;
            }
            for k in 0..w {
                m[i * w + k] -= f * m[c * w + k];
            }
        }
    }
    let mut x = vec![0.0; n * n];
    for i in 0..n {
        x[i * n..(i + 1) * n].copy_from_slice(&m[i * w + n..(i + 1) * w]);
    }
    Some(x)
}

/// y = M v for the row-major n x n matrix M.
fn apply(n: usize, m: &[f64], v: &[f64]) -> Vec<f64> {
    (0..n)
        .map(|i| (0..n).map(|k| m[i * n + k] * v[k]).sum())
        .collect()
}

/// Encloses the solutions of A x = b for every A with |A - a| <= a_err
/// and every b with |b - rhs| <= rhs_err (entrywise), `a` and `a_err`
/// row-major `n` x `n`: returns x~ and a radius e such that each of those
/// solutions lies within e of x~ in every component, or None when no bound
/// proves every such A nonsingular (singular or ill-conditioned).
pub fn enclose(
    n: usize,
    a: &[f64],
    a_err: &[f64],
    rhs: &[f64],
    rhs_err: &[f64],
) -> Option<(Vec<f64>, f64)> {
    let inputs = [a, a_err, rhs, rhs_err];
    if inputs.iter().any(|v| v.iter().any(|x| !x.is_finite())) {
        return None;
    }
    let x = inverse(n, a)?;
    let g = gamma(n + 1);
    // beta >= |I - X A|_inf over the whole interval of A.
    let mut beta: f64 = 0.0;
    for i in 0..n {
        let mut row = 0.0;
        for j in 0..n {
            let delta = if i == j { 1.0 } else { 0.0 };
            let (mut s, mut size, mut spread) = (delta, 0.0, 0.0);
            for k in 0..n {
                s -= x[i * n + k] * a[k * n + j];
                size += (x[i * n + k] * a[k * n + j]).abs();
                spread += x[i * n + k].abs() * a_err[k * n + j];
            }
            row += s.abs() + g * (up(size, n) + delta) + up(spread, n);
        }
        beta = beta.max(up(row, 4 * n));
    }
    if beta.is_nan() || beta >= 1.0 {
        return None;
    }
    // x~ = X rhs, refined once against the residual.
    let mut sol = apply(n, &x, rhs);
    let residual = |sol: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| rhs[i] - (0..n).map(|k| a[i * n + k] * sol[k]).sum::<f64>())
            .collect()
    };
    let correction = apply(n, &x, &residual(&sol));
    sol.iter_mut().zip(correction).for_each(|(s, c)| *s += c);
    // r_bound >= |b - A x~| over both intervals.
    let r = residual(&sol);
    let r_bound: Vec<f64> = (0..n)
        .map(|i| {
            let row = i * n..(i + 1) * n;
            let size = up(
                a[row.clone()]
                    .iter()
                    .zip(&sol)
                    .map(|(a, x)| (a * x).abs())
                    .sum(),
                n,
            );
            let spread = up(
                a_err[row].iter().zip(&sol).map(|(e, x)| e * x.abs()).sum(),
                n,
            );
            up(
                r[i].abs() + g * (size + rhs[i].abs()) + spread + rhs_err[i],
                8,
            )
        })
        .collect();
    let xr = (0..n)
        .map(|i| up((0..n).map(|k| x[i * n + k].abs() * r_bound[k]).sum(), n))
        .fold(0.0, f64::max);
    let radius = up(xr / ((1.0 - beta) * (1.0 - 2.0 * U)), 2);
    radius.is_finite().then_some((sol, radius))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_well_conditioned_system_is_enclosed_tightly() {
        // A = [[4, 1], [2, 3]], x = (1, -2): b = (2, -4).
        let a = [4.0, 1.0, 2.0, 3.0];
        let (x, e) = enclose(2, &a, &[0.0; 4], &[2.0, -4.0], &[0.0; 2]).unwrap();
        assert!(e < 1e-14, "{e}");
        assert!((x[0] - 1.0).abs() <= e && (x[1] + 2.0).abs() <= e);
    }

    #[test]
    fn input_errors_widen_the_enclosure_to_cover_them() {
        // x = b / 2 for A = 2; A within 1e-3 relative and b within 1e-3:
        // x in [0.999 / 2.002, 1.001 / 1.998].
        let (x, e) = enclose(1, &[2.0], &[2e-3], &[1.0], &[1e-3]).unwrap();
        assert!(x[0] - e <= 0.999 / 2.002 && x[0] + e >= 1.001 / 1.998);
        assert!(e < 3e-3);
    }

    #[test]
    fn singular_and_nearly_singular_matrices_are_refused() {
        let exact = [0.0; 4];
        assert!(enclose(2, &[1.0, 2.0, 2.0, 4.0], &exact, &[1.0, 2.0], &[0.0; 2]).is_none());
        // Singular within the input error: refused though its float is not.
        let a = [1.0, 1.0, 1.0, 1.0 + 1e-9];
        assert!(enclose(2, &a, &exact, &[1.0, 1.0], &[0.0; 2]).is_some());
        assert!(enclose(2, &a, &[1e-8; 4], &[1.0, 1.0], &[0.0; 2]).is_none());
        assert!(enclose(1, &[f64::NAN], &[0.0], &[1.0], &[0.0]).is_none());
    }

    /// Random well-posed systems: the exact solution of the rounded system
    /// (known, since b is built from it in exact integer arithmetic) lies in
    /// the enclosure.
    #[test]
    fn the_enclosure_holds_the_exact_solution() {
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 40) as i64 - (1 << 23)) as f64
        };
        for n in [3, 10, 40] {
            // Integer A (24-bit) and integer x (small): b = A x exactly.
            let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let xs: Vec<f64> = (0..n).map(|_| (next() / 1e5).round()).collect();
            let b: Vec<f64> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|k| a[i * n + k] as i128 * xs[k] as i128)
                        .sum::<i128>() as f64
                })
                .collect();
            // b rounded to f64 may be off by half an ulp: give that error.
            let err: Vec<f64> = b.iter().map(|v| v.abs() * U).collect();
            let (x, e) = enclose(n, &a, &vec![0.0; n * n], &b, &err).unwrap();
            for (xi, ti) in x.iter().zip(&xs) {
                assert!((xi - ti).abs() <= e, "n {n}: {xi} vs {ti}, radius {e}");
            }
        }
    }
}
