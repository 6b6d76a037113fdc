//! The library's structure, as ARCHITECTURE.md states it: data flows one way. The top-level
//! modules' imports (`crate::<module>` in code, comments and test modules left out) form no
//! cycle, and the physics never imports the input edge (`input`: the file schema, its
//! validation, key paths): only the loader and the studies over a file's keys read it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The modules that may import `input`: the loader, and the studies whose parameters are the
/// file's keys (a sweep, a sensitivity, the modes tracked along a sweep).
const READ_THE_FILE: [&str; 4] = ["load", "mode_tracking", "sensitivity", "sweep"];

/// `crate::<name>` paths in the code of `text`: comments and the `#[cfg(test)]` module left out.
fn imports(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = BTreeSet::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        for (at, _) in line.match_indices("crate::") {
            let name: String = line[at + "crate::".len()..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.insert(name);
        }
    }
    out
}

/// Every top-level module of `src/` and the top-level modules it imports.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    fn walk(dir: &Path, top: Option<&str>, graph: &mut BTreeMap<String, BTreeSet<String>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_stem().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                walk(&path, Some(top.unwrap_or(&name)), graph);
            } else if path.extension().is_some_and(|e| e == "rs") && name != "lib" {
                let module = top.unwrap_or(&name).to_string();
                let text = std::fs::read_to_string(&path).unwrap();
                let deps: Vec<String> = imports(&text)
                    .into_iter()
                    .filter(|d| *d != module)
                    .collect();
                graph.entry(module).or_default().extend(deps);
            }
        }
    }
    let mut graph = BTreeMap::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        None,
        &mut graph,
    );
    graph
}

/// A cycle through `graph`, if it has one (depth-first search).
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|n| n == node) {
            let mut cycle = path[start..].to_vec();
            cycle.push(node.to_string());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if graph.contains_key(next)
                && let Some(cycle) = visit(next, graph, path, done)
            {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|n| visit(n, graph, &mut Vec::new(), &mut done))
}

#[test]
fn the_modules_import_each_other_without_a_cycle() {
    let graph = module_graph();
    assert!(graph.len() > 30, "{} modules found", graph.len());
    assert!(
        graph["analysis"].contains("modes"),
        "the scanner sees imports"
    );
    assert_eq!(find_cycle(&graph), None);
}

#[test]
fn only_the_loader_and_the_key_studies_read_the_input_edge() {
    let readers: Vec<String> = module_graph()
        .into_iter()
        .filter(|(m, deps)| deps.contains("input") && !READ_THE_FILE.contains(&m.as_str()))
        .map(|(m, _)| m)
        .collect();
    assert!(
        readers.is_empty(),
        "physics modules import `input`: {readers:?}"
    );
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let edge = |a: &str, b: &[&str]| (a.to_string(), b.iter().map(|s| s.to_string()).collect());
    let graph: BTreeMap<String, BTreeSet<String>> = [
        edge("a", &["b"]),
        edge("b", &["c"]),
        edge("c", &["a"]),
        edge("d", &["a"]),
    ]
    .into();
    assert_eq!(
        find_cycle(&graph),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
    let acyclic: BTreeMap<String, BTreeSet<String>> = [edge("a", &["b"]), edge("b", &[])].into();
    assert_eq!(find_cycle(&acyclic), None);
}
