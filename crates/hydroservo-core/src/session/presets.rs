//! The paper's cases as presets, each named after its figure or table, and one case for
//! each kind of command.
//!
//! Second order (Figs. 7a–c, 8, 9): the paper's runs used K·T ≈ 1488 (see
//! [`hydroservo_sim::paper::second_order_runs`]), h = 0.01 cm = 100 µm and x0 = 0.2, 0.481339
//! and 0.75 cm (the labels of Fig. 8): inside, on and outside the limit cycle.
//!
//! Third order at v = 2 % (Table 4, Figs. 11, 13a–c, 14, 15): the values the paper's runs
//! used (K = 1000 1/s, 2ζ = 0.483438, T2 = 0.5467 ms), h = 0.002 cm = 20 µm and
//! x0 = 0.005, 0.01102 and 0.014 cm (the labels of Fig. 14). With these values the model's
//! critical x0 is 110.33 µm, so the paper's "stability limit" run at 110.2 µm sits just
//! inside the stable region and decays very slowly.

use super::settings::{Settings, StartBacklash};
use hydroservo_sim::paper::{PaperValues, second_order_runs};
use hydroservo_sim::{Command, Order, Plant};

/// A named case of the paper.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// Short name (the figure or table).
    pub name: &'static str,
    /// What the case shows.
    pub description: &'static str,
    /// The settings it loads.
    pub settings: Settings,
}

fn manual(plant: Plant, order: Order) -> Settings {
    Settings {
        order,
        manual_plant: true,
        gain: plant.gain,
        time_constant: plant.time_constant,
        // A second-order plant has no ζ: keep the default, which the third order would use.
        zeta: if plant.order == Order::Third {
            plant.zeta
        } else {
            Settings::default().zeta
        },
        start: StartBacklash::FromBelow,
        ..Settings::default()
    }
}

/// Every preset, in menu order.
pub fn all() -> Vec<Preset> {
    let mut out = Vec::new();
    // The K·T of the paper's second-order runs; the fit cannot fail for the printed ratio,
    // and if it did the second-order presets are left out rather than wrong.
    if let Ok(plant) = second_order_runs() {
        let base = Settings {
            h: 100e-6,
            duration: 40.0 * plant.time_constant,
            ..manual(plant, Order::Second)
        };
        for (name, description, x0) in [
            (
                "Fig. 7a: inside the limit cycle",
                "Second order, h = 100 µm, x0 = 2000 µm: the motion grows onto the limit cycle.",
                2000e-6,
            ),
            (
                "Fig. 7b: on the limit cycle",
                "Second order, h = 100 µm, x0 = 4813.39 µm: the motion is the limit cycle.",
                4813.39e-6,
            ),
            (
                "Fig. 7c: outside the limit cycle",
                "Second order, h = 100 µm, x0 = 7500 µm: the motion decays onto the limit cycle.",
                7500e-6,
            ),
        ] {
            out.push(Preset {
                name,
                description,
                settings: Settings { x0, ..base },
            });
        }
    }
    let runs = manual(PaperValues::Runs.plant(), Order::Third);
    // 0.2 s: long enough for the unstable run to reach the divergence limit (at 0.17 s).
    let third = Settings {
        h: 20e-6,
        v: 0.02,
        duration: 0.2,
        ..runs
    };
    out.push(Preset {
        name: "Table 4: x0 = 110.11 µm",
        description: "Third order at v = 2 %, h = 20 µm, x0 = 110.11 µm: the printed time series.",
        settings: Settings {
            x0: 110.11e-6,
            duration: 0.0065,
            ..third
        },
    });
    for (name, description, x0) in [
        (
            "Fig. 13a: stable",
            "Third order at v = 2 %, h = 20 µm, x0 = 50 µm: below the critical x0, the motion decays into the play.",
            50e-6,
        ),
        (
            "Fig. 13b: stability limit",
            "Third order at v = 2 %, h = 20 µm, x0 = 110.2 µm: at the paper's critical x0, the motion hardly changes.",
            110.2e-6,
        ),
        (
            "Fig. 13c: unstable",
            "Third order at v = 2 %, h = 20 µm, x0 = 140 µm: above the critical x0, the motion grows without bound.",
            140e-6,
        ),
    ] {
        out.push(Preset {
            name,
            description,
            settings: Settings { x0, ..third },
        });
    }
    command_presets(&mut out);
    out
}

/// One preset per kind of command, on the stable third-order loop at v = 1 % (the
/// physical data's formulas) with h = 20 µm, and the second-order loop of the paper's
/// runs for the hunting.
fn command_presets(out: &mut Vec<Preset>) {
    let stable = Settings {
        order: Order::Third,
        v: 0.01,
        h: 20e-6,
        x0: 0.0,
        start: StartBacklash::FromBelow,
        ..Settings::default()
    };
    out.push(Preset {
        name: "Step: the dead band",
        description: "Third order at v = 1 %, h = 20 µm, a step of 200 µm: x settles anywhere \
                      within A ± h, and x_k creeps to A by ever slower crossings of the gap.",
        settings: Settings {
            command: Command::Step { amplitude: 200e-6 },
            duration: 0.1,
            ..stable
        },
    });
    if let Ok(plant) = second_order_runs() {
        out.push(Preset {
            name: "Step: hunting (2nd order)",
            description: "Second order of the paper's runs (K·T ≈ 1488 > 3.0448), h = 100 µm, \
                          a step of 5000 µm: the loop never rests, it hunts on the limit cycle \
                          about A.",
            settings: Settings {
                h: 100e-6,
                x0: 0.0,
                command: Command::Step { amplitude: 5000e-6 },
                duration: 40.0 * plant.time_constant,
                ..manual(plant, Order::Second)
            },
        });
    }
    out.push(Preset {
        name: "Ramp: following error",
        description: "Third order at v = 1 %, h = 20 µm, a ramp of 5 mm/s: x follows behind \
                      x_a by the velocity error R/K less the play's lag h.",
        settings: Settings {
            command: Command::Ramp { rate: 5e-3 },
            duration: 0.1,
            ..stable
        },
    });
    out.push(Preset {
        name: "Sine: the jump",
        description: "Third order at v = 1 %, h = 20 µm, a sine of 20 µm at 305 Hz: two \
                      periodic responses exist, about ×5.5 and ×0.99 (repeating every third \
                      period); from rest the loop takes the large one, from x0 = 100 µm the \
                      small one.",
        settings: Settings {
            command: Command::Sine {
                amplitude: 20e-6,
                frequency: 305.0,
            },
            // The small response takes about 220 periods to settle from x0 = 100 µm.
            duration: 1.0,
            ..stable
        },
    });
}
