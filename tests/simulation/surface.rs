//! The public surface a game sees: a prelude of what it needs on day one, and a default build
//! without the thesis scenes or the testing hooks (both are features the library never turns on).

use std::path::Path;

fn read(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

/// The names `pub use`d in the prelude block of `src/lib.rs`.
fn prelude_names() -> Vec<String> {
    let lib = read("src/lib.rs");
    let start = lib.find("pub mod prelude {").expect("a prelude");
    let body = &lib[start..start + lib[start..].find("\n}").unwrap()];
    let mut names = Vec::new();
    for stmt in body.split(';') {
        let Some(at) = stmt.find("pub use ") else {
            continue;
        };
        let path = &stmt[at + 8..];
        let list = match (path.find('{'), path.rfind('}')) {
            (Some(a), Some(b)) => &path[a + 1..b],
            _ => path.rsplit("::").next().unwrap(),
        };
        names.extend(
            list.split(',')
                .map(|n| n.trim().to_string())
                .filter(|n| !n.is_empty()),
        );
    }
    names
}

#[test]
fn the_prelude_is_a_first_day() {
    let names = prelude_names();
    assert!(names.contains(&"IpsPlugin".to_string()), "{names:?}");
    assert!(names.contains(&"presets".to_string()), "{names:?}");
    assert!(names.len() <= 27, "{} names: {names:?}", names.len());
}

#[test]
fn the_default_build_has_no_scenes_and_no_testing_hooks() {
    let manifest = read("Cargo.toml");
    let line = manifest
        .lines()
        .find(|l| l.starts_with("default = "))
        .expect("default features");
    for feature in ["thesis", "testing"] {
        assert!(!line.contains(feature), "{line}");
        assert!(
            manifest.contains(&format!("\n{feature} = [")),
            "{feature} is a feature of its own"
        );
    }
    let lib = read("src/lib.rs");
    assert!(lib.contains("#[cfg(feature = \"thesis\")]\npub mod scenes;"));
    assert!(lib.contains("#[cfg(feature = \"testing\")]\npub mod testing;"));
    assert!(lib.contains("\nmod math;"), "the maths are the crate's own");
}
