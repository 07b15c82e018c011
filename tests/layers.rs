//! The source tree's dependency rule, checked on the text of `src/`:
//! 1. a module uses only folders of a lower layer than its own ([`LAYERS`]; folders of one
//!    layer do not use each other), and inside `model/` only the models before it
//!    ([`MODEL_ORDER`]);
//! 2. inside any folder, the modules that sit side by side use each other without a circle.
//!
//! "Uses" means a `crate::…` or `super::…` path in code or in a doc comment (a doc link up
//! into `tools` breaks the DLL-only `cargo doc`). Test code (`#[cfg(test)]` modules and the
//! files they load) may reach up, as dev-dependencies of a workspace could; `src/bin/` is a
//! client of the library (`hydropitch::…`) and not scanned.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The folders under `src/`, by layer from low (1) to high.
const LAYERS: &[(&str, u32)] = &[
    ("util", 1),
    ("model", 2),
    ("swap", 2),
    ("config", 3),
    ("output", 3),
    ("turbine", 4),
    ("ffi", 5),
    ("tools", 6),
];

/// Items of the crate root that any layer may name.
const ROOT_ITEMS: &[&str] = &["VERSION"];

/// The models from low to high: each uses only those before it.
const MODEL_ORDER: &[&str] = &[
    "integrate",
    "faults",
    "actuator",
    "controller",
    "detect",
    "sim",
];

/// One source file: its module path and its non-test text, line by line.
struct File {
    path: PathBuf,
    module: Vec<String>,
    lines: Vec<(usize, String)>,
}

fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut m: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    let last = m.pop().unwrap();
    match last.as_str() {
        "mod.rs" | "lib.rs" => {}
        _ => m.push(last.trim_end_matches(".rs").to_string()),
    }
    m
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The files of `src/` (bin excluded) with their test code cut: everything from a
/// `#[cfg(test)]` that opens a `mod` on, and whole files loaded by `#[cfg(test)] mod x;`.
fn read_tree(src: &Path) -> Vec<File> {
    let mut paths = Vec::new();
    rs_files(src, &mut paths);
    paths.retain(|p| !p.starts_with(src.join("bin")));
    paths.sort();
    let mut test_modules: BTreeSet<Vec<String>> = BTreeSet::new();
    let mut files = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(&path).unwrap();
        let module = module_of(src, &path);
        let all: Vec<&str> = text.lines().collect();
        let mut lines = Vec::new();
        let mut i = 0;
        while i < all.len() {
            let t = all[i].trim_start();
            if t.starts_with("#[cfg(test)]") || t.starts_with("#[cfg(all(test") {
                let mut j = i + 1;
                while j < all.len() && all[j].trim_start().starts_with("#[") {
                    j += 1;
                }
                let next = all.get(j).map(|l| l.trim_start()).unwrap_or("");
                let decl = next.strip_prefix("pub(crate) ").unwrap_or(next);
                if let Some(rest) = decl.strip_prefix("mod ") {
                    let name = rest.trim_end_matches(['{', ';', ' ']).trim().to_string();
                    if rest.trim_end().ends_with(';') {
                        let mut m = module.clone();
                        m.push(name);
                        test_modules.insert(m);
                        i = j + 1;
                        continue;
                    }
                    break; // an inline test module: the rest of the file is test code
                }
            }
            lines.push((i + 1, all[i].to_string()));
            i += 1;
        }
        files.push(File {
            path,
            module,
            lines,
        });
    }
    files.retain(|f| !test_modules.iter().any(|t| f.module.starts_with(t)));
    files
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The module paths a line names through `crate::` or `super::`, resolved from `module`
/// (in `a/b.rs` and in `a/b/mod.rs` alike, `super` is `a`).
fn paths_in(line: &str, module: &[String]) -> Vec<Vec<String>> {
    let t = line.trim_start();
    if t.starts_with("//") && !t.starts_with("///") && !t.starts_with("//!") {
        return Vec::new();
    }
    let mut out = Vec::new();
    let b = line.as_bytes();
    let mut i = 0;
    while i < line.len() {
        if !line.is_char_boundary(i) {
            i += 1;
            continue;
        }
        let rest = &line[i..];
        let starts = rest.starts_with("crate::") || rest.starts_with("super::");
        if !starts || (i > 0 && is_ident(b[i - 1] as char)) {
            i += 1;
            continue;
        }
        let segs: Vec<&str> = rest
            .split(|c: char| !(is_ident(c) || c == ':'))
            .next()
            .unwrap()
            .split("::")
            .filter(|s| !s.is_empty())
            .collect();
        let mut base: Vec<String> = module.to_vec();
        let mut k = 0;
        if segs[0] == "crate" {
            base.clear();
            k = 1;
        }
        while k < segs.len() && segs[k] == "super" {
            base.pop();
            k += 1;
        }
        base.extend(segs[k..].iter().map(|s| s.to_string()));
        out.push(base);
        i += segs.iter().map(|s| s.len() + 2).sum::<usize>().max(1);
    }
    out
}

/// For every folder module, the names its `mod.rs` re-exports from each child
/// (`pub use child::{A, B as C};` → A, C → child).
fn reexports(files: &[File]) -> BTreeMap<Vec<String>, BTreeMap<String, String>> {
    let mut map = BTreeMap::new();
    for f in files {
        let name = f.path.file_name().unwrap();
        if name != "mod.rs" {
            continue;
        }
        let text: String = f
            .lines
            .iter()
            .map(|(_, l)| l.as_str())
            .collect::<Vec<_>>()
            .join(" ");
        let mut names = BTreeMap::new();
        for stmt in text.split(';') {
            let Some(at) = stmt.find("pub use ") else {
                continue;
            };
            let body = stmt[at + 8..].trim();
            let body = body.strip_prefix("self::").unwrap_or(body);
            let Some((child, items)) = body.split_once("::") else {
                continue;
            };
            if child == "crate" || child == "super" {
                continue; // from another folder: not a child
            }
            let items = items.trim().trim_start_matches('{').trim_end_matches('}');
            for it in items.split(',') {
                let it = it.trim();
                let alias = it.rsplit(" as ").next().unwrap().trim();
                let alias = alias.rsplit("::").next().unwrap();
                if !alias.is_empty() {
                    names.insert(alias.to_string(), child.trim().to_string());
                }
            }
        }
        map.insert(f.module.clone(), names);
    }
    map
}

/// Every violation of the rule in the tree at `src`, as readable lines.
fn violations(src: &Path) -> Vec<String> {
    let files = read_tree(src);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| f.module.clone()).collect();
    let reexp = reexports(&files);
    let rank = |top: &str| LAYERS.iter().find(|(n, _)| *n == top).map(|(_, r)| *r);
    let mut bad = Vec::new();
    // Per folder: sibling -> siblings it uses, with one place each edge was seen.
    let mut edges: BTreeMap<Vec<String>, BTreeMap<String, BTreeMap<String, String>>> =
        BTreeMap::new();
    for top in modules.iter().filter(|m| m.len() == 1) {
        if rank(&top[0]).is_none() {
            bad.push(format!(
                "src/{}: a folder missing from the LAYERS table",
                top[0]
            ));
        }
    }
    for f in &files {
        for (n, line) in &f.lines {
            for target in paths_in(line, &f.module) {
                let at = format!("{}:{n}", f.path.display());
                let Some(top) = target.first() else { continue };
                if f.module.is_empty() {
                    continue; // lib.rs names every folder
                }
                if rank(top).is_none() {
                    if !ROOT_ITEMS.contains(&top.as_str()) {
                        bad.push(format!("{at}: `{}` is in no layer", target.join("::")));
                    }
                    continue;
                }
                let from = &f.module[0];
                if top != from {
                    if rank(top).unwrap() >= rank(from).unwrap() {
                        bad.push(format!(
                            "{at}: {from} (layer {}) uses {} (layer {})",
                            rank(from).unwrap(),
                            target.join("::"),
                            rank(top).unwrap()
                        ));
                    }
                    continue;
                }
                // Same folder: find where the two paths part.
                let common = f
                    .module
                    .iter()
                    .zip(&target)
                    .take_while(|(a, b)| a == b)
                    .count();
                if common >= f.module.len() || common >= target.len() {
                    continue; // a module naming itself or its own children
                }
                let parent = f.module[..common].to_vec();
                let a = f.module[common].clone();
                let mut b = target[common].clone();
                let mut child = parent.clone();
                child.push(b.clone());
                if !modules.contains(&child) {
                    // An item of the parent: re-exported from a child, or the parent's own.
                    match reexp.get(&parent).and_then(|m| m.get(&b)) {
                        Some(c) => b = c.clone(),
                        None => continue,
                    }
                }
                if a == b {
                    continue;
                }
                if parent == ["model"] {
                    let pos = |m: &str| MODEL_ORDER.iter().position(|x| *x == m);
                    match (pos(&a), pos(&b)) {
                        (Some(pa), Some(pb)) if pb < pa => {}
                        _ => bad.push(format!(
                            "{at}: model::{a} uses model::{b}, not before it in MODEL_ORDER"
                        )),
                    }
                }
                edges
                    .entry(parent)
                    .or_default()
                    .entry(a)
                    .or_default()
                    .entry(b)
                    .or_insert(at);
            }
        }
    }
    for (parent, graph) in &edges {
        for cycle in cycles(graph) {
            let mut text = String::new();
            for w in cycle.windows(2) {
                text += &format!(" {} -> {} ({});", w[0], w[1], graph[&w[0]][&w[1]]);
            }
            bad.push(format!("a circle in src/{}:{text}", parent.join("/")));
        }
    }
    bad
}

/// One circle through each strongly connected group of `graph` (as a node list whose first
/// and last entries are the same), found by depth-first search.
fn cycles(graph: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeMap<String, String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        found: &mut Vec<Vec<String>>,
    ) {
        if let Some(p) = stack.iter().position(|s| s == n) {
            let mut c = stack[p..].to_vec();
            c.push(n.to_string());
            found.push(c);
            return;
        }
        if done.contains(n) {
            return;
        }
        stack.push(n.to_string());
        if let Some(next) = graph.get(n) {
            for m in next.keys() {
                visit(m, graph, stack, done, found);
            }
        }
        stack.pop();
        done.insert(n.to_string());
    }
    let mut found = Vec::new();
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        visit(n, graph, &mut Vec::new(), &mut done, &mut found);
    }
    found
}

#[test]
fn source_tree_has_no_upward_arrow_and_no_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let bad = violations(&src);
    assert!(
        bad.is_empty(),
        "{} violations of the layer rule:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// The checker itself: a tree with an upward `use` and a circle fails, a clean one passes.
#[test]
fn checker_finds_an_upward_use_and_a_circle() {
    let root = std::env::temp_dir().join(format!("hydropitch-layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let w = |p: &str, s: &str| {
        let p = root.join(p);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, s).unwrap();
    };
    w("lib.rs", "pub mod util;\npub mod model;\npub mod tools;\n");
    w("util/mod.rs", "//! leaf\npub mod error;\n");
    w("util/error.rs", "pub struct E;\n");
    w(
        "model/mod.rs",
        "pub mod faults;\npub mod actuator;\npub use actuator::Plant;\n",
    );
    w("model/faults.rs", "use crate::util::error::E;\n");
    w(
        "model/actuator.rs",
        "use crate::model::faults::F;\npub struct Plant;\n",
    );
    w(
        "tools/mod.rs",
        "use crate::model::Plant;\n#[cfg(test)]\nmod tests {\n use crate::tools::X;\n}\n",
    );
    assert_eq!(violations(&root), Vec::<String>::new());
    // model/faults reaching up to tools, and down to actuator through the re-export.
    w(
        "model/faults.rs",
        "use crate::util::error::E;\nuse crate::tools::T;\nuse super::Plant;\n",
    );
    let bad = violations(&root);
    let _ = std::fs::remove_dir_all(&root);
    assert!(
        bad.iter()
            .any(|b| b.contains("model (layer 2) uses tools::T (layer 6)")),
        "{bad:?}"
    );
    assert!(
        bad.iter()
            .any(|b| b.contains("model::faults uses model::actuator")),
        "{bad:?}"
    );
    assert!(
        bad.iter().any(|b| b.starts_with("a circle in src/model:")),
        "{bad:?}"
    );
}
