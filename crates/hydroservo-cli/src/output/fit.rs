//! The fit's outputs: one record's estimates, the joint fit of several (shared estimates,
//! each record's own, the correlation, the profile intervals) and the design of the next
//! run, as text or JSON.

use std::fmt::Write as _;

use serde_json::json;

use super::pretty;

/// `fit`: the estimates with their deviations, the residual, the iterations; as JSON the
/// keys h, x0, K, T, zeta, v (null when fitted by hand), rms, std (the one-sigma
/// deviation of each fitted key, null when undetermined), undetermined (the reason, per
/// key), iterations, evaluations and notes, SI units.
pub(crate) fn fit(f: &hydroservo_core::fit::Fit, json: bool) -> String {
    let plant = &f.scenario.plant;
    if json {
        return pretty(&fit_value(f));
    }
    let mut out = String::new();
    out.push_str("                estimate    ± 1 sigma  unit\n");
    for e in &f.estimates {
        estimate_line(&mut out, 6, e.key.name(), e.value, e.std, e.key.unit());
    }
    from_v_lines(&mut out, 6, &f.estimates, plant);
    writeln!(
        out,
        "residual RMS {:.3e} m (noise in the record about {:.1e} m); {} residual evaluations in \
         the winning polish, {} model runs in all, {} starts screened, {} polished",
        f.rms, f.noise, f.iterations, f.evaluations, f.starts.0, f.starts.1
    )
    .ok();
    reasons_and_notes(&mut out, &f.estimates, &f.notes);
    out
}

/// `fit --json`'s value for one record.
pub fn fit_value(f: &hydroservo_core::fit::Fit) -> serde_json::Value {
    let plant = &f.scenario.plant;
    let (std, undetermined) = deviation_maps(&f.estimates);
    json!({
        "order": plant.order.number(),
        "h": f.scenario.backlash,
        "x0": f.scenario.x0,
        "K": plant.gain,
        "T": plant.time_constant,
        "zeta": (plant.order == hydroservo_sim::Order::Third).then_some(plant.zeta),
        "v": f.air_ratio,
        "rms": f.rms,
        "noise": f.noise,
        "std": std,
        "undetermined": undetermined,
        "iterations": f.iterations,
        "evaluations": f.evaluations,
        "starts": { "screened": f.starts.0, "polished": f.starts.1 },
        "notes": f.notes,
    })
}

/// The JSON maps of a fit's deviations (`std`, null where undetermined) and of the
/// reasons a parameter is undetermined (`undetermined`), by key.
fn deviation_maps(
    estimates: &[hydroservo_core::fit::Estimate],
) -> (
    serde_json::Map<String, serde_json::Value>,
    serde_json::Map<String, serde_json::Value>,
) {
    let std = (estimates.iter())
        .map(|e| (e.key.name().to_owned(), json!(e.std)))
        .collect();
    let undetermined = (estimates.iter())
        .filter_map(|e| {
            e.undetermined
                .as_ref()
                .map(|why| (e.key.name().to_owned(), json!(why)))
        })
        .collect();
    (std, undetermined)
}

/// A line of the estimates' table: the name in `width` columns, the value, ± 1 σ ("-"
/// when undetermined), the unit.
fn estimate_line(
    out: &mut String,
    width: usize,
    name: &str,
    value: f64,
    std: Option<f64>,
    unit: &str,
) {
    let sigma = std.map_or("-".to_owned(), |s| format!("{s:.3e}"));
    writeln!(out, "{name:<width$} {value:>16.9e} {sigma:>12}  {unit}").ok();
}

/// The element's values that follow from v (by v) or were not fitted, marked "(from v)".
fn from_v_lines(
    out: &mut String,
    width: usize,
    estimates: &[hydroservo_core::fit::Estimate],
    plant: &hydroservo_sim::Plant,
) {
    use hydroservo_core::fit::Key;
    for (key, value) in [
        (Key::K, plant.gain),
        (Key::T, plant.time_constant),
        (Key::Zeta, plant.zeta),
    ] {
        if !estimates.iter().any(|e| e.key == key)
            && (key != Key::Zeta || plant.order == hydroservo_sim::Order::Third)
        {
            writeln!(
                out,
                "{:<width$} {value:>16.9e} {:>12}  {} (from v)",
                key.name(),
                "",
                key.unit()
            )
            .ok();
        }
    }
}

/// Why each undetermined parameter is, then the notes.
fn reasons_and_notes(
    out: &mut String,
    estimates: &[hydroservo_core::fit::Estimate],
    notes: &[String],
) {
    for e in estimates {
        if let Some(why) = &e.undetermined {
            writeln!(out, "{} not determined: {why}", e.key.name()).ok();
        }
    }
    for n in notes {
        writeln!(out, "note: {n}").ok();
    }
}

/// `fit` of several records (or with a window, an offset, a profile): the shared
/// estimates, per record its x0 (and offset), role and residual, the profiles, the
/// correlation; as JSON the single fit's keys (x0 the first fitted record's) and records
/// (per record: name, role, x0, x0_std, offset, offset_std, delay, delay_std, rms, noise,
/// from, to as sample
/// indices), profile (per parameter: value, lo68, hi68, lo95, hi95, points, notes),
/// correlation (names and matrix) and validation_rms, SI units.
pub(crate) fn joint_fit(f: &hydroservo_core::fit::JointFit, json: bool) -> String {
    if json {
        return pretty(&joint_fit_value(f));
    }
    joint_fit_text(f)
}

/// `fit --json`'s value for several records fitted together (or one with profiles).
pub fn joint_fit_value(f: &hydroservo_core::fit::JointFit) -> serde_json::Value {
    let plant = &f.scenario.plant;
    let (std, undetermined) = deviation_maps(&f.shared);
    let records: Vec<serde_json::Value> = f
        .records
        .iter()
        .map(|r| {
            json!({
                "name": r.name,
                "role": r.role,
                "x0": r.x0.value,
                "x0_std": r.x0.std,
                "offset": r.offset.as_ref().map(|o| o.value),
                "offset_std": r.offset.as_ref().and_then(|o| o.std),
                "delay": r.delay.as_ref().map(|o| o.value),
                "delay_std": r.delay.as_ref().and_then(|o| o.std),
                "rms": r.rms,
                "noise": r.noise,
                "from": r.samples.0,
                "to": r.samples.1,
            })
        })
        .collect();
    let profile: serde_json::Map<String, serde_json::Value> = f
        .profiles
        .iter()
        .map(|p| {
            (
                p.key.name().to_owned(),
                json!({
                    "value": p.value,
                    "lo68": p.lo68, "hi68": p.hi68, "lo95": p.lo95, "hi95": p.hi95,
                    "points": p.points,
                    "notes": p.notes,
                }),
            )
        })
        .collect();
    let first = f
        .records
        .iter()
        .find(|r| r.role == hydroservo_core::fit::Role::Fitted);
    json!({
        "order": plant.order.number(),
        "h": f.scenario.backlash,
        "x0": first.map(|r| r.x0.value),
        "K": plant.gain,
        "T": plant.time_constant,
        "zeta": (plant.order == hydroservo_sim::Order::Third).then_some(plant.zeta),
        "v": f.air_ratio,
        "rms": f.rms,
        "std": std,
        "undetermined": undetermined,
        "records": records,
        "profile": profile,
        "correlation": { "names": f.names, "matrix": f.correlation },
        "validation_rms": f.validation_rms,
        "evaluations": f.evaluations,
        "notes": f.notes,
    })
}

/// `fit` of several records as text.
fn joint_fit_text(f: &hydroservo_core::fit::JointFit) -> String {
    let plant = &f.scenario.plant;
    let mut out = String::new();
    out.push_str("shared          estimate    ± 1 sigma  unit\n");
    let line = |out: &mut String, name: &str, value: f64, std: Option<f64>, unit: &str| {
        estimate_line(out, 10, name, value, std, unit);
    };
    for e in &f.shared {
        line(&mut out, e.key.name(), e.value, e.std, e.key.unit());
    }
    from_v_lines(&mut out, 10, &f.shared, plant);
    for r in &f.records {
        let role = match r.role {
            hydroservo_core::fit::Role::Fitted => "fitted",
            hydroservo_core::fit::Role::Validation => "validation",
        };
        writeln!(
            out,
            "record {} ({role}, samples {}–{}): residual RMS {:.3e} m, noise {:.1e} m",
            r.name, r.samples.0, r.samples.1, r.rms, r.noise
        )
        .ok();
        line(&mut out, "  x0", r.x0.value, r.x0.std, "m");
        if let Some(o) = &r.offset {
            line(&mut out, "  offset", o.value, o.std, "m");
        }
        if let Some(d) = &r.delay {
            line(&mut out, "  delay", d.value, d.std, "s");
        }
    }
    for p in &f.profiles {
        let e = |v: Option<f64>| v.map_or("beyond".to_owned(), |v| format!("{v:.6e}"));
        writeln!(
            out,
            "profile of {}: 68 % [{}, {}], 95 % [{}, {}] {}",
            p.key.name(),
            e(p.lo68),
            e(p.hi68),
            e(p.lo95),
            e(p.hi95),
            p.key.unit()
        )
        .ok();
        for n in &p.notes {
            writeln!(out, "  note: {n}").ok();
        }
    }
    writeln!(out, "correlation ({}):", f.names.join(", ")).ok();
    for (name, row) in f.names.iter().zip(&f.correlation) {
        let cells: Vec<String> = row.iter().map(|c| format!("{c:>6.3}")).collect();
        writeln!(out, "  {name:<12} {}", cells.join(" ")).ok();
    }
    write!(out, "residual RMS {:.3e} m over the fitted records", f.rms).ok();
    if let Some(v) = f.validation_rms {
        write!(out, ", {v:.3e} m over the validation records").ok();
    }
    writeln!(out, "; {} model runs in all", f.evaluations).ok();
    reasons_and_notes(&mut out, &f.shared, &f.notes);
    out
}

/// `design`: per candidate the value it is placed at and the predicted σ of each shared
/// parameter, the best for h marked; as JSON the design itself (now, predicted with
/// candidate, at and sigma per key, best, noise, duration, interval), SI units.
pub(crate) fn design(d: &hydroservo_core::fit::Design, json: bool) -> String {
    let label = |c: hydroservo_core::fit::Candidate| match c.command {
        hydroservo_sim::Command::Step { amplitude } => format!("step of {amplitude:.3e} m"),
        hydroservo_sim::Command::Sine {
            amplitude,
            frequency,
        } => {
            format!("sine {amplitude:.2e} m at {frequency:.4} Hz")
        }
        cmd => format!(
            "release x0 = {:.3e} m{}",
            c.x0,
            if cmd.varies() { " with a command" } else { "" }
        ),
    };
    let by_key =
        |s: &[(hydroservo_core::fit::Key, Option<f64>)]| -> serde_json::Map<String, serde_json::Value> {
            s.iter()
                .map(|(k, v)| (k.name().to_owned(), json!(v)))
                .collect()
        };
    if json {
        let predicted: Vec<serde_json::Value> = (d.predicted.iter())
            .map(|p| {
                json!({
                    "run": label(p.candidate),
                    "x0": p.candidate.x0,
                    "command": p.candidate.command.spec(),
                    "at": p.at,
                    "sigma": by_key(&p.sigma),
                })
            })
            .collect();
        return pretty(&json!({
            "now": by_key(&d.now),
            "predicted": predicted,
            "best": d.best,
            "noise": d.noise,
            "duration": d.duration,
            "interval": d.interval,
        }));
    }
    let keys: Vec<&str> = d.now.iter().map(|(k, _)| k.name()).collect();
    let cell = |s: Option<f64>| s.map_or("undetermined".to_owned(), |s| format!("{s:.3e}"));
    let mut out = String::new();
    writeln!(
        out,
        "candidate runs of {:.4e} s every {:.3e} s with noise {:.2e} m",
        d.duration, d.interval, d.noise
    )
    .ok();
    let header: Vec<String> = keys
        .iter()
        .map(|k| format!("{:>13}", format!("σ_{k}")))
        .collect();
    writeln!(out, "{:<32} {}", "run", header.join(" ")).ok();
    let now: Vec<String> = d
        .now
        .iter()
        .map(|(_, s)| format!("{:>13}", cell(*s)))
        .collect();
    writeln!(out, "{:<32} {}", "now (the records alone)", now.join(" ")).ok();
    for (i, p) in d.predicted.iter().enumerate() {
        let run = label(p.candidate);
        let cells: Vec<String> = p
            .sigma
            .iter()
            .map(|(_, s)| format!("{:>13}", cell(*s)))
            .collect();
        let mark = if d.best == Some(i) {
            "  ← best for h"
        } else {
            ""
        };
        writeln!(out, "{run:<32} {}{mark}", cells.join(" ")).ok();
    }
    out
}
