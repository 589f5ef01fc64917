//! The commands README.md and docs/ quote still run as written: each `cargo test` is one cargo
//! and the test binary accept (every option checked against their own `--help`, one test name
//! before `--`), names test targets that exist in the package it names and filters that match
//! their tests; each `cargo bench` a bench that exists; each script exists and is executable; each browser test
//! file exists; the command-line examples run and exit 0; every flag the documents give the
//! server is one it takes; and the sizes they give (the page's modules, the release binary) are
//! the sizes the build makes.

mod common;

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

/// The options a command's `--help` lists, each with whether it takes a value: cargo's
/// (`--test [<NAME>]`, `-j, --jobs <N>`) and libtest's (`--skip FILTER`, getopts' hint after one
/// space). Read from the tools themselves, so a flag either does not know is refused here too.
fn options(help: &str) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    for line in help.lines() {
        let line = line.trim_start();
        if !line.starts_with('-') {
            continue;
        }
        // "-p, --package [<SPEC>]  Package…": the names before the first gap of two spaces.
        let head = line.split("  ").next().unwrap_or("").trim_end();
        let mut words = head.split([' ', ',']).filter(|w| !w.is_empty());
        let mut names = Vec::new();
        let mut valued = false;
        for w in words.by_ref() {
            if w.starts_with('-') {
                names.push(w.trim_end_matches("...").to_string());
            } else {
                valued = true;
                break;
            }
        }
        out.extend(names.into_iter().map(|n| (n, valued)));
    }
    out
}

fn help_of(cmd: &mut Command) -> String {
    let out = cmd.output().expect("the tool runs");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Criterion's own options after `--` (a bench binary does not take libtest's).
const CRITERION: &[(&str, bool)] = &[
    ("--bench", false),
    ("--save-baseline", true),
    ("--baseline", true),
    ("--sample-size", true),
    ("--measurement-time", true),
    ("--warm-up-time", true),
    ("--noplot", false),
    ("--quick", false),
    ("--list", false),
    ("--exact", false),
    ("--verbose", false),
];

/// Positional arguments, and the options given with their values.
type Parsed<'a> = (Vec<&'a str>, Vec<(String, Option<&'a str>)>);

/// Splits `words` into positional arguments, refusing an option `known` does not list and taking
/// each valued option's value (`--test api`, `--test=api`); the options given, with their values.
fn parse<'a>(words: &[&'a str], known: &[(String, bool)]) -> Result<Parsed<'a>, String> {
    let (mut positional, mut given) = (Vec::new(), Vec::new());
    let mut it = words.iter();
    while let Some(&w) = it.next() {
        if w == "…" {
            continue;
        }
        if !w.starts_with('-') || w == "-" {
            positional.push(w);
            continue;
        }
        let (name, inline) = match w.split_once('=') {
            Some((n, v)) => (n, Some(v)),
            None => (w, None),
        };
        let Some(valued) = known.iter().find(|(k, _)| k == name).map(|(_, v)| *v) else {
            return Err(format!("unexpected option {name}"));
        };
        let value = match (valued, inline) {
            (true, Some(v)) => Some(v),
            (true, None) => Some(*it.next().ok_or(format!("{name} needs a value"))?),
            (false, Some(_)) => return Err(format!("{name} takes no value")),
            (false, None) => None,
        };
        given.push((name.to_string(), value));
    }
    Ok((positional, given))
}

/// What is wrong with a `cargo test` or `cargo bench` command, if anything: every option is one
/// cargo lists in its help, at most one test name before `--`, every option after `--` one the
/// test binary (libtest, or criterion for a bench) takes, each test and bench target exists in
/// the package named, and each filter matches a test there.
fn check_cargo(words: &[&str]) -> Option<String> {
    let sub = *words.get(1)?;
    if !["test", "bench"].contains(&sub) {
        return None;
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let cargo_opts = options(&help_of(Command::new(&cargo).args([sub, "--help"])));
    let split = words.iter().position(|w| *w == "--").unwrap_or(words.len());
    let (names, given) = match parse(&words[2..split], &cargo_opts) {
        Ok(p) => p,
        Err(e) => return Some(format!("cargo refuses it: {e}")),
    };
    if names.len() > 1 {
        return Some(format!(
            "cargo refuses it: one test name at most before `--`, not {names:?}"
        ));
    }
    let binary_opts: Vec<(String, bool)> = if sub == "bench" {
        CRITERION.iter().map(|(n, v)| (n.to_string(), *v)).collect()
    } else {
        let me = std::env::current_exe().expect("this test's own binary");
        let mut listed = options(&help_of(Command::new(me).arg("--help")));
        // Taken but no longer listed: the old spelling of --no-capture.
        listed.push(("--nocapture".into(), false));
        listed
    };
    let after = words.get(split + 1..).unwrap_or(&[]);
    let (more, binary_given) = match parse(after, &binary_opts) {
        Ok(p) => p,
        Err(e) => return Some(format!("the test binary refuses it: {e}")),
    };
    let mut dir = root();
    let (mut targets, mut lib) = (Vec::new(), false);
    for (name, value) in &given {
        match (name.as_str(), *value) {
            ("-p" | "--package", Some("stirling-lab-core")) => dir = root().join("core"),
            ("-p" | "--package", Some("stirling-lab")) => {}
            ("-p" | "--package", other) => return Some(format!("no package {other:?}")),
            ("--test", Some(t)) => targets.push(("tests", t)),
            ("--bench", Some(b)) => targets.push(("benches", b)),
            ("--lib", _) => lib = true,
            _ => {}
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
    let skipped = binary_given
        .iter()
        .filter(|(n, _)| n == "--skip")
        .filter_map(|(_, v)| *v);
    for f in names.iter().chain(&more).copied().chain(skipped) {
        if !fns.iter().any(|n| n.contains(f)) {
            return Some(format!("the filter {f} matches no test there"));
        }
    }
    None
}

#[test]
fn the_check_refuses_what_cargo_or_the_test_binary_refuses() {
    let check = |cmd: &str| check_cargo(&cmd.split_whitespace().collect::<Vec<_>>());
    for ok in [
        "cargo test --test api -- liveness healthcheck",
        "cargo test --test docs the_check --no-fail-fast",
        "cargo test -p stirling-lab-core --release --test properties margins -- --nocapture",
        "cargo test --test=docs -- --skip every_server --test-threads 1",
        "cargo bench -p stirling-lab-core --bench api -- --save-baseline before",
    ] {
        assert_eq!(check(ok), None, "{ok}");
    }
    for (bad, why) in [
        (
            "cargo test --test api liveness --test api healthcheck",
            "one test name at most",
        ),
        (
            "cargo test --test docs --frobnicate",
            "unexpected option --frobnicate",
        ),
        (
            "cargo test --test docs -- --frobnicate",
            "the test binary refuses it",
        ),
        ("cargo test --test docs -- --test-threads", "needs a value"),
        ("cargo test --test", "needs a value"),
        ("cargo test --release=yes --test docs", "takes no value"),
        ("cargo test --test docs no_such_test", "matches no test"),
        (
            "cargo test --test docs -- --skip no_such_test",
            "matches no test",
        ),
        ("cargo test --test no_such_target", "no tests target"),
        ("cargo test -p no-such-package", "no package"),
    ] {
        let got = check(bad).unwrap_or_default();
        assert!(got.contains(why), "{bad}: {got:?}");
    }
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
                    // Not a command but what one reads: a settings file, a Python module
                    // loaded as hooks (no `#!` line).
                    Ok(_) if script.ends_with(".json") => None,
                    Ok(_)
                        if script.ends_with(".py")
                            && !std::fs::read_to_string(&path)
                                .is_ok_and(|t| t.starts_with("#!")) =>
                    {
                        None
                    }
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

/// How far a size in the documents may be from the built one: they round, and small changes to
/// the code move the sizes a little; a stale figure is further off.
const SIZE_REL: f64 = 0.03;

/// The number before `unit` in the first line of `text` that contains `key` and then the number.
fn figure(text: &str, key: &str, unit: &str) -> f64 {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("the documents no longer say {key:?}"));
    let rest = &text[at + key.len()..];
    let end = rest
        .find(unit)
        .unwrap_or_else(|| panic!("no {unit} after {key:?}"));
    let number: String = rest[..end]
        .chars()
        .rev()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == ',')
        .collect::<String>()
        .chars()
        .rev()
        .filter(|c| *c != ',')
        .collect();
    number
        .parse()
        .unwrap_or_else(|_| panic!("no number before {unit} after {key:?}"))
}

fn near(claimed: f64, actual: f64) -> bool {
    (claimed - actual).abs() <= SIZE_REL * actual
}

#[test]
fn the_module_sizes_the_documents_give_are_the_modules_the_server_sends() {
    // The README's figures as one line of text (its sentences wrap).
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let readme = readme.split_whitespace().collect::<Vec<_>>().join(" ");
    let sizes = &readme[readme
        .find("As sent (gzipped): ")
        .expect("the README's module sizes")..];
    let bench = std::fs::read_to_string(root().join("docs/BENCHMARKS.md")).unwrap();
    let s = common::Server::start();
    let (_, page, _) = s.get("/");
    let boot = page
        .split("data-core=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    let boot = boot.replace("&quot;", "\"").replace("&#34;", "\"");
    let modules: serde_json::Value = serde_json::from_str(&boot).expect("the modules' JSON");
    let mut wrong = Vec::new();
    for (name, m) in modules.as_object().expect("modules by name") {
        let url = format!("{}{}", s.url, m["url"].as_str().unwrap());
        let size = |gzip: bool| {
            let mut req = s.agent().get(&url);
            if gzip {
                req = req.header("accept-encoding", "gzip");
            }
            let mut res = req.call().unwrap();
            res.body_mut()
                .with_config()
                .limit(10 << 20)
                .read_to_vec()
                .unwrap()
                .len() as f64
                / 1e3
        };
        let (built, sent) = (size(false), size(true));
        let row = format!("| {name} |");
        let line = bench
            .lines()
            .find(|l| l.starts_with(&row))
            .unwrap_or_default();
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let kb = |cell: &str| {
            cell.trim_matches('*')
                .trim_end_matches(" kB")
                .parse::<f64>()
                .ok()
        };
        match (
            cells.get(3).and_then(|c| kb(c)),
            cells.get(4).and_then(|c| kb(c)),
        ) {
            (Some(b), Some(g)) if near(b, built) && near(g, sent) => {}
            got => wrong.push(format!(
                "BENCHMARKS {name}: {got:?}, built {built:.0} kB, sent {sent:.0} kB"
            )),
        }
        let said = figure(sizes, &format!(" {name} "), " kB");
        if !near(said, sent) {
            wrong.push(format!("README {name}: {said} kB, sent {sent:.0} kB"));
        }
    }
    assert!(!modules.as_object().unwrap().is_empty());
    assert!(wrong.is_empty(), "stale sizes: {wrong:#?}");
}

#[test]
fn the_release_binary_is_the_size_the_readme_gives() {
    let bin = root().join("target/release/stirling-lab");
    let Ok(meta) = std::fs::metadata(&bin) else {
        // The test command builds the release binary before the tests; elsewhere it may not be.
        assert!(
            std::env::var("CI").is_err(),
            "CI builds {} first",
            bin.display()
        );
        eprintln!("no release binary: its size not checked in this run");
        return;
    };
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let readme = readme.split_whitespace().collect::<Vec<_>>().join(" ");
    let said = figure(&readme, "The release binary is ", " MB");
    let actual = meta.len() as f64 / 1e6;
    // Whole megabytes: within half of one.
    assert!(
        (said - actual).abs() <= 0.5,
        "README: {said} MB, built {actual:.1} MB"
    );
}
