//! The linearized engine of eqs. (12)-(17): the pressure constants C1, C2, the 4×4 state matrix of
//! eqs. (5), (6), (12), and the transfer functions of the block diagram (Fig. 3) as ratios of
//! polynomials in s.

use nalgebra::{DMatrix, Dim, Matrix, Matrix4, StorageMut, linalg::Schur};
use serde::Serialize;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::load::{Circuit, Coupled, Load, Parts};
use super::params::{ParamName, Params};
use crate::numeric::Real;
use crate::numeric::poly::{C64, Poly, Rational, aberth_cold};
use crate::numeric::tolerance;

/// The linear model of one parameter set.
#[derive(Debug, Clone)]
pub struct Linear {
    /// C1 of eq. (13) with T_1 = T_h, Pa/m³.
    pub c1: f64,
    /// C2 of eq. (13) with T_2 = T_k, Pa/m³.
    pub c2: f64,
    /// Eq. (12): P − P0 = dp_dx · x + dp_dy · y, Pa/m.
    pub dp_dx: f64,
    pub dp_dy: f64,
    /// State matrix for the state (x, ẋ, y, ẏ), eqs. (5), (6), (12).
    pub state: Matrix4<f64>,
    /// G1 = Y / (−ΔP).
    pub g1: Rational,
    /// G2 = ΔP / Y.
    pub g2: Rational,
    /// X = −ΔP·H1 + Y·H2.
    pub h1: Rational,
    pub h2: Rational,
    /// The open loop L = G1·G2 (eq. (17): 1 + L = 0 is the characteristic equation).
    pub open_loop: Rational,
    /// The displacer's own dynamics D_d = m_d s² + (b + b_d) s + k_d (eq. (14)), which multiplies
    /// the 4th-order characteristic polynomial in the numerator of 1 + L.
    pub d_d: Poly,
    /// det(sI − A)·m_d·m_p: the closed-loop characteristic polynomial of eqs. (14)-(16); with a
    /// load, of the loaded machine (times the leading coefficient of the load's D).
    pub characteristic: Poly,
    /// The loaded machine's state matrix, when a load is driven (`Linear::loaded`): `state`
    /// then stays the engine's own block, and the poles are this matrix's eigenvalues.
    pub loaded_state: Option<DMatrix<f64>>,
}

/// The linearized pressure of eqs. (12), (13), in any `Real` (f64 for the model, `Dual` for its
/// derivatives: one formula for both).
#[derive(Debug, Clone, Copy)]
struct Pressure<R> {
    c1: R,
    c2: R,
    dp_dx: R,
    dp_dy: R,
}

impl<R: Real> Pressure<R> {
    fn of(q: &[R; 14]) -> Self {
        let g = |n: ParamName| q[n as usize];
        let (a, a_r, p0, t_h, t_k) = (
            g(ParamName::A),
            g(ParamName::AR),
            g(ParamName::P0),
            g(ParamName::TH),
            g(ParamName::TK),
        );
        // Eq. (8) at equilibrium fixes the gas inventory: mR = P0 (V_h0/T_h + V_k0/T_k).
        // Eq. (13) then gives C_i = mR / S² / T_i = P0 / (S T_i).
        let s = g(ParamName::VH0) / t_h + g(ParamName::VK0) / t_k;
        let c1 = p0 / (s * t_h);
        let c2 = p0 / (s * t_k);
        Pressure {
            c1,
            c2,
            dp_dx: c1 * a - c2 * a + c2 * a_r, // eq. (12)
            dp_dy: c2 * (a - a_r),
        }
    }
}

impl Pressure<f64> {
    fn new(p: &Params) -> Self {
        Pressure::of(&p.array())
    }
}

/// The state matrix for the state (x, ẋ, y, ẏ), eqs. (5), (6), (12).
pub fn state_matrix(p: &Params) -> Matrix4<f64> {
    let Pressure { dp_dx, dp_dy, .. } = Pressure::new(p);
    let a_p = p.a - p.a_r;
    let (m_d, m_p, b) = (p.m_d, p.m_p, p.b);
    #[rustfmt::skip]
    let state = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -(dp_dx * p.a_r + p.k_d) / m_d, -(b + p.b_d) / m_d, -dp_dy * p.a_r / m_d, b / m_d,
        0.0, 0.0, 0.0, 1.0,
        -dp_dx * a_p / m_p, b / m_p, -(dp_dy * a_p + p.k_p) / m_p, -(b + p.b_p) / m_p,
    );
    state
}

/// The closed-loop characteristic polynomial, ascending coefficients: the determinant of
/// eqs. (14)-(16) with ΔP substituted,
/// | D_d + A_r·dp_dx        −b s + A_r·dp_dy       |
/// | −b s + (A−A_r)·dp_dx   D_p + (A−A_r)·dp_dy    |,
/// expanded by hand: this is the hot path of every sweep.
pub fn characteristic(p: &Params) -> [f64; 5] {
    characteristic_of(&p.array())
}

/// `characteristic` of parameters in any `Real`, indexed by `ParamName as usize`: with `Dual`
/// numbers, the coefficients' exact derivatives along the direction seeded.
pub fn characteristic_of<R: Real>(q: &[R; 14]) -> [R; 5] {
    let g = |n: ParamName| q[n as usize];
    let pr = Pressure::of(q);
    let (a, a_r, b) = (g(ParamName::A), g(ParamName::AR), g(ParamName::B));
    let a_p = a - a_r;
    let (p2, p1, p0) = (
        g(ParamName::MD),
        b + g(ParamName::BD),
        g(ParamName::KD) + a_r * pr.dp_dx,
    );
    let (q2, q1, q0) = (
        g(ParamName::MP),
        b + g(ParamName::BP),
        g(ParamName::KP) + a_p * pr.dp_dy,
    );
    let (r1, r0) = (-b, a_r * pr.dp_dy);
    let (t1, t0) = (-b, a_p * pr.dp_dx);
    [
        p0 * q0 - r0 * t0,
        p1 * q0 + p0 * q1 - (r0 * t1 + r1 * t0),
        p2 * q0 + p1 * q1 + p0 * q2 - r1 * t1,
        p2 * q1 + p1 * q2,
        p2 * q2,
    ]
}

/// The loaded machine's characteristic polynomial, ascending: D·det₀ + N·(D_d + A_r·∂P/∂x) for
/// the load's dynamic stiffness N/D (`Load::stiffness`) — the determinant of eqs. (14)-(16) with
/// the piston's D_p grown by N/D, times D. The bare engine's without a load.
pub fn loaded_characteristic(p: &Params, load: &Load) -> Poly {
    let det = Poly::new(characteristic(p).to_vec());
    let Some((n, d)) = load.stiffness() else {
        return det;
    };
    let pr = Pressure::new(p);
    let displacer = Poly::quadratic(p.m_d, p.b + p.b_d, p.k_d + pr.dp_dx * p.a_r);
    &(&d * &det) + &(&n * &displacer)
}

/// The constants of eqs. (12), (13), for the serialized model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Coefficients {
    pub c1_pa_per_m3: f64,
    pub c2_pa_per_m3: f64,
    pub dp_dx_pa_per_m: f64,
    pub dp_dy_pa_per_m: f64,
}

impl Linear {
    pub fn new(p: &Params) -> Self {
        let Pressure {
            c1,
            c2,
            dp_dx,
            dp_dy,
        } = Pressure::new(p);
        let a_p = p.a - p.a_r;
        let (m_d, b) = (p.m_d, p.b);
        let state = state_matrix(p);

        // Eqs. (14), (15): D_d X = A_r (−ΔP) + b s Y, D_p Y = (A − A_r)(−ΔP) + b s X.
        let d_d = Poly::quadratic(m_d, b + p.b_d, p.k_d);
        let d_p = Poly::quadratic(p.m_p, b + p.b_p, p.k_p);
        let bs = Poly::new(vec![0.0, b]);
        let bs_sq = &bs * &bs;
        let g1 = Rational::new(&d_d.scale(a_p) + &bs.scale(p.a_r), &(&d_p * &d_d) - &bs_sq);
        // Eq. (16) with X eliminated through eq. (14).
        let g2 = Rational::new(
            &bs.scale(dp_dx) + &d_d.scale(dp_dy),
            &d_d + &Poly::constant(dp_dx * p.a_r),
        );
        let h1 = Rational::new(Poly::constant(p.a_r), d_d.clone());
        let h2 = Rational::new(bs.clone(), d_d.clone());
        let open_loop = &g1 * &g2;

        let characteristic = Poly::new(characteristic(p).to_vec());

        Linear {
            c1,
            c2,
            dp_dx,
            dp_dy,
            state,
            g1,
            g2,
            h1,
            h2,
            open_loop,
            d_d,
            characteristic,
            loaded_state: None,
        }
    }

    /// The machine with its load: the load's force −(N/D)·Y joins the piston block, so in G1 the
    /// piston's D_p becomes D_p + N/D (G2, the gas, is unchanged), the characteristic polynomial
    /// becomes D·det₀ + N·(D_d + A_r·∂P/∂x), and the state matrix gains the load's states.
    /// No load: `Linear::new`, to the bit.
    pub fn loaded(p: &Params, load: &Load) -> Self {
        let mut lin = Linear::new(p);
        if let Some((n, d)) = load.stiffness() {
            lin.g1 = Rational::new(&lin.g1.num * &d, &(&lin.g1.den * &d) + &(&n * &lin.d_d));
            lin.open_loop = &lin.g1 * &lin.g2;
            lin.characteristic = loaded_characteristic(p, load);
            lin.loaded_state = Some(loaded_state_matrix(p, load));
        }
        lin
    }

    pub fn coefficients(&self) -> Coefficients {
        Coefficients {
            c1_pa_per_m3: self.c1,
            c2_pa_per_m3: self.c2,
            dp_dx_pa_per_m: self.dp_dx,
            dp_dy_pa_per_m: self.dp_dy,
        }
    }

    /// The bare engine's closed-loop poles: eigenvalues of the state matrix, or where the QR
    /// iteration stalls, the roots of the characteristic polynomial by Aberth–Ehrlich. `None` when
    /// neither converges or the matrix is not finite, and for a loaded machine, whose poles are
    /// more than four (`machine_poles`).
    pub fn poles(&self) -> Option<[C64; 4]> {
        if self.loaded_state.is_some() {
            return None;
        }
        state_eigenvalues(&self.state).or_else(|| {
            let z = aberth_cold(&self.characteristic)?;
            z.try_into().ok()
        })
    }

    /// Every closed-loop pole of the machine, the load's included: the loaded state matrix's
    /// eigenvalues (balanced), or the roots of its characteristic polynomial where the QR
    /// iteration stalls; the bare engine's four without a load.
    pub fn machine_poles(&self) -> Option<Vec<C64>> {
        let Some(m) = &self.loaded_state else {
            return self.poles().map(|z| z.to_vec());
        };
        eigenvalues(m.clone()).or_else(|| self.characteristic.roots())
    }

    /// L(jw).
    pub fn loop_at(&self, w: f64) -> C64 {
        self.open_loop.eval_jw(w)
    }
}

/// Eigenvalues of a 4×4 real matrix, balanced first so that rows and columns of very different
/// scale (N/m against kg) do not cost accuracy.
pub fn state_eigenvalues(m: &Matrix4<f64>) -> Option<[C64; 4]> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut b = *m;
    balance(&mut b);
    let schur = Schur::try_new(b, f64::EPSILON, tolerance::EIGEN_MAX_ITER)?;
    let e = schur.complex_eigenvalues();
    let out = [e[0], e[1], e[2], e[3]];
    if out.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return None;
    }
    Some(out)
}

/// Eigenvalues of a square real matrix of any size, balanced first as `state_eigenvalues`.
pub fn eigenvalues(mut m: DMatrix<f64>) -> Option<Vec<C64>> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    balance(&mut m);
    let schur = Schur::try_new(m, f64::EPSILON, tolerance::EIGEN_MAX_ITER)?;
    let out: Vec<C64> = schur.complex_eigenvalues().iter().copied().collect();
    if out.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return None;
    }
    Some(out)
}

/// The loaded machine's state matrix: the engine's (x, ẋ, y, ẏ) of eqs. (5), (6), (12), then the
/// load's own states — an alternator's charge q (with a capacitor) and current i (with an
/// inductance; without one the current follows the velocity), a coupled mass's position z and
/// velocity ż. A damper adds no state: its b_load joins the piston's damping.
pub fn loaded_state_matrix(p: &Params, load: &Load) -> DMatrix<f64> {
    let engine = state_matrix(p);
    let n = 4 + load.states();
    let mut m = DMatrix::from_fn(
        n,
        n,
        |i, j| if i < 4 && j < 4 { engine[(i, j)] } else { 0.0 },
    );
    let m_p = p.m_p;
    const VY: usize = 3;
    const Y: usize = 2;
    match load.parts() {
        Parts::None => {}
        Parts::Damper(b_load) => m[(VY, VY)] -= b_load / m_p,
        Parts::Alternator(Circuit { k, r_c, l, r_l, c }) => {
            let r = r_c + r_l;
            match (l > 0.0, c) {
                // L di/dt = K ẏ − R i; the piston feels −K i.
                (true, None) => {
                    m[(VY, 4)] = -k / m_p;
                    m[(4, VY)] = k / l;
                    m[(4, 4)] = -r / l;
                }
                // q at 4, i at 5: dq/dt = i, L di/dt = K ẏ − R i − q/C.
                (true, Some(c)) => {
                    m[(VY, 5)] = -k / m_p;
                    m[(4, 5)] = 1.0;
                    m[(5, VY)] = k / l;
                    m[(5, 4)] = -1.0 / (l * c);
                    m[(5, 5)] = -r / l;
                }
                // i = K ẏ / R: a damper of K²/R.
                (false, None) => m[(VY, VY)] -= k * k / (r * m_p),
                // i = (K ẏ − q/C) / R = dq/dt.
                (false, Some(c)) => {
                    m[(VY, VY)] -= k * k / (r * m_p);
                    m[(VY, 4)] = k / (r * c * m_p);
                    m[(4, VY)] = k / r;
                    m[(4, 4)] = -1.0 / (r * c);
                }
            }
        }
        Parts::Coupled(Coupled { m: ml, k, c }) => {
            // The spring pulls the piston by −k (y − z), the load mass by k (y − z) − c ż.
            m[(VY, Y)] -= k / m_p;
            m[(VY, 4)] = k / m_p;
            m[(4, 5)] = 1.0;
            m[(5, Y)] = k / ml;
            m[(5, 4)] = -k / ml;
            m[(5, 5)] = -c / ml;
        }
    }
    m
}

/// Diagonal similarity scaling by powers of two (Parlett–Reinsch), which leaves the eigenvalues
/// exactly unchanged.
fn balance<D: Dim, S: StorageMut<f64, D, D>>(m: &mut Matrix<f64, D, D, S>) {
    let n = m.nrows();
    for _ in 0..tolerance::BALANCE_MAX_ITER {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs();
                    r += m[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let s = c + r;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc > rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                done = false;
                for j in 0..n {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn one_plus_loop_numerator_is_displacer_dynamics_times_characteristic_polynomial() {
        let lin = Linear::new(&presets::b10b().params);
        let lhs = &(&lin.open_loop.den + &lin.open_loop.num);
        let rhs = &lin.d_d * &lin.characteristic;
        assert_eq!(lhs.degree(), 6);
        for (l, r) in lhs.coef().iter().zip(rhs.coef()) {
            assert!((l - r).abs() <= 1e-10 * r.abs().max(1e-30), "{l} vs {r}");
        }
    }

    #[test]
    fn characteristic_polynomial_is_the_state_matrix_determinant() {
        let p = presets::b10b().params;
        let lin = Linear::new(&p);
        let poles = lin.poles().unwrap();
        for z in poles {
            let v = lin.characteristic.eval(z);
            let scale = lin.characteristic.leading() * z.norm().powi(4);
            assert!(v.norm() < 1e-9 * scale, "residual {v} at {z}");
        }
    }

    /// The b10b state matrix through a diagonal similarity far from balanced (its eigenvalues
    /// unchanged), as parameters of very different scales give.
    fn skewed() -> Matrix4<f64> {
        skewed_by([1.0, 3e5, 1e-4, 7e3])
    }

    fn skewed_by(d: [f64; 4]) -> Matrix4<f64> {
        let m = state_matrix(&presets::b10b().params);
        Matrix4::from_fn(|i, j| m[(i, j)] * d[j] / d[i])
    }

    /// Off-diagonal sums of column i and row i.
    fn sums(m: &Matrix4<f64>, i: usize) -> (f64, f64) {
        let off = (0..4).filter(|&j| j != i);
        (
            off.clone().map(|j| m[(j, i)].abs()).sum(),
            off.map(|j| m[(i, j)].abs()).sum(),
        )
    }

    #[test]
    fn balancing_is_an_exact_power_of_two_similarity_that_no_further_doubling_improves() {
        // Skewed both ways, so that rows are scaled up and down.
        for d in [
            [1.0, 3e5, 1e-4, 7e3],
            [1.0, 1.0 / 3e5, 1e4, 1.0 / 7e3],
            [5e3, 1.0, 1.0, 2e-3],
        ] {
            balanced_as_documented(skewed_by(d));
        }
    }

    fn balanced_as_documented(m: Matrix4<f64>) {
        let mut b = m;
        balance(&mut b);
        assert_ne!(b, m, "the skewed matrix is rescaled");
        diagonal_and_pair_products_unchanged(&m, &b);
        for i in 0..4 {
            for j in 0..4 {
                // Each entry scaled by a power of two.
                if m[(i, j)] != 0.0 {
                    let k = (b[(i, j)] / m[(i, j)]).log2();
                    assert_eq!(k, k.round(), "({i}, {j})");
                }
            }
        }
        no_power_of_two_improves(&b);
        // Already balanced: left as it is.
        let mut again = b;
        balance(&mut again);
        assert_eq!(again, b);
    }

    /// D⁻¹ M D with D of powers of two: the diagonal and each pair's product exactly unchanged.
    fn diagonal_and_pair_products_unchanged(m: &Matrix4<f64>, b: &Matrix4<f64>) {
        for i in 0..4 {
            assert_eq!(b[(i, i)], m[(i, i)]);
            for j in 0..4 {
                assert_eq!(b[(i, j)] * b[(j, i)], m[(i, j)] * m[(j, i)], "({i}, {j})");
            }
        }
    }

    /// The documented end state: scaling any row i up and column i down (or the other way) by any
    /// power of two would not cut the row's and column's off-diagonal sum by 5 %.
    fn no_power_of_two_improves(b: &Matrix4<f64>) {
        for i in 0..4 {
            let (c, r) = sums(b, i);
            if c == 0.0 || r == 0.0 {
                continue;
            }
            for k in 1..=60 {
                for f in [2f64.powi(k), 2f64.powi(-k)] {
                    assert!(
                        c * f + r / f >= 0.95 * (c + r),
                        "row {i}: c {c:e}, r {r:e}, f {f:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn random_matrices_end_balanced_with_their_products_unchanged() {
        // Entries of scales 1e-17 … 1e17 (the Monte Carlo's generator, fixed seed), a fifth of
        // them 0.
        use crate::analysis::monte_carlo::{generator, uniform};
        let mut rng = generator(0x5eed, 0);
        let mut next = || uniform(&mut rng);
        for _ in 0..300 {
            let scale: Vec<f64> = (0..4).map(|_| 10f64.powf(16.0 * next() - 8.0)).collect();
            let overall = 10f64.powf(18.0 * next() - 9.0);
            let m = Matrix4::from_fn(|i, j| {
                let (v, keep) = (2.0 * next() - 1.0, next() < 0.8);
                if keep {
                    v * scale[i] / scale[j] * overall
                } else {
                    0.0
                }
            });
            let mut b = m;
            balance(&mut b);
            diagonal_and_pair_products_unchanged(&m, &b);
            no_power_of_two_improves(&b);
        }
    }

    #[test]
    fn eigenvalues_of_a_badly_scaled_matrix_are_those_of_the_well_scaled_one() {
        let sorted = |z: [C64; 4]| {
            let mut z = z.to_vec();
            z.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
            z
        };
        let want = sorted(state_eigenvalues(&state_matrix(&presets::b10b().params)).unwrap());
        let got = sorted(state_eigenvalues(&skewed()).unwrap());
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() <= 1e-9 * w.norm(), "{g} against {w}");
        }
        let mut bad = skewed();
        for v in [f64::NAN, f64::INFINITY] {
            bad[(1, 2)] = v;
            assert_eq!(state_eigenvalues(&bad), None, "{v}");
        }
    }
}
