//! Contract of the scene format: files and links read back what they wrote, and
//! damaged ones are refused by name.

use super::*;
use proptest::prelude::*;
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

fn scene(link: &str) -> Scene {
    Scene {
        title: "A".into(),
        caption: "B".into(),
        details: String::new(),
        link: link.into(),
        camera: None,
        panels: Panels::default(),
        pin: None,
        pace: None,
        question: None,
        overlay: None,
    }
}

/// Contract: a file that is not a scene file names the problem and where.
#[test]
fn malformed_files_are_named() {
    let e = Sequence::from_json("{ \"format\": 3 ").unwrap_err();
    assert!(matches!(e, SceneError::Json { line: 1, .. }), "{e}");
    let other = r#"{"format": "x", "id": "a", "title": "t", "scenes": []}"#;
    assert_eq!(
        Sequence::from_json(other).unwrap_err(),
        SceneError::Format("x".into())
    );
    let empty = Sequence::new("a", "t", vec![]);
    assert_eq!(
        Sequence::from_json(&empty.to_json()).unwrap_err(),
        SceneError::Count(0)
    );
    let bad_link = Sequence::new("a", "t", vec![scene("order=3"), scene("h=-1")]);
    let e = Sequence::from_json(&bad_link.to_json()).unwrap_err();
    assert!(matches!(e, SceneError::Link { scene: 2, .. }), "{e}");
    let bad_id = Sequence::new("a b", "t", vec![scene("")]);
    assert_eq!(bad_id.validate(), Err(SceneError::Id("a b".into())));
    let mut bad_camera = Sequence::new("a", "t", vec![scene("")]);
    bad_camera.scenes[0].camera = Some(Camera {
        yaw: f64::NAN,
        pitch: 0.0,
        zoom: 1.0,
    });
    assert_eq!(bad_camera.validate(), Err(SceneError::Camera(1)));
    // A question's kind and quantity must agree.
    let mut asking = Sequence::new("a", "t", vec![scene("")]);
    asking.scenes[0].question = Some(Question {
        prompt: "How far?".into(),
        ask: Ask::Number {
            quantity: Quantity::CriticalX0,
        },
    });
    let good = asking.to_json();
    assert!(good.contains(r#""kind": "number""#), "{good}");
    assert!(good.contains(r#""quantity": "critical_x0""#), "{good}");
    assert_eq!(Sequence::from_json(&good).unwrap(), asking);
    // A finding on a question that asks for no cause.
    let finding = good
        .replace(r#""kind": "number""#, r#""kind": "fate""#)
        .replace(
            r#""quantity": "critical_x0""#,
            r#""finding": "table4_after_minimum""#,
        );
    let e = Sequence::from_json(&finding).unwrap_err();
    assert!(
        matches!(&e, SceneError::Json { message, .. } if message.contains("only a question of kind “cause”")),
        "{e}"
    );
    for (from, to, says) in [
        (
            r#""kind": "number""#,
            r#""kind": "fate""#,
            "only a question of kind",
        ),
        (
            r#""quantity": "critical_x0""#,
            r#""q": 1"#,
            "needs a “quantity”",
        ),
        (
            r#""kind": "number""#,
            r#""kind": "guess""#,
            "unknown variant",
        ),
        (
            r#""kind": "number""#,
            r#""kind": "cause""#,
            "needs a “finding”",
        ),
    ] {
        let e = Sequence::from_json(&good.replace(from, to)).unwrap_err();
        assert!(
            matches!(&e, SceneError::Json { message, .. } if message.contains(says)),
            "{to}: {e}"
        );
    }
}

/// Contract: a damaged code is an error, not a panic, whatever the damage.
#[test]
fn damaged_codes_are_errors() {
    let good = Sequence::new("a", "t", vec![scene("order=2")]).to_code();
    assert!(Sequence::from_code(&good).is_ok());
    assert!(matches!(
        Sequence::from_code("%%%"),
        Err(SceneError::Code(_))
    ));
    assert!(matches!(
        Sequence::from_code("aGVsbG8"),
        Err(SceneError::Code(_))
    ));
    let cut = &good[..good.len() / 2];
    assert!(Sequence::from_code(cut).is_err());
}

fn text() -> impl Strategy<Value = String> {
    // Any characters, including quotes, newlines, `&`, `#` and non-ASCII.
    proptest::collection::vec(any::<char>(), 0..60).prop_map(|c| c.into_iter().collect())
}

fn arb_scene() -> impl Strategy<Value = Scene> {
    let links = prop_oneof![
        Just("order=3&h=2e-5&v=0.02&x0=1.4e-4".to_owned()),
        Just("order=2&h=1e-4&manual=1&k=1000&t=0.004&tab=motion".to_owned()),
        (1e-6f64..1e-3, 0.0f64..0.05).prop_map(|(h, v)| format!("h={h}&v={v}&tab=phase")),
    ];
    let ask = prop_oneof![
        Just(Ask::Fate),
        Just(Ask::Boundary),
        Just(Ask::Number {
            quantity: Quantity::CycleAmplitude
        }),
        Just(Ask::Number {
            quantity: Quantity::CriticalX0
        }),
        Just(Ask::Cause {
            finding: Finding::Table4AfterMinimum
        }),
    ];
    let camera = (-3.0f64..3.0, -1.5f64..1.5, 0.2f64..5.0).prop_map(|(yaw, pitch, zoom)| Camera {
        yaw,
        pitch,
        zoom,
    });
    (
        (text(), text(), text(), links),
        proptest::option::of(camera),
        (
            any::<bool>(),
            any::<bool>(),
            proptest::option::of(prop_oneof![Just(FigureSet::Fig9), Just(FigureSet::Fig15)]),
        ),
        proptest::option::of(prop_oneof![
            Just(Pace::Slow),
            Just(Pace::Normal),
            Just(Pace::Fast)
        ]),
        (proptest::option::of((text(), ask)), any::<bool>()),
    )
        .prop_map(
            |((title, caption, details, link), camera, (c, r, pin), pace, (q, overlay))| Scene {
                title,
                caption,
                details,
                link,
                camera,
                panels: Panels {
                    controls: c,
                    readouts: r,
                },
                pin,
                pace,
                question: q.map(|(prompt, ask)| Question { prompt, ask }),
                overlay: overlay.then_some(Overlay::Table4),
            },
        )
}

proptest! {
    /// Contract: a sequence written as a file or as a link code reads back equal.
    #[test]
    fn file_and_code_round_trip(
        scenes in proptest::collection::vec(arb_scene(), 1..6),
        title in text(),
        summary in text(),
    ) {
        let mut seq = Sequence::new("my-lecture-1", &title, scenes);
        seq.summary = summary;
        prop_assert_eq!(Sequence::from_json(&seq.to_json()), Ok(seq.clone()));
        let code = seq.to_code();
        prop_assert!(code.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_'));
        prop_assert_eq!(Sequence::from_code(&code), Ok(seq));
    }

    /// Contract: any text given as a code is refused or read, never a panic.
    #[test]
    fn any_code_is_read_or_refused(code in "[A-Za-z0-9_%=-]{0,200}") {
        let _ = Sequence::from_code(&code);
    }
}
