//! Exact integer arithmetic on f64 coordinates: a set of floats scaled by a
//! common power of two is a set of integers, so exact decisions need only
//! big-integer products and sums, never a gcd.

use num_bigint::BigInt;
use num_traits::{Float, Zero};

/// The smallest binary exponent of the non-zero values (0 when there are
/// none): every value is an integer multiple of 2^lowest.
pub fn lowest_exponent<'a>(values: impl IntoIterator<Item = &'a f64>) -> i16 {
    values
        .into_iter()
        .filter(|x| **x != 0.0)
        .map(|x| x.integer_decode().1)
        .min()
        .unwrap_or(0)
}

/// x / 2^lowest, exactly (`lowest` at most x's exponent).
pub fn scaled_integer(x: f64, lowest: i16) -> BigInt {
    if x == 0.0 {
        return BigInt::zero();
    }
    let (mantissa, e, sign) = x.integer_decode();
    BigInt::from(sign) * (BigInt::from(mantissa) << (e - lowest) as usize)
}

pub fn dot_int(u: &[BigInt; 3], v: &[BigInt; 3]) -> BigInt {
    &u[0] * &v[0] + &u[1] * &v[1] + &u[2] * &v[2]
}

pub fn cross_int(u: &[BigInt; 3], v: &[BigInt; 3]) -> [BigInt; 3] {
    [
        &u[1] * &v[2] - &u[2] * &v[1],
        &u[2] * &v[0] - &u[0] * &v[2],
        &u[0] * &v[1] - &u[1] * &v[0],
    ]
}

pub fn det3_int(a: &[BigInt; 3], b: &[BigInt; 3], c: &[BigInt; 3]) -> BigInt {
    dot_int(a, &cross_int(b, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_is_exact() {
        let values = [0.75, -3.0, 0.0, 1e-3];
        let lowest = lowest_exponent(&values);
        for &x in &values {
            let back = scaled_integer(x, lowest)
                .to_string()
                .parse::<f64>()
                .unwrap()
                * 2f64.powi(lowest as i32);
            assert_eq!(back, x);
        }
        let u = [1, 2, 3].map(BigInt::from);
        let v = [4, 5, 6].map(BigInt::from);
        assert_eq!(dot_int(&u, &v), BigInt::from(32));
        assert_eq!(cross_int(&u, &v), [-3, 6, -3].map(BigInt::from));
    }
}
