//! The page's accessibility tree: egui's AccessKit tree mirrored into the DOM, so that a
//! screen reader finds every control of the canvas with its role, name, value and state,
//! and can operate it.
//!
//! eframe's web runner drops egui's AccessKit output (`accesskit_update`), and AccessKit
//! has no published web adapter (its repository's `platforms/web` is unreleased and built
//! for accesskit 0.16, where egui 0.37 uses 0.25), so the app does it itself, in two
//! parts:
//! - this module, pure and tested natively: what DOM element a node becomes
//!   ([`element_of`]: its tag, ARIA role and attributes), what a key pressed on it asks of
//!   egui ([`key_actions`]), and [`Mirror`], which turns each tree update into the few
//!   [`Change`]s the DOM needs (nodes created, changed, moved, placed, removed);
//! - `dom` (web only): an egui plugin that enables AccessKit, applies those changes to a
//!   transparent layer of elements over the canvas (each placed over its widget, so that
//!   touch exploration on a phone finds it), and turns the elements' focus, clicks, keys
//!   and edits into AccessKit action requests in egui's next input.
//!
//! egui already acts on the requests: `Focus` and `Click` on any widget, `Increment`,
//! `Decrement` and `SetValue` on sliders and drag values, `SetValue` on text fields.

// Natively the system has AccessKit's tree (eframe's adapter); only this module's tests
// use the mirror there.
#![cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]

#[cfg(target_arch = "wasm32")]
pub mod dom;

use std::collections::HashMap;

use egui::accesskit::{Action, ActionData, ActionRequest, Node, NodeId, Role, Toggled, TreeId};

use crate::sim::analysis::Fate;

/// What the page's live region says: the run's fate when it changes (dies out, grows,
/// keeps oscillating), once the drag that changed it has ended, not every value a drag
/// passes through; nothing at the start, where the page itself is read.
#[derive(Debug, Default)]
pub struct Announcer {
    /// The fate last said (or found at the start).
    said: Option<Fate>,
    /// A question's verdict is shown (said when it appeared).
    verdict_shown: bool,
}

impl Announcer {
    /// Whether to say a question's verdict now: when one appears (the question was just
    /// answered), not while it stays, and again after a retry's answer.
    pub fn should_say_verdict(&mut self, shown: bool) -> bool {
        let appeared = shown && !self.verdict_shown;
        self.verdict_shown = shown;
        appeared
    }

    /// Whether to say the run's `fate` now, given whether a widget is being dragged.
    pub fn should_say(&mut self, fate: Option<Fate>, dragging: bool) -> bool {
        let Some(fate) = fate else {
            return false;
        };
        match self.said {
            None => {
                self.said = Some(fate);
                false
            }
            Some(said) if said == fate || dragging => false,
            Some(_) => {
                self.said = Some(fate);
                true
            }
        }
    }
}

/// Names a plot or a view for a screen reader: an image named `name`, which says what it
/// shows (egui_plot's plots have no name of their own).
pub fn name_image(response: &egui::Response, name: &str) {
    response.widget_info(|| egui::WidgetInfo::labeled(Role::Image, true, name));
}

/// Names a plot or a view as [`name_image`] does and gives it `description`: what it
/// shows of the run, in words ([`crate::session::describe`]), read after its name.
pub fn describe_image(response: &egui::Response, name: &str, description: &str) {
    name_image(response, name);
    describe(response, description);
}

/// Gives a widget already named `description`, read after its name (nothing if it is
/// empty).
pub fn describe(response: &egui::Response, description: &str) {
    if !description.is_empty() {
        response.ctx.accesskit_node_builder(response.id, |node| {
            node.set_description(description);
        });
    }
}

/// The DOM element of one node: its tag, its attributes and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// `div`, or `input` for a text field.
    pub tag: &'static str,
    /// The attributes, by name (`role`, `aria-label`, `aria-valuenow`…), `id` first.
    pub attrs: Vec<(&'static str, String)>,
    /// The text content (a label's words).
    pub text: Option<String>,
}

impl Element {
    /// The value of attribute `name`, if set.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// The DOM id of a node's element.
pub fn dom_id(id: NodeId) -> String {
    format!("a11y-{}", id.0)
}

/// The ARIA role of an AccessKit role, or `None` for a generic element (text, layout).
pub fn aria_role(role: Role) -> Option<&'static str> {
    Some(match role {
        Role::Button | Role::DefaultButton => "button",
        Role::CheckBox => "checkbox",
        Role::RadioButton => "radio",
        Role::RadioGroup => "radiogroup",
        Role::Switch => "switch",
        Role::Slider => "slider",
        // The 3D view takes its keys itself (arrows, +, −, Home): a screen reader passes
        // them on to an application.
        Role::Canvas => "application",
        Role::SpinButton => "spinbutton",
        Role::ScrollBar => "scrollbar",
        Role::ProgressIndicator => "progressbar",
        Role::TextInput | Role::SearchInput | Role::MultilineTextInput => "textbox",
        Role::ComboBox | Role::EditableComboBox => "combobox",
        Role::ListBox => "listbox",
        Role::ListBoxOption => "option",
        Role::Menu => "menu",
        Role::MenuBar => "menubar",
        Role::MenuItem | Role::MenuListOption => "menuitem",
        Role::MenuItemCheckBox => "menuitemcheckbox",
        Role::MenuItemRadio => "menuitemradio",
        Role::Tab => "tab",
        Role::TabList => "tablist",
        Role::TabPanel => "tabpanel",
        Role::Link => "link",
        Role::Heading => "heading",
        Role::Image => "img",
        Role::Dialog => "dialog",
        Role::AlertDialog => "alertdialog",
        Role::Alert => "alert",
        Role::Status => "status",
        Role::Tooltip => "tooltip",
        Role::Group => "group",
        Role::Grid | Role::Table => "table",
        Role::Row => "row",
        Role::Cell => "cell",
        Role::List => "list",
        Role::ListItem => "listitem",
        Role::Toolbar => "toolbar",
        Role::Window => "region",
        _ => return None,
    })
}

/// Roles whose state is `aria-checked` (the others that egui marks as toggled say it
/// as `aria-pressed` or `aria-selected`).
fn checks(role: Role) -> bool {
    matches!(
        role,
        Role::CheckBox
            | Role::RadioButton
            | Role::Switch
            | Role::MenuItemCheckBox
            | Role::MenuItemRadio
    )
}

/// Roles with a numeric value and a range.
fn ranges(role: Role) -> bool {
    matches!(
        role,
        Role::Slider | Role::SpinButton | Role::ScrollBar | Role::ProgressIndicator
    )
}

/// Roles that a click operates (Enter and Space click them).
fn clicks(role: Role) -> bool {
    matches!(
        role,
        Role::Button
            | Role::DefaultButton
            | Role::CheckBox
            | Role::RadioButton
            | Role::Switch
            | Role::Link
            | Role::Tab
            | Role::ComboBox
            | Role::ListBoxOption
            | Role::MenuItem
            | Role::MenuListOption
            | Role::MenuItemCheckBox
            | Role::MenuItemRadio
    )
}

/// A number as an ARIA attribute gives it: the shortest text that reads back the same.
fn number(x: f64) -> String {
    format!("{x}")
}

/// The element that `node` (of id `id`) becomes.
pub fn element_of(id: NodeId, node: &Node) -> Element {
    let role = node.role();
    let mut attrs = vec![("id", dom_id(id))];
    let text_field = matches!(
        role,
        Role::TextInput | Role::SearchInput | Role::MultilineTextInput
    );
    let tag = if text_field { "input" } else { "div" };
    // A range without a value (egui's scroll bars) says nothing a reader could use, and
    // ARIA requires the value: it is left a plain element.
    if let Some(r) = aria_role(role).filter(|_| !ranges(role) || node.numeric_value().is_some()) {
        attrs.push(("role", r.to_owned()));
    }
    // egui puts a label's words in its value (or in text runs, its children), and a
    // control's name in its label.
    let words = matches!(role, Role::Label | Role::TextRun);
    // A combo box shows its selected text, as a collapsed select does.
    let combo = matches!(role, Role::ComboBox | Role::EditableComboBox);
    let text = (words || combo)
        .then(|| node.value().map(str::to_owned))
        .flatten()
        .filter(|_| node.children().is_empty());
    if !words && let Some(label) = node.label().filter(|l| !l.is_empty()) {
        attrs.push(("aria-label", label.to_owned()));
    }
    let named = node.label().is_some_and(|l| !l.is_empty()) || !node.labelled_by().is_empty();
    if aria_role(role).is_none() && !words && named && node.supports_action(Action::Click) {
        // A named clickable widget without a role of its own (a collapsing header).
        attrs.push(("role", "button".to_owned()));
    }
    if !node.labelled_by().is_empty() {
        let ids: Vec<String> = node.labelled_by().iter().map(|i| dom_id(*i)).collect();
        attrs.push(("aria-labelledby", ids.join(" ")));
    }
    if let Some(d) = node.description() {
        attrs.push(("aria-description", d.to_owned()));
    }
    if ranges(role) {
        if let Some(v) = node.numeric_value() {
            attrs.push(("aria-valuenow", number(v)));
        }
        if let Some(v) = node.min_numeric_value() {
            attrs.push(("aria-valuemin", number(v)));
        }
        if let Some(v) = node.max_numeric_value() {
            attrs.push(("aria-valuemax", number(v)));
        }
        if let Some(v) = node.value() {
            attrs.push(("aria-valuetext", v.to_owned()));
        }
    } else if text_field {
        if let Some(v) = node.value() {
            attrs.push(("value", v.to_owned()));
        }
        if let Some(p) = node.placeholder() {
            attrs.push(("placeholder", p.to_owned()));
        }
    }
    if let Some(t) = node.toggled() {
        let state = match t {
            Toggled::True => "true",
            Toggled::False => "false",
            Toggled::Mixed => "mixed",
        };
        let name = if checks(role) {
            "aria-checked"
        } else if matches!(role, Role::Tab | Role::ListBoxOption) {
            "aria-selected"
        } else {
            "aria-pressed"
        };
        attrs.push((name, state.to_owned()));
    }
    if let Some(e) = node.is_expanded().or(combo.then_some(false)) {
        // A combo box says whether its list is open (ARIA requires it).
        attrs.push(("aria-expanded", e.to_string()));
    }
    if let Some(level) = node.level() {
        attrs.push(("aria-level", level.to_string()));
    }
    if node.is_disabled() {
        attrs.push(("aria-disabled", "true".to_owned()));
    } else if node.supports_action(Action::Focus) && (named || aria_role(role).is_some()) {
        // In the Tab order: what a reader can name (an unnamed plot is no stop).
        attrs.push(("tabindex", "0".to_owned()));
    }
    Element { tag, attrs, text }
}

/// A request of `action` (with its `data`) on node `id` of egui's tree.
pub fn action_request(id: NodeId, action: Action, data: Option<ActionData>) -> ActionRequest {
    ActionRequest {
        action,
        target_tree: TreeId::ROOT,
        target_node: id,
        data,
    }
}

/// What a key pressed on a node's element asks of egui (`key` as the DOM names it:
/// "ArrowRight", "PageUp", "Enter", " "…). Sliders and drag values move one step by the
/// arrows, ten by Page Up/Down or a shifted arrow, to an end by Home/End; a control that
/// a click operates is clicked by Enter or Space. `None`: the key is the browser's.
pub fn key_actions(id: NodeId, node: &Node, key: &str, shift: bool) -> Option<Vec<ActionRequest>> {
    let request = |action, data| action_request(id, action, data);
    let role = node.role();
    if matches!(
        role,
        Role::TextInput | Role::SearchInput | Role::MultilineTextInput
    ) {
        // A text field's keys are its own (its value goes to egui when it changes).
        return None;
    }
    let steps = |action, n: usize| Some(vec![request(action, None); n]);
    if node.supports_action(Action::Increment) || matches!(role, Role::Slider | Role::SpinButton) {
        let n = if shift { 10 } else { 1 };
        return match key {
            "ArrowRight" | "ArrowUp" => steps(Action::Increment, n),
            "ArrowLeft" | "ArrowDown" => steps(Action::Decrement, n),
            "PageUp" => steps(Action::Increment, 10),
            "PageDown" => steps(Action::Decrement, 10),
            "Home" => node
                .min_numeric_value()
                .map(|v| vec![request(Action::SetValue, Some(ActionData::NumericValue(v)))]),
            "End" => node
                .max_numeric_value()
                .map(|v| vec![request(Action::SetValue, Some(ActionData::NumericValue(v)))]),
            _ => None,
        };
    }
    if (clicks(role) || node.supports_action(Action::Click)) && matches!(key, "Enter" | " ") {
        return Some(vec![request(Action::Click, None)]);
    }
    None
}

/// The egui key that a key pressed on `node`'s element stands for, when the widget takes
/// keys itself rather than AccessKit actions: the 3D view (a canvas) rotates by the
/// arrows, zooms by + and −, and goes back to isometric by Home.
pub fn forwarded_key(node: &Node, key: &str) -> Option<egui::Key> {
    if node.role() != Role::Canvas {
        return None;
    }
    Some(match key {
        "ArrowLeft" => egui::Key::ArrowLeft,
        "ArrowRight" => egui::Key::ArrowRight,
        "ArrowUp" => egui::Key::ArrowUp,
        "ArrowDown" => egui::Key::ArrowDown,
        "+" => egui::Key::Plus,
        "=" => egui::Key::Equals,
        "-" => egui::Key::Minus,
        "Home" => egui::Key::Home,
        _ => return None,
    })
}

/// Whether `node` is a dialog with no name of its own.
fn unnamed_dialog(node: &Node) -> bool {
    matches!(node.role(), Role::Dialog | Role::AlertDialog)
        && node.label().is_none()
        && node.labelled_by().is_empty()
}

/// One change the DOM needs after a tree update.
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// A new node's element, to be made.
    Create(NodeId, Element),
    /// A node's element, changed (its attributes and text as they are now).
    Update(NodeId, Element),
    /// A node's children, in order (the elements of nodes not yet placed are made first).
    Children(NodeId, Vec<NodeId>),
    /// Where a node's element is, in CSS pixels relative to its parent's element:
    /// `[left, top, width, height]`.
    Place(NodeId, [f32; 4]),
    /// A node gone with its element.
    Remove(NodeId),
    /// The node egui has focused.
    Focus(NodeId),
}

/// One node as the mirror holds it.
#[derive(Debug, Clone)]
struct Held {
    node: Node,
    element: Element,
    /// Where its element is, relative to its parent's ([`Change::Place`]).
    place: Option<[f32; 4]>,
}

/// The tree the DOM shows, kept so that each update changes only what changed.
#[derive(Debug, Default)]
pub struct Mirror {
    nodes: HashMap<NodeId, Held>,
    root: Option<NodeId>,
    focus: Option<NodeId>,
}

impl Mirror {
    /// The node of id `id`, as last updated.
    pub fn node(&self, id: NodeId) -> Option<&Node> {
        self.nodes.get(&id).map(|h| &h.node)
    }

    /// How many nodes the mirror holds.
    pub fn nodes_held(&self) -> usize {
        self.nodes.len()
    }

    /// Names each unnamed dialog by its title, the first text inside it (egui's windows
    /// give their title no relation to the window), updating its element if that changed.
    fn name_dialogs(&mut self, changes: &mut Vec<Change>) {
        let unnamed: Vec<NodeId> = self
            .nodes
            .iter()
            .filter(|(_, h)| unnamed_dialog(&h.node))
            .map(|(id, _)| *id)
            .collect();
        for id in unnamed {
            let mut queue: std::collections::VecDeque<NodeId> =
                self.nodes[&id].node.children().iter().copied().collect();
            let mut title = None;
            while let Some(n) = queue.pop_front() {
                let Some(h) = self.nodes.get(&n) else {
                    continue;
                };
                if matches!(h.node.role(), Role::Label | Role::TextRun) && h.node.value().is_some()
                {
                    title = Some(n);
                    break;
                }
                queue.extend(h.node.children().iter().copied());
            }
            let Some(title) = title else { continue };
            let held = self.nodes.get_mut(&id).expect("an unnamed dialog is held");
            let mut element = element_of(id, &held.node);
            element.attrs.push(("aria-labelledby", dom_id(title)));
            if held.element != element {
                held.element = element.clone();
                changes.retain(|c| !matches!(c, Change::Update(i, _) if *i == id));
                if let Some(Change::Create(_, e)) = changes
                    .iter_mut()
                    .find(|c| matches!(c, Change::Create(i, _) if *i == id))
                {
                    *e = element;
                } else {
                    changes.push(Change::Update(id, element));
                }
            }
        }
    }

    /// Applies a tree update (`nodes`, the tree's root if given, the focus), with
    /// `css_per_point` CSS pixels to egui's point; returns what the DOM must change, in an
    /// order it can apply them: elements made before they are placed in a parent,
    /// removals last.
    pub fn apply(
        &mut self,
        nodes: Vec<(NodeId, Node)>,
        root: Option<NodeId>,
        focus: NodeId,
        css_per_point: f32,
    ) -> Vec<Change> {
        let mut changes = Vec::new();
        if root.is_some() {
            self.root = root;
        }
        let mut relinked = Vec::new();
        for (id, node) in nodes {
            let mut element = element_of(id, &node);
            if let Some(held) = self.nodes.get_mut(&id) {
                // A dialog keeps the title it was named by ([`Self::name_dialogs`]).
                if unnamed_dialog(&node)
                    && let Some(title) = held.element.attr("aria-labelledby")
                {
                    element.attrs.push(("aria-labelledby", title.to_owned()));
                }
                if held.node.children() != node.children() {
                    relinked.push(id);
                }
                if held.element != element {
                    changes.push(Change::Update(id, element.clone()));
                    held.element = element;
                }
                held.node = node;
            } else {
                changes.push(Change::Create(id, element.clone()));
                relinked.push(id);
                self.nodes.insert(
                    id,
                    Held {
                        node,
                        element,
                        place: None,
                    },
                );
            }
        }
        for id in relinked {
            let children = self.nodes[&id].node.children().to_vec();
            changes.push(Change::Children(id, children));
        }
        self.name_dialogs(&mut changes);
        // Placement, from the root down; what the walk does not reach is gone.
        let mut reached = std::collections::HashSet::new();
        if let Some(root) = self.root.filter(|r| self.nodes.contains_key(r)) {
            let mut stack = vec![(root, [0.0f32, 0.0])];
            while let Some((id, parent_origin)) = stack.pop() {
                if !reached.insert(id) {
                    continue;
                }
                let Some(held) = self.nodes.get_mut(&id) else {
                    continue;
                };
                let (place, origin) = match held.node.bounds() {
                    Some(b) if id != root => {
                        let (x, y) = (b.x0 as f32 * css_per_point, b.y0 as f32 * css_per_point);
                        let (w, h) = (
                            (b.x1 - b.x0) as f32 * css_per_point,
                            (b.y1 - b.y0) as f32 * css_per_point,
                        );
                        ([x - parent_origin[0], y - parent_origin[1], w, h], [x, y])
                    }
                    _ => ([0.0, 0.0, 0.0, 0.0], parent_origin),
                };
                let place = place.map(|v| (v * 4.0).round() / 4.0);
                if held.place != Some(place) {
                    held.place = Some(place);
                    changes.push(Change::Place(id, place));
                }
                for child in held.node.children().iter().rev() {
                    stack.push((*child, origin));
                }
            }
        }
        let gone: Vec<NodeId> = self
            .nodes
            .keys()
            .filter(|id| !reached.contains(id))
            .copied()
            .collect();
        for id in gone {
            self.nodes.remove(&id);
            changes.push(Change::Remove(id));
        }
        if self.focus != Some(focus) {
            self.focus = Some(focus);
            if self.nodes.contains_key(&focus) {
                changes.push(Change::Focus(focus));
            }
        }
        changes
    }
}

#[cfg(test)]
mod tests;
