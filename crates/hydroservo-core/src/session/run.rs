//! The run the app shows: a [`Simulation`] advanced a little every frame, its samples kept
//! for drawing, and its status in words.

use super::settings::Settings;
use hydroservo_sim::simulate::Simulation;
use hydroservo_sim::{Event, Sample, SimError, StopReason};

/// Most events kept (the newest).
pub const MAX_EVENTS: usize = 10_000;

/// Most RK4 steps one call of [`Run::advance_by`] performs, so that a frame stays cheap
/// whatever the speed factor: about 2 ms of work. The run then goes slower than asked and
/// [`Run::lagging`] says so.
pub const MAX_RK4_STEPS_PER_CALL: f64 = 200_000.0;

/// Most output samples one call of [`Run::advance_by`] produces (exact method).
pub const MAX_SAMPLES_PER_CALL: f64 = 50_000.0;

/// Most samples of a coarse run ([`Run::restart_coarse`]): what the instant view computes
/// in a frame while a slider is dragged, about a millisecond of exact integration. The
/// samples are the same trajectory's, fewer of them (the exact method places every
/// switching and reversal exactly whatever the output interval).
pub const COARSE_SAMPLES: f64 = 8_000.0;

/// Where a run stands.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Simulated time goes on.
    Running,
    /// Waiting for play or step.
    Paused,
    /// The whole duration has been simulated.
    Completed,
    /// The motion ran away; the reason says where and when.
    Diverged(StopReason),
    /// The settings cannot be run; the error names the bad value.
    Invalid(SimError),
}

impl Status {
    /// One line for people.
    pub fn describe(&self) -> String {
        match self {
            Self::Running => "running".into(),
            Self::Paused => "paused".into(),
            Self::Completed => "completed: the whole duration is simulated".into(),
            Self::Diverged(StopReason::Diverged { t, x, limit }) => format!(
                "stopped, unstable: |x| = {:.1} µm passed the limit {:.1} µm (1000 × max(h, |x0|)) at t = {:.3} ms",
                x.abs() * 1e6,
                limit * 1e6,
                t * 1e3
            ),
            Self::Diverged(other) => other.describe(),
            Self::Invalid(e) => format!("cannot run: {e}"),
        }
    }
}

/// One displayed run.
pub struct Run {
    settings: Settings,
    sim: Result<Simulation, SimError>,
    /// Start time of the current [`Simulation`] in the run's time (it restarts at 0 when
    /// the parameters change while the motion keeps running).
    t_offset: f64,
    samples: Vec<Sample>,
    events: Vec<Event>,
    playing: bool,
    lagging: bool,
    generation: u64,
    /// Sampled more sparsely than the settings ask ([`Run::restart_coarse`]).
    coarse: bool,
}

impl Run {
    /// A run of `settings` at t = 0, playing.
    pub fn new(settings: Settings) -> Self {
        let mut run = Self {
            settings,
            sim: Err(SimError::Invalid("not started".into())),
            t_offset: 0.0,
            samples: Vec::new(),
            events: Vec::new(),
            playing: true,
            lagging: false,
            generation: 0,
            coarse: false,
        };
        run.restart(settings);
        run
    }

    /// The simulation of `settings`, with at most `max_samples` output samples if given
    /// (the output interval made a whole multiple of the settings' own), and whether that
    /// thinned it.
    fn start(
        settings: &Settings,
        max_samples: Option<f64>,
    ) -> (Result<Simulation, SimError>, bool) {
        let (scenario, mut options) = match settings.run_setup() {
            Ok(setup) => setup,
            Err(e) => return (Err(e), false),
        };
        let samples = options.duration / options.sample_interval;
        let coarse = max_samples.is_some_and(|n| samples > n);
        if let Some(n) = max_samples.filter(|_| coarse) {
            options.sample_interval *= (samples / n).ceil();
        }
        (Simulation::new(scenario, &options), coarse)
    }

    /// Starts again from the initial state of `settings` (x0 at rest).
    pub fn restart(&mut self, settings: Settings) {
        self.restart_with(settings, None);
    }

    /// [`Self::restart`] with at most [`COARSE_SAMPLES`] samples: the same motion, drawn
    /// from fewer points, for the frames of a slider drag. [`Self::coarse`] says so until
    /// the next restart.
    pub fn restart_coarse(&mut self, settings: Settings) {
        self.restart_with(settings, Some(COARSE_SAMPLES));
    }

    /// Whether the run is sampled more sparsely than its settings ask.
    pub fn coarse(&self) -> bool {
        self.coarse
    }

    fn restart_with(&mut self, settings: Settings, max_samples: Option<f64>) {
        self.settings = settings;
        (self.sim, self.coarse) = Self::start(&settings, max_samples);
        self.t_offset = 0.0;
        self.samples.clear();
        self.events.clear();
        self.lagging = false;
        self.generation += 1;
        // Emit the t = 0 sample, so that even a paused run shows where it starts.
        self.advance_raw(0.0);
    }

    /// Applies new settings to the motion in progress: it goes on from its current state
    /// (x, ẋ, ẍ, x_k) under the new parameters. Falls back to [`Self::restart`] when there
    /// is no motion to continue (the run was invalid, or has not started).
    pub fn retarget(&mut self, settings: Settings) {
        let Some(now) = self.samples.last().copied() else {
            return self.restart(settings);
        };
        let ok = matches!(self.sim, Ok(ref s) if s.stopped().is_none());
        if !ok {
            return self.restart(settings);
        }
        let resumed = settings
            .run_setup()
            .and_then(|(sc, opt)| Simulation::resume(sc, &opt, &now));
        self.settings = settings;
        self.generation += 1;
        self.coarse = false;
        match resumed {
            Ok(sim) => {
                self.t_offset = now.t;
                self.sim = Ok(sim);
                // The resumed run emits its t = 0 sample (the current point) again: skip it.
                let mut skip = true;
                self.advance_raw_with(0.0, &mut skip);
            }
            Err(e) => self.sim = Err(e),
        }
    }

    /// Whether the motion was continued under changed parameters ("keep running"): its
    /// start is then not the settings' rest state at x0.
    pub fn continued(&self) -> bool {
        self.t_offset > 0.0
    }

    /// The settings being run.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Samples so far, in time order (SI units, run time).
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// Events so far (the newest [`MAX_EVENTS`]).
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Changes on every restart or parameter change; caches key on it together with the
    /// number of samples.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Simulated time of the run so far (s).
    pub fn time(&self) -> f64 {
        match &self.sim {
            Ok(sim) => self.t_offset + sim.time(),
            Err(_) => 0.0,
        }
    }

    /// The output interval of the current simulation (s).
    pub fn sample_interval(&self) -> Option<f64> {
        self.sim.as_ref().ok().map(Simulation::sample_interval)
    }

    /// The state now.
    pub fn current(&self) -> Option<Sample> {
        self.samples.last().copied()
    }

    /// Whether time goes on when [`Self::tick`] is called.
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// Play or pause.
    pub fn set_playing(&mut self, playing: bool) {
        self.playing = playing;
    }

    /// True when the last advance was cut short by the per-call work limit.
    pub fn lagging(&self) -> bool {
        self.lagging
    }

    /// Where the run stands.
    pub fn status(&self) -> Status {
        match &self.sim {
            Err(e) => Status::Invalid(e.clone()),
            Ok(sim) => match sim.stopped() {
                Some(stop @ StopReason::Diverged { .. }) => Status::Diverged(stop),
                _ if self.time() >= self.settings.duration * (1.0 - 1e-12) => Status::Completed,
                _ if self.playing => Status::Running,
                _ => Status::Paused,
            },
        }
    }

    /// True once nothing more will happen without a restart.
    pub fn finished(&self) -> bool {
        matches!(
            self.status(),
            Status::Completed | Status::Diverged(_) | Status::Invalid(_)
        )
    }

    /// One frame of the live loop: if playing, advances simulated time by
    /// `frame_dt × speed` (both s, speed a slow-motion factor), capped by the run's
    /// duration and the per-call work limit. Returns the simulated time advanced (s).
    pub fn tick(&mut self, frame_dt: f64, speed: f64) -> f64 {
        if !(self.playing && frame_dt.is_finite() && speed.is_finite()) {
            return 0.0;
        }
        self.advance_by(frame_dt.max(0.0) * speed.max(0.0))
    }

    /// Advances by one output interval, playing or not (the "step" button).
    pub fn step(&mut self) -> f64 {
        let dt = self.sample_interval().unwrap_or(0.0);
        self.advance_by(dt)
    }

    /// Computes the rest of the run at once.
    pub fn run_to_end(&mut self) {
        while self.advance_calls(usize::MAX) > 0 {}
        self.lagging = false;
    }

    /// Goes on towards the end of the run with at most `calls` calls of the bounded step
    /// ([`Self::advance_by`]: [`MAX_SAMPLES_PER_CALL`] samples or
    /// [`MAX_RK4_STEPS_PER_CALL`] RK4 steps each), so that the caller bounds its work (the
    /// instant view a frame, a pinned run in all). Returns the calls that advanced time.
    pub fn advance_calls(&mut self, calls: usize) -> usize {
        let mut made = 0;
        while made < calls && !self.finished() && self.advance_by(self.settings.duration) > 0.0 {
            made += 1;
        }
        made
    }

    /// Advances simulated time by `dt` (s), at most to the duration and within the work
    /// limit. Returns the time advanced (s).
    pub fn advance_by(&mut self, dt: f64) -> f64 {
        let Ok(sim) = &self.sim else { return 0.0 };
        let interval = sim.sample_interval();
        let limit = match self.settings.method() {
            hydroservo_sim::Method::Rk4 { dt: step, .. } => MAX_RK4_STEPS_PER_CALL * step,
            hydroservo_sim::Method::Exact => MAX_SAMPLES_PER_CALL * interval,
        };
        self.lagging = dt > limit;
        let before = self.time();
        let target = (before + dt.min(limit)).min(self.settings.duration);
        self.advance_raw(target - self.t_offset);
        self.time() - before
    }

    /// Advances to the next event of the run (a switching of the backlash or a reversal),
    /// exactly to it with the exact method (to the end of the RK4 step in which it falls),
    /// but at most [`MAX_SAMPLES_PER_CALL`] output intervals (or
    /// [`MAX_RK4_STEPS_PER_CALL`] steps) and never past the duration. The state there is
    /// kept as the run's last sample. Returns the event, if one came.
    pub fn step_to_next_event(&mut self) -> Option<Event> {
        let Ok(sim) = &mut self.sim else {
            return None;
        };
        let interval = sim.sample_interval();
        let limit = match self.settings.method() {
            hydroservo_sim::Method::Rk4 { dt: step, .. } => MAX_RK4_STEPS_PER_CALL * step,
            hydroservo_sim::Method::Exact => MAX_SAMPLES_PER_CALL * interval,
        };
        let offset = self.t_offset;
        let t_end = (self.t_offset + sim.time() + limit).min(self.settings.duration) - offset;
        let samples = &mut self.samples;
        let events = &mut self.events;
        let event = sim.advance_to_event(
            t_end,
            &mut |mut s| {
                s.t += offset;
                samples.push(s);
            },
            &mut |mut e| {
                e.t += offset;
                events.push(e);
            },
        );
        if events.len() > MAX_EVENTS {
            let excess = events.len() - MAX_EVENTS;
            events.drain(..excess);
        }
        let now = sim.current();
        if event.is_some() && samples.last().is_none_or(|l| now.t + offset > l.t) {
            samples.push(Sample {
                t: now.t + offset,
                ..now
            });
        }
        event.map(|e| Event {
            t: e.t + offset,
            ..e
        })
    }

    fn advance_raw(&mut self, t_end: f64) {
        let mut skip = false;
        self.advance_raw_with(t_end, &mut skip);
    }

    fn advance_raw_with(&mut self, t_end: f64, skip_first: &mut bool) {
        let Ok(sim) = &mut self.sim else { return };
        let offset = self.t_offset;
        let samples = &mut self.samples;
        let events = &mut self.events;
        sim.advance_to(
            t_end,
            &mut |mut s| {
                if std::mem::take(skip_first) {
                    return;
                }
                s.t += offset;
                samples.push(s);
            },
            &mut |mut e| {
                e.t += offset;
                events.push(e);
            },
        );
        if events.len() > MAX_EVENTS {
            let excess = events.len() - MAX_EVENTS;
            events.drain(..excess);
        }
        // A diverged run stops where it is: show its last state too.
        if let (Some(_), Some(last)) = (sim.stopped(), samples.last()) {
            let now = sim.current();
            if now.t + offset > last.t
                && now.x.is_finite()
                && now.v.is_finite()
                && now.a.is_finite()
            {
                samples.push(Sample {
                    t: now.t + offset,
                    ..now
                });
            }
        }
    }
}

/// The state of `samples` (in time order) at `t` (s): linear between the samples around
/// it, the mode of the earlier one; `None` outside their span.
pub fn sample_at(samples: &[Sample], t: f64) -> Option<Sample> {
    let i = samples.partition_point(|s| s.t <= t);
    let (a, b) = match (
        i.checked_sub(1).and_then(|j| samples.get(j)),
        samples.get(i),
    ) {
        (Some(a), Some(b)) => (a, b),
        (Some(a), None) if (t - a.t).abs() <= 1e-12 * t.abs().max(1e-12) => return Some(*a),
        _ => return None,
    };
    let f = if b.t > a.t {
        (t - a.t) / (b.t - a.t)
    } else {
        0.0
    };
    let lerp = |p: f64, q: f64| p + f * (q - p);
    Some(Sample {
        t,
        x: lerp(a.x, b.x),
        v: lerp(a.v, b.v),
        a: lerp(a.a, b.a),
        xk: lerp(a.xk, b.xk),
        mode: a.mode,
        xa: lerp(a.xa, b.xa),
    })
}
