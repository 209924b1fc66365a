//! The layering rule of docs/architecture.md, read from the sources:
//! in each crate a module imports only from its own layer or the layers
//! before it, and the modules' imports form no circle (no two modules import
//! each other, directly or round a longer loop).
//!
//! A module is a file (`a/b.rs` is `a::b`, `a/mod.rs` is `a`); its layer is
//! its first path segment. An import is any `crate::…` or `super::…` path in
//! the code outside comments, strings and `#[cfg(test)]` modules; a path
//! through a module's `pub use` is followed to where the item is defined.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates, their source folders and their layers, lowest first (none:
/// only the no-circle rule applies).
const CRATES: [(&str, &str, &[&str]); 6] = [
    (
        "clpt_engine",
        "crates/clpt_engine/src",
        &[
            "base",
            "land",
            "flows",
            "control",
            "scenario",
            "simulation",
            "fleet",
            "estimation",
            "studies",
            "presets|export",
        ],
    ),
    ("clpt_lab", "src", &["state", "model", "ui", "shell"]),
    ("clpt_ocean", "crates/clpt_ocean/src", &[]),
    ("clpt_glider", "crates/clpt_glider/src", &[]),
    ("clpt_cli", "crates/clpt_cli/src", &[]),
    ("clpt_fuzz", "crates/clpt_fuzz/src", &[]),
];

/// One module: its path segments and its code with comments, strings and test modules removed.
struct Module {
    path: Vec<String>,
    code: String,
    /// `pub use` re-exports: name → the path it stands for (absolute).
    reexports: BTreeMap<String, Vec<String>>,
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Code without comments, string and char literals (kept as empty quotes, so
/// braces inside them do not count).
fn strip_comments_and_strings(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == b'r' && (b.get(i + 1) == Some(&b'"') || b.get(i + 1) == Some(&b'#')) && !ident_before(b, i) {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&b'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push(c as char);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == b'"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&b'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == b'\'' {
            // A char literal ('x', '\n', '\u{..}') or a lifetime ('a).
            let end = if b.get(i + 1) == Some(&b'\\') {
                (i + 2..b.len()).find(|&j| b[j] == b'\'')
            } else if b.get(i + 2) == Some(&b'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    out.push_str("' '");
                    i = e + 1;
                }
                None => {
                    out.push('\'');
                    i += 1;
                }
            }
        } else {
            // Multi-byte characters are copied whole.
            let len = utf8_len(c);
            out.push_str(&src[i..i + len]);
            i += len;
        }
    }
    out
}

fn utf8_len(first: u8) -> usize {
    match first {
        0x00..=0x7f => 1,
        0xc0..=0xdf => 2,
        0xe0..=0xef => 3,
        _ => 4,
    }
}

fn ident_before(b: &[u8], i: usize) -> bool {
    i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')
}

/// The code without the items under `#[cfg(test)]` (a module or an item, to its matching brace or semicolon).
fn strip_test_items(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at..];
        let b = after.as_bytes();
        let (mut depth, mut j) = (0usize, "#[cfg(test)]".len());
        while j < b.len() {
            match b[j] {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        j += 1;
                        break;
                    }
                }
                b';' if depth == 0 => {
                    j += 1;
                    break;
                }
                _ => {}
            }
            j += 1;
        }
        rest = &after[j.min(after.len())..];
    }
    out.push_str(rest);
    out
}

/// The paths a `use` tree stands for: `a::{b, c::{d, e}}` → `a::b`, `a::c::d`, `a::c::e`
/// (each with the name it binds).
fn expand_use_tree(tree: &str) -> Vec<(Vec<String>, String)> {
    // One space between words (`a as b`), none around `::`, braces and commas.
    let words = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut tree = words;
    for sep in ["::", "{", "}", ","] {
        tree = tree.replace(&format!(" {sep}"), sep).replace(&format!("{sep} "), sep);
    }
    let mut out = Vec::new();
    expand_into(&tree, &mut Vec::new(), &mut out);
    out
}

fn expand_into(tree: &str, prefix: &mut Vec<String>, out: &mut Vec<(Vec<String>, String)>) {
    if let Some(open) = tree.find('{') {
        let head = &tree[..open];
        let inner = tree[open + 1..].strip_suffix('}').unwrap_or(&tree[open + 1..]);
        let depth_before = prefix.len();
        prefix.extend(head.split("::").filter(|s| !s.is_empty()).map(String::from));
        for part in split_top_level(inner) {
            expand_into(&part, prefix, out);
        }
        prefix.truncate(depth_before);
    } else {
        let (path, alias) = match tree.split_once(" as ") {
            Some((p, a)) => (p, Some(a.to_string())),
            None => (tree, None),
        };
        let mut full = prefix.clone();
        full.extend(path.split("::").filter(|s| !s.is_empty()).map(String::from));
        let glob = full.last().is_some_and(|l| l == "*");
        if glob || full.last().is_some_and(|l| l == "self") {
            full.pop();
        }
        let name = match alias {
            Some(a) => a,
            None if glob => "*".into(),
            None => full.last().cloned().unwrap_or_default(),
        };
        if !full.is_empty() {
            out.push((full, name));
        }
    }
}

fn split_top_level(s: &str) -> Vec<String> {
    let (mut parts, mut depth, mut cur) = (Vec::new(), 0, String::new());
    for c in s.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    if !cur.is_empty() {
        parts.push(cur);
    }
    parts
}

/// A relative path (`crate::…`, `super::…`, `self::…`, or a child module's
/// name) made absolute from module `here`; none for another crate's path.
fn absolute(path: &[String], here: &[String], modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let mut base: Vec<String> = here.to_vec();
    let mut rest = path;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &rest[1..];
        }
        Some("super") => {
            while rest.first().is_some_and(|s| s == "super") {
                base.pop()?;
                rest = &rest[1..];
            }
        }
        Some("self") => rest = &rest[1..],
        Some(child) if modules.contains(&[here, &[child.to_string()]].concat()) => {}
        _ => return None,
    }
    base.extend(rest.iter().cloned());
    Some(base)
}

fn load_crate(dir: &Path) -> BTreeMap<Vec<String>, Module> {
    let mut files = Vec::new();
    rust_files(dir, &mut files);
    // A binary beside a library is a crate of its own, which uses the library by name.
    if files.iter().any(|f| f == &dir.join("lib.rs"))
        && let Ok(main) = std::fs::read_to_string(dir.join("main.rs"))
    {
        let own: Vec<PathBuf> = main
            .lines()
            .filter_map(|l| {
                l.trim()
                    .strip_prefix("mod ")?
                    .strip_suffix(';')
                    .map(|m| dir.join(format!("{m}.rs")))
            })
            .collect();
        files.retain(|f| f != &dir.join("main.rs") && !own.contains(f));
    }
    let mut modules = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(dir).expect("a file under the crate").with_extension("");
        let mut path: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
        if matches!(path.last().map(String::as_str), Some("mod" | "lib" | "main")) {
            path.pop();
        }
        let src = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let code = strip_test_items(&strip_comments_and_strings(&src));
        modules.insert(
            path.clone(),
            Module {
                path,
                code,
                reexports: BTreeMap::new(),
            },
        );
    }
    // Re-exports, made absolute.
    let paths: Vec<Vec<String>> = modules.keys().cloned().collect();
    let known: BTreeSet<Vec<String>> = paths.iter().cloned().collect();
    for p in paths {
        let code = modules[&p].code.clone();
        let mut reexports = BTreeMap::new();
        for stmt in use_statements(&code).into_iter().filter(|(public, _)| *public) {
            for (target, name) in expand_use_tree(&stmt.1) {
                if let Some(abs) = absolute(&target, &p, &known) {
                    reexports.insert(name, abs);
                }
            }
        }
        modules.get_mut(&p).expect("a module just listed").reexports = reexports;
    }
    modules
}

/// Each `use` statement: whether it is `pub` (any visibility), and its tree.
fn use_statements(code: &str) -> Vec<(bool, String)> {
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(i) = code[at..].find("use ") {
        let start = at + i;
        at = start + 4;
        if ident_before(code.as_bytes(), start) {
            continue;
        }
        let line_start = code[..start].rfind(['\n', ';', '{', '}']).map_or(0, |j| j + 1);
        let before = code[line_start..start].trim();
        if !(before.is_empty() || before.starts_with("pub") || before.starts_with("#[")) {
            continue;
        }
        let Some(end) = code[start..].find(';') else { break };
        out.push((
            before.starts_with("pub"),
            code[start + 4..start + end].trim().to_string(),
        ));
        at = start + end;
    }
    out
}

/// The module a path (absolute, item path) refers to: its longest module
/// prefix, followed through that module's re-exports.
fn resolve(path: &[String], modules: &BTreeMap<Vec<String>, Module>, depth: usize) -> Option<Vec<String>> {
    let k = (0..=path.len()).rev().find(|&k| modules.contains_key(&path[..k]))?;
    let module = path[..k].to_vec();
    if depth < 8
        && let Some(next) = path.get(k)
        && let Some(target) = modules[&module].reexports.get(next)
    {
        let mut through = target.clone();
        through.extend(path[k + 1..].iter().cloned());
        if through != path {
            return resolve(&through, modules, depth + 1);
        }
    }
    Some(module)
}

/// Every module a module's code refers to.
fn imports_of(m: &Module, modules: &BTreeMap<Vec<String>, Module>) -> BTreeSet<Vec<String>> {
    let mut out = BTreeSet::new();
    let known: BTreeSet<Vec<String>> = modules.keys().cloned().collect();
    let mut add = |rel: Vec<String>| {
        if let Some(abs) = absolute(&rel, &m.path, &known)
            && let Some(target) = resolve(&abs, modules, 0)
            && target != m.path
        {
            out.insert(target);
        }
    };
    for (_, tree) in use_statements(&m.code) {
        for (p, _) in expand_use_tree(&tree) {
            add(p);
        }
    }
    // Paths written out in the code (`crate::a::b::f()`, `super::X`).
    let b = m.code.as_bytes();
    for start in ["crate::", "super::"] {
        let mut at = 0;
        while let Some(i) = m.code[at..].find(start) {
            let s = at + i;
            at = s + start.len();
            if ident_before(b, s) || (s >= 2 && &m.code[s - 2..s] == "::") {
                continue;
            }
            let end = m.code[s..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(m.code.len(), |e| s + e);
            let p: Vec<String> = m.code[s..end]
                .split("::")
                .filter(|x| !x.is_empty())
                .map(String::from)
                .collect();
            add(p);
        }
    }
    out
}

fn layer_index(layers: &[&str], module: &[String]) -> Option<usize> {
    let first = module.first()?;
    layers.iter().position(|l| l.split('|').any(|x| x == first))
}

/// The modules in circles of imports (strongly connected components of more than one module).
fn circles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    struct Tarjan<'a> {
        graph: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<Vec<String>, usize>,
        low: BTreeMap<Vec<String>, usize>,
        stack: Vec<Vec<String>>,
        on: BTreeSet<Vec<String>>,
        out: Vec<Vec<Vec<String>>>,
    }
    impl Tarjan<'_> {
        fn visit(&mut self, v: &Vec<String>) {
            let n = self.index.len();
            self.index.insert(v.clone(), n);
            self.low.insert(v.clone(), n);
            self.stack.push(v.clone());
            self.on.insert(v.clone());
            for w in self.graph.get(v).into_iter().flatten() {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let l = self.low[v].min(self.low[w]);
                    self.low.insert(v.clone(), l);
                } else if self.on.contains(w) {
                    let l = self.low[v].min(self.index[w]);
                    self.low.insert(v.clone(), l);
                }
            }
            if self.low[v] == self.index[v] {
                let mut comp = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on.remove(&w);
                    let done = &w == v;
                    comp.push(w);
                    if done {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    self.out.push(comp);
                }
            }
        }
    }
    let mut t = Tarjan {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !t.index.contains_key(v) {
            t.visit(v);
        }
    }
    t.out
}

fn name(p: &[String]) -> String {
    if p.is_empty() {
        "(crate root)".into()
    } else {
        p.join("::")
    }
}

/// The import graph of a crate (the crate root, a facade of re-exports, left out as a source).
fn graph_of(dir: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let modules = load_crate(dir);
    modules
        .values()
        .filter(|m| !m.path.is_empty())
        .map(|m| (m.path.clone(), imports_of(m, &modules)))
        .collect()
}

fn violations(layers: &[&str], graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<String> {
    let mut out = Vec::new();
    for (from, tos) in graph {
        for to in tos {
            if to.is_empty() {
                out.push(format!(
                    "{} imports from the crate root (import the module itself)",
                    name(from)
                ));
                continue;
            }
            if layers.is_empty() {
                continue;
            }
            match (layer_index(layers, from), layer_index(layers, to)) {
                (Some(a), Some(b)) if b > a => out.push(format!(
                    "{} (layer {}) imports {} from the layer above, {}",
                    name(from),
                    layers[a],
                    name(to),
                    layers[b]
                )),
                (None, _) => out.push(format!("{} is in no layer of {layers:?}", name(from))),
                (_, None) => out.push(format!("{} is in no layer of {layers:?}", name(to))),
                _ => {}
            }
        }
    }
    for c in circles(graph) {
        out.push(format!(
            "import circle: {}",
            c.iter().map(|p| name(p)).collect::<Vec<_>>().join(" ↔ ")
        ));
    }
    out
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_crate_keeps_its_layers_and_has_no_import_circle() {
    let mut all = Vec::new();
    for (krate, dir, layers) in CRATES {
        let graph = graph_of(&root().join(dir));
        assert!(
            graph.len() >= 2,
            "{krate}: only {} modules found under {dir}",
            graph.len()
        );
        all.extend(violations(layers, &graph).into_iter().map(|v| format!("{krate}: {v}")));
    }
    assert!(all.is_empty(), "layering violations:\n{}", all.join("\n"));
}

#[test]
fn the_architecture_page_shows_the_layers_the_test_checks() {
    let readme = std::fs::read_to_string(root().join("docs/architecture.md")).expect("docs/architecture.md");
    for (krate, _, layers) in CRATES.iter().filter(|c| !c.2.is_empty()) {
        let line = layers
            .iter()
            .map(|l| l.replace('|', ", "))
            .collect::<Vec<_>>()
            .join(" ← ");
        assert!(
            readme.contains(&line),
            "docs/architecture.md does not show {krate}'s layers as `{line}`"
        );
    }
}

/// The checker itself finds what it is for: an upward import, a circle, a
/// path through a re-export, and nothing in comments, strings or tests.
#[test]
fn the_checker_sees_upward_imports_and_circles_and_ignores_comments_strings_and_tests() {
    let dir = std::env::temp_dir().join(format!("clpt-layering-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let write = |p: &str, s: &str| {
        let f = dir.join(p);
        std::fs::create_dir_all(f.parent().expect("a parent")).expect("a folder");
        std::fs::write(f, s).expect("a file");
    };
    write("lib.rs", "pub mod low;\npub mod high;\n");
    write("low/mod.rs", "pub mod a;\npub mod b;\npub use a::Thing;\n");
    write(
        "low/a.rs",
        "// crate::high::c is only named in a comment\nconst S: &str = \"crate::high::c\";\npub struct Thing;\n#[cfg(test)]\nmod tests { use crate::high::c::X; }\n",
    );
    write("low/b.rs", "use crate::low::Thing;\nfn f() -> Thing { Thing }\n");
    write("high/mod.rs", "pub mod c;\n");
    write("high/c.rs", "use crate::low::{a::Thing, b};\n");
    let layers = ["low", "high"];
    let graph = graph_of(&dir);
    assert_eq!(
        violations(&layers, &graph),
        Vec::<String>::new(),
        "a clean crate: {graph:?}"
    );
    // b reaches a through low's re-export.
    assert!(graph[&vec!["low".to_string(), "b".into()]].contains(&vec!["low".to_string(), "a".into()]));
    // An upward import and a circle.
    write("low/a.rs", "pub struct Thing;\nfn g() { crate::high::c::h(); }\n");
    write("high/c.rs", "use crate::low::{a::Thing, b};\npub fn h() {}\n");
    write("low/b.rs", "use super::a::Thing;\nuse crate::low::mod_less;\n");
    let found = violations(&layers, &graph_of(&dir));
    assert!(
        found
            .iter()
            .any(|v| v.contains("low::a (layer low) imports high::c from the layer above, high")),
        "{found:?}"
    );
    assert!(
        found
            .iter()
            .any(|v| v.starts_with("import circle: ") && v.contains("high::c") && v.contains("low::a")),
        "{found:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The model has one folder: no `impl Model` (methods or traits) anywhere else in the app.
#[test]
fn every_impl_of_the_model_is_in_its_own_folder() {
    let dir = root().join("src");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    let outside: Vec<String> = files
        .iter()
        .filter(|f| !f.starts_with(dir.join("model")))
        .filter(|f| {
            let code = strip_comments_and_strings(&std::fs::read_to_string(f).expect("a source file"));
            code.lines().any(|l| {
                let l = l.trim_start();
                l.starts_with("impl") && (l.contains(" Model {") || l.contains(" Model<") || l.ends_with(" Model"))
            })
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(outside.is_empty(), "impl Model outside src/model/: {outside:?}");
    assert!(
        files.iter().filter(|f| f.starts_with(dir.join("model"))).count() >= 2,
        "the model's folder holds its impls"
    );
}
