//! `stirling-lab analyze`, run as a user runs it.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_stirling-lab"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn analyze_prints_a_readable_table_for_b10b() {
    let (code, out, _) = run(&["analyze"]);
    assert_eq!(code, 0);
    assert!(out.contains("RUNNING"));
    assert!(out.contains("12.8700 Hz"));
    assert!(out.contains("-15.880 dB"));
    assert!(out.contains("N = 2 clockwise, P = 0"));
}

#[test]
fn analyze_json_uses_the_api_field_names() {
    let (code, out, _) = run(&["analyze", "--preset", "b10b", "--set", "t_h=650", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for path in [
        "/frequency_hz",
        "/growth_rate_per_s",
        "/onset_t_h_k",
        "/rhp_poles",
        "/running",
        "/margins/gain_margin_db",
        "/margins/phase_margin_deg",
        "/margins/running_gain_interval_db",
        "/margins/phase_crossovers/0/w_rad_s",
        "/margins/phase_crossovers/0/gain_margin_db",
        "/margins/phase_crossovers/0/stabilizing",
        "/margins/gain_crossovers/0/w_rad_s",
        "/margins/gain_crossovers/0/phase_margin_deg",
        "/nyquist/encirclements_cw",
        "/nyquist/open_loop_rhp_poles",
        "/critical/b_p",
        "/critical/b",
        "/poles/0/re",
        "/poles/0/im",
    ] {
        assert!(v.pointer(path).is_some(), "{path} missing");
    }
    assert_eq!(v["running"], true);
}

#[test]
fn the_cold_preset_reads_stalled() {
    let (code, out, _) = run(&["analyze", "--preset", "b10b-cold"]);
    assert_eq!(code, 0);
    assert!(out.contains("STALLED"));
}

#[test]
fn bad_set_input_exits_non_zero_naming_the_field() {
    for (arg, field) in [
        ("t_h=abc", "t_h"),
        ("m_d=-1", "m_d"),
        ("b=nan", "b"),
        ("bogus=1", "bogus"),
        ("a_r=1", "a_r"),
    ] {
        let (code, out, err) = run(&["analyze", "--set", arg]);
        assert_ne!(code, 0, "{arg}");
        assert!(out.is_empty());
        assert!(err.contains(field), "{arg}: {err}");
    }
    let (code, _, err) = run(&["analyze", "--preset", "nope"]);
    assert_ne!(code, 0);
    assert!(err.contains("preset"));
}

#[test]
fn a_stalled_engine_s_margins_say_what_would_start_it() {
    let (code, out, _) = run(&["analyze", "--preset", "b10b-cold"]);
    assert_eq!(code, 0);
    assert!(out.contains("STALLED"));
    assert!(
        out.contains("(the loop-gain change that would start it)"),
        "{out}"
    );
    assert!(!out.contains("keeps running"), "{out}");
    for line in out.lines().filter(|l| l.contains("phase crossover")) {
        assert!(
            line.ends_with("this change of loop gain starts the engine")
                || line.ends_with("the engine stays stalled past it"),
            "{line}"
        );
    }
    let (_, running, _) = run(&["analyze"]);
    assert!(
        running.contains("(the loop-gain change that stalls it)"),
        "{running}"
    );
}

#[test]
fn a_critical_value_that_does_not_exist_says_why() {
    // Each critical value's line shows the value, or the core's reason (as the JSON gives it) in
    // parentheses: never a bare dash.
    for preset in ["b10b", "b10b-cold", "b10b-friction"] {
        let (_, out, _) = run(&["analyze", "--preset", preset, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let (_, table, _) = run(&["analyze", "--preset", preset]);
        for (label, param) in [
            ("onset T_h", "t_h"),
            ("critical b_p", "b_p"),
            ("critical b", "b"),
        ] {
            let details = v["critical"]["details"].as_array().unwrap();
            let d = details.iter().find(|d| d["param"] == param).unwrap();
            let line = table
                .lines()
                .find(|l| l.trim_start().starts_with(label) && !l.contains(&format!("{label}_")))
                .unwrap();
            match d["reason"].as_str() {
                Some(reason) if d["value"].is_null() => {
                    assert!(line.ends_with(&format!("— ({reason})")), "{line}")
                }
                _ => assert!(!line.contains('—'), "{line}"),
            }
        }
    }
}

#[test]
fn a_hot_side_not_above_the_cold_side_is_refused_naming_it() {
    let (code, out, err) = run(&["analyze", "--set", "t_h=250"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(
        err.contains("t_h = 250")
            && err.contains(": the hot side must be hotter than the cold side T_k = 288.15 K"),
        "{err}"
    );
    let (code, _, err) = run(&["analyze", "--set", "t_k=700"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("t_k = 700") && err.contains(": the cold side must be colder"),
        "{err}"
    );
}
