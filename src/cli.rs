//! `stirling-lab analyze`: the operating summary as a readable table or as the API's JSON.

use clap::Args;
use std::fmt::Write as _;
use std::process::ExitCode;

use stirling_lab::analysis::{self, Summary};
use stirling_lab::api::engine::{self, Overrides};
use stirling_lab::model::{ParamName, Params, PresetId};

#[derive(Args)]
pub struct AnalyzeArgs {
    /// Preset to start from (b10b, b10b-cold, b10b-friction).
    #[arg(long, default_value = "b10b")]
    preset: String,
    /// Override a parameter, SI units: --set t_h=650 --set b_p=0.2
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Print JSON with the API's field names instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn analyze(args: AnalyzeArgs) -> ExitCode {
    let params = match build_params(&args.preset, &args.set) {
        Ok(p) => p,
        Err(errors) => {
            for e in errors {
                eprintln!("error: {e}");
            }
            return ExitCode::from(2);
        }
    };
    match analysis::analyze(&params) {
        Ok(s) if args.json => {
            println!(
                "{}",
                serde_json::to_string_pretty(&s).expect("summary serializes")
            );
            ExitCode::SUCCESS
        }
        Ok(s) => {
            print!("{}", table(&args.preset, &params, &s));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// The preset with the `--set` overrides applied and checked as the API checks them, or every
/// problem found, one line each naming the field.
pub fn build_params(preset: &str, sets: &[String]) -> Result<Params, Vec<String>> {
    let preset: PresetId = preset.parse().map_err(|e| vec![format!("preset: {e}")])?;
    let mut overrides = Overrides::default();
    let mut errors = Vec::new();
    for s in sets {
        let Some((name, value)) = s.split_once('=') else {
            errors.push(format!("--set {s}: expected NAME=VALUE"));
            continue;
        };
        let name = name.trim();
        let parsed_name = name.parse::<ParamName>();
        let parsed_value = value.trim().parse::<f64>();
        match (parsed_name, parsed_value) {
            (Ok(n), Ok(v)) => {
                overrides.0.insert(n, v);
            }
            (Err(e), _) => errors.push(format!("{name}: {e}")),
            (_, Err(_)) => errors.push(format!("{name}: '{}' is not a number", value.trim())),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut problems = Vec::new();
    match engine::resolve(Some(preset), &overrides, &mut problems) {
        (_, Some(p)) => Ok(p),
        _ => Err(problems
            .iter()
            .map(|p| format!("{} = {}: {}", p.field, p.value, p.reason))
            .collect()),
    }
}

fn opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map_or("—".to_string(), |v| format!("{v:.digits$} {unit}"))
}

/// A critical value with its unit, or why there is none (the core's reason, as the JSON has it).
fn critical(s: &Summary, param: ParamName, digits: usize, unit: &str) -> String {
    let detail = s.critical.details.iter().find(|d| d.param == param);
    match detail.and_then(|d| d.value) {
        Some(v) => format!("{v:.digits$} {unit}"),
        None => match detail.and_then(|d| d.reason.as_deref()) {
            Some(reason) => format!("— ({reason})"),
            None => "—".to_string(),
        },
    }
}

/// What scaling the loop gain by a phase crossover's margin does to this engine: a stalled one
/// starts past a crossover that leaves right-half-plane poles, a running one stalls past one that
/// leaves none.
fn crossover_meaning(running: bool, stabilizing: bool) -> &'static str {
    match (running, stabilizing) {
        (true, true) => "this change of loop gain stalls the engine",
        (true, false) => "the engine keeps running past it",
        (false, false) => "this change of loop gain starts the engine",
        (false, true) => "the engine stays stalled past it",
    }
}

fn table(preset: &str, p: &Params, s: &Summary) -> String {
    let mut o = String::new();
    let state = if s.running { "RUNNING" } else { "STALLED" };
    let _ = writeln!(o, "stirling-lab analysis — preset {preset}");
    let _ = writeln!(o);
    let _ = writeln!(o, "  parameters (SI)");
    for name in ParamName::ALL {
        let _ = writeln!(
            o,
            "    {:<5} {:>14.6e} {:<6} {}",
            name.as_str(),
            p.get(name),
            name.unit(),
            name.label()
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "  engine                {state} ({} right-half-plane poles){}",
        s.rhp_poles,
        if s.marginal { ", marginal" } else { "" }
    );
    let _ = writeln!(
        o,
        "  frequency             {:.4} Hz ({:.4} rad/s)",
        s.frequency_hz, s.w_rad_s
    );
    let _ = writeln!(o, "  growth rate           {:.4} 1/s", s.growth_rate_per_s);
    for (label, param, digits, unit) in [
        ("onset T_h   ", ParamName::TH, 3, "K"),
        ("critical b_p", ParamName::BP, 4, "N·s/m"),
        ("critical b  ", ParamName::B, 4, "N·s/m"),
    ] {
        let _ = writeln!(o, "  {label}          {}", critical(s, param, digits, unit));
    }
    let m = &s.margins;
    let (gain_means, phase_means) = if s.running {
        (
            "the loop-gain change that stalls it",
            "the loop phase change that stalls it",
        )
    } else {
        (
            "the loop-gain change that would start it",
            "the loop phase change that would start it",
        )
    };
    let _ = writeln!(
        o,
        "  gain margin           {}{}",
        opt(m.gain_margin_db, 3, "dB"),
        m.gain_margin_db
            .map_or(String::new(), |_| format!("   ({gain_means})"))
    );
    let _ = writeln!(
        o,
        "  phase margin          {}{}",
        opt(m.phase_margin_deg, 3, "deg"),
        m.phase_margin_deg
            .map_or(String::new(), |_| format!("   ({phase_means})"))
    );
    if let Some(r) = &m.running_gain_interval_db {
        let _ = writeln!(
            o,
            "  runs for loop gain    {} .. {}",
            opt(r.lower_db, 2, "dB").replace('—', "-inf"),
            opt(r.upper_db, 2, "dB").replace('—', "+inf")
        );
    }
    let _ = writeln!(
        o,
        "  vector margin         {:.4} at {:.3} rad/s",
        m.vector_margin, m.vector_margin_w_rad_s
    );
    for c in &m.phase_crossovers {
        let _ = writeln!(
            o,
            "    phase crossover     w = {:>10.4} rad/s   GM = {:>8.3} dB   {}",
            c.w_rad_s,
            c.gain_margin_db,
            crossover_meaning(s.running, c.stabilizing)
        );
    }
    for c in &m.gain_crossovers {
        let _ = writeln!(
            o,
            "    gain crossover      w = {:>10.4} rad/s   PM = {:>8.3} deg",
            c.w_rad_s, c.phase_margin_deg
        );
    }
    let n = &s.nyquist;
    let _ = writeln!(
        o,
        "  Nyquist               N = {} clockwise, P = {}, Z = N + P = {} ({})",
        n.encirclements_cw,
        n.open_loop_rhp_poles,
        n.predicted_rhp_poles,
        if n.consistent {
            "agrees with the eigenvalues"
        } else {
            n.note.as_deref().unwrap_or("mismatch")
        }
    );
    let _ = writeln!(o, "  poles");
    for pole in &s.poles {
        let _ = writeln!(
            o,
            "    {:>12.5} {:>+12.5}j   ζ = {:>8.4}   ω_n = {:>9.3} rad/s",
            pole.re, pole.im, pole.damping_ratio, pole.natural_frequency_rad_s
        );
    }
    o
}
