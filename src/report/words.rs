//! Words of the text outputs.

/// `n` and the noun, plural unless `n` is 1: "1 cell", "3 cells".
pub fn count(n: impl Into<u64>, noun: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_is_singular_and_every_other_count_plural() {
        assert_eq!(count(1u32, "cell"), "1 cell");
        assert_eq!(count(0u32, "cluster"), "0 clusters");
        assert_eq!(count(12u64, "Laguerre cell"), "12 Laguerre cells");
    }
}
