//! The control panel: every setting with its unit and a tooltip that says what it does
//! physically, and the analysis readouts.

use egui::{ComboBox, DragValue, Slider, SliderClamping, Ui};

mod command;
use command::command_editor;

use crate::session::presets;
use crate::session::readouts::{Line, Readouts};
use crate::session::settings::limits;
use crate::session::tracking::Tracking;
use crate::session::{Integrator, Settings, StartBacklash};
use crate::sim::{Order, Rk4Backlash, SimError};

/// A slider over `range` in display units (`scale` display units per SI unit) whose number
/// box accepts any value in `limit` (SI). Returns true when the value changed.
#[allow(clippy::too_many_arguments)]
fn scaled_slider(
    ui: &mut Ui,
    value: &mut f64,
    scale: f64,
    range: std::ops::RangeInclusive<f64>,
    limit: (f64, f64),
    label: &str,
    tooltip: &str,
    decimals: usize,
) -> bool {
    let mut shown = *value * scale;
    let r = ui
        .add(
            Slider::new(&mut shown, range)
                .clamping(SliderClamping::Never)
                .max_decimals(decimals)
                .text(label),
        )
        .on_hover_text(tooltip);
    super::hook::note_rect(ui.ctx(), label, r.rect);
    if r.changed() && shown.is_finite() {
        let new = (shown / scale).clamp(limit.0, limit.1);
        if new != *value {
            *value = new;
            return true;
        }
    }
    false
}

/// A labelled number box in display units; the label is the box's accessible name.
#[allow(clippy::too_many_arguments)]
fn number(
    ui: &mut Ui,
    value: &mut f64,
    scale: f64,
    limit: (f64, f64),
    label: &str,
    tooltip: &str,
    speed: f64,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let l = ui.label(label);
        let mut shown = *value * scale;
        let r = ui
            .add(
                DragValue::new(&mut shown)
                    .speed(speed)
                    .range(limit.0 * scale..=limit.1 * scale)
                    .max_decimals(8),
            )
            .labelled_by(l.id)
            .on_hover_text(tooltip);
        l.on_hover_text(tooltip);
        if r.changed() && shown.is_finite() {
            let new = (shown / scale).clamp(limit.0, limit.1);
            if new != *value {
                *value = new;
                changed = true;
            }
        }
    });
    changed
}

/// The x0 slider's reach (µm) either side of 0 for a play of `h` (m): 80·h, at least
/// 200 µm.
pub fn x0_span(h: f64) -> f64 {
    (80.0 * h * 1e6).max(200.0)
}

/// Draws the controls and edits `s` in place; true if a preset was chosen (a new
/// scenario rather than a variation of the one shown).
pub fn show(ui: &mut Ui, s: &mut Settings) -> bool {
    ui.heading("Scenario");
    let preset = preset_menu(ui, s);
    scenario_editor(ui, s);

    ui.separator();
    ui.heading("Command x_a(t)");
    command_editor(ui, s);

    ui.separator();
    ui.heading("Linear element");
    plant_editor(ui, s);

    ui.separator();
    ui.heading("Integration");
    integration_editor(ui, s);

    ui.separator();
    ui.collapsing("Physical data (Table 1 formulas)", |ui| {
        physical_editor(ui, s);
    });

    ui.separator();
    if ui
        .button("Reset to defaults")
        .on_hover_text("The paper's third-order case at v = 2 %, h = 20 µm, x0 = 50 µm")
        .clicked()
    {
        *s = Settings::default();
    }
    preset
}

/// The model order, h, v, x0 and the initial backlash.
fn scenario_editor(ui: &mut Ui, s: &mut Settings) {
    ui.horizontal(|ui| {
        ui.label("Model order").on_hover_text(
            "2nd: incompressible oil, K/(s(Ts+1)). 3rd: oil with entrained air, \
             K/(s(T²s²+2ζTs+1)): the air makes the oil column a spring.",
        );
        ui.radio_value(&mut s.order, Order::Second, "2nd (incompressible)")
            .on_hover_text("Incompressible oil: the linear element is K/(s(Ts+1))");
        ui.radio_value(&mut s.order, Order::Third, "3rd (compressible)")
            .on_hover_text(
                "Compressible air–oil mixture: the linear element is K/(s(T²s²+2ζTs+1))",
            );
    });

    scaled_slider(
        ui,
        &mut s.h,
        1e6,
        0.0..=200.0,
        limits::H,
        "Backlash h (µm)",
        "Half-width of the play in the feedback linkage: the piston can move 2h before the \
         feedback follows. The motions scale with h.",
        3,
    );
    scaled_slider(
        ui,
        &mut s.v,
        100.0,
        0.0..=5.0,
        (limits::V.0, limits::V.1),
        "Air volume ratio v (%)",
        "Volume of air entrained in the oil, at atmospheric pressure, per volume of mixture. \
         More air makes the oil softer: T2 grows, ζ falls, and past v* the loop is unstable.",
        4,
    );
    let x0_span = x0_span(s.h);
    scaled_slider(
        ui,
        &mut s.x0,
        1e6,
        -x0_span..=x0_span,
        (-limits::X0, limits::X0),
        "Initial displacement x0 (µm)",
        "Where the piston starts, at rest, measured from the commanded position.",
        3,
    );
    ComboBox::from_label("Initial backlash")
        .selected_text(s.start.label())
        .show_ui(ui, |ui| {
            for c in StartBacklash::ALL {
                ui.selectable_value(&mut s.start, c, c.label());
            }
        })
        .response
        .on_hover_text(
            "Where the play sits at the start: reached from below (the feedback lags x by h, \
             the paper's choice), from above, or centred with the gap open.",
        );
}

/// The integrator, its RK4 step and backlash rule, and the duration.
fn integration_editor(ui: &mut Ui, s: &mut Settings) {
    ComboBox::from_label("Integrator")
        .selected_text(s.integrator.label())
        .show_ui(ui, |ui| {
            for m in [Integrator::Exact, Integrator::Rk4] {
                ui.selectable_value(&mut s.integrator, m, m.label());
            }
        })
        .response
        .on_hover_text(
            "Exact: each linear piece is propagated with the matrix exponential and every \
             switching of the backlash is located to the last bit. RK4: the paper's fixed step.",
        );
    if s.integrator == Integrator::Rk4 {
        number(
            ui,
            &mut s.dt,
            1e6,
            limits::DT,
            "RK4 step dt (µs)",
            "The fixed step of the paper's Runge–Kutta method (the paper used 30 µs). It must \
             stay below half the time constant.",
            0.1,
        );
        ComboBox::from_label("RK4 backlash")
            .selected_text(match s.rk4_backlash {
                Rk4Backlash::Clamp => "clamped at every stage",
                Rk4Backlash::Hold => "held over the step",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut s.rk4_backlash, Rk4Backlash::Clamp, "clamped at every stage");
                ui.selectable_value(&mut s.rk4_backlash, Rk4Backlash::Hold, "held over the step");
            })
            .response
            .on_hover_text(
                "How the backlash enters an RK4 step: the play operator applied at every stage, \
                 or the feedback held constant over the step (which shifts the stability boundary).",
            );
    }
    number(
        ui,
        &mut s.duration,
        1e3,
        limits::DURATION,
        "Duration (ms)",
        "Simulated time of the run.",
        0.1,
    );
}

/// The preset menu; true if a preset was chosen.
fn preset_menu(ui: &mut Ui, s: &mut Settings) -> bool {
    let all = presets::all();
    let mut chosen = false;
    let current = all.iter().find(|p| p.settings == *s).map(|p| p.name);
    let combo = ComboBox::from_label("Preset")
        .selected_text(current.unwrap_or("(custom)"))
        .width(220.0)
        .height(480.0)
        .show_ui(ui, |ui| {
            for p in &all {
                let item = ui
                    .selectable_label(current == Some(p.name), p.name)
                    .on_hover_text(p.description);
                super::hook::note_rect(ui.ctx(), &format!("preset {}", p.name), item.rect);
                if item.clicked() {
                    *s = p.settings;
                    chosen = true;
                }
            }
        })
        .response
        .on_hover_text("The paper's cases, named after their figures and tables");
    super::hook::note_rect(ui.ctx(), "Preset", combo.rect);
    if let Some(p) = all.iter().find(|p| p.settings == *s) {
        ui.label(egui::RichText::new(p.description).small().weak());
    }
    chosen
}

fn plant_editor(ui: &mut Ui, s: &mut Settings) {
    let toggled = ui
        .checkbox(&mut s.manual_plant, "Set K, T, ζ by hand")
        .on_hover_text(
            "Off: K, T, ζ follow from v and the physical data through the paper's Table 1 \
             formulas. On: type them in.",
        )
        .changed();
    if toggled && s.manual_plant {
        // Start from the values v gave, so that switching does not jump.
        let table = Settings {
            manual_plant: false,
            ..*s
        };
        if let Ok(p) = table.plant() {
            s.gain = p.gain;
            s.time_constant = p.time_constant;
            if p.zeta > 0.0 {
                s.zeta = p.zeta;
            }
        }
    }
    if s.manual_plant {
        number(
            ui,
            &mut s.gain,
            1.0,
            limits::GAIN,
            "Gain K (1/s)",
            "Open-loop velocity gain: piston speed per unit of position error.",
            1.0,
        );
        number(
            ui,
            &mut s.time_constant,
            1e3,
            limits::TIME_CONSTANT,
            "Time constant T (ms)",
            "Second order: the mechanical time constant. Third order: T2, the period of the \
             oil-column spring over 2π.",
            0.001,
        );
        if s.order == Order::Third {
            number(
                ui,
                &mut s.zeta,
                1.0,
                limits::ZETA,
                "Damping ratio ζ",
                "Damping of the oil-column oscillation.",
                0.001,
            );
        }
    }
    match s.plant() {
        Ok(p) => {
            egui::Grid::new("derived").num_columns(2).show(ui, |ui| {
                let name = if p.order == Order::Third { "T2" } else { "T" };
                ui.label(format!("{name} (ms)"))
                    .on_hover_text("The time constant of the linear element");
                ui.label(format!("{:.5}", p.time_constant * 1e3));
                ui.end_row();
                if p.order == Order::Third {
                    ui.label("ζ")
                        .on_hover_text("The damping ratio of the oil column");
                    ui.label(format!("{:.5}", p.zeta));
                    ui.end_row();
                }
                ui.label("K (1/s)").on_hover_text("The open-loop gain");
                ui.label(format!("{:.3}", p.gain));
                ui.end_row();
                ui.label("K·T").on_hover_text(
                    "The loop gain in units of the time constant: the one number (with ζ) that \
                     sets the shape of the motion",
                );
                ui.label(format!("{:.5}", p.kt()));
                ui.end_row();
            });
        }
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, e.to_string());
        }
    }
}

fn physical_editor(ui: &mut Ui, s: &mut Settings) {
    let p = &mut s.physical;
    let any = (1e-12, 1e12);
    number(
        ui,
        &mut p.supply_pressure,
        1e-5,
        any,
        "Supply pressure p0 (bar)",
        "Working pressure of the supply.",
        0.1,
    );
    number(
        ui,
        &mut p.piston_area,
        1e4,
        any,
        "Piston area A10 (cm²)",
        "The larger piston area (the smaller is half of it).",
        0.1,
    );
    number(
        ui,
        &mut p.mass,
        1.0,
        any,
        "Mass m (kg)",
        "Reduced mass of the moving parts (the paper prints 2 kg; 20 kg reproduces its Table 1).",
        0.1,
    );
    number(
        ui,
        &mut p.cylinder_volume,
        1e6,
        any,
        "Cylinder volume V (cm³)",
        "The largest oil volume of the cylinder.",
        1.0,
    );
    number(
        ui,
        &mut p.oil_compressibility,
        1e9,
        any,
        "Oil compressibility β0 (1/GPa)",
        "Compressibility of pure oil (0.5/GPa: bulk modulus 2 GPa).",
        0.01,
    );
    number(
        ui,
        &mut p.viscous_friction,
        1.0,
        any,
        "Viscous friction B (N·s/m)",
        "Viscous friction coefficient of the piston.",
        10.0,
    );
    number(
        ui,
        &mut p.atmospheric_pressure,
        1e-5,
        any,
        "Atmospheric pressure pa (bar)",
        "The pressure at which the air volume ratio v is measured.",
        0.01,
    );
    number(
        ui,
        &mut p.valve_overlap,
        1e6,
        any,
        "Valve overlap ε0 (µm)",
        "Negative overlap of the control valve: sets the pressure gain p0/ε0.",
        1.0,
    );
    number(
        ui,
        &mut p.speed_gain,
        1.0,
        any,
        "Valve speed gain D0 (1/s)",
        "Speed amplification of the valve: sets the flow gain D0·A10.",
        10.0,
    );
    if ui
        .small_button("Paper's data")
        .on_hover_text("The values that reproduce Table 1")
        .clicked()
    {
        *p = crate::sim::PhysicalParams::default();
    }
}

/// Draws the analysis readouts, and what the run did under its command (`tracking`).
pub fn readouts(ui: &mut Ui, r: &Result<Readouts, SimError>, tracking: Option<&Tracking>) {
    ui.heading("Analysis (exact method)");
    match r {
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, e.to_string());
        }
        Ok(r) => readout_lines(ui, "readouts", &r.lines),
    }
    if let Some(t) = tracking {
        ui.separator();
        ui.heading("This run under its command");
        readout_lines(ui, "tracking", &t.lines);
    }
}

/// Readout lines: a grid of labels and values, then each explanation in small print.
fn readout_lines(ui: &mut Ui, id: &str, lines: &[Line]) {
    egui::Grid::new(id)
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for l in lines {
                ui.label(&l.label).on_hover_text(&l.explain);
                ui.strong(&l.value).on_hover_text(&l.explain);
                ui.end_row();
            }
        });
    for l in lines {
        ui.label(
            egui::RichText::new(format!("{}: {}", l.label, l.explain))
                .small()
                .weak(),
        );
    }
}
