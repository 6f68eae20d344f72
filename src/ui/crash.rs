//! What is left when the app panics: in the page, a notice over the frozen canvas that says
//! what happened in words, the link of the scenario that was open (to reopen or report
//! it) and a reload button; natively, the same link on standard error. The settings and
//! the lecturer's scenes are saved as they change ([`Autosave`]), so a reload restores
//! them.
//!
//! A test-only trigger ([`request_panic`], the page's `hydroservo.panicForTest()`) makes
//! the next frame panic, as a bug in it would. The page honours it only when served from
//! the loopback address (the browser tests' server), so a published page ignores it.

use std::cell::{Cell, RefCell};

thread_local! {
    /// The link of the scenario shown, as of the last frame.
    static LINK: RefCell<String> = const { RefCell::new(String::new()) };
    /// Set by [`request_panic`], taken by [`panic_if_requested`] (per thread: the app's
    /// frames run on the thread that asks, and tests side by side do not meet).
    static PANIC_REQUESTED: Cell<bool> = const { Cell::new(false) };
}

/// Keeps `link` (the scenario shown) for the notice a panic would show.
pub fn remember_link(link: &str) {
    LINK.with(|l| {
        if let Ok(mut l) = l.try_borrow_mut()
            && *l != link
        {
            l.clear();
            l.push_str(link);
        }
    });
}

/// The link last remembered (empty if none, or if a panic struck while it was written).
fn last_link() -> String {
    LINK.with(|l| l.try_borrow().map(|l| l.clone()).unwrap_or_default())
}

/// Asks the next frame to panic (tests of the crash notice).
// Natively the page's test hook and notice are not built (only their unit tests use
// them there).
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub fn request_panic() {
    PANIC_REQUESTED.set(true);
}

/// Panics if [`request_panic`] asked for it: called once a frame.
pub fn panic_if_requested() {
    assert!(
        !PANIC_REQUESTED.replace(false),
        "a panic requested by the test hook (hydroservo.panicForTest)"
    );
}

/// Installs the panic hook, after the one already installed (eframe's, which logs the
/// panic to the console and stops the page's runner), which it calls first.
pub fn install() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        previous(info);
        let link = last_link();
        #[cfg(target_arch = "wasm32")]
        show(&info.to_string(), &link);
        #[cfg(not(target_arch = "wasm32"))]
        eprintln!("hydroservo stopped. The scenario that was open: #{link}");
    }));
}

/// The text of `s` made safe in HTML (text and attribute values).
// Natively the page's test hook and notice are not built (only their unit tests use
// them there).
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The notice's HTML: what happened, the panic's `message`, the scenario's `url`, and the
/// reload button (the element ids are what the browser test reads).
// Natively the page's test hook and notice are not built (only their unit tests use
// them there).
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub fn notice_html(message: &str, url: &str) -> String {
    let (message, url) = (escape(message), escape(url));
    format!(
        "<div style=\"max-width:46em\">\
         <h2 id=\"crash_title\">hydroservo stopped: an internal error</h2>\
         <p>The simulation and its drawing stopped after an error in the program, not in \
         anything you did. Your settings and lecture scenes are saved in this browser: \
         reload the page to go on where you were.</p>\
         <p><button id=\"crash_reload\" type=\"button\" \
         style=\"font-size:1.1em;padding:0.4em 1.2em\">Reload the page</button></p>\
         <p>The scenario that was open (reopen it, or send it with a report):<br>\
         <a id=\"crash_link\" href=\"{url}\" \
         style=\"color:#9cd3ff;word-break:break-all\">{url}</a></p>\
         <details><summary>What the program said</summary>\
         <pre id=\"crash_message\" style=\"white-space:pre-wrap\">{message}</pre>\
         </details></div>"
    )
}

/// Shows the notice over the canvas (once), the address bar set to the scenario's link
/// so that the reload reopens it.
#[cfg(target_arch = "wasm32")]
fn show(message: &str, link: &str) {
    use wasm_bindgen::JsCast as _;
    let Some(document) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    if document.get_element_by_id("crash").is_some() {
        return;
    }
    super::web::set_page_link(link);
    let url = super::web::page_url(link);
    let Ok(div) = document.create_element("div") else {
        return;
    };
    div.set_id("crash");
    div.set_attribute("role", "alertdialog").ok();
    div.set_attribute("aria-labelledby", "crash_title").ok();
    div.set_attribute(
        "style",
        "position:fixed;inset:0;z-index:10;overflow:auto;padding:2em;\
         background:rgba(20,20,20,0.92);color:#f4f4f4;font:16px/1.5 sans-serif;",
    )
    .ok();
    div.set_inner_html(&notice_html(message, &url));
    if let Some(body) = document.body() {
        body.append_child(&div).ok();
    }
    let reload = wasm_bindgen::closure::Closure::<dyn FnMut()>::new(|| {
        if let Some(w) = web_sys::window() {
            w.location().reload().ok();
        }
    });
    if let Some(button) = document.get_element_by_id("crash_reload") {
        button
            .add_event_listener_with_callback("click", reload.as_ref().unchecked_ref())
            .ok();
        if let Ok(b) = button.dyn_into::<web_sys::HtmlElement>() {
            b.focus().ok();
        }
    }
    reload.forget();
}

/// Whether the page is served from the loopback address (the browser tests' server), the
/// only place where the test hook may ask for a panic.
#[cfg(target_arch = "wasm32")]
pub fn served_locally() -> bool {
    web_sys::window()
        .and_then(|w| w.location().hostname().ok())
        .is_some_and(|h| h == "127.0.0.1" || h == "localhost" || h == "[::1]")
}

/// The settings and scenes saved as they change: at most every [`AUTOSAVE_S`] seconds of
/// the app's clock, never during a drag, and only when their text differs from the text
/// last saved.
#[derive(Debug, Default)]
pub struct Autosave {
    saved: String,
    checked_at: Option<f64>,
}

/// Least time between two looks at what to save (s).
pub const AUTOSAVE_S: f64 = 0.5;

impl Autosave {
    /// At `now` (s), what to write, if anything: `text` (called only when it is time to
    /// look) when it differs from what was saved. A returned text is taken as saved.
    pub fn due(
        &mut self,
        now: f64,
        dragging: bool,
        text: impl FnOnce() -> Option<String>,
    ) -> Option<String> {
        if dragging
            || self
                .checked_at
                .is_some_and(|t| now - t < AUTOSAVE_S && now >= t)
        {
            return None;
        }
        self.checked_at = Some(now);
        let text = text()?;
        if text == self.saved {
            return None;
        }
        self.saved.clone_from(&text);
        Some(text)
    }

    /// Takes `text` as saved (what was read at the start, or saved at exit).
    pub fn saved(&mut self, text: String) {
        self.saved = text;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: the notice carries the message and the link as text, whatever they hold
    /// (markup in a panic message or a link is shown, not obeyed).
    #[test]
    fn the_notice_escapes_what_it_quotes() {
        let html = notice_html(
            "index out of bounds: <script>alert(1)</script> & \"x\"",
            "http://127.0.0.1/#order=3&x0=1e-4\"><b>",
        );
        assert!(!html.contains("<script>"), "{html}");
        assert!(!html.contains("\"><b>"), "{html}");
        assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt; &amp; &quot;x&quot;"));
        assert!(html.contains("href=\"http://127.0.0.1/#order=3&amp;x0=1e-4&quot;&gt;&lt;b&gt;\""));
        assert!(html.contains("id=\"crash_reload\"") && html.contains("id=\"crash_link\""));
    }

    /// Contract: the text is saved when it changes, not during a drag, not more often than
    /// every AUTOSAVE_S, and not again when it has not changed.
    #[test]
    fn autosave_writes_changes_at_a_bounded_rate() {
        let mut a = Autosave::default();
        a.saved("{\"x0\":1}".to_owned());
        let text = |s: &str| Some(s.to_owned());
        assert_eq!(a.due(0.0, false, || text("{\"x0\":1}")), None, "unchanged");
        assert_eq!(a.due(0.1, false, || text("{\"x0\":2}")), None, "too soon");
        assert_eq!(a.due(0.7, true, || text("{\"x0\":2}")), None, "dragging");
        assert_eq!(a.due(0.7, false, || text("{\"x0\":2}")), text("{\"x0\":2}"));
        assert_eq!(
            a.due(1.3, false, || text("{\"x0\":2}")),
            None,
            "saved already"
        );
        assert_eq!(a.due(1.9, false, || None), None, "nothing to save");
        assert_eq!(a.due(2.5, false, || text("{\"x0\":3}")), text("{\"x0\":3}"));
    }

    /// Contract: a requested panic strikes once, at the next call.
    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn a_requested_panic_strikes_once() {
        panic_if_requested();
        request_panic();
        assert!(std::panic::catch_unwind(panic_if_requested).is_err());
        panic_if_requested();
    }
}
