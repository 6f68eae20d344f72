//! Saving exported files: natively a file in the working folder, in the browser a
//! download; and PNG images of parts of the window.

use std::sync::Arc;

use egui::mutex::Mutex;

/// The outcome of the last export, for the status bar.
pub type Note = Arc<Mutex<Option<String>>>;

/// An image as PNG bytes (8-bit RGBA).
pub fn png_bytes(img: &egui::ColorImage) -> Result<Vec<u8>, String> {
    let [w, h] = img.size;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        let data: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
        writer.write_image_data(&data).map_err(|e| e.to_string())?;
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
        let outcome = if r.width() >= 1.0 && r.height() >= 1.0 {
            png_bytes(&img.region(&r, Some(ppp)))
                .and_then(|bytes| save_bytes(&file, &bytes, "image/png"))
                .map(|w| format!("Saved {file}: {w}"))
                .unwrap_or_else(|e| format!("PNG {file} failed: {e}"))
        } else {
            format!("PNG {file} failed: the view is not on screen")
        };
        *note.lock() = Some(outcome);
        repaint.request_repaint();
    });
}

/// Saves `contents` as `file`; returns where it went, or why it could not.
pub fn save_text(file: &str, contents: &str) -> Result<String, String> {
    save_bytes(file, contents.as_bytes(), "text/csv")
}

/// Saves `contents` as `file`; returns where it went, or why it could not.
#[cfg(not(target_arch = "wasm32"))]
pub fn save_bytes(file: &str, contents: &[u8], _mime: &str) -> Result<String, String> {
    let path = std::env::current_dir()
        .map_err(|e| e.to_string())?
        .join(file);
    std::fs::write(&path, contents).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path.display().to_string())
}

/// Saves `contents` as `file`; returns where it went, or why it could not.
#[cfg(target_arch = "wasm32")]
pub fn save_bytes(file: &str, contents: &[u8], mime: &str) -> Result<String, String> {
    use wasm_bindgen::JsCast;
    let err = |e: wasm_bindgen::JsValue| format!("{e:?}");
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(contents));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(err)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(err)?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(err)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_owned())?;
    a.set_href(&url);
    a.set_download(file);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(err)?;
    Ok("downloaded by the browser".to_owned())
}
