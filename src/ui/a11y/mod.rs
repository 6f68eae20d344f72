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
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    use egui::accesskit::Rect;

    fn slider(v: f64) -> Node {
        let mut n = Node::new(Role::Slider);
        n.set_label("Air volume ratio v (%)");
        n.set_numeric_value(v);
        n.set_min_numeric_value(0.0);
        n.set_max_numeric_value(5.0);
        n.add_action(Action::Focus);
        n.add_action(Action::Increment);
        n.add_action(Action::Decrement);
        n.set_bounds(Rect::new(10.0, 40.0, 210.0, 60.0));
        n
    }

    fn root(children: &[u64]) -> Node {
        let mut n = Node::new(Role::Window);
        n.set_children(children.iter().map(|c| NodeId(*c)).collect::<Vec<_>>());
        n
    }

    /// Contract: a slider is an ARIA slider named by its label with its value and range,
    /// focusable; a label is its words; a checkbox says its state as checked, a selected
    /// tab as selected, a toggled button as pressed; a disabled control is not in the Tab
    /// order.
    #[test]
    fn nodes_become_aria_elements() {
        let e = element_of(NodeId(7), &slider(2.0));
        assert_eq!(e.tag, "div");
        assert_eq!(e.attr("id"), Some("a11y-7"));
        assert_eq!(e.attr("role"), Some("slider"));
        assert_eq!(e.attr("aria-label"), Some("Air volume ratio v (%)"));
        assert_eq!(
            (
                e.attr("aria-valuenow"),
                e.attr("aria-valuemin"),
                e.attr("aria-valuemax")
            ),
            (Some("2"), Some("0"), Some("5"))
        );
        assert_eq!(e.attr("tabindex"), Some("0"));

        let mut label = Node::new(Role::Label);
        label.set_value("h = 20 µm");
        let e = element_of(NodeId(1), &label);
        assert_eq!(
            (e.attr("role"), e.text.as_deref()),
            (None, Some("h = 20 µm"))
        );
        assert_eq!(e.attr("aria-label"), None);
        // A label in text runs: the runs hold the words.
        let mut run = Node::new(Role::TextRun);
        run.set_value("Fate: decays");
        label.set_children(vec![NodeId(9)]);
        assert_eq!(element_of(NodeId(1), &label).text, None);
        assert_eq!(
            element_of(NodeId(9), &run).text.as_deref(),
            Some("Fate: decays")
        );
        let mut header = Node::new(Role::Unknown);
        header.add_action(Action::Click);
        header.add_action(Action::Focus);
        let e = element_of(NodeId(8), &header);
        assert_eq!(
            (e.attr("role"), e.attr("tabindex")),
            (None, None),
            "unnamed: no stop"
        );
        header.set_label("Physical data");
        header.set_expanded(false);
        let e = element_of(NodeId(8), &header);
        assert_eq!(
            (e.attr("role"), e.attr("aria-expanded")),
            (Some("button"), Some("false"))
        );
        assert_eq!(e.attr("tabindex"), Some("0"));
        let mut bar = Node::new(Role::ScrollBar);
        bar.add_action(Action::Focus);
        assert_eq!(
            element_of(NodeId(11), &bar).attr("role"),
            None,
            "a range needs a value"
        );

        let mut check = Node::new(Role::CheckBox);
        check.set_label("Ghosts");
        check.set_toggled(Toggled::True);
        assert_eq!(
            element_of(NodeId(2), &check).attr("aria-checked"),
            Some("true")
        );
        let mut tab = Node::new(Role::Tab);
        tab.set_toggled(Toggled::False);
        assert_eq!(
            element_of(NodeId(3), &tab).attr("aria-selected"),
            Some("false")
        );
        let mut toggle = Node::new(Role::Button);
        toggle.set_toggled(Toggled::True);
        assert_eq!(
            element_of(NodeId(4), &toggle).attr("aria-pressed"),
            Some("true")
        );

        let mut off = slider(1.0);
        off.set_disabled();
        let e = element_of(NodeId(5), &off);
        assert_eq!(
            (e.attr("aria-disabled"), e.attr("tabindex")),
            (Some("true"), None)
        );

        let mut combo = Node::new(Role::ComboBox);
        combo.set_value("from below");
        let e = element_of(NodeId(10), &combo);
        assert_eq!(
            (
                e.text.as_deref(),
                e.attr("aria-expanded"),
                e.attr("aria-valuetext")
            ),
            (Some("from below"), Some("false"), None),
            "a combo box shows its choice and says it is closed"
        );

        let mut field = Node::new(Role::TextInput);
        field.set_value("0.02");
        let e = element_of(NodeId(6), &field);
        assert_eq!((e.tag, e.attr("value")), ("input", Some("0.02")));
    }

    /// Contract: arrows step a slider once (ten times shifted or by Page Up/Down), Home and
    /// End set it to its ends, Enter and Space click a button; other keys stay the
    /// browser's.
    #[test]
    fn keys_ask_for_actions() {
        let id = NodeId(7);
        let s = slider(2.0);
        let acts = |key, shift| {
            key_actions(id, &s, key, shift).map(|v| v.iter().map(|r| r.action).collect::<Vec<_>>())
        };
        assert_eq!(acts("ArrowRight", false), Some(vec![Action::Increment]));
        assert_eq!(acts("ArrowDown", false), Some(vec![Action::Decrement]));
        assert_eq!(acts("ArrowUp", true).map(|v| v.len()), Some(10));
        assert_eq!(acts("PageDown", false), Some(vec![Action::Decrement; 10]));
        let end = key_actions(id, &s, "End", false).unwrap();
        assert_eq!(end[0].data, Some(ActionData::NumericValue(5.0)));
        assert_eq!(end[0].target_node, id);
        assert_eq!(acts("a", false), None);
        assert_eq!(acts("Tab", false), None);

        let mut b = Node::new(Role::Button);
        b.add_action(Action::Click);
        for key in ["Enter", " "] {
            let r = key_actions(id, &b, key, false).unwrap();
            assert_eq!(
                r.iter().map(|r| r.action).collect::<Vec<_>>(),
                [Action::Click]
            );
        }
        assert_eq!(key_actions(id, &b, "ArrowRight", false), None);
        assert_eq!(
            key_actions(id, &Node::new(Role::Label), "Enter", false),
            None
        );
        let mut field = Node::new(Role::TextInput);
        field.add_action(Action::Click);
        assert_eq!(
            key_actions(id, &field, " ", false),
            None,
            "a space is typed"
        );
    }

    /// Contract: the first update makes every element and places it relative to its
    /// parent; the same update again changes nothing; a changed value updates only its
    /// node; a node left out of its parent's children is removed; focus is said once per
    /// change.
    #[test]
    fn the_mirror_changes_only_what_changed() {
        let mut m = Mirror::default();
        let first = m.apply(
            vec![(NodeId(0), root(&[7])), (NodeId(7), slider(2.0))],
            Some(NodeId(0)),
            NodeId(0),
            2.0,
        );
        assert!(first.contains(&Change::Create(
            NodeId(7),
            element_of(NodeId(7), &slider(2.0))
        )));
        assert!(first.contains(&Change::Children(NodeId(0), vec![NodeId(7)])));
        assert!(first.contains(&Change::Place(NodeId(7), [20.0, 80.0, 400.0, 40.0])));
        assert!(first.contains(&Change::Focus(NodeId(0))));
        assert_eq!(m.nodes_held(), 2);

        let same = m.apply(
            vec![(NodeId(0), root(&[7])), (NodeId(7), slider(2.0))],
            None,
            NodeId(0),
            2.0,
        );
        assert_eq!(same, []);

        let moved = m.apply(
            vec![(NodeId(0), root(&[7])), (NodeId(7), slider(2.5))],
            None,
            NodeId(7),
            2.0,
        );
        assert_eq!(moved.len(), 2, "{moved:?}");
        assert!(
            matches!(&moved[0], Change::Update(NodeId(7), e) if e.attr("aria-valuenow") == Some("2.5"))
        );
        assert_eq!(moved[1], Change::Focus(NodeId(7)));

        let gone = m.apply(vec![(NodeId(0), root(&[]))], None, NodeId(0), 2.0);
        assert!(gone.contains(&Change::Children(NodeId(0), vec![])));
        assert!(gone.contains(&Change::Remove(NodeId(7))));
        assert_eq!(m.nodes_held(), 1);
        assert!(m.node(NodeId(7)).is_none());
    }

    /// Contract: the fate is said when its kind changes, not at the start, not during a
    /// drag (but once it ends), and not again while it stays.
    #[test]
    fn the_fate_is_said_when_it_changes() {
        let mut a = Announcer::default();
        let (decays, grows) = (Some(Fate::Converged), Some(Fate::Diverged));
        assert!(!a.should_say(decays, false), "not at the start");
        assert!(!a.should_say(decays, false));
        assert!(!a.should_say(grows, true), "not during a drag");
        assert!(a.should_say(grows, false), "once the drag has ended");
        assert!(!a.should_say(grows, false), "said once");
        assert!(!a.should_say(None, false), "no fate yet");
        assert!(a.should_say(decays, false));
    }

    /// Contract: the 3D view (a canvas) gets its own keys; other elements none.
    #[test]
    fn the_3d_view_gets_its_keys() {
        let canvas = Node::new(Role::Canvas);
        assert_eq!(
            forwarded_key(&canvas, "ArrowLeft"),
            Some(egui::Key::ArrowLeft)
        );
        assert_eq!(forwarded_key(&canvas, "+"), Some(egui::Key::Plus));
        assert_eq!(forwarded_key(&canvas, "Home"), Some(egui::Key::Home));
        assert_eq!(forwarded_key(&canvas, "a"), None);
        assert_eq!(forwarded_key(&Node::new(Role::Button), "ArrowLeft"), None);
    }

    /// Contract: a verdict is said when it appears, once, and again after a retry.
    #[test]
    fn a_verdict_is_said_when_it_appears() {
        let mut a = Announcer::default();
        assert!(!a.should_say_verdict(false));
        assert!(a.should_say_verdict(true), "answered");
        assert!(!a.should_say_verdict(true), "said once");
        assert!(!a.should_say_verdict(false), "tried again");
        assert!(a.should_say_verdict(true), "answered again");
    }

    /// Contract: a dialog without a name of its own is named by the first text inside it.
    #[test]
    fn a_dialog_is_named_by_its_title() {
        let mut dialog = Node::new(Role::Dialog);
        dialog.set_children(vec![NodeId(3)]);
        let mut bar = Node::new(Role::GenericContainer);
        bar.set_children(vec![NodeId(4)]);
        let mut title = Node::new(Role::Label);
        title.set_value("Keyboard shortcuts");
        let mut m = Mirror::default();
        let c = m.apply(
            vec![
                (NodeId(0), root(&[2])),
                (NodeId(2), dialog.clone()),
                (NodeId(3), bar),
                (NodeId(4), title),
            ],
            Some(NodeId(0)),
            NodeId(0),
            1.0,
        );
        let made = c.iter().find_map(|c| match c {
            Change::Create(NodeId(2), e) => Some(e.clone()),
            _ => None,
        });
        assert_eq!(made.unwrap().attr("aria-labelledby"), Some("a11y-4"));
        let again = m.apply(vec![(NodeId(2), dialog)], None, NodeId(0), 1.0);
        assert_eq!(again, [], "the same dialog again changes nothing");
    }

    /// Contract: a child is placed relative to its parent's element, and a node without
    /// bounds is a point at its parent's origin, its children placed from there.
    #[test]
    fn children_are_placed_relative_to_their_parent() {
        let mut group = Node::new(Role::Group);
        group.set_bounds(Rect::new(5.0, 30.0, 300.0, 100.0));
        group.set_children(vec![NodeId(8)]);
        let mut holder = Node::new(Role::GenericContainer);
        holder.set_children(vec![NodeId(7)]);
        let mut m = Mirror::default();
        let c = m.apply(
            vec![
                (NodeId(0), root(&[9])),
                (NodeId(9), group),
                (NodeId(8), holder),
                (NodeId(7), slider(1.0)),
            ],
            Some(NodeId(0)),
            NodeId(0),
            1.0,
        );
        assert!(c.contains(&Change::Place(NodeId(9), [5.0, 30.0, 295.0, 70.0])));
        assert!(c.contains(&Change::Place(NodeId(8), [0.0, 0.0, 0.0, 0.0])));
        assert!(c.contains(&Change::Place(NodeId(7), [5.0, 10.0, 200.0, 20.0])));
    }
}
