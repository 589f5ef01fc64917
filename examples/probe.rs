use stirling_lab::analysis::*;
use stirling_lab::model::*;
fn main() {
    let p = presets::b10b().params;
    let s = analyze(&p).unwrap();
    println!("{}", serde_json::to_string_pretty(&s).unwrap());
}
