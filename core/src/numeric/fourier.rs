//! Truncated Fourier series of real periodic functions and the alternating frequency/time (AFT)
//! machinery of a harmonic balance: a series sampled on an even grid over one period, samples
//! projected back onto the harmonics (a DFT), the zeros of a series located to rounding, and the
//! coefficients of a function that is smooth on arcs and zero elsewhere integrated exactly on
//! those arcs (Gauss–Legendre), so that a balance with impacts stays smooth in its unknowns.

use std::f64::consts::PI;

use nalgebra::DMatrix;

use super::C64;
use super::tolerance;

/// A real periodic function of the angle θ with harmonics 0..=H:
/// q(θ) = c₀ + Σ_{k=1}^{H} Re(c_k e^{jkθ}), c₀ real (the mean).
#[derive(Debug, Clone, PartialEq)]
pub struct Series(pub Vec<C64>);

impl Series {
    /// The zero function with `h` harmonics.
    pub fn zeros(h: usize) -> Self {
        Series(vec![C64::new(0.0, 0.0); h + 1])
    }

    /// The highest harmonic H.
    pub fn harmonics(&self) -> usize {
        self.0.len() - 1
    }

    /// The mean c₀.
    pub fn mean(&self) -> f64 {
        self.0[0].re
    }

    /// q(θ), dq/dθ and d²q/dθ².
    pub fn at(&self, theta: f64) -> (f64, f64, f64) {
        let z1 = C64::new(theta.cos(), theta.sin());
        let mut z = C64::new(1.0, 0.0);
        let (mut q, mut d1, mut d2) = (self.0[0].re, 0.0, 0.0);
        for (k, c) in self.0.iter().enumerate().skip(1) {
            z *= z1;
            let t = *c * z;
            let k = k as f64;
            q += t.re;
            // d/dθ of Re(c e^{jkθ}) is Re(jk c e^{jkθ}) = −k Im(c e^{jkθ}).
            d1 -= k * t.im;
            d2 -= k * k * t.re;
        }
        (q, d1, d2)
    }

    /// The derivative dq/dθ as a series.
    pub fn derivative(&self) -> Series {
        Series(
            self.0
                .iter()
                .enumerate()
                .map(|(k, c)| C64::new(0.0, k as f64) * c)
                .collect(),
        )
    }

    /// The largest and the smallest value over the period, each at a zero of dq/dθ located to
    /// rounding (the grid only brackets them).
    pub fn extremes(&self, grid: &Grid) -> (f64, f64) {
        let (values, slopes) = grid.sample(self);
        let mut hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        for t in zeros(grid, &slopes, |t| {
            let (_, d1, d2) = self.at(t);
            (d1, d2)
        }) {
            let q = self.at(t).0;
            hi = hi.max(q);
            lo = lo.min(q);
        }
        (hi, lo)
    }
}

/// An even grid of n angles over one period, θ_i = 2πi/n, with the tables to sample a series
/// on it and to project samples onto harmonics 0..=H (the trapezoidal rule, exact for every
/// product of harmonics below n).
#[derive(Debug, Clone)]
pub struct Grid {
    pub theta: Vec<f64>,
    cos: Vec<f64>,
    sin: Vec<f64>,
    h: usize,
}

impl Grid {
    /// `n` angles for series of up to `h` harmonics (n > 2h, so the projection does not alias
    /// the harmonics it returns onto one another).
    pub fn new(n: usize, h: usize) -> Self {
        assert!(
            n > 2 * h,
            "a grid of {n} angles cannot resolve {h} harmonics"
        );
        let theta: Vec<f64> = (0..n).map(|i| 2.0 * PI * i as f64 / n as f64).collect();
        Grid {
            cos: theta.iter().map(|t| t.cos()).collect(),
            sin: theta.iter().map(|t| t.sin()).collect(),
            theta,
            h,
        }
    }

    pub fn len(&self) -> usize {
        self.theta.len()
    }

    pub fn is_empty(&self) -> bool {
        self.theta.is_empty()
    }

    /// cos kθ_i and sin kθ_i over the grid, from the tables (kθ_i is the table's angle k·i mod n).
    pub fn harmonic(&self, k: usize) -> impl Iterator<Item = (f64, f64)> + '_ {
        let n = self.len();
        let k = k % n;
        let mut m = 0;
        (0..n).map(move |_| {
            let out = (self.cos[m], self.sin[m]);
            m += k;
            if m >= n {
                m -= n;
            }
            out
        })
    }

    /// q and dq/dθ at every angle of the grid.
    pub fn sample(&self, s: &Series) -> (Vec<f64>, Vec<f64>) {
        let n = self.len();
        let mut q = vec![s.mean(); n];
        let mut d = vec![0.0; n];
        for (k, c) in s.0.iter().enumerate().skip(1) {
            let kf = k as f64;
            for ((qi, di), (co, si)) in q.iter_mut().zip(d.iter_mut()).zip(self.harmonic(k)) {
                *qi += c.re * co - c.im * si;
                *di -= kf * (c.re * si + c.im * co);
            }
        }
        (q, d)
    }

    /// The coefficients c₀ (the mean) and c_k = (2/n) Σ f_i e^{−jkθ_i}, k = 1..=H, of the
    /// samples `f`: the series of that many harmonics that interpolates them best.
    pub fn project(&self, f: &[f64]) -> Series {
        let n = self.len();
        let mut out = Series::zeros(self.h);
        out.0[0] = C64::new(f.iter().sum::<f64>() / n as f64, 0.0);
        for k in 1..=self.h {
            let (mut re, mut im) = (0.0, 0.0);
            for (v, (co, si)) in f.iter().zip(self.harmonic(k)) {
                re += v * co;
                im -= v * si;
            }
            out.0[k] = C64::new(re, im) * (2.0 / n as f64);
        }
        out
    }
}

/// Real coefficients of a series in the layout [c₀, Re c₁, Im c₁, …, Re c_H, Im c_H].
pub fn to_real(s: &Series) -> Vec<f64> {
    let mut out = vec![s.mean()];
    for c in &s.0[1..] {
        out.extend([c.re, c.im]);
    }
    out
}

impl Grid {
    /// The harmonics Ĝ_l = (2/n) Σ g_i e^{−jlθ_i}, l = 0..=2H, of the samples `g` (the range a
    /// product with a series of H harmonics reaches).
    pub fn wide_harmonics(&self, g: &[f64]) -> Vec<C64> {
        let n = self.len();
        (0..=2 * self.h)
            .map(|l| {
                let (mut re, mut im) = (0.0, 0.0);
                for (v, (co, si)) in g.iter().zip(self.harmonic(l)) {
                    re += v * co;
                    im -= v * si;
                }
                C64::new(re, im) * (2.0 / n as f64)
            })
            .collect()
    }

    /// `product_matrix` of the function sampled as `g` on the grid: the derivative of the
    /// harmonics of f(q(θ)) with respect to those of q, for g = ∂f/∂q (the AFT Jacobian).
    pub fn product_matrix(&self, g: &[f64]) -> DMatrix<f64> {
        product_matrix(&self.wide_harmonics(g), self.h)
    }
}

/// The matrix M that maps the real coefficients (`to_real`) of a series δq with `h` harmonics to
/// those of the first `h` harmonics of g·δq, given the harmonics Ĝ_l = (1/π) ∫ g e^{−jlθ} dθ,
/// l = 0..=2h, of g (so Ĝ₀ is twice its mean):
/// ∂F_k/∂Re c_m = (Ĝ_{k−m} + Ĝ_{k+m})/2, ∂F_k/∂Im c_m = j(Ĝ_{k−m} − Ĝ_{k+m})/2, with the
/// mean's row (k = 0) halved.
pub fn product_matrix(ghat: &[C64], h: usize) -> DMatrix<f64> {
    // Ĝ at any integer l, Ĝ_{−l} its conjugate.
    let at = |l: i64| {
        let z = ghat[l.unsigned_abs() as usize];
        if l < 0 { z.conj() } else { z }
    };
    let mut m = DMatrix::zeros(2 * h + 1, 2 * h + 1);
    let j = C64::new(0.0, 1.0);
    for k in 0..=h {
        let put = |m: &mut DMatrix<f64>, col: usize, z: C64| {
            if k == 0 {
                m[(0, col)] = 0.5 * z.re;
            } else {
                m[(2 * k - 1, col)] = z.re;
                m[(2 * k, col)] = z.im;
            }
        };
        let ki = k as i64;
        // The mean of δq: ∂F_k/∂c₀ = Ĝ_k.
        put(&mut m, 0, at(ki));
        for mm in 1..=h {
            let mi = mm as i64;
            let (lo, up) = (at(ki - mi), at(ki + mi));
            put(&mut m, 2 * mm - 1, (lo + up) * 0.5);
            put(&mut m, 2 * mm, j * (lo - up) * 0.5);
        }
    }
    m
}

/// d/dθ on the real coefficients of a series with `h` harmonics: (Re, Im) c_m → (−m Im, m Re).
pub fn derivative_matrix(h: usize) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(2 * h + 1, 2 * h + 1);
    for m in 1..=h {
        d[(2 * m - 1, 2 * m)] = -(m as f64);
        d[(2 * m, 2 * m - 1)] = m as f64;
    }
    d
}

/// The harmonics Ĝ_l = (1/π) ∫ χ e^{−jlθ} dθ, l = 0..=`lmax`, of the indicator χ of `arcs`
/// (in closed form: a product with it is `product_matrix` of these).
pub fn arc_harmonics(arcs: &[Arc], lmax: usize) -> Vec<C64> {
    let mut out = vec![C64::new(0.0, 0.0); lmax + 1];
    for a in arcs {
        out[0] += C64::new((a.hi - a.lo) / PI, 0.0);
        for (l, o) in out.iter_mut().enumerate().skip(1) {
            let l = l as f64;
            let e = |t: f64| C64::new((l * t).cos(), -(l * t).sin());
            // ∫ e^{−jlθ} dθ = (e^{−jl·hi} − e^{−jl·lo}) / (−jl).
            *o += (e(a.hi) - e(a.lo)) / C64::new(0.0, -l) / PI;
        }
    }
    out
}

/// The value at θ of each real coefficient's basis function (`to_real` layout): 1, then
/// cos mθ and −sin mθ (the parts of Re(c e^{jmθ})).
pub fn basis_at(theta: f64, h: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * h + 1);
    out.push(1.0);
    for m in 1..=h {
        let t = m as f64 * theta;
        out.extend([t.cos(), -t.sin()]);
    }
    out
}

/// The zeros in [0, 2π) of a smooth periodic function, given its samples on `grid` and the
/// function with its derivative: each sign change between neighbouring samples is refined by
/// Newton's method kept inside its bracket (bisection where Newton would leave it) to
/// `tolerance::FOURIER_ZERO_ANGLE`, in a few evaluations where Newton converges. Two zeros
/// between the same two samples (a grazing touch) are not seen; the function there is within a
/// sample's change of zero.
pub fn zeros(grid: &Grid, samples: &[f64], f: impl Fn(f64) -> (f64, f64)) -> Vec<f64> {
    let n = samples.len();
    let step = 2.0 * PI / n as f64;
    let mut out = Vec::new();
    for i in 0..n {
        let (fa, fb) = (samples[i], samples[(i + 1) % n]);
        if fa == 0.0 {
            out.push(grid.theta[i]);
            continue;
        }
        if fa * fb >= 0.0 {
            continue;
        }
        let (mut a, mut b) = (grid.theta[i], grid.theta[i] + step);
        let rising = fb > 0.0;
        let mut t = 0.5 * (a + b);
        for _ in 0..tolerance::FOURIER_ZERO_MAX_ITER {
            let (v, dv) = f(t);
            if v == 0.0 {
                break;
            }
            if (v > 0.0) == rising {
                b = t;
            } else {
                a = t;
            }
            // The bracket is closed: the last point evaluated is one of its ends, and a Newton
            // step that has converged lands on it again (below half an ulp); refused, it would
            // hand the zero to bisection from the bracket's middle, some 40 evaluations more.
            let newton = t - v / dv;
            let next = if dv != 0.0 && newton >= a && newton <= b {
                newton
            } else {
                0.5 * (a + b)
            };
            let moved = (next - t).abs();
            t = next;
            if moved <= tolerance::FOURIER_ZERO_ANGLE || b - a <= tolerance::FOURIER_ZERO_ANGLE {
                break;
            }
        }
        out.push(t.rem_euclid(2.0 * PI));
    }
    out
}

/// Adds to `acc` the coefficients (as `Grid::project` defines them: c₀ the mean, c_k with the
/// factor 2) of a function that is `f` on the arc [`lo`, `hi`] and zero elsewhere on the period,
/// by Gauss–Legendre on the arc with the nodes and weights `gl` (exact to rounding where `f` is
/// smooth on the arc: an impact force that jumps or kinks at the arc's ends is integrated as
/// accurately as a smooth one).
pub fn add_arc(
    acc: &mut Series,
    lo: f64,
    hi: f64,
    gl: &(Vec<f64>, Vec<f64>),
    f: impl Fn(f64) -> f64,
) {
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    if half <= 0.0 {
        return;
    }
    let h = acc.harmonics();
    for (&x, &w) in gl.0.iter().zip(&gl.1) {
        let t = mid + half * x;
        let v = w * half * f(t);
        acc.0[0].re += v / (2.0 * PI);
        let z1 = C64::new(t.cos(), -t.sin());
        let mut z = C64::new(1.0, 0.0);
        for k in 1..=h {
            z *= z1;
            acc.0[k] += z * (v / PI);
        }
    }
}

/// An arc of the period, from `lo` to `hi` (beyond 2π where it wraps), with what ends it at
/// each side (the tag of the zero there; `None` for an arc that is the whole period).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    pub lo: f64,
    pub hi: f64,
    pub lo_tag: Option<usize>,
    pub hi_tag: Option<usize>,
}

/// The arcs of the period where `inside` holds, from the zeros `breaks` (angle and a tag saying
/// whose zero it is) of the functions that bound it: each piece between consecutive zeros is
/// tested at its midpoint, and neighbouring pieces inside join.
pub fn arcs(mut breaks: Vec<(f64, usize)>, inside: impl Fn(f64) -> bool) -> Vec<Arc> {
    if breaks.is_empty() {
        return if inside(0.0) {
            vec![Arc {
                lo: 0.0,
                hi: 2.0 * PI,
                lo_tag: None,
                hi_tag: None,
            }]
        } else {
            Vec::new()
        };
    }
    breaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = breaks.len();
    let mut out: Vec<Arc> = Vec::new();
    for i in 0..n {
        let (lo, lo_tag) = breaks[i];
        let (hi, hi_tag) = if i + 1 < n {
            breaks[i + 1]
        } else {
            (breaks[0].0 + 2.0 * PI, breaks[0].1)
        };
        if hi > lo && inside(0.5 * (lo + hi)) {
            match out.last_mut() {
                Some(last) if last.hi == lo => {
                    last.hi = hi;
                    last.hi_tag = Some(hi_tag);
                }
                _ => out.push(Arc {
                    lo,
                    hi,
                    lo_tag: Some(lo_tag),
                    hi_tag: Some(hi_tag),
                }),
            }
        }
    }
    // The last piece may run on into the first across 2π.
    if out.len() > 1 {
        let (first, last) = (out[0], out[out.len() - 1]);
        if last.hi == first.lo + 2.0 * PI {
            out.pop();
            out[0] = Arc {
                lo: last.lo - 2.0 * PI,
                hi: first.hi,
                lo_tag: last.lo_tag,
                hi_tag: first.hi_tag,
            };
        }
    }
    out
}

/// Gauss–Legendre nodes and weights on [−1, 1]: Newton on the Legendre polynomial from
/// Tricomi's estimates of its roots.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < tolerance::GAUSS_NODE_ABS {
                break;
            }
        }
        nodes.push(x);
        weights.push(2.0 / ((1.0 - x * x) * dp * dp));
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn series() -> Series {
        Series(vec![
            C64::new(0.3, 0.0),
            C64::new(1.0, -0.4),
            C64::new(-0.2, 0.1),
            C64::new(0.05, 0.07),
            C64::new(0.0, -0.02),
        ])
    }

    #[test]
    fn a_series_value_slope_and_curvature_are_its_harmonics_differentiated() {
        // q = 0.3 + cos θ + 0.4 sin θ − 0.2 cos 2θ − 0.1 sin 2θ + 0.05 cos 3θ − 0.07 sin 3θ
        // + 0.02 sin 4θ (Re(c e^{jkθ}) = Re c·cos kθ − Im c·sin kθ), written out term by term.
        let terms = [
            (1.0f64, 1.0, 0.4),
            (2.0, -0.2, -0.1),
            (3.0, 0.05, -0.07),
            (4.0, 0.0, 0.02),
        ];
        let s = series();
        for theta in [0.0f64, 0.7, 2.9, 5.5] {
            let (mut v, mut d1, mut d2) = (0.3, 0.0, 0.0);
            for (k, a, b) in terms {
                let (c, sn) = ((k * theta).cos(), (k * theta).sin());
                v += a * c + b * sn;
                d1 += k * (-a * sn + b * c);
                d2 -= k * k * (a * c + b * sn);
            }
            let (q, q1, q2) = s.at(theta);
            assert!(
                (q - v).abs() < 1e-14 && (q1 - d1).abs() < 1e-13 && (q2 - d2).abs() < 1e-13,
                "θ = {theta}: {:?} against {:?}",
                (q, q1, q2),
                (v, d1, d2)
            );
        }
        // A grid has n > 2H angles, so it is never empty.
        let grid = Grid::new(9, 4);
        assert_eq!(grid.len(), 9);
        assert!(!grid.is_empty());
    }

    #[test]
    fn a_series_sampled_and_projected_comes_back_exactly() {
        let s = series();
        let grid = Grid::new(32, 4);
        let (q, d) = grid.sample(&s);
        let back = grid.project(&q);
        for (a, b) in s.0.iter().zip(&back.0) {
            assert!((a - b).norm() < 1e-15, "{a} {b}");
        }
        for (i, t) in grid.theta.iter().enumerate() {
            let (v, dv, _) = s.at(*t);
            assert!((v - q[i]).abs() < 1e-14 && (dv - d[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn the_dft_of_a_cubed_cosine_gives_three_quarters_and_one_quarter() {
        // (A cos θ)³ = (3/4)A³ cos θ + (1/4)A³ cos 3θ.
        let a: f64 = 1.7;
        let grid = Grid::new(16, 5);
        let f: Vec<f64> = grid.theta.iter().map(|t| (a * t.cos()).powi(3)).collect();
        let c = grid.project(&f);
        let want = [0.0, 0.75 * a.powi(3), 0.0, 0.25 * a.powi(3), 0.0, 0.0];
        for (k, w) in want.iter().enumerate() {
            assert!(
                (c.0[k] - C64::new(*w, 0.0)).norm() < 1e-14,
                "{k}: {}",
                c.0[k]
            );
        }
    }

    #[test]
    fn the_product_matrix_is_the_derivative_of_a_product_s_harmonics() {
        let h = 4;
        let grid = Grid::new(64, h);
        let g: Vec<f64> = grid
            .theta
            .iter()
            .map(|t| (t.cos() + 0.3 * (2.0 * t).sin()).exp())
            .collect();
        let dq = series();
        let (q, _) = grid.sample(&dq);
        let prod: Vec<f64> = g.iter().zip(&q).map(|(a, b)| a * b).collect();
        let direct = DVector::from_vec(to_real(&grid.project(&prod)));
        let via = grid.product_matrix(&g) * DVector::from_vec(to_real(&dq));
        assert!(
            (&direct - &via).amax() < 1e-13,
            "{}",
            (&direct - &via).amax()
        );
        // d/dθ of the series, on its real coefficients.
        let d = derivative_matrix(h) * DVector::from_vec(to_real(&dq));
        assert_eq!(d.as_slice(), to_real(&dq.derivative()).as_slice());
    }

    #[test]
    fn zeros_and_extremes_are_found_to_rounding() {
        // cos θ − 1/2 vanishes at π/3 and 5π/3.
        let grid = Grid::new(16, 1);
        let f: Vec<f64> = grid.theta.iter().map(|t| t.cos() - 0.5).collect();
        let z = zeros(&grid, &f, |t| (t.cos() - 0.5, -t.sin()));
        assert_eq!(z.len(), 2);
        let tol = tolerance::FOURIER_ZERO_ANGLE;
        assert!(
            (z[0] - PI / 3.0).abs() < tol && (z[1] - 5.0 * PI / 3.0).abs() < tol,
            "{z:?}"
        );
        // q = cos θ + 0.3 cos 2θ: the largest 1.3 at θ = 0, the smallest where cos θ = −1/1.2.
        let q = Series(vec![
            C64::new(0.0, 0.0),
            C64::new(1.0, 0.0),
            C64::new(0.3, 0.0),
        ]);
        let (hi, lo) = q.extremes(&Grid::new(16, 2));
        let c = -1.0 / 1.2;
        assert!((hi - 1.3).abs() < 1e-15);
        assert!((lo - (c + 0.3 * (2.0 * c * c - 1.0))).abs() < 1e-15, "{lo}");
    }

    #[test]
    fn a_zero_is_refined_by_newton_kept_in_its_bracket_in_a_few_evaluations() {
        use std::cell::Cell;
        let grid = Grid::new(64, 1);
        let tol = tolerance::FOURIER_ZERO_ANGLE;
        // cos θ − 0.3: Newton from the bracket's middle converges quadratically, in four
        // evaluations a zero (bisection alone would take some 40 to the same tolerance; so did
        // this code while it refused the converged step that lands on the bracket's end).
        let calls = Cell::new(0);
        let f: Vec<f64> = grid.theta.iter().map(|t| t.cos() - 0.3).collect();
        let z = zeros(&grid, &f, |t| {
            calls.set(calls.get() + 1);
            (t.cos() - 0.3, -t.sin())
        });
        let root = 0.3f64.acos();
        assert_eq!(z.len(), 2);
        assert!(
            (z[0] - root).abs() < tol && (z[1] - (2.0 * PI - root)).abs() < tol,
            "{z:?}"
        );
        assert!(calls.get() <= 10, "{} evaluations", calls.get());
        // atan(K sin(θ − θ0)) steps steeply at θ0, a fifth of a grid step past a sample: Newton
        // from the bracket's middle overshoots out of it (K·d ≈ 6 > 1.39), so bisection must
        // take those steps, and the zero is still found to the tolerance.
        let step = 2.0 * PI / 64.0;
        let (theta0, k) = (grid.theta[10] + 0.2 * step, 200.0);
        let g = |t: f64| {
            let x = k * (t - theta0).sin();
            (x.atan(), k * (t - theta0).cos() / (1.0 + x * x))
        };
        let samples: Vec<f64> = grid.theta.iter().map(|t| g(*t).0).collect();
        let z = zeros(&grid, &samples, g);
        assert_eq!(z.len(), 2, "{z:?}");
        assert!((z[0] - theta0).abs() < tol, "{} against {theta0}", z[0]);
        assert!((z[1] - (theta0 + PI)).abs() < 4.0 * tol, "{}", z[1]);
        // A sample exactly at zero is that zero, once: sin θ is 0 at θ = 0 exactly, and the
        // sign change from the last sample to it is not refined into a second zero at 2π.
        let s: Vec<f64> = grid.theta.iter().map(|t| t.sin()).collect();
        assert_eq!(s[0], 0.0);
        let z = zeros(&grid, &s, |t| (t.sin(), t.cos()));
        assert_eq!(z.len(), 2, "{z:?}");
        assert_eq!(z[0], 0.0);
        assert!((z[1] - PI).abs() < tol, "{z:?}");
    }

    #[test]
    fn arcs_join_across_a_break_inside_them_and_across_two_pi() {
        let arc = |lo: f64, hi: f64, lo_tag: usize, hi_tag: usize| Arc {
            lo,
            hi,
            lo_tag: Some(lo_tag),
            hi_tag: Some(hi_tag),
        };
        // Inside on (4, 2π) and [0, 2): the piece after the last break runs on into the first
        // piece, and the two are one arc from 4 − 2π to 2, given unsorted.
        let wraps = arcs(vec![(4.0, 7), (1.0, 8), (2.0, 9)], |t| {
            let t = t.rem_euclid(2.0 * PI);
            !(2.0..=4.0).contains(&t)
        });
        assert_eq!(wraps, [arc(4.0 - 2.0 * PI, 2.0, 7, 9)]);
        // Inside on (1, 3), with a break at 2 where it stays inside: one arc, 1 to 3.
        let joined = arcs(vec![(1.0, 7), (2.0, 8), (3.0, 9)], |t| t > 1.0 && t < 3.0);
        assert_eq!(joined, [arc(1.0, 3.0, 7, 9)]);
        // Inside on (1, 2) and (3, 5): two arcs, neither joined.
        let two = arcs(vec![(1.0, 7), (2.0, 8), (3.0, 9), (5.0, 6)], |t| {
            (t > 1.0 && t < 2.0) || (t > 3.0 && t < 5.0)
        });
        assert_eq!(two, [arc(1.0, 2.0, 7, 8), arc(3.0, 5.0, 9, 6)]);
        // One break and inside everywhere: the whole period from that break round to it.
        assert_eq!(
            arcs(vec![(1.0, 7)], |_| true),
            [arc(1.0, 1.0 + 2.0 * PI, 7, 7)]
        );
        // No break: the whole period, or nothing.
        let whole = Arc {
            lo: 0.0,
            hi: 2.0 * PI,
            lo_tag: None,
            hi_tag: None,
        };
        assert_eq!(arcs(Vec::new(), |_| true), [whole]);
        assert!(arcs(Vec::new(), |_| false).is_empty());
    }

    #[test]
    fn an_arc_s_harmonics_in_closed_form_match_its_quadrature() {
        let gl = gauss_legendre(24);
        // One arc, and one that wraps past 2π.
        let breaks = vec![(0.3, 0), (1.1, 1), (5.9, 0), (6.1, 1)];
        let got = arcs(breaks, |t| {
            let t = t.rem_euclid(2.0 * PI);
            (0.3..1.1).contains(&t) || (5.9..6.1).contains(&t)
        });
        assert_eq!(got.len(), 2);
        let (a, b) = (got[0], got[1]);
        assert_eq!(
            (a.lo, a.hi, a.lo_tag, a.hi_tag),
            (0.3, 1.1, Some(0), Some(1))
        );
        assert_eq!((b.lo, b.lo_tag, b.hi_tag), (5.9, Some(0), Some(1)));
        assert!((b.hi - 6.1).abs() < 1e-15);
        let closed = arc_harmonics(&got, 6);
        let mut quad = Series::zeros(6);
        for a in &got {
            add_arc(&mut quad, a.lo, a.hi, &gl, |_| 1.0);
        }
        // `add_arc` returns the mean (1/2π) where `arc_harmonics` carries 1/π at l = 0.
        assert!((closed[0].re - 2.0 * quad.0[0].re).abs() < 1e-15);
        for (l, (c, q)) in closed.iter().zip(&quad.0).enumerate().skip(1).take(6) {
            assert!((c - q).norm() < 1e-14, "{l}");
        }
    }

    #[test]
    fn gauss_legendre_with_n_nodes_integrates_degree_2n_minus_1_exactly() {
        // Every n the harmonic balance uses and a few more: n distinct nodes, each Newton from
        // its own estimate, in decreasing order, with weights that sum to the interval's length.
        for n in [1, 2, 3, 5, 8, 12, 13, 24, 48, 64] {
            let (x, w) = gauss_legendre(n);
            assert_eq!(x.len(), n);
            assert!(x.windows(2).all(|p| p[0] > p[1]), "n = {n}: {x:?}");
            assert!(x[0] < 1.0 && x[n - 1] > -1.0);
            assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14, "n = {n}");
            let even: f64 = x
                .iter()
                .zip(&w)
                .map(|(x, w)| w * x.powi(2 * n as i32 - 2))
                .sum();
            assert!(
                (even - 2.0 / (2 * n - 1) as f64).abs() < 1e-14,
                "n = {n}: {even}"
            );
        }
        let n = 12;
        let (x, w) = gauss_legendre(n);
        let odd: f64 = x
            .iter()
            .zip(&w)
            .map(|(x, w)| w * x.powi(2 * n as i32 - 1))
            .sum();
        assert!(odd.abs() < 1e-15);
    }
}
