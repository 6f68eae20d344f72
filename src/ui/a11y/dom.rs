//! The accessibility layer in the page (web only): an egui plugin that mirrors egui's
//! AccessKit tree into transparent DOM elements over the canvas ([`super::Mirror`]) and
//! turns what a screen reader or the keyboard does to them into AccessKit action requests.
//!
//! The layer is `#a11y_layer` (index.html puts it before the canvas, so that Tab from the
//! page's start reaches the controls first; it is made if the page lacks it). Its elements
//! take no pointer events (the mouse and touch go to the canvas as before) and are not
//! drawn (egui draws the focus). Events are listened to once, on the layer: `focusin`
//! focuses the widget in egui, `click` (a screen reader's activation) clicks it,
//! `keydown` steps sliders and clicks buttons ([`super::key_actions`]) or gives the 3D
//! view its keys ([`super::forwarded_key`]), `change` sets a
//! text field's value. When egui moves the focus while it is in the layer, the layer's
//! focus follows.

use std::cell::RefCell;
use std::collections::{HashMap, VecDeque};

use egui::accesskit::{Action, ActionData, ActionRequest, NodeId};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::closure::Closure;

use super::{Change, Element, Mirror};
use crate::ui::BrowserError;

/// How many frames' costs are kept (the test hook's window; its own ring here, since the
/// hook reads this module and `tests/layout.rs` forbids the import circle back).
const COSTS: usize = 120;

/// The layer's state: its elements and the mirror of the tree they show.
struct Dom {
    document: web_sys::Document,
    layer: web_sys::HtmlElement,
    elements: HashMap<NodeId, (web_sys::Element, Element)>,
    mirror: Mirror,
    /// What applying each of the last updates cost (ms).
    costs: VecDeque<f64>,
    /// egui's context, to ask for a frame when the layer has requests.
    ctx: egui::Context,
}

thread_local! {
    static DOM: RefCell<Option<Dom>> = const { RefCell::new(None) };
    static REQUESTS: RefCell<Vec<egui::Event>> = const { RefCell::new(Vec::new()) };
}

/// The egui plugin of the layer; add it once (`Context::add_plugin`).
pub struct Layer;

impl egui::Plugin for Layer {
    fn debug_name(&self) -> &'static str {
        "hydroservo accessibility layer"
    }

    fn setup(&mut self, ctx: &egui::Context) {
        ctx.enable_accesskit();
        match Dom::new(ctx.clone()) {
            Ok(dom) => DOM.with_borrow_mut(|d| *d = Some(dom)),
            Err(e) => log::warn!("hydroservo: no accessibility layer: {e}"),
        }
    }

    fn input_hook(&mut self, _ctx: &egui::Context, input: &mut egui::RawInput) {
        REQUESTS.with_borrow_mut(|r| input.events.append(r));
        // The keyboard focus is in the layer: the page has it, in the app's own tree
        // (eframe counts only its canvas), so egui's focused widget has it too (a widget
        // that takes keys itself, the 3D view, asks `has_focus`).
        if !input.focused && focus_in_layer() {
            input.focused = true;
        }
    }

    fn output_hook(&mut self, ctx: &egui::Context, output: &mut egui::FullOutput) {
        let Some(update) = output.platform_output.accesskit_update.take() else {
            return;
        };
        let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio()) as f32;
        let css_per_point = output.pixels_per_point / dpr.max(1e-3);
        name_text_agent();
        // Tab on the canvas moved egui's focus: the page's focus follows it into the layer,
        // from where the browser's Tab order (the tree's) goes on.
        let tabbed = ctx.input(|i| i.key_pressed(egui::Key::Tab));
        let start = super::super::web::now_ms();
        let focus = DOM.with_borrow_mut(|d| {
            let dom = d.as_mut()?;
            let root = update.tree.map(|t| t.root);
            let changes = dom
                .mirror
                .apply(update.nodes, root, update.focus, css_per_point);
            dom.change(changes, tabbed)
        });
        // Focusing an element runs the layer's focusin listener, which reads the layer:
        // after its borrow has ended.
        if let Some(el) = focus {
            el.focus().ok();
        }
        DOM.with_borrow_mut(|d| {
            if let Some(dom) = d
                && let Some(ms) = start.zip(super::super::web::now_ms()).map(|(a, b)| b - a)
            {
                if dom.costs.len() == COSTS {
                    dom.costs.pop_front();
                }
                dom.costs.push_back(ms);
            }
        });
    }
}

/// Names eframe's text agent (the hidden input that takes typing into egui's text
/// fields), which eframe leaves unnamed, once it exists.
fn name_text_agent() {
    thread_local! {
        static NAMED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }
    if NAMED.get() {
        return;
    }
    let agent = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| {
            d.query_selector("input[autocapitalize]:not([id^='a11y-'])")
                .ok()
        })
        .flatten();
    if let Some(agent) = agent {
        agent.set_attribute("aria-label", "Text entry").ok();
        NAMED.set(true);
    }
}

/// Says `text` in the page's polite live region (`#a11y_status`, made in the layer).
pub fn announce(text: &str) {
    let Some(document) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let status = document.get_element_by_id("a11y_status").or_else(|| {
        let layer = document.get_element_by_id("a11y_layer")?;
        let s = document.create_element("div").ok()?;
        s.set_id("a11y_status");
        s.set_attribute("role", "status").ok()?;
        s.set_attribute("aria-live", "polite").ok()?;
        layer.prepend_with_node_1(&s).ok()?;
        Some(s)
    });
    if let Some(status) = status {
        status.set_text_content(Some(text));
    }
}

/// The layer's figures for the test hook: the nodes it shows and what its last updates
/// cost (ms), oldest first.
pub fn figures() -> Option<(usize, Vec<f64>)> {
    DOM.with_borrow(|d| {
        d.as_ref()
            .map(|dom| (dom.mirror.nodes_held(), dom.costs.iter().copied().collect()))
    })
}

/// Asks egui for `requests` in its next input, and for a frame to take them.
fn request(requests: Vec<ActionRequest>) {
    events(
        requests
            .into_iter()
            .map(egui::Event::AccessKitActionRequest)
            .collect(),
    );
}

/// Whether the page's keyboard focus is on an element of the layer.
fn focus_in_layer() -> bool {
    web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.active_element())
        .is_some_and(|el| el.id().starts_with("a11y-"))
}

/// Gives egui a key pressed on an element whose widget takes keys itself (the 3D view).
fn forward_key(key: egui::Key, shift: bool) {
    let modifiers = egui::Modifiers {
        shift,
        ..egui::Modifiers::NONE
    };
    let event = |pressed| egui::Event::Key {
        key,
        physical_key: None,
        pressed,
        repeat: false,
        modifiers,
    };
    events(vec![event(true), event(false)]);
}

fn events(events: Vec<egui::Event>) {
    if events.is_empty() {
        return;
    }
    REQUESTS.with_borrow_mut(|r| r.extend(events));
    DOM.with_borrow(|d| {
        if let Some(dom) = d {
            dom.ctx.request_repaint();
        }
    });
}

/// The node whose element is `target` (or holds it), with its id.
fn node_of(target: Option<web_sys::EventTarget>) -> Option<(NodeId, web_sys::Element)> {
    let mut el = target?.dyn_into::<web_sys::Element>().ok()?;
    loop {
        if let Some(n) = el.id().strip_prefix("a11y-").and_then(|n| n.parse().ok()) {
            return Some((NodeId(n), el));
        }
        el = el.parent_element()?;
    }
}

fn one(id: NodeId, action: Action, data: Option<ActionData>) -> Vec<ActionRequest> {
    vec![super::action_request(id, action, data)]
}

/// Whether the node supports `action`.
fn supports(id: NodeId, action: Action) -> bool {
    DOM.with_borrow(|d| {
        d.as_ref()
            .and_then(|dom| dom.mirror.node(id))
            .is_some_and(|n| n.supports_action(action))
    })
}

impl Dom {
    fn new(ctx: egui::Context) -> Result<Self, BrowserError> {
        let refused = BrowserError::refused;
        let document = web_sys::window()
            .and_then(|w| w.document())
            .ok_or(BrowserError::Missing("document"))?;
        let layer = if let Some(l) = document.get_element_by_id("a11y_layer") {
            l
        } else {
            let l = document
                .create_element("div")
                .map_err(refused("the layer made"))?;
            l.set_id("a11y_layer");
            document
                .body()
                .ok_or(BrowserError::Missing("body"))?
                .prepend_with_node_1(&l)
                .map_err(refused("the layer placed"))?;
            l
        };
        let layer: web_sys::HtmlElement = layer
            .dyn_into()
            .map_err(|e| refused("the layer as HTML")(e.into()))?;
        listen(&layer)?;
        Ok(Self {
            document,
            layer,
            elements: HashMap::new(),
            mirror: Mirror::default(),
            costs: VecDeque::new(),
            ctx,
        })
    }

    /// Applies the mirror's changes to the layer's elements; returns the element the
    /// page's focus should move to, if any (`tabbed`: Tab was pressed on the canvas).
    fn change(&mut self, changes: Vec<Change>, tabbed: bool) -> Option<web_sys::HtmlElement> {
        let mut focus = None;
        for change in changes {
            match change {
                Change::Create(id, element) => {
                    if let Ok(el) = self.document.create_element(element.tag) {
                        write(&el, None, &element);
                        self.elements.insert(id, (el, element));
                    }
                }
                Change::Update(id, element) => {
                    if let Some((el, old)) = self.elements.get_mut(&id) {
                        write(el, Some(old), &element);
                        *old = element;
                    }
                }
                Change::Children(id, children) => {
                    let Some(parent) = self.parent_of(id) else {
                        continue;
                    };
                    for child in children {
                        if let Some((el, _)) = self.elements.get(&child) {
                            parent.append_child(el).ok();
                        }
                    }
                }
                Change::Place(id, [left, top, width, height]) => {
                    if let Some((el, _)) = self.elements.get(&id) {
                        el.set_attribute(
                            "style",
                            &format!("left:{left}px;top:{top}px;width:{width}px;height:{height}px"),
                        )
                        .ok();
                    }
                }
                Change::Remove(id) => {
                    if let Some((el, _)) = self.elements.remove(&id) {
                        el.remove();
                    }
                }
                Change::Focus(id) => focus = self.follow_focus(id, tabbed),
            }
        }
        focus
    }

    /// The DOM node that holds `id`'s children: its element, or the layer for the root.
    fn parent_of(&self, id: NodeId) -> Option<web_sys::Node> {
        let (el, _) = self.elements.get(&id)?;
        if el.parent_node().is_none() {
            // The root's element goes in the layer.
            self.layer.append_child(el).ok()?;
        }
        Some(el.clone().into())
    }

    /// The element the page's focus should follow egui's to: `id`'s, if the focus is in
    /// the layer already or Tab moved egui's focus from the canvas (`tabbed`). A mouse
    /// user's focus stays on the canvas, where eframe takes the app's shortcuts.
    fn follow_focus(&self, id: NodeId, tabbed: bool) -> Option<web_sys::HtmlElement> {
        let active = self.document.active_element()?;
        let layer: &web_sys::Node = self.layer.as_ref();
        let in_layer = layer.contains(Some(active.as_ref())) && !active.is_same_node(Some(layer));
        let from_canvas = tabbed && active.tag_name().eq_ignore_ascii_case("canvas");
        if !in_layer && !from_canvas {
            return None;
        }
        let (el, _) = self.elements.get(&id)?;
        if &active == el {
            return None;
        }
        el.dyn_ref::<web_sys::HtmlElement>().cloned()
    }
}

/// Writes `element`'s attributes and text to `el`, removing those `old` had that it lacks.
fn write(el: &web_sys::Element, old: Option<&Element>, element: &Element) {
    if let Some(old) = old {
        for (name, _) in &old.attrs {
            if element.attr(name).is_none() {
                el.remove_attribute(name).ok();
            }
        }
    }
    for (name, value) in &element.attrs {
        if old.and_then(|o| o.attr(name)) != Some(value.as_str()) {
            el.set_attribute(name, value).ok();
        }
    }
    if old.map(|o| &o.text) != Some(&element.text) {
        el.set_text_content(element.text.as_deref());
    }
    if let (Some(input), Some(value)) = (
        el.dyn_ref::<web_sys::HtmlInputElement>(),
        element.attr("value"),
    ) {
        let focused = el
            .owner_document()
            .and_then(|d| d.active_element())
            .is_some_and(|a| &a == el);
        if !focused {
            input.set_value(value);
        }
    }
}

/// Listens, once, to what is done to the layer's elements.
fn listen(layer: &web_sys::HtmlElement) -> Result<(), BrowserError> {
    let on = |name: &'static str, f: Box<dyn FnMut(web_sys::Event)>| {
        let closure = Closure::wrap(f);
        let listened = layer
            .add_event_listener_with_callback(name, closure.as_ref().unchecked_ref())
            .map_err(BrowserError::refused(name));
        closure.forget();
        listened
    };
    on(
        "focusin",
        Box::new(|e: web_sys::Event| {
            if let Some((id, _)) = node_of(e.target())
                && supports(id, Action::Focus)
            {
                request(one(id, Action::Focus, None));
            }
        }),
    )?;
    on(
        "click",
        Box::new(|e: web_sys::Event| {
            if let Some((id, _)) = node_of(e.target())
                && supports(id, Action::Click)
            {
                e.prevent_default();
                request(one(id, Action::Click, None));
            }
        }),
    )?;
    on(
        "keydown",
        Box::new(|e: web_sys::Event| {
            let Some(k) = e.dyn_ref::<web_sys::KeyboardEvent>() else {
                return;
            };
            let Some((id, _)) = node_of(e.target()) else {
                return;
            };
            let asked = DOM.with_borrow(|d| {
                let node = d.as_ref()?.mirror.node(id)?;
                Some((
                    super::key_actions(id, node, &k.key(), k.shift_key()),
                    super::forwarded_key(node, &k.key()),
                ))
            });
            match asked {
                Some((Some(requests), _)) => {
                    e.prevent_default();
                    request(requests);
                }
                Some((None, Some(key))) => {
                    e.prevent_default();
                    forward_key(key, k.shift_key());
                }
                _ => {}
            }
        }),
    )?;
    on(
        "change",
        Box::new(|e: web_sys::Event| {
            if let Some((id, el)) = node_of(e.target())
                && let Some(input) = el.dyn_ref::<web_sys::HtmlInputElement>()
            {
                request(one(
                    id,
                    Action::SetValue,
                    Some(ActionData::Value(input.value().into())),
                ));
            }
        }),
    )
}
