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
        // eframe's runner installs its panic hook (the console, the runner stopped); the
        // app's crash notice goes after it.
        let runner = eframe::WebRunner::new();
        hydroservo::ui::install_crash_notice();
        let result = runner
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(|cc| Ok(Box::new(hydroservo::App::new(cc)))),
            )
            .await;
        if let Some(loading) = document.get_element_by_id("loading_text") {
            match result {
                Ok(()) => loading.remove(),
                Err(e) => {
                    loading.set_inner_html(
                        "<p>The app has crashed. See the developer console for details.</p>",
                    );
                    log::error!("hydroservo failed to start: {e:?}");
                }
            }
        }
    });
}
