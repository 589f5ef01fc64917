//! The workers' module for the linear model's heavier work: the design map, the fit, the sensitivities, the Monte Carlo (`stirling_lab::api::MODULES`).

stirling_lab_wasm_host::module!(stirling_lab_wasm_host::stirling_lab::api::LINEAR_OPS);
