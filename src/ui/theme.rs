//! The app's look: its fonts, the theme switch, and the colours of the plotted series.

use egui::Color32;

/// Colours of the phase views' traces: the live run, then the pinned ones. Each has a
/// relative luminance between 0.11 and 0.30, so that it stands out at 3:1 or more on the
/// plots' backgrounds of every look, white as well as black (tested).
pub const PALETTE: [Color32; 6] = [
    Color32::from_rgb(60, 140, 230),
    Color32::from_rgb(215, 110, 20),
    Color32::from_rgb(40, 155, 75),
    Color32::from_rgb(210, 70, 110),
    Color32::from_rgb(150, 110, 220),
    Color32::from_rgb(20, 150, 160),
];

// Every pinned run has its own colour after the live run's.
const _: () = assert!(PALETTE.len() > crate::session::pinned::MAX_PINNED);

/// Colours of the analysis plots' series, cycled (egui_plot leaves unset colours grey),
/// of luminance between 0.11 and 0.30 as [`PALETTE`]'s.
pub const SERIES: [Color32; 5] = [
    Color32::from_rgb(0x3c, 0x8c, 0xe6),
    Color32::from_rgb(0x2a, 0x9a, 0x5a),
    Color32::from_rgb(0xd0, 0x74, 0x1a),
    Color32::from_rgb(0xd9, 0x4f, 0x8a),
    Color32::from_rgb(0x9b, 0x6b, 0xd6),
];

/// The time plots' lines: y = dx/dt, z = d²x/dt², x_k, the following error, a student's
/// prediction (lessons); the backlash's play in the hysteresis view; the linear loop in
/// the Bode plot; the stability map's boundary. Luminance 0.11–0.30, as [`PALETTE`]'s.
pub const Y_LINE: Color32 = Color32::from_rgb(40, 155, 75);
/// See [`Y_LINE`].
pub const Z_LINE: Color32 = Color32::from_rgb(200, 70, 90);
/// See [`Y_LINE`].
pub const XK_LINE: Color32 = Color32::from_rgb(205, 110, 25);
/// See [`Y_LINE`].
pub const ERROR_LINE: Color32 = Color32::from_rgb(150, 90, 200);
/// See [`Y_LINE`].
pub const STUDENT_LINE: Color32 = Color32::from_rgb(200, 60, 160);
/// See [`Y_LINE`].
pub const GAP_LINE: Color32 = Color32::from_gray(128);
/// See [`Y_LINE`].
pub const MAP_LINE: Color32 = Color32::from_rgb(0xd9, 0x4f, 0x4f);

/// Every fixed colour a plot draws with, for the contrast test.
#[cfg(test)]
pub const LINES: [Color32; 18] = [
    PALETTE[0],
    PALETTE[1],
    PALETTE[2],
    PALETTE[3],
    PALETTE[4],
    PALETTE[5],
    SERIES[0],
    SERIES[1],
    SERIES[2],
    SERIES[3],
    SERIES[4],
    Y_LINE,
    Z_LINE,
    XK_LINE,
    ERROR_LINE,
    STUDENT_LINE,
    GAP_LINE,
    MAP_LINE,
];

/// The relative luminance of an sRGB colour (WCAG 2.1), from 0 (black) to 1 (white).
pub fn luminance(c: Color32) -> f64 {
    let lin = |u: u8| {
        let c = f64::from(u) / 255.0;
        if c <= 0.040_45 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(c.r()) + 0.7152 * lin(c.g()) + 0.0722 * lin(c.b())
}

/// The WCAG 2.1 contrast ratio of two opaque colours, from 1 to 21.
pub fn contrast(a: Color32, b: Color32) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// `c` moved towards black (on a light `bg`) or white (on a dark one), in small steps,
/// until it has at least `ratio` of contrast with `bg`: `c` itself if it has already.
pub fn with_contrast(c: Color32, bg: Color32, ratio: f64) -> Color32 {
    let target = if luminance(bg) > 0.18 {
        Color32::BLACK
    } else {
        Color32::WHITE
    };
    (0..=40)
        .map(|i| lerp_colour(c, target, f32::from(i as u8) / 40.0))
        .find(|&m| contrast(m, bg) >= ratio)
        .unwrap_or(target)
}

/// The colour seen where `fg` (premultiplied, as egui keeps it: an additive colour has
/// alpha 0) is painted over the opaque `bg`.
pub fn over(fg: Color32, bg: Color32) -> Color32 {
    let keep = 1.0 - f32::from(fg.a()) / 255.0;
    let mix = |f: u8, b: u8| (f32::from(f) + f32::from(b) * keep).round().min(255.0) as u8;
    Color32::from_rgb(
        mix(fg.r(), bg.r()),
        mix(fg.g(), bg.g()),
        mix(fg.b(), bg.b()),
    )
}

fn lerp_colour(a: Color32, b: Color32, t: f32) -> Color32 {
    let mix = |x: u8, y: u8| (f32::from(x) + (f32::from(y) - f32::from(x)) * t).round() as u8;
    Color32::from_rgb(mix(a.r(), b.r()), mix(a.g(), b.g()), mix(a.b(), b.b()))
}

/// The colour of the keyboard focus ring: amber on dark looks, deep blue on light ones.
pub fn focus_colour(v: &egui::Visuals) -> Color32 {
    if v.dark_mode {
        Color32::from_rgb(255, 200, 40)
    } else {
        Color32::from_rgb(0, 60, 170)
    }
}

/// Text of a right answer: green, readable on the look's panels.
pub fn right_colour(v: &egui::Visuals) -> Color32 {
    with_contrast(Color32::from_rgb(40, 150, 70), v.panel_fill, 4.5)
}

/// `v` with what egui's looks have below WCAG 2.1 AA put right: weak text, warnings,
/// errors and links at 4.5:1 on the panels, and the controls outlined at 3:1, so that a
/// button, a box or a slider's rail is seen against its panel.
pub fn mended(mut v: egui::Visuals) -> egui::Visuals {
    let bg = if luminance(v.panel_fill) > 0.18 {
        // Light: the darker of the panel and the window.
        if luminance(v.window_fill) < luminance(v.panel_fill) {
            v.window_fill
        } else {
            v.panel_fill
        }
    } else if luminance(v.window_fill) > luminance(v.panel_fill) {
        v.window_fill
    } else {
        v.panel_fill
    };
    let faint = over(v.faint_bg_color, bg);
    let text_bg = |c: Color32| with_contrast(with_contrast(c, bg, 4.5), faint, 4.5);
    v.weak_text_color = Some(text_bg(v.weak_text_color()));
    v.warn_fg_color = text_bg(v.warn_fg_color);
    v.error_fg_color = text_bg(v.error_fg_color);
    v.hyperlink_color = text_bg(v.hyperlink_color);
    let outline = with_contrast(v.widgets.inactive.bg_fill, bg, 3.0);
    for w in [&mut v.widgets.inactive, &mut v.widgets.hovered] {
        w.bg_stroke = egui::Stroke::new(w.bg_stroke.width.max(1.0), outline);
        // A box's or a slider rail's fill, seen on the panel.
        w.bg_fill = with_contrast(w.bg_fill, bg, 3.0);
    }
    for w in [
        &mut v.widgets.inactive,
        &mut v.widgets.hovered,
        &mut v.widgets.active,
        &mut v.widgets.open,
    ] {
        // Text on a button (its weak fill) and a check mark or a handle's ring on a box.
        let (weak, fill) = (w.weak_bg_fill, w.bg_fill);
        w.fg_stroke.color = with_contrast(with_contrast(w.fg_stroke.color, weak, 4.5), fill, 3.0);
    }
    v.selection.stroke.color = with_contrast(v.selection.stroke.color, v.selection.bg_fill, 4.5);
    let noninteractive = v.widgets.noninteractive.fg_stroke.color;
    v.widgets.noninteractive.fg_stroke.color = text_bg(noninteractive);
    v
}

/// The high-contrast look: white text on black, every control outlined in white, yellow
/// where the pointer or the focus is and for what is selected.
pub fn high_contrast_visuals() -> egui::Visuals {
    let mut v = egui::Visuals::dark();
    let (ink, ground, mark) = (
        Color32::WHITE,
        Color32::BLACK,
        Color32::from_rgb(255, 230, 0),
    );
    v.override_text_color = Some(ink);
    v.weak_text_color = Some(Color32::from_gray(215));
    v.panel_fill = ground;
    v.window_fill = ground;
    v.extreme_bg_color = ground;
    v.faint_bg_color = Color32::from_gray(28);
    v.window_stroke = egui::Stroke::new(1.5, ink);
    v.hyperlink_color = Color32::from_rgb(120, 200, 255);
    v.warn_fg_color = mark;
    v.error_fg_color = Color32::from_rgb(255, 120, 120);
    v.widgets.noninteractive.fg_stroke = egui::Stroke::new(1.5, ink);
    v.widgets.noninteractive.bg_stroke = egui::Stroke::new(1.0, Color32::from_gray(200));
    // Buttons are black (weak fill); a box's or a rail's fill is grey, 3:1 on black.
    for (w, fill, rail) in [
        (&mut v.widgets.inactive, ground, 100),
        (&mut v.widgets.hovered, Color32::from_gray(40), 120),
        (&mut v.widgets.active, Color32::from_gray(40), 120),
        (&mut v.widgets.open, Color32::from_gray(40), 120),
    ] {
        w.weak_bg_fill = fill;
        w.bg_fill = Color32::from_gray(rail);
        w.fg_stroke = egui::Stroke::new(1.5, ink);
        w.bg_stroke = egui::Stroke::new(1.5, ink);
    }
    v.widgets.hovered.bg_stroke = egui::Stroke::new(2.0, mark);
    v.widgets.active.bg_stroke = egui::Stroke::new(2.0, mark);
    // Selected toggles: white on deep blue (the selection's stroke is also a focused text
    // field's outline, which must show on black).
    v.selection.bg_fill = Color32::from_rgb(0, 70, 160);
    v.selection.stroke = egui::Stroke::new(2.0, ink);
    v
}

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
/// included. egui's monospace font (Hack, 309 KB) is left out to keep the page's wasm
/// small, and so are its icons (egui-icons: the five logos of `egui::special_emojis`,
/// which the app never shows; 3.5 KB of wasm): the app shows no code, and the text face
/// has every glyph the UI uses (the UI tests fail on a missing glyph).
pub fn fonts_with(text: egui::FontData) -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    fonts
        .font_data
        .insert("Ubuntu-Light".into(), std::sync::Arc::new(text));
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts.families.insert(family, vec!["Ubuntu-Light".into()]);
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

/// The look asked for: which visuals and how thick the lines.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Kind {
    /// egui's light or dark look (the theme preference), mended ([`mended`]).
    #[default]
    Theme,
    /// [`projector_visuals`].
    Projector,
    /// [`high_contrast_visuals`].
    HighContrast,
}

impl Kind {
    /// The look of these preferences: high contrast wins over the projector look.
    pub fn of(projector: bool, high_contrast: bool) -> Self {
        if high_contrast {
            Self::HighContrast
        } else if projector {
            Self::Projector
        } else {
            Self::Theme
        }
    }
}

/// What the look was before the projector or high-contrast look replaced it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Look {
    /// The look applied, once one is.
    kind: Option<Kind>,
    /// The theme preference to go back to when the projector or high-contrast look is
    /// turned off.
    before: Option<egui::ThemePreference>,
    /// The scale last set.
    scale: f32,
}

/// Applies the look `kind` and the scale to `ctx`, changing only what changed since
/// `look` (the theme the user had is given back when a special look is turned off).
pub fn apply_look(ctx: &egui::Context, look: &mut Look, kind: Kind, scale: f32) {
    if look.kind != Some(kind) {
        let was_special = look.kind.is_some_and(|k| k != Kind::Theme);
        if kind != Kind::Theme && !was_special {
            look.before = Some(ctx.options(|o| o.theme_preference));
        }
        ctx.set_visuals_of(egui::Theme::Dark, mended(egui::Visuals::dark()));
        ctx.set_visuals_of(egui::Theme::Light, mended(egui::Visuals::light()));
        match kind {
            Kind::Theme => {
                if let Some(before) = look.before.take() {
                    ctx.set_theme(before);
                }
            }
            Kind::Projector => {
                ctx.set_visuals_of(egui::Theme::Light, mended(projector_visuals()));
                ctx.set_theme(egui::ThemePreference::Light);
            }
            Kind::HighContrast => {
                ctx.set_visuals_of(egui::Theme::Dark, high_contrast_visuals());
                ctx.set_theme(egui::ThemePreference::Dark);
            }
        }
        look.kind = Some(kind);
    }
    let lines = if kind == Kind::Theme {
        1.0
    } else {
        PROJECTOR_LINES
    };
    ctx.data_mut(|d| d.insert_temp(line_scale_id(), lines));
    if (scale - look.scale).abs() > f32::EPSILON {
        ctx.set_zoom_factor(scale);
        look.scale = scale;
    }
}

/// Every look's visuals, named, for the contrast test: light, dark, projector, high
/// contrast.
#[cfg(test)]
pub fn every_look() -> [(&'static str, egui::Visuals); 4] {
    [
        ("light", mended(egui::Visuals::light())),
        ("dark", mended(egui::Visuals::dark())),
        ("projector", mended(projector_visuals())),
        ("high contrast", high_contrast_visuals()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contrast_is_wcags() {
        assert!((contrast(Color32::BLACK, Color32::WHITE) - 21.0).abs() < 1e-9);
        assert!((contrast(Color32::WHITE, Color32::WHITE) - 1.0).abs() < 1e-12);
        // WCAG's own example: #767676 on white is 4.54:1.
        let grey = Color32::from_gray(0x76);
        assert!((contrast(grey, Color32::WHITE) - 4.54).abs() < 0.01);
        let c = with_contrast(Color32::from_gray(180), Color32::WHITE, 4.5);
        assert!(contrast(c, Color32::WHITE) >= 4.5);
        assert!(
            luminance(c) < luminance(Color32::from_gray(180)),
            "darkened on white"
        );
    }

    /// The page's skeleton (index.html, drawn before the wasm runs) is in each look's own
    /// colours: its panel, plot ground, text, buttons, lines, chosen tab and strong text
    /// are the visuals' (so that the first frame replaces it without a change of colour).
    #[test]
    fn the_pages_skeleton_has_every_looks_colours() {
        let html = include_str!("../../index.html");
        let hex = |c: Color32| format!("#{:02x}{:02x}{:02x}", c.r(), c.g(), c.b());
        for ((name, v), class) in
            every_look()
                .into_iter()
                .zip(["light", "dark", "projector", "contrast"])
        {
            let rule = format!("#skeleton.look-{class} {{");
            let at = html
                .find(&rule)
                .unwrap_or_else(|| panic!("no {rule} in index.html"));
            let body = &html[at + rule.len()..];
            let body = &body[..body.find('}').expect("the rule ends")];
            let var = |key: &str| -> String {
                let k = format!("--{key}:");
                let i = body.find(&k).unwrap_or_else(|| panic!("{name}: no {k}")) + k.len();
                body[i..]
                    .split(';')
                    .next()
                    .unwrap_or_default()
                    .trim()
                    .to_owned()
            };
            for (key, colour) in [
                ("panel", v.panel_fill),
                ("plot", v.extreme_bg_color),
                ("ink", v.text_color()),
                ("button", v.widgets.inactive.weak_bg_fill),
                ("line", v.widgets.noninteractive.bg_stroke.color),
                ("chosen", v.selection.bg_fill),
                ("strong", v.strong_text_color()),
            ] {
                assert_eq!(var(key), hex(colour), "{name}: --{key}");
            }
        }
    }

    /// Contract (WCAG 2.1 AA): in every look, text has 4.5:1 on every background it is
    /// drawn on (panels, dialogs, plots, striped rows, buttons, the selection), the
    /// controls' outlines and the focus ring 3:1 on the panels, and every plotted line 3:1
    /// on the plots' background.
    #[test]
    fn every_look_meets_wcag_aa() {
        let mut failures = Vec::new();
        for (name, v) in every_look() {
            let mut need = |what: &str, fg: Color32, bg: Color32, ratio: f64| {
                let r = contrast(fg, bg);
                if r < ratio {
                    failures.push(format!("{name}: {what} {r:.2} < {ratio}"));
                }
            };
            let grounds = [
                ("panel", v.panel_fill),
                ("dialog", v.window_fill),
                ("plot", v.extreme_bg_color),
            ];
            for (g, bg) in grounds {
                need(&format!("text on {g}"), v.text_color(), bg, 4.5);
                need(&format!("weak text on {g}"), v.weak_text_color(), bg, 4.5);
                need(&format!("focus ring on {g}"), focus_colour(&v), bg, 3.0);
                for (i, line) in LINES.iter().enumerate() {
                    if g == "plot" || g == "panel" {
                        need(&format!("line {i} on {g}"), *line, bg, 3.0);
                    }
                }
            }
            for (what, c) in [
                ("warning", v.warn_fg_color),
                ("error", v.error_fg_color),
                ("link", v.hyperlink_color),
                ("right answer", right_colour(&v)),
            ] {
                need(&format!("{what} on panel"), c, v.panel_fill, 4.5);
            }
            need(
                "text on striped row",
                v.text_color(),
                over(v.faint_bg_color, v.panel_fill),
                4.5,
            );
            for (state, w) in [
                ("inactive", v.widgets.inactive),
                ("hovered", v.widgets.hovered),
                ("active", v.widgets.active),
            ] {
                need(
                    &format!("{state} button text"),
                    w.fg_stroke.color,
                    w.weak_bg_fill,
                    4.5,
                );
                need(
                    &format!("focus ring on {state} button"),
                    focus_colour(&v),
                    w.weak_bg_fill,
                    3.0,
                );
            }
            need(
                "control outline on panel",
                v.widgets.inactive.bg_stroke.color,
                v.panel_fill,
                3.0,
            );
            for (state, w) in [
                ("inactive", v.widgets.inactive),
                ("hovered", v.widgets.hovered),
            ] {
                need(
                    &format!("{state} box or rail on panel"),
                    w.bg_fill,
                    v.panel_fill,
                    3.0,
                );
                need(
                    &format!("{state} mark on its box"),
                    w.fg_stroke.color,
                    w.bg_fill,
                    3.0,
                );
            }
            need(
                "selected text",
                v.selection.stroke.color,
                v.selection.bg_fill,
                4.5,
            );
        }
        assert!(failures.is_empty(), "{failures:#?}");
    }

    /// The fixed line colours' luminance sits where 3:1 holds on white and on black.
    #[test]
    fn line_colours_show_on_white_and_black() {
        for c in LINES {
            let l = luminance(c);
            assert!((0.105..=0.30).contains(&l), "{c:?}: luminance {l:.3}");
        }
    }
}
