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
use crate::session::phase::{Camera, Plane};
use crate::session::pinned::FigureSet;
use crate::session::{PhaseOptions, Session, THIS_RUN};
use crate::sim::Sample;

mod axes;
mod cache;
mod projections;
mod screen;
mod view3d;

pub use projections::projections;
pub use view3d::{Hovered, ViewResponse, view_3d};

/// Display units of the three axes (per SI unit) and their labels.
pub(crate) const SCALE: [f64; 3] = [1e6, 1e3, 1.0];
pub(crate) const LABELS: [&str; 3] = ["x (µm)", "y = dx/dt (mm/s)", "z = d²x/dt² (m/s²)"];

/// Dash and gap lengths on screen (points), whatever the zoom.
pub const DASH: f32 = 6.0;
/// Gap between dashes (points).
pub const GAP: f32 = 4.0;

/// One trajectory to draw.
pub struct Trace<'a> {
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
        png = ui
            .button("PNG")
            .on_hover_text("Save the view as a PNG image (phase-space.png)")
            .clicked();
    });
    png
}

/// The traces of the phase views: the run shown, then the pinned runs.
pub fn traces(session: &Session) -> Vec<Trace<'_>> {
    let mut out = vec![Trace {
        name: THIS_RUN,
        color: PALETTE[0],
        samples: session.run().samples(),
        visible: session.trace_visible(THIS_RUN),
    }];
    for (i, p) in session.pinned().iter().enumerate() {
        out.push(Trace {
            name: &p.name,
            color: PALETTE[(i + 1) % PALETTE.len()],
            samples: &p.samples,
            visible: session.trace_visible(&p.name),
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
            session.pin_current();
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
                !session.pinned().is_empty(),
                egui::Button::new("Clear pinned"),
            )
            .on_hover_text("Remove the pinned runs")
            .clicked()
        {
            session.clear_pinned();
        }
    });
}

/// The 3D view with its toolbar and pin bar; a legend click hides or shows a trace in
/// every phase view.
pub fn phase_space_ui(ui: &mut Ui, session: &mut Session, note: &Note) {
    ui.vertical(|ui| {
        let mut opts = session.prefs().phase;
        let png = toolbar(ui, &mut opts);
        pin_bar(ui, session);
        let current = session.run().current();
        let traces = traces(session);
        let r = view_3d(ui, &mut opts, &traces, current);
        if png {
            export::request_png(
                ui.ctx(),
                r.response.rect,
                "phase-space.png".to_owned(),
                note.clone(),
            );
        }
        let toggled = r.legend_clicked.map(|i| traces[i].name.to_owned());
        let mut prefs = *session.prefs();
        prefs.phase = opts;
        session.set_prefs(prefs);
        if let Some(name) = toggled {
            session.toggle_trace(&name);
        }
    });
}

/// The Projections tab: the pin bar above the two projections.
pub fn projections_ui(ui: &mut Ui, session: &mut Session) {
    pin_bar(ui, session);
    projections(ui, &traces(session));
}
