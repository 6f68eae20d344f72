//! Contract of the mirror of egui's AccessKit tree: what each node becomes in the
//! page's DOM, and which changes a new tree makes.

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
