//! What the load's tests share: the API called as a host calls it, the b10b engine as numbers,
//! and the loaded machine's state matrix written out from the paper's eqs. (5), (6), (12) and each
//! load's own equations, with its eigenvalues by nalgebra and a bisection written here.
#![allow(dead_code)]

use nalgebra::DMatrix;
use serde_json::{Value, json};
use stirling_lab::api::{Context, call_named};
use stirling_lab::model::presets;
use stirling_lab::numeric::{C64, Stop};

/// How close the core's poles are to the eigenvalues computed here, relative to their size.
pub const POLE_REL: f64 = 1e-8;

pub fn call(op: &str, body: Value) -> (u16, Value) {
    let r = call_named(
        op,
        body.to_string().as_bytes(),
        &Context::default(),
        &Stop::never(),
    );
    (r.status, serde_json::from_slice(&r.body).unwrap())
}

pub fn analysis(body: Value) -> Value {
    let (status, v) = call("analysis", body);
    assert_eq!(status, 200, "{v}");
    v
}

/// The b10b engine's parameters, SI, as a name → value map.
pub fn b10b() -> serde_json::Map<String, Value> {
    let v = serde_json::to_value(presets::b10b().params.values()).unwrap();
    v.as_object().unwrap().clone()
}

/// The load a test writes: the piston's force and the load's own states.
#[derive(Clone, Copy)]
pub enum TestLoad {
    None,
    Damper(f64),
    /// K, R_c, L, R_l, C.
    Alternator(f64, f64, f64, f64, Option<f64>),
    /// mass, stiffness, damping.
    Smd(f64, f64, f64),
}

impl TestLoad {
    pub fn json(self) -> Value {
        match self {
            TestLoad::None => json!({"kind": "none"}),
            TestLoad::Damper(b) => json!({"kind": "damper", "b_load": b}),
            TestLoad::Alternator(k, rc, l, rl, c) => {
                let mut v = json!({"kind": "alternator", "motor_constant_n_per_a": k,
                    "coil_resistance_ohm": rc, "inductance_h": l, "load_resistance_ohm": rl});
                if let Some(c) = c {
                    v["capacitance_f"] = json!(c);
                }
                v
            }
            TestLoad::Smd(m, k, c) => json!({"kind": "spring_mass_damper", "mass_kg": m,
                "stiffness_n_per_m": k, "damping_n_s_per_m": c}),
        }
    }
}

/// The loaded machine's state matrix, written out: the engine's states (x, ẋ, y, ẏ) by eqs. (5),
/// (6) with the linearized pressure of eqs. (12), (13), then the load's.
pub fn state_matrix(p: &serde_json::Map<String, Value>, load: TestLoad) -> DMatrix<f64> {
    let g = |k: &str| p[k].as_f64().unwrap();
    let (a, a_r, b, b_d, b_p) = (g("a"), g("a_r"), g("b"), g("b_d"), g("b_p"));
    let (k_d, k_p, m_d, m_p) = (g("k_d"), g("k_p"), g("m_d"), g("m_p"));
    let (p0, t_h, t_k, v_h0, v_k0) = (g("p0"), g("t_h"), g("t_k"), g("v_h0"), g("v_k0"));
    // Eq. (8) at equilibrium: mR = P0·S, S = V_h0/T_h + V_k0/T_k; eq. (13): C_i = mR/(S² T_i).
    let s = v_h0 / t_h + v_k0 / t_k;
    let (c1, c2) = (p0 / (s * t_h), p0 / (s * t_k));
    // Eq. (12): P − P0 = (C1 A − C2 (A − A_r)) x + C2 (A − A_r) y.
    let dp_dx = c1 * a - c2 * (a - a_r);
    let dp_dy = c2 * (a - a_r);
    let extra = match load {
        TestLoad::None | TestLoad::Damper(_) => 0,
        TestLoad::Alternator(_, _, l, _, c) => usize::from(l > 0.0) + usize::from(c.is_some()),
        TestLoad::Smd(..) => 2,
    };
    let n = 4 + extra;
    let mut m = DMatrix::zeros(n, n);
    // m_d ẍ = −k_d x − (b + b_d) ẋ + b ẏ − A_r ΔP
    m[(0, 1)] = 1.0;
    m[(1, 0)] = (-k_d - a_r * dp_dx) / m_d;
    m[(1, 1)] = -(b + b_d) / m_d;
    m[(1, 2)] = -a_r * dp_dy / m_d;
    m[(1, 3)] = b / m_d;
    // m_p ÿ = −k_p y − (b + b_p) ẏ + b ẋ − (A − A_r) ΔP + F_load
    m[(2, 3)] = 1.0;
    m[(3, 0)] = -(a - a_r) * dp_dx / m_p;
    m[(3, 1)] = b / m_p;
    m[(3, 2)] = (-k_p - (a - a_r) * dp_dy) / m_p;
    m[(3, 3)] = -(b + b_p) / m_p;
    match load {
        TestLoad::None => {}
        TestLoad::Damper(bl) => m[(3, 3)] -= bl / m_p,
        TestLoad::Alternator(k, rc, l, rl, c) => {
            let r = rc + rl;
            assert!(l > 0.0, "the tests' alternators have a coil");
            // The current i is the last state; with a capacitor its charge q comes before it.
            let i = n - 1;
            m[(3, i)] = -k / m_p;
            m[(i, 3)] = k / l;
            m[(i, i)] = -r / l;
            if let Some(c) = c {
                let q = n - 2;
                m[(q, i)] = 1.0;
                m[(i, q)] = -1.0 / (l * c);
            }
        }
        TestLoad::Smd(ml, k, c) => {
            // z at 4, ż at 5: the spring k (y − z) pulls both ways, the damper c ż to ground.
            m[(3, 2)] -= k / m_p;
            m[(3, 4)] = k / m_p;
            m[(4, 5)] = 1.0;
            m[(5, 2)] = k / ml;
            m[(5, 4)] = -k / ml;
            m[(5, 5)] = -c / ml;
        }
    }
    m
}

pub fn eigen(p: &serde_json::Map<String, Value>, load: TestLoad) -> Vec<C64> {
    state_matrix(p, load)
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect()
}

/// The leading eigenvalue (largest real part).
pub fn leading(z: &[C64]) -> C64 {
    *z.iter().max_by(|a, b| a.re.total_cmp(&b.re)).unwrap()
}

pub fn with(
    mut p: serde_json::Map<String, Value>,
    k: &str,
    v: f64,
) -> serde_json::Map<String, Value> {
    p.insert(k.into(), json!(v));
    p
}

/// Where `runs(v)` changes between `lo` and `hi`, by bisection to 1e-12 of the bracket.
pub fn bisect(mut runs: impl FnMut(f64) -> bool, mut lo: f64, mut hi: f64) -> f64 {
    let at_lo = runs(lo);
    assert_ne!(at_lo, runs(hi), "no change in [{lo}, {hi}]");
    while hi - lo > 1e-12 * hi.abs() {
        let mid = 0.5 * (lo + hi);
        if runs(mid) == at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A list of poles as an answer writes them, `[{"re", "im", ...}]`.
pub fn poles(v: &Value) -> Vec<C64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|z| C64::new(z["re"].as_f64().unwrap(), z["im"].as_f64().unwrap()))
        .collect()
}

/// Each of `want` has a value of `got` within `rel` of its size (at least 1).
pub fn near_each(got: &[C64], want: &[C64], rel: f64, what: &str) {
    for w in want {
        let d = got
            .iter()
            .map(|g| (g - w).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d <= rel * w.norm().max(1.0), "{what}: {w} against {got:?}");
    }
}
