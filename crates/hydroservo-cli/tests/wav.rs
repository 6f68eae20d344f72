//! Contract: `hydroservo-cli simulate … --wav FILE` writes the run as a 16-bit PCM mono
//! WAV whose hum is at the frequency `limit-cycle` gives for the loop (within 0.5 %),
//! divided by `--wav-speed`, at `--wav-rate`; a diverging run's note says that its sound
//! fades out; bad WAV flags are refused with words.

// Native only: it runs the CLI as a process.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use std::path::PathBuf;
use std::process::{Command, Output};

use hydroservo_core::sound::dominant_frequency;

fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hydroservo-cli"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The second-order loop of a lecture: T = 1 ms, K = 6000 1/s (K·T = 6), h = 10 µm.
const LOOP: [&str; 8] = ["--order", "2", "--k", "6000", "--t", "1e-3", "--h", "1e-5"];

fn wav_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

#[test]
fn the_wav_hums_at_the_limit_cycles_frequency() {
    let mut args = vec!["limit-cycle", "--json"];
    args.extend(LOOP);
    let out = cli(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f0 = 1.0 / lc["period"].as_f64().expect("a period");
    for (speed, rate) in [("1", 48_000), ("3", 44_100)] {
        let path = wav_path(&format!("hum-{speed}.wav"));
        let file = path.to_str().unwrap();
        let rate_arg = rate.to_string();
        let mut args = vec!["simulate", "--x0", "5e-5", "--t-end", "0.5", "--wav", file];
        args.extend(["--wav-speed", speed, "--wav-rate", &rate_arg]);
        args.extend(LOOP);
        let out = cli(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let note = String::from_utf8_lossy(&out.stderr);
        assert!(note.contains("wrote") && note.contains("dBFS"), "{note}");
        let mut reader = hound::WavReader::open(&path).expect("a WAV");
        let spec = reader.spec();
        assert_eq!(
            (spec.channels, spec.sample_rate, spec.bits_per_sample),
            (1, rate, 16)
        );
        let samples: Vec<f32> = reader
            .samples::<i16>()
            .map(|s| f32::from(s.unwrap()) / 32767.0)
            .collect();
        let speed: f64 = speed.parse().unwrap();
        let seconds = samples.len() as f64 / f64::from(rate);
        assert!((seconds - 0.5 * speed).abs() < 1e-3, "{seconds} s");
        let tail = &samples[samples.len() / 2..];
        let heard = dominant_frequency(tail, f64::from(rate), 20.0, 5000.0).expect("a hum");
        assert!(
            (heard / (f0 / speed) - 1.0).abs() < 5e-3,
            "slowed {speed}×: heard {heard} Hz, limit-cycle says {} Hz",
            f0 / speed
        );
        assert!(samples.iter().all(|s| s.abs() <= 0.9));
    }
}

#[test]
fn a_diverging_runs_wav_says_it_fades_and_bad_flags_are_refused() {
    let path = wav_path("diverges.wav");
    let file = path.to_str().unwrap();
    // The third-order loop at v = 2 % from above its critical x0 (5.58 h).
    let out = cli(&[
        "simulate",
        "--v",
        "0.02",
        "--h",
        "2e-5",
        "--x0",
        "1.4e-4",
        "--t-end",
        "0.3",
        "--wav",
        file,
        "--wav-quantity",
        "z",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let note = String::from_utf8_lossy(&out.stderr);
    assert!(
        note.contains("diverged") && note.contains("fades out"),
        "{note}"
    );
    let peak = hound::WavReader::open(&path)
        .unwrap()
        .samples::<i16>()
        .map(|s| s.unwrap().unsigned_abs())
        .max()
        .unwrap();
    assert!(
        peak > 3000 && f64::from(peak) <= 0.9 * 32767.0 + 1.0,
        "peak {peak}"
    );

    for (flags, words) in [
        (vec!["--wav", file, "--wav-speed", "0.5"], "slowing factor"),
        (vec!["--wav", file, "--wav-rate", "100"], "sample rate"),
        (vec!["--wav", file, "--wav-quantity", "y"], "no quantity"),
        (vec!["--wav-speed", "2"], "--wav"),
        (vec!["--wav", "/nonexistent-dir/x.wav"], "cannot create"),
    ] {
        let mut args = vec!["simulate", "--x0", "5e-5", "--t-end", "0.01"];
        args.extend(LOOP);
        args.extend(flags.iter().copied());
        let out = cli(&args);
        assert_eq!(out.status.code(), Some(2), "{flags:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(words), "{flags:?}: {err}");
    }
}
