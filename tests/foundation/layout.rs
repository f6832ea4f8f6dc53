//! The module layout: no import cycle among the top-level modules of `src/` (each layer uses
//! only the ones below it), read from the `crate::` paths each file uses, as `lib.rs` describes.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The top-level module of a file under `src/` (`plan` for `src/plan/eh_aware/joint.rs`,
/// `link` for `src/link.rs`); `None` for the crate roots.
fn top_module(rel: &Path) -> Option<String> {
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// The code of a file without its `#[cfg(test)]` module (tests may reach anywhere) and
/// without comments.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `crate::NAME` in `code`.
fn crate_refs(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        let name: String = after
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        let boundary =
            i == 0 || !rest[..i].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_');
        if boundary && !name.is_empty() {
            out.insert(name);
        }
        rest = after;
    }
    out
}

fn collect(dir: &Path, root: &Path, deps: &mut BTreeMap<String, BTreeSet<String>>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            collect(&path, root, deps);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(root).unwrap();
            let Some(top) = top_module(rel) else { continue };
            let code = code_of(&std::fs::read_to_string(&path).unwrap());
            let refs: Vec<String> = crate_refs(&code)
                .into_iter()
                .filter(|r| *r != top)
                .collect();
            deps.entry(top).or_default().extend(refs);
        }
    }
}

/// The modules reachable from `from`.
fn reachable(from: &str, deps: &BTreeMap<String, BTreeSet<String>>) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(m) = stack.pop() {
        for d in deps.get(&m).into_iter().flatten() {
            if seen.insert(d.clone()) {
                stack.push(d.clone());
            }
        }
    }
    seen
}

#[test]
fn top_level_modules_have_no_import_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut deps = BTreeMap::new();
    collect(&root, &root, &mut deps);
    assert!(deps.len() > 10, "read the modules of src/: {deps:?}");
    let mut cycles = Vec::new();
    for m in deps.keys() {
        let r = reachable(m, &deps);
        if r.contains(m) {
            let members: Vec<&String> = r
                .iter()
                .filter(|o| reachable(o, &deps).contains(m))
                .collect();
            cycles.push(format!("{m} <-> {members:?}"));
        }
    }
    assert!(cycles.is_empty(), "import cycles: {cycles:?}");
}

#[test]
fn the_cycle_check_sees_a_cycle() {
    // The checker itself: a two-module cycle and a clean chain.
    let mut deps = BTreeMap::new();
    deps.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    deps.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    deps.insert("c".to_string(), BTreeSet::from(["a".to_string()]));
    assert!(reachable("a", &deps).contains("a"));
    assert!(!reachable("c", &deps).contains("c"));
    let code = code_of("use crate::link::Scheme; // crate::plan\nfn f() { crate::sim::x(); }\n#[cfg(test)]\nuse crate::figures;");
    assert_eq!(
        crate_refs(&code),
        BTreeSet::from(["link".to_string(), "sim".to_string()])
    );
}
