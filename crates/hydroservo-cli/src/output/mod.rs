//! How the results of the subcommands are printed: text for people, JSON (`--json`) and
//! CSV for programs. SI units throughout; the text says the unit of every number.

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::commands::Simulated;

mod fit;
pub(super) use fit::{design, fit, joint_fit};
pub use fit::{fit_value, joint_fit_value};
use hydroservo_core::session::table::Table;
use hydroservo_sim::analysis::forced::{BodeRow, SineSteady};
use hydroservo_sim::analysis::{CriticalReport, LimitCycleReport};
use hydroservo_sim::paper::{self, Reproduction};
use hydroservo_sim::{Command, Order, Plant, StopReason};

/// `bode`: CSV (the table the app's Frequency response view exports) or JSON, whose
/// `df` lists every describing-function solution.
pub(super) fn bode(rows: &[BodeRow], json: bool) -> String {
    if !json {
        return Table::of_bode(rows).to_csv();
    }
    pretty(&bode_value(rows))
}

/// `bode --json`'s value: a list of rows.
pub fn bode_value(rows: &[BodeRow]) -> Value {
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
    Value::Array(rows)
}

/// Pretty JSON and a newline.
fn pretty(v: &Value) -> String {
    let mut out = serde_json::to_string_pretty(v).unwrap_or_default();
    out.push('\n');
    out
}

/// The linear element as JSON (`v` the air ratio it came from, if any).
pub fn plant_json(v: Option<f64>, p: &Plant) -> Value {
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
        return pretty(&limit_cycle_value(r, h));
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

/// `limit-cycle --json`'s value (`h` the play, m).
pub fn limit_cycle_value(r: &LimitCycleReport, h: f64) -> Value {
    json!({
        "amplitude": r.cycle.map(|c| c.amplitude),
        "period": r.cycle.map(|c| c.period),
        "stable": r.cycle.map(|c| c.stable),
        "multiplier": r.cycle.map(|c| c.multiplier),
        "amplitude_ratio": r.cycle.map(|c| c.amplitude / h),
        "KT": r.kt,
        "reason": r.reason,
    })
}

/// `critical --json`'s value (`h` the play, m).
pub fn critical_value(r: &CriticalReport, h: f64) -> Value {
    json!({
        "x0_critical": r.x0_critical,
        "amplitude_critical": r.orbit.map(|o| o.amplitude),
        "period": r.orbit.map(|o| o.period),
        "x0_critical_ratio": r.x0_critical.map(|x| x / h),
        "amplitude_ratio": r.orbit.map(|o| o.amplitude / h),
        "orbit": r.orbit,
        "hurwitz_margin": r.hurwitz_margin,
        "diverges_below": r.diverges_below,
        "reason": r.reason,
    })
}

/// `critical`.
pub(super) fn critical(r: &CriticalReport, h: f64, json: bool) -> String {
    if json {
        return pretty(&critical_value(r, h));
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

/// `speed`: a line per case (median time, runs, and the rate where counted), or JSON.
pub(super) fn speed(figures: &[hydroservo_sim::speed::Figure], json: bool) -> String {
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
