//! The app's text face against the font it is cut from.
//!
//! `assets/fonts/UbuntuLight-hydroservo.ttf` is egui's Ubuntu Light (epaint_default_fonts
//! 0.37) cut to the code points of `assets/fonts/ranges.txt` by `scripts/subset-font.sh`.
//! Contract: within those ranges it has every glyph the original has, each laid out to the
//! same advance and kerning, so that the app draws exactly what it drew with the whole
//! font; and it carries the renamed family the Ubuntu Font Licence asks of a modified font.
//! (Native only: the page's wasm does not carry the face, it fetches the same file.)
#![cfg(not(target_arch = "wasm32"))]

use egui::epaint::text::{FontData, FontDefinitions, Fonts, TextOptions};
use egui::{Color32, FontFamily, FontId};
use hydroservo::ui::TEXT_FONT;
use std::sync::Arc;

/// Fonts with one face, `bytes`, for every family.
fn fonts_of(bytes: &'static [u8]) -> Fonts {
    let mut defs = FontDefinitions::empty();
    defs.font_data
        .insert("face".into(), Arc::new(FontData::from_static(bytes)));
    for family in [FontFamily::Proportional, FontFamily::Monospace] {
        defs.families.insert(family, vec!["face".into()]);
    }
    Fonts::new(TextOptions::default(), defs)
}

/// The code points of `ranges.txt` (`U+XXXX-YYYY`, comma separated).
fn kept() -> Vec<char> {
    let text = include_str!("../assets/fonts/ranges.txt");
    let mut out = Vec::new();
    for range in text.split(',').map(str::trim).filter(|r| !r.is_empty()) {
        let (a, b) = range
            .trim_start_matches("U+")
            .split_once('-')
            .unwrap_or_else(|| panic!("range {range:?} is not U+XXXX-YYYY"));
        let a = u32::from_str_radix(a, 16).expect("hex start");
        let b = u32::from_str_radix(b, 16).expect("hex end");
        assert!(a <= b, "range {range:?} runs backwards");
        out.extend((a..=b).filter_map(char::from_u32));
    }
    out
}

/// The characters of `chars` that `fonts` has a glyph for.
fn covered(fonts: &mut Fonts, chars: &[char]) -> Vec<char> {
    let id = FontId::proportional(14.0);
    chars
        .iter()
        .copied()
        .filter(|&c| !c.is_control() && fonts.has_glyph(&id, c))
        .collect()
}

#[test]
fn the_cut_keeps_every_glyph_of_its_ranges() {
    let chars = kept();
    let mut original = fonts_of(epaint_default_fonts::UBUNTU_LIGHT);
    let mut cut = fonts_of(TEXT_FONT);
    let want = covered(&mut original, &chars);
    let have = covered(&mut cut, &chars);
    let lost: Vec<char> = want.iter().copied().filter(|c| !have.contains(c)).collect();
    assert!(
        lost.is_empty(),
        "the cut lost {} glyphs: {lost:?}",
        lost.len()
    );
    // Latin, Greek and Cyrillic at least: a lecturer's own words in those scripts show.
    for c in ['é', 'ß', 'ł', 'ζ', 'Ω', 'ж', 'Я', 'µ', '×', '≈', '²'] {
        assert!(have.contains(&c), "no glyph for {c:?}");
    }
    assert!(
        TEXT_FONT.len() < epaint_default_fonts::UBUNTU_LIGHT.len() * 4 / 5,
        "the cut ({} bytes) is not smaller than the original ({} bytes) by a fifth",
        TEXT_FONT.len(),
        epaint_default_fonts::UBUNTU_LIGHT.len()
    );
}

#[test]
fn the_cut_lays_text_out_as_the_original() {
    let mut original = fonts_of(epaint_default_fonts::UBUNTU_LIGHT);
    let mut cut = fonts_of(TEXT_FONT);
    let chars = covered(&mut original, &kept());
    // Every kept glyph after every letter of a line, so that kerning pairs are laid out.
    let mut text: String = chars.iter().collect();
    text.push_str(" AVATAR Tv Wa yo LT P. F, «ζ·T» x0_c = 111.5 µm, K·T > 3.0448");
    let positions = |fonts: &mut Fonts| {
        let galley = fonts.with_pixels_per_point(1.0).layout_no_wrap(
            text.clone(),
            FontId::proportional(14.0),
            Color32::WHITE,
        );
        galley
            .rows
            .iter()
            .flat_map(|r| r.glyphs.iter().map(|g| (g.chr, g.pos.x, g.advance_width)))
            .collect::<Vec<_>>()
    };
    let a = positions(&mut original);
    let b = positions(&mut cut);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x, y, "glyph laid out differently");
    }
}

#[test]
fn the_cut_is_renamed_as_the_licence_asks() {
    // The name table holds UTF-16BE strings (Windows platform records).
    let utf16 = |s: &str| -> Vec<u8> { s.encode_utf16().flat_map(u16::to_be_bytes).collect() };
    let has = |needle: &[u8]| TEXT_FONT.windows(needle.len()).any(|w| w == needle);
    assert!(has(&utf16("Ubuntu derivative hydroservo")));
    assert!(
        !has(&utf16("Ubuntu Light")),
        "the original's full name is still there"
    );
}
