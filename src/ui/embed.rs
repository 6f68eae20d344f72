//! The page's side of the message API of an embedded page ([`crate::session::embed`]
//! says the messages): a listener that keeps the messages that arrive until the next
//! frame reads them, and the posting of replies and events to the parent page. Natively
//! there is no parent: nothing arrives and nothing is posted.

#[cfg(target_arch = "wasm32")]
mod page {
    /// Most messages kept between two frames (a parent that floods the page loses the
    /// rest).
    const INBOX_LIMIT: usize = 64;

    use std::cell::RefCell;
    use std::collections::VecDeque;

    use wasm_bindgen::JsCast as _;
    use wasm_bindgen::prelude::Closure;

    thread_local! {
        static INBOX: RefCell<VecDeque<String>> = const { RefCell::new(VecDeque::new()) };
    }

    /// Listens to the window's messages; each one wakes `ctx` for a frame.
    pub fn listen(ctx: &egui::Context) {
        let Some(window) = web_sys::window() else {
            return;
        };
        let ctx = ctx.clone();
        let on_message =
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
                let data = e.data();
                let text = data.as_string().or_else(|| {
                    js_sys::JSON::stringify(&data)
                        .ok()
                        .and_then(|s| s.as_string())
                });
                if let Some(text) = text {
                    INBOX.with(|q| {
                        let mut q = q.borrow_mut();
                        if q.len() < INBOX_LIMIT {
                            q.push_back(text);
                        }
                    });
                    ctx.request_repaint();
                }
            });
        if window
            .add_event_listener_with_callback("message", on_message.as_ref().unchecked_ref())
            .is_err()
        {
            log::warn!("could not listen to the parent page's messages");
        }
        // The listener lives as long as the page.
        on_message.forget();
    }

    /// The messages that arrived since the last call, oldest first.
    pub fn take() -> Vec<String> {
        INBOX.with(|q| q.borrow_mut().drain(..).collect())
    }

    /// Posts `message` (JSON text) to the parent page as an object, if the page is in a
    /// frame.
    pub fn post(message: &str) {
        let Some(window) = web_sys::window() else {
            return;
        };
        let Ok(Some(parent)) = window.parent() else {
            return;
        };
        if parent == window {
            return;
        }
        let Ok(value) = js_sys::JSON::parse(message) else {
            return;
        };
        if parent.post_message(&value, "*").is_err() {
            log::warn!("could not post a message to the parent page");
        }
    }
}

#[cfg(target_arch = "wasm32")]
pub use page::{listen, post, take};

/// Natively no message arrives.
#[cfg(not(target_arch = "wasm32"))]
pub fn take() -> Vec<String> {
    Vec::new()
}

/// Natively there is no parent page to post to.
#[cfg(not(target_arch = "wasm32"))]
pub fn post(message: &str) {
    let _ = message;
}
