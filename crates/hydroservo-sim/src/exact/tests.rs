//! The exact engine's search against its plain form.

use super::{Constant, ExactEngine, ExactPropagator};
use crate::Order;
use crate::command::NdCommand;
use crate::engine::{HybridState, Loop, Memory};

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
