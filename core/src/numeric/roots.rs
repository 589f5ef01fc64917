//! Root finding on a bracket: Brent's method (the `roots` crate) to `tolerance::ROOT_REL` of the
//! bracket's scale, and bisection on a predicate for brackets whose ends are not strict sign changes.

use super::tolerance;

/// Brent's method stops when the bracket is below `tolerance::ROOT_REL` of the range's scale, or
/// the function is exactly zero.
struct RelConvergence {
    abs: f64,
}

impl roots::Convergency<f64> for RelConvergence {
    fn is_root_found(&mut self, y: f64) -> bool {
        y == 0.0
    }
    fn is_converged(&mut self, x1: f64, x2: f64) -> bool {
        (x1 - x2).abs() <= self.abs
    }
    fn is_iteration_limit_reached(&mut self, iter: usize) -> bool {
        iter >= tolerance::ROOT_MAX_ITER
    }
}

/// The root of `f` between `a` and `b` to `tolerance::ROOT_REL` of `scale` — or to a few units in
/// the last place of the ends, where that is coarser (a bracket cannot shrink below them, and
/// asking for less would only run out of iterations) — or `None` when `f` does not change sign
/// strictly between them (or the iteration fails).
pub fn brent(f: impl FnMut(f64) -> f64, a: f64, b: f64, scale: f64) -> Option<f64> {
    let ulps = 4.0 * f64::EPSILON * a.abs().max(b.abs());
    let mut conv = RelConvergence {
        abs: (tolerance::ROOT_REL * scale.abs())
            .max(ulps)
            .max(f64::MIN_POSITIVE),
    };
    roots::find_root_brent(a, b, f, &mut conv).ok()
}

/// Where `on_a_side` stops holding between `a` (where it is taken to hold, unevaluated: the end may
/// be marginal) and `b`, by bisection to `tolerance::ROOT_REL` of the larger end.
pub fn bisect(mut on_a_side: impl FnMut(f64) -> bool, mut a: f64, mut b: f64) -> f64 {
    for _ in 0..tolerance::ROOT_MAX_ITER {
        let m = 0.5 * (a + b);
        if on_a_side(m) {
            a = m;
        } else {
            b = m;
        }
        if (b - a).abs() <= tolerance::ROOT_REL * a.abs().max(b.abs()) {
            break;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_a_root_to_the_relative_tolerance() {
        let r = brent(|x| x * x - 2.0, 1.0, 2.0, 2.0).unwrap();
        assert!((r - 2f64.sqrt()).abs() <= 2.0 * tolerance::ROOT_REL * 2.0);
        assert_eq!(brent(|x| x * x + 1.0, -1.0, 1.0, 1.0), None);
    }

    #[test]
    fn bisection_finds_where_a_predicate_flips() {
        let r = bisect(|x| x < 0.3, 0.0, 1.0);
        assert!((r - 0.3).abs() <= 2.0 * tolerance::ROOT_REL);
        let r = bisect(|x| x > 0.3, 1.0, 0.0);
        assert!((r - 0.3).abs() <= 2.0 * tolerance::ROOT_REL);
    }
}
