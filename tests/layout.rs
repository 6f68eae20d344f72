//! Contract: the source tree is laid out as ARCHITECTURE.md says.
//! - No import circles: within the library, no module names something of a module that,
//!   directly or through others, names something of it (a module's own children and its
//!   ancestors do not count: a parent declares its children, and a child may use what its
//!   parent's file defines).
//! - The floors look only down: `sim` names nothing of `session`, `ui` or `cli`, and
//!   `session` nothing of `ui` or `cli`.
//! - Every path of the repository and every module path of the library that the README,
//!   ARCHITECTURE.md and `docs/` name exists.
//!
//! The module graph is read from the source text (`use` trees and `crate::`, `super::`,
//! `self::` paths, resolved through the `pub use` re-exports of each module); comments and
//! string literals are left out.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// A module's path from the crate root (`["session", "teach"]`).
type ModPath = Vec<String>;

/// The library's modules: their files' text with comments and strings blanked.
struct Crate {
    modules: BTreeMap<ModPath, String>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

impl Crate {
    fn read() -> Self {
        let src = root().join("src");
        let mut modules = BTreeMap::new();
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
                let mut parts: ModPath = rel
                    .iter()
                    .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_owned())
                    .collect();
                if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
                    parts.pop();
                }
                let text = fs::read_to_string(&path).unwrap();
                modules.insert(parts, blank(&text));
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
                for path in expand(&tree) {
                    let name = match path.last().map(String::as_str) {
                        Some("self") if path.len() >= 2 => path[path.len() - 2].clone(),
                        Some(n) => n.to_owned(),
                        None => continue,
                    };
                    out.push((name, path));
                }
            }
        }
        out
    }

    /// The module that `path`, named in module `cur` (with inline modules `inline` inside
    /// it), refers to; `None` for another crate.
    fn resolve(&self, cur: &[String], inline: &[String], path: &[String]) -> Option<ModPath> {
        let mut here: ModPath = cur.iter().chain(inline).cloned().collect();
        let mut rest = path;
        match rest.first().map(String::as_str) {
            Some("crate") => {
                here.clear();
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
    // Each token joined to the next, `as` marked: `a::{B as C}` → `a::{B@C}`.
    let tree: String = tokenize(tree)
        .into_iter()
        .map(|t| if t == "as" { "@".to_owned() } else { t })
        .collect();
    let mut out = Vec::new();
    expand_into(&tree, &mut Vec::new(), &mut out);
    out
}

fn expand_into(tree: &str, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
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
        let plain = tree.split('@').next().unwrap_or(tree);
        let mut p = prefix.clone();
        p.extend(
            plain
                .split("::")
                .filter(|s| !s.is_empty())
                .map(str::to_owned),
        );
        if !p.is_empty() && p.last().is_some_and(|l| l != "*") {
            out.push(p);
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
            "crate" | "super" | "self" if tokens.get(i + 1).is_some_and(|t| t == "::") => {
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
        ("sim", &["session", "ui", "cli"][..]),
        ("session", &["ui", "cli"][..]),
        ("cli", &["ui"][..]),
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
/// of `use` trees, re-exports and inline paths, nothing from comments or strings.
#[test]
fn the_reader_finds_circles() {
    let mut modules = BTreeMap::new();
    let m = |s: &str| s.split("::").map(str::to_owned).collect::<ModPath>();
    modules.insert(m(""), String::new());
    modules.insert(m("a"), blank("pub mod x; pub mod y; pub use x::Thing;"));
    modules.insert(
        m("a::x"),
        blank("use super::y::{self, Other as O};\npub struct Thing;"),
    );
    modules.insert(
        m("a::y"),
        blank("// crate::b::Nothing\nconst S: &str = \"crate::b::Z\";\nfn f() { let _ = crate::a::Thing; }"),
    );
    modules.insert(
        m("b"),
        blank("mod tests { use super::*; fn g() { self::h(); } }"),
    );
    let mut fixed = BTreeMap::new();
    for (k, v) in modules {
        let key: ModPath = k.into_iter().filter(|s| !s.is_empty()).collect();
        fixed.insert(key, v);
    }
    let krate = Crate { modules: fixed };
    let g = krate.graph();
    assert_eq!(g[&m("a::x")], BTreeSet::from([m("a::y")]));
    assert_eq!(
        g[&m("a::y")],
        BTreeSet::from([m("a::x")]),
        "through the re-export"
    );
    assert!(g[&m("b")].is_empty());
    assert_eq!(circles(&g), vec![vec![m("a::x"), m("a::y")]]);
}

/// One name, one type: no two floors define a type (struct, enum, type alias, trait) of
/// the same name, so that `Scene` or `Scenario` says which it is wherever it is read.
#[test]
fn no_two_types_of_one_name_across_floors() {
    let krate = Crate::read();
    let kinds = ["struct", "enum", "type", "trait"];
    let mut by_name: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, text) in &krate.modules {
        if m.is_empty() {
            continue;
        }
        let tokens = tokenize(text);
        for w in tokens.windows(3) {
            // `pub struct X`, `pub(crate) enum X` and private ones alike.
            if kinds.contains(&w[1].as_str())
                && w[2].chars().next().is_some_and(char::is_uppercase)
                && (w[0] == "pub" || w[0] == ")" || w[0] == "}" || w[0] == ";" || w[0] == "]")
            {
                by_name.entry(w[2].clone()).or_default().insert(name(m));
            }
        }
    }
    let floor_of = |m: &String| m.split("::").next().unwrap_or("").to_owned();
    let twice: Vec<String> = by_name
        .iter()
        .filter(|(_, ms)| ms.iter().map(floor_of).collect::<BTreeSet<_>>().len() > 1)
        .map(|(n, ms)| format!("{n}: {}", ms.iter().cloned().collect::<Vec<_>>().join(", ")))
        .collect();
    assert!(
        twice.is_empty(),
        "types named alike on two floors:\n{}",
        twice.join("\n")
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
    let floors = ["sim", "session", "ui", "cli"];
    let top = [
        "src/", "tests/", "scripts/", "docs/", "assets/", "benches/", ".ci/", ".github/",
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
            if segs.first().is_some_and(|f| floors.contains(&f.as_str()))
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

/// Whether `segs` (`session::studies::spec`, `session::Run::restart_coarse`) names a
/// module of the crate followed by names it defines.
fn module_path_exists(
    krate: &Crate,
    names: &BTreeMap<ModPath, BTreeSet<String>>,
    segs: &[String],
) -> bool {
    let mut m: ModPath = Vec::new();
    let mut i = 0;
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
