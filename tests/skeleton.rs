//! Contract (issue 41): the page's skeleton (index.html, drawn before the wasm runs) names
//! a scenario as the app does. Its table of names (`#skeleton_names`: the lessons' titles
//! by id, the presets' links and settings, a link's setting keys, the name of the default
//! settings) is the app's own, from its lessons and presets: a lesson renamed or a preset
//! added without the table written again fails here. `UPDATE_SKELETON=1 cargo test --test
//! skeleton` writes it.

// Native only: it reads and writes index.html.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use hydroservo::session::{Settings, lessons, presets};
use serde_json::{Value, json};

const OPEN: &str = r#"<script id="skeleton_names" type="application/json">"#;

/// The table the skeleton names scenarios by, from the app's lessons and presets.
fn names() -> Value {
    let lessons: serde_json::Map<String, Value> = lessons::all()
        .iter()
        .map(|l| (l.id.clone(), json!(l.title)))
        .collect();
    let all = presets::all();
    let presets: Vec<Value> = all
        .iter()
        .map(|p| {
            json!({
                "name": p.name,
                "query": p.settings.to_query(),
                "settings": serde_json::to_value(p.settings).unwrap(),
            })
        })
        .collect();
    let default = all
        .iter()
        .find(|p| p.settings == Settings::default())
        .map_or("(custom)", |p| p.name);
    json!({
        "keys": ["order", "h", "v", "x0", "start", "manual", "k", "t", "zeta", "method", "dt",
                 "rk4", "duration", "command"],
        "lessons": lessons,
        "presets": presets,
        "default": default,
    })
}

#[test]
fn the_skeletons_names_are_the_apps() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("index.html");
    let html = std::fs::read_to_string(&path).unwrap();
    let start = html
        .find(OPEN)
        .expect("index.html has the skeleton's names")
        + OPEN.len();
    let end = start + html[start..].find("</script>").expect("the names end");
    let want = names();
    if std::env::var_os("UPDATE_SKELETON").is_some() {
        let text = serde_json::to_string(&want).unwrap();
        std::fs::write(&path, format!("{}{text}{}", &html[..start], &html[end..])).unwrap();
        return;
    }
    let got: Value = serde_json::from_str(&html[start..end]).expect("the names are JSON");
    assert_eq!(
        got, want,
        "index.html's skeleton names are not the app's: run UPDATE_SKELETON=1 cargo test \
         --test skeleton"
    );
    // Every key a link's settings take is in the table (a key added to links must be).
    let link = Settings {
        manual_plant: true,
        command: hydroservo::sim::Command::Step { amplitude: 1e-5 },
        integrator: hydroservo::session::settings::Integrator::Rk4,
        rk4_backlash: hydroservo::sim::Rk4Backlash::Hold,
        ..Settings::default()
    }
    .to_query();
    let keys = want["keys"].as_array().unwrap();
    for pair in link.split('&') {
        let key = pair.split('=').next().unwrap();
        assert!(
            keys.iter().any(|k| k == key),
            "a link's key {key} is not in the table"
        );
    }
}
