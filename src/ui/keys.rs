//! Keyboard shortcuts (PhET's and a presentation clicker's), and the "?" overlay that
//! lists them.

use egui::{Key, Modifiers};

use crate::session::Pace;

/// What a shortcut does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyAction {
    /// Play or pause.
    TogglePlay,
    /// One output interval, then pause.
    Step,
    /// To the next switching of the play, exactly.
    NextSwitching,
    /// To the switching before.
    PreviousSwitching,
    /// From x0 again.
    Restart,
    /// Reset All: the lesson step as it opened, or the defaults.
    ResetAll,
    /// The lesson's next step.
    NextStep,
    /// The lesson's step before.
    PreviousStep,
    /// The projector look on or off.
    Projector,
    /// Full screen on or off.
    Fullscreen,
    /// A pace of the live run.
    Pace(Pace),
    /// The shortcuts overlay, open or closed.
    Help,
    /// Closes the overlay or window on top.
    Close,
}

/// One shortcut: its keys as shown, what it does, and the (modifiers, key) pairs.
pub struct Shortcut {
    /// The keys, as the overlay shows them.
    pub keys: &'static str,
    /// What they do.
    pub what: &'static str,
    /// The action.
    pub action: KeyAction,
    /// The key presses that trigger it.
    pub presses: &'static [(Modifiers, Key)],
}

const NONE: Modifiers = Modifiers::NONE;
const ALT: Modifiers = Modifiers::ALT;
const SHIFT: Modifiers = Modifiers::SHIFT;

/// Every shortcut, in the order the overlay lists them.
pub const SHORTCUTS: [Shortcut; 13] = [
    Shortcut {
        keys: "Space",
        what: "Play or pause",
        action: KeyAction::TogglePlay,
        presses: &[(NONE, Key::Space)],
    },
    Shortcut {
        keys: "S",
        what: "Step: one output interval, then pause",
        action: KeyAction::Step,
        presses: &[(NONE, Key::S)],
    },
    Shortcut {
        keys: "N",
        what: "To the next switching of the play",
        action: KeyAction::NextSwitching,
        presses: &[(NONE, Key::N)],
    },
    Shortcut {
        keys: "B",
        what: "Back to the switching before",
        action: KeyAction::PreviousSwitching,
        presses: &[(NONE, Key::B)],
    },
    Shortcut {
        keys: "R",
        what: "Restart from x0",
        action: KeyAction::Restart,
        presses: &[(NONE, Key::R)],
    },
    Shortcut {
        keys: "Alt+R",
        what: "Reset All: the lesson step as it opened, or the defaults",
        action: KeyAction::ResetAll,
        presses: &[(ALT, Key::R)],
    },
    Shortcut {
        keys: "Page Down or Right arrow",
        what: "The lesson's next step (a presentation clicker's button)",
        action: KeyAction::NextStep,
        presses: &[(NONE, Key::PageDown), (NONE, Key::ArrowRight)],
    },
    Shortcut {
        keys: "Page Up or Left arrow",
        what: "The lesson's step before",
        action: KeyAction::PreviousStep,
        presses: &[(NONE, Key::PageUp), (NONE, Key::ArrowLeft)],
    },
    Shortcut {
        keys: "1, 2, 3",
        what: "Slow, normal or fast motion",
        action: KeyAction::Pace(Pace::Normal),
        presses: &[],
    },
    Shortcut {
        keys: "P",
        what: "Projector look on or off",
        action: KeyAction::Projector,
        presses: &[(NONE, Key::P)],
    },
    Shortcut {
        keys: "F",
        what: "Full screen on or off",
        action: KeyAction::Fullscreen,
        presses: &[(NONE, Key::F)],
    },
    Shortcut {
        keys: "?",
        what: "This list of shortcuts",
        action: KeyAction::Help,
        presses: &[(NONE, Key::Questionmark), (SHIFT, Key::Slash)],
    },
    Shortcut {
        keys: "Esc",
        what: "Close this list or the scenes dialog",
        action: KeyAction::Close,
        presses: &[(NONE, Key::Escape)],
    },
];

/// The paces' keys.
const PACES: [(Key, Pace); 3] = [
    (Key::Num1, Pace::Slow),
    (Key::Num2, Pace::Normal),
    (Key::Num3, Pace::Fast),
];

/// The shortcuts pressed this frame (none while a text field or another widget has the
/// keyboard: a focused slider keeps its arrow keys).
pub fn pressed(ctx: &egui::Context) -> Vec<KeyAction> {
    let typing = ctx.egui_wants_keyboard_input() || ctx.memory(|m| m.focused().is_some());
    let mut out = Vec::new();
    ctx.input_mut(|i| {
        // egui ignores extra Shift and Alt when it matches a key: Alt+R is taken before R.
        for with_modifiers in [true, false] {
            for s in &SHORTCUTS {
                // Esc closes the overlay even from a focused widget.
                if typing && s.action != KeyAction::Close {
                    continue;
                }
                let hit = s
                    .presses
                    .iter()
                    .filter(|(m, _)| (*m != NONE) == with_modifiers)
                    .any(|&(m, k)| i.consume_key(m, k));
                if hit && !out.contains(&s.action) {
                    out.push(s.action);
                }
            }
        }
        if !typing {
            for (k, p) in PACES {
                if i.consume_key(NONE, k) {
                    out.push(KeyAction::Pace(p));
                }
            }
        }
    });
    out
}

/// How the keyboard moves through the controls (the page's accessibility tree, which a
/// screen reader uses too): keys and what they do.
pub const NAVIGATION: [(&str, &str); 5] = [
    ("Tab, Shift+Tab", "The next or the previous control"),
    (
        "Arrows",
        "Move the focused slider one step (ten with Shift, or Page Up/Down)",
    ),
    ("Home, End", "Move the focused slider to its ends"),
    (
        "Enter, Space",
        "Press the focused button, tick the focused box",
    ),
    (
        "Arrows, +, −, Home",
        "On the focused 3D view: rotate it (five times as far with Shift), zoom, back to isometric",
    ),
];

/// The overlay listing the shortcuts (while `open`).
pub fn help_window(ctx: &egui::Context, open: &mut bool) {
    super::popup::dialog(ctx, "Keyboard shortcuts", open, 560.0, |ui| {
        if ui.available_width() < 440.0 {
            // A phone: the keys above what they do, wrapped to the screen.
            let rows = SHORTCUTS.iter().map(|s| (s.keys, s.what)).chain(NAVIGATION);
            for (keys, what) in rows {
                ui.label(egui::RichText::new(keys).strong());
                ui.indent(keys, |ui| ui.label(what));
                ui.add_space(2.0);
            }
            return;
        }
        egui::Grid::new("shortcuts")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                for s in &SHORTCUTS {
                    ui.label(egui::RichText::new(s.keys).strong());
                    ui.label(s.what);
                    ui.end_row();
                }
            });
        ui.add_space(6.0);
        ui.strong("Moving through the controls");
        egui::Grid::new("navigation")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                for (keys, what) in NAVIGATION {
                    ui.label(egui::RichText::new(keys).strong());
                    ui.label(what);
                    ui.end_row();
                }
            });
    });
}

/// Which widget had the focus last frame, and whether its ring is shown.
#[derive(Clone, Copy, Debug, Default)]
struct FocusSeen {
    id: Option<egui::Id>,
    shown: bool,
}

/// Draws the keyboard focus ring: a 2-point outline in the look's focus colour
/// ([`super::theme::focus_colour`], 3:1 on every panel and button) around the focused
/// widget, shown when the focus moved without a pointer press (Tab, the arrow keys, a
/// screen reader's focus through the page's accessibility tree) and hidden by the next
/// press, as a browser's `:focus-visible` does.
pub fn focus_ring(ctx: &egui::Context) {
    let key = egui::Id::unique("hydroservo::keys::focus");
    let focused = ctx.memory(egui::Memory::focused);
    let pressed = ctx.input(|i| i.pointer.any_pressed());
    let mut seen: FocusSeen = ctx.data(|d| d.get_temp(key)).unwrap_or_default();
    if pressed {
        seen.shown = false;
    } else if focused != seen.id {
        seen.shown = focused.is_some();
    }
    seen.id = focused;
    ctx.data_mut(|d| d.insert_temp(key, seen));
    let Some(rect) = focused
        .filter(|_| seen.shown)
        .and_then(|id| ctx.read_response(id))
        .map(|r| r.rect)
    else {
        return;
    };
    let colour = super::theme::focus_colour(&ctx.global_style().visuals);
    ctx.layer_painter(egui::LayerId::new(
        egui::Order::Tooltip,
        egui::Id::unique("hydroservo::keys::focus ring"),
    ))
    .rect_stroke(
        rect.expand(2.0),
        3.0,
        egui::Stroke::new(2.0, colour),
        egui::StrokeKind::Outside,
    );
}
