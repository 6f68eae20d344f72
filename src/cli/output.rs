//! How the results of the subcommands are printed: text for people, JSON (`--json`) and
//! CSV for programs. SI units throughout; the text says the unit of every number.

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::commands::Simulated;
use crate::session::table::Table;
use crate::sim::analysis::forced::{BodeRow, SineSteady};
use crate::sim::analysis::{CriticalReport, LimitCycleReport};
use crate::sim::paper::{self, Reproduction};
use crate::sim::{Command, Order, Plant, StopReason};

/// `bode`: CSV (the table the app's Frequency response view exports) or JSON, whose
/// `df` lists every describing-function solution.
pub(super) fn bode(rows: &[BodeRow], json: bool) -> String {
    if !json {
        return Table::of_bode(rows).to_csv();
    }
    let rows: Vec<Value> = rows
        .iter()
        .map(|r| {
            let fund = r.fundamental();
            let (steady, multiple, change) = match r.simulated.steady {
                SineSteady::Periodic(_) => ("periodic", Some(1), None),
                SineSteady::Subharmonic { multiple, .. } => ("subharmonic", Some(multiple), None),
                SineSteady::NotSettled { change } => ("not settled", None, Some(change)),
                SineSteady::Unstable => ("unstable", None, None),
            };
            json!({
                "f": r.frequency,
                "amplitude": r.amplitude,
                "gain": fund.map(|f| f.gain),
                "phase_deg": fund.map(|f| f.phase.to_degrees()),
                "settled": fund.is_some(),
                "steady": steady,
                "period_multiple": multiple,
                "change": change.filter(|c| c.is_finite()),
                "periods": r.simulated.periods,
                "linear_gain": r.linear.gain,
                "linear_phase_deg": r.linear.phase.to_degrees(),
                "df": r.df.iter().map(|s| json!({
                    "gain": s.gain,
                    "phase_deg": s.phase.to_degrees(),
                    "amplitude_ratio": s.amplitude_ratio.is_finite().then_some(s.amplitude_ratio),
                    "stable": s.stable,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    pretty(&Value::Array(rows))
}

/// Pretty JSON and a newline.
fn pretty(v: &Value) -> String {
    let mut out = serde_json::to_string_pretty(v).unwrap_or_default();
    out.push('\n');
    out
}

/// The linear element as JSON (`v` the air ratio it came from, if any).
fn plant_json(v: Option<f64>, p: &Plant) -> Value {
    let third = p.order == Order::Third;
    json!({
        "v": v,
        "order": p.order.number(),
        "T": p.time_constant,
        "zeta": third.then_some(p.zeta),
        "two_zeta": third.then(|| p.two_zeta()),
        "K": p.gain,
        "KT": p.kt(),
        "hurwitz_margin": third.then(|| p.hurwitz_margin()),
        "stable": p.is_hurwitz_stable(),
    })
}

/// `params`.
pub(super) fn params(v: f64, p: &Plant, json: bool) -> String {
    if json {
        return pretty(&plant_json(Some(v), p));
    }
    format!(
        "v = {:.4} %: T2 = {:.6e} s, ζ = {:.6}, 2ζ = {:.6}, K = {:.4} 1/s, K·T2 = {:.6}\n\
         Hurwitz margin 2ζ − K·T2 = {:+.6}: the loop without backlash is {}\n",
        v * 100.0,
        p.time_constant,
        p.zeta,
        p.two_zeta(),
        p.gain,
        p.kt(),
        p.hurwitz_margin(),
        if p.is_hurwitz_stable() {
            "stable"
        } else {
            "unstable"
        }
    )
}

/// `hurwitz`.
pub(super) fn hurwitz(v: Option<f64>, json: bool) -> String {
    if json {
        return pretty(&json!({ "v_critical": v, "paper_v_critical": paper::PAPER_V_CRITICAL }));
    }
    match v {
        Some(v) => format!(
            "v* = {v:.8} ({:.4} %): 2ζ = K·T2 there; below it the loop without backlash is \
             stable (the paper states 1.48 %)\n",
            v * 100.0
        ),
        None => "the Hurwitz margin keeps its sign for 0 ≤ v ≤ 0.999\n".to_owned(),
    }
}

/// `simulate --format csv`: one line per sample; and the note for stderr when the run
/// diverged.
pub(super) fn trajectory_csv(s: &Simulated) -> (String, Option<String>) {
    let commanded = s.scenario.command != Command::None;
    let mut out = String::from("t_s,x_m,v_m_per_s,a_m_per_s2,xk_m,mode");
    out.push_str(if commanded { ",xa_m\n" } else { "\n" });
    for p in &s.run.samples {
        write!(
            out,
            "{:e},{:e},{:e},{:e},{:e},{}",
            p.t,
            p.x,
            p.v,
            p.a,
            p.xk,
            p.mode.name()
        )
        .ok();
        if commanded {
            write!(out, ",{:e}", p.xa).ok();
        }
        out.push('\n');
    }
    let note = matches!(s.run.stop, StopReason::Diverged { .. })
        .then(|| format!("note: {}", s.run.stop.describe()));
    (out, note)
}

/// `simulate --format json`: the plant, the scenario, the events and the samples.
pub(super) fn trajectory_json(s: &Simulated, v: Option<f64>) -> String {
    let run = &s.run;
    let mut out = json!({
        "plant": plant_json(v, &s.plant),
        "h": s.scenario.backlash, "x0": s.scenario.x0, "xk0": s.scenario.initial_output(),
        "sample_interval": run.sample_interval,
        "stop": run.stop.describe(),
        "diverged": matches!(run.stop, StopReason::Diverged { .. }),
        "events_total": run.events_total,
        "events": run.events,
        "samples": run.samples,
    });
    // With a command, its spec, and x_a beside every sample and event.
    if s.scenario.command != Command::None {
        out["command"] = json!(s.scenario.command.spec());
        let with_xa = |list: &mut Value, xa: &mut dyn Iterator<Item = f64>| {
            if let Value::Array(items) = list {
                for (item, x) in items.iter_mut().zip(xa) {
                    item["xa"] = json!(x);
                }
            }
        };
        with_xa(&mut out["samples"], &mut run.samples.iter().map(|p| p.xa));
        with_xa(&mut out["events"], &mut run.events.iter().map(|e| e.xa));
    }
    pretty(&out)
}

/// `limit-cycle`.
pub(super) fn limit_cycle(r: &LimitCycleReport, h: f64, json: bool) -> String {
    if json {
        return pretty(&json!({
            "amplitude": r.cycle.map(|c| c.amplitude),
            "period": r.cycle.map(|c| c.period),
            "stable": r.cycle.map(|c| c.stable),
            "multiplier": r.cycle.map(|c| c.multiplier),
            "amplitude_ratio": r.cycle.map(|c| c.amplitude / h),
            "KT": r.kt,
            "reason": r.reason,
        }));
    }
    match r.cycle {
        Some(c) => format!(
            "limit cycle: amplitude {:.6e} m (A/h = {:.6}), period {:.6e} s, {} \
             (dA'/dA = {:.4}); K·T = {:.4}\n",
            c.amplitude,
            c.amplitude / h,
            c.period,
            if c.stable { "stable" } else { "unstable" },
            c.multiplier,
            r.kt
        ),
        None => format!("{}\n", r.reason),
    }
}

/// `critical`.
pub(super) fn critical(r: &CriticalReport, h: f64, json: bool) -> String {
    if json {
        return pretty(&json!({
            "x0_critical": r.x0_critical,
            "amplitude_critical": r.orbit.map(|o| o.amplitude),
            "period": r.orbit.map(|o| o.period),
            "x0_critical_ratio": r.x0_critical.map(|x| x / h),
            "amplitude_ratio": r.orbit.map(|o| o.amplitude / h),
            "orbit": r.orbit,
            "hurwitz_margin": r.hurwitz_margin,
            "diverges_below": r.diverges_below,
            "reason": r.reason,
        }));
    }
    let mut out = String::new();
    if let Some(x0) = r.x0_critical {
        writeln!(
            out,
            "critical initial displacement x0_c = {x0:.9e} m (x0_c/h = {:.7})",
            x0 / h
        )
        .ok();
    }
    if let Some(o) = r.orbit {
        writeln!(
            out,
            "{} periodic orbit: amplitude {:.9e} m (A/h = {:.7}), period {:.6e} s, multipliers {:?}",
            if o.stable { "stable" } else { "unstable" },
            o.amplitude,
            o.amplitude / h,
            o.period,
            o.multipliers
        )
        .ok();
    }
    writeln!(out, "{}", r.reason).ok();
    out
}

/// `table1` and `reproduce`: each table with the printed and computed values, the
/// relative errors and the notes.
pub(super) fn reproductions(tables: &[Reproduction], json: bool) -> String {
    if json {
        return pretty(&serde_json::to_value(tables).unwrap_or(Value::Null));
    }
    let mut out = String::new();
    for t in tables {
        writeln!(out, "\n== {}", t.title).ok();
        write!(out, "{:>10}", t.key_label).ok();
        let printed = t.rows.iter().any(|r| r.printed_at.is_some());
        if printed {
            write!(out, " {:>10}", "printed").ok();
        }
        for l in &t.value_labels {
            write!(
                out,
                " | {:>12} {:>12} {:>9}",
                format!("{l} paper"),
                "computed",
                "rel.err"
            )
            .ok();
        }
        out.push('\n');
        for row in &t.rows {
            write!(out, "{:>10.3}", row.key).ok();
            if printed {
                let at = row.printed_at.map_or("-".to_owned(), |t| format!("{t:.3}"));
                write!(out, " {at:>10}").ok();
            }
            for c in &row.values {
                let comp = c.computed.map_or("none".to_owned(), |v| format!("{v:.6}"));
                let err = c.rel_error().map_or("-".to_owned(), |e| format!("{e:.2e}"));
                write!(out, " | {:>12.6} {:>12} {:>9}", c.paper, comp, err).ok();
            }
            if let Some(n) = &row.note {
                write!(out, "  ({n})").ok();
            }
            out.push('\n');
        }
        writeln!(
            out,
            "max relative error (rows without a note): {:.2e}",
            t.max_rel_error()
        )
        .ok();
        for n in &t.notes {
            writeln!(out, "note: {n}").ok();
        }
    }
    out
}

/// `fit`: the estimates with their deviations, the residual, the iterations; as JSON the
/// keys h, x0, K, T, zeta, v (null when fitted by hand), rms, std (the one-sigma
/// deviation of each fitted key, null when undetermined), undetermined (the reason, per
/// key), iterations, evaluations and notes, SI units.
pub(super) fn fit(f: &crate::sim::fit::Fit, json: bool) -> String {
    let plant = &f.scenario.plant;
    if json {
        let (std, undetermined) = deviation_maps(&f.estimates);
        return pretty(&json!({
            "order": plant.order.number(),
            "h": f.scenario.backlash,
            "x0": f.scenario.x0,
            "K": plant.gain,
            "T": plant.time_constant,
            "zeta": (plant.order == crate::sim::Order::Third).then_some(plant.zeta),
            "v": f.air_ratio,
            "rms": f.rms,
            "noise": f.noise,
            "std": std,
            "undetermined": undetermined,
            "iterations": f.iterations,
            "evaluations": f.evaluations,
            "starts": { "screened": f.starts.0, "polished": f.starts.1 },
            "notes": f.notes,
        }));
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

/// The JSON maps of a fit's deviations (`std`, null where undetermined) and of the
/// reasons a parameter is undetermined (`undetermined`), by key.
fn deviation_maps(
    estimates: &[crate::sim::fit::Estimate],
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
    estimates: &[crate::sim::fit::Estimate],
    plant: &crate::sim::Plant,
) {
    use crate::sim::fit::Key;
    for (key, value) in [
        (Key::K, plant.gain),
        (Key::T, plant.time_constant),
        (Key::Zeta, plant.zeta),
    ] {
        if !estimates.iter().any(|e| e.key == key)
            && (key != Key::Zeta || plant.order == crate::sim::Order::Third)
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
fn reasons_and_notes(out: &mut String, estimates: &[crate::sim::fit::Estimate], notes: &[String]) {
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
pub(super) fn joint_fit(f: &crate::sim::fit::JointFit, json: bool) -> String {
    if json {
        return joint_fit_json(f);
    }
    joint_fit_text(f)
}

/// `fit` of several records as JSON.
fn joint_fit_json(f: &crate::sim::fit::JointFit) -> String {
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
        .find(|r| r.role == crate::sim::fit::Role::Fitted);
    pretty(&json!({
        "order": plant.order.number(),
        "h": f.scenario.backlash,
        "x0": first.map(|r| r.x0.value),
        "K": plant.gain,
        "T": plant.time_constant,
        "zeta": (plant.order == crate::sim::Order::Third).then_some(plant.zeta),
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
    }))
}

/// `fit` of several records as text.
fn joint_fit_text(f: &crate::sim::fit::JointFit) -> String {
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
            crate::sim::fit::Role::Fitted => "fitted",
            crate::sim::fit::Role::Validation => "validation",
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
pub(super) fn design(d: &crate::sim::fit::Design, json: bool) -> String {
    let label = |c: crate::sim::fit::Candidate| match c.command {
        crate::sim::Command::Step { amplitude } => format!("step of {amplitude:.3e} m"),
        crate::sim::Command::Sine {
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
        |s: &[(crate::sim::fit::Key, Option<f64>)]| -> serde_json::Map<String, serde_json::Value> {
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

/// `speed`: a line per case (median time, runs, and the rate where counted), or JSON.
pub(super) fn speed(figures: &[crate::sim::speed::Figure], json: bool) -> String {
    if json {
        return pretty(&json!(figures));
    }
    let mut out = String::new();
    for f in figures {
        let _ = write!(
            out,
            "{:<26} {:>12.1} µs  ({} runs)",
            f.name,
            f.seconds * 1e6,
            f.runs
        );
        if let Some(rate) = f.per_second {
            let _ = write!(out, "  {rate:.3e} per second");
        }
        out.push('\n');
    }
    out
}
