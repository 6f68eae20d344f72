//! The Command group of the control panel: the command x_a(t) the servo follows (none, a
//! step, a ramp or a sine), each with its amount in display units (µm, mm/s, Hz).

use egui::{ComboBox, Slider, SliderClamping, Ui};

use super::{scaled_slider, x0_span};
use crate::session::Settings;
use crate::sim::Command;
use crate::sim::command::{MAX_AMPLITUDE, MAX_FREQUENCY, MAX_RATE};

/// The kinds of command, as the menu names them.
const COMMAND_KINDS: [(&str, &str); 4] = [
    ("none", "none: a release from x0"),
    ("step", "step x_a = A"),
    ("ramp", "ramp x_a = R·t"),
    ("sine", "sine x_a = A·sin 2πft"),
];

/// A command of `kind` with the values a first look wants: a step and a sine of 5·h
/// (100 µm without play), a ramp of 5 mm/s, the sine at 50 Hz. Keeps `current`'s
/// amplitude when it has one.
fn command_of_kind(kind: &str, current: Command, h: f64) -> Command {
    let amplitude = match current {
        Command::Step { amplitude } | Command::Sine { amplitude, .. } => amplitude,
        Command::None | Command::Ramp { .. } => {
            if h > 0.0 {
                5.0 * h
            } else {
                100e-6
            }
        }
    };
    match kind {
        "step" => Command::Step { amplitude },
        "ramp" => Command::Ramp { rate: 5e-3 },
        "sine" => Command::Sine {
            amplitude: amplitude.abs(),
            frequency: 50.0,
        },
        _ => Command::None,
    }
}

/// The command the servo follows: its kind, then its amplitude, rate or frequency.
pub(super) fn command_editor(ui: &mut Ui, s: &mut Settings) {
    let kind = s.command.kind();
    let shown = COMMAND_KINDS
        .iter()
        .find(|(k, _)| *k == kind)
        .map_or(kind, |(_, label)| *label);
    let mut chosen = kind;
    let combo = ComboBox::from_label("Command")
        .selected_text(shown)
        .show_ui(ui, |ui| {
            for (k, label) in COMMAND_KINDS {
                ui.selectable_value(&mut chosen, k, label);
            }
        })
        .response
        .on_hover_text(
            "What the servo is told to follow. None: the paper's release from x0. A step \
             jumps to A at t = 0; a ramp moves at R; a sine oscillates with amplitude A at f.",
        );
    crate::ui::hook::note_rect(ui.ctx(), "Command", combo.rect);
    if chosen != kind {
        s.command = command_of_kind(chosen, s.command, s.h);
    }
    let span = x0_span(s.h);
    match &mut s.command {
        Command::None => {}
        Command::Step { amplitude } => {
            scaled_slider(
                ui,
                amplitude,
                1e6,
                -span..=span,
                (-MAX_AMPLITUDE, MAX_AMPLITUDE),
                "Step A (µm)",
                "The set point x_a jumps to at t = 0. The play leaves a dead band: x comes to \
                 rest anywhere within A ± h.",
                3,
            );
        }
        Command::Ramp { rate } => {
            scaled_slider(
                ui,
                rate,
                1e3,
                -50.0..=50.0,
                (-MAX_RATE, MAX_RATE),
                "Ramp rate R (mm/s)",
                "x_a = R·t. Once the loop follows, x lags by the velocity error R/K less the \
                 play's lag h.",
                4,
            );
        }
        Command::Sine {
            amplitude,
            frequency,
        } => {
            scaled_slider(
                ui,
                amplitude,
                1e6,
                0.0..=span,
                (0.0, MAX_AMPLITUDE),
                "Sine amplitude A (µm)",
                "x_a = A·sin(2πf·t). Compare A with the play h: the response bends with \
                 A/h, and near h it can jump.",
                3,
            );
            let mut f = *frequency;
            let r = ui
                .add(
                    Slider::new(&mut f, 1.0..=2000.0)
                        .logarithmic(true)
                        .clamping(SliderClamping::Never)
                        .max_decimals(3)
                        .text("Sine frequency f (Hz)"),
                )
                .on_hover_text(
                    "The command's frequency. The run's output interval follows it (at least 40 \
                     samples a period), so a long run at a high frequency is refused with what \
                     to change.",
                );
            crate::ui::hook::note_rect(ui.ctx(), "Sine frequency f (Hz)", r.rect);
            if r.changed() && f.is_finite() && f > 0.0 {
                *frequency = f.min(MAX_FREQUENCY);
            }
        }
    }
}
