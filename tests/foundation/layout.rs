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

/// Every `.rs` file under `dir`, with its path relative to `src/`.
fn rust_files(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(root).unwrap().display().to_string();
            out.push((rel, std::fs::read_to_string(&path).unwrap()));
        }
    }
}

fn src_root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The signatures (`fn name(...) -> ...`, up to the body or `;`) of the functions in `code`,
/// as (name, signature).
fn signatures(code: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("fn ") {
        let boundary =
            i == 0 || !rest[..i].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_');
        let after = &rest[i + 3..];
        let end = after.find(['{', ';']).unwrap_or(after.len());
        if boundary {
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            out.push((name, after[..end].to_string()));
        }
        rest = &after[end.min(after.len())..];
    }
    out
}

/// The planners and the bound take the planning context, never the mission: the only
/// functions under `src/plan/` and `src/bound/` with a `Mission` parameter are the entries that
/// build the context once per scheme (`plan_scheme`, `plan_schemes`, `bound_plans`) and the
/// context's own constructor.
#[test]
fn planners_and_the_bound_take_the_context_not_the_mission() {
    const ENTRIES: [(&str, &str); 4] = [
        ("plan/mod.rs", "plan_scheme"),
        ("plan/mod.rs", "plan_schemes"),
        ("plan/context.rs", "nominal"),
        ("bound/report.rs", "bound_plans"),
    ];
    let root = src_root();
    let mut files = Vec::new();
    for dir in ["plan", "bound"] {
        rust_files(&root.join(dir), &root, &mut files);
    }
    assert!(files.len() > 10, "read the planners: {}", files.len());
    let mut offenders = Vec::new();
    for (rel, text) in &files {
        for (name, sig) in signatures(&code_of(text)) {
            let takes_mission = sig.contains("Mission)") || sig.contains("Mission,");
            if takes_mission && !ENTRIES.contains(&(rel.as_str(), name.as_str())) {
                offenders.push(format!("{rel}: fn {name}"));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "take the planning context instead: {offenders:?}"
    );
}

/// The link model is built in one place for the planners and the bound: the context's
/// constructor (`Mission::link_model` called nowhere else under `src/plan/` and `src/bound/`).
#[test]
fn the_planners_build_the_link_model_only_in_the_context() {
    let root = src_root();
    let mut files = Vec::new();
    for dir in ["plan", "bound"] {
        rust_files(&root.join(dir), &root, &mut files);
    }
    let callers: Vec<&String> = files
        .iter()
        .filter(|(rel, text)| rel != "plan/context.rs" && code_of(text).contains("link_model()"))
        .map(|(rel, _)| rel)
        .collect();
    assert!(
        callers.is_empty(),
        "build the link model once, in plan/context.rs: {callers:?}"
    );
    let context = std::fs::read_to_string(root.join("plan/context.rs")).unwrap();
    assert_eq!(code_of(&context).matches("link_model()").count(), 1);
}

/// The optimisation layer knows nothing of UAVs: `src/solve/` uses no other module of the crate.
#[test]
fn the_solver_layer_uses_no_other_module() {
    let root = src_root();
    let mut files = Vec::new();
    rust_files(&root.join("solve"), &root, &mut files);
    assert!(files.len() >= 3, "{files:?}");
    for (rel, text) in &files {
        let refs: Vec<String> = crate_refs(&code_of(text))
            .into_iter()
            .filter(|r| r != "solve")
            .collect();
        assert!(refs.is_empty(), "{rel} uses {refs:?}");
    }
}

/// No folder under `src/` holds more than a quarter of its lines.
#[test]
fn no_folder_holds_more_than_a_quarter_of_the_lines() {
    let root = src_root();
    let mut files = Vec::new();
    rust_files(&root, &root, &mut files);
    let lines = |t: &String| t.lines().count();
    let total: usize = files.iter().map(|(_, t)| lines(t)).sum();
    let mut per_folder: BTreeMap<String, usize> = BTreeMap::new();
    for (rel, text) in &files {
        if let Some((folder, _)) = rel.split_once('/') {
            *per_folder.entry(folder.to_string()).or_default() += lines(text);
        }
    }
    for (folder, n) in &per_folder {
        let share = *n as f64 / total as f64;
        assert!(
            share <= 0.25,
            "src/{folder}/ holds {n} of {total} lines ({:.1} %)",
            100.0 * share
        );
    }
}

#[test]
fn the_signature_reader_sees_a_mission_parameter() {
    let sigs = signatures("pub fn a(m: &Mission, s: Scheme) -> X { 1 }\nfn b(p: &Planning) {}\nfn c(m: &'a Mission) {}");
    let names: Vec<&str> = sigs.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["a", "b", "c"]);
    assert!(sigs[0].1.contains("Mission,"));
    assert!(!sigs[1].1.contains("Mission"));
    assert!(sigs[2].1.contains("Mission)"));
}
