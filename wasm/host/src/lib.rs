//! The browser host: the core's API as WebAssembly exports, with no generated glue. The page
//! writes an operation's name and its request JSON into the module's memory (`alloc`), calls
//! `call`, which answers the HTTP status, and reads the response JSON at `out_ptr`/`out_len`:
//! the same bytes the server sends for the same request to `/api/{name}`.
//!
//! The page loads several modules (`stirling_lab::api::MODULES`: the redraw on its main thread,
//! the heavier work in workers), each a cdylib under `wasm/` that expands [`module!`] with the
//! operations it serves, so that each carries the code of its own operations only.

pub use stirling_lab;

/// The exports of a module serving the operations `$ops` (a `stirling_lab::api::Ops`); any
/// other operation is answered 404.
#[macro_export]
macro_rules! module {
    ($ops:expr) => {
        use std::cell::RefCell;

        use $crate::stirling_lab::api::{self, Context};

        // The elementary functions from the `libm` crate, as in the server binary: one
        // implementation, the same bytes.
        $crate::stirling_lab::one_libm!();

        // How far a long search is, told to the page's worker (`host.progress` in core.js).
        #[cfg(target_arch = "wasm32")]
        #[link(wasm_import_module = "host")]
        unsafe extern "C" {
            #[link_name = "progress"]
            fn host_progress(done: u32, total: u32);
        }

        fn report(done: usize, total: usize) {
            #[cfg(target_arch = "wasm32")]
            // SAFETY: the page's import takes two numbers and returns nothing.
            unsafe {
                host_progress(
                    u32::try_from(done).unwrap_or(u32::MAX),
                    u32::try_from(total).unwrap_or(u32::MAX),
                );
            }
            #[cfg(not(target_arch = "wasm32"))]
            let _ = (done, total);
        }

        thread_local! {
            /// The last answer's body, until the next call.
            static OUT: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
            /// Loci kept between calls, as the server keeps them.
            static CONTEXT: Context = Context::default();
        }

        /// `len` bytes the caller may write into; freed by `dealloc` with the same length.
        #[unsafe(no_mangle)]
        pub extern "C" fn alloc(len: usize) -> *mut u8 {
            let mut buf = Vec::<u8>::with_capacity(len);
            let ptr = buf.as_mut_ptr();
            std::mem::forget(buf);
            ptr
        }

        /// Frees what `alloc(len)` gave.
        ///
        /// # Safety
        /// `ptr` came from `alloc(len)` and is not used again.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn dealloc(ptr: *mut u8, len: usize) {
            // SAFETY: `ptr` is a live allocation of capacity `len` from `alloc`.
            drop(unsafe { Vec::from_raw_parts(ptr, 0, len) });
        }

        /// Runs the operation named by the `name_len` bytes at `name` on the request JSON of
        /// `body_len` bytes at `body`, and returns the HTTP status; the response JSON is at
        /// `out_ptr()`.
        ///
        /// # Safety
        /// Both ranges are readable memory of this module (written through `alloc`).
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn call(
            name: *const u8,
            name_len: usize,
            body: *const u8,
            body_len: usize,
        ) -> u32 {
            // SAFETY: the caller passes ranges it wrote into memory from `alloc`.
            let (name, body) = unsafe {
                (
                    std::slice::from_raw_parts(name, name_len),
                    std::slice::from_raw_parts(body, body_len),
                )
            };
            let name = String::from_utf8_lossy(name);
            // A worker that is no longer wanted is terminated by the page: nothing to stop here.
            let stop = api::Stop::never().with_progress(report);
            let reply = CONTEXT.with(|cx| api::call_named_in::<{ $ops }>(&name, body, cx, &stop));
            let status = u32::from(reply.status);
            OUT.with(|o| *o.borrow_mut() = reply.body);
            status
        }

        /// Where the last answer's body starts.
        #[unsafe(no_mangle)]
        pub extern "C" fn out_ptr() -> *const u8 {
            OUT.with(|o| o.borrow().as_ptr())
        }

        /// The last answer's body's length in bytes.
        #[unsafe(no_mangle)]
        pub extern "C" fn out_len() -> usize {
            OUT.with(|o| o.borrow().len())
        }
    };
}
