//! stirling-lab: the linear free-piston Stirling engine of Riofrio et al. (ACC 2008) and its
//! control analysis, and the nonlinear simulation beyond it. No web, no I/O: the binary and the
//! server sit on top of this.

pub mod analysis;
pub mod model;
pub mod nonlinear;
