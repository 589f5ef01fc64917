//! End stops over a periodic motion: where a one-sided spring–damper stop (`Engine::stop_forces`)
//! pushes on a motion given as a Fourier series, the harmonics of its force, and their derivatives
//! with respect to the motion's harmonics — the stops' part of the multi-harmonic balance.
//!
//! The contact arcs' ends are located on the series to rounding and the force is integrated on
//! the arcs, not sampled: a damped stop's force jumps where contact starts, and a sampled jump
//! would make the harmonics (and Newton's residual) move in steps as the motion changes.

use nalgebra::DMatrix;
use std::f64::consts::PI;

use crate::numeric::C64;
use crate::numeric::fourier::{
    Arc, Grid, Series, add_arc, arc_harmonics, arcs, basis_at, product_matrix, zeros,
};

/// Tags of a contact arc's ends: where the mass touches the stop, where the push falls to zero.
const TOUCH: usize = 0;
const LIFT: usize = 1;

/// A pair of stops at ±`limit`: stiffness `k` beyond it, damping `c`, pushing only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopLaw {
    pub limit: f64,
    pub k: f64,
    pub c: f64,
}

/// One stop's contact over the period: its side (+1 the upper stop) and the arcs where it pushes.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    pub side: f64,
    pub arcs: Vec<Arc>,
}

impl StopLaw {
    /// The push k·(side·q − limit) + c·ω·side·dq/dθ of the stop on side `side` at θ, with its
    /// θ-derivative (the force on the mass is −side·push where it is positive and q is past
    /// the stop).
    pub fn push(&self, q: &Series, w: f64, side: f64, theta: f64) -> (f64, f64) {
        let (v, d1, d2) = q.at(theta);
        (
            self.k * (side * v - self.limit) + self.c * w * side * d1,
            self.k * side * d1 + self.c * w * side * d2,
        )
    }

    /// Where the stops push on the motion `q` at frequency `w`, given q and dq/dθ sampled on
    /// `grid`: on each side, the arcs where both the depth side·q − limit and the push are
    /// positive. A side with no sample past its stop is left out (a touch between two samples
    /// would be a graze within a sample's travel of it).
    pub fn contacts(
        &self,
        grid: &Grid,
        q: &Series,
        samples: (&[f64], &[f64]),
        w: f64,
    ) -> Vec<Contact> {
        let (val, der) = samples;
        let mut out = Vec::new();
        for side in [1.0, -1.0] {
            let depth: Vec<f64> = val.iter().map(|v| side * v - self.limit).collect();
            if depth.iter().all(|v| *v < 0.0) {
                continue;
            }
            let push: Vec<f64> = depth
                .iter()
                .zip(der)
                .map(|(dep, d1)| self.k * dep + self.c * w * side * d1)
                .collect();
            let depth_at = |t: f64| {
                let (v, d1, _) = q.at(t);
                (side * v - self.limit, side * d1)
            };
            let push_at = |t: f64| self.push(q, w, side, t);
            let mut breaks: Vec<(f64, usize)> = zeros(grid, &depth, depth_at)
                .into_iter()
                .map(|t| (t, TOUCH))
                .collect();
            breaks.extend(zeros(grid, &push, push_at).into_iter().map(|t| (t, LIFT)));
            let inside = |t: f64| depth_at(t).0 > 0.0 && push_at(t).0 > 0.0;
            let arcs = arcs(breaks, inside);
            if !arcs.is_empty() {
                out.push(Contact { side, arcs });
            }
        }
        out
    }

    /// The harmonics 0..=H (H those of `q`) of the stops' force −side·push on the `contacts`,
    /// by Gauss–Legendre (nodes and weights `gl`) on each arc, where the force is smooth.
    pub fn force(
        &self,
        contacts: &[Contact],
        q: &Series,
        w: f64,
        gl: &(Vec<f64>, Vec<f64>),
    ) -> Series {
        let mut out = Series::zeros(q.harmonics());
        for ct in contacts {
            for a in &ct.arcs {
                add_arc(&mut out, a.lo, a.hi, gl, |t| {
                    -ct.side * self.push(q, w, ct.side, t).0.max(0.0)
                });
            }
        }
        out
    }

    /// The derivative of `force`'s harmonics (H of them) with respect to the real coefficients
    /// of q (`fourier::to_real` layout); `derivative` is d/dθ on those coefficients. Inside the
    /// arcs the force −side·push moves by −(k·δq + c·ω·δq′): a product with the arcs' indicator,
    /// in closed form (`fourier::arc_harmonics`). An arc's end where the mass touches moves with
    /// the motion (by −δq/q′ there) while the force there is −c·ω·q′, not zero: that end adds
    /// ∓c·ω·δq(θ_b)·e^{−jkθ_b} (the q′ cancels). An end where the push falls to zero adds nothing.
    pub fn jacobian(
        &self,
        contacts: &[Contact],
        w: f64,
        h: usize,
        derivative: &DMatrix<f64>,
    ) -> DMatrix<f64> {
        let all: Vec<Arc> = contacts
            .iter()
            .flat_map(|c| c.arcs.iter().copied())
            .collect();
        let chi = product_matrix(&arc_harmonics(&all, 2 * h), h);
        let cw = self.c * w;
        let mut m = -(&chi * self.k + &chi * derivative * cw);
        if cw == 0.0 {
            return m;
        }
        for a in &all {
            for (theta, tag, sign) in [(a.lo, a.lo_tag, -1.0), (a.hi, a.hi_tag, 1.0)] {
                if tag != Some(TOUCH) {
                    continue;
                }
                let phi = basis_at(theta, h);
                for k in 0..=h {
                    let e = C64::new((k as f64 * theta).cos(), -(k as f64 * theta).sin());
                    for (col, f) in phi.iter().enumerate() {
                        let v = sign * cw * f;
                        if k == 0 {
                            m[(0, col)] += v / (2.0 * PI);
                        } else {
                            m[(2 * k - 1, col)] += v * e.re / PI;
                            m[(2 * k, col)] += v * e.im / PI;
                        }
                    }
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::fourier::{derivative_matrix, gauss_legendre, to_real};
    use crate::numeric::roots::forward_jacobian;
    use nalgebra::DVector;

    /// A motion with a few harmonics that runs past both stops at ±1.
    fn motion() -> Series {
        Series(vec![
            C64::new(0.05, 0.0),
            C64::new(1.1, 0.2),
            C64::new(0.03, -0.02),
            C64::new(-0.04, 0.01),
        ])
    }

    /// Stops at ±1 of stiffness 50 and damping `c`.
    fn stops(c: f64) -> StopLaw {
        StopLaw {
            limit: 1.0,
            k: 50.0,
            c,
        }
    }

    /// q = A cos θ, with a second harmonic of zero.
    fn cosine(a: f64) -> Series {
        Series(vec![
            C64::new(0.0, 0.0),
            C64::new(a, 0.0),
            C64::new(0.0, 0.0),
        ])
    }

    #[test]
    fn an_undamped_stop_on_a_cosine_gives_its_closed_form_harmonics() {
        // q = A cos θ against k·(|q| − 1)⁺: on the arc |θ| < α (cos α = 1/A) the force is
        // −k(A cos θ − 1); the pair's first harmonic is −A·N(A) with the dead zone's describing
        // function N(A) = (2k/π)(α − sin α cos α), and the mean and even harmonics cancel.
        let a = 1.3;
        let law = stops(0.0);
        let q = cosine(a);
        let grid = Grid::new(64, 2);
        let (v, d) = grid.sample(&q);
        let c = law.contacts(&grid, &q, (&v, &d), 1.0);
        assert_eq!(c.len(), 2);
        let f = law.force(&c, &q, 1.0, &gauss_legendre(48));
        let al = (1.0 / a).acos();
        let exact = -a * 2.0 * law.k / PI * (al - al.sin() * al.cos());
        assert!(
            (f.0[1].re - exact).abs() < 1e-12 * exact.abs(),
            "{:?} {exact}",
            f.0[1]
        );
        assert!(f.0[1].im.abs() < 1e-12 && f.mean().abs() < 1e-12 && f.0[2].norm() < 1e-12);
    }

    /// q = A cos θ + B sin 2θ, its slope and its curvature, written out.
    fn cosine_and_double(a: f64, b: f64, theta: f64) -> (f64, f64, f64) {
        (
            a * theta.cos() + b * (2.0 * theta).sin(),
            -a * theta.sin() + 2.0 * b * (2.0 * theta).cos(),
            -a * theta.cos() - 4.0 * b * (2.0 * theta).sin(),
        )
    }

    #[test]
    fn a_stops_push_and_its_slope_are_the_spring_and_the_damper_on_the_motion() {
        let (a, b) = (1.3, 0.4);
        // Re(−jB e^{j2θ}) = B sin 2θ.
        let q = Series(vec![
            C64::new(0.0, 0.0),
            C64::new(a, 0.0),
            C64::new(0.0, -b),
        ]);
        let law = stops(0.7);
        let w = 3.0;
        for theta in [0.3, 2.0, 4.5] {
            let (v, d1, d2) = cosine_and_double(a, b, theta);
            for side in [1.0, -1.0] {
                let (p, dp) = law.push(&q, w, side, theta);
                let want = 50.0 * (side * v - 1.0) + 0.7 * 3.0 * side * d1;
                let want_slope = 50.0 * side * d1 + 0.7 * 3.0 * side * d2;
                assert!((p - want).abs() < 1e-12 * want.abs(), "{p} {want}");
                assert!(
                    (dp - want_slope).abs() < 1e-12 * want_slope.abs(),
                    "{dp} {want_slope}"
                );
            }
        }
    }

    /// The root in [lo, hi] of f, which changes sign there, by bisection to the last bit.
    fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
        let rising = f(hi) > 0.0;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (f(mid) > 0.0) == rising {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn a_damped_stops_arc_runs_from_the_touch_to_where_the_push_falls_to_zero() {
        // q = A cos θ: the upper stop is touched where A cos θ = 1 on the way up (θ = −α,
        // cos α = 1/A) and pushes until k(A cos θ − 1) − cωA sin θ falls to zero before θ = α;
        // the lower stop mirrors it half a period on (touch at π − α).
        let a = 2.0;
        let law = stops(4.0);
        let w = 2.0;
        let q = cosine(a);
        let grid = Grid::new(64, 2);
        let (v, d) = grid.sample(&q);
        let contacts = law.contacts(&grid, &q, (&v, &d), w);
        let alpha = (1.0 / a).acos();
        let lift = bisect(
            |t| law.k * (a * t.cos() - 1.0) - law.c * w * a * t.sin(),
            0.0,
            alpha,
        );
        // The lift comes more than a grid step before the depth's own zero at α.
        assert!(lift < alpha - 0.1, "{lift} {alpha}");
        let wrap = |t: f64| t.rem_euclid(2.0 * PI);
        let near = |x: f64, y: f64| {
            let d = wrap(x - y);
            d.min(2.0 * PI - d) < 1e-13
        };
        assert_eq!(contacts.len(), 2);
        for (ct, side, shift) in [(&contacts[0], 1.0, 0.0), (&contacts[1], -1.0, PI)] {
            assert_eq!(ct.side, side);
            assert_eq!(ct.arcs.len(), 1, "{:?}", ct.arcs);
            let arc = ct.arcs[0];
            assert!(
                near(arc.lo, shift - alpha) && near(arc.hi, shift + lift),
                "side {side}: {arc:?} against {} to {}",
                wrap(shift - alpha),
                wrap(shift + lift)
            );
            assert_eq!((arc.lo_tag, arc.hi_tag), (Some(TOUCH), Some(LIFT)));
            assert!(arc.hi > arc.lo);
        }
        // A motion that stays short of the stops touches neither.
        let short = cosine(0.9);
        let (v, d) = grid.sample(&short);
        assert!(law.contacts(&grid, &short, (&v, &d), w).is_empty());
    }

    #[test]
    fn the_stops_jacobian_is_the_derivative_of_their_harmonics() {
        let law = StopLaw {
            limit: 1.0,
            k: 40.0,
            c: 0.7,
        };
        let (w, h) = (2.0, 3);
        let grid = Grid::new(128, h);
        let gl = gauss_legendre(48);
        let q0 = motion();
        let harmonics = |u: &DVector<f64>| {
            let mut q = Series::zeros(h);
            q.0[0] = C64::new(u[0], 0.0);
            for k in 1..=h {
                q.0[k] = C64::new(u[2 * k - 1], u[2 * k]);
            }
            let (v, d) = grid.sample(&q);
            let c = law.contacts(&grid, &q, (&v, &d), w);
            DVector::from_vec(to_real(&law.force(&c, &q, w, &gl)))
        };
        let u = DVector::from_vec(to_real(&q0));
        let (v, d) = grid.sample(&q0);
        let c = law.contacts(&grid, &q0, (&v, &d), w);
        // Each stop touched once per period, the damped touch a jump of the force.
        assert_eq!(c.iter().map(|c| c.arcs.len()).collect::<Vec<_>>(), [1, 1]);
        let exact = law.jacobian(&c, w, h, &derivative_matrix(h));
        let r = harmonics(&u);
        let fd = forward_jacobian(harmonics, &u, &r, 1e-7);
        let scale = fd.amax();
        assert!(
            (&exact - &fd).amax() < 1e-5 * scale,
            "{:.3e} of {scale:.3e}",
            (&exact - &fd).amax()
        );
    }
}
