//! stirling-lab's core: the linear free-piston Stirling engine of Riofrio et al. (ACC 2008), its
//! control analysis, the nonlinear simulation beyond it, and the request/response contract that
//! both hosts — the server and the WebAssembly module in the page — serve. No I/O.

pub mod analysis;
pub mod api;
pub mod model;
pub mod nonlinear;
pub mod numeric;
