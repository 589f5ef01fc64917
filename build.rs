//! Builds the core as WebAssembly — the browser host's modules, each a cdylib under `wasm/`
//! (`wasm/host` is their shared glue) — so that the server embeds them and serves them to the
//! page. They are built by one nested cargo in its own target folder (`target/wasm`), for
//! wasm32-unknown-unknown with the `wasm` profile, so the core is compiled once for all of them.
//! Under rustup a missing target is added first (even where rustup's own auto-install is off).
//! Without that target the server is built with no module, says so in one line, and the page
//! computes on the server. Each module is also written gzipped (best level), as the server sends
//! it, and `modules.rs` lists them for the server: name, tag, bytes, gzipped bytes.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const TARGET: &str = "wasm32-unknown-unknown";

fn main() {
    let root = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets it"));
    for path in [
        "core/src",
        "core/Cargo.toml",
        "wasm",
        "Cargo.lock",
        "Cargo.toml",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
    println!("cargo:rerun-if-env-changed=STIRLING_NO_WASM");
    let names = module_names(&root);
    let built = if env::var_os("STIRLING_NO_WASM").is_some() {
        Vec::new()
    } else {
        build(&root, &names).unwrap_or_default()
    };
    let mut list = String::from("&[\n");
    for (name, bytes) in &built {
        // Cache-busting name for the module: a hash of its bytes (FNV-1a).
        let tag = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
        });
        let file = out.join(format!("{name}.wasm"));
        fs::write(&file, bytes).expect("OUT_DIR is writable");
        fs::write(file.with_extension("wasm.gz"), gzip(bytes)).expect("OUT_DIR is writable");
        list.push_str(&format!(
            "    ({name:?}, \"{tag:016x}\", include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{name}.wasm\")), \
             include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{name}.wasm.gz\"))),\n"
        ));
    }
    list.push(']');
    fs::write(out.join("modules.rs"), list).expect("OUT_DIR is writable");
}

/// The modules to build: every folder of `wasm/` with a Cargo.toml but the shared glue.
fn module_names(root: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(root.join("wasm"))
        .map(|d| {
            d.flatten()
                .filter(|e| e.path().join("Cargo.toml").is_file())
                .filter_map(|e| e.file_name().into_string().ok())
                .filter(|n| n != "host")
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// `bytes` gzipped at the best level.
fn gzip(bytes: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    z.write_all(bytes).expect("writing to memory");
    z.finish().expect("writing to memory")
}

/// Under rustup, adds the target to the toolchain this build runs on, as rustup itself does on
/// first use where its auto-install is on (`rust-toolchain.toml` names the target): true if it
/// did. A toolchain without rustup, or rustup offline, gets the warning instead.
fn rustup_adds_target() -> bool {
    let Some(toolchain) = env::var_os("RUSTUP_TOOLCHAIN") else {
        return false;
    };
    Command::new("rustup")
        .args(["target", "add", TARGET, "--toolchain"])
        .arg(toolchain)
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Each module's name and bytes, or `None` (with a warning saying why) when they cannot be
/// built here.
fn build(root: &Path, names: &[String]) -> Option<Vec<(String, Vec<u8>)>> {
    let rustc = env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let sysroot = Command::new(&rustc)
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())?;
    let installed = || {
        Path::new(&sysroot)
            .join("lib/rustlib")
            .join(TARGET)
            .is_dir()
    };
    let ready = installed() || (rustup_adds_target() && installed());
    if !ready {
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
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root)
        .args(["build", "--locked", "--target", TARGET]);
    for name in names {
        cmd.args(["-p", &format!("stirling-lab-wasm-{name}")]);
    }
    let result = cmd
        .args(["--profile", "wasm", "--target-dir"])
        .arg(&target_dir)
        // The outer build's flags are for the host, not for the modules.
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .output();
    match result {
        Ok(o) if o.status.success() => names
            .iter()
            .map(|name| {
                let file = format!("stirling_lab_wasm_{name}.wasm");
                let bytes = fs::read(target_dir.join(TARGET).join("wasm").join(file)).ok()?;
                Some((name.clone(), bytes))
            })
            .collect(),
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            let first = err.lines().find(|l| l.starts_with("error")).unwrap_or(
                "see `cargo build -p stirling-lab-wasm-redraw --target wasm32-unknown-unknown`",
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
