use stirling_lab::analysis::poles::Tracker;
use stirling_lab::model::*;
fn main() {
    let mut v = presets::b10b().params.values();
    v.a_r = 0.0005295154574437875;
    v.b_d = 0.0;
    v.b_p = 0.0;
    v.t_h = 657.1276205087578;
    v.k_p = 3017.529508723003;
    v.m_p = 0.29001089835869825;
    v.v_h0 = 1.7516152063215613e-5;
    let p = Params::new(v).unwrap();
    let mut t = Tracker::new(&p, ParamName::B);
    for b in [0.0, 1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 0.0, 1e-4] {
        let z = t.poles(b).unwrap();
        let s = z.iter().fold(f64::NEG_INFINITY, |m, z| m.max(z.re));
        println!("b={b} sigma={s} {:?}", z);
    }
}
