//! The run as sound and the plots as pitch (`hydroservo_core::sound`): the sound has the
//! run's own frequency and its own growth per cycle, never a sample beyond full scale,
//! a slowing that divides its pitch, and a plot's extremes at the ends of its pitch range.

use hydroservo_core::sound::{
    self, CEILING, HEADROOM, Signal, SoundOptions,
    plot::{self, PlotSoundOptions, TimePlot},
};
use hydroservo_sim::analysis::limit_cycle;
use hydroservo_sim::{
    EventKind, Method, PhysicalParams, Plant, Scenario, SimOptions, StopReason, simulate,
};

/// Contract: the frequency finder finds a tone's frequency, under a louder harmonic's
/// absence and beside quieter ones, to far better than the 0.5 % the tests ask of a
/// sound's pitch, and none in silence.
#[test]
fn the_frequency_finder_finds_a_tone() {
    let rate = 48_000.0;
    for f in [37.0, 251.3, 271.04, 1999.0] {
        let s: Vec<f32> = (0..24_000)
            .map(|k| {
                let t = f64::from(k) / rate;
                let w = std::f64::consts::TAU * f * t;
                (0.5 * w.sin() + 0.2 * (3.0 * w).sin() + 0.1 * (5.0 * w + 1.0).sin()) as f32
            })
            .collect();
        let got = sound::dominant_frequency(&s, rate, 20.0, 5000.0).expect("a peak");
        assert!((got / f - 1.0).abs() < 1e-4, "{f} Hz found at {got} Hz");
    }
    assert_eq!(
        sound::dominant_frequency(&vec![0.0; 4800], rate, 20.0, 5000.0),
        None
    );
    assert_eq!(
        sound::dominant_frequency(&[0.1; 8], rate, 20.0, 5000.0),
        None
    );
}

/// The second-order loop of the lecture: T = 1 ms, K = 6000 1/s (K·T = 6 > 3.0448),
/// h = 10 µm, released from 50 µm.
fn hunting() -> (Plant, Scenario) {
    let plant = Plant::second(6000.0, 1e-3).expect("a valid plant");
    (plant, Scenario::new(plant, 10e-6, 50e-6))
}

/// 30 ms of [`hunting`], sampled every 10 µs: the run the plot tests play.
fn hunting_run() -> hydroservo_sim::Trajectory {
    simulate(
        &hunting().1,
        &SimOptions {
            duration: 0.03,
            sample_interval: 1e-5,
            ..SimOptions::default()
        },
    )
    .expect("the run")
}

/// Contract: the sound of a second-order limit cycle has its spectral peak at 1/period of
/// `limit_cycle` within 0.5 %, at real time and slowed four times (the pitch divided by
/// four); its level is the headroom's.
#[test]
fn a_limit_cycle_hums_at_its_own_frequency_and_a_slowing_divides_it() {
    let (plant, scenario) = hunting();
    let period = limit_cycle(&plant, 10e-6, Method::Exact)
        .expect("the analysis runs")
        .cycle
        .expect("K·T = 6 has a limit cycle")
        .period;
    let f0 = 1.0 / period;
    for speed in [1.0, 4.0] {
        let options = SoundOptions {
            speed,
            ..SoundOptions::default()
        };
        let run = sound::run_for(&scenario, 0.6, &options).expect("the run");
        let s = sound::render(&run, &options).expect("the sound");
        assert!(!s.diverged && s.faded_at.is_none());
        assert!(
            (s.seconds() - 0.6 * speed).abs() < 1e-3,
            "{} s of sound",
            s.seconds()
        );
        // Over the last half, the cycle settled.
        let peak = s.frequency().expect("a hum");
        let want = f0 / speed;
        assert!(
            (peak / want - 1.0).abs() < 5e-3,
            "slowed {speed}×: peak at {peak} Hz, the cycle's frequency is {want} Hz"
        );
        assert!(
            (f64::from(s.peak) / HEADROOM - 1.0).abs() < 1e-6,
            "peak {}",
            s.peak
        );
    }
}

/// Growth per cycle: the ratio of successive peak-to-peak swings (from an extreme to the
/// next), a cycle apart, which a slow offset does not move.
fn growth(ext: &[f64]) -> Vec<f64> {
    let swings: Vec<f64> = ext.windows(2).map(|w| (w[0] - w[1]).abs()).collect();
    swings.windows(3).map(|w| w[2] / w[0]).collect()
}

/// Contract: a run's sound decays or grows by the run's own ratio per cycle: the run's
/// from the x of its reversal events, the sound's from its own extremes at those
/// instants (after the fade-in): the third-order loop at v = 2 % from below x0_c
/// (decays) and from above (grows, then fades out before the ceiling, said in
/// `faded_at`, silent after).
#[test]
fn a_run_is_heard_decaying_or_growing_by_its_own_ratio_per_cycle() {
    let plant = PhysicalParams::default()
        .third_order(0.02)
        .expect("v = 2 %");
    let h = 20e-6;
    // x0_c/h = 5.58 for this loop (tests/data/cli/critical.out).
    for (x0, grows, duration) in [(5.52 * h, false, 0.08), (5.64 * h, true, 0.5)] {
        let scenario = Scenario::new(plant, h, x0);
        let options = SoundOptions::default();
        let run = sound::run_for(&scenario, duration, &options).expect("the run");
        let s = sound::render(&run, &options).expect("the sound");
        let rate = f64::from(s.sample_rate);
        let end = s.faded_at.unwrap_or(s.seconds()) - sound::DIVERGENCE_FADE;
        // The sound's extreme next to each reversal (a sample of the sound is one of the
        // run's), after the fade-in and before any fade-out.
        let (mut run_ext, mut sound_ext) = (Vec::new(), Vec::new());
        for e in &run.events {
            if matches!(e.kind, EventKind::Reversal { .. } | EventKind::GapReversal)
                && e.t > sound::FADE + 1e-4
                && e.t < end
            {
                let k = (e.t * rate).round() as usize;
                let near = &s.samples[k - 3..=k + 3];
                // A maximum where the sound bends down.
                let v = if near[0] + near[6] < 2.0 * near[3] {
                    near.iter().fold(f32::MIN, |m, v| m.max(*v))
                } else {
                    near.iter().fold(f32::MAX, |m, v| m.min(*v))
                };
                run_ext.push(e.x);
                sound_ext.push(f64::from(v));
            }
        }
        let (rg, sg) = (growth(&run_ext), growth(&sound_ext));
        assert!(rg.len() >= 6, "{} cycles to compare: {run_ext:?}", rg.len());
        for (i, (r, q)) in rg.iter().zip(&sg).enumerate() {
            // The DC blocker's transient (5 Hz corner, the offset at most the play's
            // width) moves a swing by under 1 % of the swing.
            assert!(
                (q / r - 1.0).abs() < 0.01,
                "x0 = {x0}: cycle {i}: the sound's ratio {q} against the run's {r}"
            );
            assert_eq!(*r > 1.0, grows, "x0 = {x0}: ratio {r}");
        }
        if grows {
            let at = s.faded_at.expect("the swell fades out before the ceiling");
            let from = (at * rate) as usize;
            assert!(s.samples[from..].iter().all(|&v| v == 0.0));
            assert!(
                f64::from(s.peak) > 4.0 * sound::DIVERGING_START,
                "it swelled by 12 dB at least: peak {}",
                s.peak
            );
        } else {
            assert_eq!(s.faded_at, None);
        }
    }
}

/// Contract: whatever the run, no sample of its sound is beyond the ceiling (below full
/// scale) or not finite: diverging runs, either quantity, a run that does not move, an
/// enormous gain, small and large slowings, full volume; a run that did not diverge
/// peaks at the headroom.
#[test]
fn no_sample_is_ever_beyond_full_scale() {
    let third = PhysicalParams::default()
        .third_order(0.02)
        .expect("v = 2 %");
    let wild = Plant::second(2e6, 1e-3).expect("a valid plant");
    let cases = [
        (Scenario::new(third, 20e-6, 400e-6), 0.3),
        (Scenario::new(third, 20e-6, 0.0), 0.05),
        (Scenario::new(wild, 1e-6, 1e-3), 0.05),
        (hunting().1, 0.2),
    ];
    let mut diverged = 0;
    for (scenario, duration) in cases {
        for quantity in [Signal::X, Signal::Z] {
            for speed in [1.0, 3.7] {
                let options = SoundOptions {
                    quantity,
                    speed,
                    sample_rate: 44_100,
                    volume: 1.0,
                };
                let run = sound::run_for(&scenario, duration, &options).expect("the run");
                let s = sound::render(&run, &options).expect("the sound");
                diverged += usize::from(s.diverged);
                assert!(
                    s.samples
                        .iter()
                        .all(|v| v.is_finite() && f64::from(v.abs()) <= CEILING),
                    "{quantity:?} ×{speed}: peak {}",
                    s.peak
                );
                if !s.diverged {
                    assert!(
                        f64::from(s.peak) <= HEADROOM * (1.0 + 1e-6),
                        "peak {}",
                        s.peak
                    );
                }
            }
        }
    }
    assert!(diverged >= 4, "only {diverged} sounds of diverged runs");
}

/// Contract: bad options and runs with nothing to hear are refused with words, and a WAV
/// holds the sound's samples as 16-bit PCM at its rate.
#[test]
fn bad_options_are_refused_and_the_wav_holds_the_sound() {
    let (_, scenario) = hunting();
    let ok = SoundOptions::default();
    for bad in [
        SoundOptions { speed: 0.5, ..ok },
        SoundOptions {
            speed: f64::NAN,
            ..ok
        },
        SoundOptions {
            sample_rate: 100,
            ..ok
        },
        SoundOptions { volume: 2.0, ..ok },
    ] {
        let e = sound::run_for(&scenario, 0.01, &bad).expect_err("refused");
        assert!(!e.to_string().is_empty());
    }
    let long = SoundOptions {
        speed: 1000.0,
        ..ok
    };
    assert!(matches!(
        sound::run_for(&scenario, 1.0, &long),
        Err(sound::SoundError::TooLong { .. })
    ));
    assert!(Signal::parse("y").is_err());
    assert_eq!(Signal::parse("z").ok(), Some(Signal::Z));
    let one = simulate(
        &scenario,
        &SimOptions {
            duration: 0.0,
            ..SimOptions::default()
        },
    )
    .expect("a run of one sample");
    assert!(matches!(
        sound::render(&one, &ok),
        Err(sound::SoundError::TooShort(1))
    ));

    let run = sound::run_for(&scenario, 0.02, &ok).expect("the run");
    let s = sound::render(&run, &ok).expect("the sound");
    let mut bytes = std::io::Cursor::new(Vec::new());
    s.write_wav(&mut bytes).expect("written");
    bytes.set_position(0);
    let mut reader = hound::WavReader::new(bytes).expect("a WAV");
    let spec = reader.spec();
    assert_eq!(
        (spec.channels, spec.sample_rate, spec.bits_per_sample),
        (1, 48_000, 16)
    );
    let read: Vec<i16> = reader
        .samples::<i16>()
        .map(|v| v.expect("a sample"))
        .collect();
    assert_eq!(read, s.pcm16());
    assert_eq!(read.len(), 961);
}

/// Contract: a plot played as pitch maps its minimum to the low end of the range and its
/// maximum to the high end (the middle value to their geometric mean), ticks once per
/// reversal, is silent where the series rests, and pans from left to right.
#[test]
fn a_plot_is_heard_from_the_low_end_to_the_high_end() {
    let run = hunting_run();
    assert_eq!(run.stop, StopReason::Completed);
    let options = PlotSoundOptions::default();
    let p = plot::run_plot(&run, TimePlot::X, &options).expect("the plot's sound");
    let xs: Vec<f64> = run.samples.iter().map(|s| s.x).collect();
    let last = (xs.len() - 1) as f64;
    let n = p.pitch.len();
    let at = |i: usize| p.pitch[(i as f64 / last * (n - 1) as f64).round() as usize];
    let (imax, imin) = (argmax(&xs, 1.0), argmax(&xs, -1.0));
    assert!(
        (at(imax) / options.high - 1.0).abs() < 5e-3,
        "{} Hz at the maximum",
        at(imax)
    );
    assert!(
        (at(imin) / options.low - 1.0).abs() < 5e-3,
        "{} Hz at the minimum",
        at(imin)
    );
    let (lo, hi) = p
        .pitch
        .iter()
        .fold((f64::MAX, 0.0_f64), |(a, b), &f| (a.min(f), b.max(f)));
    assert!(lo >= options.low * (1.0 - 1e-12) && hi <= options.high * (1.0 + 1e-12));
    // One tick per reversal of x: the run's reversal events inside the plot.
    let reversals = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Reversal { .. } | EventKind::GapReversal))
        .count();
    assert!(reversals >= 10);
    assert!(
        p.ticks.len().abs_diff(reversals) <= 1,
        "{} ticks, {reversals} reversals",
        p.ticks.len()
    );
    assert!((p.seconds() - options.seconds).abs() < 1e-3);

    // The middle value at the geometric mean; rests silent; the pan.
    let mut rest = vec![false; 300];
    rest[100..200].fill(true);
    let ramp: Vec<f64> = (0..300).map(|i| f64::from(i) / 299.0).collect();
    let q = plot::series(&ramp, &rest, &options).expect("the ramp's sound");
    let mid = q.pitch[q.pitch.len() / 2];
    assert!(
        (mid / (options.low * options.high).sqrt() - 1.0).abs() < 1e-2,
        "{mid} Hz"
    );
    let len = q.left.len();
    let quiet = &q.left[len * 4 / 9..len * 5 / 9];
    assert!(quiet.iter().all(|v| v.abs() < 1e-3), "the rest is heard");
    let energy = |s: &[f32]| s.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>();
    assert!(energy(&q.left[..len / 10]) > 100.0 * energy(&q.right[..len / 10]));
    assert!(energy(&q.right[len * 9 / 10..]) > 100.0 * energy(&q.left[len * 9 / 10..]));
    assert!(
        q.left
            .iter()
            .chain(&q.right)
            .all(|v| f64::from(v.abs()) <= CEILING)
    );
    assert!(plot::series(&[1.0, f64::NAN], &[], &options).is_err());
    assert!(plot::series(&ramp, &[true], &options).is_err());
}

/// The index of the largest value of `sign`·v.
fn argmax(v: &[f64], sign: f64) -> usize {
    (0..v.len())
        .max_by(|&a, &b| (sign * v[a]).total_cmp(&(sign * v[b])))
        .expect("values")
}

/// The largest step from a sample to the next.
fn largest_step(s: &[f32]) -> f32 {
    s.windows(2).fold(0.0, |m, w| m.max((w[1] - w[0]).abs()))
}

/// The RMS of each 5 ms window.
fn window_rms(s: &[f32], rate: u32) -> Vec<f64> {
    s.chunks(rate as usize / 200)
        .map(|c| (c.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>() / c.len() as f64).sqrt())
        .collect()
}

/// Contract: the player goes from one run's sound to the next (Live following a drag)
/// without a click (no step from a sample to the next larger than the sounds' own) or a
/// gap (no 5 ms window much quieter than the sounds), loops a sound's second half the
/// same way, fades out within its crossfade when stopped, and refuses a sound of another
/// rate.
#[test]
fn the_player_goes_from_sound_to_sound_without_a_click_or_a_gap() {
    use hydroservo_core::sound::player::{CROSSFADE, Player};
    let options = SoundOptions::default();
    let rate = options.sample_rate;
    let sounds: Vec<_> = [6000.0, 7000.0, 8000.0]
        .iter()
        .map(|&k| {
            let plant = Plant::second(k, 1e-3).expect("a plant");
            let run = sound::run_for(&Scenario::new(plant, 10e-6, 50e-6), 0.3, &options).unwrap();
            sound::render(&run, &options).unwrap()
        })
        .collect();
    let own_step = sounds
        .iter()
        .map(|s| largest_step(&s.samples))
        .fold(0.0, f32::max);
    let settled = |s: &sound::Sound| {
        // The second half, before the end's fade.
        let n = s.samples.len();
        let rms = window_rms(&s.samples[n / 2..n - 2 * rate as usize / 100], rate);
        rms.iter().copied().fold(f64::MAX, f64::min)
    };
    let quietest = sounds.iter().map(settled).fold(f64::MAX, f64::min);
    assert!(quietest > 0.05, "the hums are heard: {quietest}");

    let mut player = Player::new(rate);
    let mut out = Vec::new();
    let mut block = vec![0.0_f32; 480];
    assert!(player.play(&sounds[0], 0, true));
    // A swap every 37 ms, each sound taken up where the last one was.
    for i in 0..40 {
        for _ in 0..(37 * rate as usize / 1000).div_ceil(block.len()) {
            player.fill(&mut block);
            out.extend_from_slice(&block);
        }
        let from = player.position().expect("it plays");
        assert!(player.play(&sounds[(i + 1) % 3], from, true));
    }
    // After the first fade-in (and the sound's own), every window is heard, and no step
    // is larger than the sounds' own.
    let heard = &out[rate as usize / 20..];
    let rms = window_rms(heard, rate);
    let low = rms.iter().copied().fold(f64::MAX, f64::min);
    assert!(
        low > 0.5 * quietest,
        "a gap: a window at {low} against {quietest}"
    );
    // An equal-power crossfade a·cos θ + b·sin θ of 10 ms or more moves by at most √2 of
    // the sounds' own largest step plus √2·(peak)·dθ; a click is a jump of the order of
    // the level itself.
    let fade = 0.01 * rate as f32;
    let bound = std::f32::consts::SQRT_2 * (own_step + 0.5 * std::f32::consts::FRAC_PI_2 / fade);
    let step = largest_step(heard);
    assert!(step <= bound, "a click: a step of {step} against {bound}");
    assert!(
        heard.len() > 40 * 37 * rate as usize / 1000,
        "{} samples",
        heard.len()
    );

    // Stopped, it is silent within the crossfade.
    player.stop();
    let mut tail = vec![0.0_f32; (CROSSFADE * f64::from(rate)) as usize + 2];
    player.fill(&mut tail);
    assert_eq!(*tail.last().unwrap(), 0.0);
    assert!(largest_step(&tail) <= bound);
    assert!(!player.playing());
    assert!(
        !player.play(
            &sound::render(
                &sound::run_for(
                    &hunting().1,
                    0.05,
                    &SoundOptions {
                        sample_rate: 44_100,
                        ..options
                    }
                )
                .unwrap(),
                &SoundOptions {
                    sample_rate: 44_100,
                    ..options
                }
            )
            .unwrap(),
            0,
            false
        )
    );
}

/// Contract: a looped sound is played as its [`Looped`](sound::player::Looped) samples,
/// which the page's Web Audio loops: after the fade-in the player gives them sample for
/// sample, then from the loop's start again, and the turn is no larger a step than the
/// sound's own.
#[test]
fn the_player_loops_the_same_samples_the_page_loops() {
    use hydroservo_core::sound::player::{CROSSFADE, Looped, Player};
    let options = SoundOptions::default();
    let run = sound::run_for(&hunting().1, 0.3, &options).expect("the run");
    let s = sound::render(&run, &options).expect("the sound");
    let l = Looped::of(&s).expect("long enough to loop");
    assert_eq!(l.from, s.samples.len() / 2);
    assert!(l.samples.len() < s.samples.len());
    assert_eq!(l.samples[..l.from], s.samples[..l.from]);
    let mut player = Player::new(options.sample_rate);
    assert!(player.play(&s, l.from, true));
    let fade = (CROSSFADE * f64::from(options.sample_rate)).round() as usize;
    let turn = l.samples.len() - l.from;
    let mut out = vec![0.0_f32; fade + 3 * turn];
    player.fill(&mut out);
    // From the end of the fade-in on, the loop's samples over and over.
    for (k, got) in out.iter().enumerate().skip(fade + 1) {
        let want = l.samples[l.from + k % turn];
        assert!(
            (got - want).abs() <= 1e-6,
            "sample {k}: {got} against the loop's {want}"
        );
    }
    let own = largest_step(&s.samples);
    let at_turn = (l.samples[l.samples.len() - 1] - l.samples[l.from]).abs();
    assert!(
        at_turn <= 2.0 * own,
        "the turn steps {at_turn}, the sound {own}"
    );
    // Too short a sound is not looped.
    let short = sound::render(
        &sound::run_for(&hunting().1, 0.02, &options).expect("the run"),
        &options,
    )
    .expect("the sound");
    assert_eq!(Looped::of(&short), None);
}

/// Contract (Listen to a plot in the app): the player plays a plot's stereo sound beside
/// the run's, its left and right in the first two channels of a frame and their mean on a
/// mono output, to its end and then nothing; the words a plot's description gets say the
/// same reversal count and range as the sound.
#[test]
fn the_player_plays_a_plot_in_stereo_and_its_words_match_the_sound() {
    use hydroservo_core::sound::player::Player;
    let run = hunting_run();
    let options = PlotSoundOptions {
        seconds: 0.5,
        ..PlotSoundOptions::default()
    };
    let p = plot::run_plot(&run, TimePlot::V, &options).expect("the plot's sound");
    let n = p.left.len();
    let mut player = Player::new(options.sample_rate);
    assert!(player.play_plot(&p));
    assert!(player.plot_playing() && !player.playing());
    let mut frames = vec![0.0_f32; 3 * n];
    player.fill_frames(&mut frames, 3);
    for k in (0..n).step_by(97) {
        assert_eq!(frames[3 * k], p.left[k], "left at {k}");
        assert_eq!(frames[3 * k + 1], p.right[k], "right at {k}");
        assert_eq!(
            frames[3 * k + 2],
            0.0,
            "a third channel has the run's sound only"
        );
    }
    assert!(!player.plot_playing(), "played to its end");
    assert!(player.play_plot(&p));
    let mut mono = vec![0.0_f32; n + 10];
    player.fill(&mut mono);
    for k in (0..n).step_by(101) {
        assert!(
            (mono[k] - 0.5 * (p.left[k] + p.right[k])).abs() < 1e-7,
            "mono at {k}"
        );
    }
    assert!(mono[n..].iter().all(|&s| s == 0.0));
    // Another rate than the output's is refused.
    assert!(!Player::new(44_100).play_plot(&p));
    // The words: the ticks the sound has, the range, the values at its ends.
    let words = plot::plot_words(&run.samples, TimePlot::V, &options).expect("words");
    assert!(
        words.contains(&format!("each of its {} reversals", p.ticks.len())),
        "{words}"
    );
    let vmax = run.samples.iter().fold(f64::MIN, |m, s| m.max(s.v));
    assert!(
        words.contains(&format!("880 Hz at its highest ({:.3} mm/s)", vmax * 1e3)),
        "{words}"
    );
    assert!(plot::plot_words(&run.samples[..1], TimePlot::V, &options).is_none());
}
