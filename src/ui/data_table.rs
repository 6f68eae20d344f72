//! The data behind the run's plots as a table to read (a screen reader reads it cell by
//! cell, each cell named with its column): the run described in words, its switchings,
//! and its samples, every n-th of them. Opened from the time plots and the 3D view; the
//! whole run is the CSV those views save.

use egui::{Id, Ui};

use crate::session::Session;
use crate::session::decimate::every_nth;
use crate::session::table::Table;

/// Most sample rows shown (the rest are in the CSV).
const SAMPLE_ROWS: usize = 200;

fn open_id() -> Id {
    Id::unique("hydroservo::data_table::open")
}

/// The button that opens the table, beside a plot's export buttons.
pub fn button(ui: &mut Ui) {
    if ui
        .small_button("Data as a table")
        .on_hover_text("Read the run's switchings and samples as a table (a screen reader reads each cell with its column)")
        .clicked()
    {
        ui.ctx().data_mut(|d| d.insert_temp(open_id(), true));
    }
}

/// The table's dialog, while it is open.
pub fn dialog(ctx: &egui::Context, session: &mut Session) {
    let mut open = ctx.data(|d| d.get_temp::<bool>(open_id()).unwrap_or(false));
    if !open {
        return;
    }
    // While a question hides the outcome, the table would give the answer away.
    if session.teaching().outcome_hidden() {
        ctx.data_mut(|d| d.insert_temp(open_id(), false));
        return;
    }
    let words = session.bench_mut().described().clone();
    let run = session.bench().run();
    let events = Table::of_events(run.events());
    // Thinned before the table is made: the dialog is drawn every frame it is open.
    let total = run.samples().len();
    let (kept, step) = every_nth(run.samples(), SAMPLE_ROWS);
    let few = Table::of_run(run, &kept);
    super::popup::dialog(ctx, "Data of this run", &mut open, 760.0, |ui| {
        ui.strong("In words");
        for line in [&words.x, &words.v, &words.a, &words.phase] {
            ui.label(line.as_str());
        }
        ui.add_space(6.0);
        ui.strong(format!("Switchings ({})", events.rows.len()));
        grid(ui, "events", &events);
        ui.add_space(6.0);
        let what = if step == 1 {
            format!("Samples (all {total})")
        } else {
            format!(
                "Samples ({} of {total}: one in every {step}, and the last; the CSV of the run has them all)",
                few.rows.len()
            )
        };
        ui.strong(what);
        grid(ui, "samples", &few);
    });
    if !open {
        ctx.data_mut(|d| d.insert_temp(open_id(), false));
    }
}

/// One table: its header row, then its rows, each cell named "column: value" for a
/// screen reader.
/// A switching's kind column ([`Table::of_events`]'s code) is shown in words. A table
/// wider than the dialog (a phone) scrolls sideways in it, the dialog keeping to the
/// screen.
fn grid(ui: &mut Ui, id: &str, table: &Table) {
    egui::ScrollArea::horizontal()
        .id_salt(id)
        .show(ui, |ui| grid_cells(ui, id, table));
}

fn grid_cells(ui: &mut Ui, id: &str, table: &Table) {
    let header = |h: &str| {
        if h.starts_with("kind") {
            "what".to_owned()
        } else {
            h.to_owned()
        }
    };
    let headers: Vec<String> = table.headers.iter().map(|h| header(h)).collect();
    egui::Grid::new(id).striped(true).show(ui, |ui| {
        for h in &headers {
            ui.strong(h.as_str());
        }
        ui.end_row();
        for row in &table.rows {
            for ((h, raw), cell) in headers.iter().zip(&table.headers).zip(row) {
                let text = match cell {
                    None => "–".to_owned(),
                    Some(code) if raw.starts_with("kind") => event_words(*code).to_owned(),
                    Some(v) => format!("{v:.4}"),
                };
                let r = ui.label(&text);
                let name = format!("{h}: {text}");
                r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Label, true, &name));
            }
            ui.end_row();
        }
    });
}

/// A switching's kind in words, from its code in [`Table::of_events`].
fn event_words(code: f64) -> &'static str {
    match code as i64 {
        1 => "reversal at a maximum",
        -1 => "reversal at a minimum",
        0 => "turn inside the play",
        2 => "play closes upward",
        -2 => "play closes downward",
        _ => "play opens",
    }
}
