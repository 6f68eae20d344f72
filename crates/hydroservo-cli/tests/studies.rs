//! Contract: `hydroservo-cli sweep` and `map` print the tables the app's session computes
//! and exports (the same CSV, byte for byte), with and without a range given, and refuse
//! a bad range with a message.
//! (The app's views run these jobs through `hydroservo_core::session`; the app's own tests
//! check that they draw them.)

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use hydroservo_core::session::Settings;
use hydroservo_core::session::studies::{self, spaced};
use hydroservo_core::session::table::Table;
use hydroservo_sim::{InitialBacklash, PhysicalParams};

/// Contract: `hydroservo-cli sweep` and `map` print the CSV the app exports.
#[test]
fn cli_sweep_and_map_match_the_app_tables() {
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_hydroservo-cli"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let csv = run(&[
        "sweep", "--over", "kt", "--from", "5", "--to", "500", "--n", "3", "--log",
    ]);
    let mut job = studies::kt_sweep(spaced(5.0, 500.0, 3, true));
    job.run_to_end();
    assert_eq!(csv, Table::of_kt_sweep(job.results()).to_csv());
    let csv = run(&[
        "map", "--v-from", "0.02", "--v-to", "0.03", "--n", "2", "--h", "2e-5",
    ]);
    let back = Table::from_csv(&csv).unwrap();
    let mut job = studies::v_sweep(
        PhysicalParams::default(),
        spaced(0.02, 0.03, 2, true),
        InitialBacklash::FromBelow,
    );
    job.run_to_end();
    assert_eq!(back, Table::of_map(job.results(), &[2e-5]));
    // At v = 2 %, h = 20 µm: the critical x0 of the readouts (111.515 µm).
    let x0 = back.rows[0][2].unwrap();
    assert!((x0 - 111.515).abs() < 1e-3, "x0_c = {x0} µm");
    for bad in [
        &["map", "--n", "1"][..],
        &["map", "--h", "-1e-5"],
        &[
            "sweep", "--over", "kt", "--from", "0", "--to", "10", "--log",
        ],
        &["sweep", "--over", "v", "--from", "nan", "--to", "0.1"],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_hydroservo-cli"))
            .args(bad)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad:?} should fail");
        assert!(!out.stderr.is_empty());
    }
}

/// Contract (issue 17): one spec of the studies' ranges serves the app and the CLI: the
/// CLI's `sweep` and `map` without a range print exactly the tables of the app's own jobs
/// (the Sweeps view's K·T sweep, the stability map's v sweep).
#[test]
fn cli_defaults_are_the_apps_studies() {
    use hydroservo_core::session::studies::spec;
    let mut session = hydroservo_core::session::Session::new(Settings::default());
    let a = session.view_mut().analysis_mut();
    let kt = a.kt_job();
    kt.run_to_end();
    let app_kt = Table::of_kt_sweep(kt.results()).to_csv();
    let cli_kt = hydroservo_cli::run_args(["sweep", "--over", "kt"]).unwrap();
    assert_eq!(cli_kt, app_kt);
    assert_eq!(
        Table::from_csv(&cli_kt).unwrap().rows.len(),
        spec::KT_POINTS
    );
    let s = Settings::default();
    let v = a.v_job(&s).unwrap();
    v.run_to_end();
    let app_map = Table::of_map(v.results(), &spec::MAP_H).to_csv();
    assert_eq!(hydroservo_cli::run_args(["map"]).unwrap(), app_map);
    let app_v = Table::of_v_sweep(v.results()).to_csv();
    assert_eq!(
        hydroservo_cli::run_args(["sweep", "--over", "v"]).unwrap(),
        app_v
    );
}
