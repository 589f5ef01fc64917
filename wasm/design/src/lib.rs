//! The workers' module for design to requirements: the solver and the full analysis each design is checked by (`stirling_lab::api::MODULES`).

stirling_lab_wasm_host::module!(stirling_lab_wasm_host::stirling_lab::api::DESIGN_OPS);
