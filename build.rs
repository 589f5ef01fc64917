//! Builds the core as WebAssembly — the browser host in `wasm/` — so that the server embeds the
//! module and serves it to the page. The module is built by a nested cargo in its own target
//! folder (`target/wasm`), for wasm32-unknown-unknown with the `wasm` profile. Without that
//! target the server is built with no module, says so in one line, and the page computes on the
//! server. The module is also written gzipped (best level), as the server sends it.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const TARGET: &str = "wasm32-unknown-unknown";

fn main() {
    let root = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets it")).join("core.wasm");
    for path in [
        "core/src",
        "core/Cargo.toml",
        "wasm/src",
        "wasm/Cargo.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
    println!("cargo:rerun-if-env-changed=STIRLING_NO_WASM");
    let module = if env::var_os("STIRLING_NO_WASM").is_some() {
        None
    } else {
        build(&root)
    };
    let bytes = module.unwrap_or_default();
    // Cache-busting name for the module: a hash of its bytes (FNV-1a).
    let tag = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    println!("cargo:rustc-env=STIRLING_WASM_TAG={tag:016x}");
    fs::write(&out, &bytes).expect("OUT_DIR is writable");
    fs::write(out.with_extension("wasm.gz"), gzip(&bytes)).expect("OUT_DIR is writable");
}

/// `bytes` gzipped at the best level (empty stays empty).
fn gzip(bytes: &[u8]) -> Vec<u8> {
    use std::io::Write;
    if bytes.is_empty() {
        return Vec::new();
    }
    let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    z.write_all(bytes).expect("writing to memory");
    z.finish().expect("writing to memory")
}

/// The module's bytes, or `None` (with a warning saying why) when it cannot be built here.
fn build(root: &Path) -> Option<Vec<u8>> {
    let rustc = env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let sysroot = Command::new(&rustc)
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())?;
    if !Path::new(&sysroot)
        .join("lib/rustlib")
        .join(TARGET)
        .is_dir()
    {
        println!(
            "cargo:warning=no in-browser module: the {TARGET} target is not installed (rustup target add {TARGET}); the page will compute on the server"
        );
        return None;
    }
    let target_dir = env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
        .join("wasm");
    let cargo = env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let result = Command::new(cargo)
        .current_dir(root)
        .args([
            "build",
            "--locked",
            "-p",
            "stirling-lab-wasm",
            "--target",
            TARGET,
        ])
        .args(["--profile", "wasm", "--target-dir"])
        .arg(&target_dir)
        // The outer build's flags are for the host, not for the module.
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .output();
    let built = target_dir.join(TARGET).join("wasm/stirling_lab_wasm.wasm");
    match result {
        Ok(o) if o.status.success() => fs::read(&built).ok(),
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            let first = err.lines().find(|l| l.starts_with("error")).unwrap_or(
                "see `cargo build -p stirling-lab-wasm --target wasm32-unknown-unknown`",
            );
            println!(
                "cargo:warning=no in-browser module: its build failed ({first}); the page will compute on the server"
            );
            None
        }
        Err(e) => {
            println!(
                "cargo:warning=no in-browser module: cannot run cargo ({e}); the page will compute on the server"
            );
            None
        }
    }
}
