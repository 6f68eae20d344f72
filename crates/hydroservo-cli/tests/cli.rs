//! Contract: `hydroservo-cli` answers every documented subcommand in SI units with the
//! documented JSON keys, and refuses bad input (out-of-range or non-finite numbers,
//! missing K/T, unknown flags) with a message on stderr and a non-zero exit code.

// Native only: it drives the UI (kittest) or runs the CLI as a process.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use std::process::{Command, Output};

use serde_json::Value;

fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hydroservo-cli"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = cli(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn fails(args: &[&str]) -> String {
    let out = cli(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.trim().is_empty(), "{args:?}: empty stderr");
    err
}

#[test]
fn params_json_keys() {
    let v = json(&["params", "--v", "0.02", "--json"]);
    for key in [
        "v",
        "T",
        "zeta",
        "two_zeta",
        "K",
        "KT",
        "hurwitz_margin",
        "stable",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!((v["T"].as_f64().unwrap() - 5.4679e-4).abs() < 1e-7);
    assert_eq!(v["stable"], Value::Bool(false));
    // Physical overrides reach the formulas.
    let heavy = json(&["params", "--v", "0.02", "--mass", "40", "--json"]);
    assert!(heavy["T"].as_f64().unwrap() > 1.4 * v["T"].as_f64().unwrap());
}

#[test]
fn hurwitz_and_table1() {
    let v = json(&["hurwitz", "--json"]);
    assert!((v["v_critical"].as_f64().unwrap() - 0.015328).abs() < 2e-6);
    let t = json(&["table1", "--json"]);
    assert_eq!(t[0]["rows"].as_array().unwrap().len(), 12);
}

#[test]
fn limit_cycle_and_critical() {
    let lc = json(&[
        "limit-cycle",
        "--order",
        "2",
        "--k",
        "20140",
        "--t",
        "1e-3",
        "--h",
        "1e-5",
        "--json",
    ]);
    assert!((lc["amplitude"].as_f64().unwrap() / 1e-5 - 4.817).abs() < 1e-3);
    assert_eq!(lc["stable"], Value::Bool(true));
    let none = json(&[
        "limit-cycle",
        "--order",
        "2",
        "--k",
        "957",
        "--t",
        "2.39e-4",
        "--h",
        "1e-5",
        "--json",
    ]);
    assert!(none["amplitude"].is_null());
    assert!(none["reason"].as_str().unwrap().contains("no limit cycle"));
    let c = json(&[
        "critical",
        "--k",
        "1000",
        "--t",
        "5.467e-4",
        "--two-zeta",
        "0.483438",
        "--h",
        "2e-5",
        "--json",
    ]);
    assert!((c["x0_critical"].as_f64().unwrap() / 2e-5 - 5.51627).abs() < 1e-4);
    assert!((c["amplitude_critical"].as_f64().unwrap() / 2e-5 - 3.25400).abs() < 1e-4);
    assert!(c["period"].as_f64().unwrap() > 0.0);
    let stable = json(&["critical", "--v", "0.01", "--h", "2e-5", "--json"]);
    assert!(stable["x0_critical"].is_null());
}

#[test]
fn simulate_csv_and_json() {
    let out = cli(&[
        "simulate", "--v", "0.02", "--h", "2e-5", "--x0", "1e-4", "--t-end", "1e-3", "--dt", "1e-4",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t_s,x_m,v_m_per_s,a_m_per_s2,xk_m,mode"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    assert_eq!(rows.len(), 11);
    assert!((rows[0][1].parse::<f64>().unwrap() - 1e-4).abs() < 1e-15);
    let v = json(&[
        "simulate",
        "--order",
        "3",
        "--k",
        "1000",
        "--t",
        "5.467e-4",
        "--two-zeta",
        "0.483438",
        "--h",
        "2e-5",
        "--x0",
        "1.1011e-4",
        "--t-end",
        "1e-3",
        "--dt",
        "5e-4",
        "--format",
        "json",
    ]);
    let x = v["samples"][1]["x"].as_f64().unwrap();
    assert!((x * 1e6 - 104.68).abs() < 0.1, "{x}");
    let rk = json(&[
        "simulate", "--v", "0.02", "--h", "2e-5", "--x0", "1e-4", "--t-end", "1e-3", "--method",
        "rk4", "--dt", "1e-5", "--sample", "1e-4", "--format", "json",
    ]);
    assert_eq!(rk["samples"].as_array().unwrap().len(), 11);
}

#[test]
fn reproduce_lists_every_table() {
    let v = json(&["reproduce", "--json"]);
    let ids: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["table1", "table3", "table4", "table5", "table6"]);
}

#[test]
fn bad_input_fails_clearly() {
    let e = fails(&["params", "--v", "1.0"]);
    assert!(e.contains("air volume ratio"), "{e}");
    fails(&["params", "--v", "-0.1"]);
    fails(&["params", "--v", "nan"]);
    fails(&["params", "--v", "abc"]);
    fails(&["params"]);
    fails(&["params", "--v", "0.02", "--bogus"]);
    let e = fails(&["limit-cycle", "--order", "2", "--h", "1e-5"]);
    assert!(e.contains("--k"), "{e}");
    let e = fails(&[
        "limit-cycle",
        "--order",
        "2",
        "--k",
        "10",
        "--t",
        "1e-3",
        "--h",
        "-1",
    ]);
    assert!(e.contains("backlash"), "{e}");
    fails(&[
        "limit-cycle",
        "--order",
        "2",
        "--k",
        "10",
        "--t",
        "1e-3",
        "--h",
        "inf",
    ]);
    fails(&["critical", "--k", "1000", "--t", "5e-4", "--h", "1e-5"]);
    fails(&["critical", "--v", "0.02", "--h", "nan"]);
    fails(&["critical", "--v", "0.02", "--h", "-2e-5"]);
    // Negative positions are valid input.
    let out = cli(&[
        "simulate", "--v", "0.02", "--h", "2e-5", "--x0", "-1e-4", "--xk0", "-1.1e-4", "--t-end",
        "1e-4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    fails(&[
        "simulate", "--v", "0.02", "--h", "1e-5", "--x0", "1e-4", "--t-end", "-1",
    ]);
    fails(&[
        "simulate", "--order", "4", "--v", "0.02", "--h", "1e-5", "--x0", "1e-4", "--t-end", "1",
    ]);
    for sub in [
        "params",
        "table1",
        "hurwitz",
        "simulate",
        "limit-cycle",
        "critical",
        "reproduce",
    ] {
        let out = cli(&[sub, "--help"]);
        assert!(out.status.success(), "{sub} --help");
    }
}

/// `fit` reads `simulate`'s own CSV and gives back the parameters that made it, with the
/// documented keys in SI units; by hand the element itself; bad files fail with the file
/// and the line named.
#[test]
fn fit_reads_a_simulated_run_back() {
    let dir = std::env::temp_dir().join(format!("hydroservo-cli-fit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = cli(&[
        "simulate", "--v", "0.013", "--h", "15e-6", "--x0", "80e-6", "--t-end", "0.03", "--sample",
        "2e-5",
    ]);
    assert!(run.status.success());
    let file = dir.join("run.csv");
    std::fs::write(&file, &run.stdout).unwrap();
    let path = file.to_str().unwrap();
    let v = json(&["fit", "--data", path, "--json"]);
    for (key, truth) in [("h", 15e-6), ("x0", 80e-6), ("v", 0.013)] {
        let got = v[key].as_f64().unwrap();
        assert!((got / truth - 1.0).abs() < 1e-6, "{key}: {got}");
        assert!(v["std"][key].as_f64().is_some(), "std.{key}: {v}");
    }
    assert!(v["rms"].as_f64().unwrap() < 1e-12, "{v}");
    assert!(v["K"].as_f64().is_some() && v["T"].as_f64().is_some() && v["zeta"].as_f64().is_some());
    assert!(v["iterations"].as_u64().unwrap() > 0);
    let hand = json(&["fit", "--data", path, "--by-hand", "--json"]);
    assert!(hand["v"].is_null(), "{hand}");
    let plant = json(&["params", "--v", "0.013", "--json"]);
    let k = plant["K"].as_f64().unwrap();
    assert!(
        (hand["K"].as_f64().unwrap() / k - 1.0).abs() < 1e-5,
        "{hand} against {plant}"
    );
    let text = String::from_utf8(cli(&["fit", "--data", path]).stdout).unwrap();
    assert!(
        text.contains("± 1 sigma") && text.contains("residual RMS"),
        "{text}"
    );

    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,x_m\n0,1e-4\n1e-4,abc\n").unwrap();
    let err = fails(&["fit", "--data", bad.to_str().unwrap()]);
    assert!(
        err.contains("bad.csv: line 3: the displacement \"abc\" is not a number"),
        "{err}"
    );
    let err = fails(&["fit", "--data", dir.join("absent.csv").to_str().unwrap()]);
    assert!(err.contains("cannot read"), "{err}");
    let err = fails(&["fit", "--data", path, "--order", "4"]);
    assert!(err.contains("--order 4"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `simulate`'s run (v = 1.3 %, h = 15 µm, 30 ms every 20 µs) from x0 under a command,
/// with a deterministic noise of about 0.2 µm on x, written to `dir/name`: its path.
fn noisy_run(dir: &std::path::Path, name: &str, x0: &str, command: &str) -> String {
    let run = cli(&[
        "simulate",
        "--v",
        "0.013",
        "--h",
        "15e-6",
        "--x0",
        x0,
        "--t-end",
        "0.03",
        "--sample",
        "2e-5",
        "--command",
        command,
    ]);
    assert!(run.status.success());
    let text = String::from_utf8(run.stdout).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut cells: Vec<String> = line.split(',').map(str::to_owned).collect();
        if i > 0 {
            let x: f64 = cells[1].parse().unwrap();
            let noise = 0.35e-6 * ((i as f64 * 12.9898).sin() * 43_758.545).fract();
            cells[1] = format!("{:e}", x + noise);
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    let file = dir.join(name);
    std::fs::write(&file, out).unwrap();
    file.to_str().unwrap().to_owned()
}

/// `fit` of several records: two releases fitted together, a step record for validation
/// with its command, per-record offsets and the profiles; the JSON has records (with
/// their roles), profile (the truth inside the 95 % interval), correlation (a symmetric
/// matrix with a unit diagonal over the named coordinates) and validation_rms; bad
/// specs name their flag.
#[test]
fn fit_of_several_records() {
    let dir = std::env::temp_dir().join(format!("hydroservo-cli-joint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, x0: &str, command: &str| noisy_run(&dir, name, x0, command);
    let a = write("a.csv", "80e-6", "none");
    let b = write("b.csv", "-60e-6", "none");
    let c = write("c.csv", "0", "step:1e-4");
    let spec = format!("{c}=step:1e-4");
    let v = json(&[
        "fit",
        "--data",
        &a,
        "--data",
        &b,
        "--validate",
        &c,
        "--command-of",
        &spec,
        "--offset",
        "--delay",
        "--profile",
        "--json",
    ]);
    let records = v["records"].as_array().unwrap();
    assert_eq!(records.len(), 3, "{v}");
    assert_eq!(records[2]["role"], "validation", "{v}");
    assert!(
        (records[1]["x0"].as_f64().unwrap() / -60e-6 - 1.0).abs() < 0.01,
        "{v}"
    );
    assert!(records[0]["offset"].as_f64().is_some(), "{v}");
    let delay = records[0]["delay"].as_f64().unwrap();
    assert!(
        delay.abs() <= 4.0 * records[0]["delay_std"].as_f64().unwrap(),
        "{v}"
    );
    let rms = v["validation_rms"].as_f64().unwrap();
    assert!(rms < 1e-6, "validation RMS {rms}");
    for (key, truth) in [("h", 15e-6), ("v", 0.013)] {
        let p = &v["profile"][key];
        let (lo, hi) = (p["lo95"].as_f64().unwrap(), p["hi95"].as_f64().unwrap());
        assert!(
            lo < p["value"].as_f64().unwrap() && p["value"].as_f64().unwrap() < hi,
            "{p}"
        );
        assert!(
            lo <= truth && truth <= hi,
            "{key}: [{lo}, {hi}] against {truth}"
        );
        assert!(
            p["lo68"].as_f64().unwrap() >= lo && p["hi68"].as_f64().unwrap() <= hi,
            "{p}"
        );
    }
    let names = v["correlation"]["names"].as_array().unwrap();
    let matrix = v["correlation"]["matrix"].as_array().unwrap();
    assert_eq!(names.len(), 2 + 2 * 3, "{names:?}");
    for (i, row) in matrix.iter().enumerate() {
        let row = row.as_array().unwrap();
        assert_eq!(row.len(), names.len());
        assert!((row[i].as_f64().unwrap() - 1.0).abs() < 1e-12);
        for (j, c) in row.iter().enumerate() {
            let back = matrix[j][i].as_f64().unwrap();
            assert!(
                (c.as_f64().unwrap() - back).abs() < 1e-12,
                "not symmetric at {i},{j}"
            );
        }
    }
    let text =
        String::from_utf8(cli(&["fit", "--data", &a, "--data", &b, "--profile"]).stdout).unwrap();
    assert!(
        text.contains("profile of h: 68 % [") && text.contains("correlation ("),
        "{text}"
    );

    std::fs::remove_dir_all(&dir).ok();
}

/// `fit`'s flags of several records are refused in words that name the flag: a FILE=SPEC
/// without its `=`, a file that is not a record, a command or a state that is not one, a
/// window without enough samples.
#[test]
fn bad_flags_of_several_records_are_named() {
    let dir = std::env::temp_dir().join(format!("hydroservo-cli-flags-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = noisy_run(&dir, "a.csv", "80e-6", "none");
    let err = fails(&["fit", "--data", &a, "--command-of", "step:1e-4"]);
    assert!(
        err.contains("--command-of step:1e-4: expected FILE=SPEC"),
        "{err}"
    );
    let err = fails(&["fit", "--data", &a, "--command-of", "other.csv=step:1e-4"]);
    assert!(err.contains("other.csv is not one of the records"), "{err}");
    let err = fails(&["fit", "--data", &a, "--command-of", &format!("{a}=jump:1")]);
    assert!(
        err.contains("--command-of") && err.contains("not a command"),
        "{err}"
    );
    let err = fails(&[
        "fit",
        "--data",
        &a,
        "--initial-of",
        &format!("{a}=sideways"),
    ]);
    assert!(
        err.contains("--initial-of") && err.contains("below, above or centred"),
        "{err}"
    );
    let err = fails(&["fit", "--data", &a, "--from", "0.02", "--to", "0.0201"]);
    assert!(
        err.contains("a.csv") && err.contains("at least 20"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `design` prints the predicted σ of h and v for each candidate after the records'
/// fit, the best for h marked and the smallest predicted σ_h; its JSON has now, predicted
/// (per candidate run, at, sigma per key) and best; a bad range is named.
#[test]
fn design_ranks_the_candidate_runs() {
    let dir = std::env::temp_dir().join(format!("hydroservo-cli-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = noisy_run(&dir, "a.csv", "60e-6", "none");
    let v = json(&[
        "design",
        "--data",
        &a,
        "--range",
        "20e-6:200e-6",
        "--points",
        "7",
        "--json",
    ]);
    let predicted = v["predicted"].as_array().unwrap();
    assert_eq!(predicted.len(), 7, "{v}");
    let best = v["best"].as_u64().unwrap() as usize;
    let sigma_h = |p: &serde_json::Value| p["sigma"]["h"].as_f64().unwrap();
    for p in predicted {
        assert!(sigma_h(p) >= sigma_h(&predicted[best]), "{v}");
        assert!(
            sigma_h(p) <= v["now"]["h"].as_f64().unwrap() * (1.0 + 1e-9),
            "a run adds information"
        );
    }
    assert!((predicted[0]["at"].as_f64().unwrap() - 20e-6).abs() < 1e-15);
    let text = String::from_utf8(
        cli(&[
            "design",
            "--data",
            &a,
            "--kind",
            "sine",
            "--range",
            "20:400",
            "--points",
            "3",
            "--amplitude",
            "5e-5",
        ])
        .stdout,
    )
    .unwrap();
    assert!(
        text.contains("sine 5.00e-5 m at 20.0000 Hz") && text.contains("← best for h"),
        "{text}"
    );
    let err = fails(&["design", "--data", &a, "--range", "20e-6"]);
    assert!(err.contains("--range 20e-6: expected LO:HI"), "{err}");
    let err = fails(&["design", "--data", &a, "--kind", "sine", "--range", "0:10"]);
    assert!(err.contains("above 0 Hz"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Contract: `bode --json` has one row per frequency, log-spaced from --from to --to, with
/// the documented keys; without play the simulated gain and phase are the linear loop's
/// (the closed loop K/(s(Ts+1)) + K worked here by hand) and the describing function's
/// one solution is the same. Its CSV has the same numbers.
#[test]
fn bode_rows_without_play_are_the_linear_loop() {
    let args = [
        "bode",
        "--order",
        "2",
        "--k",
        "1000",
        "--t",
        "5e-4",
        "--h",
        "0",
        "--amplitude",
        "1e-4",
        "--from",
        "10",
        "--to",
        "1000",
        "--points",
        "5",
    ];
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let v = json(&with_json);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 5);
    for (i, row) in rows.iter().enumerate() {
        for key in [
            "f",
            "gain",
            "phase_deg",
            "settled",
            "linear_gain",
            "linear_phase_deg",
            "df",
        ] {
            assert!(row.get(key).is_some(), "row {i} lacks {key}: {row}");
        }
        let f = row["f"].as_f64().unwrap();
        let expected = 10.0 * 10f64.powf(0.5 * i as f64);
        assert!(
            (f - expected).abs() < 1e-9 * expected,
            "{f} against {expected}"
        );
        // G/(1 + G) with G = K/(jω(jωT + 1)): K/(K − ω²T + jω).
        let w = std::f64::consts::TAU * f;
        let (re, im) = (1000.0 - w * w * 5e-4, w);
        let gain = 1000.0 / re.hypot(im);
        let phase = -im.atan2(re).to_degrees();
        assert_eq!(row["settled"], true, "{row}");
        for (g, p) in [
            (&row["gain"], &row["phase_deg"]),
            (&row["linear_gain"], &row["linear_phase_deg"]),
            (&row["df"][0]["gain"], &row["df"][0]["phase_deg"]),
        ] {
            let (g, p) = (g.as_f64().unwrap(), p.as_f64().unwrap());
            assert!((g - gain).abs() < 1e-6 * gain, "{f} Hz: {g} against {gain}");
            assert!((p - phase).abs() < 1e-4, "{f} Hz: {p}° against {phase}°");
        }
        assert_eq!(row["df"].as_array().unwrap().len(), 1);
    }
    let out = cli(&args);
    assert!(out.status.success());
    let csv = String::from_utf8(out.stdout).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (line, row) in lines.zip(rows) {
        let cells: Vec<&str> = line.split(',').collect();
        for key in ["f", "gain", "phase_deg", "linear_gain"] {
            let cell: f64 = cells[col(key)].parse().unwrap();
            assert_eq!(cell, row[key].as_f64().unwrap(), "{key}");
        }
    }
}

/// Contract: `bode` refuses a range that is not 0 < from < to, a command amplitude that is
/// not positive and a count outside 2–10000, each by name.
#[test]
fn bode_refuses_bad_ranges() {
    let base = ["bode", "--v", "0.01", "--h", "2e-5"];
    for (extra, word) in [
        (
            &["--amplitude", "1e-5", "--from", "300", "--to", "30"][..],
            "from",
        ),
        (
            &["--amplitude", "1e-5", "--from", "-1", "--to", "30"][..],
            "from",
        ),
        (
            &["--amplitude", "0", "--from", "10", "--to", "30"][..],
            "amplitude",
        ),
        (
            &["--amplitude", "nan", "--from", "10", "--to", "30"][..],
            "amplitude",
        ),
        (
            &[
                "--amplitude",
                "1e-5",
                "--from",
                "10",
                "--to",
                "30",
                "--points",
                "1",
            ][..],
            "points",
        ),
    ] {
        let mut args = base.to_vec();
        args.extend(extra);
        let err = fails(&args);
        assert!(err.contains(word), "{args:?}: {err}");
    }
}
