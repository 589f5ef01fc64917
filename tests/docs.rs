//! The commands README.md and docs/ quote still run as written: each `cargo test` names test
//! targets that exist in the package it names and a filter that matches one of their tests; each
//! `cargo bench` a bench that exists; each script exists and is executable; each browser test
//! file exists; the command-line examples run and exit 0; and every flag the documents give the
//! server is one it takes.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

const DOCS: &[&str] = &["README.md", "docs/BENCHMARKS.md", "docs/RELIABILITY.md"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every command quoted in the documents: inline code spans and indented code lines, split at
/// `&&`, environment assignments and `scripts/with-postgres` taken off.
fn commands() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for doc in DOCS {
        let text = std::fs::read_to_string(root().join(doc)).unwrap();
        let mut spans: Vec<String> = text
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        spans.extend(
            text.lines()
                .filter(|l| l.starts_with("    ") && !l.trim_start().starts_with('#'))
                .map(|l| l.split(" # ").next().unwrap().trim().to_string()),
        );
        for span in spans {
            for part in span.split("&&") {
                let words: Vec<&str> = part
                    .split_whitespace()
                    .skip_while(|w| w.contains('=') && !w.starts_with('-'))
                    .skip_while(|w| *w == "scripts/with-postgres")
                    .collect();
                let first = words.first().copied().unwrap_or("");
                let known = [
                    "cargo",
                    "node",
                    "scripts/",
                    "./scripts/",
                    "target/release/stirling-lab",
                ];
                if known
                    .iter()
                    .any(|k| first == *k || (k.ends_with('/') && first.starts_with(k)))
                {
                    out.push((doc.to_string(), words.join(" ")));
                }
            }
        }
    }
    out
}

/// The names of the `fn`s in a Rust file (or every file under a folder).
fn functions(path: &Path) -> Vec<String> {
    let mut files = vec![path.to_path_buf()];
    if path.is_dir() {
        files = walk(path);
    }
    files
        .iter()
        .flat_map(|f| {
            // A test's path holds its modules too (`api::decode::tests::…`): the file's stem and
            // its `mod`s count as names a filter may match.
            let text = std::fs::read_to_string(f).unwrap_or_default();
            let stem = f.file_stem().unwrap().to_string_lossy().to_string();
            let name = |rest: &str| {
                rest.chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect::<String>()
            };
            let mut names: Vec<String> = text.split("fn ").skip(1).map(name).collect();
            names.extend(text.split("mod ").skip(1).map(name));
            names.push(stem);
            names
        })
        .collect()
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out
}

/// What is wrong with a `cargo test` or `cargo bench` command, if anything.
fn check_cargo(words: &[&str]) -> Option<String> {
    let sub = *words.get(1)?;
    if !["test", "bench"].contains(&sub) {
        return None;
    }
    let mut dir = root();
    let (mut targets, mut filters, mut lib) = (Vec::new(), Vec::new(), false);
    let mut it = words[2..].iter().take_while(|w| **w != "--");
    while let Some(w) = it.next() {
        match *w {
            "-p" => match *it.next()? {
                "stirling-lab-core" => dir = root().join("core"),
                "stirling-lab" => {}
                other => return Some(format!("no package {other}")),
            },
            "--test" => targets.push(("tests", *it.next()?)),
            "--bench" => targets.push(("benches", *it.next()?)),
            "--lib" => lib = true,
            "--release" | "--workspace" | "--all-targets" | "--locked" | "…" => {}
            w if w.starts_with('-') => return Some(format!("unexpected flag {w}")),
            w => filters.push(w),
        }
    }
    let mut fns = Vec::new();
    for (kind, name) in &targets {
        let file = dir.join(kind).join(format!("{name}.rs"));
        if !file.exists() {
            return Some(format!("no {kind} target {name} in {}", dir.display()));
        }
        fns.extend(functions(&file));
    }
    if lib || targets.is_empty() {
        fns.extend(functions(&dir.join("src")));
    }
    for f in filters {
        if !fns.iter().any(|n| n.contains(f)) {
            return Some(format!("the filter {f} matches no test there"));
        }
    }
    None
}

#[test]
fn every_quoted_command_still_runs_as_written() {
    let cmds = commands();
    assert!(cmds.len() > 40, "only {} commands found", cmds.len());
    let bin = env!("CARGO_BIN_EXE_stirling-lab");
    let mut wrong = Vec::new();
    let mut ran = BTreeSet::new();
    for (doc, cmd) in &cmds {
        let words: Vec<&str> = cmd.split_whitespace().collect();
        let problem = match words[0] {
            "cargo" if words.get(1) == Some(&"run") => {
                // `cargo run --release -- ARGS`: the CLI's own examples, run here.
                let args: Vec<&str> = words
                    .iter()
                    .skip_while(|w| **w != "--")
                    .skip(1)
                    .copied()
                    .collect();
                if args.is_empty() || args[0] == "serve" || !ran.insert(args.join(" ")) {
                    None
                } else {
                    let out = Command::new(bin).args(&args).output().unwrap();
                    (!out.status.success()).then(|| {
                        format!(
                            "exited {:?}: {}",
                            out.status.code(),
                            String::from_utf8_lossy(&out.stderr)
                        )
                    })
                }
            }
            "cargo" => check_cargo(&words),
            "node" => {
                let file = words
                    .iter()
                    .skip(1)
                    .find(|w| !w.starts_with('-'))
                    .copied()
                    .unwrap_or("");
                (!root().join(file).exists()).then(|| format!("no file {file}"))
            }
            script if script.contains("scripts/") => {
                let path = root().join(script.trim_start_matches("./"));
                match std::fs::metadata(&path) {
                    // A Node script, named on its own: run with node.
                    Ok(_) if script.ends_with(".mjs") => None,
                    Ok(m)
                        if std::os::unix::fs::PermissionsExt::mode(&m.permissions()) & 0o111
                            != 0 =>
                    {
                        None
                    }
                    Ok(_) => Some("not executable".into()),
                    Err(_) => Some("no such script".into()),
                }
            }
            _ => None,
        };
        if let Some(p) = problem {
            wrong.push(format!("{doc}: `{cmd}`: {p}"));
        }
    }
    assert!(wrong.is_empty(), "stale commands:\n{}", wrong.join("\n"));
}

#[test]
fn every_server_flag_the_documents_give_is_one_it_takes() {
    let bin = env!("CARGO_BIN_EXE_stirling-lab");
    let help = |args: &[&str]| {
        String::from_utf8(Command::new(bin).args(args).output().unwrap().stdout).unwrap()
    };
    let known = [
        help(&["serve", "--help"]),
        help(&["analyze", "--help"]),
        help(&["healthcheck", "--help"]),
    ]
    .concat();
    let mut wrong = BTreeSet::new();
    for doc in DOCS {
        let text = std::fs::read_to_string(root().join(doc)).unwrap();
        let spans = text.split('`').skip(1).step_by(2);
        let lines = text.lines().filter(|l| l.starts_with("    "));
        let invocations = spans.chain(lines).filter_map(|c| {
            [
                "stirling-lab serve",
                "stirling-lab analyze",
                "stirling-lab healthcheck",
                "-- analyze",
            ]
            .iter()
            .find_map(|k| c.find(k).map(|i| &c[i..]))
        });
        for invocation in invocations {
            for flag in invocation
                .split(|c: char| c.is_whitespace() || c == ',' || c == ')' || c == '(')
                .filter(|w| w.starts_with("--") && w.len() > 2)
            {
                if !known.contains(flag) && !["--release", "--"].contains(&flag) {
                    wrong.insert(format!("{doc}: {flag}"));
                }
            }
        }
        // Flags of the server named on their own (`--live-idle-secs`).
        for span in text.split('`').skip(1).step_by(2) {
            let s = span.trim();
            if s.starts_with("--") && !s.contains(' ') && s.ends_with("-secs") && !known.contains(s)
            {
                wrong.insert(format!("{doc}: {s}"));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "flags the server does not take: {wrong:?}"
    );
}
