//! The app's look: its fonts, the theme switch, and the colours of the plotted series.

use egui::Color32;

/// Colours of the phase views' traces: the live run, then the pinned ones.
pub const PALETTE: [Color32; 6] = [
    Color32::from_rgb(70, 150, 240),
    Color32::from_rgb(235, 130, 40),
    Color32::from_rgb(60, 175, 95),
    Color32::from_rgb(210, 70, 110),
    Color32::from_rgb(150, 110, 220),
    Color32::from_rgb(40, 180, 190),
];

// Every pinned run has its own colour after the live run's.
const _: () = assert!(PALETTE.len() > crate::session::pinned::MAX_PINNED);

/// Colours of the analysis plots' series, cycled (egui_plot leaves unset colours grey).
pub const SERIES: [Color32; 5] = [
    Color32::from_rgb(0x4e, 0x9a, 0xf0),
    Color32::from_rgb(0x3c, 0xb3, 0x71),
    Color32::from_rgb(0xe6, 0x8a, 0x2e),
    Color32::from_rgb(0xd9, 0x4f, 0x8a),
    Color32::from_rgb(0x9b, 0x6b, 0xd6),
];

/// Light, dark or follow the system, as words (the symbol font is not bundled).
pub fn theme_menu(ui: &mut egui::Ui) {
    let mut pref = ui.ctx().options(|o| o.theme_preference);
    let before = pref;
    egui::ComboBox::from_label("Theme")
        .selected_text(match pref {
            egui::ThemePreference::Light => "Light",
            egui::ThemePreference::Dark => "Dark",
            egui::ThemePreference::System => "System",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut pref, egui::ThemePreference::Light, "Light");
            ui.selectable_value(&mut pref, egui::ThemePreference::Dark, "Dark");
            ui.selectable_value(&mut pref, egui::ThemePreference::System, "System");
        })
        .response
        .on_hover_text("Light or dark colours, or those of the system");
    if pref != before {
        ui.ctx().set_theme(pref);
    }
}

/// The app's fonts: egui's Ubuntu Light for all text, monospace included, and egui's
/// icons. egui's monospace font (Hack, 309 KB) is left out to keep the page's wasm under
/// its 4 MB budget; the app shows no code, and Ubuntu Light has every glyph the UI uses
/// (the UI tests fail on a missing glyph).
pub fn fonts() -> egui::FontDefinitions {
    use egui::epaint::text::{FontData, FontTweak};
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "Ubuntu-Light".into(),
        std::sync::Arc::new(FontData::from_static(epaint_default_fonts::UBUNTU_LIGHT)),
    );
    fonts.font_data.insert(
        "egui-icons".into(),
        std::sync::Arc::new(
            FontData::from_static(epaint_default_fonts::EGUI_ICONS).tweak(FontTweak {
                scale: 0.90,
                ..Default::default()
            }),
        ),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts
            .families
            .insert(family, vec!["Ubuntu-Light".into(), "egui-icons".into()]);
    }
    fonts
}
