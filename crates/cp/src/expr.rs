//! Linear expressions over model variables.

use std::ops::{Add, Mul, Neg, Sub};

use crate::{BoolVar, IntVar};

/// `Σ coef·var + offset`. Build with `From` and the arithmetic operators.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LinearExpr {
    /// `(coefficient, variable)` pairs; a variable may appear more than once.
    pub terms: Vec<(i64, IntVar)>,
    /// Constant term.
    pub offset: i64,
}

impl LinearExpr {
    /// The constant `c`.
    pub fn constant(c: i64) -> LinearExpr {
        LinearExpr {
            terms: Vec::new(),
            offset: c,
        }
    }

    /// `Σ vars`.
    pub fn sum(vars: impl IntoIterator<Item = IntVar>) -> LinearExpr {
        LinearExpr {
            terms: vars.into_iter().map(|v| (1, v)).collect(),
            offset: 0,
        }
    }

    /// Add `coef·var`.
    pub fn add_term(&mut self, coef: i64, var: IntVar) -> &mut Self {
        self.terms.push((coef, var));
        self
    }

    /// The same expression with equal variables merged and zero coefficients dropped,
    /// terms sorted by variable.
    pub fn normalized(&self) -> LinearExpr {
        let mut terms = self.terms.clone();
        terms.sort_by_key(|&(_, v)| v);
        let mut out: Vec<(i64, IntVar)> = Vec::with_capacity(terms.len());
        for (c, v) in terms {
            match out.last_mut() {
                Some((c0, v0)) if *v0 == v => *c0 += c,
                _ => out.push((c, v)),
            }
        }
        out.retain(|&(c, _)| c != 0);
        LinearExpr {
            terms: out,
            offset: self.offset,
        }
    }
}

impl From<IntVar> for LinearExpr {
    fn from(v: IntVar) -> Self {
        LinearExpr {
            terms: vec![(1, v)],
            offset: 0,
        }
    }
}

impl From<BoolVar> for LinearExpr {
    fn from(b: BoolVar) -> Self {
        b.as_int().into()
    }
}

impl From<i64> for LinearExpr {
    fn from(c: i64) -> Self {
        LinearExpr::constant(c)
    }
}

impl<T: Into<LinearExpr>> Add<T> for LinearExpr {
    type Output = LinearExpr;
    fn add(mut self, rhs: T) -> LinearExpr {
        let rhs = rhs.into();
        self.terms.extend(rhs.terms);
        self.offset += rhs.offset;
        self
    }
}

impl<T: Into<LinearExpr>> Sub<T> for LinearExpr {
    type Output = LinearExpr;
    fn sub(self, rhs: T) -> LinearExpr {
        self + (-rhs.into())
    }
}

impl Neg for LinearExpr {
    type Output = LinearExpr;
    fn neg(self) -> LinearExpr {
        self * -1
    }
}

impl Mul<i64> for LinearExpr {
    type Output = LinearExpr;
    fn mul(mut self, k: i64) -> LinearExpr {
        for t in &mut self.terms {
            t.0 *= k;
        }
        self.offset *= k;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_and_normalisation() {
        let (x, y) = (IntVar(0), IntVar(1));
        let e = (LinearExpr::from(x) + y) * 2 - x + 5;
        let n = e.normalized();
        assert_eq!(n.terms, vec![(1, x), (2, y)]);
        assert_eq!(n.offset, 5);
        let z = (LinearExpr::from(x) - x).normalized();
        assert!(z.terms.is_empty());
    }
}
