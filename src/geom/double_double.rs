//! Double-double arithmetic (about 106 bits): enough to compute the
//! circumcentre of a nearly flat cell accurately, where plain f64 loses all
//! digits to cancellation.

#[derive(Clone, Copy, Debug)]
pub struct Dd {
    hi: f64,
    lo: f64,
}

impl Dd {
    pub fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// a - b, exactly.
    pub fn diff(a: f64, b: f64) -> Dd {
        let s = a - b;
        let bb = s - a;
        let err = (a - (s - bb)) - (b + bb);
        Dd { hi: s, lo: err }
    }

    pub fn value(self) -> f64 {
        self.hi + self.lo
    }

    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd {
            hi: s,
            lo: (a - (s - bb)) + (b - bb),
        }
    }

    fn renormalise(hi: f64, lo: f64) -> Dd {
        let s = hi + lo;
        Dd {
            hi: s,
            lo: lo - (s - hi),
        }
    }

    pub fn add(self, o: Dd) -> Dd {
        let s = Dd::two_sum(self.hi, o.hi);
        let t = Dd::two_sum(self.lo, o.lo);
        let s = Dd::renormalise(s.hi, s.lo + t.hi);
        Dd::renormalise(s.hi, s.lo + t.lo)
    }

    pub fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    pub fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }

    pub fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let err = self.hi.mul_add(o.hi, -p);
        Dd::renormalise(p, err + (self.hi * o.lo + self.lo * o.hi))
    }

    pub fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul(Dd::from(q2)));
        let q3 = r.hi / o.hi;
        Dd::renormalise(q1, q2).add(Dd::from(q3))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_what_f64_loses() {
        let x = Dd::from(1.0).add(Dd::from(1e-20));
        assert_eq!(x.sub(Dd::from(1.0)).value(), 1e-20);
        let d = Dd::diff(0.1, 0.3);
        // 0.1 - 0.3 in f64 is inexact; the pair holds the exact difference.
        assert_eq!(d.add(Dd::from(0.3)).value(), 0.1);
        let q = Dd::from(1.0).div(Dd::from(3.0));
        assert!((q.mul(Dd::from(3.0)).sub(Dd::from(1.0))).value().abs() < 1e-30);
    }
}
