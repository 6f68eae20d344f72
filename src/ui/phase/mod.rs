//! The phase-space views: trajectories in (x, y = ẋ, z = ẍ) drawn in an orthographic
//! axonometric projection (isometric by default), dashed where ẍ < 0, with shadows on
//! the base planes ([`view_3d`]); and the 2D projections y(x) and z(y) with egui_plot
//! ([`projections`]).
//!
//! The geometry (camera, scaling, dash splitting, thinning) is in
//! [`crate::session::phase`]; this module only paints it and turns the pointer into camera
//! moves. `screen` projects and decimates on screen, `cache` keeps each trace's thinning
//! between frames, `axes` paints the frame and the legend.

use egui::{Color32, Ui};

use super::export::{self, Note};
use super::theme::PALETTE;
use crate::session::phase::{Camera, Plane, phase_point};
use crate::session::pinned::FigureSet;
use crate::session::{PhaseAxes, PhaseOptions, Session, THIS_RUN};
use crate::sim::{EventKind, Plant, Sample};

mod axes;
mod cache;
mod projections;
mod screen;
mod view3d;

pub use projections::projections;
pub use view3d::{Drawing, view_3d};

/// What the phase views plot: the paper's (x, y, z) = (x, ẋ, ẍ), or the literal (x, ẏ, ż)
/// = (x, ẍ, x⃛) with the jerk from the loop's equation; each with display units and
/// titles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coords(pub PhaseAxes);

impl Coords {
    /// The point of a sample (SI; [`phase_point`]); the jerk needs the sample's linear
    /// element.
    pub fn point(self, s: &Sample, plant: Option<&Plant>) -> [f64; 3] {
        phase_point(self.0, s, plant)
    }

    /// Display units per SI unit of each axis.
    pub fn scale(self) -> [f64; 3] {
        match self.0 {
            PhaseAxes::Paper => [1e6, 1e3, 1.0],
            PhaseAxes::Literal => [1e6, 1.0, 1.0],
        }
    }

    /// The axes' titles, with their units.
    pub fn labels(self) -> [&'static str; 3] {
        match self.0 {
            PhaseAxes::Paper => ["x (µm)", "y = dx/dt (mm/s)", "z = d²x/dt² (m/s²)"],
            PhaseAxes::Literal => ["x (µm)", "dy/dt = d²x/dt² (m/s²)", "dz/dt = d³x/dt³ (m/s³)"],
        }
    }

    /// Short titles, for small plots.
    pub fn short(self) -> [&'static str; 3] {
        match self.0 {
            PhaseAxes::Paper => ["x (µm)", "y (mm/s)", "z (m/s²)"],
            PhaseAxes::Literal => ["x (µm)", "dy/dt (m/s²)", "dz/dt (m/s³)"],
        }
    }

    /// The letters at the axis triad's arrows.
    pub fn letters(self) -> [&'static str; 3] {
        match self.0 {
            PhaseAxes::Paper => ["x", "y", "z"],
            PhaseAxes::Literal => ["x", "dy/dt", "dz/dt"],
        }
    }
}

/// Dash and gap lengths on screen (points), whatever the zoom.
pub const DASH: f32 = 6.0;
/// Gap between dashes (points).
pub const GAP: f32 = 4.0;

/// One trajectory to draw.
pub struct Curve<'a> {
    /// Its linear element (for the jerk of the literal axes).
    pub plant: Option<Plant>,
    /// Legend name.
    pub name: &'a str,
    /// Line colour.
    pub color: Color32,
    /// The samples, in time order.
    pub samples: &'a [Sample],
    /// Drawn (hidden traces keep their legend entry, faint, to be shown again).
    pub visible: bool,
}

/// The buttons above the view: camera snaps, drawing options and PNG export; true when
/// a PNG of the view is asked for.
pub fn toolbar(ui: &mut Ui, o: &mut PhaseOptions) -> bool {
    let mut png = false;
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Isometric")
            .on_hover_text("The paper's isometric view (also: double-click the view)")
            .clicked()
        {
            o.camera = Camera::isometric();
        }
        for (label, plane, tip) in [
            (
                "x–y plane",
                Plane::XY,
                "Look square on at the (x, y = dx/dt) plane",
            ),
            (
                "y–z plane",
                Plane::YZ,
                "Look square on at the (y = dx/dt, z = d²x/dt²) plane",
            ),
            (
                "x–z plane",
                Plane::XZ,
                "Look square on at the (x, z = d²x/dt²) plane",
            ),
        ] {
            if ui.button(label).on_hover_text(tip).clicked() {
                o.camera = o.camera.snapped(plane);
            }
        }
        ui.checkbox(&mut o.shadows, "Shadows").on_hover_text(
            "Projections of the trajectories onto the three base planes (Fig. 9 a', b', c')",
        );
        ui.checkbox(&mut o.bounding_box, "Box")
            .on_hover_text("The box of the data ranges");
        ui.checkbox(&mut o.depth_cue, "Depth cue")
            .on_hover_text("Far parts of the trajectories are drawn fainter");
        ui.checkbox(&mut o.surface, "Switching surface")
            .on_hover_text(
                "The plane dx/dt = 0, where an engaged motion lets go of the feedback, and the \
             points where the play closes again",
            );
        egui::ComboBox::from_label("Axes")
            .selected_text(match o.axes {
                PhaseAxes::Paper => "paper: x, y = dx/dt, z",
                PhaseAxes::Literal => "literal: x, dy/dt, dz/dt",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut o.axes, PhaseAxes::Paper, "paper: x, y = dx/dt, z");
                ui.selectable_value(&mut o.axes, PhaseAxes::Literal, "literal: x, dy/dt, dz/dt");
            })
            .response
            .on_hover_text(
                "The paper plots (x, y, z) = (x, dx/dt, d²x/dt²). Read literally, the design \
                 card's (x, dy/dt, dz/dt) is (x, d²x/dt², d³x/dt³), the jerk from the loop's \
                 equation; both are dashed where d²x/dt² < 0.",
            );
        png = ui
            .button("PNG")
            .on_hover_text("Save the view as a PNG image (phase-space.png)")
            .clicked();
        crate::ui::data_table::button(ui);
    });
    png
}

/// The traces of the phase views: the run shown, then the pinned runs.
pub fn traces(session: &Session) -> Vec<Curve<'_>> {
    let mut out = vec![Curve {
        plant: session.bench().run().settings().plant().ok(),
        name: THIS_RUN,
        color: PALETTE[0],
        samples: session.bench().run().samples(),
        visible: session.bench().trace_visible(THIS_RUN),
    }];
    for (i, p) in session.bench().pinned().iter().enumerate() {
        out.push(Curve {
            plant: p.settings.plant().ok(),
            name: &p.name,
            color: PALETTE[(i + 1) % PALETTE.len()],
            samples: &p.samples,
            visible: session.bench().trace_visible(&p.name),
        });
    }
    out
}

/// The buttons that pin runs for comparison: this run, the paper's figure sets, clear.
pub fn pin_bar(ui: &mut Ui, session: &mut Session) {
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Pin this run")
            .on_hover_text("Keep the whole run of the current settings for comparison")
            .clicked()
        {
            session.bench_mut().pin_current();
        }
        if ui
            .button("Fig. 9 set")
            .on_hover_text(
                "Second order: from inside, on and outside the limit cycle (Figs. 7a–c, 9)",
            )
            .clicked()
        {
            session.pin_figure(FigureSet::Fig9);
        }
        if ui
            .button("Fig. 15 set")
            .on_hover_text(
                "Third order at v = 2 %: stable, stability limit, unstable (Figs. 13a–c, 15)",
            )
            .clicked()
        {
            session.pin_figure(FigureSet::Fig15);
        }
        if ui
            .add_enabled(
                !session.bench().pinned().is_empty(),
                egui::Button::new("Clear pinned"),
            )
            .on_hover_text("Remove the pinned runs")
            .clicked()
        {
            session.bench_mut().clear_pinned();
        }
    });
}

/// The ghosts of the run shown, as faint traces of its colour (oldest first).
pub fn ghost_traces(session: &Session) -> Vec<Curve<'_>> {
    session
        .bench()
        .ghosts()
        .runs()
        .map(|g| Curve {
            plant: g.settings.plant().ok(),
            name: "ghost",
            color: PALETTE[0],
            samples: &g.samples,
            visible: true,
        })
        .collect()
}

/// Where the play closed in the run shown, as samples (for the switching surface).
fn closures(session: &Session) -> Vec<Sample> {
    session
        .bench()
        .run()
        .events()
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Closure { to } => Some(Sample {
                t: e.t,
                x: e.x,
                v: e.v,
                a: e.a,
                xk: e.xk,
                mode: to,
                xa: e.xa,
            }),
            _ => None,
        })
        .collect()
}

/// The 3D view with its toolbar and pin bar; a legend click hides or shows a trace in
/// every phase view; dragging the cursor's marker along the run moves the cursor.
pub fn phase_space_ui(ui: &mut Ui, session: &mut Session, note: &Note) {
    ui.vertical(|ui| {
        let mut opts = session.view().prefs().phase;
        let png = toolbar(ui, &mut opts);
        pin_bar(ui, session);
        let words = session.bench_mut().described().phase.clone();
        let traces = traces(session);
        let ghosts = ghost_traces(session);
        let closures = if opts.surface {
            closures(session)
        } else {
            Vec::new()
        };
        let scene = Drawing {
            traces: &traces,
            current: session.bench().run().current(),
            cursor: session.bench().cursor_sample(),
            ghosts: &ghosts,
            closures: &closures,
        };
        let r = view_3d(ui, &mut opts, &scene);
        crate::ui::a11y::describe(&r.response, &words);
        if png {
            export::request_png(
                ui.ctx(),
                r.response.rect,
                "phase-space.png".to_owned(),
                note.clone(),
            );
        }
        let toggled = r.legend_clicked.map(|i| traces[i].name.to_owned());
        drop((traces, ghosts));
        let mut prefs = *session.view().prefs();
        prefs.phase = opts;
        session.set_prefs(prefs);
        if let Some(name) = toggled {
            session.bench_mut().toggle_trace(&name);
        }
        if let Some(t) = r.scrubbed {
            session.bench_mut().set_cursor(Some(t));
        }
    });
}

/// The Projections tab: the pin bar above the two projections.
pub fn projections_ui(ui: &mut Ui, session: &mut Session) {
    pin_bar(ui, session);
    let coords = Coords(session.view().prefs().phase.axes);
    let words = session.bench_mut().described().phase.clone();
    projections(
        ui,
        &traces(session),
        coords,
        session.bench().cursor_sample(),
        &words,
    );
}
