//! Contract: the examples the docs show work as they are shown (the workspace's docs/, read
//! here at the top since they speak of every crate).

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use hydroservo::session::scene::{Ask, Sequence};
use hydroservo::session::teach::Source;
use hydroservo::session::{Link, Session, Settings};

/// Contract: the scene file shown in docs/teaching.md reads as it is, and opens its scene with
/// its question.
#[test]
fn the_documented_example_reads() {
    let readme = include_str!("../docs/teaching.md");
    let start = readme
        .find("```json\n")
        .expect("docs/teaching.md shows a scene file");
    let body = &readme[start + 8..];
    let example = &body[..body.find("```").expect("the block ends")];
    let seq = Sequence::from_json(example).unwrap_or_else(|e| panic!("{e}\n{example}"));
    assert_eq!(seq.scenes.len(), 1);
    let q = seq.scenes[0].question.as_ref().expect("a question");
    assert_eq!(q.ask, Ask::Fate);
    let mut s = Session::new(Settings::default());
    let want = Link::parse(&seq.scenes[0].link, &Link::default()).unwrap();
    s.follow(seq, Source::Shared, 0);
    assert_eq!(*s.bench().settings(), want.settings);
    assert!(
        s.teaching().outcome_hidden(),
        "a fate question hides the run"
    );
}
