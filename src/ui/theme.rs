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
pub fn theme_choice(ui: &mut egui::Ui) {
    let mut pref = ui.ctx().options(|o| o.theme_preference);
    let before = pref;
    ui.horizontal(|ui| {
        ui.label("Theme");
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

/// The app's one text face: egui's Ubuntu Light without the scripts and tables the app has
/// no use for (270 KB instead of 362 KB; `scripts/subset-font.sh` makes it and says what
/// it keeps, `tests/fonts.rs` checks it glyph for glyph against the original). Built into
/// the desktop app; the page fetches it beside its wasm ([`TEXT_FONT_FILE`]), which is
/// 270 KB smaller for it, and keeps it in the browser's cache across releases.
#[cfg(any(not(target_arch = "wasm32"), test))]
pub const TEXT_FONT: &[u8] = include_bytes!("../../assets/fonts/UbuntuLight-hydroservo.ttf");

/// The text face's file beside the page (index.html copies it there and preloads it).
pub const TEXT_FONT_FILE: &str = "UbuntuLight-hydroservo.ttf";

/// The app's fonts, with [`TEXT_FONT`].
#[cfg(any(not(target_arch = "wasm32"), test))]
pub fn fonts() -> egui::FontDefinitions {
    fonts_with(egui::FontData::from_static(TEXT_FONT))
}

/// The app's fonts: `text` (the bytes of [`TEXT_FONT`]) for all text, monospace
/// included, and egui's icons. egui's monospace font (Hack, 309 KB) is left out to keep
/// the page's wasm small; the app shows no code, and the text face has every glyph the UI
/// uses (the UI tests fail on a missing glyph).
pub fn fonts_with(text: egui::FontData) -> egui::FontDefinitions {
    use egui::epaint::text::{FontData, FontTweak};
    let mut fonts = egui::FontDefinitions::empty();
    fonts
        .font_data
        .insert("Ubuntu-Light".into(), std::sync::Arc::new(text));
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

/// How much thicker the projector look draws the plotted lines.
pub const PROJECTOR_LINES: f32 = 1.7;

/// The id of the line-width factor in egui's memory (set each frame by [`apply_look`]).
fn line_scale_id() -> egui::Id {
    egui::Id::unique("hydroservo::theme::line-scale")
}

/// A plotted line's width (points) in the current look: `w`, thicker in the projector
/// look.
pub fn line(ctx: &egui::Context, w: f32) -> f32 {
    w * ctx
        .data(|d| d.get_temp::<f32>(line_scale_id()))
        .unwrap_or(1.0)
}

/// The projector look's visuals: light, black text, strong strokes and grid, white
/// backgrounds (dark backgrounds and thin grey lines wash out on a projector).
pub fn projector_visuals() -> egui::Visuals {
    let mut v = egui::Visuals::light();
    let ink = Color32::BLACK;
    v.override_text_color = Some(ink);
    v.panel_fill = Color32::WHITE;
    v.window_fill = Color32::WHITE;
    v.extreme_bg_color = Color32::WHITE;
    v.faint_bg_color = Color32::from_gray(238);
    v.widgets.noninteractive.fg_stroke = egui::Stroke::new(1.5, ink);
    v.widgets.noninteractive.bg_stroke = egui::Stroke::new(1.2, Color32::from_gray(120));
    for w in [
        &mut v.widgets.inactive,
        &mut v.widgets.hovered,
        &mut v.widgets.active,
    ] {
        w.fg_stroke = egui::Stroke::new(2.0, ink);
    }
    v.selection.stroke = egui::Stroke::new(2.0, ink);
    v
}

/// What the look was before the projector look replaced it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Look {
    /// The projector look is on.
    projector: bool,
    /// The theme preference to go back to when it is turned off.
    before: Option<egui::ThemePreference>,
    /// The scale last set.
    scale: f32,
}

/// Applies the projector look and the scale of `prefs` to `ctx`, changing only what
/// changed since `look` (the theme the user had is given back when the projector look is
/// turned off).
pub fn apply_look(ctx: &egui::Context, look: &mut Look, projector: bool, scale: f32) {
    if projector != look.projector {
        if projector {
            look.before = Some(ctx.options(|o| o.theme_preference));
            ctx.set_visuals_of(egui::Theme::Light, projector_visuals());
            ctx.set_theme(egui::ThemePreference::Light);
        } else {
            ctx.set_visuals_of(egui::Theme::Light, egui::Visuals::light());
            if let Some(before) = look.before.take() {
                ctx.set_theme(before);
            }
        }
        look.projector = projector;
    }
    let lines = if projector { PROJECTOR_LINES } else { 1.0 };
    ctx.data_mut(|d| d.insert_temp(line_scale_id(), lines));
    if (scale - look.scale).abs() > f32::EPSILON {
        ctx.set_zoom_factor(scale);
        look.scale = scale;
    }
}
