//! The layers point one way: within each crate (the core, the run library, the CLI) no two
//! modules import each other, directly or through others.
//!
//! A module's imports are the `crate::` and `super::` paths of its source (test modules
//! excluded), each resolved to the deepest module it names. A parent naming its own
//! submodules (declaring or re-exporting them) is structure, not an import; everything
//! else is an edge, and the graph of edges must have no cycle. Across crates Cargo already
//! forbids cycles.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Module path (`contact::detect`, `""` for the crate root) of every source file.
fn modules(src: &Path) -> BTreeMap<String, PathBuf> {
    fn walk(dir: &Path, prefix: &str, out: &mut BTreeMap<String, PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("readable source directory")
            .map(|e| e.expect("directory entry").path())
            .collect();
        entries.sort();
        for p in entries {
            let name = p
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or_default()
                .to_string();
            let join = |n: &str| {
                if prefix.is_empty() {
                    n.to_string()
                } else {
                    format!("{prefix}::{n}")
                }
            };
            if p.is_dir() {
                walk(&p, &join(&name), out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let module = match name.as_str() {
                    "lib" | "main" if prefix.is_empty() => String::new(),
                    "mod" => prefix.to_string(),
                    _ => join(&name),
                };
                // A binary's main.rs is its own root: not part of the library's graph.
                if name != "main" {
                    out.insert(module, p);
                }
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(src, "", &mut out);
    out
}

fn parent(m: &str) -> &str {
    m.rfind("::").map_or("", |i| &m[..i])
}

fn is_within(m: &str, ancestor: &str) -> bool {
    ancestor.is_empty() || m == ancestor || m.starts_with(&format!("{ancestor}::"))
}

/// The deepest known module that `path` (segments from a module) names.
fn resolve(known: &BTreeMap<String, PathBuf>, base: &str, path: &[&str]) -> String {
    let mut best = base.to_string();
    let mut cur = base.to_string();
    for seg in path {
        cur = if cur.is_empty() {
            seg.to_string()
        } else {
            format!("{cur}::{seg}")
        };
        if known.contains_key(&cur) {
            best = cur.clone();
        } else {
            break;
        }
    }
    best
}

/// Identifier segments of a path starting at `text` (`a::b::{c, d}` gives `[a, b]` and
/// the braced names one level down).
fn paths_at(text: &str) -> Vec<Vec<&str>> {
    let mut segs = vec![];
    let mut rest = text;
    loop {
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        if end == 0 {
            break;
        }
        segs.push(&rest[..end]);
        rest = &rest[end..];
        if let Some(r) = rest.strip_prefix("::") {
            rest = r;
        } else {
            break;
        }
    }
    if let Some(r) = rest.strip_prefix('{') {
        let inner = &r[..r.find('}').unwrap_or(r.len())];
        let mut out = vec![];
        for item in inner.split(',') {
            let item = item.trim();
            let name_end = item
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(item.len());
            if name_end > 0 {
                let mut p = segs.clone();
                p.push(&item[..name_end]);
                out.push(p);
            }
        }
        return out;
    }
    vec![segs]
}

fn imports(known: &BTreeMap<String, PathBuf>) -> BTreeMap<String, BTreeSet<String>> {
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, path) in known {
        let text = std::fs::read_to_string(path).expect("readable source");
        // Test modules (at the end of a file by convention) may reach anywhere.
        let code = text.split("#[cfg(test)]").next().unwrap_or_default();
        let sup = parent(m).to_string();
        for line in code.lines() {
            let line = line.trim_start();
            if line.starts_with("//") {
                continue;
            }
            for (key, base) in [("crate::", ""), ("super::", sup.as_str())] {
                let mut from = 0;
                while let Some(i) = line[from..].find(key) {
                    let at = from + i;
                    // `rockjoint_core::` etc. are other crates.
                    let preceded = line[..at]
                        .chars()
                        .last()
                        .is_some_and(|c| c.is_alphanumeric() || c == '_');
                    from = at + key.len();
                    if preceded {
                        continue;
                    }
                    for p in paths_at(&line[from..]) {
                        let target = resolve(known, base, &p);
                        if target.is_empty() || is_within(&target, m) {
                            continue;
                        }
                        edges.entry(m.clone()).or_default().insert(target);
                    }
                }
            }
        }
    }
    edges
}

fn cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for t in edges.get(n).into_iter().flatten() {
            match state.get(t.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == t).unwrap_or(0);
                    let mut c = stack[i..].to_vec();
                    c.push(t.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(t, edges, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in edges.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, edges, &mut state, &mut vec![]) {
                return Some(c);
            }
        }
    }
    None
}

fn crate_graph(
    dir: &str,
) -> (
    BTreeMap<String, PathBuf>,
    BTreeMap<String, BTreeSet<String>>,
) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(dir)
        .join("src");
    let known = modules(&src);
    let edges = imports(&known);
    (known, edges)
}

#[test]
fn no_module_imports_one_that_imports_it() {
    for dir in ["core", "run", "host"] {
        let (known, edges) = crate_graph(dir);
        assert!(known.len() > 10, "{dir}: {} modules found", known.len());
        assert!(
            !edges.is_empty(),
            "{dir}: no imports found: the scan is broken"
        );
        if let Some(c) = cycle(&edges) {
            panic!("{dir}: import circle {}", c.join(" -> "));
        }
    }
}

/// The scan sees the imports it must see, so the test above cannot pass by finding none.
#[test]
fn the_scan_finds_known_imports() {
    let (_, core) = crate_graph("core");
    let has = |from: &str, to: &str| core.get(from).is_some_and(|t| t.contains(to));
    assert!(
        has("pipeline", "contact::kernel"),
        "{:?}",
        core.get("pipeline")
    );
    assert!(has("contact::kernel", "world"));
    assert!(
        has("contact::linear", "contact"),
        "super:: resolves to the parent"
    );
    // The bottom layers import nothing above them.
    for bottom in ["particle", "cracks", "store", "world"] {
        assert!(
            !core.get(bottom).is_some_and(|t| t.contains("pipeline")),
            "{bottom} imports the pipeline"
        );
    }
    let (_, run) = crate_graph("run");
    assert!(run
        .get("checkpoint")
        .is_some_and(|t| t.contains("shear_test")));
    let edges = BTreeMap::from([
        ("a".to_string(), BTreeSet::from(["b".to_string()])),
        ("b".to_string(), BTreeSet::from(["a".to_string()])),
    ]);
    assert!(cycle(&edges).is_some(), "a two-module circle is found");
}
