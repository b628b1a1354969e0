//! `src/render/` imports one way: no circle of imports among its files, of any length. A file
//! uses another when its code (not its comments) names it as `super::NAME` (from a file of
//! `overlay/`, `super::super::NAME`) or `crate::render::NAME`; a capitalised name after
//! `super::` is an item of `mod.rs`, which declares and wires the others.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn render() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src/render")
}

/// Each file of `src/render/` (`overlay/` as one) and the text of its code, comments removed.
fn nodes() -> BTreeMap<String, (String, usize)> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(render()).unwrap() {
        let path = entry.unwrap().path();
        let (name, files, depth) = if path.is_dir() {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            let files: Vec<PathBuf> = std::fs::read_dir(&path)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == "rs"))
                .collect();
            (name, files, 2)
        } else if path.extension().is_some_and(|e| e == "rs") {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            (name, vec![path], 1)
        } else {
            continue;
        };
        let code: String = files
            .iter()
            .flat_map(|f| {
                let text = std::fs::read_to_string(f).unwrap();
                vec![code_of(&text)]
            })
            .collect::<Vec<_>>()
            .join("\n");
        out.insert(name, (code, depth));
    }
    out
}

/// `text` without its comments.
fn code_of(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The names that follow `prefix` in `code`.
fn after(code: &str, prefix: &str) -> BTreeSet<String> {
    code.match_indices(prefix)
        .filter(|(at, _)| {
            !code[..*at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':')
        })
        .map(|(at, _)| {
            code[at + prefix.len()..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect()
        })
        .collect()
}

/// Who uses whom among the files.
fn edges(nodes: &BTreeMap<String, (String, usize)>) -> BTreeMap<String, BTreeSet<String>> {
    let mut out = BTreeMap::new();
    for (name, (code, depth)) in nodes {
        let mut used = after(code, "crate::render::");
        if name == "mod" {
            // The root names its files by their module names.
            for other in nodes.keys() {
                if code.contains(&format!("{other}::")) {
                    used.insert(other.clone());
                }
            }
        } else {
            let prefix = if *depth == 2 {
                "super::super::"
            } else {
                "super::"
            };
            used.extend(after(code, prefix));
        }
        let used: BTreeSet<String> = used
            .into_iter()
            .map(|u| {
                if u.starts_with(char::is_uppercase) {
                    "mod".into()
                } else {
                    u
                }
            })
            .filter(|u| u != name && nodes.contains_key(u))
            .collect();
        out.insert(name.clone(), used);
    }
    out
}

/// A circle in `graph`, if there is one.
fn circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == n) {
            let mut c = path[at..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        if let Some(c) = visit(n, graph, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

#[test]
fn render_files_import_one_way() {
    let nodes = nodes();
    assert!(nodes.contains_key("extract") && nodes.contains_key("world"));
    let graph = edges(&nodes);
    assert!(graph["extract"].contains("world"), "{graph:?}");
    assert!(graph["mod"].contains("extract"), "{graph:?}");
    if let Some(c) = circle(&graph) {
        panic!("a circle of imports in src/render: {}", c.join(" → "));
    }
}

#[test]
fn the_circle_check_finds_circles() {
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec![]),
    ]
    .into_iter()
    .map(|(n, m)| (n.to_string(), m.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(circle(&graph).unwrap(), ["a", "b", "c", "a"]);
    let text = "use super::world::X; // super::extract\nlet y = super::ParticleRenderStats;";
    let found: Vec<String> = after(&code_of(text), "super::").into_iter().collect();
    assert_eq!(found, ["ParticleRenderStats", "world"]);
}
