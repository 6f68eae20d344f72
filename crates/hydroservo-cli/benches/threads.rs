//! The studies' speed-up on every core against one thread, on the machine it runs on:
//! `cargo bench -p hydroservo-cli --bench threads`. Each case runs the command line's own
//! code (`hydroservo_cli::run`) on 1 thread and on all of them, checks that the outputs are
//! the same, and prints the median time of each and their ratio.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A bench that cannot run says so.

use std::time::Instant;

/// The median wall-clock time (s) of `runs` runs of `args`, and its output.
fn median(args: &[String], runs: usize) -> (f64, String) {
    let mut times = Vec::new();
    let mut out = String::new();
    for _ in 0..runs {
        let start = Instant::now();
        out = hydroservo_cli::run_args(args.iter().cloned()).expect("the command runs");
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[runs / 2], out)
}

fn main() {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let cases: [(&str, &[&str]); 4] = [
        (
            "sweep v, 200 values",
            &["sweep", "--over", "v", "--n", "200"],
        ),
        (
            "sweep K·T, 200 values",
            &["sweep", "--over", "kt", "--n", "200"],
        ),
        ("map, 200 v × 4 h", &["map", "--n", "200"]),
        (
            "bode, 24 frequencies",
            &[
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
                "300",
                "--points",
                "24",
            ],
        ),
    ];
    println!("{cores} cores");
    for (name, args) in cases {
        let with = |threads: usize| -> Vec<String> {
            ["--threads".to_owned(), threads.to_string()]
                .into_iter()
                .chain(args.iter().map(|a| (*a).to_owned()))
                .collect()
        };
        let (one, out_one) = median(&with(1), 5);
        let (all, out_all) = median(&with(cores), 5);
        assert_eq!(
            out_one, out_all,
            "{name}: the output changed with the threads"
        );
        println!(
            "{name:<24} 1 thread {:>8.1} ms   {cores} threads {:>8.1} ms   speed-up ×{:.2}",
            one * 1e3,
            all * 1e3,
            one / all
        );
    }
}
