//! The exact engine's fast paths against their plain forms: the search, and a sampled
//! run in one call.

use std::ops::ControlFlow;

use super::{Constant, ExactEngine, ExactPropagator, Resume};
use crate::Order;
use crate::command::NdCommand;
use crate::engine::{Halt, HybridState, Loop, Memory, RawEvent};

/// The search that computes the watched component first finds the state and time the
/// plain one finds, to the bit, in every mode and for states on either side of their
/// events (and for one that is not finite).
#[test]
fn the_watched_component_search_equals_the_plain_one_to_the_bit() {
    let mut x: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        #[allow(clippy::cast_precision_loss, reason = "a test's random numbers")]
        let u = (x >> 11) as f64 / (1u64 << 53) as f64;
        2.0 * u - 1.0
    };
    let mut searched = 0;
    for (order, k, two_zeta) in [
        (Order::Third, 1.07, 0.55),
        (Order::Third, 3.0, 0.1),
        (Order::Second, 20.14, 0.0),
        (Order::Second, 2.0, 0.0),
    ] {
        let lp = Loop {
            order,
            k,
            two_zeta,
            h: 1.0,
            cmd: NdCommand::None,
        };
        let prop = ExactPropagator::new(lp, None);
        for i in 0..3000 {
            let scale = 10f64.powf(3.0 * next());
            let mut s = [scale * next(), scale * next(), scale * next()];
            if order == Order::Second {
                s[2] = 0.0;
            }
            if i == 0 {
                s[1] = f64::NAN;
            }
            let memory = match i % 3 {
                0 => Memory::Up,
                1 => Memory::Down,
                _ => Memory::Gap(s[0] + 0.999 * next()),
            };
            let engine = ExactEngine::<Constant>::new(&prop, 0.0, HybridState { s, memory });
            let table = prop.table(memory);
            let span = table.base * (0.5 + 0.5 * next().abs());
            let fast = engine.search(table, span);
            let plain = engine.search_plainly(table, span);
            assert_eq!(
                fast.1.to_bits(),
                plain.1.to_bits(),
                "{lp:?} {s:?} {memory:?}"
            );
            for j in 0..3 {
                assert_eq!(fast.0[j].to_bits(), plain.0[j].to_bits(), "{lp:?} {s:?}");
            }
            searched += usize::from(plain.1 > 0.0 && plain.1 < 0.99 * span);
        }
    }
    // Many of the 12,000 searches ended inside their span (the others start past their
    // event or meet none): the comparison covers found events, not only the ends.
    assert!(
        searched > 2000,
        "only {searched} searches ended inside their span"
    );
}

/// What a sampled run gave: (τ, state, τ_n) per sample, the events, and how it ended.
type Sampled = (Vec<(f64, HybridState, f64)>, Vec<RawEvent>, Halt, Resume);

/// A sampled run from `at` to `tau_end` in stretches of `stretch` τ (the app's frames),
/// by `run_sampled`.
fn in_one_call(
    prop: &ExactPropagator,
    at: Resume,
    dtau: f64,
    tau_end: f64,
    stretch: f64,
) -> Sampled {
    let (mut at, mut next) = (at, 1);
    let (mut samples, mut events) = (Vec::new(), Vec::new());
    let mut end = 0.0;
    let halt = loop {
        end = f64::min(end + stretch, tau_end);
        let halt = prop.run_sampled(
            &mut at,
            &mut next,
            dtau,
            end,
            1e3,
            &mut |e| events.push(*e),
            &mut |tau, st, tau_n| samples.push((tau, *st, tau_n)),
        );
        if halt != Halt::Reached || end == tau_end {
            break halt;
        }
    };
    (samples, events, halt, at)
}

/// The same run by a call of `advance` per sample, as the sampled runs called it before
/// (`Simulation::advance`'s loop).
#[allow(
    clippy::cast_precision_loss,
    reason = "a sample's index times the interval"
)]
fn call_per_sample(
    prop: &ExactPropagator,
    at: Resume,
    dtau: f64,
    tau_end: f64,
    stretch: f64,
) -> Sampled {
    let (mut at, mut next) = (at, 1_u64);
    let (mut samples, mut events) = (Vec::new(), Vec::new());
    let mut end = 0.0;
    let halt = 'stretches: loop {
        end = f64::min(end + stretch, tau_end);
        loop {
            let tau_sample = next as f64 * dtau;
            let target = tau_sample.min(end);
            if at.tau >= target && target < tau_sample {
                break;
            }
            let mut push = |e: &RawEvent| {
                events.push(*e);
                ControlFlow::Continue(())
            };
            if prop.advance(&mut at, target, 1e3, &mut push) == Halt::Diverged {
                break 'stretches Halt::Diverged;
            }
            if target == tau_sample {
                samples.push((at.tau, at.state, tau_sample));
                next += 1;
            }
            if target == end {
                break;
            }
        }
        if end == tau_end {
            break Halt::Reached;
        }
    };
    (samples, events, halt, at)
}

/// Contract: a sampled run in one call (`run_sampled`) gives the samples, the events and
/// the end that a call of `advance` per sample gives, to the bit: without a command, with
/// a step, a ramp and a sine, in both orders, in stretches that end between samples, and
/// for a run that diverges.
#[test]
fn a_sampled_run_in_one_call_equals_a_call_per_sample_to_the_bit() {
    let bits = |s: &HybridState| {
        let m = match s.memory {
            Memory::Up => 1,
            Memory::Down => 2,
            Memory::Gap(c) => c.to_bits(),
        };
        (s.s.map(f64::to_bits), m)
    };
    let mut diverged = 0;
    for (order, k, two_zeta) in [
        (Order::Third, 0.545, 0.485),
        (Order::Third, 3.0, 0.1),
        (Order::Second, 20.14, 0.0),
    ] {
        for cmd in [
            NdCommand::None,
            NdCommand::Step { a: 0.7 },
            NdCommand::Ramp { rho: 0.01 },
            NdCommand::Sine { a: 2.0, w: 0.3 },
        ] {
            let lp = Loop {
                order,
                k,
                two_zeta,
                h: 1.0,
                cmd,
            };
            let dtau = 0.05;
            let prop = ExactPropagator::new(lp, Some(dtau));
            let start = Resume::at(
                0.0,
                HybridState {
                    s: [5.0, 0.0, 0.0],
                    memory: Memory::Gap(4.0),
                },
            );
            for stretch in [0.37, 7.0, 400.0] {
                let one = in_one_call(&prop, start, dtau, 400.0, stretch);
                let per = call_per_sample(&prop, start, dtau, 400.0, stretch);
                let what = format!("{lp:?}, stretches of {stretch}");
                assert_eq!(one.2, per.2, "{what}");
                diverged += usize::from(one.2 == Halt::Diverged);
                assert_eq!(one.0.len(), per.0.len(), "{what}");
                assert!(one.0.len() > 100, "{what}: {} samples", one.0.len());
                for (a, b) in one.0.iter().zip(&per.0) {
                    assert_eq!(
                        (a.0.to_bits(), bits(&a.1), a.2.to_bits()),
                        (b.0.to_bits(), bits(&b.1), b.2.to_bits()),
                        "{what}"
                    );
                }
                assert_eq!(one.1.len(), per.1.len(), "{what}");
                for (a, b) in one.1.iter().zip(&per.1) {
                    assert_eq!(
                        (a.tau.to_bits(), a.kind, bits(&a.state)),
                        (b.tau.to_bits(), b.kind, bits(&b.state)),
                        "{what}"
                    );
                }
                assert_eq!(
                    (one.3.tau.to_bits(), bits(&one.3.state)),
                    (per.3.tau.to_bits(), bits(&per.3.state)),
                    "{what}"
                );
            }
        }
    }
    // The unstable third-order loop (k = 3 > 2ζ) diverges under every command.
    assert!(diverged >= 12, "{diverged} runs diverged");
}
