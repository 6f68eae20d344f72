//! What pops up: a dialog ([`dialog`]: a titled, scrolling modal with a Close button, shut
//! also by Escape or a click beside it; egui's `Modal`, not a `Window`: the page has no use
//! for windows that move, fold and resize, and egui's window code was 40 KB of the page's
//! wasm) and the top bar's menus ([`menu`]).

use egui::{Id, RichText, Ui};

/// Shows the dialog `title` while `open`, with `body` in a scroll area at most
/// `max_width` points wide and four fifths of the screen high; clears `open` when it is
/// closed.
pub fn dialog(
    ctx: &egui::Context,
    title: &str,
    open: &mut bool,
    max_width: f32,
    body: impl FnOnce(&mut Ui),
) {
    if !*open {
        return;
    }
    let screen = ctx.content_rect();
    let width = max_width.min(screen.width() - 24.0).max(160.0);
    let response = egui::Modal::new(Id::unique(("hydroservo::dialog", title))).show(ctx, |ui| {
        ui.set_width(width);
        let mut close = false;
        ui.horizontal(|ui| {
            ui.heading(title);
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                close = ui
                    .button(RichText::new("Close"))
                    .on_hover_text("Close (Esc)")
                    .clicked();
            });
        });
        ui.separator();
        // The modal's area offers only last frame's size; the scroll area asks for its
        // full height when it has more to show, so the dialog grows to it.
        let height = screen.height() * 0.8 - 60.0;
        egui::ScrollArea::vertical()
            .max_height(height)
            .min_scrolled_height(height)
            .auto_shrink([false, true])
            .show(ui, body);
        close
    });
    if response.inner || response.should_close() {
        *open = false;
    }
}

/// A menu button: one instance of egui's generic `menu_button` for every menu of the bar
/// (each instance is about 20 KB of WebAssembly).
pub fn menu(ui: &mut Ui, label: &str, add: &mut dyn FnMut(&mut Ui)) -> egui::Response {
    ui.menu_button(label, |ui| add(ui)).response
}
