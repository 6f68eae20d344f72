//! Contract: the source tree is laid out as ARCHITECTURE.md says.
//! - A folder per crate: no crate's manifest points outside its folder (`[lib] path`,
//!   a dependency's `path`, a build script), and the crates depend only downwards
//!   (the engine on none of the others, the core on the engine, the command line on those
//!   two, the app on all).
//! - The command line compiles no GUI: no egui, eframe, wgpu, winit or X11 crate is among
//!   what `hydroservo-cli` depends on (Cargo.lock's closure of its dependencies, every
//!   platform's).
//! - No import circles: across the crates, no module names something of a module that,
//!   directly or through others, names something of it (a module's own children and its
//!   ancestors do not count: a parent declares its children, and a child may use what its
//!   parent's file defines).
//! - The floors look only down: the engine (`sim`) names nothing of the core, the CLI or
//!   the app, the core nothing of the CLI or the app, the CLI nothing of the app.
//! - No two floors define a type of the same name.
//! - Every path of the repository and every module path of the crates that the README,
//!   ARCHITECTURE.md and `docs/` name exists.
//!
//! The module graph is read from the source text (`use` trees and `crate::`, `super::`,
//! `self::` paths and the crates' names, resolved through the `pub use` re-exports of
//! each module); comments and string literals are left out.

// Native only: it reads the source tree.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// A module's path from the tree's root: its floor, then its path in its crate
/// (`["core", "session", "teach"]`).
type ModPath = Vec<String>;

/// The crates of the workspace: the folder of each (from the root), its name as code
/// names it, and its floor (the first segment of its modules' paths), bottom up.
const CRATES: [(&str, &str, &str); 6] = [
    ("crates/hydroservo-sim", "hydroservo_sim", "sim"),
    ("crates/hydroservo-fmu", "hydroservo_fmu", "fmu"),
    ("crates/hydroservo-core", "hydroservo_core", "core"),
    ("crates/hydroservo-cli", "hydroservo_cli", "cli"),
    ("crates/hydroservo-py", "hydroservo_native", "py"),
    (".", "hydroservo", "app"),
];

/// Which crates each crate may depend on (normal and build dependencies; the app's tests
/// may use the command line as a dev-dependency).
const MAY_DEPEND_ON: [(&str, &[&str]); 6] = [
    ("hydroservo-sim", &[]),
    // The FMU: the engine alone.
    ("hydroservo-fmu", &["hydroservo-sim"]),
    ("hydroservo-core", &["hydroservo-sim"]),
    ("hydroservo-cli", &["hydroservo-sim", "hydroservo-core"]),
    // The Python package: the engine, the core and the command line's JSON.
    (
        "hydroservo-py",
        &["hydroservo-sim", "hydroservo-core", "hydroservo-cli"],
    ),
    (
        "hydroservo",
        &["hydroservo-sim", "hydroservo-core", "hydroservo-cli"],
    ),
];

/// Every module of the crates: their files' text with comments and strings blanked.
struct Crate {
    modules: BTreeMap<ModPath, String>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The floor whose crate code names `name` (`hydroservo_core` → `core`).
fn floor_of_crate(name: &str) -> Option<&'static str> {
    CRATES
        .iter()
        .find(|(_, n, _)| *n == name)
        .map(|(_, _, f)| *f)
}

impl Crate {
    /// Every crate of the workspace under `root`, each as its floor.
    fn read() -> Self {
        let mut modules = BTreeMap::new();
        for (dir, _, floor) in CRATES {
            let src = root().join(dir).join("src");
            let mut stack = vec![src.clone()];
            while let Some(dir) = stack.pop() {
                for entry in fs::read_dir(&dir).unwrap() {
                    let path = entry.unwrap().path();
                    if path.is_dir() {
                        stack.push(path);
                        continue;
                    }
                    if path.extension().is_none_or(|e| e != "rs") {
                        continue;
                    }
                    let rel = path.strip_prefix(&src).unwrap();
                    // The binaries are crates of their own.
                    if rel == Path::new("main.rs") || rel.starts_with("bin") {
                        continue;
                    }
                    let mut parts: ModPath = vec![floor.to_owned()];
                    parts.extend(
                        rel.iter()
                            .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_owned()),
                    );
                    if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
                        parts.pop();
                    }
                    let text = fs::read_to_string(&path).unwrap();
                    modules.insert(parts, blank(&text));
                }
            }
        }
        Self { modules }
    }

    fn is_module(&self, m: &[String]) -> bool {
        self.modules.contains_key(m)
    }

    /// The names `m` re-exports (`pub use a::b::{C, D}`), each with the path it names.
    fn reexports(&self, m: &[String]) -> Vec<(String, Vec<String>)> {
        let Some(text) = self.modules.get(m) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for (is_pub, tree) in use_trees(text) {
            if is_pub {
                for (path, alias) in expand_named(&tree) {
                    let name = match (alias, path.last().map(String::as_str)) {
                        (Some(alias), _) => alias,
                        (None, Some("self")) if path.len() >= 2 => path[path.len() - 2].clone(),
                        (None, Some(n)) => n.to_owned(),
                        (None, None) => continue,
                    };
                    out.push((name, path));
                }
            }
        }
        out
    }

    /// The module that `path`, named in module `cur` (with inline modules `inline` inside
    /// it), refers to; `None` for a crate outside the workspace.
    fn resolve(&self, cur: &[String], inline: &[String], path: &[String]) -> Option<ModPath> {
        let mut here: ModPath = cur.iter().chain(inline).cloned().collect();
        let mut rest = path;
        match rest.first().map(String::as_str) {
            Some("crate") => {
                here.truncate(1);
                rest = &rest[1..];
            }
            Some(name) if floor_of_crate(name).is_some() => {
                here = vec![floor_of_crate(name)?.to_owned()];
                rest = &rest[1..];
            }
            Some("self") => rest = &rest[1..],
            Some("super") => {
                while rest.first().is_some_and(|s| s == "super") {
                    here.pop()?;
                    rest = &rest[1..];
                }
            }
            Some(first) => {
                let mut child = here.clone();
                child.push(first.to_owned());
                if !self.is_module(&child) {
                    return None;
                }
            }
            None => return None,
        }
        // An inline module (`mod tests`) is part of its file.
        while !here.is_empty() && !self.is_module(&here) {
            here.pop();
        }
        self.walk(here, rest, 0)
    }

    /// Follows `rest` down from module `m`, through re-exports.
    fn walk(&self, mut m: ModPath, rest: &[String], depth: usize) -> Option<ModPath> {
        for (i, seg) in rest.iter().enumerate() {
            let mut child = m.clone();
            child.push(seg.clone());
            if self.is_module(&child) {
                m = child;
                continue;
            }
            if depth < 8
                && let Some((_, target)) = self.reexports(&m).into_iter().find(|(n, _)| n == seg)
            {
                // The re-export's path is relative to `m` itself.
                let resolved = self.resolve(&m, &[], &target)?;
                return self.walk(resolved, &rest[i + 1..], depth + 1).or(Some(m));
            }
            return Some(m);
        }
        Some(m)
    }

    /// Every module each module names (without itself, its ancestors and its children).
    fn graph(&self) -> BTreeMap<ModPath, BTreeSet<ModPath>> {
        let mut graph = BTreeMap::new();
        for (m, text) in &self.modules {
            let mut to = BTreeSet::new();
            for (inline, path) in paths(text) {
                if let Some(target) = self.resolve(m, &inline, &path)
                    && !target.is_empty()
                    && !m.starts_with(&target)
                    && !target.starts_with(m)
                {
                    to.insert(target);
                }
            }
            graph.insert(m.clone(), to);
        }
        graph
    }
}

/// `text` with comments, string and character literals replaced by spaces (lines kept).
fn blank(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let keep = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            loop {
                if i >= c.len() {
                    break;
                }
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(keep(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r' && (next == Some('#') || next == Some('"')) && !ident_before(&c, i) {
            // A raw string: r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            while j < c.len() {
                if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for &ch in &c[i..j.min(c.len())] {
                out.push(keep(ch));
            }
            i = j;
        } else if c[i] == '"' {
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(keep(c[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c[i] == '\'' {
            // A character literal ('a', '\n', '\u{..}'), or a lifetime ('a), kept.
            let end = if next == Some('\\') {
                (i + 2..c.len()).find(|&j| c[j] == '\'')
            } else if c.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            if let Some(e) = end {
                for _ in i..=e {
                    out.push(' ');
                }
                i = e + 1;
            } else {
                out.push('\'');
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn ident_before(c: &[char], i: usize) -> bool {
    i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_')
}

/// The `use` trees of a module's text (`pub` or not), without `use` and `;`.
fn use_trees(text: &str) -> Vec<(bool, String)> {
    let mut out = Vec::new();
    let words: Vec<&str> = text.split_inclusive(';').collect();
    for stmt in words {
        // The statement is the text after the last `use` keyword at a word boundary.
        let Some(pos) = find_word(stmt, "use") else {
            continue;
        };
        let before = stmt[..pos].trim_end();
        let is_pub = before.ends_with("pub") || before.ends_with(')') && before.contains("pub(");
        let tree = stmt[pos + 3..].trim_end_matches(';').trim();
        out.push((is_pub, tree.to_owned()));
    }
    out
}

/// The byte position of the last `word` standing alone in `text`.
fn find_word(text: &str, word: &str) -> Option<usize> {
    let b = text.as_bytes();
    let is_id = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    text.rmatch_indices(word).map(|(p, _)| p).find(|&p| {
        (p == 0 || !is_id(b[p - 1]))
            && b.get(p + word.len())
                .is_some_and(|&c| c.is_ascii_whitespace())
    })
}

/// The paths of a use tree (`a::{b, c::{d, self}}` → `a::b`, `a::c::d`, `a::c::self`),
/// without `as` renames.
fn expand(tree: &str) -> Vec<Vec<String>> {
    expand_named(tree).into_iter().map(|(p, _)| p).collect()
}

/// The paths of a use tree, each with the name it is renamed to (`a::B as C` → `C`).
fn expand_named(tree: &str) -> Vec<(Vec<String>, Option<String>)> {
    // Each token joined to the next, `as` marked: `a::{B as C}` → `a::{B@C}`.
    let tree: String = tokenize(tree)
        .into_iter()
        .map(|t| if t == "as" { "@".to_owned() } else { t })
        .collect();
    let mut out = Vec::new();
    expand_into(&tree, &mut Vec::new(), &mut out);
    out
}

fn expand_into(tree: &str, prefix: &mut Vec<String>, out: &mut Vec<(Vec<String>, Option<String>)>) {
    if let Some(open) = tree.find('{') {
        let head = &tree[..open];
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let n = prefix.len();
        prefix.extend(
            head.split("::")
                .filter(|s| !s.is_empty())
                .map(str::to_owned),
        );
        for part in split_top(inner) {
            expand_into(part, prefix, out);
        }
        prefix.truncate(n);
    } else {
        let mut parts = tree.split('@');
        let plain = parts.next().unwrap_or(tree);
        let alias = parts.next().filter(|a| !a.is_empty()).map(str::to_owned);
        let mut p = prefix.clone();
        p.extend(
            plain
                .split("::")
                .filter(|s| !s.is_empty())
                .map(str::to_owned),
        );
        if !p.is_empty() && p.last().is_some_and(|l| l != "*") {
            out.push((p, alias));
        }
    }
}

/// `a, b::{c, d}, e` split at its top-level commas.
fn split_top(s: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    if start < s.len() {
        out.push(&s[start..]);
    }
    out.into_iter().filter(|p| !p.is_empty()).collect()
}

/// Every path a module's text names: its `use` trees and the `crate::`, `super::` and
/// `self::` paths in its code, each with the inline modules (`mod tests { … }`) it is in.
fn paths(text: &str) -> Vec<(Vec<String>, Vec<String>)> {
    let mut out = Vec::new();
    let tokens = tokenize(text);
    // Inline modules: (name, the brace depth inside them).
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < tokens.len() {
        let t = tokens[i].as_str();
        match t {
            "{" => depth += 1,
            "}" => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d > depth) {
                    inline.pop();
                }
            }
            "mod" if tokens.get(i + 2).is_some_and(|t| t == "{") => {
                inline.push((tokens[i + 1].clone(), depth + 1));
            }
            "use" => {
                let mut tree = String::new();
                let mut j = i + 1;
                while j < tokens.len() && tokens[j] != ";" {
                    tree.push_str(&tokens[j]);
                    tree.push(' ');
                    j += 1;
                }
                let names: Vec<String> = inline.iter().map(|(n, _)| n.clone()).collect();
                for p in expand(&tree) {
                    out.push((names.clone(), p));
                }
                i = j;
            }
            w if (matches!(w, "crate" | "super" | "self") || floor_of_crate(w).is_some())
                && tokens.get(i + 1).is_some_and(|t| t == "::")
                && (i == 0 || tokens[i - 1] != "::") =>
            {
                let mut p = vec![t.to_owned()];
                let mut j = i + 1;
                while tokens.get(j).is_some_and(|t| t == "::")
                    && tokens
                        .get(j + 1)
                        .is_some_and(|t| t.chars().all(|c| c.is_alphanumeric() || c == '_'))
                {
                    p.push(tokens[j + 1].clone());
                    j += 2;
                }
                let names: Vec<String> = inline.iter().map(|(n, _)| n.clone()).collect();
                out.push((names, p));
                i = j;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// Identifiers, `::` and single punctuation characters.
fn tokenize(text: &str) -> Vec<String> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_alphanumeric() || c[i] == '_' {
            let s = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(c[s..i].iter().collect());
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            out.push("::".to_owned());
            i += 2;
        } else if c[i].is_whitespace() {
            i += 1;
        } else {
            out.push(c[i].to_string());
            i += 1;
        }
    }
    out
}

/// The circles of a graph: each strongly connected set of two or more modules.
fn circles(graph: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Vec<Vec<ModPath>> {
    // Tarjan's algorithm, iteratively small enough to recurse: the crate has ~100 modules.
    struct State<'g> {
        graph: &'g BTreeMap<ModPath, BTreeSet<ModPath>>,
        index: BTreeMap<&'g ModPath, usize>,
        low: BTreeMap<&'g ModPath, usize>,
        stack: Vec<&'g ModPath>,
        on: BTreeSet<&'g ModPath>,
        out: Vec<Vec<ModPath>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g ModPath) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            let Some((w, _)) = s.graph.get_key_value(w) else {
                continue;
            };
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut set = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                set.push(w.clone());
                if w == v {
                    break;
                }
            }
            if set.len() > 1 {
                set.sort();
                s.out.push(set);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

/// The graph with each module's edges to modules outside `m`'s ancestry collapsed: an
/// edge from `a::b::c` to `a::d::e` is an edge between the siblings `a::b` and `a::d`
/// as well (a circle between two folders is a circle).
fn with_folders(
    graph: &BTreeMap<ModPath, BTreeSet<ModPath>>,
) -> BTreeMap<ModPath, BTreeSet<ModPath>> {
    let mut out: BTreeMap<ModPath, BTreeSet<ModPath>> = graph.clone();
    for (from, tos) in graph {
        for to in tos {
            let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
            if common < from.len() && common < to.len() {
                let a = from[..=common].to_vec();
                let b = to[..=common].to_vec();
                if a != b {
                    out.entry(a).or_default().insert(b);
                }
            }
        }
    }
    out
}

fn name(m: &[String]) -> String {
    m.join("::")
}

#[test]
fn no_import_circles() {
    let krate = Crate::read();
    let graph = with_folders(&krate.graph());
    let found = circles(&graph);
    let words: Vec<String> = found
        .iter()
        .map(|set| {
            let names: Vec<String> = set.iter().map(|m| name(m)).collect();
            names.join(" ↔ ")
        })
        .collect();
    assert!(
        found.is_empty(),
        "{} import circle(s):\n{}",
        found.len(),
        words.join("\n")
    );
}

#[test]
fn the_floors_look_only_down() {
    let krate = Crate::read();
    let below: BTreeMap<&str, &[&str]> = BTreeMap::from([
        ("sim", &["fmu", "core", "cli", "py", "app"][..]),
        ("fmu", &["core", "cli", "py", "app"][..]),
        ("core", &["cli", "py", "app"][..]),
        ("cli", &["py", "app"][..]),
        ("py", &["app"][..]),
    ]);
    let mut wrong = Vec::new();
    for (from, tos) in krate.graph() {
        let Some(forbidden) = from.first().and_then(|f| below.get(f.as_str())) else {
            continue;
        };
        for to in tos {
            if to.first().is_some_and(|t| forbidden.contains(&t.as_str())) {
                wrong.push(format!("{} names {}", name(&from), name(&to)));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The graph reader finds what it should: a circle written into a small tree, the edges
/// of `use` trees, re-exports (renamed ones too) and inline paths, a path that names
/// another crate of the workspace, and nothing from comments or strings.
#[test]
fn the_reader_finds_circles() {
    let m = |s: &str| s.split("::").map(str::to_owned).collect::<ModPath>();
    let modules = BTreeMap::from([
        (m("sim"), blank("pub mod a; pub mod b;")),
        (
            m("sim::a"),
            blank("pub mod x; pub mod y; pub use x::Thing;"),
        ),
        (
            m("sim::a::x"),
            blank("use super::y::{self, Other as O};\npub struct Thing;"),
        ),
        (
            m("sim::a::y"),
            blank(
                "// crate::b::Nothing\nconst S: &str = \"crate::b::Z\";\nfn f() { let _ = crate::a::Thing; }",
            ),
        ),
        (
            m("sim::b"),
            blank("mod tests { use super::*; fn g() { self::h(); } }"),
        ),
        (
            m("core"),
            blank("pub mod s; pub use hydroservo_sim::a as engine;"),
        ),
        (
            m("core::s"),
            blank("fn f() { let _ = hydroservo_sim::b::g(); let _ = crate::engine::Thing; }"),
        ),
    ]);
    let krate = Crate { modules };
    let g = krate.graph();
    assert_eq!(g[&m("sim::a::x")], BTreeSet::from([m("sim::a::y")]));
    assert_eq!(
        g[&m("sim::a::y")],
        BTreeSet::from([m("sim::a::x")]),
        "through the re-export"
    );
    assert!(g[&m("sim::b")].is_empty());
    assert_eq!(
        g[&m("core::s")],
        BTreeSet::from([m("sim::b"), m("sim::a::x")]),
        "another crate, inline and through a renamed re-export"
    );
    assert_eq!(circles(&g), vec![vec![m("sim::a::x"), m("sim::a::y")]]);
}

/// One name, one type: no two floors define a type (struct, enum, type alias, trait) of
/// the same name, so that `Scene` or `Scenario` says which it is wherever it is read.
#[test]
fn no_two_types_of_one_name_across_floors() {
    let krate = Crate::read();
    let twice = types_on_two_floors(&krate);
    assert!(
        twice.is_empty(),
        "types named alike on two floors:\n{}",
        twice.join("\n")
    );
}

/// The types (struct, enum, type alias, trait) a module's text defines as items: not the
/// associated types of an `impl` or a trait, which name a trait's part, not a type.
fn defined_types(text: &str) -> Vec<String> {
    let kinds = ["struct", "enum", "type", "trait"];
    let tokens = tokenize(text);
    let mut out = Vec::new();
    let mut depth = 0usize;
    // The depth inside the impl or trait block being skipped, and whether a header waits
    // for its `{`.
    let mut skip: Option<usize> = None;
    let mut header = false;
    for (i, tok) in tokens.iter().enumerate() {
        let before = if i == 0 { ";" } else { tokens[i - 1].as_str() };
        let item_start = matches!(before, "pub" | ")" | "}" | ";" | "]" | "{" | "unsafe");
        match tok.as_str() {
            "{" => {
                depth += 1;
                if header {
                    header = false;
                    skip = Some(depth);
                }
            }
            "}" => {
                if skip == Some(depth) {
                    skip = None;
                }
                depth = depth.saturating_sub(1);
            }
            ";" if header => header = false, // `trait X = …;`, `impl X for Y;` do not open
            _ if skip.is_some() => {}
            "impl" if item_start => header = true,
            k if kinds.contains(&k) && item_start => {
                if let Some(n) = tokens.get(i + 1)
                    && n.chars().next().is_some_and(char::is_uppercase)
                {
                    out.push(n.clone());
                }
                header = k == "trait";
            }
            _ => {}
        }
    }
    out
}

/// Each type name defined on more than one floor, with the modules defining it.
fn types_on_two_floors(krate: &Crate) -> Vec<String> {
    let mut by_name: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, text) in &krate.modules {
        if m.is_empty() {
            continue;
        }
        for n in defined_types(text) {
            by_name.entry(n).or_default().insert(name(m));
        }
    }
    let floor_of = |m: &String| m.split("::").next().unwrap_or("").to_owned();
    let twice: Vec<String> = by_name
        .iter()
        .filter(|(_, ms)| ms.iter().map(floor_of).collect::<BTreeSet<_>>().len() > 1)
        .map(|(n, ms)| format!("{n}: {}", ms.iter().cloned().collect::<Vec<_>>().join(", ")))
        .collect();
    twice
}

/// The type reader counts items, not a trait's associated types, on a small tree.
#[test]
fn the_type_reader_counts_items_only() {
    let m = |s: &str| s.split("::").map(str::to_owned).collect::<ModPath>();
    let text = "pub struct Same;\nimpl Problem for P { type Storage = X; fn f() {} }\n\
                trait Q { type Item; }\nenum Own { A }";
    let modules = BTreeMap::from([
        (m("sim::a"), blank(text)),
        (m("core::b"), blank(&text.replace("Own", "Other"))),
    ]);
    assert_eq!(defined_types(text), ["Same", "Q", "Own"]);
    assert_eq!(
        types_on_two_floors(&Crate { modules }),
        ["Q: core::b, sim::a", "Same: core::b, sim::a"]
    );
}

/// Where the docs name a path of the repository (`src/ui/hook.rs`) or a module path of the
/// library (`session::studies::spec`), it exists.
#[test]
fn the_docs_name_what_exists() {
    let krate = Crate::read();
    // Cargo.toml's comments name modules too.
    let mut docs: Vec<PathBuf> = vec![
        root().join("README.md"),
        root().join("ARCHITECTURE.md"),
        root().join("Cargo.toml"),
    ];
    docs.extend(
        CRATES
            .iter()
            .filter(|(dir, _, _)| *dir != ".")
            .map(|(dir, _, _)| root().join(dir).join("Cargo.toml")),
    );
    docs.sort();
    docs.dedup();
    if let Ok(dir) = fs::read_dir(root().join("docs")) {
        let mut more: Vec<PathBuf> = dir
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "md"))
            .collect();
        more.sort();
        docs.extend(more);
    }
    let names = defined_names(&krate);
    let mut missing = Vec::new();
    for doc in &docs {
        let text = fs::read_to_string(doc).unwrap();
        let base = doc.parent().unwrap();
        for item in named_in(&text) {
            let doc_name = doc.strip_prefix(root()).unwrap().display().to_string();
            match item {
                Named::File(p) => {
                    let here = base.join(&p);
                    if !root().join(&p).exists() && !here.exists() {
                        missing.push(format!("{doc_name}: the file {p}"));
                    }
                }
                Named::Module(segs) => {
                    if !module_path_exists(&krate, &names, &segs) {
                        missing.push(format!("{doc_name}: {}", segs.join("::")));
                    }
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "named but missing:\n{}",
        missing.join("\n")
    );
}

enum Named {
    File(String),
    Module(Vec<String>),
}

/// The paths in a Markdown text: in backticks, and the targets of links.
fn named_in(text: &str) -> Vec<Named> {
    let mut out = Vec::new();
    let mut spans: Vec<String> = text
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect();
    // Markdown links: [words](target).
    for (i, _) in text.match_indices("](") {
        let rest = &text[i + 2..];
        if let Some(end) = rest.find(')') {
            let target = &rest[..end];
            if !target.contains("://") && !target.starts_with('#') {
                spans.push(target.split('#').next().unwrap_or("").to_owned());
            }
        }
    }
    let top = [
        "src/", "crates/", "tests/", "scripts/", "docs/", "assets/", "benches/", ".ci/", ".github/",
    ];
    for span in spans {
        let s = span.trim();
        if s.contains(char::is_whitespace) || s.contains(['{', '*', '…', '<']) {
            continue;
        }
        if top.iter().any(|t| s.starts_with(t))
            || [
                "README.md",
                "ARCHITECTURE.md",
                "Cargo.toml",
                "Trunk.toml",
                "index.html",
            ]
            .contains(&s)
            || Path::new(s).extension().is_some_and(|e| e == "md") && !s.contains("::")
        {
            out.push(Named::File(s.trim_end_matches('/').to_owned()));
        } else if s.contains("::") {
            let p = s.trim_start_matches("crate::").trim_end_matches("()");
            let segs: Vec<String> = p.split("::").map(str::to_owned).collect();
            if segs.first().is_some_and(|f| docs_root(f).is_some())
                && segs
                    .iter()
                    .all(|s| !s.is_empty() && s.chars().all(|c| c.is_alphanumeric() || c == '_'))
            {
                out.push(Named::Module(segs));
            }
        }
    }
    out
}

/// Every item and function name the crate defines or re-exports, by module.
fn defined_names(krate: &Crate) -> BTreeMap<ModPath, BTreeSet<String>> {
    let kinds = [
        "fn", "struct", "enum", "const", "type", "trait", "mod", "static",
    ];
    let mut out = BTreeMap::new();
    for (m, text) in &krate.modules {
        let tokens = tokenize(text);
        let mut names = BTreeSet::new();
        for w in tokens.windows(2) {
            if kinds.contains(&w[0].as_str()) {
                names.insert(w[1].clone());
            }
        }
        // Enum variants and fields are names too: any identifier followed by `,` `(` `{`
        // or `:` at the start of a line is close enough for docs that name `Tab::Analysis`.
        for line in text.lines() {
            let t = line.trim_start().trim_start_matches("pub ");
            let id: String = t
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !id.is_empty() {
                names.insert(id);
            }
        }
        for (n, _) in krate.reexports(m) {
            names.insert(n);
        }
        out.insert(m.clone(), names);
    }
    out
}

/// The module of the tree that a path in the docs starts from: a crate's name
/// (`hydroservo_core`) or a module's short name as the app re-exports it (`session`,
/// `fit`, `sim`, `ui`; `cli` for the command line's crate).
fn docs_root(first: &str) -> Option<ModPath> {
    let p = |s: &[&str]| Some(s.iter().map(|s| (*s).to_owned()).collect());
    match first {
        "sim" | "hydroservo_sim" => p(&["sim"]),
        "session" => p(&["core", "session"]),
        "fit" => p(&["core", "fit"]),
        "ui" => p(&["app", "ui"]),
        "cli" | "hydroservo_cli" => p(&["cli"]),
        "hydroservo_core" => p(&["core"]),
        "hydroservo" => p(&["app"]),
        _ => None,
    }
}

/// Whether `segs` (`session::studies::spec`, `session::Run::restart_coarse`,
/// `hydroservo::fit::joint`) names a module of the tree followed by names it defines.
fn module_path_exists(
    krate: &Crate,
    names: &BTreeMap<ModPath, BTreeSet<String>>,
    segs: &[String],
) -> bool {
    // `hydroservo::session::…` is the app's re-export of the core's module.
    let (mut m, mut i) = match (segs.first().map(String::as_str), segs.get(1)) {
        (Some("hydroservo"), Some(second))
            if matches!(second.as_str(), "sim" | "session" | "fit") =>
        {
            (docs_root(second).unwrap_or_default(), 2)
        }
        (Some(first), _) => (docs_root(first).unwrap_or_default(), 1),
        (None, _) => return false,
    };
    while i < segs.len() {
        let mut child = m.clone();
        child.push(segs[i].clone());
        if krate.is_module(&child) {
            m = child;
            i += 1;
        } else {
            break;
        }
    }
    if m.is_empty() {
        return false;
    }
    // What is left: an item of `m` (or re-exported by it), then names defined anywhere in
    // the crate (a method of that type, a variant, a field).
    let anywhere = |n: &str| names.values().any(|set| set.contains(n));
    match segs.get(i) {
        None => true,
        Some(first) => {
            names.get(&m).is_some_and(|set| set.contains(first))
                && segs[i + 1..].iter().all(|n| anywhere(n))
        }
    }
}

/// What a manifest names outside its folder: each path it gives (`[lib] path`, a
/// dependency's `path`, `build`, `readme`, `license-file`, `workspace`) that, taken from
/// the manifest's folder, leaves it.
fn paths_outside(manifest: &toml::Table) -> Vec<String> {
    fn walk(v: &toml::Value, key: &str, at: &str, out: &mut Vec<(String, String)>) {
        match v {
            toml::Value::String(s)
                if matches!(
                    key,
                    "path" | "build" | "readme" | "license-file" | "workspace"
                ) =>
            {
                out.push((at.to_owned(), s.clone()));
            }
            toml::Value::Table(t) => {
                for (k, v) in t {
                    walk(v, k, &format!("{at}.{k}"), out);
                }
            }
            toml::Value::Array(a) => {
                for v in a {
                    walk(v, key, at, out);
                }
            }
            _ => {}
        }
    }
    let mut found = Vec::new();
    for (k, v) in manifest {
        walk(v, k, k, &mut found);
    }
    let inside = |p: &str| {
        let mut depth = 0i32;
        for part in Path::new(p).components() {
            match part {
                std::path::Component::Normal(_) => depth += 1,
                std::path::Component::ParentDir => depth -= 1,
                std::path::Component::CurDir => {}
                _ => return false, // an absolute path
            }
            if depth < 0 {
                return false;
            }
        }
        true
    };
    found
        .into_iter()
        .filter(|(_, p)| !inside(p))
        .map(|(at, p)| format!("{at} = {p:?}"))
        .collect()
}

/// The manifest of the crate in `dir`, read.
fn manifest(dir: &Path) -> toml::Table {
    let text = fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    text.parse()
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
}

/// Contract: each crate is a folder of its own: no manifest points outside its folder.
#[test]
fn no_manifest_points_outside_its_folder() {
    let mut wrong = Vec::new();
    for (dir, _, _) in CRATES {
        let dir = root().join(dir);
        for p in paths_outside(&manifest(&dir)) {
            wrong.push(format!("{}/Cargo.toml: {p}", dir.display()));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The manifest reader flags what it should, on a small tree: a `[lib] path` and a
/// dependency's path that leave the crate's folder, and not the paths inside it.
#[test]
fn the_manifest_reader_finds_a_path_outside() {
    let dir = std::env::temp_dir().join(format!("hydroservo-layout-{}", std::process::id()));
    let krate = dir.join("crates/small");
    fs::create_dir_all(krate.join("src")).unwrap();
    fs::write(
        krate.join("Cargo.toml"),
        r#"[package]
name = "small"
build = "build.rs"

[lib]
path = "../../src/small.rs"

[dependencies]
inside = { path = "vendor/inside" }
outside = { path = "../other" }
shared.workspace = true

[[bench]]
name = "b"
path = "benches/./b.rs"
"#,
    )
    .unwrap();
    let found = paths_outside(&manifest(&krate));
    fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        found,
        vec![
            r#"dependencies.outside.path = "../other""#.to_owned(),
            r#"lib.path = "../../src/small.rs""#.to_owned(),
        ]
    );
}

/// The workspace crates a manifest depends on (normal and build dependencies, every
/// platform's; not dev-dependencies), by package name.
fn workspace_deps(m: &toml::Table) -> BTreeSet<String> {
    let ours: BTreeSet<String> = MAY_DEPEND_ON.iter().map(|(n, _)| (*n).to_owned()).collect();
    let mut tables: Vec<&toml::Table> = Vec::new();
    for key in ["dependencies", "build-dependencies"] {
        if let Some(t) = m.get(key).and_then(toml::Value::as_table) {
            tables.push(t);
        }
        if let Some(targets) = m.get("target").and_then(toml::Value::as_table) {
            for target in targets.values() {
                if let Some(t) = target.get(key).and_then(toml::Value::as_table) {
                    tables.push(t);
                }
            }
        }
    }
    tables
        .into_iter()
        .flat_map(|t| t.keys().cloned())
        .filter(|k| ours.contains(k))
        .collect()
}

/// Contract: the crates depend only downwards (the engine on none of the others, the core
/// on the engine, the command line on the two, the app on every one).
#[test]
fn the_crates_depend_only_downwards() {
    let mut wrong = Vec::new();
    for ((dir, _, _), (name, may)) in CRATES.iter().zip(MAY_DEPEND_ON) {
        let m = manifest(&root().join(dir));
        let package = m["package"]["name"].as_str().unwrap();
        assert_eq!(package, name, "{dir} holds {package}");
        for dep in workspace_deps(&m) {
            if !may.contains(&dep.as_str()) {
                wrong.push(format!("{name} depends on {dep}"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Every package that `package` depends on, directly or not, as Cargo.lock records them
/// (the dependencies of every platform and feature the workspace resolves).
fn lock_closure(lock: &toml::Table, package: &str) -> BTreeSet<String> {
    let packages = lock["package"].as_array().unwrap();
    let deps_of = |name: &str| -> Vec<String> {
        packages
            .iter()
            .filter(|p| p["name"].as_str() == Some(name))
            .flat_map(|p| {
                p.get("dependencies")
                    .and_then(toml::Value::as_array)
                    .into_iter()
                    .flatten()
                    // "name" or "name version" when two versions are locked.
                    .filter_map(|d| d.as_str()?.split(' ').next().map(str::to_owned))
            })
            .collect()
    };
    let mut seen = BTreeSet::new();
    let mut stack = vec![package.to_owned()];
    while let Some(p) = stack.pop() {
        for d in deps_of(&p) {
            if seen.insert(d.clone()) {
                stack.push(d);
            }
        }
    }
    seen
}

/// Whether a package is part of a GUI: egui and its crates, eframe, wgpu, winit, X11.
fn is_gui(name: &str) -> bool {
    [
        "egui",
        "eframe",
        "epaint",
        "emath",
        "wgpu",
        "winit",
        "glutin",
        "x11",
        "accesskit",
    ]
    .iter()
    .any(|g| name.starts_with(g))
        || name.contains("x11")
}

/// Contract: the command line compiles no GUI: nothing of egui, eframe, wgpu, winit or
/// X11 is among its dependencies, on any platform (the app's are, which shows the check
/// reads the lock).
#[test]
fn the_command_line_compiles_no_gui() {
    let lock: toml::Table = fs::read_to_string(root().join("Cargo.lock"))
        .unwrap()
        .parse()
        .unwrap();
    let cli = lock_closure(&lock, "hydroservo-cli");
    assert!(
        cli.contains("hydroservo-core") && cli.contains("clap"),
        "{cli:?}"
    );
    let gui: Vec<&String> = cli.iter().filter(|p| is_gui(p)).collect();
    assert!(gui.is_empty(), "hydroservo-cli depends on {gui:?}");
    // Nor do the FMU and the Python package.
    let fmu = lock_closure(&lock, "hydroservo-fmu");
    assert!(
        fmu.contains("hydroservo-sim") && !fmu.contains("hydroservo-core"),
        "{fmu:?}"
    );
    let gui: Vec<&String> = fmu.iter().filter(|p| is_gui(p)).collect();
    assert!(gui.is_empty(), "hydroservo-fmu depends on {gui:?}");
    let py = lock_closure(&lock, "hydroservo-py");
    assert!(
        py.contains("pyo3") && py.contains("hydroservo-cli"),
        "{py:?}"
    );
    let gui: Vec<&String> = py.iter().filter(|p| is_gui(p)).collect();
    assert!(gui.is_empty(), "hydroservo-py depends on {gui:?}");
    let app = lock_closure(&lock, "hydroservo");
    assert!(
        app.iter().any(|p| is_gui(p)),
        "the app's GUI is in the lock"
    );
}

/// Every source file of the crates (binaries and unit-test files too).
fn source_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for (dir, _, _) in CRATES {
        let mut stack = vec![root().join(dir).join("src")];
        while let Some(d) = stack.pop() {
            for entry in fs::read_dir(&d).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    stack.push(path);
                } else if path.extension().is_some_and(|e| e == "rs") {
                    out.push(path);
                }
            }
        }
    }
    out.sort();
    out
}

/// Most lines a source file may have: past it, a file holds more than one idea.
const MAX_LINES: usize = 600;

/// Contract: no source file of any crate is over [`MAX_LINES`] lines.
#[test]
fn no_source_file_is_over_600_lines() {
    let long: Vec<String> = source_files()
        .into_iter()
        .filter_map(|p| {
            let n = fs::read_to_string(&p).unwrap().lines().count();
            (n > MAX_LINES).then(|| format!("{}: {n} lines", p.display()))
        })
        .collect();
    assert!(long.is_empty(), "{}", long.join("\n"));
}

/// The `Result<_, String>` types in a source text's code: outside comments, strings and
/// its unit tests (from the first `#[cfg(test)]` on), and outside an impl of a trait
/// whose signature asks for one (egui's `DroppedFile`).
fn string_results(text: &str) -> usize {
    let code = blank(text);
    // The unit tests start at the first `#[cfg(test)]` or `#[cfg(all(test, …))]` (not
    // `any(…, test)`, which holds outside the tests too).
    let tests_from = code
        .match_indices("#[cfg(")
        .find(|(i, _)| {
            let attr = &code[*i..code[*i..].find(']').map_or(code.len(), |e| i + e)];
            let words = tokenize(attr);
            words.iter().any(|w| w == "test") && !words.iter().any(|w| w == "any")
        })
        .map_or(code.len(), |(i, _)| i);
    let tokens = tokenize(&code[..tests_from]);
    let mut n = 0;
    for (i, t) in tokens.iter().enumerate() {
        if t != "Result" || tokens.get(i + 1).is_none_or(|t| t != "<") {
            continue;
        }
        // The last argument at the first level of the brackets.
        let mut depth = 0;
        let mut last = Vec::new();
        for t in &tokens[i + 1..] {
            match t.as_str() {
                "<" | "(" | "[" => depth += 1,
                ">" | ")" | "]" => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                "," if depth == 1 => last.clear(),
                _ if depth == 1 => last.push(t.as_str()),
                _ => {}
            }
        }
        if last == ["String"] {
            n += 1;
        }
    }
    n
}

/// Contract: errors are typed end to end: no function of the crates returns
/// `Result<_, String>` (clap's and serde's boundaries take typed errors too).
#[test]
fn no_error_is_a_bare_string() {
    let found: Vec<String> = source_files()
        .into_iter()
        .filter(|p| p.file_name().is_none_or(|n| n != "tests.rs"))
        .filter_map(|p| {
            let n = string_results(&fs::read_to_string(&p).unwrap());
            (n > 0).then(|| format!("{}: {n}", p.display()))
        })
        .collect();
    assert!(
        found.is_empty(),
        "Result<_, String> in:\n{}",
        found.join("\n")
    );
}

/// The reader finds what it should: a bare string error in code, not in a comment, a
/// string, a nested type or a unit test.
#[test]
fn the_string_error_reader_finds_them() {
    let text = "fn a() -> Result<(), String> { todo!() }\n\
                // fn b() -> Result<(), String>\n\
                fn c() -> Result<Vec<String>, Error> { todo!() }\n\
                fn d() -> Result<HashMap<u8, String>, (Value, String)> { todo!() }\n\
                const S: &str = \"Result<(), String>\";\n\
                #[cfg(all(test, unix))]\nmod tests { fn e() -> Result<(), String> { Ok(()) } }";
    assert_eq!(string_results(text), 1);
    let either = "#[cfg(any(unix, test))]\nfn f() -> Result<(), String> { todo!() }";
    assert_eq!(
        string_results(either),
        1,
        "any(…, test) holds outside the tests"
    );
    assert_eq!(string_results("type R = Result<u8, String>;"), 1);
}
