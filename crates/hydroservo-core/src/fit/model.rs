//! The fitted model: a parameter vector (in the coordinates the search works in) to a
//! scenario, and the scenario's exact response at the measured times.

use std::cell::RefCell;

use nalgebra::DVector;

use super::{FitError, FitModel, Key};
use hydroservo_sim::simulate::{Simulation, Tables};
use hydroservo_sim::{InitialBacklash, Method, Plant, Scenario, SimError, SimOptions};

/// How the search's coordinates map to the model's parameters. Lengths are divided by
/// the record's scale (its largest |x|) so that every coordinate is of order one:
/// K, T, ζ by their logarithms (positive by construction; a relative step), x0 linearly,
/// h by |c| and v by c² (so that h = 0 and v = 0, pure oil, are reachable: by a
/// logarithm, a play that shrinks towards zero loses its gradient with it and never
/// comes back, which trapped the search at h = 0).
#[derive(Debug, Clone)]
pub(super) struct Layout {
    pub model: FitModel,
    pub keys: &'static [Key],
    pub side: std::cell::Cell<InitialBacklash>,
    /// The command of the record being fitted (a joint fit sets it per record).
    pub command: std::cell::Cell<hydroservo_sim::Command>,
    /// Length scale (m): the record's largest |x|.
    pub scale: f64,
    /// The record's mean sample spacing (s).
    pub spacing: f64,
    /// The exact method's tables of the last element run: the runs of one start that
    /// change only h or x0 (screening over h, two of the Jacobian's columns) share them.
    pub tables: RefCell<Tables>,
}

/// The fastest mode a fitted loop may have, in samples of the record: 1/|λ|max ≥
/// spacing / 50. A loop faster than that is beyond what the record shows, and its exact
/// run would take a step per fifty-th of a sample: the search steps back from it.
const FASTEST_PER_SAMPLE: f64 = 50.0;

/// A delay's coordinate is in units of this many sample spacings.
pub(super) const DELAY_UNIT: f64 = 10.0;

/// Most air ratio the search may reach (the formulas hold below 1).
const V_MAX: f64 = 0.95;

impl Layout {
    pub fn new(model: FitModel, side: InitialBacklash, scale: f64, spacing: f64) -> Self {
        let keys: &'static [Key] = match model {
            FitModel::ThirdByAir(_) => &[Key::H, Key::V, Key::X0],
            FitModel::ThirdByHand => &[Key::H, Key::K, Key::T, Key::Zeta, Key::X0],
            FitModel::SecondByHand => &[Key::H, Key::K, Key::T, Key::X0],
        };
        Self {
            model,
            keys,
            side: std::cell::Cell::new(side),
            command: std::cell::Cell::new(hydroservo_sim::Command::None),
            scale,
            spacing,
            tables: RefCell::new(Tables::default()),
        }
    }

    /// The coordinate of a parameter's value (SI).
    pub fn coordinate(&self, key: Key, value: f64) -> f64 {
        match key {
            Key::H | Key::X0 | Key::Offset => value / self.scale,
            Key::K | Key::T | Key::Zeta => value.max(f64::MIN_POSITIVE).ln(),
            Key::Delay => value / (DELAY_UNIT * self.spacing),
            Key::V => value.max(0.0).sqrt(),
        }
    }

    /// A parameter's value (SI) at its coordinate.
    pub fn value(&self, key: Key, c: f64) -> f64 {
        match key {
            Key::H => self.scale * c.abs(),
            Key::X0 | Key::Offset => self.scale * c,
            Key::K | Key::T | Key::Zeta => c.exp(),
            Key::V => (c * c).min(V_MAX),
            Key::Delay => DELAY_UNIT * self.spacing * c,
        }
    }

    /// d value / d coordinate, for the standard deviations (delta method).
    pub fn derivative(&self, key: Key, c: f64) -> f64 {
        match key {
            Key::H | Key::X0 | Key::Offset => self.scale,
            Key::K | Key::T | Key::Zeta => c.exp(),
            Key::V => 2.0 * c.abs(),
            Key::Delay => DELAY_UNIT * self.spacing,
        }
    }

    fn get(&self, p: &[f64], key: Key) -> f64 {
        let i = self
            .keys
            .iter()
            .position(|&k| k == key)
            .unwrap_or(usize::MAX);
        p.get(i).map_or(f64::NAN, |&c| self.value(key, c))
    }

    /// The scenario at coordinates `p`, and the air ratio when it is fitted.
    pub fn scenario(&self, p: &[f64]) -> Result<(Scenario, Option<f64>), SimError> {
        let h = self.get(p, Key::H);
        let x0 = self.get(p, Key::X0);
        let (plant, v) = match &self.model {
            FitModel::ThirdByAir(phys) => {
                let v = self.get(p, Key::V);
                (phys.third_order(v)?, Some(v))
            }
            FitModel::ThirdByHand => (
                Plant::third(
                    self.get(p, Key::K),
                    self.get(p, Key::T),
                    self.get(p, Key::Zeta),
                )?,
                None,
            ),
            FitModel::SecondByHand => (
                Plant::second(self.get(p, Key::K), self.get(p, Key::T))?,
                None,
            ),
        };
        // Fujiwara's bound on the closed loop's roots in τ = t/T: for s³ + 2ζs² + s + K·T
        // it is 2·max(2ζ, 1, (K·T/2)^⅓); for s² + s + K·T, 2·max(1, √(K·T)).
        let kt = plant.kt();
        let fastest = match plant.order {
            hydroservo_sim::Order::Third => {
                2.0 * (2.0 * plant.zeta).max(1.0).max((0.5 * kt).cbrt())
            }
            hydroservo_sim::Order::Second => 2.0 * kt.sqrt().max(1.0),
        } / plant.time_constant;
        if fastest * self.spacing > FASTEST_PER_SAMPLE {
            return Err(SimError::Invalid(format!(
                "a loop with modes at {fastest:.3e} 1/s is faster than a record sampled every \
                 {:.3e} s can show",
                self.spacing
            )));
        }
        let scenario = Scenario {
            plant,
            backlash: h,
            x0,
            initial_backlash: self.side.get(),
            command: self.command.get(),
        }
        .validated()?;
        Ok((scenario, v))
    }
}

/// The times of a record, from its first sample (s), and whether they are evenly spaced
/// (then the model is sampled on its own output grid, the cheapest way).
#[derive(Debug, Clone)]
pub(super) struct Times {
    /// t − t[0] (s).
    pub t: Vec<f64>,
    /// The spacing when the times are even to 1e-6 of it.
    pub even: Option<f64>,
}

impl Times {
    pub fn new(t: &[f64]) -> Self {
        let t0 = t[0];
        let t: Vec<f64> = t.iter().map(|&ti| ti - t0).collect();
        let n = t.len();
        let dt = t[n - 1] / (n - 1) as f64;
        let even = t
            .iter()
            .enumerate()
            .all(|(i, &ti)| (ti - i as f64 * dt).abs() <= 1e-6 * dt)
            .then_some(dt);
        Self { t, even }
    }

    /// The first `len` times.
    pub fn prefix(&self, len: usize) -> Self {
        Self {
            t: self.t[..len.min(self.t.len())].to_vec(),
            even: self.even,
        }
    }

    /// Every `stride`-th time (the first kept).
    pub fn every(&self, stride: usize) -> Self {
        Self {
            t: self.t.iter().copied().step_by(stride).collect(),
            even: self.even.map(|dt| dt * stride as f64),
        }
    }
}

/// What a model run gives at the measured times.
#[derive(Debug, Clone, Default)]
pub(super) struct Response {
    /// x at each time (m); after a divergence, the divergence limit.
    pub x: Vec<f64>,
    /// ẋ at each time (m/s), for a delayed reading's interpolation.
    pub v: Vec<f64>,
    /// Closures of the play (Gap → Up or Down) in the run.
    pub closures: usize,
    /// The run diverged.
    pub diverged: bool,
}

/// The exact response of `scenario` at `times` (from t = 0, the release).
pub(super) fn respond(
    scenario: &Scenario,
    times: &Times,
    tables: &RefCell<Tables>,
) -> Result<Response, FitError> {
    let n = times.t.len();
    let end = times.t[n - 1];
    let interval = times.even.unwrap_or(end.max(f64::MIN_POSITIVE));
    let options = SimOptions {
        duration: end,
        sample_interval: interval,
        method: Method::Exact,
        divergence_factor: 1e3,
        max_samples: n + 1,
        max_events: 0,
    };
    let mut sim = Simulation::with_tables(*scenario, &options, &mut tables.borrow_mut())
        .map_err(FitError::Model)?;
    let mut out = Response {
        x: Vec::with_capacity(n),
        v: Vec::with_capacity(n),
        ..Response::default()
    };
    let mut closures = 0;
    let mut on_event = |e: hydroservo_sim::Event| {
        if matches!(e.kind, hydroservo_sim::EventKind::Closure { .. }) {
            closures += 1;
        }
    };
    let stop = if times.even.is_some() {
        // The output grid is the record's: a little past the end, so that rounding does
        // not lose the last sample.
        let (xs, vs) = (&mut out.x, &mut out.v);
        sim.advance_to(
            end + 0.5 * interval,
            &mut |s| {
                if xs.len() < n {
                    xs.push(s.x);
                    vs.push(s.v);
                }
            },
            &mut on_event,
        )
    } else {
        let mut stop = None;
        for &t in &times.t {
            stop = sim.advance_to(t, &mut |_| {}, &mut on_event);
            if stop.is_some() {
                break;
            }
            out.x.push(sim.current().x);
            out.v.push(sim.current().v);
        }
        stop
    };
    out.closures = closures;
    if stop.is_some() {
        out.diverged = true;
        let limit = sim.divergence_limit();
        let last = out.x.last().copied().unwrap_or(limit);
        out.x.resize(n, limit.copysign(last));
    }
    if out.x.len() < n {
        let last = sim.current().x;
        out.x.resize(n, last);
    }
    out.v.resize(n, 0.0);
    Ok(out)
}

/// The response read `delay` (s) late at `times` (from 0): x0 at rest before the delay,
/// then x(t − delay), interpolated between the run's samples by cubic Hermite from x and
/// ẋ (error O(dt⁴·x⁗)). A negative delay reads the run early (the record began after the
/// release); past the run's last sample its last interval is extrapolated.
pub(super) fn delayed(resp: &Response, times: &[f64], delay: f64, x0: f64) -> Vec<f64> {
    times
        .iter()
        .map(|&t| {
            let s = t - delay;
            if s <= 0.0 {
                return x0;
            }
            let last = times.len() - 1;
            let j = times
                .partition_point(|&ti| ti <= s)
                .saturating_sub(1)
                .min(last.saturating_sub(1));
            let k = (j + 1).min(last);
            let h = times[k] - times[j];
            if h <= 0.0 {
                return resp.x[j];
            }
            let u = (s - times[j]) / h;
            let (u2, u3) = (u * u, u * u * u);
            (2.0 * u3 - 3.0 * u2 + 1.0) * resp.x[j]
                + (u3 - 2.0 * u2 + u) * h * resp.v[j]
                + (-2.0 * u3 + 3.0 * u2) * resp.x[k]
                + (u3 - u2) * h * resp.v[k]
        })
        .collect()
}

/// Residuals (model − record) / scale at coordinates `p`; a scenario the model refuses
/// (a parameter out of its range) gets a large constant residual, so that the search
/// steps back from it rather than stopping.
pub(super) fn residuals(
    layout: &Layout,
    times: &Times,
    x: &[f64],
    p: &[f64],
) -> (DVector<f64>, Option<Response>) {
    let far = || DVector::from_element(x.len(), 10.0);
    let Ok((scenario, _)) = layout.scenario(p) else {
        return (far(), None);
    };
    match respond(&scenario, times, &layout.tables) {
        Ok(resp) => {
            let r = DVector::from_iterator(
                x.len(),
                resp.x.iter().zip(x).map(|(m, d)| (m - d) / layout.scale),
            );
            (r, Some(resp))
        }
        Err(_) => (far(), None),
    }
}
