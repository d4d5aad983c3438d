//! The layer rule of ARCHITECTURE.md as a test: every `.rs` file under `src/` is read, its
//! references into the crate are collected, and each must go down the layers or stay inside its
//! own top module.
//!
//! The layers, bottom up: 1. `interp`, `geometry`, `sim`; 2. `render`; 3. `scene`, `output`;
//! 4. `pipeline` (absent from a tree is fine); 5. `golden`; 6. `cli`; `lib.rs` and `main.rs` sit
//! on top and are not checked. A module imports only from layers below it or from itself; two
//! modules of one layer may import each other in one direction at most.
//!
//! References are `crate::…` paths (in `use` statements, `use crate::{a::b, c}` groups
//! included, and inline in code) and `super::…`/`self::…` chains resolved against the module the
//! file (or the inline `mod` block) defines, found by following the `mod` declarations from
//! `src/lib.rs` (`#[path]` included); a `super` that leaves the top module is a `crate::`
//! reference. Comments, doc comments and string literals are skipped. Plain relative paths
//! (`use child::X`) name a module's own children and cannot leave it, so they are not needed.
//! What this cannot see: a reference through a re-export in a top module's `mod.rs`, and paths
//! spelled out by macros.
//!
//! Cycles: inside each top module, the submodules directly under it (`geometry::shape`,
//! `geometry::shapes`, …: files and folders) must not import each other in a loop; a cycle is
//! reported as `a -> b -> a` with every reference on it. Test code is exempt from the cycle
//! check (not from the layer rule): files named `tests.rs` or `*_tests.rs`, files under a
//! `tests/` folder, modules declared under `#[cfg(test)]`, and inline `#[cfg(test)] mod` blocks.
//! References to items of a top module's own `mod.rs` are not edges.
//!
//! Output: one line per offence, `file:line: rule broken`, then the cycles; the test fails with
//! all of them. Allowed known edges ([`KNOWN_EDGES`]) are printed as notes, and an entry that no
//! longer matches anything fails the test so that it gets deleted.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers, bottom up; the modules of one entry share a layer.
const LAYERS: &[&[&str]] = &[
    &["interp", "geometry", "sim"],
    &["render"],
    &["scene", "output", "import"],
    &["pipeline"],
    &["golden"],
    &["cli"],
];

/// References the lint lets through: (file, resolved target module path). Nothing else is
/// allowed.
const KNOWN_EDGES: &[(&str, &str)] = &[];

/// A lexical token; comments and whitespace are dropped, literals kept apart from code.
#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    PathSep,
    Punct(char),
    Str(String),
}

/// The tokens of Rust source with their 1-based lines. Strings (raw, byte and C strings too)
/// become [`Tok::Str`], char literals and lifetimes disappear, comments (nested block comments
/// included) are skipped, so nothing inside them is mistaken for a path.
fn tokenize(src: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let at = |k: usize| c.get(k).copied().unwrap_or('\0');
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    line += usize::from(c[i] == '\n');
                    i += 1;
                }
            }
        } else if ch == '"' {
            let start_line = line;
            let (s, next, lines) = quoted(&c, i + 1);
            out.push((Tok::Str(s), start_line));
            line += lines;
            i = next;
        } else if ch == '\'' {
            i = skip_char_or_lifetime(&c, i);
        } else if ch.is_alphabetic() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            let raw = matches!(word.as_str(), "r" | "br" | "cr");
            let prefix = matches!(word.as_str(), "b" | "c");
            if raw && (at(i) == '"' || at(i) == '#') {
                let mut hashes = 0;
                let mut k = i;
                while at(k) == '#' {
                    hashes += 1;
                    k += 1;
                }
                if at(k) == '"' {
                    let close: Vec<char> = std::iter::once('"')
                        .chain(std::iter::repeat_n('#', hashes))
                        .collect();
                    let body_start = k + 1;
                    let mut e = body_start;
                    while e < c.len() && !c[e..].starts_with(&close) {
                        e += 1;
                    }
                    let body: String = c[body_start..e.min(c.len())].iter().collect();
                    out.push((Tok::Str(body.clone()), line));
                    line += body.matches('\n').count();
                    i = e + close.len();
                    continue;
                }
                // `r#ident`: a raw identifier.
                if word == "r" && hashes == 1 {
                    i += 1;
                    continue;
                }
            }
            if prefix && at(i) == '"' {
                let (s, next, lines) = quoted(&c, i + 1);
                out.push((Tok::Str(s), line));
                line += lines;
                i = next;
                continue;
            }
            if prefix && at(i) == '\'' {
                i = skip_char_or_lifetime(&c, i);
                continue;
            }
            out.push((Tok::Ident(word), line));
        } else if ch == ':' && at(i + 1) == ':' {
            out.push((Tok::PathSep, line));
            i += 2;
        } else {
            out.push((Tok::Punct(ch), line));
            i += 1;
        }
    }
    out
}

/// Skips the char literal (`'a'`, `'\n'`, `'\''`, `'\u{7f}'`, `'{'`) or the lifetime (`'a`,
/// `'static`) whose quote is at `c[i]`; returns the index after it.
fn skip_char_or_lifetime(c: &[char], i: usize) -> usize {
    let at = |k: usize| c.get(k).copied().unwrap_or('\0');
    if at(i + 1) == '\\' {
        let mut k = i + 3;
        while k < c.len() && c[k] != '\'' {
            k += 1;
        }
        k + 1
    } else if at(i + 2) == '\'' {
        i + 3
    } else {
        let mut k = i + 1;
        while k < c.len() && (c[k].is_alphanumeric() || c[k] == '_') {
            k += 1;
        }
        k
    }
}

/// The body of a `"…"` literal starting after its opening quote: (text, index after the closing
/// quote, newlines inside).
fn quoted(c: &[char], mut i: usize) -> (String, usize, usize) {
    let mut s = String::new();
    let mut lines = 0;
    while i < c.len() && c[i] != '"' {
        if c[i] == '\\' {
            i += 1;
        }
        if let Some(&ch) = c.get(i) {
            lines += usize::from(ch == '\n');
            s.push(ch);
        }
        i += 1;
    }
    (s, i + 1, lines)
}

/// A path into the crate found in a file.
#[derive(Debug, Clone, PartialEq)]
struct Ref {
    line: usize,
    /// As written, `super::{a, b}` groups expanded: `super::a`.
    text: String,
    /// Resolved from the crate root: `["geometry", "shapes", "Sphere"]`.
    path: Vec<String>,
    /// Inside an inline `#[cfg(test)] mod` block.
    test: bool,
}

/// A `mod name;` declaration at a file's top level.
#[derive(Debug, Clone, PartialEq)]
struct ModDecl {
    name: String,
    path_attr: Option<String>,
    test: bool,
}

/// The crate references and the `mod name;` declarations of one file that defines `module`
/// (its path from the crate root).
fn scan(src: &str, module: &[String]) -> (Vec<Ref>, Vec<ModDecl>) {
    let toks = tokenize(src);
    let mut refs = Vec::new();
    let mut decls = Vec::new();
    // Inline `mod name {` blocks: (name, brace depth inside, test).
    let mut inline: Vec<(String, usize, bool)> = Vec::new();
    let mut depth = 0;
    let (mut cfg_test, mut path_attr) = (false, None::<String>);
    let ident = |k: usize| match toks.get(k) {
        Some((Tok::Ident(s), _)) => Some(s.as_str()),
        _ => None,
    };
    let mut i = 0;
    while i < toks.len() {
        match &toks[i].0 {
            Tok::Punct('#') => {
                let mut k = i + 1;
                if toks.get(k).map(|t| &t.0) == Some(&Tok::Punct('!')) {
                    k += 1;
                }
                if toks.get(k).map(|t| &t.0) == Some(&Tok::Punct('[')) {
                    let mut end = k;
                    let mut nest = 0;
                    while let Some((t, _)) = toks.get(end) {
                        match t {
                            Tok::Punct('[') => nest += 1,
                            Tok::Punct(']') => {
                                nest -= 1;
                                if nest == 0 {
                                    break;
                                }
                            }
                            _ => {}
                        }
                        end += 1;
                    }
                    let attr = &toks[k + 1..end.min(toks.len())];
                    let has = |w: &str| attr.iter().any(|t| t.0 == Tok::Ident(w.into()));
                    if ident(k + 1) == Some("cfg") && has("test") && !has("not") {
                        cfg_test = true;
                    }
                    if ident(k + 1) == Some("path")
                        && let Some((Tok::Str(p), _)) = attr.get(2)
                    {
                        path_attr = Some(p.clone());
                    }
                }
            }
            Tok::Punct('{') => {
                depth += 1;
                (cfg_test, path_attr) = (false, None);
            }
            Tok::Punct('}') => {
                if inline.last().is_some_and(|m| m.1 == depth) {
                    inline.pop();
                }
                depth -= 1;
                (cfg_test, path_attr) = (false, None);
            }
            Tok::Punct(';') => (cfg_test, path_attr) = (false, None),
            Tok::Ident(w) if w == "mod" => {
                if let Some(name) = ident(i + 1) {
                    let test = cfg_test || inline.last().is_some_and(|m| m.2);
                    match toks.get(i + 2).map(|t| &t.0) {
                        Some(Tok::Punct('{')) => {
                            inline.push((name.to_string(), depth + 1, test));
                            depth += 1;
                            (cfg_test, path_attr) = (false, None);
                            i += 3;
                            continue;
                        }
                        Some(Tok::Punct(';')) if inline.is_empty() => decls.push(ModDecl {
                            name: name.to_string(),
                            path_attr: path_attr.take(),
                            test,
                        }),
                        _ => {}
                    }
                }
            }
            Tok::Ident(w) if matches!(w.as_str(), "crate" | "super" | "self") => {
                let after_sep = i > 0 && toks[i - 1].0 == Tok::PathSep;
                if !after_sep && toks.get(i + 1).map(|t| &t.0) == Some(&Tok::PathSep) {
                    let mut here: Vec<String> = module.to_vec();
                    here.extend(inline.iter().map(|m| m.0.clone()));
                    let test = inline.last().is_some_and(|m| m.2);
                    let mut raw = Vec::new();
                    i = use_tree(&toks, i, &mut Vec::new(), &mut raw);
                    for (segs, line) in raw {
                        let path = resolve(&here, &segs);
                        refs.push(Ref {
                            line,
                            text: segs.join("::"),
                            path,
                            test,
                        });
                    }
                    continue;
                }
            }
            _ => {}
        }
        i += 1;
    }
    (refs, decls)
}

/// Reads a path or a `use` tree starting at `toks[i]`, pushing every leaf path (with the line
/// of its last segment) to `out`; returns the index after it. A glob or a `self` in a group
/// names the prefix itself.
fn use_tree(
    toks: &[(Tok, usize)],
    mut i: usize,
    prefix: &mut Vec<String>,
    out: &mut Vec<(Vec<String>, usize)>,
) -> usize {
    let depth = prefix.len();
    let mut line = toks.get(i).map_or(0, |t| t.1);
    loop {
        match toks.get(i) {
            Some((Tok::Ident(name), l)) => {
                prefix.push(name.clone());
                line = *l;
                i += 1;
                if toks.get(i).map(|t| &t.0) == Some(&Tok::PathSep) {
                    i += 1;
                    continue;
                }
                out.push((prefix.clone(), line));
                if toks.get(i).map(|t| &t.0) == Some(&Tok::Ident("as".into())) {
                    i += 2;
                }
                break;
            }
            Some((Tok::Punct('{'), _)) => {
                i += 1;
                while let Some((t, _)) = toks.get(i) {
                    match t {
                        Tok::Punct('}') => {
                            i += 1;
                            break;
                        }
                        Tok::Punct(',') => i += 1,
                        _ => {
                            let before = i;
                            i = use_tree(toks, i, prefix, out);
                            if i == before {
                                i += 1;
                            }
                        }
                    }
                }
                break;
            }
            Some((Tok::Punct('*'), l)) => {
                out.push((prefix.clone(), *l));
                i += 1;
                break;
            }
            _ => {
                // `crate::foo::<T>` and the like: the path so far.
                if prefix.len() > depth {
                    out.push((prefix.clone(), line));
                }
                break;
            }
        }
    }
    prefix.truncate(depth);
    i
}

/// A path as written, resolved from the crate root against the module it is written in.
fn resolve(module: &[String], segs: &[String]) -> Vec<String> {
    let mut path: Vec<String> = module.to_vec();
    for (k, s) in segs.iter().enumerate() {
        match s.as_str() {
            "crate" if k == 0 => path.clear(),
            "super" => {
                path.pop();
            }
            "self" => {}
            _ => path.push(s.clone()),
        }
    }
    path
}

/// One source file as the lint sees it.
struct File {
    /// Relative to the crate, `src/geometry/shape.rs`.
    name: String,
    module: Vec<String>,
    test: bool,
    refs: Vec<Ref>,
}

/// The files of a tree, given as (path relative to the crate, text), placed in the module tree
/// by following `mod` declarations from `src/lib.rs`; files nobody declares get the module their
/// path suggests. `src/main.rs` is left out (the binary is on top of every layer).
fn modules(sources: &BTreeMap<String, String>) -> Vec<File> {
    let mut placed: BTreeMap<String, (Vec<String>, bool)> = BTreeMap::new();
    let mut todo = vec![("src/lib.rs".to_string(), Vec::<String>::new(), false)];
    while let Some((name, module, test)) = todo.pop() {
        let Some(text) = sources.get(&name) else {
            continue;
        };
        if placed
            .insert(name.clone(), (module.clone(), test))
            .is_some()
        {
            continue;
        }
        let (_, decls) = scan(text, &module);
        let dir = Path::new(&name).parent().unwrap_or(Path::new(""));
        let stem = Path::new(&name)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("");
        let own_dir = if matches!(stem, "mod" | "lib" | "main") {
            dir.to_path_buf()
        } else {
            dir.join(stem)
        };
        for d in decls {
            let child = match &d.path_attr {
                Some(p) => vec![dir.join(p)],
                None => vec![
                    own_dir.join(format!("{}.rs", d.name)),
                    own_dir.join(&d.name).join("mod.rs"),
                ],
            };
            let mut m = module.clone();
            m.push(d.name.clone());
            for c in child {
                let c = c.to_string_lossy().replace('\\', "/");
                if sources.contains_key(&c) {
                    todo.push((c, m.clone(), test || d.test));
                    break;
                }
            }
        }
    }
    let mut files = Vec::new();
    for (name, text) in sources {
        if name == "src/main.rs" {
            continue;
        }
        let (module, declared_test) = placed.get(name).cloned().unwrap_or_else(|| {
            let rel = name.trim_start_matches("src/").trim_end_matches(".rs");
            let mut m: Vec<String> = rel.split('/').map(String::from).collect();
            if m.last().is_some_and(|s| s == "mod" || s == "lib") {
                m.pop();
            }
            (m, false)
        });
        let test = declared_test
            || name.ends_with("/tests.rs")
            || name.ends_with("_tests.rs")
            || name.contains("/tests/");
        let (refs, _) = scan(text, &module);
        files.push(File {
            name: name.clone(),
            module,
            test,
            refs,
        });
    }
    files
}

/// The layer of a top module, counted from 1 at the bottom.
fn layer(top: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&top)).map(|k| k + 1)
}

/// What the lint found: offences (the test fails on any) and notes (printed).
#[derive(Debug, Default)]
struct Report {
    errors: Vec<String>,
    notes: Vec<String>,
}

/// Checks the layer rule, the one-direction rule within a layer and the submodule cycles.
fn lint(sources: &BTreeMap<String, String>, allowed: &[(&str, &str)]) -> Report {
    let files = modules(sources);
    let mut report = Report::default();
    let tops: BTreeSet<&str> = files
        .iter()
        .filter_map(|f| f.module.first())
        .map(String::as_str)
        .collect();
    for top in &tops {
        if layer(top).is_none() {
            report.errors.push(format!(
                "src/{top}: top module `{top}` is in no layer; add it to LAYERS in tests/layers.rs"
            ));
        }
    }
    let subs: BTreeSet<(&str, &str)> = files
        .iter()
        .filter(|f| f.module.len() >= 2)
        .map(|f| (f.module[0].as_str(), f.module[1].as_str()))
        .collect();
    let mut used = vec![false; allowed.len()];
    // Same-layer references by direction, and submodule edges per top module.
    let mut sideways: BTreeMap<(String, String), Vec<String>> = BTreeMap::new();
    type Edges = BTreeMap<(String, String), Vec<String>>;
    let mut edges: BTreeMap<String, Edges> = BTreeMap::new();
    for f in &files {
        let Some(from) = f.module.first() else {
            continue;
        };
        for r in &f.refs {
            let Some(to) = r.path.first() else { continue };
            let at = format!("{}:{}", f.name, r.line);
            let shown = format!("crate::{}", r.path.join("::"));
            if to == from {
                let (Some(a), Some(b)) = (f.module.get(1), r.path.get(1)) else {
                    continue;
                };
                if a != b && !f.test && !r.test && subs.contains(&(from.as_str(), b.as_str())) {
                    let e = edges.entry(from.clone()).or_default();
                    e.entry((a.clone(), b.clone()))
                        .or_default()
                        .push(format!("{at} {shown}"));
                }
                continue;
            }
            let (Some(lf), Some(lt)) = (layer(from), layer(to)) else {
                continue;
            };
            if let Some(k) = allowed.iter().position(|(file, target)| {
                let joined = r.path.join("::");
                *file == f.name
                    && joined
                        .strip_prefix(target)
                        .is_some_and(|rest| rest.is_empty() || rest.starts_with("::"))
            }) {
                used[k] = true;
                report.notes.push(format!("{at}: {from} -> {shown}: allowed (KNOWN_EDGES: a known two-way dependency, being removed)"));
                continue;
            }
            if lt > lf {
                report.errors.push(format!(
                    "{at}: {from} (layer {lf}) imports {shown}, in layer {lt}: a module imports only from layers below it or from itself"
                ));
            } else if lt == lf {
                sideways
                    .entry((from.clone(), to.clone()))
                    .or_default()
                    .push(format!("{at}: {from} -> {shown}"));
            }
        }
    }
    for ((a, b), there) in &sideways {
        let Some(back) = sideways.get(&(b.clone(), a.clone())) else {
            continue;
        };
        // Each pair once, listing the direction with fewer references (the likelier slip; on a
        // tie, the one whose importing module comes first by name).
        if (there.len(), a) > (back.len(), b) {
            continue;
        }
        let first = back[0].split(": ").next().unwrap_or("");
        for line in there {
            report.errors.push(format!(
                "{line}: {a} and {b} share layer {} and import each other ({b} -> {a} at {first} and {} more); same-layer modules may depend one way only",
                layer(a).unwrap_or(0),
                back.len() - 1
            ));
        }
    }
    for (k, (file, target)) in allowed.iter().enumerate() {
        if !used[k] {
            report.errors.push(format!(
                "tests/layers.rs: KNOWN_EDGES entry ({file}, {target}) matches nothing any more; delete it"
            ));
        }
    }
    for (top, e) in &edges {
        for cycle in cycles(e) {
            report
                .errors
                .push(format!("cycle in {top}: {}", cycle.join(" -> ")));
            for pair in cycle.windows(2) {
                for w in &e[&(pair[0].clone(), pair[1].clone())] {
                    report
                        .errors
                        .push(format!("  {}: {} -> {}: {w}", top, pair[0], pair[1]));
                }
            }
        }
    }
    report
}

/// One shortest cycle `a -> … -> a` through the first node of every strongly connected
/// component with more than one node.
fn cycles(edges: &BTreeMap<(String, String), Vec<String>>) -> Vec<Vec<String>> {
    let mut next: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (a, b) in edges.keys() {
        next.entry(a).or_default().push(b);
    }
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from];
        while let Some(n) = stack.pop() {
            for &m in next.get(n).into_iter().flatten() {
                if seen.insert(m) {
                    stack.push(m);
                }
            }
        }
        seen
    };
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for &start in next.keys() {
        if done.contains(start) || !reach(start).contains(start) {
            continue;
        }
        // The component: nodes reachable from start that reach it back.
        for n in reach(start) {
            if reach(n).contains(start) {
                done.insert(n);
            }
        }
        // Breadth first back to start.
        let mut parent: BTreeMap<&str, &str> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([start]);
        'bfs: while let Some(n) = queue.pop_front() {
            for &m in next.get(n).into_iter().flatten() {
                if m == start {
                    let mut back = vec![n];
                    while let Some(&k) = parent.get(back[back.len() - 1]) {
                        back.push(k);
                    }
                    let mut path: Vec<String> = vec![start.to_string()];
                    path.extend(
                        back.iter()
                            .rev()
                            .filter(|&&k| k != start)
                            .map(|k| k.to_string()),
                    );
                    path.push(start.to_string());
                    out.push(path);
                    break 'bfs;
                }
                if !parent.contains_key(m) && m != start {
                    parent.insert(m, n);
                    queue.push_back(m);
                }
            }
        }
    }
    out
}

/// Every `.rs` file under `dir`, by path relative to the crate.
fn read_tree(root: &Path, dir: &Path, out: &mut BTreeMap<String, String>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("read src/")
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            read_tree(root, &p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.insert(
                rel,
                std::fs::read_to_string(&p).expect("read a source file"),
            );
        }
    }
}

#[test]
fn modules_import_only_down_the_layers_and_submodules_do_not_loop() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sources = BTreeMap::new();
    read_tree(root, &root.join("src"), &mut sources);
    assert!(sources.contains_key("src/lib.rs"));
    let report = lint(&sources, KNOWN_EDGES);
    for n in &report.notes {
        println!("note: {n}");
    }
    for e in &report.errors {
        println!("{e}");
    }
    assert!(
        report.errors.is_empty(),
        "the layer rule is broken:\n{}",
        report.errors.join("\n")
    );
}

#[path = "layers/cases.rs"]
mod cases;
