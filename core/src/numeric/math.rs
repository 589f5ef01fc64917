//! One implementation of the elementary functions on both hosts. The server would otherwise take
//! sin, exp, pow, atan2, hypot… from the platform's C library (glibc) and the WebAssembly module
//! from Rust's own port of musl's: the two differ in the last bit now and then, and an adaptive
//! integrator or a bracketing search turns a last-bit difference into different output. Each host
//! invokes [`one_libm!`](crate::one_libm) once, in its own artifact, so that every call to these
//! functions — from this library and from its dependencies (nalgebra, num-complex, ode_solvers) —
//! lands in the `libm` crate, and both hosts send the same bytes for the same request.

pub use libm;

/// Defines the C math library's elementary functions in the invoking artifact (a binary or a
/// cdylib), computed by the `libm` crate. Symbols defined in the artifact's own objects take
/// precedence over the platform's library, for calls from every crate linked into it.
#[macro_export]
macro_rules! one_libm {
    () => {
        #[doc(hidden)]
        pub mod one_libm {
            use $crate::numeric::math::libm;

            #[unsafe(no_mangle)]
            pub extern "C" fn acos(x: f64) -> f64 {
                libm::acos(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn asin(x: f64) -> f64 {
                libm::asin(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn atan(x: f64) -> f64 {
                libm::atan(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn cbrt(x: f64) -> f64 {
                libm::cbrt(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn cos(x: f64) -> f64 {
                libm::cos(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn cosh(x: f64) -> f64 {
                libm::cosh(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn exp(x: f64) -> f64 {
                libm::exp(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn exp2(x: f64) -> f64 {
                libm::exp2(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn expm1(x: f64) -> f64 {
                libm::expm1(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn log(x: f64) -> f64 {
                libm::log(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn log10(x: f64) -> f64 {
                libm::log10(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn log1p(x: f64) -> f64 {
                libm::log1p(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn log2(x: f64) -> f64 {
                libm::log2(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn sin(x: f64) -> f64 {
                libm::sin(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn sinh(x: f64) -> f64 {
                libm::sinh(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn tan(x: f64) -> f64 {
                libm::tan(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn tanh(x: f64) -> f64 {
                libm::tanh(x)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn atan2(x: f64, y: f64) -> f64 {
                libm::atan2(x, y)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn hypot(x: f64, y: f64) -> f64 {
                libm::hypot(x, y)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn pow(x: f64, y: f64) -> f64 {
                libm::pow(x, y)
            }

            /// LLVM merges sin(x) and cos(x) of one x into this call where the platform has it.
            ///
            /// # Safety
            /// `s` and `c` point to writable f64s (the C library's contract).
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn sincos(x: f64, s: *mut f64, c: *mut f64) {
                let (sin, cos) = libm::sincos(x);
                // SAFETY: the caller passes two valid pointers, as for the C library's sincos.
                unsafe {
                    *s = sin;
                    *c = cos;
                }
            }
        }
    };
}
