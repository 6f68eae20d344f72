//! One instance of the FMU, without the C interface: its variables, its FMI state
//! machine, and its run.
//!
//! The loop starts at the end of initialisation from its parameters, the command being
//! the input x_a held: none (the paper's release) while it is 0, a step to x_a otherwise,
//! which is exactly `hydroservo-cli simulate --command step:x_a`. Each `do_step` advances
//! the exact method to the step's end, locating every switching of the backlash inside
//! the step as the app does. When the input changes at a communication point, the run
//! continues from the state there (x, ẋ, ẍ, x_k) under the new held x_a
//! (`Simulation::resume`); before the first step it starts afresh with it.

use hydroservo_sim::simulate::Simulation;
use hydroservo_sim::{
    Command, InitialBacklash, Method, Order, PhysicalParams, Plant, Sample, Scenario, SimOptions,
    StopReason,
};

use crate::variables::{Causality, VARIABLES, VarType, boolean, integer, real};

/// Where an instance is in FMI's state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Instantiated: parameters and inputs may be set.
    Instantiated,
    /// In initialisation mode.
    Initializing,
    /// Stepping.
    Stepping,
    /// Terminated.
    Terminated,
    /// An error stopped it; only reset or free.
    Failed,
}

/// Why a call was refused; its words go to the host's logger.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// The call is not allowed in the instance's phase.
    #[error("{call} is not allowed now (the FMU is {phase:?})")]
    Phase {
        /// The FMI call.
        call: &'static str,
        /// Where the instance is.
        phase: Phase,
    },
    /// The engine refused the parameters.
    #[error("{0}")]
    Sim(#[from] hydroservo_sim::SimError),
    /// A value, a value reference or a step the FMU does not take, or a run that
    /// diverged.
    #[error("{0}")]
    Value(String),
}

/// A [`Refusal::Value`] with these words.
fn refused(words: String) -> Refusal {
    Refusal::Value(words)
}

/// Most time constants one communication step may span: a step visits the run at
/// every T, and 1e9 s in one step would hold the host for hours.
const MAX_STEP: f64 = 1e7;

/// The motion of an initialised instance.
struct Live {
    sim: Simulation,
    scenario: Scenario,
    /// The FMU's time at the simulation's t = 0 (s).
    offset: f64,
    /// The x_a the run's command holds (m).
    held: f64,
    /// A step has been taken.
    stepped: bool,
    /// The state at the last communication point.
    now: Sample,
}

/// One instance: its variables and its run.
pub struct Instance {
    reals: [f64; real::COUNT],
    integers: [i32; integer::COUNT],
    booleans: [bool; boolean::COUNT],
    phase: Phase,
    start_time: f64,
    time: f64,
    run: Option<Live>,
}

impl Default for Instance {
    fn default() -> Self {
        Self::new()
    }
}

impl Instance {
    /// An instance with every variable at its start value.
    pub fn new() -> Self {
        let mut reals = [0.0; real::COUNT];
        let mut integers = [0; integer::COUNT];
        let mut booleans = [false; boolean::COUNT];
        for v in &VARIABLES {
            let i = v.vr as usize;
            match v.kind {
                VarType::Real => reals[i] = v.start,
                VarType::Integer => integers[i] = v.start as i32,
                VarType::Boolean => booleans[i] = v.start != 0.0,
            }
        }
        Self {
            reals,
            integers,
            booleans,
            phase: Phase::Instantiated,
            start_time: 0.0,
            time: 0.0,
            run: None,
        }
    }

    /// Where it is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The time of the last communication point (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Marks the instance failed after a refusal that leaves it unusable.
    pub fn fail(&mut self) {
        self.phase = Phase::Failed;
    }

    /// `fmi2SetupExperiment`: the start time.
    pub fn setup(&mut self, start: f64) -> Result<(), Refusal> {
        self.expect(&[Phase::Instantiated], "fmi2SetupExperiment")?;
        if !start.is_finite() {
            return Err(refused(format!(
                "start time {start}: expected a finite time in s"
            )));
        }
        self.start_time = start;
        self.time = start;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Result<(), Refusal> {
        self.expect(&[Phase::Instantiated], "fmi2EnterInitializationMode")?;
        self.phase = Phase::Initializing;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: the loop built from the parameters and started.
    pub fn exit_initialization(&mut self) -> Result<(), Refusal> {
        self.expect(&[Phase::Initializing], "fmi2ExitInitializationMode")?;
        let scenario = self.scenario(self.reals[real::XA as usize])?;
        self.run = Some(start(scenario, self.time, false)?);
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), Refusal> {
        // After a failure too: hosts terminate as they clean up.
        self.expect(
            &[Phase::Stepping, Phase::Initializing, Phase::Failed],
            "fmi2Terminate",
        )?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the start values.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// The scenario the parameters describe, with the command holding `xa`.
    fn scenario(&self, xa: f64) -> Result<Scenario, Refusal> {
        let r = |vr: u32| self.reals[vr as usize];
        let order =
            Order::from_number(u8::try_from(self.integers[integer::ORDER as usize]).unwrap_or(0))?;
        let plant = if self.booleans[boolean::BY_HAND as usize] {
            match order {
                Order::Second => Plant::second(r(real::K), r(real::T)),
                Order::Third => Plant::third(r(real::K), r(real::T), r(real::ZETA)),
            }
        } else {
            PhysicalParams::default().plant(order, r(real::AIR_RATIO))
        }?;
        let mut scenario = Scenario::new(plant, r(real::H), r(real::X0)).with_command(held(xa));
        scenario.initial_backlash = match self.integers[integer::INITIAL_BACKLASH as usize] {
            1 => InitialBacklash::FromBelow,
            2 => InitialBacklash::FromAbove,
            3 => InitialBacklash::Centred,
            n => {
                return Err(refused(format!(
                    "initial_backlash = {n}: expected 1 (from below), 2 (from above) or 3 (centred)"
                )));
            }
        };
        Ok(scenario.validated()?)
    }

    /// `fmi2DoStep` from `current` (s) over `h` (s).
    pub fn do_step(&mut self, current: f64, h: f64) -> Result<(), Refusal> {
        self.expect(&[Phase::Stepping], "fmi2DoStep")?;
        let t = self
            .run
            .as_ref()
            .map_or(1.0, |r| r.scenario.plant.time_constant);
        if h / t > MAX_STEP {
            return Err(refused(format!(
                "communication step {h} s: at most {MAX_STEP:e} time constants T = {t} s in \
                 one step"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(refused(format!(
                "communication step {h} s: expected a positive step"
            )));
        }
        let tolerance = 1e-9 * current.abs().max(h).max(1e-9);
        if (current - self.time).abs() > tolerance {
            return Err(refused(format!(
                "fmi2DoStep at t = {current} s, but the FMU is at t = {} s",
                self.time
            )));
        }
        let xa = self.reals[real::XA as usize];
        let Some(run) = self.run.as_mut() else {
            return Err(refused("the FMU has no run: it was not initialised".into()));
        };
        if xa != run.held {
            let scenario = Scenario {
                command: held(xa),
                ..run.scenario
            };
            let next = if run.stepped {
                resume(scenario, &run.now, self.time)
            } else {
                start(scenario, self.time, false)
            };
            match next {
                Ok(next) => *run = next,
                Err(e) => {
                    self.phase = Phase::Failed;
                    return Err(e);
                }
            }
        }
        let end = current + h;
        run.sim
            .advance_to(end - run.offset, &mut |_| {}, &mut |_| {});
        run.stepped = true;
        run.now = run.sim.current();
        self.time = end;
        if let Some(stop @ StopReason::Diverged { .. }) = run.sim.stopped() {
            self.phase = Phase::Failed;
            return Err(refused(format!("at t = {end} s: {}", stop.describe())));
        }
        Ok(())
    }

    /// The Real at `vr`: a parameter or input as set, an output from the run.
    pub fn get_real(&self, vr: u32) -> Result<f64, Refusal> {
        let is_output = matches!(vr, real::X | real::XDOT | real::XDDOT | real::XK);
        // Before initialisation ends the outputs are the release's state the parameters
        // set now (an FMI host may read them as initial unknowns).
        let preview = if is_output && self.run.is_none() {
            let scenario = self.scenario(self.reals[real::XA as usize])?;
            Some(start(scenario, self.time, false)?.now)
        } else {
            None
        };
        let s = self.run.as_ref().map(|r| r.now).or(preview);
        let output =
            |f: fn(&Sample) -> f64| -> Result<f64, Refusal> { Ok(s.map_or(0.0, |s| f(&s))) };
        match vr {
            real::X => output(|s| s.x),
            real::XDOT => output(|s| s.v),
            real::XDDOT => output(|s| s.a),
            real::XK => output(|s| s.xk),
            vr if (vr as usize) < real::COUNT => Ok(self.reals[vr as usize]),
            vr => Err(refused(format!("no Real has the value reference {vr}"))),
        }
    }

    /// Sets the Real at `vr` (an input or, before initialisation ends, a parameter).
    pub fn set_real(&mut self, vr: u32, value: f64) -> Result<(), Refusal> {
        let v = self.settable(vr, VarType::Real)?;
        if !value.is_finite() {
            return Err(refused(format!(
                "{} = {value}: expected a finite number",
                v.name
            )));
        }
        if vr == real::XA {
            held(value).validated()?;
        }
        self.reals[vr as usize] = value;
        Ok(())
    }

    /// The Integer at `vr`.
    pub fn get_integer(&self, vr: u32) -> Result<i32, Refusal> {
        (self.integers.get(vr as usize).copied())
            .ok_or_else(|| refused(format!("no Integer has the value reference {vr}")))
    }

    /// Sets the Integer at `vr` (a parameter, before initialisation ends).
    pub fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), Refusal> {
        self.settable(vr, VarType::Integer)?;
        self.integers[vr as usize] = value;
        Ok(())
    }

    /// The Boolean at `vr`.
    pub fn get_boolean(&self, vr: u32) -> Result<bool, Refusal> {
        (self.booleans.get(vr as usize).copied())
            .ok_or_else(|| refused(format!("no Boolean has the value reference {vr}")))
    }

    /// Sets the Boolean at `vr` (a parameter, before initialisation ends).
    pub fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), Refusal> {
        self.settable(vr, VarType::Boolean)?;
        self.booleans[vr as usize] = value;
        Ok(())
    }

    /// The variable of `kind` at `vr`, if it may be set now.
    fn settable(
        &self,
        vr: u32,
        kind: VarType,
    ) -> Result<&'static crate::variables::Variable, Refusal> {
        let v = (VARIABLES.iter())
            .find(|v| v.kind == kind && v.vr == vr)
            .ok_or_else(|| refused(format!("no {kind:?} has the value reference {vr}")))?;
        match v.causality {
            Causality::Output => Err(refused(format!(
                "{} is an output: it cannot be set",
                v.name
            ))),
            Causality::Parameter
                if !matches!(self.phase, Phase::Instantiated | Phase::Initializing) =>
            {
                Err(refused(format!(
                    "{} is a fixed parameter: it can be set only before initialisation ends",
                    v.name
                )))
            }
            _ if matches!(self.phase, Phase::Failed | Phase::Terminated) => Err(refused(format!(
                "{} cannot be set: the FMU has stopped",
                v.name
            ))),
            _ => Ok(v),
        }
    }

    fn expect(&self, phases: &[Phase], call: &'static str) -> Result<(), Refusal> {
        if phases.contains(&self.phase) {
            Ok(())
        } else {
            Err(Refusal::Phase {
                call,
                phase: self.phase,
            })
        }
    }
}

/// The command that holds `xa`: none at 0 (the paper's release), a step otherwise.
fn held(xa: f64) -> Command {
    if xa == 0.0 {
        Command::None
    } else {
        Command::Step { amplitude: xa }
    }
}

/// The simulation's options: the exact method; its samples are not kept (the FMU reads
/// the state at each communication point), so their interval is the element's T.
fn options(scenario: &Scenario) -> SimOptions {
    SimOptions {
        duration: 0.0,
        sample_interval: scenario.plant.time_constant,
        method: Method::Exact,
        ..SimOptions::default()
    }
}

/// A run of `scenario` from its rest state at x0, the FMU's time `offset` at its t = 0.
fn start(scenario: Scenario, offset: f64, stepped: bool) -> Result<Live, Refusal> {
    let sim = Simulation::new(scenario, &options(&scenario))?;
    Ok(Live {
        now: sim.current(),
        held: command_value(scenario.command),
        sim,
        scenario,
        offset,
        stepped,
    })
}

/// A run of `scenario` continuing from `state` at the FMU's time `offset`.
fn resume(scenario: Scenario, state: &Sample, offset: f64) -> Result<Live, Refusal> {
    let at = Sample { t: 0.0, ..*state };
    let sim = Simulation::resume(scenario, &options(&scenario), &at)?;
    Ok(Live {
        now: sim.current(),
        held: command_value(scenario.command),
        sim,
        scenario,
        offset,
        stepped: true,
    })
}

/// The x_a a held command holds.
fn command_value(c: Command) -> f64 {
    match c {
        Command::Step { amplitude } => amplitude,
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stepping(setup: impl FnOnce(&mut Instance)) -> Instance {
        let mut i = Instance::new();
        setup(&mut i);
        i.setup(0.0).unwrap();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        i
    }

    /// Contract: with x_a held the FMU's state at its communication points is the exact
    /// run's (`simulate` with a step command) at those times.
    #[test]
    fn a_held_step_is_the_simulated_step() {
        let mut fmu = stepping(|i| {
            i.set_real(real::XA, 1e-4).unwrap();
            i.set_real(real::H, 10e-6).unwrap();
        });
        let plant = PhysicalParams::default().third_order(0.02).unwrap();
        let scenario =
            Scenario::new(plant, 10e-6, 0.0).with_command(Command::Step { amplitude: 1e-4 });
        let opts = SimOptions {
            duration: 0.02,
            sample_interval: 1e-4,
            ..SimOptions::default()
        };
        let run = hydroservo_sim::simulate(&scenario, &opts).unwrap();
        for (k, s) in run.samples.iter().enumerate().skip(1) {
            fmu.do_step((k - 1) as f64 * 1e-4, 1e-4).unwrap();
            let x = fmu.get_real(real::X).unwrap();
            assert!(
                (x - s.x).abs() <= 1e-12 * 1e-4,
                "t = {}: {x} against {}",
                s.t,
                s.x
            );
            assert!((fmu.get_real(real::XK).unwrap() - s.xk).abs() <= 1e-12 * 1e-4);
        }
    }

    /// Contract: before initialisation ends the outputs are the release's state.
    #[test]
    fn the_initial_outputs_are_the_release() {
        let mut i = Instance::new();
        i.set_real(real::X0, 1.2e-4).unwrap();
        i.set_real(real::H, 2e-5).unwrap();
        i.enter_initialization().unwrap();
        assert_eq!(i.get_real(real::X).unwrap(), 1.2e-4);
        assert!((i.get_real(real::XK).unwrap() - 1.0e-4).abs() < 1e-18);
        assert_eq!(i.get_real(real::XDOT).unwrap(), 0.0);
        i.set_real(real::H, -1.0).unwrap();
        assert!(i.get_real(real::X).is_err());
    }

    #[test]
    fn bad_parameters_and_calls_are_refused_in_words() {
        let words = |r: Result<(), Refusal>| r.unwrap_err().to_string();
        let mut i = Instance::new();
        i.set_real(real::H, -1e-6).unwrap();
        i.enter_initialization().unwrap();
        assert!(words(i.exit_initialization()).contains("backlash h"));
        let mut i = Instance::new();
        i.set_real(real::AIR_RATIO, 1.5).unwrap();
        i.enter_initialization().unwrap();
        assert!(words(i.exit_initialization()).contains("air volume ratio"));
        let mut i = stepping(|_| {});
        assert!(words(i.set_real(real::XA, f64::NAN)).contains("finite"));
        assert!(words(i.set_real(real::H, 1e-5)).contains("fixed parameter"));
        assert!(words(i.set_real(real::X, 1e-5)).contains("output"));
        assert!(words(i.do_step(0.5, 1e-3)).contains("the FMU is at"));
        assert!(words(i.do_step(0.0, -1.0)).contains("positive"));
        assert!(words(i.enter_initialization()).contains("not allowed now"));
        assert!(i.get_real(99).is_err());
        assert!(words(i.set_real(real::XA, 20.0)).contains("command amplitude"));
        assert!(words(i.do_step(0.0, 1e9)).contains("time constants"));
        // Neither refusal stopped the instance.
        assert!(i.do_step(0.0, 1e-3).is_ok());
        assert!(i.terminate().is_ok());
    }
}
