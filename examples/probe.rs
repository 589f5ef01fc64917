use stirling_lab::analysis::{redraw, summary::default_loci};
use stirling_lab::model::*;
fn main() {
    let p = presets::b10b().params;
    let loci = default_loci(&p, 400);
    for _ in 0..2000 {
        std::hint::black_box(redraw(&p, &loci, 1000).unwrap());
    }
}
