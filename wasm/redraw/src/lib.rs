//! The page's main-thread module: the analysis on every input (and the model's description) (`stirling_lab::api::MODULES`).

stirling_lab_wasm_host::module!(stirling_lab_wasm_host::stirling_lab::api::REDRAW_OPS);
