//! Forward-mode automatic differentiation: a number with its derivative along one direction, and
//! the tiny `Real` trait the model's formulas are written against, so that one source of truth
//! (eqs. (12)-(16)) gives both the values and their exact derivatives.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the model's formulas need of a number: the four operations and constants.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant (derivative zero).
    fn cst(v: f64) -> Self;
    /// The value, without its derivative.
    fn value(self) -> f64;
}

impl Real for f64 {
    fn cst(v: f64) -> Self {
        v
    }
    fn value(self) -> f64 {
        self
    }
}

/// `v + d·ε` with ε² = 0: a value and its derivative with respect to one chosen input.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dual {
    pub v: f64,
    pub d: f64,
}

impl Dual {
    /// The input differentiated against: derivative one.
    pub fn var(v: f64) -> Self {
        Dual { v, d: 1.0 }
    }
}

impl Real for Dual {
    fn cst(v: f64) -> Self {
        Dual { v, d: 0.0 }
    }
    fn value(self) -> f64 {
        self.v
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        let v = self.v / o.v;
        Dual {
            v,
            d: (self.d - v * o.d) / o.v,
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            v: -self.v,
            d: -self.d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derivative_of_a_rational_function_is_exact() {
        // f(x) = (3x² − 1) / (x + 2), f'(x) = (3x² + 12x + 1) / (x + 2)².
        let f = |x: Dual| (Dual::cst(3.0) * x * x - Dual::cst(1.0)) / (x + Dual::cst(2.0));
        for x in [-1.5, 0.0, 0.7, 4.0] {
            let y = f(Dual::var(x));
            assert_eq!(y.v, (3.0 * x * x - 1.0) / (x + 2.0));
            let want = (3.0 * x * x + 12.0 * x + 1.0) / ((x + 2.0) * (x + 2.0));
            assert!((y.d - want).abs() <= 4.0 * f64::EPSILON * want.abs().max(1.0));
        }
        assert_eq!((-Dual::var(2.0)).d, -1.0);
    }

    #[test]
    fn each_operation_carries_a_derivative_along_any_direction() {
        // Derivatives neither 0 nor 1 on both sides, so no rule hides behind x·1 or x + 0:
        // u = 3 + 2ε, w = −1.5 + ε/4, each result against the rule written out.
        let (u, w) = (Dual { v: 3.0, d: 2.0 }, Dual { v: -1.5, d: 0.25 });
        assert_eq!(u + w, Dual { v: 1.5, d: 2.25 });
        assert_eq!(u - w, Dual { v: 4.5, d: 1.75 });
        assert_eq!(
            u * w,
            Dual {
                v: -4.5,
                d: 2.0 * -1.5 + 3.0 * 0.25
            }
        );
        let q = u / w;
        assert_eq!(q.v, -2.0);
        let quotient_rule = (2.0 * -1.5 - 3.0 * 0.25) / (-1.5 * -1.5);
        assert!((q.d - quotient_rule).abs() <= 2.0 * f64::EPSILON * quotient_rule.abs());
        assert_eq!(-u, Dual { v: -3.0, d: -2.0 });
        assert_eq!(Real::value(u), 3.0);
        assert_eq!(Dual::cst(2.5), Dual { v: 2.5, d: 0.0 });
        assert_eq!(<f64 as Real>::value(-2.5), -2.5);
        assert_eq!(<f64 as Real>::cst(-2.5), -2.5);
    }
}
