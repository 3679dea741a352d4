//! The core crate's modules form a DAG: each top-level module imports only the modules declared
//! before it in `src/lib.rs` (the layer order), so data flows one way. Fails on any `crate::`
//! path (or crate-root re-export) that reaches a later layer.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The crate's source folder.
fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The layer order (the `mod` lines of lib.rs, in order) and the crate-root re-exports
/// (`pub use module::{A, b}` lines: name → module).
fn layers(lib: &str) -> (Vec<String>, BTreeMap<String, String>) {
    let mut order = Vec::new();
    let mut exports = BTreeMap::new();
    for line in lib.lines().map(str::trim) {
        let module = ["pub mod ", "pub(crate) mod ", "mod "]
            .iter()
            .find_map(|p| line.strip_prefix(p));
        if let Some(name) = module.and_then(|l| l.strip_suffix(';')) {
            order.push(name.to_string());
        } else if let Some(path) = line.strip_prefix("pub use ").and_then(|l| l.strip_suffix(';')) {
            let (module, rest) = path.split_once("::").expect("pub use module::item");
            let names = rest.trim_start_matches('{').trim_end_matches('}');
            for name in names.split(',').map(str::trim).filter(|n| !n.is_empty()) {
                let last = name.rsplit("::").next().unwrap_or(name);
                exports.insert(last.to_string(), module.to_string());
            }
        }
    }
    (order, exports)
}

/// The top-level modules named by `crate::` paths in `code` (comments removed), with their
/// line numbers: `crate::a::b`, `crate::{a, b::{c, d}}` (over several lines too), `crate::Item`
/// (a re-export); a glob `crate::*` is reported as the module `*`.
fn imports(code: &str, exports: &BTreeMap<String, String>) -> Vec<(usize, String)> {
    let text: String = code
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let ident = |s: &str| {
        let s = s.trim_start();
        let end = s
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == '*'))
            .unwrap_or(s.len());
        s[..end].to_string()
    };
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = text[from..].find("crate::") {
        let start = from + at + "crate::".len();
        let line = text[..start].matches('\n').count() + 1;
        let rest = &text[start..];
        let mut heads = Vec::new();
        if let Some(group) = rest.strip_prefix('{') {
            // The items of the group at brace depth 0, each named by its first segment.
            let (mut depth, mut item) = (0usize, String::new());
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => heads.push(ident(&std::mem::take(&mut item))),
                    _ if depth == 0 => item.push(c),
                    _ => {}
                }
            }
            heads.push(ident(&item));
        } else {
            heads.push(ident(rest));
        }
        for head in heads.into_iter().filter(|h| !h.is_empty()) {
            let module = exports.get(&head).cloned().unwrap_or(head);
            out.push((line, module));
        }
        from = start;
    }
    out
}

/// Every `.rs` file under `dir`, sorted.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).expect("readable src") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The upward imports of one file of top-level module `own`: "file:line: `own` imports
/// `target`", and names that are no module at all.
fn violations(file: &str, own: &str, code: &str, order: &[String], exports: &BTreeMap<String, String>) -> Vec<String> {
    let rank = |m: &str| order.iter().position(|o| o == m);
    let mine = rank(own).expect("a declared module");
    let mut out = Vec::new();
    for (line, target) in imports(code, exports) {
        match rank(&target) {
            Some(r) if r > mine => out.push(format!("{file}:{line}: `{own}` imports `{target}`, a later layer")),
            Some(_) => {}
            None if target == "*" => out.push(format!("{file}:{line}: `crate::*`: name what is imported")),
            None => out.push(format!("{file}:{line}: `crate::{target}` names no module of lib.rs")),
        }
    }
    out
}

#[test]
fn no_module_imports_a_later_layer() {
    let root = src();
    let lib = std::fs::read_to_string(root.join("lib.rs")).unwrap();
    let (order, exports) = layers(&lib);
    assert!(order.len() >= 10, "layers found in lib.rs: {order:?}");
    let mut found = Vec::new();
    let mut checked = 0;
    for path in sources(&root) {
        let rel = path.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/");
        if rel == "lib.rs" {
            continue;
        }
        let own = rel.split('/').next().unwrap().trim_end_matches(".rs").to_string();
        let code = std::fs::read_to_string(&path).unwrap();
        found.extend(violations(&rel, &own, &code, &order, &exports));
        checked += 1;
    }
    assert!(checked > 30, "only {checked} source files");
    assert!(found.is_empty(), "imports that go up:\n{}", found.join("\n"));
}

#[test]
fn the_check_sees_plain_grouped_and_reexported_upward_imports() {
    let order: Vec<String> = ["error", "model", "run"].map(String::from).to_vec();
    let exports = BTreeMap::from([("Flow".to_string(), "run".to_string())]);
    let code = "use crate::error::Error;\nuse crate::{model::Model, run::Observer};\n\
                // crate::run in a comment\nfn f() -> crate::Flow { todo!() }\nlet x = crate::run::run(m);\n\
                use crate::{\n    error::{Error, Result},\n    run::{Flow, Observer},\n};";
    let v = violations("model/mod.rs", "model", code, &order, &exports);
    assert_eq!(v.len(), 4, "{v:?}");
    let lines: Vec<&str> = v.iter().map(|m| m.split(": ").next().unwrap()).collect();
    assert_eq!(
        lines,
        ["model/mod.rs:2", "model/mod.rs:4", "model/mod.rs:5", "model/mod.rs:6"]
    );
    assert!(v.iter().all(|m| m.contains("imports `run`")), "{v:?}");
    assert!(violations("run/mod.rs", "run", code, &order, &exports).is_empty());
    let unknown = violations("error.rs", "error", "use crate::nothing::X;", &order, &exports);
    assert_eq!(unknown.len(), 1, "{unknown:?}");
    let glob = violations("run/mod.rs", "run", "use crate::*;", &order, &exports);
    assert!(glob.len() == 1 && glob[0].contains("`crate::*`"), "{glob:?}");
}
