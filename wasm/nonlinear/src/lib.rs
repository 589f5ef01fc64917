//! The workers' module for the nonlinear engine: the time domain, the load sweep, the harmonic balance, checking a configuration file (`stirling_lab::api::MODULES`).

stirling_lab_wasm_host::module!(stirling_lab_wasm_host::stirling_lab::api::NONLINEAR_OPS);
