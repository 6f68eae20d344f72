//! Contract: `--threads N` changes how long a study takes, never what it prints (sweep,
//! map, bode, the design's candidates, the fit's profiles, byte for byte); `--shard I/N`
//! and `merge` give back exactly the unsharded table, shards in any order; a bad thread
//! count, a missing, doubled or foreign shard is refused by name.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hydroservo-cli"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(args: &[&str]) -> String {
    let out = cli(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn fails(args: &[&str]) -> String {
    let out = cli(args);
    assert!(!out.status.success(), "{args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("hydroservo-threads-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The same output on 1, 2 and 3 threads (and rayon's default).
fn same_on_any_threads(args: &[&str]) -> String {
    let one = stdout(&[&["--threads", "1"][..], args].concat());
    for n in ["2", "3"] {
        assert_eq!(
            stdout(&[&["--threads", n][..], args].concat()),
            one,
            "{args:?} on {n} threads"
        );
    }
    assert_eq!(stdout(args), one, "{args:?} on the default threads");
    one
}

#[test]
fn threads_never_change_a_study() {
    let sweep = same_on_any_threads(&["sweep", "--over", "v", "--n", "9"]);
    assert_eq!(sweep.lines().count(), 10);
    same_on_any_threads(&[
        "sweep", "--over", "kt", "--from", "3.2", "--to", "300", "--n", "7", "--log",
    ]);
    same_on_any_threads(&["map", "--n", "5", "--h", "1e-5,3e-5"]);
    same_on_any_threads(&[
        "bode",
        "--v",
        "0.012",
        "--h",
        "5e-6",
        "--amplitude",
        "1e-4",
        "--from",
        "5",
        "--to",
        "200",
        "--points",
        "5",
        "--json",
    ]);
}

/// A noisy release of the third-order loop written as a record.
fn record(dir: &Path) -> String {
    let text = stdout(&[
        "simulate", "--v", "0.013", "--h", "15e-6", "--x0", "60e-6", "--t-end", "0.03", "--sample",
        "5e-5",
    ]);
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut cells: Vec<String> = line.split(',').map(str::to_owned).collect();
        if i > 0 {
            let x: f64 = cells[1].parse().unwrap();
            let noise = 0.3e-6 * ((i as f64 * 12.9898).sin() * 43_758.545).fract();
            cells[1] = format!("{:e}", x + noise);
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    let file = dir.join("a.csv");
    std::fs::write(&file, out).unwrap();
    file.to_str().unwrap().to_owned()
}

#[test]
fn threads_never_change_a_fit_or_a_design() {
    let dir = scratch("fit");
    let a = record(&dir);
    let profiles = same_on_any_threads(&["fit", "--data", &a, "--profile", "--json"]);
    assert!(profiles.contains("\"profile\""), "{profiles}");
    same_on_any_threads(&[
        "design",
        "--data",
        &a,
        "--range",
        "20e-6:200e-6",
        "--points",
        "4",
        "--json",
    ]);
}

#[test]
fn shards_merge_into_the_whole_table() {
    let dir = scratch("shards");
    for (verb, n) in [
        (&["sweep", "--over", "v"][..], "7"),
        (&["map", "--h", "2e-5"][..], "5"),
    ] {
        let whole = stdout(&[verb, &["--n", n]].concat());
        for count in [1, 3, 7] {
            let mut files = Vec::new();
            // Written last to first: merge takes the shards in any order.
            for i in (1..=count).rev() {
                let share = format!("{i}/{count}");
                let text = stdout(&[verb, &["--n", n, "--shard", &share]].concat());
                assert!(
                    text.starts_with(&format!("# hydroservo shard {share} of {n} rows\n")),
                    "{text}"
                );
                let file = dir.join(format!("{}-{i}-of-{count}.csv", verb[0]));
                std::fs::write(&file, text).unwrap();
                files.push(file.to_str().unwrap().to_owned());
            }
            let args: Vec<&str> = std::iter::once("merge")
                .chain(files.iter().map(String::as_str))
                .collect();
            assert_eq!(stdout(&args), whole, "{verb:?} in {count} shards");
        }
    }
}

#[test]
fn bad_shards_and_threads_are_refused_by_name() {
    let dir = scratch("bad");
    let write = |name: &str, args: &[&str]| {
        let file = dir.join(name);
        std::fs::write(&file, stdout(args)).unwrap();
        file.to_str().unwrap().to_owned()
    };
    let one = write(
        "1.csv",
        &["sweep", "--over", "v", "--n", "6", "--shard", "1/2"],
    );
    let two = write(
        "2.csv",
        &["sweep", "--over", "v", "--n", "6", "--shard", "2/2"],
    );
    let other = write(
        "o.csv",
        &["sweep", "--over", "v", "--n", "8", "--shard", "2/2"],
    );
    let whole = write("w.csv", &["sweep", "--over", "v", "--n", "6"]);
    assert!(fails(&["merge", &one]).contains("shards 2 of 2 are missing"));
    assert!(fails(&["merge", &one, &one, &two]).contains("given twice"));
    assert!(fails(&["merge", &one, &other]).contains("another table"));
    assert!(fails(&["merge", &whole]).contains("not a shard"));
    // A first line whose numbers are out of bounds is not a shard line either.
    let huge = dir.join("huge.csv");
    std::fs::write(
        &huge,
        "# hydroservo shard 1/100000000000000 of 0 rows\nv (%)\n",
    )
    .unwrap();
    assert!(fails(&["merge", huge.to_str().unwrap()]).contains("not a shard"));
    // A shard with a row cut off.
    let text = std::fs::read_to_string(&two).unwrap();
    let cut: String = text.lines().take(3).flat_map(|l| [l, "\n"]).collect();
    let short = dir.join("short.csv");
    std::fs::write(&short, cut).unwrap();
    let err = fails(&["merge", &one, short.to_str().unwrap()]);
    assert!(err.contains("has 1 rows, expected 3"), "{err}");
    for bad in ["0/3", "4/3", "2", "a/b"] {
        let err = fails(&["sweep", "--over", "v", "--shard", bad]);
        assert!(err.contains("expected I/N"), "{bad}: {err}");
    }
    assert!(fails(&["--threads", "0", "sweep", "--over", "v"]).contains("at least one thread"));
    assert!(fails(&["map", "--threads", "5000"]).contains("at most 1024"));
}
