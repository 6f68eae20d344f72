//! The app's entry points: a desktop window natively, the page's canvas on the web.

#![cfg_attr(not(debug_assertions), windows_subsystem = "windows")]

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("hydroservo")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([360.0, 400.0]),
        ..Default::default()
    };
    hydroservo::ui::install_crash_notice();
    eframe::run_native(
        "hydroservo",
        options,
        Box::new(|cc| Ok(Box::new(hydroservo::App::new(cc)))),
    )
}

#[cfg(target_arch = "wasm32")]
fn main() {
    use eframe::wasm_bindgen::JsCast as _;

    eframe::WebLogger::init(log::LevelFilter::Info).ok();
    wasm_bindgen_futures::spawn_local(async {
        let Some(document) = web_sys::window().and_then(|w| w.document()) else {
            log::error!("hydroservo: no document to start in");
            return;
        };
        let Some(canvas) = document
            .get_element_by_id("the_canvas_id")
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        else {
            log::error!("hydroservo: the page has no canvas #the_canvas_id");
            return;
        };
        // The text face is a file beside the page (index.html preloads it while the wasm
        // loads), not in the wasm.
        let font = match fetch_bytes(hydroservo::ui::TEXT_FONT_FILE).await {
            Ok(bytes) => bytes,
            Err(why) => {
                log::error!("hydroservo could not load its font: {why}");
                if let Some(loading) = document.get_element_by_id("loading_text") {
                    loading.set_text_content(Some(&format!(
                        "hydroservo could not load its font ({why}). Check the connection \
                         and reload the page."
                    )));
                }
                return;
            }
        };
        let fonts = hydroservo::ui::fonts_with(egui::FontData::from_owned(font));
        single_sampled_webgl2(&canvas);
        // eframe's runner installs its panic hook (the console, the runner stopped); the
        // app's crash notice goes after it.
        let runner = eframe::WebRunner::new();
        hydroservo::ui::install_crash_notice();
        let result = runner
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(|cc| Ok(Box::new(hydroservo::App::with_fonts(cc, fonts)))),
            )
            .await;
        // Started: the skeleton goes when the first frame is painted over it (the test
        // hook's telemetry); a failure is said in its status line.
        if let (Err(e), Some(loading)) = (result, document.get_element_by_id("loading_text")) {
            loading.set_text_content(Some(
                "hydroservo could not start (no WebGL in this browser?). See the developer \
                 console for details.",
            ));
            log::error!("hydroservo failed to start: {e:?}");
        }
    });
}

/// Makes the canvas's WebGL2 context before eframe asks for it, without multisampling and
/// without a depth buffer: eframe asks with WebGL's defaults (4x MSAA and a depth buffer),
/// and a canvas gives every later request the context its first one made. egui smooths its
/// own edges (the tessellator's feathering) and draws no 3D; natively eframe's default is
/// no multisampling either, so the page now draws what the desktop app and its snapshots
/// draw. Measured in headless Chromium on software GL (SwiftShader, 2 cores): the live
/// page's frame rate 3.5-4.4 -> 8.8-11.7 frames per second, the first frame painted about
/// 250 ms sooner. Where WebGL2 is missing, eframe falls back to WebGL1 as before.
#[cfg(target_arch = "wasm32")]
fn single_sampled_webgl2(canvas: &web_sys::HtmlCanvasElement) {
    let options = js_sys::Object::new();
    for (key, value) in [("antialias", false), ("depth", false)] {
        // Setting a plain object's property does not fail.
        let _ = js_sys::Reflect::set(&options, &key.into(), &value.into());
    }
    if let Err(e) = canvas.get_context_with_context_options("webgl2", &options) {
        log::warn!("hydroservo: no single-sampled WebGL2 context ({e:?}); eframe's own");
    }
}

/// The bytes of the file at `url` (relative to the page), or why not in words.
#[cfg(target_arch = "wasm32")]
async fn fetch_bytes(url: &str) -> Result<Vec<u8>, hydroservo::ui::BrowserError> {
    use eframe::wasm_bindgen::JsCast as _;
    use hydroservo::ui::BrowserError;
    use wasm_bindgen_futures::JsFuture;
    let refused = BrowserError::refused;
    let window = web_sys::window().ok_or(BrowserError::Missing("window"))?;
    let response: web_sys::Response = JsFuture::from(window.fetch_with_str(url))
        .await
        .map_err(refused("the fetch"))?
        .dyn_into()
        .map_err(refused("the fetch's response"))?;
    if !response.ok() {
        return Err(BrowserError::Http {
            url: url.to_owned(),
            status: response.status(),
        });
    }
    let buffer = JsFuture::from(
        response
            .array_buffer()
            .map_err(refused("the file's bytes"))?,
    )
    .await
    .map_err(refused("the file's bytes"))?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}
