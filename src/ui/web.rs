//! What the browser offers that the desktop does not: the page's address (the link it was
//! opened with, kept in step with the app), its clock, and downloads. Natively each
//! function does nothing (or says there is nothing).

/// Why the page could not have what it asked of the browser.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BrowserError {
    /// A part of the page the browser did not give (its window, document, body).
    #[error("the browser gave no {0}")]
    Missing(&'static str),
    /// A call the browser refused: what was asked, and what it threw.
    #[error("{what}: {thrown}")]
    Refused {
        /// What the page asked.
        what: &'static str,
        /// What the browser threw, in its words.
        thrown: String,
    },
    /// A file of the page answered with an HTTP status other than success.
    #[error("{url}: HTTP {status}")]
    Http {
        /// The file's address, relative to the page.
        url: String,
        /// The status.
        status: u16,
    },
}

impl BrowserError {
    /// The browser refused `what`, throwing `thrown`.
    #[cfg(target_arch = "wasm32")]
    pub fn refused(what: &'static str) -> impl Fn(wasm_bindgen::JsValue) -> Self {
        move |e| Self::Refused {
            what,
            thrown: e.as_string().unwrap_or_else(|| format!("{e:?}")),
        }
    }
}

/// The page's link: the URL fragment, or else the query (web); `None` natively or when
/// the page has neither.
pub fn page_link() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        let location = web_sys::window()?.location();
        let hash = location.hash().ok().unwrap_or_default();
        let hash = hash.trim_start_matches('#');
        if !hash.is_empty() {
            return Some(hash.to_owned());
        }
        let search = location.search().ok().unwrap_or_default();
        let search = search.trim_start_matches('?');
        if !search.is_empty() {
            return Some(search.to_owned());
        }
        None
    }
    #[cfg(not(target_arch = "wasm32"))]
    None
}

/// Whether the system asks for what the media `query` names (`(prefers-contrast: more)`,
/// `(prefers-reduced-motion: reduce)`…): the browser's `matchMedia` (web); natively no.
pub fn prefers(query: &str) -> bool {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()
            .and_then(|w| w.match_media(query).ok().flatten())
            .is_some_and(|m| m.matches())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = query;
        false
    }
}

/// Removes the page's skeleton (index.html's frame, drawn before the wasm ran) once the
/// app's first frame has been painted over it (web; natively nothing).
pub fn remove_skeleton() {
    #[cfg(target_arch = "wasm32")]
    if let Some(skeleton) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("skeleton"))
    {
        skeleton.remove();
    }
}

/// Writes the link into the address bar without adding a history entry (web; natively
/// nothing).
pub fn set_page_link(link: &str) {
    #[cfg(target_arch = "wasm32")]
    {
        let Some(window) = web_sys::window() else {
            return;
        };
        let Ok(history) = window.history() else {
            return;
        };
        let path = window.location().pathname().unwrap_or_default();
        let url = format!("{path}#{link}");
        if history
            .replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(&url))
            .is_err()
        {
            log::warn!("could not update the address bar with the scenario link");
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    let _ = link;
}

/// Least time between two writes of the address bar (ms). Chrome ignores
/// `history.replaceState` beyond 200 calls in 10 s, and each call costs the frame up to a
/// few ms, so a slider held by the keyboard must not write on every change.
pub const LINK_INTERVAL_MS: f64 = 100.0;

/// When the address bar is to follow the app's link: not while a drag goes on (its end
/// writes the link it left), and at most once per [`LINK_INTERVAL_MS`]; a link held back
/// is written once the interval has passed.
#[derive(Debug, Clone, Default)]
pub struct LinkWriter {
    /// The link last written.
    written: String,
    /// When it was written (ms).
    at: Option<f64>,
}

/// What to do with the address bar this frame.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkWrite {
    /// Nothing: it shows the link, or a drag is on.
    Nothing,
    /// Write this link now.
    Now(String),
    /// Not yet: ask for a frame in this many ms.
    After(f64),
}

impl LinkWriter {
    /// What to do at `now` (ms) with `link`, the app's link this frame, while `dragging`
    /// or not. A `Now` is taken as written.
    pub fn next(&mut self, link: String, now: f64, dragging: bool) -> LinkWrite {
        if link == self.written || dragging {
            return LinkWrite::Nothing;
        }
        match self.at {
            Some(at) if now - at < LINK_INTERVAL_MS && now >= at => {
                LinkWrite::After(LINK_INTERVAL_MS - (now - at))
            }
            _ => {
                self.written.clone_from(&link);
                self.at = Some(now);
                LinkWrite::Now(link)
            }
        }
    }
}

/// Milliseconds since the page's navigation started (web), `None` natively.
pub fn now_ms() -> Option<f64> {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()?.performance().map(|p| p.now())
    }
    #[cfg(not(target_arch = "wasm32"))]
    None
}

/// Offers `contents` to the browser as a download named `file` of type `mime`.
#[cfg(target_arch = "wasm32")]
pub fn download(file: &str, contents: &[u8], mime: &str) -> Result<(), BrowserError> {
    use wasm_bindgen::JsCast;
    let refused = BrowserError::refused;
    let window = web_sys::window().ok_or(BrowserError::Missing("window"))?;
    let document = window.document().ok_or(BrowserError::Missing("document"))?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(contents));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options)
        .map_err(refused("a blob of the file"))?;
    let url =
        web_sys::Url::create_object_url_with_blob(&blob).map_err(refused("the blob's address"))?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(refused("a link"))?
        .dyn_into()
        .map_err(|e| refused("a link")(e.into()))?;
    a.set_href(&url);
    a.set_download(file);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(refused("the blob's address freed"))?;
    Ok(())
}

/// The page's address with `link` as its fragment (web); natively just `#link`, the part
/// a published page's address takes.
pub fn page_url(link: &str) -> String {
    #[cfg(target_arch = "wasm32")]
    {
        if let Some(window) = web_sys::window() {
            let l = window.location();
            let origin = l.origin().unwrap_or_default();
            let path = l.pathname().unwrap_or_default();
            return format!("{origin}{path}#{link}");
        }
    }
    format!("#{link}")
}

/// Whether the page is shown full screen (web; natively the viewport says, see
/// [`toggle_fullscreen`]).
#[cfg(target_arch = "wasm32")]
fn page_fullscreen() -> bool {
    web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.fullscreen_element())
        .is_some()
}

/// Full screen on or off: the browser's Fullscreen API (it must follow a click or a key
/// press), natively the window's viewport command.
pub fn toggle_fullscreen(ctx: &egui::Context) {
    #[cfg(target_arch = "wasm32")]
    {
        let _ = ctx;
        let Some(document) = web_sys::window().and_then(|w| w.document()) else {
            return;
        };
        if page_fullscreen() {
            document.exit_fullscreen();
        } else if let Some(root) = document.document_element()
            && root.request_fullscreen().is_err()
        {
            log::warn!("the browser refused full screen");
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let full = ctx.input(|i| i.viewport().fullscreen.unwrap_or(false));
        ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(!full));
    }
}

/// Opens the browser's file chooser for one file matching `accept` (an `accept`
/// attribute: extensions and MIME types); once the user has chosen one and the browser has
/// read it, calls `done` with its name and bytes (a file too large for `kind` unread,
/// refused). Nothing happens if the user cancels.
#[cfg(target_arch = "wasm32")]
pub fn choose_file(
    accept: &str,
    kind: crate::session::file::FileKind,
    done: impl FnOnce(String, Result<Vec<u8>, crate::session::file::ReadError>) + 'static,
) {
    use crate::session::file::ReadError;
    use wasm_bindgen::JsCast as _;
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let Some(input) = doc
        .create_element("input")
        .ok()
        .and_then(|e| e.dyn_into::<web_sys::HtmlInputElement>().ok())
    else {
        return;
    };
    input.set_type("file");
    input.set_accept(accept);
    let chosen = input.clone();
    // Called once, when a file is chosen; a cancelled chooser never calls it.
    let on_change = wasm_bindgen::closure::Closure::once_into_js(move || {
        let Some(file) = chosen.files().and_then(|l| l.get(0)) else {
            return;
        };
        let name = file.name();
        // A file too large for its kind is not read (see FileKind::max_bytes).
        if let Err(e) = kind.check_size(file.size() as u64) {
            done(name, Err(e));
            return;
        }
        wasm_bindgen_futures::spawn_local(async move {
            let bytes = wasm_bindgen_futures::JsFuture::from(file.array_buffer())
                .await
                .map(|buf| js_sys::Uint8Array::new(&buf).to_vec())
                .map_err(|e| ReadError::Unreadable(format!("{e:?}")));
            done(name, bytes);
        });
    });
    input.set_onchange(Some(on_change.unchecked_ref()));
    input.click();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the first link is written at once; a change within the interval waits
    /// for its end; nothing is written during a drag, and its last link right after; an
    /// unchanged link is never written again; a clock that went back writes.
    #[test]
    fn the_address_bar_is_written_at_a_bounded_rate() {
        let mut w = LinkWriter::default();
        let link = |s: &str| s.to_owned();
        assert_eq!(w.next(link("a"), 1000.0, false), LinkWrite::Now(link("a")));
        assert_eq!(w.next(link("a"), 1001.0, false), LinkWrite::Nothing);
        assert_eq!(w.next(link("b"), 1040.0, false), LinkWrite::After(60.0));
        assert_eq!(w.next(link("b"), 1100.0, false), LinkWrite::Now(link("b")));
        for (i, l) in ["c", "d", "e"].into_iter().enumerate() {
            let now = 1300.0 + 200.0 * i as f64;
            assert_eq!(
                w.next(link(l), now, true),
                LinkWrite::Nothing,
                "dragging {l}"
            );
        }
        assert_eq!(w.next(link("e"), 1800.0, false), LinkWrite::Now(link("e")));
        assert_eq!(w.next(link("f"), 10.0, false), LinkWrite::Now(link("f")));
    }
}
