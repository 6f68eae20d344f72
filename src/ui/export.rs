//! Saving exported files (natively a file in the working folder, in the browser a
//! download) and PNG images of parts of the window. Every export reports its outcome in
//! one place, the status bar's [`Note`].

use std::sync::Arc;

use egui::mutex::Mutex;

use crate::session::table::Table;

/// The outcome of the last export, for the status bar. Shared, since a PNG's outcome is
/// known only when the frame has been read back.
pub type Note = Arc<Mutex<Option<String>>>;

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The image could not be encoded.
    #[error("could not encode the PNG: {0}")]
    Encode(#[from] png::EncodingError),
    /// The image is larger than PNG allows.
    #[error("the image is too large ({0}×{1} pixels)")]
    TooLarge(usize, usize),
    /// The working folder is unknown.
    #[error("no working folder: {0}")]
    NoFolder(std::io::Error),
    /// The file could not be written.
    #[error("{path}: {source}")]
    Write {
        /// Where it was to go.
        path: String,
        /// Why it could not.
        source: std::io::Error,
    },
    /// The browser refused the download.
    #[error("the browser refused the download: {0}")]
    Browser(super::web::BrowserError),
    /// The part of the window to save is not on screen.
    #[error("the view is not on screen")]
    OffScreen,
}

/// An image as PNG bytes (8-bit RGBA).
pub fn png_bytes(img: &egui::ColorImage) -> Result<Vec<u8>, ExportError> {
    let [w, h] = img.size;
    let too_large = || ExportError::TooLarge(w, h);
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(
            &mut out,
            u32::try_from(w).map_err(|_| too_large())?,
            u32::try_from(h).map_err(|_| too_large())?,
        );
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        let data: Vec<u8> = img
            .pixels
            .iter()
            .flat_map(egui::Color32::to_array)
            .collect();
        writer.write_image_data(&data)?;
    }
    Ok(out)
}

/// Asks for a screenshot of the window and saves the part in `rect` as a PNG `file`;
/// the outcome goes to `note` when the frame has been read back.
pub fn request_png(ctx: &egui::Context, rect: egui::Rect, file: String, note: Note) {
    let ppp = ctx.pixels_per_point();
    let repaint = ctx.clone();
    ctx.request_screenshot(move |img| {
        let size = egui::vec2(img.size[0] as f32, img.size[1] as f32) / ppp;
        let r = rect.intersect(egui::Rect::from_min_size(egui::Pos2::ZERO, size));
        let saved = if r.width() >= 1.0 && r.height() >= 1.0 {
            png_bytes(&img.region(&r, Some(ppp)))
                .and_then(|bytes| save_bytes(&file, &bytes, "image/png"))
        } else {
            Err(ExportError::OffScreen)
        };
        *note.lock() = Some(outcome(&file, saved));
        repaint.request_repaint();
    });
}

/// Saves a table as CSV `file` and reports the outcome in `note`.
pub fn save_table(note: &Note, file: &str, table: &Table) {
    let saved = save_bytes(file, table.to_csv().as_bytes(), "text/csv");
    *note.lock() = Some(outcome(file, saved));
}

/// The outcome of saving `file`, in words.
fn outcome(file: &str, saved: Result<String, ExportError>) -> String {
    match saved {
        Ok(place) => format!("Saved {file}: {place}"),
        Err(e) => format!("{file} failed: {e}"),
    }
}

/// Saves `contents` as `file`; returns where it went.
#[cfg(not(target_arch = "wasm32"))]
pub fn save_bytes(file: &str, contents: &[u8], _mime: &str) -> Result<String, ExportError> {
    let path = std::env::current_dir()
        .map_err(ExportError::NoFolder)?
        .join(file);
    std::fs::write(&path, contents).map_err(|source| ExportError::Write {
        path: path.display().to_string(),
        source,
    })?;
    Ok(path.display().to_string())
}

/// Saves `contents` as `file`; returns where it went.
#[cfg(target_arch = "wasm32")]
pub fn save_bytes(file: &str, contents: &[u8], mime: &str) -> Result<String, ExportError> {
    super::web::download(file, contents, mime).map_err(ExportError::Browser)?;
    Ok("downloaded by the browser".to_owned())
}
