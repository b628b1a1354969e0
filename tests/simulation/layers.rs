//! The crate's modules stay in layers: a top-level module of `src/` may use (by a `crate::NAME`
//! path in its code; comments and doc links are exempt) only modules of a lower layer. So there
//! is no import loop, nothing imports `plugin` or `ui`, and the renderer reads only the
//! simulation, the fields (for the overlay), the config and the maths.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Every top-level module and its layer, bottom first. A module may use only lower layers.
const LAYERS: &[(&str, u32)] = &[
    ("math", 0),
    ("error", 1),
    ("config", 2),
    // The tick gate reads the config's frame budget.
    ("schedule", 3),
    ("fields", 4),
    ("sim", 5),
    ("detect", 6),
    ("rules", 7),
    ("stats", 8),
    // The effect format, its files and assets.
    ("effects", 9),
    ("render", 9),
    // The content: scenes are effects.
    ("scenes", 10),
    ("plugin", 11),
    ("ui", 12),
    // The hooks for tests, benchmarks and runners (feature `testing`).
    ("testing", 13),
];

/// Modules that may use only the modules listed beside them (besides the layer rule).
const ONLY: &[(&str, &[&str])] = &[(
    "render",
    &["math", "error", "config", "schedule", "fields", "sim"],
)];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn layer(name: &str) -> Option<u32> {
    LAYERS.iter().find(|(n, _)| *n == name).map(|(_, l)| *l)
}

/// The `.rs` files of top-level module `name` (a file, or a folder of files).
fn files(name: &str) -> Vec<PathBuf> {
    let file = src().join(format!("{name}.rs"));
    if file.exists() {
        return vec![file];
    }
    let mut out = Vec::new();
    let mut dirs = vec![src().join(name)];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out
}

/// The names after `crate::` in the code of `text` (not in comments, not `$crate::`).
fn crate_paths(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        for (at, _) in code.match_indices("crate::") {
            if code[..at].ends_with('$') {
                continue;
            }
            let rest = &code[at + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.insert(name);
        }
    }
    out
}

fn uses(name: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for f in files(name) {
        out.extend(crate_paths(&std::fs::read_to_string(&f).unwrap()));
    }
    out.remove(name);
    out
}

#[test]
fn every_top_level_module_has_a_layer() {
    for entry in std::fs::read_dir(src()).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        if name == "lib" || (path.is_file() && path.extension().is_none_or(|e| e != "rs")) {
            continue;
        }
        assert!(layer(&name).is_some(), "src/{name} has no layer in LAYERS");
    }
}

#[test]
fn modules_use_only_lower_layers() {
    let mut wrong = Vec::new();
    for &(name, level) in LAYERS {
        let only = ONLY.iter().find(|(n, _)| *n == name).map(|(_, o)| *o);
        for used in uses(name) {
            match layer(&used) {
                _ if used.starts_with(char::is_uppercase) => wrong.push(format!(
                    "{name} uses crate::{used}: name the module it lives in"
                )),
                Some(l) if l < level && only.is_none_or(|o| o.contains(&used.as_str())) => {}
                Some(l) => wrong.push(format!(
                    "{name} (layer {level}) uses {used} (layer {l}), which it may not"
                )),
                None => wrong.push(format!("{name} uses crate::{used}, which has no layer")),
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "modules out of their layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_layer_check_sees_imports() {
    // The check itself: code paths count, comments and `$crate` do not.
    let text =
        "use crate::sim::X;\n/// [a](crate::ui::Y)\nlet a = $crate::math::f(); // crate::plugin\n";
    let found: Vec<String> = crate_paths(text).into_iter().collect();
    assert_eq!(found, ["sim"]);
    assert!(uses("plugin").contains("sim"), "the plugin composes sim");
}
