//! Listen in the session (`hydroservo_core::session::listen`): the sound the app plays is
//! the core's sound of the scenario set up (the CLI's WAV's), made when Listen is on,
//! kept until what it is made of changes, and reported with the frequency a limit cycle
//! hums at.

use hydroservo_core::session::listen::{LIVE_SECONDS, MIN_SECONDS};
use hydroservo_core::session::report::Report;
use hydroservo_core::session::{Session, Settings, ViewMode};
use hydroservo_core::sound::{self, HEADROOM, Signal, SoundOptions};
use hydroservo_sim::analysis::limit_cycle;
use hydroservo_sim::{Method, Plant};

/// The lecture: the second-order loop by hand, T = 1 ms, h = 10 µm, K in 1/s.
fn lecture(k: f64) -> String {
    format!("order=2&manual=1&k={k}&t=0.001&h=0.00001&x0=0.00005&duration=0.3")
}

fn rms(s: &[f32]) -> f64 {
    (s.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>() / s.len() as f64).sqrt()
}

/// Contract: Listen off makes no sound; a link's `listen=x` turns it on, and the sound is
/// the core's of the scenario over its heard length (the run's 0.3 s, at least
/// `MIN_SECONDS`), to the sample; the report gives its rate, length, peak and the limit
/// cycle's own frequency within 0.5 %.
#[test]
fn the_sound_is_the_scenarios_and_the_report_hears_the_cycle() {
    let mut s = Session::new(Settings::default());
    assert!(s.sound(48_000).is_none(), "Listen starts off");
    let r = Report::of(&mut s).audio;
    assert!(!r.on && r.seconds == 0.0 && r.frequency.is_none(), "{r:?}");

    s.open_link(&format!("{}&listen=x", lecture(6000.0)));
    assert!(s.view().prefs().listen.on);
    let (serial, made) = s.sound(48_000).expect("Listen is on");
    let made = made.clone().expect("a sound");
    let scenario = s.bench().settings().scenario().expect("valid");
    let options = SoundOptions::default();
    let duration = 0.3_f64.max(MIN_SECONDS);
    let want = sound::render(
        &sound::run_for(&scenario, duration, &options).unwrap(),
        &options,
    )
    .unwrap();
    assert_eq!(
        made.samples, want.samples,
        "the CLI's sound, sample for sample"
    );

    let r = Report::of(&mut s).audio;
    let period = limit_cycle(&Plant::second(6000.0, 1e-3).unwrap(), 10e-6, Method::Exact)
        .unwrap()
        .cycle
        .expect("K·T = 6 hunts")
        .period;
    let f = r.frequency.expect("a hum");
    assert!(
        (f * period - 1.0).abs() < 5e-3,
        "heard {f} Hz, the cycle's {}",
        1.0 / period
    );
    assert_eq!(
        (r.on, r.quantity, r.speed, r.sample_rate),
        (true, "x", 1.0, 48_000)
    );
    assert!((r.seconds - duration).abs() < 1e-4, "{} s", r.seconds);
    assert!(
        (f64::from(r.peak) / HEADROOM - 1.0).abs() < 1e-6,
        "peak {}",
        r.peak
    );
    assert!(!r.diverged && r.error.is_none());

    // The same settings keep the sound; a change of the gain makes a new one.
    assert_eq!(s.sound(48_000).map(|(n, _)| n), Some(serial));
    let mut settings = *s.bench().settings();
    settings.gain = 2000.0;
    s.set_settings(settings);
    let (next, quiet) = s.sound(48_000).expect("Listen is on");
    assert_ne!(next, serial);
    let quiet = quiet.clone().expect("a sound");
    // Below K·T = 3.0448 the release dies out (slowly: no cycle holds it, and its decay
    // per cycle is tested in tests/sound.rs): its sound fades from the second quarter to
    // the last, where the cycle's hum holds its level.
    let fading = |v: &[f32]| {
        let q = v.len() / 4;
        rms(&v[3 * q..]) / rms(&v[q..2 * q])
    };
    let (hum, dying) = (fading(&made.samples), fading(&quiet.samples));
    assert!((hum - 1.0).abs() < 0.1, "the hum holds: {hum}");
    assert!(
        dying < 0.9 * hum,
        "the release fades: {dying} against the hum's {hum}"
    );
}

/// Contract: the slowing divides the reported frequency and lengthens the sound; the live
/// view's sound is at most `LIVE_SECONDS`, the instant view's the whole slowed run; the
/// acceleration is heard when asked for.
#[test]
fn the_slowing_and_the_view_set_the_sound() {
    let mut s = Session::new(Settings::default());
    s.open_link(&format!("{}&listen=z&slowing=10", lecture(6000.0)));
    let r = Report::of(&mut s).audio;
    assert_eq!(r.seconds, 0.0, "no sound before the app asks for one");
    let (_, made) = s.sound(44_100).expect("on");
    let made = made.clone().expect("a sound");
    assert_eq!(made.options.quantity, Signal::Z);
    assert!(
        (made.seconds() - LIVE_SECONDS).abs() < 1e-4,
        "{} s",
        made.seconds()
    );
    let live = Report::of(&mut s).audio;
    let period = limit_cycle(&Plant::second(6000.0, 1e-3).unwrap(), 10e-6, Method::Exact)
        .unwrap()
        .cycle
        .unwrap()
        .period;
    let f = live.frequency.expect("a hum");
    assert!(
        (f * period * 10.0 - 1.0).abs() < 5e-3,
        "heard {f} Hz slowed 10×"
    );
    assert_eq!(
        (live.sample_rate, live.quantity, live.speed),
        (44_100, "z", 10.0)
    );

    let mut prefs = *s.view().prefs();
    prefs.mode = ViewMode::Instant;
    s.set_prefs(prefs);
    let (_, whole) = s.sound(44_100).expect("on");
    let whole = whole.as_ref().expect("a sound");
    assert!(
        (whole.seconds() - 3.0).abs() < 1e-4,
        "the 0.3 s run slowed 10×: {} s",
        whole.seconds()
    );
}

/// Contract: a third-order run from above its critical x0 is heard swelling, then fading
/// out before the ceiling: the report says it diverged and when it faded.
#[test]
fn a_diverging_run_is_reported_fading_out() {
    let mut s = Session::new(Settings::default());
    // v = 2 %, h = 20 µm: x0_c = 5.58·h (tests/data/cli/critical.out).
    s.open_link("order=3&v=0.02&h=0.00002&x0=0.0001128&duration=0.5&listen=x");
    let (_, made) = s.sound(48_000).expect("on");
    assert!(made.as_ref().is_ok_and(|m| m.peak <= sound::CEILING as f32));
    let r = Report::of(&mut s).audio;
    assert!(
        r.faded_at.is_some_and(|t| t > 0.0 && t < r.seconds),
        "{r:?}"
    );
}

/// Contract: lesson 2's hum step opens with Listen on, its question's answer is the cycle
/// the sound hums at (1/period of `limit_cycle` within 0.5 %), and the next step, which
/// does not ask for Listen, leaves it on.
#[test]
fn the_lessons_hum_step_opens_listening() {
    let lesson = hydroservo_core::session::lessons::find("second-order").expect("lesson 2");
    let i = lesson
        .scenes
        .iter()
        .position(|s| s.link.contains("listen=x"))
        .expect("a step that listens");
    let mut s = Session::new(Settings::default());
    assert!(s.open_lesson("second-order", i));
    assert!(s.view().prefs().listen.on);
    let plant = s.bench().settings().plant().expect("valid");
    let period = limit_cycle(&plant, s.bench().settings().h, Method::Exact)
        .unwrap()
        .cycle
        .expect("the step's loop hunts")
        .period;
    s.sound(48_000).expect("on").1.as_ref().expect("a sound");
    let f = Report::of(&mut s).audio.frequency.expect("a hum");
    assert!(
        (f * period - 1.0).abs() < 5e-3,
        "{f} Hz, the cycle's {}",
        1.0 / period
    );
    s.next_step();
    assert!(s.view().prefs().listen.on, "the next step keeps Listen on");
}
